//! The collision model: distances against closed forms, the continuous clearance of a path
//! against an independent dense search, the first releases' path reported as colliding, and
//! bad input.

mod common;

use flextraj::dynamics::algorithms::forward_kinematics;
use flextraj::dynamics::{Transform, Workspace};
use flextraj::path::{JointLine, Path};
use flextraj::scenario::{Origin, Scenario, ScenarioFile};
use nalgebra::Vector3;

fn legacy_text() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/legacy/baxter_satellite.toml"
    ))
    .unwrap()
}

fn build(text: &str) -> Result<Scenario, String> {
    let file = ScenarioFile::parse(text, &Origin::Builtin).map_err(|e| e.to_string())?;
    Scenario::build(file, Origin::Builtin).map_err(|e| e.to_string())
}

/// The legacy case study with `[geometry]` replaced by `geometry` (TOML body of the section).
fn with_geometry(geometry: &str) -> Result<Scenario, String> {
    let text = legacy_text();
    let cut = text.find("[geometry]").unwrap();
    build(&format!("{}[geometry]\n{geometry}\n", &text[..cut]))
}

/// Signed distance from point `p` to a solid cylinder along z, centred, radius r, length l.
fn point_cylinder(p: Vector3<f64>, r: f64, l: f64) -> f64 {
    let dr = p.x.hypot(p.y) - r;
    let dz = p.z.abs() - l / 2.0;
    if dr <= 0.0 && dz <= 0.0 {
        dr.max(dz)
    } else {
        dr.max(0.0).hypot(dz.max(0.0))
    }
}

/// The payload's COM frame in B at `q`, by the dynamics crate's forward kinematics (not the
/// geometry module's).
fn payload_pose(sc: &Scenario, q: &[f64]) -> Transform {
    let model = &sc.model;
    let mut ws = Workspace::new(model);
    forward_kinematics(model, &mut ws, q).unwrap();
    let p = model.payload().unwrap();
    model.base().root_pose * *ws.body_pose(p.body) * p.pose
}

const KEEP_OUT: &str = r#"keep_out = [{ name = "tank", shape = { sphere = { radius = 0.4 } }, pose = { xyz = [-0.5, 1.2, 4.4] } }]"#;

/// Sphere centre in B of KEEP_OUT.
const TANK: [f64; 3] = [-0.5, 1.2, 4.4];

#[test]
fn payload_to_sphere_equals_the_closed_form() {
    let sc = with_geometry(&format!("check = false\n{KEEP_OUT}")).unwrap();
    let g = &sc.geometry;
    let k = g
        .pairs()
        .iter()
        .position(|p| g.bodies()[p.a].name == "payload" && g.bodies()[p.b].name == "tank")
        .expect("payload–tank is measured");
    let mut ws = g.distance_workspace();
    let line = JointLine::new(&common::Q_A, &common::Q_B).unwrap();
    let mut jet = flextraj::path::Jet::new(7);
    for i in 0..=20 {
        line.eval(i as f64 / 20.0, &mut jet);
        let q = jet.order(0).to_vec();
        let x = payload_pose(&sc, &q);
        let c = x.inverse_apply_point(&Vector3::from(TANK));
        let exact = point_cylinder(c, 0.7, 4.3) - 0.4;
        let d = g.pair_distance(&q, k, &mut ws).unwrap();
        assert!(
            (d - exact).abs() < 1e-9,
            "λ = {}: {d} vs {exact}",
            i as f64 / 20.0
        );
    }
}

