//! The `flextraj` command line: one subcommand per stage of the pipeline.
//!
//! Every subcommand lives in its own module of this crate, defines its clap `Args` and a `run`
//! function. Errors reach the user as one message naming the item, the value and what was
//! expected, with exit status 1 (usage errors: 2, from clap).

use clap::{Parser, Subcommand};

mod compare;
mod export;
mod ik;
mod inspect;
mod optimize;
mod plan;
mod profile;
mod report;
mod robustness;
mod simulate;
mod sweep;
mod testbed;
mod values;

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
    Inspect(inspect::Args),
    /// An end configuration for a goal pose of the payload or a link in the base frame.
    Ik(ik::Args),
    /// Bounded-snap motion profile λ(t) for limits η = [v, a, j, s].
    Profile(profile::Args),
    /// Feedforward motor trajectory, motor torque and base wrench for one η.
    Plan(plan::Args),
    /// The shortest η under the scenario's limits (eq. 19), with its plan.
    Optimize(optimize::Args),
    /// Forward simulation of a plan's command on the elastic system.
    Simulate(simulate::Args),
    /// The paper's section 6.1 comparisons: naive vs feedforward, base-unaware vs base-aware.
    Compare(compare::Args),
    /// Seeded Monte Carlo of a plan's commands on plants that differ from the planning model.
    Robustness(robustness::Args),
    /// Figures (PNG, SVG) and a self-contained HTML report of a plan, simulate or compare folder.
    Report(report::Args),
    /// A plan, optimize or simulate folder as an MCAP file of ROS 2 messages (Foxglove, rosbag2).
    Export(export::Args),
    /// Many optimisations or plans over a grid or random sample of scenario fields.
    Sweep(sweep::Args),
    #[command(flatten)]
    Testbed(testbed::Command),
}

/// Prints the warnings a scenario was built with (frozen joints, …).
fn warn(scenario: &flextraj::scenario::Scenario) {
    for w in &scenario.warnings {
        eprintln!("warning: {w}");
    }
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
        Command::Inspect(args) => inspect::run(args),
        Command::Ik(args) => ik::run(args),
        Command::Profile(args) => profile::run(args),
        Command::Plan(args) => plan::run(args),
        Command::Optimize(args) => optimize::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Compare(args) => compare::run(args),
        Command::Robustness(args) => robustness::run(args),
        Command::Report(args) => report::run(args),
        Command::Export(args) => export::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Testbed(cmd) => testbed::run(cmd),
    };
    if let Err(err) = result {
        // The chain as `{:#}` prints it, each cause once, bounded in length.
        let message = flextraj::limits::error_message(err.chain().map(|c| c.to_string()));
        eprintln!("error: {message}");
        std::process::exit(1);
    }
}
