//! The built-in case study and the project's own model files, compiled in.

use std::path::Path;

/// Name of the built-in scenario.
pub const BUILTIN_NAME: &str = "baxter-satellite";

/// The built-in scenario file, as shipped.
pub const BUILTIN_SCENARIO: &str = include_str!("../../scenarios/baxter_satellite.toml");

/// The project's own model files, compiled in.
pub(super) const BUILTIN_MODELS: &[(&str, &str)] = &[(
    "baxter_left_arm",
    include_str!("../../models/baxter_left_arm.toml"),
)];

pub(super) fn is_builtin_name(p: &Path) -> bool {
    matches!(
        p.to_str(),
        Some("builtin") | Some("builtin:baxter-satellite") | Some(BUILTIN_NAME)
    ) && !p.exists()
}
