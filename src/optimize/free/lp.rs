//! The linear programme of one iteration (module doc of [`super`]): the near-active channels
//! linearised at every check point by differences, chained to the node states, the snaps and
//! the speed, with the exact dynamics and the trust region, solved by Clarabel.

use super::{jet_u, physical, step, Channels, Grid, Side, SIDES};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};

/// Central or one-sided difference steps and gradients of every limited channel with respect
/// to the physical jet at one check point: `grad[c][i]` = ∂y_c/∂x_i (c over the active list).
pub(super) fn gradients(
    channels: &mut Channels,
    x: &[f64; 5],
    steps: &[f64; 5],
    grad: &mut [[f64; 5]],
) {
    for i in 0..5 {
        let h = steps[i];
        let mut plus = *x;
        let mut minus = *x;
        if i == 0 {
            plus[0] = (x[0] + h).min(1.0);
            minus[0] = (x[0] - h).max(0.0);
        } else if i >= 3 {
            // τ_m, q̇ and f_b are affine in λ⃛ and λ⁗: a one-sided difference is exact.
            plus[i] = x[i] + h;
        } else {
            plus[i] = x[i] + h;
            minus[i] = x[i] - h;
        }
        let width = plus[i] - minus[i];
        channels.eval(&plus);
        for (g, &(c, _)) in grad.iter_mut().zip(&channels.active) {
            g[i] = channels.values[c];
        }
        channels.eval(&minus);
        for (g, &(c, _)) in grad.iter_mut().zip(&channels.active) {
            g[i] = (g[i] - channels.values[c]) / width;
        }
    }
}

/// Triplet builder for the constraint matrix.
#[derive(Default)]
pub(super) struct Triplets {
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    rhs: Vec<f64>,
}

impl Triplets {
    fn clear(&mut self) {
        self.rows.clear();
        self.cols.clear();
        self.vals.clear();
        self.rhs.clear();
    }

    fn push(&mut self, col: usize, val: f64) {
        if val != 0.0 {
            self.rows.push(self.rhs.len());
            self.cols.push(col);
            self.vals.push(val);
        }
    }

    fn end_row(&mut self, rhs: f64) {
        self.rhs.push(rhs);
    }
}

/// The result of one linear programme: new snaps and the predicted p.
pub(super) struct Step {
    pub(super) w: Vec<f64>,
    pub(super) p: f64,
}

