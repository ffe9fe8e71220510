//! The virtual testbed under model error: the gain of inversion over a grid of plant/model
//! factors, checked against an independent integration of the error equation; the loop delay;
//! determinism; the shipped mis-identified scenario.

use flextraj_profile::Limits;
use flextraj_testbed::inversion::Reference;
use flextraj_testbed::{
    mismatch_grid, run_testbed, BoundedSnapMove, CommandKind, GridPoint, MismatchGrid, Scenario,
    SecondOrder,
};

fn quiet() -> Scenario {
    let mut s = Scenario::default();
    s.control_loop.vision_noise_std = 0.0;
    s
}

fn ratio(points: &[GridPoint], w: f64, duration: f64) -> f64 {
    points
        .iter()
        .find(|p| p.natural_frequency_factor == w && p.duration == duration)
        .unwrap()
        .ratio
}

#[test]
fn an_exact_model_removes_nearly_all_the_error() {
    let grid = MismatchGrid {
        natural_frequency_factors: vec![1.0],
        damping_ratio_factors: vec![1.0],
    };
    let points = mismatch_grid(&quiet(), &grid).unwrap();
    assert_eq!(points.len(), 2);
    let p10 = points.iter().find(|p| p.duration == 10.0).unwrap();
    assert!(p10.naive_rmse > 0.1, "{p10:?}");
    assert!(p10.ratio < 1e-3, "{p10:?}");
    assert_eq!(p10.ratio, p10.inverted_rmse / p10.naive_rmse);
}

#[test]
fn the_gain_shrinks_monotonically_away_from_the_identified_frequency() {
    let factors = vec![0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3];
    let grid = MismatchGrid {
        natural_frequency_factors: factors.clone(),
        damping_ratio_factors: vec![1.0],
    };
    let points = mismatch_grid(&quiet(), &grid).unwrap();
    assert_eq!(points.len(), factors.len() * 2);
    for duration in [10.0, 20.0] {
        let r: Vec<f64> = factors
            .iter()
            .map(|&w| ratio(&points, w, duration))
            .collect();
        // Falling towards 1.0 (index 3), rising after it.
        for i in 0..3 {
            assert!(r[i] > r[i + 1], "{duration} s: {r:?}");
        }
        for i in 3..6 {
            assert!(r[i] < r[i + 1], "{duration} s: {r:?}");
        }
        // A 10 % error already leaves a tenth of the naive error or more.
        assert!(r[2] > 0.1 && r[4] > 0.1, "{duration} s: {r:?}");
    }
}