#[test]
fn cylinder_distances_equal_the_closed_forms() {
    // A keep-out cylinder beside the base, axes parallel (side to side), and one above the end
    // face off to the side (rim to rim): the base–keep-out pair switched on.
    for (pose, exact) in [
        ("xyz = [2.6, 0.0, 0.0]", 2.6 - 1.5 - 0.5),
        ("xyz = [1.3, 1.9, 1.0]", 1.3f64.hypot(1.9) - 1.5 - 0.5),
        (
            "xyz = [2.4, 0.7, 3.6]",
            (2.4f64.hypot(0.7) - 1.5 - 0.5).hypot(3.6 - 2.5 - 0.5),
        ),
    ] {
        let sc = with_geometry(&format!(
            "check = false\nkeep_out = [{{ name = \"drum\", shape = {{ cylinder = {{ radius = 0.5, \
             length = 1.0 }} }}, pose = {{ {pose} }} }}]\npairs = [{{ bodies = [\"base\", \"drum\"], \
             check = false }}]"
        ))
        .unwrap();
        let g = &sc.geometry;
        let k = g
            .pairs()
            .iter()
            .position(|p| g.bodies()[p.a].name == "base" && g.bodies()[p.b].name == "drum")
            .unwrap();
        let d = g
            .pair_distance(&common::Q_A, k, &mut g.distance_workspace())
            .unwrap();
        assert!((d - exact).abs() < 1e-9, "{pose}: {d} vs {exact}");
    }
}

#[test]
fn path_clearance_equals_an_independent_dense_search() {
    let sc = with_geometry(&format!("check = false\n{KEEP_OUT}")).unwrap();
    let line = JointLine::new(&common::Q_A, &common::Q_B).unwrap();
    let c = sc.geometry.path_clearance(&line).unwrap();
    let tank = c
        .pairs
        .iter()
        .find(|p| p.a == "payload" && p.b == "tank")
        .unwrap();
    // Independent: the closed form on 20,001 samples, then golden-section search.
    let f = |l: f64| {
        let q: Vec<f64> = (0..7)
            .map(|i| common::Q_A[i] + l * (common::Q_B[i] - common::Q_A[i]))
            .collect();
        let x = payload_pose(&sc, &q);
        point_cylinder(x.inverse_apply_point(&Vector3::from(TANK)), 0.7, 4.3) - 0.4
    };
    let n = 20_000;
    let (mut best, mut at) = (f64::INFINITY, 0.0);
    for i in 0..=n {
        let l = i as f64 / n as f64;
        let d = f(l);
        if d < best {
            best = d;
            at = l;
        }
    }
    let (mut a, mut b) = (
        (at - 1.0 / n as f64).max(0.0),
        (at + 1.0 / n as f64).min(1.0),
    );
    for _ in 0..100 {
        let (u, v) = (b - 0.618 * (b - a), a + 0.618 * (b - a));
        if f(u) < f(v) {
            b = v;
        } else {
            a = u;
        }
    }
    let exact = best.min(f(0.5 * (a + b)));
    assert!(
        (tank.distance - exact).abs() < 1e-9,
        "{} vs {exact} (λ {} vs {})",
        tank.distance,
        tank.lambda,
        0.5 * (a + b)
    );
    assert!(c.tolerance <= 1e-5);
}

#[test]
fn the_first_releases_path_collides() {
    // Measured with the check off (the legacy scenario): the target overlaps the servicer.
    let sc = build(&legacy_text()).unwrap();
    let outcome = flextraj::study::plan(&sc, &Default::default()).unwrap();
    let c = outcome.summary.clearance.expect("clearance reported");
    let closest = c.closest().unwrap();
    assert_eq!(
        (closest.a.as_str(), closest.b.as_str()),
        ("base", "payload")
    );
    assert!(closest.distance < -0.5, "depth {}", -closest.distance);
    // With the check on, planning it is an error naming the bodies, the depth and λ.
    let err = with_geometry("")
        .and_then(|sc| {
            flextraj::study::plan(&sc, &Default::default())
                .map(|_| ())
                .map_err(|e| e.to_string())
        })
        .unwrap_err();
    assert!(
        err.contains("'base' and 'payload' collide: penetration depth") && err.contains("at λ = "),
        "{err}"
    );
}

