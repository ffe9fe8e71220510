//! Stage 3 — a fast estimate of the worst constraint ratio of one candidate profile, for the
//! search.
//!
//! [`crate::plan::peaks`] finds the exact continuous-time peaks (a fine grid and a golden-section
//! search per channel): about 3 ms per candidate, most of it in the refinement. The search
//! evaluates hundreds of candidates, and only needs the worst ratio r to a relative accuracy well
//! below the optimality tolerance, so it uses this estimate instead:
//!
//! - every profile segment (constant snap) is gridded on its own from its left to its right end,
//!   so both sides of every snap switch are sampled, with
//!   `base + ⌈per_lambda · |Δλ|⌉` intervals: a fixed count resolves the segment's polynomial
//!   time law, and the part proportional to the path length it covers resolves the path's
//!   rigid-body terms A(λ), B(λ);
//! - each channel's largest |y| on each segment is refined by the vertex of the parabola
//!   through the grid maximum and its two neighbours (the true maximum lies within one grid
//!   step, and the vertex is exact to O(h³) there). No extra evaluations are needed.
//!
//! The search's result is then re-verified with the exact peaks (stage 5); the integration
//! tests measure how far the estimate is from them.

use super::constraints::{Constraints, Worst};
use crate::feedforward::{Feedforward, Instant, Scratch};
use flextraj_profile::Profile;

/// Grid density of the estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridDensity {
    /// Grid intervals on every segment, however short.
    pub base: usize,
    /// Extra intervals per unit of λ the segment covers.
    pub per_lambda: f64,
}

impl Default for GridDensity {
    fn default() -> Self {
        Self {
            base: 8,
            per_lambda: 48.0,
        }
    }
}

/// Workspace of [`GridPeaks::worst`]: sized once for one feedforward, reused for every
/// candidate (no allocation per call).
pub struct GridPeaks {
    density: GridDensity,
    scratch: Scratch,
    at: Instant,
    values: Vec<f64>,
    /// Grid values of the current segment, point-major: `k * channels + c`, absolute.
    grid: Vec<f64>,
    /// Best refined |y| per channel so far.
    best: Vec<f64>,
    /// Channels with a finite limit.
    active: Vec<usize>,
}

impl GridPeaks {
    /// A workspace for `ff` and `constraints` (which must match: [`Constraints::check_feedforward`]).
    pub fn new(ff: &Feedforward, constraints: &Constraints, density: GridDensity) -> Self {
        let m = constraints.channels().len();
        let active = constraints
            .inverse_limits()
            .iter()
            .enumerate()
            .filter(|(_, inv)| **inv > 0.0)
            .map(|(c, _)| c)
            .collect();
        Self {
            density,
            scratch: ff.scratch(),
            at: Instant::new(ff.dof()),
            values: vec![0.0; m],
            grid: Vec::new(),
            best: vec![0.0; m],
            active,
        }
    }

    /// The estimated worst ratio max_c max_t |y_c(t)| / y_max,c along `profile` (module doc).
    pub fn worst(
        &mut self,
        ff: &Feedforward,
        constraints: &Constraints,
        profile: &Profile,
    ) -> Worst {
        let m = self.values.len();
        self.best.fill(0.0);
        for seg in profile.segments().iter().filter(|s| s.duration > 0.0) {
            let dl = (seg.end()[0] - seg.start[0]).abs();
            let pts = self.density.base + (self.density.per_lambda * dl).ceil() as usize;
            let need = (pts + 1) * m;
            if self.grid.len() < need {
                // Grows only on the first long segment; later calls reuse the buffer.
                self.grid.resize(need, 0.0);
            }
            for k in 0..=pts {
                let tau = seg.duration * k as f64 / pts as f64;
                ff.eval(&seg.state_at(tau), &mut self.scratch, &mut self.at);
                constraints.values(&self.at, &mut self.values);
                let row = &mut self.grid[k * m..(k + 1) * m];
                for &c in &self.active {
                    row[c] = self.values[c].abs();
                }
            }
            for &c in &self.active {
                let f = |k: usize| self.grid[k * m + c];
                let (mut kmax, mut fmax) = (0, f(0));
                for k in 1..=pts {
                    if f(k) > fmax {
                        (kmax, fmax) = (k, f(k));
                    }
                }
                let refined = if kmax == 0 {
                    fmax.max(vertex_between(f(0), f(1), f(2), -1.0))
                } else if kmax == pts {
                    fmax.max(vertex_between(f(pts - 2), f(pts - 1), f(pts), 1.0))
                } else {
                    fmax.max(vertex_between(f(kmax - 1), f(kmax), f(kmax + 1), 0.0))
                };
                if refined > self.best[c] {
                    self.best[c] = refined;
                }
            }
        }
        super::constraints::worst(self.best.iter().copied(), constraints.inverse_limits())
    }
}

/// The maximum of the parabola through (−1, f₋), (0, f₀), (1, f₊) if its vertex is a maximum
/// lying in the unit interval on the side `side` of 0 (−1: [−1, 0], +1: [0, 1], 0: [−1, 1]);
/// otherwise −∞.
fn vertex_between(fm: f64, f0: f64, fp: f64, side: f64) -> f64 {
    let curvature = fm - 2.0 * f0 + fp;
    if curvature >= 0.0 {
        return f64::NEG_INFINITY;
    }
    let x = 0.5 * (fm - fp) / curvature;
    let inside = if side < 0.0 {
        (-1.0..=0.0).contains(&x)
    } else if side > 0.0 {
        (0.0..=1.0).contains(&x)
    } else {
        (-1.0..=1.0).contains(&x)
    };
    if inside {
        f0 - 0.125 * (fm - fp) * (fm - fp) / curvature
    } else {
        f64::NEG_INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::vertex_between;

    #[test]
    fn parabola_vertex_is_exact_for_a_parabola() {
        // f(x) = 2 − 3 (x − 0.3)² sampled at −1, 0, 1.
        let f = |x: f64| 2.0 - 3.0 * (x - 0.3) * (x - 0.3);
        let v = vertex_between(f(-1.0), f(0.0), f(1.0), 0.0);
        assert!((v - 2.0).abs() < 1e-12);
        // Vertex at x = 0.3 is not in [−1, 0].
        assert_eq!(
            vertex_between(f(-1.0), f(0.0), f(1.0), -1.0),
            f64::NEG_INFINITY
        );
        // A minimum is not a peak.
        assert_eq!(vertex_between(1.0, 0.0, 1.0, 0.0), f64::NEG_INFINITY);
    }
}
