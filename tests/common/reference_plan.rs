//! The sampling loop the planner ran before it was streamlined, kept as the definition of what
//! `plan::sample` computes (`tests/plan_reference.rs`) and as the previous implementation the
//! plan benchmark runs beside it (`benches/feedforward.rs`): the time law looked up per instant
//! with `Profile::eval`, the feedforward through `Feedforward::eval_demand_at`, the motor through
//! `MotorInversion::advance` and `DiscreteTorque::advance`.
#![allow(dead_code)]

use flextraj::feedforward::{Feedforward, Instant};
use flextraj::motor::{motor_torque, DiscreteTorque, HoldInstant, LinkHold, MotorInversion};
use flextraj::profile::Profile;
use flextraj::scenario::BaseMode;

/// How close every motor must be to its final angle (rad) and the longest settling (s): the
/// planner's constants.
const SETTLE_TOL: f64 = 1e-9;
const MAX_SETTLE_S: f64 = 60.0;

/// The columns of the reference loop, in the layout of [`Plan`].
#[derive(Default)]
pub struct Columns {
    pub t: Vec<f64>,
    pub lambda: Vec<f64>,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub q_m: Vec<f64>,
    pub tau_m: Vec<f64>,
    pub tau_m_discrete: Vec<f64>,
    pub f_b: Vec<f64>,
    pub q_m_naive: Vec<f64>,
}

pub fn reference(ff: &Feedforward, profile: &Profile, rate: f64) -> Columns {
    let n = ff.dof();
    let h = 1.0 / rate;
    let count = (profile.duration() * rate).ceil() as usize + 1;
    let mut s = ff.scratch();
    let mut at = Instant::new(n);
    let controlled = ff.base_mode() == BaseMode::Controlled;
    let mut inversion =
        MotorInversion::new(ff.drives(), h, HoldInstant::CompensatedMidpoint).unwrap();
    let mut discrete = ff
        .drives()
        .iter()
        .all(|d| d.motor_inertia > 0.0)
        .then(|| DiscreteTorque::new(ff.drives(), h, LinkHold::Linear).unwrap());
    let mut c = Columns::default();
    let (mut motor, mut link) = (vec![[0.0; 3]; n], vec![[0.0; 2]; n]);
    let (mut held, mut tau_d) = (vec![0.0; n], vec![0.0; n]);
    let (mut last, mut k) = (count, 0);
    loop {
        let t = k as f64 * h;
        ff.eval_demand_at(t, &profile.eval(t), &mut s, &mut at);
        for (l, (q, qd)) in link.iter_mut().zip(at.q.order(0).iter().zip(at.q.order(1))) {
            *l = [*q, *qd];
        }
        if k == 0 {
            inversion.start(&at.demand, &mut motor).unwrap();
            if let Some(d) = discrete.as_mut() {
                d.start(&motor, &link).unwrap();
            }
        } else {
            inversion
                .advance(&at.demand, &mut motor, &mut held)
                .unwrap();
            c.q_m.extend_from_slice(&held);
            if let Some(d) = discrete.as_mut() {
                d.advance(&motor, &link, &mut tau_d).unwrap();
                c.tau_m_discrete.extend_from_slice(&tau_d);
            }
        }
        if k == last {
            let settled = inversion
                .joints()
                .iter()
                .zip(motor.iter().zip(&at.demand))
                .all(|(j, (m, d))| j.settling_time(m, d[0], SETTLE_TOL) == 0.0);
            if settled || (k - count) as f64 * h >= MAX_SETTLE_S {
                break;
            }
            last += 1;
        }
        c.t.push(t);
        c.lambda.push(at.lambda[0]);
        c.q.extend_from_slice(at.q.order(0));
        c.qd.extend_from_slice(at.q.order(1));
        for (q, d) in at.q.order(0).iter().zip(ff.drives()) {
            c.q_m_naive.push(d.gear_ratio * q);
        }
        for (d, (m, l)) in ff.drives().iter().zip(motor.iter().zip(&link)) {
            c.tau_m.push(motor_torque(d, m, l));
        }
        if controlled {
            c.f_b.extend_from_slice(&at.f_b);
        }
        k += 1;
    }
    c
}
