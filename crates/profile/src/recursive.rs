//! Stage 1 — the recursive profile of Nguyen, Ng & Chen (2008), the time law of the paper.
//!
//! # Construction
//!
//! An order-n rest-to-rest profile bounds the first n derivatives of λ by L₁ … Lₙ and makes the
//! n-th one piecewise constant in {+Lₙ, 0, −Lₙ}. For n = 4, (L₁, L₂, L₃, L₄) = (v, a, j, s);
//! n = 2 is the trapezoid (v, a) and n = 3 the S-curve (v, a, j). Write Tₙ(x) for the duration
//! of the order-n profile of distance x > 0. The profile is built from the order-(n−1) profile
//! of its own derivative: λ̇ rises from 0 to a peak p₁ as an order-(n−1) rest-to-rest profile
//! of "distance" p₁ under (L₂ … Lₙ), holds p₁, and falls back as the mirror image. By the
//! point symmetry of a rest-to-rest profile the rise and the fall together cover p₁·Tₙ₋₁(p₁),
//! so
//!
//! ```text
//! Tₙ(x) = x/p₁ + Tₙ₋₁(p₁),     p₁ = min(L₁, g⁻¹(x)),     g(p) = p·Tₙ₋₁(p),     T₀ = 0,
//! ```
//!
//! the velocity limit being reached exactly when x ≥ g(L₁). Unrolled, the phases are: the
//! n-th derivative at ±Lₙ, and for each lower derivative a hold at its peak (zero duration when
//! its limit is not reached): 2ⁿ − 1 phases, 15 for the bounded-snap profile. Phase i
//! (1-based) holds derivative n − z at its peak, z the number of trailing zero bits of i; the
//! odd phases carry the n-th derivative with sign (−1)^popcount(i >> 1).
//!
//! # Closed form of each regime
//!
//! Let `c_i = T_{n−i}(L_i)` (limits L_{i+1} … Lₙ) be the rise time of derivative i when it just
//! reaches L_i, computed bottom-up from c_n = 0 with the same formula. Suppose the derivatives
//! 1 … k do not reach their limits and derivative k+1 does. With no hold, each level doubles the
//! rise time and multiplies the peak by it: with τ = T_{n−k}(p_k) = p_k/L_{k+1} + c_{k+1},
//!
//! ```text
//! x = 2^{k(k−1)/2} · L_{k+1} · (τ − c_{k+1}) · τᵏ,      Tₙ(x) = 2ᵏ τ,
//! ```
//!
//! a polynomial in τ, increasing on τ ≥ c_{k+1}. Its root is closed form for every case that
//! occurs for n ≤ 4 (linear, quadratic, the cubic in hyperbolic
//! form, or a power root when c = 0). The regime is the first k with
//! x ≥ X_k = 2^{k(k−1)/2} L_{k+1} c_{k+1} (2 c_{k+1})ᵏ (for k = n − 1, X = 0). For the
//! bounded-snap profile this gives, with v_p, a_p, j_p the peaks:
//!
//! * j_p = min(j, √(a_p s)), rise time of λ̈ to a_p: T₂ = a_p/j_p + j_p/s;
//! * T₃(v_p) = v_p/a_p + T₂(a_p), and a_p = a iff v_p ≥ a·T₂(a);
//! * T_f = D/v_p + T₃(v_p), and v_p = v iff D ≥ v·T₃(v).
//!
//! No time stepping and no iteration: T_f is exact to a few units in the last place.

use crate::roots::chain_root;
use crate::segment::Phase;

/// The highest order handled (bounded snap).
pub(crate) const MAX_ORDER: usize = 4;

/// Peaks and hold times of a recursive profile.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RecursivePlan {
    /// Number of bounded derivatives n (1 ≤ n ≤ 4).
    pub order: usize,
    /// `peaks[i]`: the peak of derivative i+1 (units/sⁱ⁺¹).
    pub peaks: [f64; MAX_ORDER],
    /// `holds[i]`: how long derivative i+1 holds its peak in each of its holds, s.
    pub holds: [f64; MAX_ORDER],
    /// `reached[i]`: derivative i+1 reaches its limit.
    pub reached: [bool; MAX_ORDER],
    /// Total duration T_f, s.
    pub duration: f64,
}