#[test]
fn bad_geometry_is_refused_naming_the_item() {
    let cases = [
        (
            r#"keep_out = [{ name = "zone", shape = { sphere = { radius = -1.0 } } }]"#,
            "geometry.keep_out[0].shape",
        ),
        (
            r#"keep_out = [{ name = "zone", shape = { sphere = { radius = 1.0 } }, pose = { xyz = [nan, 0.0, 0.0] } }]"#,
            "geometry.keep_out[0].pose.xyz[0]",
        ),
        (
            r#"keep_out = [{ name = "base", shape = { sphere = { radius = 1.0 } } }]"#,
            "geometry.keep_out[0].name",
        ),
        (
            r#"pairs = [{ bodies = ["payload", "antenna"] }]"#,
            "'antenna' is no body or group",
        ),
        ("clearance = -0.1", "geometry.clearance"),
        ("tolerance = nan", "geometry.tolerance"),
    ];
    for (section, expected) in cases {
        let err = with_geometry(section).unwrap_err();
        assert!(err.contains(expected), "{section}: {err}");
    }
}

#[test]
fn a_keep_out_that_encloses_the_start_is_refused() {
    // A sphere around the payload at q_a.
    let sc = build(&legacy_text()).unwrap();
    let x = payload_pose(&sc, &common::Q_A);
    let c = x.translation();
    let err = with_geometry(&format!(
        "keep_out = [{{ name = \"zone\", shape = {{ sphere = {{ radius = 4.0 }} }}, pose = {{ xyz = [{}, {}, {}] }} }}]",
        c.x, c.y, c.z
    ))
    .unwrap_err();
    assert!(
        err.contains("geometry.keep_out 'zone': overlaps body")
            && err.contains("start of the path"),
        "{err}"
    );
}

#[test]
fn a_body_without_geometry_named_in_a_pair_is_refused() {
    let text = legacy_text().replace(
        "body = { cylinder = { mass = 2200.0, radius = 0.7, length = 4.3 } }",
        "body = { inertia = { mass = 2200.0, inertia = [3000.0, 3000.0, 500.0, 0.0, 0.0, 0.0] } }",
    );
    let cut = text.find("[geometry]").unwrap();
    let err = build(&format!(
        "{}[geometry]\npairs = [{{ bodies = [\"payload\", \"base\"], clearance = 0.3 }}]\n",
        &text[..cut]
    ))
    .unwrap_err();
    assert!(
        err.contains("geometry.pairs[0].bodies[0]") && err.contains("'payload' has no geometry"),
        "{err}"
    );
}

/// A two-link URDF whose second link's collision shape is the mesh `mesh`.
fn urdf_with_mesh(dir: &std::path::Path, mesh: &str) -> String {
    let urdf = format!(
        r#"<robot name="r">
  <link name="root"/>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="{mesh}"/></geometry></collision>
  </link>
  <joint name="j" type="revolute"><parent link="root"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
</robot>"#
    );
    std::fs::write(dir.join("r.urdf"), urdf).unwrap();
    r#"name = "mesh"
[robot]
urdf = "r.urdf"
root = "root"
tip = "arm"
[drives]
stiffness = 100.0
gear_ratio = 10.0
motor_inertia = 1e-4
motor_damping = 1.0
[base]
mode = "free"
body = { cylinder = { mass = 6600.0, radius = 1.5, length = 5.0 } }
mount = { xyz = [0.0, 0.0, 2.5] }
[path]
waypoints = [[0.0], [1.0]]
[profile]
eta = [0.04, 0.05, 0.02, 0.3]
[control]
rate = 400.0
"#
    .to_string()
}

