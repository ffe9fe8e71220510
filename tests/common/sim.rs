//! Simulator fixtures: at-rest states, settings, and a run that must complete.

use flextraj::dynamics::Model;
use flextraj::scenario::BaseMode;
use flextraj::sim::{
    Command, Integrator, Run, Settings, Simulator, State, Status, Substeps, DEFAULT_MAX_PHASE,
};
use nalgebra::DVector;

/// The gear ratios N of the model's drives.
pub fn gear_ratios(model: &Model) -> DVector<f64> {
    DVector::from_iterator(model.dof(), model.drives().iter().map(|d| d.gear_ratio))
}

/// The initial state at rest at q (no spring deflection): q_m = N q.
pub fn at_rest(model: &Model, q: &[f64]) -> State {
    let q = DVector::from_row_slice(q);
    let q_m = q.component_mul(&gear_ratios(model));
    State::at_rest(q, q_m)
}

/// Settings with the fine step ω h ≤ 0.02 (not the default, which is coarser and faster).
pub fn settings(base: BaseMode, motion_end: f64, settle: f64) -> Settings {
    Settings {
        base,
        motion_end,
        settle,
        // the fine step ω h ≤ 0.02 the accuracy tests were written for
        substeps: Substeps::Auto {
            max_phase: DEFAULT_MAX_PHASE,
        },
    }
}

/// Runs `command` from `initial` with the default integrator; the run must complete.
pub fn run(model: &Model, command: Command<'_>, initial: &State, settings: &Settings) -> Run {
    run_with(Integrator::default(), model, command, initial, settings)
}

/// Runs `command` from `initial` with `integrator`; the run must complete.
pub fn run_with(
    integrator: Integrator,
    model: &Model,
    command: Command<'_>,
    initial: &State,
    settings: &Settings,
) -> Run {
    let mut sim = Simulator::new(model).with_integrator(integrator);
    let run = sim.run(command, initial, settings, &mut |_| {}).unwrap();
    assert_eq!(run.status, Status::Completed);
    run
}