/// The chains of the sub-profiles that rise to each limit, and their rise times.
///
/// `c[i] = T_{n−i}(L_i)` is the duration of the rest-to-rest profile of distance `limits[i]`
/// under `limits[i + 1..]` (`c[n − 1] = 0`), and `chains[i]` its regime, computed bottom-up.
fn rise_chains(limits: &[f64]) -> ([f64; MAX_ORDER], [Chain; MAX_ORDER]) {
    let n = limits.len();
    let mut c = [0.0; MAX_ORDER];
    let mut chains = [Chain::default(); MAX_ORDER];
    for i in (0..n - 1).rev() {
        chains[i] = chain(limits[i], &limits[i + 1..], &c[i + 1..n]);
        c[i] = chains[i].duration;
    }
    (c, chains)
}

/// The regime of one level of the recursion and its root.
#[derive(Debug, Clone, Copy, Default)]
struct Chain {
    /// Number of leading derivatives that do not reach their limits.
    k: usize,
    /// τ: rise time of derivative k (the last one below its limit), s.
    tau: f64,
    /// Duration of the whole profile, 2ᵏ τ, s.
    duration: f64,
}

/// Solves one level: distance `x` under `limits` (at least one), with their rise times `c`.
fn chain(x: f64, limits: &[f64], c: &[f64]) -> Chain {
    let n = limits.len();
    let scale = |k: usize| f64::from(1u32 << (k * k.saturating_sub(1) / 2)) * limits[k];
    let threshold = |k: usize| scale(k) * c[k] * (2.0 * c[k]).powi(k as i32);
    let k = (0..n - 1).find(|&k| x >= threshold(k)).unwrap_or(n - 1);
    let tau = chain_root(k, c[k], x / scale(k));
    Chain {
        k,
        tau,
        duration: f64::from(1u32 << k) * tau,
    }
}

/// Duration T_f of the recursive profile of distance `x > 0` under `limits` (1 to 4 of them).
pub(crate) fn recursive_duration(limits: &[f64], x: f64) -> f64 {
    let (c, _) = rise_chains(limits);
    chain(x, limits, &c[..limits.len()]).duration
}

/// Peaks, holds and duration of the recursive profile of distance `x > 0` under `limits`.
pub(crate) fn recursive_plan(limits: &[f64], x: f64) -> RecursivePlan {
    let n = limits.len();
    let (c, rises) = rise_chains(limits);
    let mut plan = RecursivePlan {
        order: n,
        peaks: [0.0; MAX_ORDER],
        holds: [0.0; MAX_ORDER],
        reached: [false; MAX_ORDER],
        duration: 0.0,
    };
    // Walk down the levels: each chain fixes the peaks of the derivatives below their limits
    // and ends at one that reaches its limit, whose own rise is the next chain (already
    // solved for its rise time).
    let mut base = 0;
    let mut distance = x;
    let mut level = chain(x, limits, &c[..n]);
    plan.duration = level.duration;
    while base < n {
        if base > 0 {
            level = rises[base - 1];
        }
        let top = base + level.k;
        // Derivatives base+1 … top (0-based base … top−1) stay below their limits: no hold.
        let mut rise = level.tau;
        let mut peak = limits[top] * (level.tau - c[top]);
        for d in (base..top).rev() {
            plan.peaks[d] = peak;
            peak *= rise;
            rise *= 2.0;
        }
        // Derivative top+1 reaches its limit and holds it.
        plan.peaks[top] = limits[top];
        plan.reached[top] = true;
        let below = if top == base {
            distance
        } else {
            plan.peaks[top - 1]
        };
        plan.holds[top] = (below / limits[top] - c[top]).max(0.0);
        distance = limits[top];
        base = top + 1;
    }
    plan
}

/// The 2ⁿ − 1 phases of a recursive plan, written to `out`; returns their number.
///
/// Phase i (1-based) with z trailing zero bits holds derivative n − z at its peak (z = 0: the
/// n-th derivative at ±Lₙ), with sign (−1)^popcount(i >> (z + 1)).
pub(crate) fn recursive_phases(plan: &RecursivePlan, out: &mut [Phase]) -> usize {
    let n = plan.order;
    let count = (1usize << n) - 1;
    for (index, phase) in out.iter_mut().enumerate().take(count) {
        let i = index + 1;
        let z = i.trailing_zeros() as usize;
        let sign = if (i >> (z + 1)).count_ones() % 2 == 0 {
            1.0
        } else {
            -1.0
        };
        let derivative = n - z;
        let peak = sign * plan.peaks[derivative - 1];
        *phase = Phase {
            value: if z == 0 { peak } else { 0.0 },
            duration: plan.holds[derivative - 1],
            hold: (z > 0).then_some((derivative, peak)),
        };
    }
    count
}
