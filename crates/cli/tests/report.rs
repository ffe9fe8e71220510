//! End-to-end tests of `flextraj report` on the built-in case study: a plan folder, a compare
//! folder (`--settle 5`) and one of its simulate folders. Every expected figure must exist as a
//! PNG whose IHDR size and an SVG whose `width`/`height` are the size the figure builder gives
//! for the case study's shape (7 joints, 4 runs), and `report.html` must refer to no external
//! resource.

mod common;

use common::flextraj;
use common::Scratch;
use flextraj::plot::figures::{self, Curve, Traces};
use flextraj::plot::Figure;
use std::path::Path;

const JOINTS: [&str; 7] = [
    "left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2",
];

fn ok(args: &[&str]) {
    let out = flextraj(args);
    assert!(
        out.status.success(),
        "flextraj {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Width and height from the IHDR chunk, after checking the PNG signature.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(bytes.len() > 33, "too short for a PNG");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR", "first chunk");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

/// `width` and `height` attributes of the root `<svg>` element.
fn svg_size(text: &str) -> (u32, u32) {
    let start = text.find("<svg").expect("an <svg> element");
    let tag = &text[start..start + text[start..].find('>').expect("a closed tag")];
    let attr = |name: &str| -> u32 {
        let key = format!(" {name}=\"");
        let at = tag
            .find(&key)
            .unwrap_or_else(|| panic!("no {name} in {tag}"))
            + key.len();
        let value = &tag[at..at + tag[at..].find('"').expect("a closing quote")];
        value
            .trim_end_matches("px")
            .parse()
            .expect("an integer size")
    };
    assert!(text.trim_end().ends_with("</svg>"), "a complete SVG");
    (attr("width"), attr("height"))
}

/// Sizes the plot builders give to figures of the case study's shape.
fn expected_sizes(runs_in_tracking: usize) -> Vec<(&'static str, (u32, u32))> {
    let t = [0.0, 1.0];
    let ch = vec![vec![0.0, 1.0]; 7];
    let tr = Traces {
        label: "x",
        t: &t,
        channels: &ch,
    };
    let size = |f: Figure| (f.width, f.height);
    let grid = size(figures::joint_angles(&JOINTS, &tr, &[tr, tr], None).unwrap());
    let runs = vec![tr; runs_in_tracking];
    let lim = [1.0; 7];
    vec![
        ("joint-angles", grid),
        (
            "tracking-error",
            size(figures::tracking_error(&JOINTS, &runs, None).unwrap()),
        ),
        (
            "motor-torques",
            size(figures::motor_torques(&JOINTS, &tr, &lim).unwrap()),
        ),
        (
            "joint-speeds",
            size(figures::joint_speeds(&JOINTS, &tr, None).unwrap()),
        ),
        (
            "profile",
            size(figures::profile(&t, [&t, &t, &t, &t, &t], None).unwrap()),
        ),
        (
            "spectrum",
            size(
                figures::spectrum(
                    &[Curve {
                        label: "x",
                        x: &[1.0, 2.0],
                        y: &[1.0, 0.5],
                    }],
                    &[1.0],
                )
                .unwrap(),
            ),
        ),
        // The start and end poses of the 3D view (src/report/view3d/picture.rs).
        ("bodies", (1200, 600)),
    ]
}

fn size_of(stem: &str, runs_in_tracking: usize) -> (u32, u32) {
    expected_sizes(runs_in_tracking)
        .into_iter()
        .find(|(prefix, _)| stem.starts_with(prefix))
        .unwrap_or_else(|| panic!("no expected size for {stem}"))
        .1
}

/// Checks every figure in both formats and the self-containment of the report.
fn check_output(dir: &Path, stems: &[&str], runs_in_tracking: usize) -> String {
    for stem in stems {
        let png = std::fs::read(dir.join("figures").join(format!("{stem}.png")))
            .unwrap_or_else(|e| panic!("{stem}.png: {e}"));
        let svg = std::fs::read_to_string(dir.join("figures").join(format!("{stem}.svg")))
            .unwrap_or_else(|e| panic!("{stem}.svg: {e}"));
        let expected = if *stem == "clearance" {
            // One panel per group of checked pairs, one or two columns
            // (src/report/clearance.rs): the PNG and the SVG of the same size.
            let (w, h) = svg_size(&svg);
            assert!(w == 900 || w == 1400, "clearance width {w}");
            assert!(h >= 420 && (h - 120) % 300 == 0, "clearance height {h}");
            (w, h)
        } else {
            size_of(stem, runs_in_tracking)
        };
        assert_eq!(png_size(&png), expected, "{stem}.png");
        assert_eq!(svg_size(&svg), expected, "{stem}.svg");
    }
    let html = std::fs::read_to_string(dir.join("report.html")).expect("report.html");
    assert!(html.starts_with("<!DOCTYPE html>"));
    for banned in ["http", "url(", "<script src", "<link"] {
        assert!(!html.contains(banned), "report.html contains '{banned}'");
    }
    assert_eq!(
        html.matches("<svg").count(),
        stems.len(),
        "one inline figure per figure file"
    );
    for heading in [
        "Scenario",
        "Results",
        "Binding constraints",
        "3D view",
        "Figures",
    ] {
        assert!(html.contains(heading), "no section '{heading}'");
    }
    html
}

#[test]
fn plan_folder_gives_the_plan_figures_and_a_report() {
    let scratch = Scratch::new("report", "plan");
    let plan = scratch.0.join("plan");
    let plan_s = plan.to_str().unwrap();
    ok(&["plan", "--out", plan_s]);
    ok(&["report", plan_s]);
    let stems = [
        "motor-torques",
        "joint-speeds",
        "profile",
        "spectrum",
        "bodies",
        "clearance",
    ];
    let html = check_output(&plan, &stems, 1);
    // The case study's binding constraint at η0 is the wrist (w1) motor torque, ~70 % of 50 N·m.
    assert!(html.contains("left_w1"));
    assert!(!plan.join("figures").join("base-wrench.png").exists());
}

#[test]
fn controlled_base_adds_the_base_wrench_and_formats_are_honoured() {
    let scratch = Scratch::new("report", "controlled");
    let plan = scratch.0.join("plan");
    let out = scratch.0.join("elsewhere");
    let (plan_s, out_s) = (plan.to_str().unwrap(), out.to_str().unwrap());
    ok(&["plan", "--base", "controlled", "--out", plan_s]);
    ok(&["report", plan_s, "--out", out_s, "--format", "png"]);
    let figures = out.join("figures");
    let png = std::fs::read(figures.join("base-wrench.png")).expect("base-wrench.png");
    let t = [0.0, 1.0];
    let ch = vec![vec![0.0, 1.0]; 6];
    let wrench = Traces {
        label: "f",
        t: &t,
        channels: &ch,
    };
    let f = figures::base_wrench(&wrench, None).unwrap();
    assert_eq!(png_size(&png), (f.width, f.height));
    assert!(!figures.join("base-wrench.svg").exists(), "--format png");
    assert!(!plan.join("report.html").exists(), "--out elsewhere");
    assert!(out.join("report.html").is_file());
}

#[test]
fn compare_and_simulate_folders_give_joint_angles_and_tracking_errors() {
    let scratch = Scratch::new("report", "compare");
    let cmp = scratch.0.join("compare");
    let cmp_s = cmp.to_str().unwrap();
    ok(&["compare", "--settle", "5", "--out", cmp_s]);
    ok(&["report", cmp_s]);
    let stems = [
        "joint-angles-fixed-base",
        "joint-angles-free-base",
        "tracking-error",
        "motor-torques",
        "joint-speeds",
        "profile",
        "spectrum",
        "bodies",
        "clearance",
    ];
    let html = check_output(&cmp, &stems, 4);
    assert!(html.contains("free-floating feedforward"));

    let run = cmp.join("fixed-naive");
    ok(&["report", run.to_str().unwrap()]);
    let stems = [
        "joint-angles-fixed-base",
        "tracking-error",
        "motor-torques",
        "joint-speeds",
        "profile",
        "spectrum",
        "bodies",
        "clearance",
    ];
    check_output(&run, &stems, 1);
}

#[test]
fn optimize_folder_reports_the_gain() {
    let scratch = Scratch::new("report", "optimize");
    let opt = scratch.0.join("optimize");
    let opt_s = opt.to_str().unwrap();
    ok(&["optimize", "--out", opt_s]);
    ok(&["report", opt_s, "--format", "both"]);
    let stems = [
        "motor-torques",
        "joint-speeds",
        "profile",
        "spectrum",
        "bodies",
        "clearance",
    ];
    let html = check_output(&opt, &stems, 1);
    for text in ["Minimum-time plan", "initial η", "time saved"] {
        assert!(html.contains(text), "no '{text}' in the report");
    }
}

#[test]
fn a_folder_without_known_files_is_an_error() {
    let scratch = Scratch::new("report", "empty");
    let out = flextraj(&["report", scratch.0.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("holds none of"), "{err}");
    let missing = scratch.0.join("missing");
    let out = flextraj(&["report", missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("does not exist"));
}

/// Rewrites `dir/summary.json` with `edit` applied to its JSON.
fn edit_summary(dir: &Path, edit: impl FnOnce(&mut serde_json::Map<String, serde_json::Value>)) {
    let file = dir.join("summary.json");
    let mut value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    edit(value.as_object_mut().expect("a summary is a JSON object"));
    std::fs::write(&file, serde_json::to_string_pretty(&value).unwrap()).unwrap();
}

#[test]
fn edited_summaries_are_refused_naming_the_file_and_old_ones_still_report() {
    let scratch = Scratch::new("report", "edited");
    let plan = scratch.0.join("plan");
    let plan_s = plan.to_str().unwrap();
    ok(&["plan", "--out", plan_s]);
    let refused = |what: &str, expected: &[&str]| {
        let out = flextraj(&["report", plan_s]);
        assert_eq!(out.status.code(), Some(1), "{what}: refused");
        let err = String::from_utf8_lossy(&out.stderr);
        for text in expected {
            assert!(err.contains(text), "{what}: no '{text}' in: {err}");
        }
    };

    // η of three numbers.
    edit_summary(&plan, |s| {
        s.insert("eta".into(), serde_json::json!([0.1, 0.2, 0.3]));
    });
    refused("short eta", &["summary.json", "length 4"]);

    // A T_f that is not the one of its η (the trajectory's last rows still at rest).
    ok(&["plan", "--out", plan_s]);
    edit_summary(&plan, |s| {
        let t_f = s["T_f"].as_f64().unwrap();
        s.insert("T_f".into(), serde_json::json!(t_f - 1.0));
    });
    refused("T_f of another run", &["summary.json", "T_f = "]);

    // A summary without the fields a report only shows still gives a report, with "—" there.
    ok(&["plan", "--out", plan_s]);
    edit_summary(&plan, |s| {
        for key in ["status", "limits", "binding"] {
            s.remove(key);
        }
    });
    ok(&["report", plan_s, "--format", "svg"]);
    let html = std::fs::read_to_string(plan.join("report.html")).unwrap();
    assert!(
        html.contains(r#"<tr><th scope="row">status</th><td>—</td></tr>"#),
        "an absent status is shown as —"
    );
    assert!(!html.contains("τ<sub>m,max</sub>") && !html.contains("within_limits"));
}

#[test]
fn a_plan_along_a_time_law_record_draws_its_profile_from_the_record() {
    let scratch = Scratch::new("report", "timelaw");
    let plan = scratch.0.join("plan");
    let plan_s = plan.to_str().unwrap();
    ok(&["plan", "--out", plan_s]);
    let profile = |dir: &Path| std::fs::read_to_string(dir.join("figures/profile.svg")).unwrap();
    // A plan along a time-law record has no η: the profile is drawn from its record alone.
    let along = scratch.0.join("along");
    let along_s = along.to_str().unwrap();
    let law = plan.join("timelaw.json");
    ok(&[
        "plan",
        "--time-law",
        law.to_str().unwrap(),
        "--out",
        along_s,
    ]);
    ok(&["report", along_s, "--format", "svg"]);
    let html = std::fs::read_to_string(along.join("report.html")).unwrap();
    assert!(
        html.contains("λ⁗<sub>max</sub>]</th><td>—</td>"),
        "η shown as —"
    );
    assert!(profile(&along).contains("<svg"));

    // Without η and without the record, the folder is refused, naming what is missing.
    std::fs::remove_file(along.join("timelaw.json")).unwrap();
    let out = flextraj(&["report", along_s]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no η and no timelaw.json"), "{err}");
}
