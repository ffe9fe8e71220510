//! `flextraj optimize --path free` around a keep-out, end to end: `plan` refuses the shipped
//! scenarios/case1_keepout.toml (its straight path sweeps the payload through the sphere), the
//! optimiser's folder holds a path that clears it (summary.json: the clearance of the start and
//! of the result, the binding limits with channel, joint and λ), and `plan` accepts the
//! folder's scenario along the folder's time law and reproduces its trajectory.

mod common;

use common::{flextraj, Scratch};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn scenario_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

fn json(file: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn the_free_path_passes_around_the_keep_out_that_plan_refuses() {
    let scratch = Scratch::new("keepout", "cli");
    let case = scenario_path("case1_keepout.toml");
    let refused = scratch.0.join("refused");
    let o = flextraj(&["plan", s(&case), "--out", s(&refused)]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("'payload' and 'antenna' collide") && e.contains("λ ="),
        "{e}"
    );
    assert!(!refused.exists(), "no folder for a refused plan");

    let opt = scratch.0.join("opt");
    let o = flextraj(&[
        "optimize",
        s(&case),
        "--time-law",
        "free",
        "--path",
        "free",
        "--intervals",
        "60",
        "--path-evaluations",
        "4",
        "--out",
        s(&opt),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("closest checked pair") && e.contains("(start path -0.09"),
        "{e}"
    );
    let summary = json(&opt.join("summary.json"));
    let c = &summary["clearance"];
    assert_eq!(c["checked"], true);
    // The start path: the payload inside the antenna's clearance, the closest checked pair.
    assert!(c["start_margin"].as_f64().unwrap() < 0.0);
    let first = &c["start"]["pairs"][0];
    assert_eq!(
        (first["a"].as_str(), first["b"].as_str()),
        (Some("payload"), Some("antenna"))
    );
    assert!(first["t"].as_f64().unwrap() > 0.0);
    // The result: every checked pair beyond its clearance, the antenna's too.
    let after = c["result_margin"].as_f64().unwrap();
    assert!(after >= 0.0, "{after}");
    assert_eq!(c["binds"], after < 0.01);
    let antenna = c["result"]["pairs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["b"] == "antenna")
        .expect("payload–antenna measured");
    assert!(antenna["distance"].as_f64().unwrap() >= 0.05, "{antenna}");
    assert!(summary["search"]["phase1_steps"].as_u64().unwrap() > 0);
    for b in summary["binding"].as_array().unwrap() {
        assert!(b["constraint"].is_string() && b["name"].is_string(), "{b}");
        assert!((0.0..=1.0).contains(&b["lambda"].as_f64().unwrap()), "{b}");
    }

    // The folder's scenario holds the path: `plan` along the folder's law checks its
    // clearance (no error) and gives the same trajectory.
    let again = scratch.0.join("again");
    let o = flextraj(&[
        "plan",
        s(&opt.join("scenario.toml")),
        "--time-law",
        s(&opt.join("timelaw.json")),
        "--out",
        s(&again),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read_to_string(again.join("trajectory.csv")).unwrap(),
        std::fs::read_to_string(opt.join("trajectory.csv")).unwrap()
    );
    let planned = json(&again.join("summary.json"));
    let text = planned.to_string();
    assert!(
        text.contains("antenna"),
        "the plan reports the keep-out's clearance"
    );
}