#[test]
fn meshes_are_read_and_a_malformed_one_is_refused() {
    let dir = std::env::temp_dir().join(format!("flextraj-geometry-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A tetrahedron in OBJ, 0.1 m, whose nearest point to the base is known.
    std::fs::write(
        dir.join("tet.obj"),
        "v 0 0 0.1\nv 0.1 0 0.1\nv 0 0.1 0.1\nv 0 0 0.2\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("bad.stl"),
        "solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0\n",
    )
    .unwrap();
    let load = |mesh: &str| {
        let text = urdf_with_mesh(&dir, mesh);
        let path = dir.join("s.toml");
        std::fs::write(&path, text).unwrap();
        Scenario::load(Some(&path)).map_err(|e| e.to_string())
    };
    let sc = load("tet.obj").unwrap();
    let g = &sc.geometry;
    let k = g
        .pairs()
        .iter()
        .position(|p| g.bodies()[p.a].name == "base" && g.bodies()[p.b].name == "arm");
    // The arm hangs on the root, so the base–arm pair is excluded by default: no pair.
    assert!(k.is_none());
    let arm = &g.bodies()[g.body_index("arm").unwrap()];
    assert_eq!(arm.parts[0].mesh.as_ref().unwrap().triangles.len(), 4);
    for bad in ["bad.stl", "missing.stl", "shape.dae"] {
        let err = load(bad).unwrap_err();
        assert!(
            err.contains(&format!("mesh '{bad}' of link 'arm'")),
            "{bad}: {err}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The smallest value of `f` on [0, 1]: 4,001 samples, then a golden-section search about the
/// smallest.
fn dense_min(f: &dyn Fn(f64) -> f64) -> f64 {
    let n = 4_000;
    let (mut best, mut at) = (f64::INFINITY, 0.0);
    for i in 0..=n {
        let l = i as f64 / n as f64;
        let d = f(l);
        if d < best {
            best = d;
            at = l;
        }
    }
    let (mut a, mut b) = (
        (at - 1.0 / n as f64).max(0.0),
        (at + 1.0 / n as f64).min(1.0),
    );
    for _ in 0..100 {
        let (u, v) = (b - 0.618 * (b - a), a + 0.618 * (b - a));
        if f(u) < f(v) {
            b = v;
        } else {
            a = u;
        }
    }
    best.min(f(0.5 * (a + b)))
}

#[test]
fn every_pairs_lower_bound_holds_and_the_pairs_that_can_bind_are_exact() {
    // The shipped case study and the first releases' path: every pair's certified lower bound
    // is below a dense search's minimum; the pairs refined to the tolerance (within
    // SKIP_MARGIN of their clearance, or the closest) agree with it to 1e-9 m.
    for sc in [
        Scenario::load(None).unwrap(),
        with_geometry("check = false").unwrap(),
    ] {
        let g = &sc.geometry;
        let line = sc.path.as_path();
        let c = g.path_clearance(line).unwrap();
        let closest = c.closest().unwrap().clone();
        let ws = std::cell::RefCell::new(g.distance_workspace());
        let jet = std::cell::RefCell::new(flextraj::path::Jet::new(7));
        let mut skipped = 0;
        for (k, p) in g.pairs().iter().enumerate() {
            let (a, b) = (&g.bodies()[p.a].name, &g.bodies()[p.b].name);
            let r = c.pairs.iter().find(|r| &r.a == a && &r.b == b).unwrap();
            let f = |l: f64| {
                let mut jet = jet.borrow_mut();
                line.eval(l, &mut jet);
                g.pair_distance(jet.order(0), k, &mut ws.borrow_mut())
                    .unwrap()
            };
            let exact = dense_min(&f);
            let lb = r.lower_bound.unwrap();
            assert!(lb <= exact + 1e-12, "{a}–{b}: bound {lb} above {exact}");
            assert!(
                r.distance >= lb,
                "{a}–{b}: {} below its bound {lb}",
                r.distance
            );
            let refined = lb < r.clearance + flextraj::geometry::clearance::SKIP_MARGIN
                || (r.a == closest.a && r.b == closest.b);
            if refined {
                assert!(
                    r.distance - lb <= c.tolerance,
                    "{a}–{b}: {} vs {lb}",
                    r.distance
                );
                assert!(
                    (r.distance - exact).abs() < 1e-9,
                    "{a}–{b}: {} vs {exact}",
                    r.distance
                );
            } else {
                skipped += 1;
                assert!(lb >= r.clearance + flextraj::geometry::clearance::SKIP_MARGIN);
            }
        }
        assert!(
            skipped > 0,
            "no pair was skipped: the test does not reach that branch"
        );
    }
}

#[test]
fn the_case_study_clears_every_pair_by_its_clearance() {
    // The shipped case study (the built-in scenario): checked, and every checked pair at least
    // its clearance along the whole motion; base–payload, base–arm and payload–arm 0.3 m but
    // the documented exceptions.
    let sc = Scenario::load(None).unwrap();
    let g = &sc.geometry;
    assert!(g.pairs().iter().any(|p| p.check));
    let outcome = flextraj::study::plan(&sc, &Default::default()).unwrap();
    let c = outcome.summary.clearance.expect("clearance reported");
    c.check().unwrap();
    let exceptions = [
        ("base", "left_lower_shoulder", 0.05),
        ("base", "left_upper_elbow", 0.05),
        ("left_lower_elbow", "payload", 0.1),
    ];
    let mut held = 0;
    for p in &c.pairs {
        let arm = |n: &str| n.starts_with("left_");
        if arm(&p.a) && arm(&p.b) {
            assert_eq!(p.clearance, 0.0, "{}–{}", p.a, p.b);
            continue;
        }
        let expected = exceptions
            .iter()
            .find(|e| (e.0 == p.a && e.1 == p.b) || (e.0 == p.b && e.1 == p.a))
            .map_or(0.3, |e| e.2);
        assert_eq!(p.clearance, expected, "{}–{}", p.a, p.b);
        assert!(p.check, "{}–{}", p.a, p.b);
        assert!(p.distance >= expected, "{}–{}: {}", p.a, p.b, p.distance);
        held += (expected == 0.3) as usize;
    }
    assert!(held >= 9, "{held} pairs held to 0.3 m");
    let bp = c.pairs.iter().find(|p| p.a == "base" && p.b == "payload");
    assert!(bp.unwrap().distance >= 0.3);
    // Every joint moves ≥ 0.25 rad, the payload in six degrees of freedom.
    let mut jet = flextraj::path::Jet::new(7);
    sc.path.eval(0.0, &mut jet);
    let qa = jet.order(0).to_vec();
    sc.path.eval(1.0, &mut jet);
    let qb = jet.order(0).to_vec();
    for (j, (a, b)) in qa.iter().zip(&qb).enumerate() {
        assert!((b - a).abs() >= 0.25, "joint {j}: {a} → {b}");
    }
    let xa = payload_pose(&sc, &qa);
    let xb = payload_pose(&sc, &qb);
    let dp = xb.translation() - xa.translation();
    let rot = nalgebra::Rotation3::from_matrix_unchecked(xb.rotation() * xa.rotation().transpose())
        .scaled_axis();
    for x in dp.iter().chain(rot.iter()) {
        assert!(x.abs() >= 0.1, "payload motion {dp:?} {rot:?}");
    }
}

#[test]
fn a_group_in_pairs_sets_measured_pairs_only() {
    // `arm`–`arm` with a clearance leaves the links joined by a joint unmeasured; the same
    // pair named body by body is measured.
    let measured = |sc: &Scenario, a: &str, b: &str| {
        let g = &sc.geometry;
        g.pairs().iter().any(|p| {
            let (x, y) = (&g.bodies()[p.a].name, &g.bodies()[p.b].name);
            (x == a && y == b) || (x == b && y == a)
        })
    };
    let group =
        with_geometry(r#"pairs = [{ bodies = ["arm", "arm"], clearance = 0.01 }]"#).unwrap();
    assert!(!measured(
        &group,
        "left_upper_shoulder",
        "left_lower_shoulder"
    ));
    assert!(group
        .geometry
        .pairs()
        .iter()
        .filter(
            |p| group.geometry.bodies()[p.a].kind == flextraj::geometry::BodyKind::Link
                && group.geometry.bodies()[p.b].kind == flextraj::geometry::BodyKind::Link
        )
        .all(|p| p.clearance == 0.01));
    let named = with_geometry(
        r#"pairs = [{ bodies = ["left_upper_shoulder", "left_lower_shoulder"], check = false }]"#,
    )
    .unwrap();
    assert!(measured(
        &named,
        "left_upper_shoulder",
        "left_lower_shoulder"
    ));
}
