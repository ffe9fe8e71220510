//! Elastic joint drives (Spong 1987): a motor behind a gear, coupled to the link by a
//! torsional spring–damper.
//!
//! Per joint, with q the link angle and q_m the motor angle on the motor side of the gear
//! (so q_m / N is its link-side equivalent):
//!
//! - joint torque on the link (paper eq. 5): τ = K (q_m/N − q) + b_l (q̇_m/N − q̇)
//! - motor (paper eq. 6): I_m q̈_m + b_m q̇_m + (K/N)(q_m/N − q) + (b_l/N)(q̇_m/N − q̇) = τ_m

/// One elastic drive. All values are SI and must be finite; see field docs for signs.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Drive {
    /// Joint spring stiffness K, N·m/rad, link side. Strictly positive.
    pub stiffness: f64,
    /// Joint (transmission) damping b_l, N·m·s/rad, link side. Zero or positive.
    pub link_damping: f64,
    /// Gear ratio N (motor angle / link angle). Strictly positive.
    pub gear_ratio: f64,
    /// Motor rotor inertia I_m, kg·m², motor side. Zero or positive.
    pub motor_inertia: f64,
    /// Motor viscous damping b_m, N·m·s/rad, motor side. Zero or positive.
    pub motor_damping: f64,
}
