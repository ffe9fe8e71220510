//! `flextraj inspect` end to end: keys, shapes, consistency between the outputs, and errors.

use serde_json::Value;
use std::process::Command;

fn inspect(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_flextraj"))
        .arg("inspect")
        .args(args)
        .output()
        .expect("run flextraj");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn mat_of(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(vec_of).collect()
}

#[test]
fn outputs_are_consistent_with_each_other() {
    let q = "0,-0.6,0,1.2,0,0.6,0";
    let qd = "0.05,-0.02,0.03,0.01,-0.04,0.02,0.06";
    let qdd = "0.01,0.02,-0.01,0.03,0.02,-0.02,0.01";
    let (code, stdout, stderr) =
        inspect(&["--q", q, "--qd", qd, "--qdd", qdd, "--tau", "1,2,3,4,5,6,7"]);
    assert_eq!(code, 0, "{stderr}");
    let j: Value = serde_json::from_str(&stdout).unwrap();
    for key in [
        "mass_matrix",
        "bias",
        "tau",
        "floating_mass_matrix",
        "hold_wrench",
        "free_base_acc",
        "free_qdd",
        "free_tau_zero_momentum",
        "free_base_twist_zero_momentum",
        "free_base_acc_zero_momentum",
        "momentum",
        "kinetic_energy",
    ] {
        assert!(j.get(key).is_some(), "missing key {key}");
    }
    let m = mat_of(&j["mass_matrix"]);
    let mf = mat_of(&j["floating_mass_matrix"]);
    assert_eq!((m.len(), mf.len()), (7, 13));
    // The arm block of the floating mass matrix is the fixed-base mass matrix.
    for r in 0..7 {
        for c in 0..7 {
            let (a, b) = (m[r][c], mf[6 + r][6 + c]);
            assert!(
                (a - b).abs() <= 1e-9 * a.abs().max(1.0),
                "M[{r}][{c}] {a} vs {b}"
            );
        }
    }
    // tau = M qdd + bias.
    let qddv: Vec<f64> = qdd.split(',').map(|s| s.parse().unwrap()).collect();
    let (tau, bias) = (vec_of(&j["tau"]), vec_of(&j["bias"]));
    for r in 0..7 {
        let mq: f64 = (0..7).map(|c| m[r][c] * qddv[c]).sum();
        assert!(
            (tau[r] - mq - bias[r]).abs() <= 1e-8 * tau[r].abs().max(1.0),
            "tau[{r}]"
        );
    }
    assert!(j["kinetic_energy"].as_f64().unwrap() > 0.0);
}

#[test]
fn bad_vectors_give_clear_errors_and_exit_1() {
    for (args, needle) in [
        (vec!["--q", "1,2"], "expected 7"),
        (vec!["--qd", "0,0,0,x,0,0,0"], "entry 3"),
        (vec!["--base-twist", "0,0,0"], "expected 6"),
        (vec!["--tau", "0,0,0,NaN,0,0,0"], "finite"),
        (vec!["no/such/scenario.toml"], "no/such/scenario.toml"),
    ] {
        let (code, _, stderr) = inspect(&args);
        assert_eq!(code, 1, "{args:?}: {stderr}");
        assert!(
            stderr.contains(needle),
            "{args:?}: '{stderr}' should contain '{needle}'"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}
