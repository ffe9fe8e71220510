//! The minimum-time optimisation of η (eq. 19) on the three cases of section 6.1: every limit
//! holds by a dense check that does not use the optimiser's peak search, the result is a local
//! optimum and no random η beats it, the plan's discrete motor torque holds too, and invalid or
//! infeasible problems are clear errors.
//!
//! Random cases: `FLEXTRAJ_STRESS_CASES` (default 6) sets how many random η each case is
//! compared with; `FLEXTRAJ_STRESS_CASES=200 cargo test --release --test optimize` runs many.

mod common;

use common::optimize::Case;
use common::{edited, stress_cases};
use flextraj::feedforward::Instant;
use flextraj::optimize::constraints::{Constraints, Quantity};
use flextraj::optimize::scaling::scaled;
use flextraj::optimize::{optimize, OptimizeError, Problem, Settings, Solution};
use flextraj::plan::{peaks, PeakScratch};
use flextraj::profile::{Kind, Limits, Profile};
use flextraj::scenario::{BaseMode, Scenario};
use rand::{Rng, SeedableRng};

impl Case {
    fn solve(&self) -> Solution {
        optimize(&self.problem(), &Settings::default(), &mut |_| {}).expect("optimisation")
    }

    /// The worst ratio of every limited channel over a dense grid of each profile segment
    /// (10 kHz, at least 64 points, both ends of every segment), from the feedforward directly.
    fn dense_worst(&self, profile: &Profile) -> (f64, String) {
        let n = self.ff.dof();
        let mut scratch = self.ff.scratch();
        let mut at = Instant::new(n);
        let mut worst = (0.0, String::new());
        for seg in profile.segments().iter().filter(|s| s.duration > 0.0) {
            let pts = ((seg.duration * 1e4).ceil() as usize).max(64);
            for k in 0..=pts {
                let tau = seg.duration * k as f64 / pts as f64;
                self.ff.eval(&seg.state_at(tau), &mut scratch, &mut at);
                let values = at.tau_m.iter().chain(at.q.order(1)).chain(
                    at.f_b
                        .iter()
                        .take(self.constraints.channels().len() - 2 * n),
                );
                for (y, ch) in values.zip(self.constraints.channels()) {
                    let r = y.abs() / ch.limit;
                    if r > worst.0 {
                        worst = (
                            r,
                            format!("{:?} {} at t = {}", ch.quantity, ch.name, seg.t0 + tau),
                        );
                    }
                }
            }
        }
        worst
    }

