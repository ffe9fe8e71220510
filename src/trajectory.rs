//! The desired link trajectory q_d(t) = q(λ(t)) and its time derivatives to the fourth order.
//!
//! A [`Path`] gives q(λ) and its λ-derivatives q′ … q⁗; the time law gives
//! [λ, λ̇, λ̈, λ⃛, λ⁗] at an instant (from the bounded-snap profile, or any other). The time
//! derivatives follow from the chain rule (Faà di Bruno's formula to order four):
//!
//! ```text
//! q̇  = q′ λ̇
//! q̈  = q″ λ̇² + q′ λ̈
//! q⃛  = q‴ λ̇³ + 3 q″ λ̇ λ̈ + q′ λ⃛
//! q⁗ = q⁗ λ̇⁴ + 6 q‴ λ̇² λ̈ + q″ (3 λ̈² + 4 λ̇ λ⃛) + q′ λ⁗
//! ```
//!
//! (the last line is the derivative of the third: 3 q‴ λ̇²λ̈ from the first term, 3 q‴ λ̇²λ̈ +
//! 3 q″ (λ̈² + λ̇ λ⃛) from the second, q″ λ̇ λ⃛ + q′ λ⁗ from the third). Units: q in rad, λ
//! dimensionless, t in s, so the k-th derivative is in rad/sᵏ. Everything is written into
//! caller-owned [`Jet`]s: no allocation per instant.

use crate::path::{Jet, Path};

/// The time law at one instant: [λ, λ̇, λ̈, λ⃛, λ⁗] (1, 1/s, 1/s², 1/s³, 1/s⁴).
pub type TimeLaw = [f64; 5];

/// Writes q_d and its first four time derivatives into `out` (`order(k)` = dᵏq_d/dtᵏ, rad/sᵏ)
/// from the path's λ-derivatives at λ = `law[0]` (`path_jet`, as written by
/// [`Path::eval`]) and the time law `law`. Both jets must have the same number of joints (a
/// mismatch panics on the slice index: a programming error).
pub fn chain_rule(path_jet: &Jet, law: &TimeLaw, out: &mut Jet) {
    let [_, l1, l2, l3, l4] = *law;
    let l1_2 = l1 * l1;
    let (c3_2, c3_1) = (l1_2 * l1, 3.0 * l1 * l2);
    let (c4_4, c4_3, c4_2) = (l1_2 * l1_2, 6.0 * l1_2 * l2, 3.0 * l2 * l2 + 4.0 * l1 * l3);
    let n = out.dof();
    let (p0, p1, p2) = (
        &path_jet.order(0)[..n],
        &path_jet.order(1)[..n],
        &path_jet.order(2)[..n],
    );
    let (p3, p4) = (&path_jet.order(3)[..n], &path_jet.order(4)[..n]);
    let [o0, o1, o2, o3, o4] = out.orders_mut();
    let (o0, o1, o2) = (&mut o0[..n], &mut o1[..n], &mut o2[..n]);
    let (o3, o4) = (&mut o3[..n], &mut o4[..n]);
    for j in 0..n {
        let (d1, d2, d3, d4) = (p1[j], p2[j], p3[j], p4[j]);
        o0[j] = p0[j];
        o1[j] = d1 * l1;
        o2[j] = d2 * l1_2 + d1 * l2;
        o3[j] = d3 * c3_2 + d2 * c3_1 + d1 * l3;
        o4[j] = d4 * c4_4 + d3 * c4_3 + d2 * c4_2 + d1 * l4;
    }
}

/// Evaluates `path` at λ = `law[0]` into `path_jet` (scratch, λ-derivatives) and writes the
/// desired trajectory q_d(t) and its four time derivatives into `out` (see [`chain_rule`]).
pub fn desired<P: Path + ?Sized>(path: &P, law: &TimeLaw, path_jet: &mut Jet, out: &mut Jet) {
    path.eval(law[0], path_jet);
    chain_rule(path_jet, law, out);
}
