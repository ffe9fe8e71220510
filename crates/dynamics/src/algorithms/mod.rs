//! Rigid-body dynamics of the arm on a fixed or floating base: one textbook algorithm per file,
//! each a free function `(&Model, &mut Workspace, inputs…)` that writes into the workspace and
//! returns a view of its result. None allocates.
//!
//! # Equations of motion
//!
//! Fixed base (the root frame A inertial), joint angles q ∈ ℝⁿ (rad):
//!
//! ```text
//! τ = M(q) q̈ + C(q, q̇) q̇ + g(q)                       (N·m, link side)
//! ```
//!
//! Floating base, coordinates ν = [V_B; q̇] with V_B = [ω_B; v_B] the body twist of the base
//! frame B (origin at the base COM) in B components, and α_B = dV_B/dt (paper eq. 3, rigid
//! payload folded into its body so that the grasp wrench f drops out):
//!
//! ```text
//! [ f_b ]   [ M_b    M_br ] [ α_B ]   [ C_B ]
//! [  τ  ] = [ M_brᵀ  M_r  ] [  q̈  ] + [ C_r ]
//! ```
//!
//! with f_b = [n_b; F_b] the wrench applied to the base (N·m, N; in B, about the base COM),
//! M_b (6×6) the composite inertia of base, arm and payload about the base COM in B, M_br
//! (6×n) the coupling (the paper's M_rb), M_r = M(q) the fixed-base mass matrix, and
//! [C_B; C_r] = the bias (velocity products, and gravity if any) at α_B = 0, q̈ = 0.
//!
//! | function | computes | algorithm |
//! |---|---|---|
//! | [`rnea`] | τ = M q̈ + C q̇ + g | recursive Newton–Euler |
//! | [`crba`] | M(q) | composite rigid body |
//! | [`forward_dynamics`] | q̈ from τ, fixed base | articulated body (ABA) |
//! | [`frame_jacobian`], [`payload_com_jacobian`] | [ω; v_point] = J q̇ in A | geometric |
//! | [`floating_mass_matrix`] | the (6+n)×(6+n) matrix above | composite rigid body |
//! | [`floating_rnea`], [`hold_wrench`] | (f_b, τ) for a given base motion | Newton–Euler |
//! | [`free_forward_dynamics`] | (α_B, q̈) for f_b = 0 | floating-base ABA |
//! | [`free_inverse_dynamics_zero_momentum`], [`free_inverse_dynamics`] | (τ, V_B, α_B) with zero or given momentum, f_b = 0 | CRB + RNEA |
//! | [`momentum`], [`kinetic_energy`] | system momentum in B, ½ νᵀ M ν | velocity propagation |
//!
//! # Recursions
//!
//! For body i with parent p (or the root frame), joint transform `x_p_i(q_i)` (pose of i in p),
//! motion subspace `S_i = [axis_i; 0]` and inertia `I_i` (payload folded in), all in body
//! coordinates (`ⁱX_p` maps motions from p to i):
//!
//! ```text
//! v_i = ⁱX_p v_p + S_i q̇_i
//! a_i = ⁱX_p a_p + S_i q̈_i + v_i × S_i q̇_i
//! f_i = I_i a_i + v_i ×* I_i v_i + Σ_{children c} ᵢX_c* f_c,     τ_i = S_iᵀ f_i
//! ```
//!
//! Gravity g (in the root frame A) enters as a fictitious acceleration of the root:
//! `a_root = −[0; g]`, so body accelerations in the workspace are "true minus gravity".
//!
//! # Forward dynamics: why the articulated-body algorithm
//!
//! Both forward dynamics use the ABA (Featherstone 2008, §7.3; floating base §9.2), not a
//! Cholesky factorisation of the CRBA mass matrix. Conditioning was the concern: the case study
//! puts a 2200 kg payload on a wrist whose links weigh 0.35 kg, on a 6600 kg base. Every joint
//! carries the payload, so six directions of motion are heavy (eigenvalues of M up to ~6·10⁴
//! kg·m²) while the arm's self-motion is light (~0.07 kg·m²): cond(M) is 6·10⁵ to 10⁶ along the
//! case-study path for both the 7×7 and the 13×13 matrix, and reaches 10⁷ elsewhere in the
//! workspace. Rounding the data (M and the bias, formed in f64) then moves the solution by up
//! to cond(M)·ε ≈ 10⁻¹⁰ relative, whatever the solver.
//!
//! The test `accuracy.rs` measures both methods on 41 states along the path against the exact
//! solution of the f64 system (iterative refinement with double-double residuals): the ABA and
//! a Cholesky solve are both within 4·10⁻¹¹ relative, inside the data-rounding floor (about
//! 5·10⁻¹¹). Accuracy does not decide, so cost does: the ABA is O(n), never forms M, needs no
//! factorisation, and has positive pivots D_i = S_iᵀ I^A_i S_i by construction. On the case
//! study (thread CPU time, `benches/dynamics.rs`) it costs the same as CRBA + RNEA + Cholesky
//! for a fixed base (≈ 1.5 µs each) and 1.6 µs against 2.3 µs for the free base.

mod aba;
mod crba;
mod floating_aba;
mod floating_crba;
mod floating_rnea;
mod jacobian;
mod kinematics;
mod momentum;
mod rnea;
mod zero_momentum;

pub use aba::forward_dynamics;
pub use crba::crba;
pub use floating_aba::free_forward_dynamics;
pub use floating_crba::{floating_mass_matrix, FloatingMassMatrix};
pub use floating_rnea::{floating_rnea, hold_wrench};
pub use jacobian::{frame_jacobian, payload_com_jacobian};
pub use kinematics::forward_kinematics;
pub use momentum::{kinetic_energy, momentum};
pub use rnea::rnea;
pub use zero_momentum::{
    free_inverse_dynamics, free_inverse_dynamics_zero_momentum, ZeroMomentumDynamics,
};
