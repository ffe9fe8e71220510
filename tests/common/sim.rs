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

/// The naive motor command q_m = N q_d of the simulator's benchmark and accuracy table: q_d on
/// the case-study line from q_a to q_b at the η0 bounded-snap time law, sampled at `rate` Hz
/// and zero-order held; and the duration T_f of the motion.
pub fn naive_eta0_command(gear: &[f64], rate: f64) -> (flextraj::sim::Sampled, f64) {
    use flextraj::profile::{Limits, Profile};
    use flextraj::sim::{Hold, Sampled};
    let (q_a, q_b) = (super::Q_A, super::Q_B);
    let eta = Limits::new(0.04, 0.05, 0.02, 0.3).expect("η0");
    let profile = Profile::recursive(eta, 1.0).expect("η0 profile");
    let duration = profile.duration();
    let samples = (duration * rate).ceil() as usize + 1;
    let q_m = nalgebra::DMatrix::from_fn(7, samples, |i, k| {
        let [lambda, ..] = profile.eval(k as f64 / rate);
        gear[i] * (q_a[i] + lambda * (q_b[i] - q_a[i]))
    });
    let command = Sampled::new("naive", 1.0 / rate, q_m, Hold::Zoh).expect("finite samples");
    (command, duration)
}
