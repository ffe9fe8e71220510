//! The minimum-time free-form time law on the three cases of section 6.1: within 1 % of the
//! independent NLP figures, never longer than the bounded-snap optimum, every limit held by a
//! dense check and by an independent evaluation of the exported time law through the rigid-body
//! dynamics themselves, a local optimum (refining M does not lengthen it, perturbations that
//! shorten it break a limit), tracking in simulation, and clear errors for bad input.

mod common;

use common::optimize::{scenario_path, Case};
use flextraj::dynamics::algorithms as alg;
use flextraj::dynamics::Workspace;
use flextraj::feedforward::Instant;
use flextraj::optimize::free::{optimize_free, FreeSettings, FreeSolution};
use flextraj::optimize::{optimize, OptimizeError, Settings, Solution};
use flextraj::plan::{peaks, PeakScratch};
use flextraj::profile::Profile;
use flextraj::scenario::{BaseMode, Origin, Scenario, ScenarioFile, BUILTIN_SCENARIO};
use nalgebra::{Matrix4, Vector4};
use rand::{Rng, SeedableRng};
use serde_json::Value;
use std::sync::OnceLock;

impl Case {
    fn bounded_snap(&self) -> Solution {
        optimize(&self.problem(), &Settings::default(), &mut |_| {}).expect("bounded-snap")
    }

    fn free(&self, warm: &Profile, intervals: usize) -> FreeSolution {
        let settings = FreeSettings {
            intervals,
            ..FreeSettings::default()
        };
        optimize_free(&self.problem(), &settings, warm).expect("free-form optimum")
    }

    /// The worst ratio over a dense grid of every segment (both ends, so both sides of every
    /// switch), from the feedforward directly.
    fn dense_worst(&self, profile: &Profile) -> f64 {
        let mut scratch = self.ff.scratch();
        let mut at = Instant::new(self.ff.dof());
        let mut values = vec![0.0; self.constraints.channels().len()];
        let mut worst = 0.0f64;
        for seg in profile.segments().iter().filter(|s| s.duration > 0.0) {
            let pts = ((seg.duration * 2e3).ceil() as usize).max(32);
            for k in 0..=pts {
                self.ff.eval(
                    &seg.state_at(seg.duration * k as f64 / pts as f64),
                    &mut scratch,
                    &mut at,
                );
                self.constraints.values(&at, &mut values);
                for (y, inv) in values.iter().zip(self.constraints.inverse_limits()) {
                    worst = worst.max(y.abs() * inv);
                }
            }
        }
        worst
    }

    fn exact_worst(&self, profile: &Profile, ps: &mut PeakScratch) -> f64 {
        self.constraints
            .worst_of_peaks(&peaks(&self.ff, profile, ps))
            .ratio
    }

    /// The shortest duration of the motions of `profile`'s shape (time-scaled), by bisection on
    /// the scale with the exact continuous-time peaks.
    fn shortest_scaled(&self, profile: &Profile, ps: &mut PeakScratch) -> f64 {
        let (mut lo, mut hi) = (0.8f64, 1.25f64);
        let feasible = |c: f64, ps: &mut PeakScratch| {
            self.exact_worst(&profile.time_scaled(c).unwrap(), ps) <= 1.0
        };
        assert!(feasible(lo, ps) && !feasible(hi, ps));
        for _ in 0..30 {
            let mid = (lo * hi).sqrt();
            if feasible(mid, ps) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        profile.duration() / lo
    }
}

/// Case 1 solved once, shared by the tests that probe its optimum.
fn case1() -> &'static (Case, Solution, FreeSolution) {
    static CASE: OnceLock<(Case, Solution, FreeSolution)> = OnceLock::new();
    CASE.get_or_init(|| {
        let case = Case::load("case1_free.toml");
        let bs = case.bounded_snap();
        let free = case.free(&bs.profile, 300);
        (case, bs, free)
    })
}

