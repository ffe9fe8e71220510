//! Roots of the increasing polynomials met by the recursive construction.
//!
//! Every regime of the recursion reduces to (τ − c)·τᵏ = r with c ≥ 0, r > 0 and the root
//! sought on τ ≥ c, where the left side increases from 0 to ∞ (see [`crate::recursive`]).
//!
//! * k = 0: τ = c + r.
//! * c = 0: τ = r^{1/(k+1)}.
//! * k = 1: τ = (c + √(c² + 4r))/2 (no cancellation, c ≥ 0).
//! * k = 2: with τ = u + c/3 the cubic τ³ − cτ² − r = 0 becomes u³ − (c²/3)u − (2c³/27 + r) = 0,
//!   whose discriminant is negative (one real root); in hyperbolic form
//!   τ = (c/3)·(1 + 2 cosh(⅓ arcosh(1 + κ))), κ = 27r/(2c³), with arcosh(1 + κ) written as
//!   ln(1 + κ + √(κ(2 + κ))) through `ln_1p` for accuracy at small κ. One Newton step polishes
//!   the result; for κ beyond 10³⁰ (c negligible) the start is r^{1/3} + c/3 instead.
//! * k ≥ 3 with c > 0 (orders above four only): Newton from the upper bound c + r^{1/(k+1)},
//!   which converges monotonically because the polynomial is increasing and convex on τ ≥ c.

/// The root τ ≥ c of (τ − c)·τᵏ = r (c ≥ 0, r > 0).
pub(crate) fn chain_root(k: usize, c: f64, r: f64) -> f64 {
    if k == 0 {
        return c + r;
    }
    if c == 0.0 {
        return match k {
            1 => r.sqrt(),
            2 => r.cbrt(),
            3 => r.sqrt().sqrt(),
            _ => r.powf(1.0 / (k as f64 + 1.0)),
        };
    }
    match k {
        1 => 0.5 * (c + (c * c + 4.0 * r).sqrt()),
        2 => {
            let kappa = 27.0 * r / (2.0 * c * c * c);
            let start = if kappa < 1e30 {
                let arcosh = (kappa + (kappa * (2.0 + kappa)).sqrt()).ln_1p();
                c / 3.0 * (1.0 + 2.0 * (arcosh / 3.0).cosh())
            } else {
                r.cbrt() + c / 3.0
            };
            newton_step(k, c, r, start)
        }
        _ => {
            let mut tau = c + r.powf(1.0 / (k as f64 + 1.0));
            for _ in 0..100 {
                let next = newton_step(k, c, r, tau);
                if next >= tau {
                    break;
                }
                tau = next;
            }
            tau
        }
    }
}

/// One Newton step on f(τ) = (τ − c)τᵏ − r, f′(τ) = τᵏ⁻¹((k+1)τ − kc).
fn newton_step(k: usize, c: f64, r: f64, tau: f64) -> f64 {
    let power = tau.powi(k as i32 - 1);
    let f = (tau - c) * power * tau - r;
    let slope = power * ((k as f64 + 1.0) * tau - k as f64 * c);
    if slope > 0.0 {
        tau - f / slope
    } else {
        tau
    }
}

#[cfg(test)]
mod tests {
    use super::chain_root;

    /// The root satisfies its equation to rounding, over twenty orders of magnitude of c and r,
    /// for every degree including the general Newton branch (k = 3 with c > 0).
    #[test]
    fn roots_satisfy_their_equations() {
        let values = [1e-10, 3e-4, 0.5, 1.0, 7.0, 2e3, 1e10];
        for k in 0..4 {
            for &c in values.iter().chain(&[0.0]) {
                for &r in &values {
                    let tau = chain_root(k, c, r);
                    assert!(tau >= c, "k {k} c {c} r {r}: τ = {tau}");
                    let f = |t: f64| (t - c) * t.powi(k as i32);
                    // f increases: r lies between f just below and just above τ.
                    let below = f(tau * (1.0 - 1e-13));
                    let above = f(tau * (1.0 + 1e-13));
                    assert!(below <= r && r <= above, "k {k} c {c} r {r}: τ = {tau}");
                }
            }
        }
    }
}
