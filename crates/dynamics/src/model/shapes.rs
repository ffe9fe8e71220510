//! Rotational inertias of uniform solids about their centre of mass.
//!
//! - Solid cylinder of mass m, radius r, length L, axis z:
//!   `I_zz = m r²/2`, `I_xx = I_yy = m (3 r² + L²)/12`.
//! - Solid box of mass m and edge lengths (a, b, c) along (x, y, z):
//!   `I_xx = m (b² + c²)/12`, `I_yy = m (a² + c²)/12`, `I_zz = m (a² + b²)/12`.
//!
//! Masses in kg, lengths in m, results in kg·m² in the solid's own axes.

use crate::spatial::inertia::check_finite_positive;
use crate::Error;
use nalgebra::{Matrix3, Vector3};

/// Rotational inertia about the centre of mass of a uniform solid cylinder with its axis along
/// z: mass (kg), radius and length (m) must be finite and > 0.
pub fn solid_cylinder(mass: f64, radius: f64, length: f64) -> Result<Matrix3<f64>, Error> {
    check_finite_positive("cylinder", "mass", mass, " kg")?;
    check_finite_positive("cylinder", "radius", radius, " m")?;
    check_finite_positive("cylinder", "length", length, " m")?;
    let axial = mass * radius * radius / 2.0;
    let transverse = mass * (3.0 * radius * radius + length * length) / 12.0;
    Ok(Matrix3::from_diagonal(&Vector3::new(
        transverse, transverse, axial,
    )))
}

/// Rotational inertia about the centre of mass of a uniform solid box with edges `size` =
/// (a, b, c) along (x, y, z): mass (kg) and edges (m) must be finite and > 0.
pub fn solid_box(mass: f64, size: Vector3<f64>) -> Result<Matrix3<f64>, Error> {
    check_finite_positive("box", "mass", mass, " kg")?;
    for (edge, name) in size.iter().zip(["edge a (x)", "edge b (y)", "edge c (z)"]) {
        check_finite_positive("box", name, *edge, " m")?;
    }
    let [a2, b2, c2] = [size.x * size.x, size.y * size.y, size.z * size.z];
    Ok(Matrix3::from_diagonal(&Vector3::new(
        mass * (b2 + c2) / 12.0,
        mass * (a2 + c2) / 12.0,
        mass * (a2 + b2) / 12.0,
    )))
}
