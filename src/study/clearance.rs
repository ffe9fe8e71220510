//! The clearance of a plan's motion: every measured pair's smallest distance along the path
//! ([`crate::geometry::Geometry::path_clearance`]), timed by the plan's time law, and the
//! error when a checked pair comes closer than its clearance.

use crate::geometry::Clearance;
use crate::profile::Profile;
use crate::scenario::Scenario;
use crate::Error;

/// The clearance of `scenario`'s path along the time law `law` (`None` when no pair is
/// measured); an error names the pair, its distance or penetration depth, λ and t when a
/// checked pair comes closer than its clearance.
pub fn clearance(scenario: &Scenario, law: &Profile) -> Result<Option<Clearance>, Error> {
    let c = measure(scenario, law)?;
    if let Some(c) = &c {
        c.check()?;
    }
    Ok(c)
}

/// [`clearance`] without the check: the measure of a path that may collide.
pub(crate) fn measure(scenario: &Scenario, law: &Profile) -> Result<Option<Clearance>, Error> {
    if scenario.geometry.pairs().is_empty() {
        return Ok(None);
    }
    Ok(Some(
        scenario
            .geometry
            .path_clearance(&scenario.path)?
            .with_times(law),
    ))
}
