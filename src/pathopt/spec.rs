//! `[path.bspline]` of a scenario: the exact record of a B-spline path (degree, knots, control
//! points), read into a [`BSplinePath`] and written from one, so that an optimised path
//! planned again from its folder's `scenario.toml` is the same path, bit for bit (TOML numbers
//! are written in shortest round-trip form).

use crate::bspline::BSplinePath;
use crate::scenario::{BSplineSpec, ScenarioError};

fn invalid(field: &str, message: String) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.into(),
        message,
    }
}

/// The B-spline of `spec`; `waypoints` must be its two ends, exactly.
pub fn build(spec: &BSplineSpec, waypoints: &[Vec<f64>]) -> Result<BSplinePath, ScenarioError> {
    if spec.control_points.is_empty() {
        return Err(invalid(
            "path.bspline.control_points",
            format!(
                "no control points, expected at least {} (degree + 1)",
                spec.degree + 1
            ),
        ));
    }
    let path = BSplinePath::new(spec.degree, &spec.knots, &spec.control_points)
        .map_err(|e| invalid("path.bspline", e.to_string()))?;
    let ends = [
        &spec.control_points[0],
        &spec.control_points[spec.control_points.len() - 1],
    ];
    if waypoints.len() != 2 || waypoints[0] != *ends[0] || waypoints[1] != *ends[1] {
        return Err(invalid(
            "path.waypoints",
            format!(
                "{} waypoints, expected exactly the two ends of path.bspline (its first and \
                 last control points {:?} and {:?})",
                waypoints.len(),
                ends[0],
                ends[1]
            ),
        ));
    }
    Ok(path)
}

/// The record of `path`.
pub fn record(path: &BSplinePath) -> BSplineSpec {
    BSplineSpec {
        degree: path.degree(),
        knots: path.knots().to_vec(),
        control_points: path.points(),
    }
}
