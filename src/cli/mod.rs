//! Subcommands of the `flextraj` binary, one module each.

pub mod compare;
pub mod inspect;
pub mod optimize;
pub mod plan;
pub mod profile;
pub mod report;
pub mod simulate;
pub mod sweep;
pub mod testbed;
