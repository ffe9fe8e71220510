//! `flextraj inspect` (being written).

/// Arguments of `flextraj inspect`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `flextraj inspect`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`flextraj inspect` is not available yet")
}
