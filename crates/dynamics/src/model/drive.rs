//! Elastic joint drives (Spong 1987): a motor behind a gear, coupled to the link by a
//! torsional spring–damper.
//!
//! Per joint, with q the link angle and q_m the motor angle on the motor side of the gear
//! (so q_m / N is its link-side equivalent):
//!
//! - joint torque on the link (paper eq. 5): τ = K (q_m/N − q) + b_l (q̇_m/N − q̇)
//! - motor (paper eq. 6): I_m q̈_m + b_m q̇_m + (K/N)(q_m/N − q) + (b_l/N)(q̇_m/N − q̇) = τ_m

use crate::spatial::inertia::check_finite_positive;
use crate::Error;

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

impl Drive {
    /// Checks the signs: K > 0 and N > 0, b_l, I_m, b_m ≥ 0, all finite; `joint` names the
    /// joint in the error (e.g. "joint 'left_w1': stiffness K = -3 N·m/rad, expected > 0").
    pub fn validate(&self, joint: &str) -> Result<(), Error> {
        let item = format!("joint '{joint}'");
        let positive = [
            ("stiffness K", self.stiffness, " N·m/rad"),
            ("gear ratio N", self.gear_ratio, ""),
        ];
        for (quantity, value, unit) in positive {
            check_finite_positive(&item, quantity, value, unit)?;
        }
        let non_negative = [
            ("link damping b_l", self.link_damping, " N·m·s/rad"),
            ("motor inertia I_m", self.motor_inertia, " kg·m²"),
            ("motor damping b_m", self.motor_damping, " N·m·s/rad"),
        ];
        for (quantity, value, unit) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidValue {
                    item,
                    quantity: quantity.into(),
                    value,
                    unit,
                    expected: "finite and ≥ 0",
                });
            }
        }
        Ok(())
    }
}