/// Builds and solves the linear programme of the module doc at (z̄, w̄, p̄).
#[allow(clippy::too_many_arguments)]
pub(super) fn solve_lp(
    channels: &mut Channels,
    grid: &Grid,
    z: &[[f64; 4]],
    w: &[f64],
    p: f64,
    p_max: f64,
    radius: f64,
    radius_p: f64,
    active_ratio: f64,
    t: &mut Triplets,
) -> Option<Step> {
    let m = grid.m;
    // Variable scales: S_i per state order, W for the snaps.
    let mut s = [0.0f64; 4];
    for zk in z {
        for i in 0..4 {
            s[i] = s[i].max(zk[i].abs());
        }
    }
    let s = s.map(|x| if x > 0.0 { x } else { 1.0 });
    let big_w = w.iter().fold(0.0f64, |a, x| a.max(x.abs())).max(1e-12);
    // Layout: ζ (4 (M + 1)), ω (M), δ, σ.
    let zeta = |k: usize, i: usize| 4 * k + i;
    let omega = |k: usize| 4 * (m + 1) + k;
    let delta = 4 * (m + 1) + m;
    let sigma = delta + 1;
    let n = sigma + 1;
    t.clear();
    // Equalities: z_0 = 0, dynamics, z_M = [1, 0, 0, 0] (rows scaled by 1/S_i).
    for i in 0..4 {
        t.push(zeta(0, i), 1.0);
        t.end_row(-z[0][i] / s[i]);
    }
    for k in 0..m {
        let pred = step(&grid.phi, &grid.gamma, &z[k], w[k]);
        for i in 0..4 {
            t.push(zeta(k + 1, i), 1.0);
            for j in 0..4 {
                t.push(zeta(k, j), -grid.phi[i][j] * s[j] / s[i]);
            }
            t.push(omega(k), -grid.gamma[i] * big_w / s[i]);
            t.end_row(-(z[k + 1][i] - pred[i]) / s[i]);
        }
    }
    let target = [1.0, 0.0, 0.0, 0.0];
    for i in 0..4 {
        t.push(zeta(m, i), 1.0);
        t.end_row((target[i] - z[m][i]) / s[i]);
    }
    let equalities = t.rhs.len();
    // Linearised limits at the check points.
    let na = channels.active.len();
    let mut grad = vec![[0.0; 5]; na];
    let mut base = vec![0.0; na];
    // Physical scales for the difference steps.
    let mut scale = [1.0f64; 5];
    let mut pi = 1.0;
    for i in 1..5 {
        pi *= p;
        let mx = if i < 4 { s[i] } else { big_w };
        scale[i] = mx * pi;
    }
    let steps = [
        1e-6,
        1e-6 * scale[1],
        1e-6 * scale[2],
        1e-5 * scale[3],
        1e-5 * scale[4],
    ];
    for k in 0..m {
        for side in SIDES {
            let ju = jet_u(grid, z, w, k, side);
            let x = physical(&ju, p);
            channels.eval(&x);
            let mut any = false;
            for (b, &(c, inv)) in base.iter_mut().zip(&channels.active) {
                *b = channels.values[c];
                any |= b.abs() * inv >= active_ratio;
            }
            if !any {
                continue;
            }
            gradients(channels, &x, &steps, &mut grad);
            for a in 0..na {
                let (_, inv) = channels.active[a];
                let y = base[a];
                if y.abs() * inv < active_ratio {
                    continue;
                }
                let sign = y.signum();
                let g = grad[a];
                // a_i = g_i p̄^i: the gradient in the normalised jet.
                let mut coef = [0.0; 5];
                let mut pp = 1.0;
                let mut dp = 0.0;
                for i in 0..5 {
                    coef[i] = g[i] * pp;
                    dp += i as f64 * g[i] * pp * ju[i];
                    pp *= p;
                }
                let f = sign * inv;
                // ΔJ in terms of ζ, ω.
                match side {
                    Side::Start | Side::End => {
                        let node = if side == Side::Start { k } else { k + 1 };
                        for i in 0..4 {
                            t.push(zeta(node, i), f * coef[i] * s[i]);
                        }
                        t.push(omega(k), f * coef[4] * big_w);
                    }
                    Side::Mid => {
                        for (j, sj) in s.iter().enumerate() {
                            let c: f64 = (0..4).map(|i| coef[i] * grid.phi_half[i][j]).sum();
                            t.push(zeta(k, j), f * c * sj);
                        }
                        let c: f64 = (0..4).map(|i| coef[i] * grid.gamma_half[i]).sum();
                        t.push(omega(k), f * (c + coef[4]) * big_w);
                    }
                }
                t.push(delta, f * dp);
                t.push(sigma, -1.0);
                t.end_row(1.0 - f * y);
            }
        }
    }
    // Trust region and bounds.
    for k in 0..m {
        t.push(omega(k), 1.0);
        t.end_row(radius);
        t.push(omega(k), -1.0);
        t.end_row(radius);
    }
    t.push(delta, 1.0);
    t.end_row(radius_p.min(p_max / p - 1.0));
    t.push(delta, -1.0);
    t.end_row(radius_p);
    t.push(sigma, -1.0);
    t.end_row(0.0);
    let rows = t.rhs.len();
    let a = CscMatrix::new_from_triplets(rows, n, t.rows.clone(), t.cols.clone(), t.vals.clone());
    let pmat = CscMatrix::zeros((n, n));
    let mut q = vec![0.0; n];
    q[delta] = -1.0;
    q[sigma] = 100.0;
    let cones = [ZeroConeT(equalities), NonnegativeConeT(rows - equalities)];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(100)
        .tol_gap_abs(1e-5)
        .tol_gap_rel(1e-5)
        .tol_feas(1e-7)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(&pmat, &q, &a, &t.rhs, &cones, settings).ok()?;
    solver.solve();
    if !matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) {
        return None;
    }
    let x = &solver.solution.x;
    let w_new = (0..m).map(|k| w[k] + big_w * x[omega(k)]).collect();
    Some(Step {
        w: w_new,
        p: p * (1.0 + x[delta]),
    })
}