/// The tracking error of a command through the true plant, integrated independently of the
/// testbed (RK4 on the continuous error equation, no zero-order hold): with the true plant
/// q̈ + a₁q̇ + a₀q = a₀u,
///   naive    (u = q_d):           ë + a₁ė + a₀e = −q̈_d − a₁q̇_d,
///   inverted (u = G_m⁻¹ q_d):      ë + a₁ė + a₀e = (ρ − 1) q̈_d + (ρ a₁ᵐ − a₁) q̇_d,  ρ = a₀/a₀ᵐ.
fn error_by_rk4(
    model: &SecondOrder,
    truth: &SecondOrder,
    reference: &BoundedSnapMove,
    inverted: bool,
    t_end: f64,
    h: f64,
) -> Vec<f64> {
    let (a1m, a0m) = model.denominator();
    let (a1, a0) = truth.denominator();
    let rho = a0 / a0m;
    let force = |t: f64| {
        let r = reference.eval(t);
        if inverted {
            (rho - 1.0) * r[2] + (rho * a1m - a1) * r[1]
        } else {
            -r[2] - a1 * r[1]
        }
    };
    let f = |t: f64, x: [f64; 2]| [x[1], force(t) - a1 * x[1] - a0 * x[0]];
    let sub = 50;
    let d = h / sub as f64;
    let mut x = [0.0, 0.0];
    let mut out = vec![0.0];
    let samples = (t_end / h).round() as usize;
    for k in 0..samples {
        for j in 0..sub {
            let t = k as f64 * h + j as f64 * d;
            let k1 = f(t, x);
            let k2 = f(
                t + d / 2.0,
                [x[0] + d / 2.0 * k1[0], x[1] + d / 2.0 * k1[1]],
            );
            let k3 = f(
                t + d / 2.0,
                [x[0] + d / 2.0 * k2[0], x[1] + d / 2.0 * k2[1]],
            );
            let k4 = f(t + d, [x[0] + d * k3[0], x[1] + d * k3[1]]);
            for i in 0..2 {
                x[i] += d / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        out.push(x[0]);
    }
    out
}

#[test]
fn the_mis_identified_residual_matches_the_error_equation() {
    for (w, z) in [(0.8, 1.0), (1.2, 0.5), (0.55, 0.5)] {
        let mut s = quiet();
        s.plant.natural_frequency_factor = w;
        s.plant.damping_ratio_factor = z;
        let report = run_testbed(&s).unwrap();
        let model = SecondOrder::paper();
        let truth = model.scaled(w, z).unwrap();
        let [v, a, j, sn] = s.moves.eta_shape;
        for (trace, &duration) in report.traces.iter().zip(&s.moves.durations) {
            let reference = BoundedSnapMove::with_duration(
                Limits::new(v, a, j, sn).unwrap(),
                duration,
                s.moves.start,
                s.moves.distance,
            )
            .unwrap();
            let h = 1.0 / s.control_loop.rate_hz;
            let t_end = duration + s.moves.settle;
            for (inverted, link) in [(false, &trace.naive_link), (true, &trace.inverted_link)] {
                let expected = error_by_rk4(&model, &truth, &reference, inverted, t_end, h);
                // The held naive command is smooth; the inverted one carries q̈_d, and its
                // midpoint correction the profile's snap jumps, an O(h²) local error at each
                // breakpoint (5e-4 of the error at 20 Hz, 1e-5 at 40 Hz for ω × 0.8).
                let tolerance = if inverted { 2e-3 } else { 1e-6 };
                assert_eq!(expected.len(), link.len());
                let scale = expected.iter().fold(0.0f64, |m, e| m.max(e.abs()));
                let worst = link
                    .iter()
                    .zip(&trace.q_d)
                    .zip(&expected)
                    .fold(0.0f64, |m, ((q, qd), e)| m.max((q - qd - e).abs()));
                assert!(
                    worst < tolerance * scale,
                    "ω×{w} ζ×{z}, {duration} s, inverted {inverted}: {worst:e} of {scale:e}"
                );
                let rmse =
                    (expected.iter().map(|e| e * e).sum::<f64>() / expected.len() as f64).sqrt();
                let kind = if inverted {
                    CommandKind::Inverted
                } else {
                    CommandKind::Naive
                };
                let case = report.case(duration, kind).unwrap();
                assert!((case.noise_free_rmse / rmse - 1.0).abs() < tolerance);
            }
        }
    }
}

#[test]
fn a_loop_delay_shifts_the_link_by_whole_samples() {
    let mut s = quiet();
    s.plant.natural_frequency_factor = 0.9;
    let base = run_testbed(&s).unwrap();
    let d = 7;
    s.control_loop.delay_samples = d;
    let late = run_testbed(&s).unwrap();
    for (a, b) in base.traces.iter().zip(&late.traces) {
        assert_eq!(a.inverted_command, b.inverted_command);
        for (x, y) in [
            (&a.naive_link, &b.naive_link),
            (&a.inverted_link, &b.inverted_link),
        ] {
            assert!(y[..d].iter().all(|&q| q == s.moves.start));
            for k in d..y.len() {
                assert!((y[k] - x[k - d]).abs() < 1e-12, "sample {k}");
            }
        }
    }
    // Lateness costs the inverted command accuracy.
    let inv = |r: &flextraj_testbed::TestbedReport| {
        r.case(10.0, CommandKind::Inverted).unwrap().noise_free_rmse
    };
    assert!(inv(&late) > inv(&base));
    // A delay longer than the settling window is refused by name.
    s.control_loop.delay_samples = 10_000;
    let e = run_testbed(&s).unwrap_err().to_string();
    assert!(e.contains("delay_samples") && e.contains("10000"), "{e}");
}

#[test]
fn the_grid_is_deterministic_for_a_seed() {
    let grid = MismatchGrid {
        natural_frequency_factors: vec![0.9, 1.1],
        damping_ratio_factors: vec![0.5, 2.0],
    };
    let s = Scenario::default();
    let a = mismatch_grid(&s, &grid).unwrap();
    assert_eq!(a, mismatch_grid(&s, &grid).unwrap());
    assert_eq!(a.len(), 8);
    let mut other = s.clone();
    other.trials.seed += 1;
    let b = mismatch_grid(&other, &grid).unwrap();
    assert!(a
        .iter()
        .zip(&b)
        .all(|(x, y)| x.inverted_rmse != y.inverted_rmse
            && x.inverted_noise_free_rmse == y.inverted_noise_free_rmse));
    // The scenario's own factors do not matter: the grid replaces them.
    let mut shifted = s.clone();
    shifted.plant.natural_frequency_factor = 3.0;
    assert_eq!(a, mismatch_grid(&shifted, &grid).unwrap());
}

#[test]
fn bad_grids_are_refused_by_name() {
    let s = Scenario::default();
    let e = mismatch_grid(
        &s,
        &MismatchGrid {
            natural_frequency_factors: vec![1.0, -0.5],
            damping_ratio_factors: vec![1.0],
        },
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("natural-frequency factor") && e.contains("-0.5"),
        "{e}"
    );
    let e = mismatch_grid(
        &s,
        &MismatchGrid {
            natural_frequency_factors: vec![1.0],
            damping_ratio_factors: vec![],
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("damping-ratio factors"), "{e}");
}

#[test]
fn the_mis_identified_scenario_gives_the_papers_modest_gains() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/testbed_misidentified.toml"
    );
    let s: Scenario = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let report = run_testbed(&s).unwrap();
    let rmse = |d, k| report.case(d, k).unwrap().mean_rmse;
    let paper = [0.308, 0.242, 0.107, 0.082];
    let ours = [
        rmse(10.0, CommandKind::Naive),
        rmse(10.0, CommandKind::Inverted),
        rmse(20.0, CommandKind::Naive),
        rmse(20.0, CommandKind::Inverted),
    ];
    // Inversion helps both moves, modestly (paper: by 21 % and 23 %).
    for (naive, inverted) in [(ours[0], ours[1]), (ours[2], ours[3])] {
        let gain = 1.0 - inverted / naive;
        assert!((0.1..0.4).contains(&gain), "{ours:?}");
    }
    // Each entry within 20 % of the paper's.
    for (o, p) in ours.iter().zip(paper) {
        assert!((o / p - 1.0).abs() < 0.2, "{ours:?} vs {paper:?}");
    }
    // Against the exact model of the same moves, inversion is worth far more.
    let mut exact = s.clone();
    exact.plant.natural_frequency_factor = 1.0;
    exact.plant.damping_ratio_factor = 1.0;
    let e = run_testbed(&exact).unwrap();
    let gain = |r: &flextraj_testbed::TestbedReport| {
        1.0 - r.case(10.0, CommandKind::Inverted).unwrap().mean_rmse
            / r.case(10.0, CommandKind::Naive).unwrap().mean_rmse
    };
    assert!(gain(&e) > 0.7 && gain(&e) > 2.0 * gain(&report));
}
