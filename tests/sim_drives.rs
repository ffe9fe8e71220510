//! Identities between the simulator's drives and bases: the torque drive fed the torque of a
//! position-drive run reproduces that run (fixed and free base); a controlled base moves the arm
//! exactly like a fixed one, and its holding wrench is the rate of the arm's momentum; a very
//! heavy free base behaves like a fixed one.

mod common;

use common::case_study;
use common::models::with_drives;
use common::signals::Smooth;
use common::sim::{at_rest, gear_ratios, run, settings};
use common::Q_A;
use flextraj::dynamics::algorithms::momentum;
use flextraj::dynamics::{Drive, Inertia, Model, Motion};
use flextraj::scenario::BaseMode;
use flextraj::sim::*;

/// τ_m(t) = I_m q̈_m + b_m q̇_m + (K/N)(q_m/N − q(t)) + (b_l/N)(q̇_m/N − q̇(t)) for a known
/// motor motion and the link motion q(t) of a position-drive run (cubic Hermite between its
/// record instants).
struct TorqueForMotion<'a> {
    motion: &'a Smooth,
    link: Sampled,
    drives: Vec<Drive>,
}

impl Signal for TorqueForMotion<'_> {
    fn channels(&self) -> usize {
        self.drives.len()
    }
    fn period(&self) -> f64 {
        self.motion.period
    }
    fn eval(&self, interval: usize, local: f64, out: &mut SignalPoint) {
        let mut m = SignalPoint::zeros(self.drives.len());
        let mut l = SignalPoint::zeros(self.drives.len());
        self.motion.eval(interval, local, &mut m);
        self.link.eval(interval, local, &mut l);
        for (i, d) in self.drives.iter().enumerate() {
            let n = d.gear_ratio;
            out.value[i] = d.motor_inertia * m.accel[i]
                + d.motor_damping * m.rate[i]
                + d.stiffness / n * (m.value[i] / n - l.value[i])
                + d.link_damping / n * (m.rate[i] / n - l.rate[i]);
        }
        out.rate.fill(0.0);
        out.accel.fill(0.0);
    }
}

/// The torque drive, fed τ_m of a position-drive run, reproduces that run on `base`.
fn torque_drive_reproduces_the_position_drive(base: BaseMode) {
    let model = with_drives(&case_study(), |d| d.link_damping = 0.2);
    let period = 1.0 / 400.0;
    let motion = Smooth::case_study(10.0, period, gear_ratios(&model));
    let initial = at_rest(&model, &Q_A);
    let s = settings(base, 10.0, 2.0);
    let position = run(&model, Command::MotorPosition(&motion), &initial, &s);
    let link = Sampled::hermite(
        "link",
        period,
        position.record.q.clone(),
        position.record.qd.clone(),
    )
    .unwrap();
    let torque = TorqueForMotion {
        motion: &motion,
        link,
        drives: model.drives().to_vec(),
    };
    let driven = run(&model, Command::MotorTorque(&torque), &initial, &s);
    let dq = (&driven.record.q - &position.record.q).abs().max();
    let dqm = (&driven.record.q_m - &position.record.q_m).abs().max();
    assert!(dq < 1e-8, "{base}: link deviation {dq:e}");
    assert!(dqm < 1e-6, "{base}: motor deviation {dqm:e}");
}

#[test]
fn torque_drive_reproduces_the_position_drive_on_a_fixed_base() {
    torque_drive_reproduces_the_position_drive(BaseMode::Fixed);
}

#[test]
fn torque_drive_reproduces_the_position_drive_on_a_free_base() {
    torque_drive_reproduces_the_position_drive(BaseMode::Free);
}

/// A 4 s naive motion (linear hold) of the case study from q_a, on `base`.
fn naive_run(model: &Model, base: BaseMode) -> Run {
    let period = 1.0 / 400.0;
    let motion = Smooth::case_study(4.0, period, gear_ratios(model));
    let command = Sampled::new("naive", period, motion.samples(), Hold::Linear).unwrap();
    run(
        model,
        Command::MotorPosition(&command),
        &at_rest(model, &Q_A),
        &settings(base, 4.0, 0.0),
    )
}

#[test]
fn controlled_base_moves_like_a_fixed_one() {
    let model = case_study();
    let fixed = naive_run(&model, BaseMode::Fixed);
    let held = naive_run(&model, BaseMode::Controlled);
    assert_eq!(fixed.record.q, held.record.q);
}

#[test]
fn controlled_base_wrench_is_the_momentum_rate() {
    let model = case_study();
    let period = 1.0 / 400.0;
    let held = naive_run(&model, BaseMode::Controlled);
    // f_b = dh/dt with h the momentum of the arm in B (the base is still): central differences
    let mut ws = flextraj::dynamics::Workspace::new(&model);
    let rec = &held.record;
    let h = |j: usize, ws: &mut flextraj::dynamics::Workspace| {
        momentum(
            &model,
            ws,
            rec.q.column(j).as_slice(),
            rec.qd.column(j).as_slice(),
            &Motion::zero(),
        )
        .unwrap()
        .to_vector()
    };
    let peak = rec
        .hold_wrench
        .iter()
        .map(|f| f.abs().max())
        .fold(0.0, f64::max);
    let mut worst = 0.0_f64;
    for j in 1..rec.len() - 1 {
        let rate = (h(j + 1, &mut ws) - h(j - 1, &mut ws)) / (2.0 * period);
        worst = worst.max((rate - rec.hold_wrench[j]).abs().max());
    }
    assert!(peak > 1.0, "the arm moved: peak wrench {peak}");
    assert!(
        worst < 1e-3 * peak,
        "largest mismatch {worst:e} N/N·m of peak {peak:e}"
    );
}

#[test]
fn a_very_heavy_free_base_behaves_like_a_fixed_one() {
    let mut spec = case_study().into_spec();
    let inertia = spec.base.inertia;
    spec.base.inertia = Inertia::from_com(
        inertia.mass() * 1e9,
        inertia.com(),
        inertia.inertia_com() * 1e9,
    );
    let model = Model::new(spec).unwrap();
    let period = 1.0 / 400.0;
    let command = Sampled::new(
        "naive",
        period,
        Smooth::case_study(4.0, period, gear_ratios(&model)).samples(),
        Hold::Zoh,
    )
    .unwrap();
    let initial = at_rest(&model, &Q_A);
    let fixed = run(
        &model,
        Command::MotorPosition(&command),
        &initial,
        &settings(BaseMode::Fixed, 4.0, 1.0),
    );
    let free = run(
        &model,
        Command::MotorPosition(&command),
        &initial,
        &settings(BaseMode::Free, 4.0, 1.0),
    );
    let dq = (&fixed.record.q - &free.record.q).abs().max();
    assert!(dq < 1e-7, "deviation {dq:e}");
    let swing = (fixed.record.q.column(0) - fixed.record.q.column(fixed.record.len() - 1))
        .abs()
        .max();
    assert!(swing > 0.1);
}