    /// The shortest T_f of the motions along η's shape, by bisection on the scale with the
    /// exact continuous-time peaks (no part of the optimiser involved).
    fn shortest_along(&self, eta: Limits, reference: f64, ps: &mut PeakScratch) -> f64 {
        let kind = Kind::Recursive;
        let base = scaled(
            eta,
            Profile::new(kind, eta, 1.0).unwrap().duration() / reference,
        );
        let ratio = |c: f64, ps: &mut PeakScratch| {
            let p = Profile::new(kind, scaled(base, c), 1.0).unwrap();
            self.constraints
                .worst_of_peaks(&peaks(&self.ff, &p, ps))
                .ratio
        };
        let (mut lo, mut hi) = (0.5f64.ln(), 2.0f64.ln());
        while ratio(lo.exp(), ps) > 1.0 {
            hi = lo;
            lo -= 1.0;
        }
        while ratio(hi.exp(), ps) <= 1.0 {
            lo = hi;
            hi += 1.0;
        }
        for _ in 0..26 {
            let mid = 0.5 * (lo + hi);
            if ratio(mid.exp(), ps) <= 1.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        reference / lo.exp()
    }
}

fn check_case(file: &str, binding: Quantity) {
    let case = Case::load(file);
    let s = case.solve();
    // Feasible and tight in continuous time, by the dense check.
    let (dense, where_) = case.dense_worst(&s.profile);
    assert!(dense <= 1.0, "{file}: dense ratio {dense} ({where_})");
    assert!(
        dense >= 0.999,
        "{file}: not tight, dense ratio {dense} ({where_})"
    );
    assert!(
        s.worst.ratio <= 1.0 && s.worst.ratio >= 0.9998,
        "{:?}",
        s.worst
    );
    assert_eq!(
        case.constraints.channels()[s.worst.channel].quantity,
        binding,
        "{file}"
    );
    // The plan's discrete motor torque holds the limits too.
    let limits = case.scenario.limits.motor_torque.as_ref().unwrap();
    for row in s.plan.tau_m_discrete.chunks_exact(7) {
        for (tau, limit) in row.iter().zip(limits) {
            assert!(
                tau.abs() <= *limit,
                "{file}: discrete torque {tau} > {limit}"
            );
        }
    }
    // The initial guess is the scenario's, and the result beats it.
    let t0 = Profile::recursive(case.scenario.eta, 1.0)
        .unwrap()
        .duration();
    assert_eq!(s.initial.duration, t0);
    assert!(s.duration < t0);
    assert!((s.gain_percent - 100.0 * (t0 - s.duration) / t0).abs() < 1e-9);

    // Local optimum: each limit of η moved by ±2 %, then rescaled to feasibility.
    let mut ps = PeakScratch::new(&case.ff);
    for k in 0..4 {
        for factor in [1.02, 1.0 / 1.02] {
            let mut eta = s.eta.to_array();
            eta[k] *= factor;
            let t = case.shortest_along(Limits::from(eta), s.duration, &mut ps);
            assert!(
                t >= s.duration * (1.0 - 1e-3),
                "{file}: η[{k}] × {factor} gives T_f {t} < {}",
                s.duration
            );
        }
    }
    // No random η (log-uniform, up to e² from the result in each limit) is shorter by 0.5 %.
    let mut rng = rand::rngs::StdRng::seed_from_u64(20220);
    for _ in 0..stress_cases(6) {
        let eta = s
            .eta
            .to_array()
            .map(|x| x * rng.random_range(-2.0f64..2.0).exp());
        let t = case.shortest_along(Limits::from(eta), s.duration, &mut ps);
        assert!(
            t >= s.duration * (1.0 - 5e-3),
            "{file}: random η {eta:?} gives T_f {t} < {}",
            s.duration
        );
    }
}

#[test]
fn case1_free_base_motor_torque() {
    check_case("case1_free.toml", Quantity::MotorTorque);
}

#[test]
fn case2_free_base_joint_speed() {
    check_case("case2_free_speed.toml", Quantity::JointSpeed);
}

#[test]
fn case3_controlled_base() {
    check_case("case3_controlled.toml", Quantity::MotorTorque);
}

const TORQUE_LIMITS: &str = "motor_torque = [75.0, 75.0, 75.0, 75.0, 50.0, 50.0, 50.0]";

#[test]
fn margin_keeps_the_reserve() {
    let base = Case::load("case1_free.toml").solve();
    let case =
        Case::from(edited(&[(TORQUE_LIMITS, &format!("{TORQUE_LIMITS}\nmargin = 20.0"))]).unwrap());
    let s = case.solve();
    let raw = [75.0, 75.0, 75.0, 75.0, 50.0, 50.0, 50.0];
    for (p, limit) in s.peaks.tau_m.iter().zip(raw) {
        assert!(p.abs <= 0.8 * limit, "{} > 80 % of {limit}", p.abs);
    }
    assert!(s.duration > base.duration);
}

#[test]
fn no_applicable_limit_is_an_error() {
    let none = edited(&[(TORQUE_LIMITS, "")]).unwrap();
    let err = Constraints::new(&none.limits, &none.joint_names, BaseMode::Free).unwrap_err();
    assert!(
        matches!(err, OptimizeError::NothingToOptimise { .. }),
        "{err}"
    );
    // Base-wrench limits do not apply to a free base.
    let base_only = edited(&[(TORQUE_LIMITS, "base_force = 200.0")]).unwrap();
    let err =
        Constraints::new(&base_only.limits, &base_only.joint_names, BaseMode::Free).unwrap_err();
    assert!(
        err.to_string().contains("no limit applies to a free base"),
        "{err}"
    );
    // They do to a controlled one.
    assert!(Constraints::new(
        &base_only.limits,
        &base_only.joint_names,
        BaseMode::Controlled
    )
    .is_ok());
}

#[test]
fn zero_or_negative_limit_is_an_error() {
    let s = Scenario::load(None).unwrap();
    for bad in [0.0, -3.0, f64::NAN] {
        let mut limits = s.limits.clone();
        limits.joint_speed = Some(vec![0.1, 0.1, bad, 0.1, 0.1, 0.1, 0.1]);
        let err = Constraints::new(&limits, &s.joint_names, BaseMode::Free).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("left_e0") && text.contains("joint speed"),
            "{text}"
        );
    }
    let mut limits = s.limits.clone();
    limits.motor_torque = Some(vec![75.0; 3]);
    let err = Constraints::new(&limits, &s.joint_names, BaseMode::Free).unwrap_err();
    assert!(err.to_string().contains("7 values"), "{err}");
}

#[test]
fn gravity_above_a_limit_is_infeasible_and_says_what_binds() {
    // A fixed base on the ground: holding the 2200 kg payload takes far more than 75 N·m.
    let scenario = edited(&[
        ("gravity = [0.0, 0.0, 0.0]", "gravity = [0.0, 0.0, -9.81]"),
        ("mode = \"free\"", "mode = \"fixed\""),
    ])
    .unwrap();
    let case = Case::from(scenario);
    let problem = Problem {
        feedforward: &case.ff,
        constraints: &case.constraints,
        initial: case.scenario.eta,
    };
    let err = optimize(&problem, &Settings::default(), &mut |_| {}).unwrap_err();
    let OptimizeError::Infeasible {
        quantity, percent, ..
    } = &err
    else {
        panic!("expected Infeasible, got {err}");
    };
    assert_eq!(*quantity, "motor_torque");
    assert!(*percent > 100.0);
    assert!(
        err.to_string().contains("no time law can satisfy it"),
        "{err}"
    );
}
