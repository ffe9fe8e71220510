//! Seeded structured-mutation fuzzing of the input readers: the scenario parser and builder
//! (with the plan sampled when the scenario builds), its `[geometry]` and `[path.bspline]`
//! sections (with the clearance along the path measured when it builds), the URDF reader, the
//! plan-folder reader of `simulate`, the time-law record (`timelaw.json`, `plan --time-law`), the
//! uncertainty file of `robustness` (with a draw and its plant), the sweep file (with its points
//! and their scenarios) and the testbed record. Every mutated input must be either accepted or
//! refused with a message that names something (a field, a file line, a quoted name); none may
//! panic, and what is accepted keeps its invariants (a time law stays in [0, 1] and moves one
//! way, a spread cannot draw a meaningless plant, sweep points are finite and bounded).
//!
//! Proptest draws the mutations from a fixed seed (deterministic in CI, shrunk to the smallest
//! failing list of mutations); the number of cases per reader is `FLEXTRAJ_FUZZ_CASES`
//! (default 48, a few seconds): `FLEXTRAJ_FUZZ_CASES=5000 cargo test --release --test
//! hostile_fuzz`.

use flextraj::feedforward::Feedforward;
use flextraj::plan::sample;
use flextraj::profile::Profile;
use flextraj::robustness::{perturb, trial_rng, Uncertainty};
use flextraj::scenario::{Origin, Scenario, ScenarioFile, BUILTIN_SCENARIO};
use flextraj::sweep::Sweep;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

fn cases() -> u32 {
    std::env::var("FLEXTRAJ_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(48)
}

fn runner() -> TestRunner {
    let config = Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[15; 32]))
}

/// Values a hostile user types where a number belongs.
const HOSTILE_NUMBERS: &[&str] = &[
    "-1",
    "0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-300",
    "nan",
    "inf",
    "-inf",
    "99999999999",
    "\"843\"",
    "[1.0]",
    "[]",
    "true",
    "[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]",
    "{ a = 1 }",
];

/// Values a hostile user types where a name belongs.
const HOSTILE_NAMES: &[&str] = &["", "x", "base", "panda_link0", "panda_hand", "l1", "\u{0}"];

/// One mutation of a text: what to do, where (an index reduced modulo the candidates), and a
/// choice among the replacements.
type Mutation = (u8, usize, usize);

fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    proptest::collection::vec((0u8..7, any::<usize>(), any::<usize>()), 1..4)
}