/// The independent NLP figures of the issue (300 equal intervals, s). They were computed for
/// the former case-study path, which `scenarios/legacy/` keeps for that reason.
const REFERENCE: [(&str, f64); 3] = [
    ("legacy/case1_free.toml", 9.35),
    ("legacy/case2_free_speed.toml", 11.96),
    ("legacy/case3_controlled.toml", 11.24),
];

#[test]
fn the_three_cases_reach_the_reference_and_hold_every_limit() {
    for (file, reference) in REFERENCE {
        let case = Case::load(file);
        let bs = case.bounded_snap();
        let free = case.free(&bs.profile, 300);
        let t = free.duration;
        assert!(
            t <= 1.01 * reference,
            "{file}: T_f {t} s, the NLP reaches {reference} s"
        );
        assert!(
            t < bs.duration,
            "{file}: {t} s vs bounded-snap {} s",
            bs.duration
        );
        assert_eq!(free.profile.segments().len(), 300);
        assert!(free.converged, "{file}: {} iterations", free.iterations);
        // No interval shorter than one control period.
        for s in free.profile.segments() {
            assert!(
                s.duration >= 1.0 / 400.0,
                "{file}: interval {} s",
                s.duration
            );
        }
        let dense = case.dense_worst(&free.profile);
        assert!(dense <= 1.0, "{file}: dense ratio {dense}");
        assert!(dense >= 0.999, "{file}: not tight, dense ratio {dense}");
        assert!(
            free.worst.ratio <= 1.0 && free.sampled.ratio <= 1.0,
            "{file}"
        );
        // The plan is the law's.
        assert_eq!(free.plan.duration, free.duration);
    }
}

#[test]
fn a_perturbation_that_shortens_the_optimum_breaks_a_limit() {
    let (case, _, free) = case1();
    let mut ps = PeakScratch::new(&case.ff);
    let p = &free.profile;
    // 0.1 % faster: over the limit.
    let faster = p.time_scaled(1.001).unwrap();
    assert!(case.exact_worst(&faster, &mut ps) > 1.0);
    // Random changes of the snaps, kept rest to rest, then run as fast as the exact peaks allow:
    // none is shorter than the optimum.
    let h: Vec<f64> = p.segments().iter().map(|s| s.duration).collect();
    let snaps: Vec<f64> = p.segments().iter().map(|s| s.snap).collect();
    let scale = snaps.iter().fold(0.0f64, |a, s| a.max(s.abs()));
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    for trial in 0..4 {
        let mut w: Vec<f64> = snaps
            .iter()
            .map(|s| s + 0.01 * scale * rng.random_range(-1.0..1.0))
            .collect();
        rest_to_rest(&h, &mut w, p.distance());
        let perturbed = Profile::from_pieces(&h, &w).unwrap();
        let t = case.shortest_scaled(&perturbed, &mut ps);
        assert!(
            t >= free.duration * (1.0 - 1e-4),
            "trial {trial}: perturbed law reaches {t} s, the optimum {} s",
            free.duration
        );
    }
}

/// The least-norm change of the snaps `w` on pieces `h` that makes the chain from rest end at
/// rest at `distance`.
fn rest_to_rest(h: &[f64], w: &mut [f64], distance: f64) {
    let total: f64 = h.iter().sum();
    let mut t0 = 0.0;
    let mut columns = Vec::with_capacity(h.len());
    for &hk in h {
        // The state a unit snap on this piece leaves, carried to the end by free motion.
        let r = total - t0 - hk;
        let e = [hk.powi(4) / 24.0, hk.powi(3) / 6.0, hk * hk / 2.0, hk];
        columns.push(Vector4::new(
            e[0] + r * e[1] + r * r / 2.0 * e[2] + r.powi(3) / 6.0 * e[3],
            e[1] + r * e[2] + r * r / 2.0 * e[3],
            e[2] + r * e[3],
            e[3],
        ));
        t0 += hk;
    }
    let mut gram = Matrix4::zeros();
    let mut end = Vector4::zeros();
    for (c, wk) in columns.iter().zip(w.iter()) {
        gram += c * c.transpose();
        end += c * *wk;
    }
    let y = gram.try_inverse().unwrap() * (end - Vector4::new(distance, 0.0, 0.0, 0.0));
    for (c, wk) in columns.iter().zip(w.iter_mut()) {
        *wk -= c.dot(&y);
    }
}

