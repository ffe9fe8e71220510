//! The 3D view of `report.html` in a real browser (headless Chromium): the page loads with no
//! console message, the canvas is drawn, another time draws another picture, and the body
//! poses the page draws at a time agree with the forward kinematics of the plan at that time
//! and, for the simulated arm, with the simulated run.
//!
//! Chromium is found as `chromium` on the PATH (or at $CHROMIUM). Without it the test prints
//! why and passes, unless CI is set: then it fails (`.ci/run` installs Debian's package).

mod common;

use common::{flextraj, Scratch};
use flextraj::scenario::Scenario;
use std::path::{Path, PathBuf};
use std::process::Command;

fn chromium() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join("chromium"))
            .find(|p| p.is_file())
    })
}

fn ok(args: &[&str]) {
    let out = flextraj(args);
    assert!(
        out.status.success(),
        "flextraj {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The page at `t` seconds: the state JSON the page writes, and Chromium's stderr.
fn load(browser: &Path, page: &Path, t: f64, profile: &Path) -> (serde_json::Value, String) {
    let url = format!("file://{}?t={t}", page.display());
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1200,900",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--dump-dom")
        .arg(&url)
        .output()
        .expect("chromium runs");
    let dom = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let start = dom
        .find("<pre id=\"flextraj-view-state\"")
        .unwrap_or_else(|| panic!("no view state in the page: {stderr}"));
    let text = &dom[start..];
    let text = &text[text.find('>').unwrap() + 1..text.find("</pre>").unwrap()];
    let text = text
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    let state = serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("view state not JSON ({e}): {text:.200} / {stderr}"));
    (state, stderr)
}

fn vec3(v: &serde_json::Value) -> nalgebra::Vector3<f64> {
    let a: Vec<f64> = serde_json::from_value(v.clone()).unwrap();
    nalgebra::Vector3::new(a[0], a[1], a[2])
}

fn quat(v: &serde_json::Value) -> nalgebra::UnitQuaternion<f64> {
    let a: Vec<f64> = serde_json::from_value(v.clone()).unwrap();
    nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(a[3], a[0], a[1], a[2]))
}

/// Checks the bodies of one track against the model's kinematics at `q`: each link body's
/// frame is base · mount · FK(q), the payload's its carrier's · grasp.
fn check_track(scenario: &Scenario, track: &serde_json::Value, q: &[f64], what: &str) {
    use flextraj::geometry::BodyKind;
    let model = &scenario.model;
    let geometry = flextraj::report::view_geometry(scenario).unwrap();
    let bodies = track["bodies"].as_array().unwrap();
    assert_eq!(bodies.len(), geometry.bodies().len());
    let base = &bodies[0];
    assert_eq!(base["name"], "base");
    let (pb, rb) = (vec3(&base["position"]), quat(&base["quaternion"]));
    let mount = model.base().root_pose;
    let chain = model.chain();
    // Link poses in A by the joint transforms, composed independently here.
    let mut links: Vec<(nalgebra::Matrix3<f64>, nalgebra::Vector3<f64>)> = Vec::new();
    for (i, joint) in chain.joints().iter().enumerate() {
        let x = joint.origin.then_rotate(&joint.axis, q[i]);
        let (r, p) = (*x.rotation(), *x.translation());
        let parent = match joint.parent {
            Some(k) => links[k],
            None => (*mount.rotation(), *mount.translation()),
        };
        links.push((parent.0 * r, parent.0 * p + parent.1));
    }
    let rbm = rb.to_rotation_matrix().into_inner();
    for (b, body) in bodies.iter().zip(geometry.bodies()) {
        let expected = match body.kind {
            BodyKind::Link => {
                let i = chain
                    .bodies()
                    .iter()
                    .position(|c| c.name == body.name)
                    .unwrap();
                Some(links[i])
            }
            BodyKind::Payload => model.payload().map(|p| {
                let (r, t) = links[p.body];
                (r * p.pose.rotation(), r * p.pose.translation() + t)
            }),
            _ => None,
        };
        if let Some((r, p)) = expected {
            let p_world = rbm * p + pb;
            let got = vec3(&b["position"]);
            assert!(
                (got - p_world).norm() < 2e-5,
                "{what}: {} drawn at {got:?}, kinematics {p_world:?}",
                body.name
            );
            let r_world = rbm * r;
            let r_got = quat(&b["quaternion"]).to_rotation_matrix().into_inner();
            assert!(
                (r_got - r_world).abs().max() < 2e-5,
                "{what}: {} attitude",
                body.name
            );
        }
    }
}