/// Byte ranges of the numbers in `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() || (b[i] == b'-' && i + 1 < b.len() && b[i + 1].is_ascii_digit());
        let inside_word = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !inside_word {
            let j = i
                + 1
                + b[i + 1..]
                    .iter()
                    .take_while(|c| c.is_ascii_digit() || matches!(c, b'.' | b'e' | b'-' | b'+'))
                    .count();
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// Byte ranges of the double-quoted strings' contents in `text`.
fn quoted(text: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut open = None;
    for (i, c) in text.char_indices() {
        if c == '"' {
            match open.take() {
                None => open = Some(i + 1),
                Some(s) => out.push((s, i)),
            }
        }
    }
    out
}

fn mutate(text: &str, list: &[Mutation]) -> String {
    let mut text = text.to_owned();
    for &(kind, at, choice) in list {
        let lines: Vec<&str> = text.lines().collect();
        text = match kind {
            // A number replaced by a hostile value.
            0 | 1 => {
                let spots = numbers(&text);
                if spots.is_empty() {
                    continue;
                }
                let (s, e) = spots[at % spots.len()];
                let with = HOSTILE_NUMBERS[choice % HOSTILE_NUMBERS.len()];
                format!("{}{with}{}", &text[..s], &text[e..])
            }
            // A quoted name replaced.
            2 => {
                let spots = quoted(&text);
                if spots.is_empty() {
                    continue;
                }
                let (s, e) = spots[at % spots.len()];
                let with = HOSTILE_NAMES[choice % HOSTILE_NAMES.len()];
                format!("{}{with}{}", &text[..s], &text[e..])
            }
            // A line deleted.
            3 => {
                let k = at % lines.len().max(1);
                let mut l = lines.clone();
                if !l.is_empty() {
                    l.remove(k);
                }
                l.join("\n")
            }
            // A line duplicated.
            4 => {
                let k = at % lines.len().max(1);
                let mut l = lines.clone();
                if !l.is_empty() {
                    l.insert(k, lines[k]);
                }
                l.join("\n")
            }
            // An extra element at the front of a list.
            5 => {
                let spots: Vec<usize> = text.match_indices('[').map(|(i, _)| i + 1).collect();
                if spots.is_empty() {
                    continue;
                }
                let s = spots[at % spots.len()];
                format!("{}1.5, {}", &text[..s], &text[s..])
            }
            // Truncated.
            _ => {
                let mut cut = at % (text.len() + 1);
                while !text.is_char_boundary(cut) {
                    cut -= 1;
                }
                text[..cut].to_owned()
            }
        };
    }
    text
}

/// A refusal must say what it refuses: a quoted name, a field, a line, a column.
fn names_something(message: &str) -> bool {
    // a field is named in quotes, by its file line, or by its path in the scenario
    // (`geometry.keep_out[0].name`)
    !message.trim().is_empty()
        && [
            "'",
            "line",
            "field",
            "column",
            "URDF",
            "--",
            "geometry.",
            "path.",
        ]
        .iter()
        .any(|w| message.contains(w))
        && !["untagged", "PerJoint", "PerAxis"]
            .iter()
            .any(|w| message.contains(w))
}

#[test]
fn scenario_parser_and_builder_survive_mutations() {
    let accepted = std::cell::Cell::new(0);
    let refused = std::cell::Cell::new(0);
    runner()
        .run(&mutations(), |list| {
            let text = mutate(BUILTIN_SCENARIO, &list);
            if let Ok(f) = std::env::var("FLEXTRAJ_FUZZ_TRACE") {
                std::fs::write(f, &text).unwrap();
            }
            let built = ScenarioFile::parse(&text, &Origin::Builtin)
                .and_then(|f| Scenario::build(f, Origin::Builtin));
            match built {
                Err(e) => {
                    refused.set(refused.get() + 1);
                    let m = e.to_string();
                    prop_assert!(names_something(&m), "{m}\n--- from ---\n{text}");
                }
                Ok(s) => {
                    accepted.set(accepted.get() + 1);
                    // A scenario that builds must plan, or say why not.
                    let planned = Feedforward::new(&s.model, &s.path, s.base_mode)
                        .map_err(|e| e.to_string())
                        .and_then(|ff| {
                            let p = Profile::new(s.profile_kind, s.eta, 1.0)
                                .map_err(|e| e.to_string())?;
                            sample(&ff, &p, s.rate).map_err(|e| e.to_string())
                        });
                    if let Err(m) = planned {
                        prop_assert!(!m.trim().is_empty());
                    }
                }
            }
            Ok(())
        })
        .unwrap();
    // Both outcomes occur: the mutations reach past the parser, and they do break things.
    assert!(
        refused.get() > 0,
        "no mutation was refused: the mutations are too weak"
    );
    assert!(
        accepted.get() > 0,
        "every mutation was refused: none reached the builder"
    );
}

fn panda_like_urdf() -> String {
    let inertial = |m: f64| {
        format!(
            r#"<inertial><origin xyz="0 0 0.05"/><mass value="{m}"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#
        )
    };
    let mut x = String::from("<robot name=\"panda_like\">\n");
    for (name, m) in [
        ("panda_link0", 3.0),
        ("panda_link1", 1.0),
        ("panda_link2", 1.0),
        ("panda_hand", 0.7),
        ("panda_leftfinger", 0.015),
        ("panda_rightfinger", 0.015),
    ] {
        x += &format!("<link name=\"{name}\">{}</link>\n", inertial(m));
    }
    x += r#"<joint name="panda_joint1" type="revolute"><parent link="panda_link0"/><child link="panda_link1"/><origin xyz="0 0 0.333" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8" upper="2.8" effort="87" velocity="2.1"/></joint>
<joint name="panda_joint2" type="revolute"><parent link="panda_link1"/><child link="panda_link2"/><origin xyz="0 0 0" rpy="-1.57 0 0"/><axis xyz="0 0 1"/><limit lower="-1.7" upper="1.7" effort="87" velocity="2.1"/></joint>
<joint name="panda_hand_joint" type="fixed"><parent link="panda_link2"/><child link="panda_hand"/><origin xyz="0 0 0.107" rpy="0 0 -0.785"/></joint>
<joint name="panda_finger_joint1" type="prismatic"><parent link="panda_hand"/><child link="panda_leftfinger"/><origin xyz="0 0 0.0584"/><axis xyz="0 1 0"/><limit effort="20" lower="0.0" upper="0.04" velocity="0.2"/></joint>
<joint name="panda_finger_joint2" type="prismatic"><parent link="panda_hand"/><child link="panda_rightfinger"/><origin xyz="0 0 0.0584"/><axis xyz="0 -1 0"/><limit effort="20" lower="0.0" upper="0.04" velocity="0.2"/></joint>
</robot>
"#;
    x
}

const JOINT_TYPES: &[&str] = &[
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
    "",
];

#[test]
fn urdf_reader_survives_mutations() {
    let base = panda_like_urdf();
    let strategy = (
        mutations(),
        proptest::option::of((any::<usize>(), any::<usize>())),
        any::<usize>(),
    );
    runner()
        .run(&strategy, |(list, retype, ends)| {
            let mut xml = mutate(&base, &list);
            if let Some((at, choice)) = retype {
                let spots: Vec<usize> = xml.match_indices("type=\"").map(|(i, _)| i + 6).collect();
                if !spots.is_empty() {
                    let s = spots[at % spots.len()];
                    let e = s + xml[s..].find('"').unwrap_or(0);
                    xml = format!(
                        "{}{}{}",
                        &xml[..s],
                        JOINT_TYPES[choice % JOINT_TYPES.len()],
                        &xml[e..]
                    );
                }
            }
            let links = [
                "panda_link0",
                "panda_link1",
                "panda_link2",
                "panda_hand",
                "panda_leftfinger",
            ];
            let (root, tip) = match ends % 4 {
                0 => ("panda_link0", "panda_hand"),
                1 => (
                    links[ends / 4 % links.len()],
                    links[ends / 20 % links.len()],
                ),
                2 => ("panda_link0", "panda_link0"),
                _ => ("panda_link1", "panda_link2"),
            };
            match flextraj::dynamics::Chain::from_urdf_str_frozen(&xml, root, tip, &[]) {
                Err(e) => {
                    let m = e.to_string();
                    prop_assert!(names_something(&m), "{m}\n--- from ---\n{xml}");
                }
                Ok((chain, warnings)) => {
                    prop_assert!(chain.dof() > 0);
                    for w in &warnings {
                        prop_assert!(w.message.contains(&format!("'{}'", w.joint)), "{w}");
                    }
                }
            }
            Ok(())
        })
        .unwrap();
}

/// A valid plan folder of 2 joints, 6 rows at 10 Hz.
fn plan_files() -> (String, String) {
    let mut csv = String::from("t,lambda,q_1,q_2,qd_1,qd_2,q_m_1,q_m_2,tau_m_1,tau_m_2\n");
    for k in 0..6 {
        let t = k as f64 / 10.0;
        csv += &format!(
            "{t},{},{},{},0.1,0.2,{},{},0.5,-0.5\n",
            t / 0.5,
            0.1 * t,
            0.2 * t,
            2.0 * t,
            4.0 * t
        );
    }
    let json = r#"{ "scenario": "fuzz", "base_mode": "free", "rate": 10.0, "T_f": 0.5 }"#;
    (csv, json.to_owned())
}

/// Reads a plan folder's two files through the I/O module.
fn parse_plan(
    dir: &std::path::Path,
    csv: &str,
    json: &str,
) -> Result<flextraj::plan::Plan, flextraj::io::IoError> {
    let header = flextraj::io::trajectory::Header::parse(&dir.join("summary.json"), json)?;
    flextraj::io::trajectory::parse(dir, csv, &header)
}

#[test]
fn plan_folder_reader_survives_mutations() {
    let (csv, json) = plan_files();
    let dir = std::path::Path::new("fuzz-plan");
    parse_plan(dir, &csv, &json).expect("the unmutated plan reads");
    let strategy = (mutations(), mutations(), any::<bool>(), any::<bool>());
    runner()
        .run(&strategy, |(on_csv, on_json, mutate_csv, mutate_json)| {
            let csv = if mutate_csv {
                mutate(&csv, &on_csv)
            } else {
                csv.clone()
            };
            let json = if mutate_json || !mutate_csv {
                mutate(&json, &on_json)
            } else {
                json.clone()
            };
            if let Err(e) = parse_plan(dir, &csv, &json) {
                let m = e.to_string();
                // The reader names the file (and the line, column or field where it can).
                prop_assert!(m.contains("fuzz-plan/"), "{m}\n--- from ---\n{csv}\n{json}");
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn testbed_record_survives_mutations() {
    let hostile = [f64::NAN, f64::INFINITY, -1.0, 0.0, 1e308, 1e-300, 0.05, 0.1];
    let strategy = (
        1usize..40,
        proptest::collection::vec((0usize..3, any::<usize>(), any::<usize>()), 0..4),
        0usize..3,
    );
    runner()
        .run(&strategy, |(len, edits, shorten)| {
            let mut cols: [Vec<f64>; 3] = [
                (0..len).map(|k| k as f64 * 0.05).collect(),
                (0..len).map(|k| (k as f64).sin()).collect(),
                (0..len).map(|k| (k as f64).cos()).collect(),
            ];
            for (c, at, v) in edits {
                let col = &mut cols[c];
                let i = at % col.len();
                col[i] = hostile[v % hostile.len()];
            }
            if shorten > 0 {
                cols[shorten].pop();
            }
            let [t, q_m, q] = cols;
            if let Err(e) = flextraj::testbed::Record::new(t, q_m, q) {
                let m = e.to_string();
                prop_assert!(names_something(&m) || m.contains("record"), "{m}");
            }
            Ok(())
        })
        .unwrap();
}

/// Scratch files of the readers that take a path, one folder per test.
fn scratch(test: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("flextraj-fuzz-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Values a hostile user puts in a time-law record where a state or a time belongs.
const HOSTILE_LAW_VALUES: &[f64] = &[1.5, -0.2, 1.0, 0.0, -1e-9, 1e308, -1e308, 1e-300, 1e6, 0.5];

#[test]
fn time_law_records_survive_mutations() {
    let dir = scratch("timelaw");
    let file = dir.join("timelaw.json");
    let s = Scenario::load(None).unwrap();
    let law = Profile::new(s.profile_kind, s.eta, 1.0).unwrap();
    let text = serde_json::to_string_pretty(&law.to_record()).unwrap();
    std::fs::write(&file, &text).unwrap();
    flextraj::io::read_time_law(&file).expect("the unmutated record reads");
    // text mutations, and structural ones on the parsed record: a state or a snap replaced,
    // its sign flipped (λ turning back), pieces dropped or repeated, the wrong type
    let structural =
        proptest::collection::vec((0u8..6, any::<usize>(), 0usize..5, any::<usize>()), 0..4);
    runner()
        .run(
            &(mutations(), any::<bool>(), structural),
            |(list, on_text, edits)| {
                let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
                for &(kind, at, component, choice) in &edits {
                    let pieces = v["pieces"].as_array_mut().unwrap();
                    if pieces.is_empty() {
                        break;
                    }
                    let k = at % pieces.len();
                    let value = HOSTILE_LAW_VALUES[choice % HOSTILE_LAW_VALUES.len()];
                    match kind {
                        0 if component < 4 => pieces[k]["start"][component] = value.into(),
                        0 | 1 => pieces[k]["snap"] = value.into(),
                        2 => {
                            let snap = pieces[k]["snap"].as_f64().unwrap_or(0.0);
                            pieces[k]["snap"] = (-snap).into();
                        }
                        3 => {
                            pieces.remove(k);
                        }
                        4 => {
                            let p = pieces[k].clone();
                            pieces.insert(k, p);
                        }
                        _ => {
                            let keys = ["breakpoints", "duration", "distance", "pieces", "kind"];
                            v[keys[choice % keys.len()]] = match component {
                                0 => serde_json::json!("1.0"),
                                1 => serde_json::json!([]),
                                2 => serde_json::json!(null),
                                3 => serde_json::json!({ "a": 1 }),
                                _ => serde_json::json!(-1.0),
                            };
                        }
                    }
                }
                let mut mutated = serde_json::to_string_pretty(&v).unwrap();
                if on_text {
                    mutated = mutate(&mutated, &list);
                }
                std::fs::write(&file, &mutated).unwrap();
                match flextraj::io::read_time_law(&file) {
                    Err(e) => {
                        let m = flextraj::limits::chain_message(&e);
                        prop_assert!(m.contains("timelaw.json"), "{m}\n--- from ---\n{mutated}");
                        prop_assert!(m.len() <= 2_100, "{} characters", m.len());
                    }
                    Ok(p) => {
                        // an accepted law stays on the path and moves one way
                        let t_f = p.duration();
                        prop_assert!(t_f.is_finite() && t_f > 0.0, "T_f = {t_f}");
                        let mut last = 0.0;
                        for i in 0..=200 {
                            let l = p.eval(t_f * i as f64 / 200.0)[0];
                            prop_assert!(
                                (-1e-9..=1.0 + 1e-9).contains(&l) && l >= last - 1e-9,
                                "λ = {l} after {last}\n--- from ---\n{mutated}"
                            );
                            last = l;
                        }
                    }
                }
                Ok(())
            },
        )
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}

const UNCERTAINTY: &str = include_str!("../scenarios/uncertainty/case_study.toml");

/// Uncertainty entries a hostile user adds: spreads that reach a meaningless plant, unknown
/// keys and distributions.
const HOSTILE_ENTRIES: &[&str] = &[
    "[stiffness]\ndistribution = \"uniform\"\nspread = 1.5\n",
    "[gear_ratio]\nspread = 0.3\n",
    "[motor_inertia]\nspread = 0\nbias = -1\n",
    "[motor_damping]\ndistribution = \"uniform\"\nspread = 1.0\n",
    "[link_damping]\ndistribution = \"uniform\"\nspread = 150\n",
    "[base_mass]\nspread = 1e308\n",
    "[payload_com]\nspread = 1e300\nbias = -1e300\n",
    "[mount_angle]\nspread = 1e6\n",
    "[base_inertia]\ndistribution = \"cauchy\"\nspread = 0.1\n",
    "[payload_mass]\nspread = 0.1\nsigma = 3\n",
    "[payload_inertia]\nspread = nan\n",
    "stiffness = 0.1\n",
];

#[test]
fn uncertainty_files_survive_mutations() {
    let s = Scenario::load(None).unwrap();
    let n = s.model.dof();
    Uncertainty::parse("case_study.toml", UNCERTAINTY).expect("the unmutated file reads");
    let strategy = (
        mutations(),
        proptest::option::of(any::<usize>()),
        any::<u64>(),
    );
    runner()
        .run(&strategy, |(list, extra, seed)| {
            let mut text = mutate(UNCERTAINTY, &list);
            if let Some(i) = extra {
                text = format!("{text}\n{}", HOSTILE_ENTRIES[i % HOSTILE_ENTRIES.len()]);
            }
            match Uncertainty::parse("case_study.toml", &text) {
                Err(e) => {
                    let m = e.to_string();
                    prop_assert!(
                        m.starts_with("case_study.toml: "),
                        "{m}\n--- from ---\n{text}"
                    );
                    prop_assert!(names_something(&m) || m.contains('['), "{m}");
                }
                Ok(u) => {
                    // every accepted spread keeps the plant meaningful over its whole support
                    for sp in &u.parameters {
                        prop_assert!(sp.check().is_ok(), "{sp:?}");
                    }
                    // and a draw builds a plant, or a named refusal (a COM of 1e300 m)
                    let draw = u.draw(&mut trial_rng(seed, 0), n);
                    for (p, v) in &draw.values {
                        prop_assert!(v.iter().all(|x| x.is_finite()), "{}: {v:?}", p.name());
                    }
                    if let Err(e) = perturb(&s.model, &draw) {
                        prop_assert!(!e.to_string().trim().is_empty());
                    }
                }
            }
            Ok(())
        })
        .unwrap();
}

/// The sweep files of the repository, their scenario made absolute.
fn sweep_texts() -> Vec<(String, String)> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenarios = root.join("scenarios");
    [
        "case1_payload.toml",
        "case1_payload_free.toml",
        "case1_mount_random.toml",
    ]
    .iter()
    .map(|name| {
        let text = std::fs::read_to_string(root.join("sweeps").join(name)).unwrap();
        let text = text.replace("\"../scenarios/", &format!("\"{}/", scenarios.display()));
        (name.to_string(), text)
    })
    .collect()
}

#[test]
fn sweep_files_and_their_points_survive_mutations() {
    let dir = scratch("sweep");
    let sweeps = sweep_texts();
    for (name, text) in &sweeps {
        let file = dir.join(name);
        std::fs::write(&file, text).unwrap();
        Sweep::load(&file).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let strategy = (mutations(), any::<usize>(), any::<usize>());
    runner()
        .run(&strategy, |(list, which, point)| {
            let (name, text) = &sweeps[which % sweeps.len()];
            let text = mutate(text, &list);
            let file = dir.join(name);
            std::fs::write(&file, &text).unwrap();
            match Sweep::load(&file) {
                Err(e) => {
                    let m = flextraj::limits::chain_message(&e);
                    prop_assert!(
                        names_something(&m) || m.contains(name.as_str()),
                        "{m}\n--- from ---\n{text}"
                    );
                    prop_assert!(m.len() <= 2_100, "{} characters", m.len());
                }
                Ok(sweep) => {
                    let points = sweep.points();
                    prop_assert!(points.len() <= flextraj::limits::MAX_SWEEP_POINTS);
                    prop_assert!(!points.is_empty());
                    // the points are finite, and each one's scenario builds or says why not
                    for id in [0, point % points.len(), points.len() - 1] {
                        prop_assert!(points[id].iter().all(|x| x.is_finite()), "{:?}", points[id]);
                        match sweep.scenario_of(id) {
                            Err(e) => prop_assert!(names_something(&e.to_string()), "{e}"),
                            Ok(f) => {
                                if let Err(e) = Scenario::build(f, sweep.origin().clone()) {
                                    let m = e.to_string();
                                    prop_assert!(names_something(&m), "{m}");
                                }
                            }
                        }
                    }
                }
            }
            Ok(())
        })
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}

/// The built-in scenario with a `[geometry]` section using every key, and (`bspline`) its path
/// as a `[path.bspline]` record: the quintic Bézier curve of the line, control points evenly
/// spaced.
fn scenario_with_new_fields(bspline: bool) -> String {
    let (head, _) = BUILTIN_SCENARIO.split_once("[geometry]").unwrap();
    let mut text = head.to_string();
    if bspline {
        let (qa, qb) = (
            [-0.41, -1.6, 2.37, 0.68, 1.62, -0.16, 1.9],
            [-0.98, -1.12, 2.78, 0.09, 2.02, 0.2, 2.59],
        );
        let points: Vec<String> = (0..6)
            .map(|i| {
                let q: Vec<String> = (0..7)
                    .map(|j| {
                        // (the end points exactly the waypoints: the line's ends)
                        let s = i as f64 / 5.0;
                        let x: f64 = if i == 5 {
                            qb[j]
                        } else {
                            qa[j] + (qb[j] - qa[j]) * s
                        };
                        format!("{x:?}")
                    })
                    .collect();
                format!("  [{}],", q.join(", "))
            })
            .collect();
        let (before, after) = text.split_once("[profile]").unwrap();
        text = format!(
            "{before}[path.bspline]\ndegree = 5\nknots = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, \
             1.0, 1.0, 1.0, 1.0]\ncontrol_points = [\n{}\n]\n\n[profile]{after}",
            points.join("\n")
        );
    }
    text + r#"[geometry]
check = false
clearance = 0.05
tolerance = 1e-3
keep_out = [
  { name = "antenna", shape = { sphere = { radius = 0.3 } }, pose = { xyz = [0.0, 3.5, 2.5] } },
  { name = "panel", shape = { box = { size = [0.2, 0.4, 0.1] } }, pose = { xyz = [3.5, 0.0, 0.0], rpy = [0.0, 0.1, 0.0] } },
  { name = "drum", shape = { capsule = { radius = 0.2, length = 0.5 } }, pose = { xyz = [-3.0, 0.0, 1.0] } },
]
exclude = [["base", "keep_out"]]
pairs = [
  { bodies = ["payload", "base"], clearance = 0.3 },
  { bodies = ["arm", "antenna"], check = false },
  { bodies = ["payload", "panel"], check = true },
]
"#
}

#[test]
fn geometry_and_bspline_fields_survive_mutations() {
    let texts = [
        scenario_with_new_fields(false),
        scenario_with_new_fields(true),
    ];
    for t in &texts {
        let s = ScenarioFile::parse(t, &Origin::Builtin)
            .and_then(|f| Scenario::build(f, Origin::Builtin))
            .unwrap_or_else(|e| panic!("{e}\n{t}"));
        s.geometry.path_clearance(&s.path).unwrap();
    }
    let refused = std::cell::Cell::new(0);
    let accepted = std::cell::Cell::new(0);
    // the mutations aimed at the new sections: positions past `[path]`
    runner()
        .run(&(mutations(), any::<bool>()), |(list, bspline)| {
            let base = &texts[usize::from(bspline)];
            let split = base.find("[path]").unwrap();
            let (head, tail) = base.split_at(split);
            let text = format!("{head}{}", mutate(tail, &list));
            let built = ScenarioFile::parse(&text, &Origin::Builtin)
                .and_then(|f| Scenario::build(f, Origin::Builtin));
            match built {
                Err(e) => {
                    refused.set(refused.get() + 1);
                    let m = e.to_string();
                    prop_assert!(names_something(&m), "{m}\n--- from ---\n{tail}");
                }
                Ok(s) => {
                    accepted.set(accepted.get() + 1);
                    // the clearance along the path is measured, or refused with a reason
                    match s.geometry.path_clearance(&s.path) {
                        Ok(c) => {
                            for p in &c.pairs {
                                prop_assert!(p.distance.is_finite(), "{p:?}");
                            }
                        }
                        Err(e) => prop_assert!(names_something(&e.to_string()), "{e}"),
                    }
                }
            }
            Ok(())
        })
        .unwrap();
    assert!(
        refused.get() > 0 && accepted.get() > 0,
        "{refused:?} {accepted:?}"
    );
}