#[test]
fn refining_the_grid_does_not_lengthen_the_law() {
    let (case, bs, _) = case1();
    let coarse = case.free(&bs.profile, 100);
    let fine = case.free(&bs.profile, 200);
    assert!(
        fine.duration <= coarse.duration * (1.0 + 1e-4),
        "M = 200: {} s, M = 100: {} s",
        fine.duration,
        coarse.duration
    );
    assert!(case.dense_worst(&coarse.profile) <= 1.0);
    assert!(case.dense_worst(&fine.profile) <= 1.0);
}

/// λ … λ⁗ at `t` from a time-law record (JSON), by its own Taylor polynomial.
fn record_eval(record: &Value, t: f64, piece: usize) -> [f64; 5] {
    let b = record["breakpoints"].as_array().unwrap();
    let p = &record["pieces"][piece];
    let tau = t - b[piece].as_f64().unwrap();
    let x: Vec<f64> = p["start"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let s = p["snap"].as_f64().unwrap();
    let f = |k: i32| tau.powi(k) / [1.0, 1.0, 2.0, 6.0, 24.0][k as usize];
    [
        x[0] + x[1] * f(1) + x[2] * f(2) + x[3] * f(3) + s * f(4),
        x[1] + x[2] * f(1) + x[3] * f(2) + s * f(3),
        x[2] + x[3] * f(1) + s * f(2),
        x[3] + s * f(1),
        s,
    ]
}

/// The rigid-body joint torque τ (and the base wrench of a controlled base) at λ(t) on the
/// straight path q = q_a + λ (q_b − q_a), straight from the dynamics algorithms.
fn rigid(
    case: &Case,
    ws: &mut Workspace,
    qa: &[f64],
    dq: &[f64],
    jet: &[f64; 5],
) -> (Vec<f64>, [f64; 6]) {
    let model = &case.scenario.model;
    let q: Vec<f64> = qa.iter().zip(dq).map(|(a, d)| a + jet[0] * d).collect();
    let qd: Vec<f64> = dq.iter().map(|d| jet[1] * d).collect();
    let qdd: Vec<f64> = dq.iter().map(|d| jet[2] * d).collect();
    match case.scenario.base_mode {
        BaseMode::Free => {
            let r = alg::free_inverse_dynamics_zero_momentum(model, ws, &q, &qd, &qdd).unwrap();
            (r.tau.as_slice().to_vec(), [0.0; 6])
        }
        BaseMode::Controlled => {
            let f = alg::hold_wrench(model, ws, &q, &qd, &qdd).unwrap();
            let v = f.to_vector();
            let wrench = [v[0], v[1], v[2], v[3], v[4], v[5]];
            (ws.tau().as_slice().to_vec(), wrench)
        }
        BaseMode::Fixed => (
            alg::rnea(model, ws, &q, &qd, &qdd)
                .unwrap()
                .as_slice()
                .to_vec(),
            [0.0; 6],
        ),
    }
}

#[test]
fn the_exported_law_holds_every_limit_by_an_independent_evaluation() {
    for (file, _) in [REFERENCE[0], REFERENCE[2]] {
        let case = Case::load(file);
        let bs = case.bounded_snap();
        let free = case.free(&bs.profile, 300);
        let text = serde_json::to_string(&free.profile.to_record()).unwrap();
        let record: Value = serde_json::from_str(&text).unwrap();
        // The path's two waypoints, read from the scenario file itself.
        let toml_text = std::fs::read_to_string(scenario_path(file)).unwrap();
        let table: toml::Table = toml_text.parse().unwrap();
        let wp: Vec<Vec<f64>> = table["path"]["waypoints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                r.as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_float().unwrap())
                    .collect()
            })
            .collect();
        assert_eq!(wp.len(), 2, "{file}: a straight path");
        let dq: Vec<f64> = wp[1].iter().zip(&wp[0]).map(|(b, a)| b - a).collect();
        let model = &case.scenario.model;
        let mut ws = Workspace::new(model);
        let limits = &case.scenario.limits;
        let tau_max = limits.motor_torque.clone().unwrap();
        let qd_max = limits.joint_speed.clone();
        let fb_max: Option<Vec<f64>> = match (limits.base_torque, limits.base_force) {
            (Some(n), Some(f)) => Some(n.iter().chain(&f).copied().collect()),
            _ => None,
        };
        let b: Vec<f64> = record["breakpoints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let delta = 1e-3;
        let mut worst = 0.0f64;
        for piece in 0..b.len() - 1 {
            for k in 0..=6 {
                let t = b[piece] + (b[piece + 1] - b[piece]) * k as f64 / 6.0;
                // τ and its time derivatives by a five-point stencil on the piece's own
                // polynomial (its smooth continuation past the ends: the one-sided limits).
                let taus: Vec<(Vec<f64>, [f64; 6])> = (-2..=2)
                    .map(|i| {
                        let jet = record_eval(&record, t + i as f64 * delta, piece);
                        rigid(&case, &mut ws, &wp[0], &dq, &jet)
                    })
                    .collect();
                let jet = record_eval(&record, t, piece);
                for (i, d) in model.drives().iter().enumerate() {
                    let f: Vec<f64> = taus.iter().map(|(tau, _)| tau[i]).collect();
                    let tau1 = (-f[4] + 8.0 * f[3] - 8.0 * f[1] + f[0]) / (12.0 * delta);
                    let tau2 = (-f[4] + 16.0 * f[3] - 30.0 * f[2] + 16.0 * f[1] - f[0])
                        / (12.0 * delta * delta);
                    let (k_s, n_g) = (d.stiffness, d.gear_ratio);
                    let q1 = jet[1] * dq[i];
                    let q2 = jet[2] * dq[i];
                    let qm1 = n_g / k_s * (tau1 + k_s * q1);
                    let qm2 = n_g / k_s * (tau2 + k_s * q2);
                    let tau_m = d.motor_inertia * qm2 + d.motor_damping * qm1 + f[2] / n_g;
                    worst = worst.max(tau_m.abs() / tau_max[i]);
                    if let Some(l) = &qd_max {
                        worst = worst.max(q1.abs() / l[i]);
                    }
                }
                if let Some(l) = &fb_max {
                    for (c, lim) in l.iter().enumerate() {
                        worst = worst.max(taus[2].1[c].abs() / lim);
                    }
                }
            }
        }
        assert!(
            worst <= 1.0 + 1e-6,
            "{file}: independent worst ratio {worst}"
        );
        // The independent evaluation sees the optimiser's binding limit.
        assert!(
            worst >= free.worst.ratio * (1.0 - 1e-3),
            "{file}: independent {worst} vs optimiser {}",
            free.worst.ratio
        );
    }
}

#[test]
fn the_exported_law_plans_again_and_its_plan_tracks_in_simulation() {
    let (case, _, free) = case1();
    // The record through a file and back: the same law, the same plan.
    let file = std::env::temp_dir().join(format!("flextraj-timelaw-{}.json", std::process::id()));
    std::fs::write(
        &file,
        serde_json::to_string_pretty(&free.profile.to_record()).unwrap(),
    )
    .unwrap();
    let record: flextraj::profile::TimeLaw =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let _ = std::fs::remove_file(&file);
    let law = Profile::from_record(&record).unwrap();
    assert_eq!(law.duration(), free.duration);
    let plan = flextraj::plan::sample(&case.ff, &law, 400.0).unwrap();
    assert_eq!(plan.t.len(), free.plan.t.len());
    assert_eq!(plan.q_m, free.plan.q_m);
    // The optimised plan tracks: position drive, zero-order hold at 400 Hz.
    let options = flextraj::study::SimulateOptions {
        settle: 5.0,
        ..Default::default()
    };
    let run = flextraj::study::simulate(&case.scenario, &free.plan, &options, &mut |_| {})
        .expect("simulation");
    for j in &run.summary.metrics.joints {
        let residual = j.residual_vibration.unwrap();
        assert!(
            j.max_motion <= 1e-8 && residual <= 1e-8,
            "{}: {} rad during, {residual} rad after",
            j.name,
            j.max_motion
        );
    }
}

#[test]
fn bad_input_is_a_clear_error() {
    let (case, bs, _) = case1();
    let problem = case.problem();
    let err = optimize_free(
        &problem,
        &FreeSettings {
            intervals: 0,
            ..FreeSettings::default()
        },
        &bs.profile,
    )
    .unwrap_err();
    assert!(err.to_string().contains("intervals = 0"), "{err}");
    // 10 000 intervals over the 11.3 s of the warm start would last 1.1 ms < 2.5 ms.
    let err = optimize_free(
        &problem,
        &FreeSettings {
            intervals: 10_000,
            ..FreeSettings::default()
        },
        &bs.profile,
    )
    .unwrap_err();
    let OptimizeError::IntervalTooShort { max, .. } = &err else {
        panic!("expected IntervalTooShort, got {err}");
    };
    assert_eq!(*max, (bs.duration * 400.0).floor() as usize);
    assert!(
        err.to_string().contains("shorter than one control period"),
        "{err}"
    );
    // A path whose static torque breaks a limit: no time law at any speed.
    let mut text = BUILTIN_SCENARIO.to_string();
    for (from, to) in [
        ("gravity = [0.0, 0.0, 0.0]", "gravity = [0.0, 0.0, -9.81]"),
        ("mode = \"free\"", "mode = \"fixed\""),
    ] {
        assert!(text.contains(from));
        text = text.replacen(from, to, 1);
    }
    let file = ScenarioFile::parse(&text, &Origin::Builtin).unwrap();
    let heavy = Case::from(Scenario::build(file, Origin::Builtin).unwrap());
    let warm = Profile::recursive(heavy.scenario.eta, 1.0).unwrap();
    let err = optimize_free(&heavy.problem(), &FreeSettings::default(), &warm).unwrap_err();
    assert!(
        matches!(err, OptimizeError::Infeasible { .. })
            && err.to_string().contains("no time law can satisfy it"),
        "{err}"
    );
}

#[test]
fn the_bounded_snap_search_respects_a_shortest_snap_phase() {
    let (case, bs, _) = case1();
    let k = 4.0;
    let settings = Settings {
        min_snap_periods: k,
        ..Settings::default()
    };
    let s = optimize(&case.problem(), &settings, &mut |_| {}).expect("optimum");
    let shortest = flextraj::optimize::shortest_snap_phase(&s.profile);
    assert!(
        shortest >= k / 400.0 * (1.0 - 1e-12),
        "shortest snap phase {shortest} s"
    );
    // The unbounded optimum's snap phases are shorter than one period; the bound costs time,
    // and the result still holds every limit.
    assert!(flextraj::optimize::shortest_snap_phase(&bs.profile) < 1.0 / 400.0);
    assert!(
        s.duration >= bs.duration * (1.0 - 1e-6),
        "{} vs {}",
        s.duration,
        bs.duration
    );
    assert!(case.dense_worst(&s.profile) <= 1.0);
    let bad = Settings {
        min_snap_periods: -1.0,
        ..Settings::default()
    };
    let err = optimize(&case.problem(), &bad, &mut |_| {}).unwrap_err();
    assert!(err.to_string().contains("min_snap_periods"), "{err}");
}
