use flextraj::dynamics::Workspace;
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::sim::coupled::*;
use flextraj::sim::design::JointPlant;
use flextraj::sim::joint_space_inertia;
use flextraj::study::{self, PlanOptions};

#[test]
fn proto() {
    let scenario = Scenario::load(None).unwrap();
    let plan = study::plan(&scenario, &PlanOptions::default()).unwrap().plan;
    let model = &scenario.model;
    let n = model.dof();
    let mut ws = Workspace::new(model);
    let rows = plan.t.len();
    println!("base {:?} period {}", plan.base_mode, plan.period());
    for &r in &[0, rows / 2, rows - 1] {
        let q = &plan.q[r * n..(r + 1) * n];
        let m = joint_space_inertia(model, &mut ws, q, plan.base_mode).unwrap();
        let joints: Vec<JointPlant> = model.drives().iter().map(|d| JointPlant {
            stiffness: d.stiffness, link_damping: d.link_damping, gear: d.gear_ratio,
            motor_inertia: d.motor_inertia, motor_damping: d.motor_damping, inertia: 0.0 }).collect();
        for eps in [1e-3, 4e-3, 1.6e-2, 6.4e-2] {
            let k = lqr_coupled(&joints, &m, plan.period(), &vec![eps; n], model.motor_torque_limit());
            match k {
                None => println!("row {r} eps {eps}: no dare"),
                Some(k) => {
                    let rr: Vec<f64> = [1.0, 0.5, 2.0].iter().map(|&a| radius(&joints, &m, plan.period(), &k, a, false)).collect();
                    let re: Vec<f64> = [1.0, 0.5, 2.0].iter().map(|&a| radius(&joints, &m, plan.period(), &k, a, true)).collect();
                    println!("row {r} eps {eps}: backdiff {rr:?} exact {re:?} |K| {:e}", k.norm());
                }
            }
        }
    }
}