#[test]
fn the_3d_view_draws_the_motion_where_the_kinematics_put_it() {
    let Some(browser) = chromium() else {
        let ci = std::env::var("CI").map(|v| !v.is_empty() && v != "false");
        assert!(
            !ci.unwrap_or(false),
            "CI is set but chromium is not installed (apt-get install chromium)"
        );
        println!("skipped: chromium not found on the PATH (set CHROMIUM or install chromium)");
        return;
    };
    let scratch = Scratch::new("view", "sim");
    let dir = &scratch.0;
    let plan = dir.join("plan");
    let sim = dir.join("sim");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    ok(&["plan", "--eta", "0.16,0.063,0.025,352", "--out", &s(&plan)]);
    ok(&[
        "simulate",
        "--plan",
        &s(&plan),
        "--settle",
        "0.5",
        "--out",
        &s(&sim),
    ]);
    ok(&["report", &s(&sim), "--format", "svg"]);
    let page = sim.join("report.html");
    let scenario = Scenario::load(None).unwrap();

    let profile = dir.join("browser");
    let (early, log0) = load(&browser, &page, 0.0, &profile);
    let (late, log1) = load(&browser, &page, 6.0, &profile);
    for log in [&log0, &log1] {
        let console: Vec<&str> = log.lines().filter(|l| l.contains(":CONSOLE")).collect();
        assert!(console.is_empty(), "console messages: {console:?}");
    }
    let pixels = |s: &serde_json::Value| {
        (
            s["pixels"]["drawn"].as_f64().unwrap(),
            s["pixels"]["total"].as_f64().unwrap(),
            s["pixels"]["hash"].as_u64().unwrap(),
        )
    };
    let (d0, total, h0) = pixels(&early);
    let (d1, _, h1) = pixels(&late);
    assert!(
        d0 > 0.05 * total && d1 > 0.05 * total,
        "canvas nearly blank: {d0}, {d1} of {total}"
    );
    assert_ne!(h0, h1, "another time draws the same picture");

    // The plan's samples and the run's, at the time drawn.
    let (_, planned) = flextraj::io::trajectory::read(&plan).unwrap();
    let run = flextraj::io::simulation::read(&sim).unwrap();
    let n = planned.n;
    for state in [&early, &late] {
        let t = state["t"].as_f64().unwrap();
        let k = (t * planned.rate).round() as usize;
        assert!(
            (planned.t[k] - t).abs() < 1e-6,
            "frame time {t} not a sample"
        );
        let tracks = state["tracks"].as_array().unwrap();
        assert_eq!(tracks.len(), 2);
        check_track(
            &scenario,
            &tracks[0],
            &planned.q[k * n..(k + 1) * n],
            "desired",
        );
        check_track(
            &scenario,
            &tracks[1],
            &run.q[k * n..(k + 1) * n],
            "simulated",
        );
        // The simulated base is drawn where the run put it.
        let base = &tracks[1]["bodies"][0];
        let pose = run.base_pose[k];
        let p = nalgebra::Vector3::new(pose[0], pose[1], pose[2]);
        assert!((vec3(&base["position"]) - p).norm() < 2e-6);
        // The desired base moves as the free base does, close to the simulated one.
        let desired = vec3(&tracks[0]["bodies"][0]["position"]);
        assert!(
            (desired - p).norm() < 1e-5,
            "desired base {desired:?}, simulated {p:?}"
        );
    }
    let moved = vec3(&late["tracks"][0]["bodies"][0]["position"]).norm();
    assert!(moved > 1e-3, "the free base does not move: {moved}");
}
