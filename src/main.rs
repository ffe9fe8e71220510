//! The `flextraj` command line: one subcommand per stage of the pipeline.
//!
//! Every subcommand lives in its own module under `src/cli/`, defines its clap `Args` and a
//! `run` function. Errors reach the user as one message naming the item, the value and what was
//! expected, with exit status 1 (usage errors: 2, from clap).

use clap::{Parser, Subcommand};

mod cli;

/// Trajectory planning for flexible-joint robot arms on floating bases.
#[derive(Parser)]
#[command(name = "flextraj", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Rigid-body dynamics of a scenario's robot at one state, as JSON.
    Inspect(cli::inspect::Args),
    /// Bounded-snap motion profile λ(t) for limits η = [v, a, j, s].
    Profile(cli::profile::Args),
    /// Feedforward motor trajectory, motor torque and base wrench for one η.
    Plan(cli::plan::Args),
    /// The shortest η under the scenario's limits (eq. 19), with its plan.
    Optimize(cli::optimize::Args),
    /// Forward simulation of a plan's command on the elastic system.
    Simulate(cli::simulate::Args),
    /// The paper's section 6.1 comparisons: naive vs feedforward, base-unaware vs base-aware.
    Compare(cli::compare::Args),
    /// Figures (PNG, SVG) and a self-contained HTML report of a plan, simulate or compare folder.
    Report(cli::report::Args),
    /// Many optimisations or plans over a grid or random sample of scenario fields.
    Sweep(cli::sweep::Args),
    #[command(flatten)]
    Testbed(cli::testbed::Command),
}

fn main() {
    // Let `flextraj … | head` end quietly on a closed pipe, as command-line tools do, instead of
    // panicking inside println!.
    #[cfg(unix)]
    // SAFETY: restoring the default action of SIGPIPE before any other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Inspect(args) => cli::inspect::run(args),
        Command::Profile(args) => cli::profile::run(args),
        Command::Plan(args) => cli::plan::run(args),
        Command::Optimize(args) => cli::optimize::run(args),
        Command::Simulate(args) => cli::simulate::run(args),
        Command::Compare(args) => cli::compare::run(args),
        Command::Report(args) => cli::report::run(args),
        Command::Sweep(args) => cli::sweep::run(args),
        Command::Testbed(cmd) => cli::testbed::run(cmd),
    };
    if let Err(err) = result {
        eprintln!("error: {err:#}");
        std::process::exit(1);
    }
}
