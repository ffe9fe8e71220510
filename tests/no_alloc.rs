//! No allocation in the hot loops: a simulator run allocates the same number of times whatever
//! its length (its buffers are sized once, up front), and the motor inversion, the discrete
//! motor torque, path evaluation and the desired trajectory allocate nothing per sample.
//!
//! The test binary counts each thread's allocations with the global allocator of
//! `common/counting.rs`; the other test binaries keep the system allocator.

mod common;
#[path = "common/counting.rs"]
mod counting;

use common::models::shoulder;
use common::motor::H;
use common::signals::Smooth;
use common::sim::{at_rest, gear_ratios, settings};
use common::{case_study, Q_A, Q_B};
use counting::allocations_in;
use flextraj::motor::{motor_torque, DiscreteTorque, HoldInstant, LinkHold, MotorInversion};
use flextraj::path::{Jet, JointLine, Knots, Path, QuinticSpline};
use flextraj::scenario::BaseMode;
use flextraj::sim::{Command, Hold, Sampled, Simulator};
use flextraj::trajectory::desired;

#[test]
fn stepping_does_not_allocate() {
    let model = case_study();
    let period = 1.0 / 400.0;
    let command = Sampled::new(
        "naive",
        period,
        Smooth::case_study(1.0, period, gear_ratios(&model)).samples(),
        Hold::Cubic,
    )
    .unwrap();
    let initial = at_rest(&model, &Q_A);
    for base in [BaseMode::Fixed, BaseMode::Controlled, BaseMode::Free] {
        let mut sim = Simulator::new(&model);
        let mut count = |settle: f64| {
            allocations_in(|| {
                let r = sim
                    .run(
                        Command::MotorPosition(&command),
                        &initial,
                        &settings(base, 0.5, settle),
                        &mut |_| {},
                    )
                    .unwrap();
                drop(r);
            })
        };
        let short = count(0.0);
        let long = count(0.5);
        assert_eq!(
            short, long,
            "{base}: {short} allocations for 200 intervals, {long} for 400"
        );
    }
}

#[test]
fn motor_hot_loops_do_not_allocate() {
    let line = JointLine::new(&Q_A, &Q_B).unwrap();
    let spline = QuinticSpline::new(
        &[Q_A.to_vec(), vec![0.3; 7], Q_B.to_vec()],
        Knots::ChordLength,
    )
    .unwrap();
    let drives = [shoulder(0.0), shoulder(2.0), shoulder(0.0)];
    let mut inversion = MotorInversion::new(&drives, H, HoldInstant::CompensatedMidpoint).unwrap();
    let mut discrete = DiscreteTorque::new(&drives, H, LinkHold::Linear).unwrap();
    let (mut scratch, mut q) = (Jet::new(7), Jet::new(7));
    let (mut motor, mut held, mut tau) = ([[0.0; 3]; 3], [0.0; 3], [0.0; 3]);
    let mut sum = 0.0;
    let count = allocations_in(|| {
        inversion.start(&[[1.0, 0.0, 0.0]; 3], &mut motor).unwrap();
        discrete.start(&motor, &[[0.0; 2]; 3]).unwrap();
        for k in 0..1000 {
            let lambda = k as f64 / 1000.0;
            let paths: [&dyn Path; 2] = [&line, &spline];
            for path in paths {
                desired(path, &[lambda, 0.1, 0.01, 0.0, 0.0], &mut scratch, &mut q);
            }
            let demand = [[1.0 + lambda, 0.1, 0.0]; 3];
            inversion.advance(&demand, &mut motor, &mut held).unwrap();
            discrete
                .advance(&motor, &[[lambda, 0.1]; 3], &mut tau)
                .unwrap();
            sum += motor_torque(&drives[0], &motor[0], &[lambda, 0.1])
                + held[1]
                + tau[2]
                + q.order(4)[3];
        }
    });
    assert!(sum.is_finite());
    assert_eq!(count, 0, "allocations in the hot loops");
    // The counter does see allocations.
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1.0; 4]))) >= 1);
}

/// A plan allocates its columns once, sized before the loop: the same number of allocations
/// for a plan twice as long, on every base (so none per sample).
#[test]
fn sampling_a_plan_allocates_the_same_whatever_its_length() {
    use flextraj::feedforward::Feedforward;
    use flextraj::optimize::scaling::scaled;
    use flextraj::plan::sample;
    use flextraj::profile::Profile;
    use flextraj::scenario::Scenario;
    let s = Scenario::load(None).unwrap();
    let fast = Profile::recursive(scaled(s.eta, 4.0), 1.0).unwrap();
    let slow = Profile::recursive(scaled(s.eta, 2.0), 1.0).unwrap();
    for mode in [BaseMode::Fixed, BaseMode::Controlled, BaseMode::Free] {
        let ff = Feedforward::new(&s.model, &s.path, mode).unwrap();
        let count = |p: &Profile| allocations_in(|| drop(sample(&ff, p, 400.0).unwrap()));
        let (short, long) = (count(&fast), count(&slow));
        assert_eq!(
            short, long,
            "{mode}: {short} allocations for a plan, {long} for one twice as long"
        );
    }
}

/// The optimiser's per-candidate work allocates nothing once its workspaces exist: the
/// feedforward at one instant, the fast peak estimate of a whole candidate (after a first call
/// on the longest candidate has sized its grid).
#[test]
fn evaluating_a_candidate_does_not_allocate() {
    use flextraj::feedforward::{Feedforward, Instant};
    use flextraj::optimize::constraints::Constraints;
    use flextraj::optimize::scaling::scaled;
    use flextraj::optimize::surrogate::{GridDensity, GridPeaks};
    use flextraj::profile::Profile;
    use flextraj::scenario::Scenario;
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    for case in ["case1_free.toml", "case3_controlled.toml"] {
        let s = Scenario::load(Some(&file.join(case))).unwrap();
        let ff = Feedforward::new(&s.model, &s.path, s.base_mode).unwrap();
        let constraints = Constraints::new(&s.limits, &s.joint_names, s.base_mode).unwrap();
        let mut grid = GridPeaks::new(&ff, &constraints, GridDensity::default());
        let candidates: Vec<Profile> = [1.0, 1.7, 2.9]
            .iter()
            .map(|&c| Profile::recursive(scaled(s.eta, c), 1.0).unwrap())
            .collect();
        grid.worst(&ff, &constraints, &candidates[0]);
        let (mut scratch, mut at) = (ff.scratch(), Instant::new(ff.dof()));
        let mut sum = 0.0;
        let count = allocations_in(|| {
            for p in &candidates {
                sum += grid.worst(&ff, &constraints, p).ratio;
                for k in 0..=100 {
                    let t = p.duration() * k as f64 / 100.0;
                    ff.eval_at(t, &p.eval(t), &mut scratch, &mut at);
                    sum += at.tau_m[0];
                }
            }
        });
        assert!(sum.is_finite());
        assert_eq!(count, 0, "{case}: allocations per candidate");
    }
}
