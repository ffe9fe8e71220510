//! The choice of hold instant on a single elastic joint simulated exactly: a rigid link on the
//! case-study spring under the held motor command, propagated by matrix exponentials. The start
//! of the interval lags by h/2, the midpoint droops, the average doubles that droop, the
//! compensated midpoint removes it (without link damping; with it, the damper's ripple
//! remains); the naive command N q_d is far worse; none excites the link after the motion.
//!
//! `cargo test --test motor_hold_instants -- --nocapture` prints the measured errors quoted in
//! the docs of `flextraj::motor`.

mod common;

use common::models::shoulder;
use common::motor::H;
use common::signals::Smoothstep;
use flextraj::dynamics::Drive;
use flextraj::motor::{naive_command, Demand, HoldInstant, MotorInversion};
use nalgebra::{Matrix3, Vector3};

/// The link J q̈ = K (q_m/N − q) + b_l (q̇_m/N − q̇) under a piecewise-constant q_m, propagated
/// exactly: within an interval q̇_m = 0 and the augmented state [q, q̇, 1] evolves by a matrix
/// exponential; a step Δc of the command at a sample gives the damper impulse b_l Δc/N.
struct ElasticLink {
    j: f64,
    drive: Drive,
}

impl ElasticLink {
    fn propagator(&self, c: f64, dt: f64) -> Matrix3<f64> {
        let (k, n, b) = (
            self.drive.stiffness,
            self.drive.gear_ratio,
            self.drive.link_damping,
        );
        let m = Matrix3::new(
            0.0,
            1.0,
            0.0,
            -k / self.j,
            -b / self.j,
            k * c / (n * self.j),
            0.0,
            0.0,
            0.0,
        );
        (m * dt).exp()
    }

    /// Link error q − q_d: max during [0, T_f] (checked at `probes` points per interval) and the
    /// max after T_f + 0.5 s over `tail` seconds, for the held commands `held` (from t = 0).
    fn errors(
        &self,
        held: &[f64],
        q0: f64,
        desired: &Smoothstep,
        probes: usize,
        tail: f64,
    ) -> (f64, f64) {
        let mut state = Vector3::new(q0, 0.0, 1.0);
        let mut previous = held[0];
        let (mut during, mut after) = (0.0f64, 0.0f64);
        let steps = held.len() + (tail / H).ceil() as usize;
        for k in 0..steps {
            let c = *held.get(k).unwrap_or(held.last().unwrap());
            state[1] += self.drive.link_damping * (c - previous) / (self.drive.gear_ratio * self.j);
            previous = c;
            let t0 = k as f64 * H;
            for p in 1..=probes {
                let dt = H * p as f64 / probes as f64;
                let q = (self.propagator(c, dt) * state)[0];
                let e = (q - desired.jet(t0 + dt)[0]).abs();
                assert!(e.is_finite(), "link error {e} at t = {}", t0 + dt);
                if t0 + dt <= desired.duration {
                    during = during.max(e);
                } else if t0 + dt >= desired.duration + 0.5 {
                    after = after.max(e);
                }
            }
            state = self.propagator(c, H) * state;
        }
        (during, after)
    }
}

/// Each hold instant against the exact response of a single elastic joint with link damping
/// `b_l` (predictions of the module docs of `flextraj::motor`).
fn hold_instants_on_a_single_elastic_joint(b_l: f64) {
    let desired = Smoothstep {
        delta: 0.5,
        duration: 4.0,
    };
    let steps = (desired.duration / H).round() as usize + 1;
    let speed_max = (0..steps)
        .map(|k| desired.jet(k as f64 * H)[1].abs())
        .fold(0.0, f64::max);
    let link = ElasticLink {
        j: 50.0,
        drive: shoulder(b_l),
    };
    let drive = link.drive;
    let demand = |t: f64| -> Demand {
        let q = desired.jet(t);
        [
            link.j * q[2] + drive.stiffness * q[0] + b_l * q[1],
            link.j * q[3] + drive.stiffness * q[1] + b_l * q[2],
            link.j * q[4] + drive.stiffness * q[2] + b_l * q[3],
        ]
    };
    let mut errors = Vec::new();
    for instant in [
        HoldInstant::Start,
        HoldInstant::Midpoint,
        HoldInstant::Average,
        HoldInstant::CompensatedMidpoint,
    ] {
        let mut inv = MotorInversion::new(&[drive], H, instant).unwrap();
        let mut motor = [[0.0; 3]];
        let mut held = Vec::with_capacity(steps);
        inv.start(&[demand(0.0)], &mut motor).unwrap();
        for k in 1..steps + 400 {
            let mut h = [0.0];
            inv.advance(&[demand(k as f64 * H)], &mut motor, &mut h)
                .unwrap();
            held.push(h[0]);
        }
        errors.push(link.errors(&held, 0.0, &desired, 2, 2.0));
    }
    let naive: Vec<f64> = (0..steps + 400)
        .map(|k| naive_command(&drive, &[desired.jet((k as f64 + 0.5) * H)[0], 0.0, 0.0])[0])
        .collect();
    let (naive_during, naive_after) = link.errors(&naive, 0.0, &desired, 2, 2.0);
    println!("b_l = {b_l}: naive {naive_during:.3e} / {naive_after:.3e}");
    for (name, (during, after)) in ["start", "midpoint", "average", "compensated"]
        .iter()
        .zip(&errors)
    {
        println!("b_l = {b_l}: {name:12} during {during:.3e}, after {after:.3e}");
    }
    let [start, mid, avg, comp] = [errors[0].0, errors[1].0, errors[2].0, errors[3].0];
    // Predictions of the module docs: the start lags by h/2, the average doubles the
    // midpoint's droop, the compensated midpoint removes it.
    let lag = 0.5 * H * speed_max;
    assert!(
        (0.8..1.2).contains(&(start / lag)),
        "start error {start} vs (h/2) max|q̇| {lag}"
    );
    assert!(mid < start / 100.0);
    assert!(
        (1.6..2.4).contains(&(avg / mid)),
        "average {avg} vs midpoint {mid}"
    );
    if b_l == 0.0 {
        assert!(comp < mid / 1000.0, "compensated {comp} vs midpoint {mid}");
    } else {
        // With link damping each step of the held command kicks the link through the
        // damper: a ripple of (b_l/J) |q̇_d| h²/16 that no sampling instant removes.
        let ripple = b_l / link.j * speed_max * H * H / 16.0;
        assert!(
            (0.5..2.0).contains(&(comp / ripple)),
            "compensated {comp} vs ripple {ripple}"
        );
        assert!(comp < mid / 3.0);
    }
    assert!(
        naive_during > 30.0 * start,
        "naive {naive_during} vs start {start}"
    );
    // No choice excites the link's resonance: after the motion it rests to rounding.
    for (_, after) in &errors {
        assert!(*after < 1e-11, "residual vibration {after}");
    }
}

#[test]
fn hold_instants_on_a_single_elastic_joint_without_link_damping() {
    hold_instants_on_a_single_elastic_joint(0.0);
}

#[test]
fn hold_instants_on_a_single_elastic_joint_with_link_damping() {
    hold_instants_on_a_single_elastic_joint(5.0);
}
