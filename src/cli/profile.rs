//! `flextraj profile` (being written).

/// Arguments of `flextraj profile`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `flextraj profile`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`flextraj profile` is not available yet")
}
