//! Subcommands of the `flextraj` binary, one module each.

pub mod inspect;
pub mod plan;
pub mod profile;
pub mod testbed;
