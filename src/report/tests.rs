use super::*;
use crate::io::{FolderKind, Scratch};
use crate::study::{self, CompareOptions, PlanOptions, SimulateOptions};

/// The page and every figure's SVG text.
fn rendered(contents: &Contents, scenario: &Scenario) -> (String, Vec<(String, String)>) {
    let (report, figures) = build(contents, scenario).unwrap();
    let svgs = figures
        .iter()
        .map(|f| {
            let svg = flextraj_plot::to_svg_string(&f.figure).unwrap();
            (f.stem.clone(), svg)
        })
        .collect();
    (report.to_html().unwrap(), svgs)
}

fn assert_same(memory: &Contents, folder: &Contents, scenario: &Scenario, expected: &[&str]) {
    let (html_memory, svg_memory) = rendered(memory, scenario);
    let (html_folder, svg_folder) = rendered(folder, scenario);
    let stems: Vec<&str> = svg_memory.iter().map(|(s, _)| s.as_str()).collect();
    assert_eq!(stems, expected);
    for ((stem, a), (_, b)) in svg_memory.iter().zip(&svg_folder) {
        assert!(a == b, "figure '{stem}' differs between memory and folder");
    }
    assert!(html_memory == html_folder, "report.html differs");
    assert!(html_memory.contains(&scenario.description));
}

#[test]
fn a_plan_in_memory_and_read_back_give_the_same_report() {
    let scenario = Scenario::load(None).unwrap();
    let outcome = study::plan(&scenario, &PlanOptions::default()).unwrap();
    let scratch = Scratch::new("report-plan");
    let dir = scratch.0.join("plan");
    io::write_plan_folder(
        &dir,
        FolderKind::Plan,
        &outcome.plan,
        &outcome.profile,
        &outcome.summary,
        &scenario,
        &[],
    )
    .unwrap();
    let memory = Contents::from_plan(&outcome, &dir);
    let folder = Contents::read(&dir, scenario.base_mode).unwrap();
    assert!(matches!(folder, Contents::Plan(_)));
    assert_eq!(folder.scenario_name(), scenario.name);
    let mut stems = vec!["motor-torques", "joint-speeds"];
    if scenario.base_mode == BaseMode::Controlled {
        stems.push("base-wrench");
    }
    stems.extend(["profile", "spectrum", "bodies", "clearance"]);
    assert_same(&memory, &folder, &scenario, &stems);
}

#[test]
fn a_simulation_and_a_comparison_in_memory_and_read_back_give_the_same_report() {
    let scenario = Scenario::load(None).unwrap();
    let scratch = Scratch::new("report-sim");

    let plan = study::plan(&scenario, &PlanOptions::default()).unwrap();
    let plan_dir = scratch.0.join("plan");
    io::write_plan_folder(
        &plan_dir,
        FolderKind::Plan,
        &plan.plan,
        &plan.profile,
        &plan.summary,
        &scenario,
        &[],
    )
    .unwrap();
    let options = SimulateOptions {
        settle: 1.0,
        plan_source: plan_dir.clone(),
        plan_scenario: scenario.name.clone(),
        ..SimulateOptions::default()
    };
    let run = study::simulate(&scenario, &plan.plan, &options, &mut |_| {}).unwrap();
    let sim_dir = scratch.0.join("sim");
    io::write_sim_folder(&sim_dir, &run, &scenario, &[]).unwrap();
    let memory = Contents::from_simulation(&plan, &run);
    let folder = Contents::read(&sim_dir, scenario.base_mode).unwrap();
    assert!(matches!(folder, Contents::Simulate(..)));
    let base = format!("joint-angles-{}-base", run.base);
    let mut stems = vec![
        base.as_str(),
        "tracking-error",
        "motor-torques",
        "joint-speeds",
    ];
    if scenario.base_mode == BaseMode::Controlled {
        stems.push("base-wrench");
    }
    stems.extend(["profile", "spectrum", "bodies", "clearance"]);
    assert_same(&memory, &folder, &scenario, &stems);

    let compare_dir = scratch.0.join("compare");
    let options = CompareOptions {
        settle: 1.0,
        out: compare_dir.clone(),
    };
    let comparison = study::compare(&scenario, &options, &mut |_| {}).unwrap();
    io::write_compare_folder(&compare_dir, &comparison, &scenario, &[]).unwrap();
    let memory = Contents::from_comparison(&comparison, &compare_dir, scenario.base_mode);
    let folder = Contents::read(&compare_dir, scenario.base_mode).unwrap();
    assert!(matches!(folder, Contents::Compare(_)));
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
    assert_same(&memory, &folder, &scenario, &stems);
}

#[test]
fn a_folder_from_another_scenario_is_refused_by_name() {
    let scenario = Scenario::load(None).unwrap();
    let outcome = study::plan(&scenario, &PlanOptions::default()).unwrap();
    let contents = Contents::from_plan(&outcome, Path::new("plan"));
    let mut other = scenario.clone();
    other.name = "another".into();
    let msg = contents
        .check_scenario(Path::new("plan"), &other)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains(&format!("made with scenario '{}'", scenario.name))
            && msg.contains("'another' is loaded"),
        "{msg}"
    );
}
