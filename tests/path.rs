//! Tests of joint-space paths: exact polynomials, finite differences, C⁴ continuity, an
//! independent construction of the natural quintic spline, and the joint-limit check.
//!
//! Random cases: `FLEXTRAJ_STRESS_CASES=10000 cargo test --test path` runs many more.

mod common;

use approx::assert_relative_eq;
use common::{stress_cases, Q_A, Q_B};
use flextraj::path::{
    check_limits, Jet, JointLine, Knots, LimitExit, Path, PathError, QuinticSpline,
};
use flextraj::trajectory::{chain_rule, desired};
use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn eval<P: Path + ?Sized>(path: &P, lambda: f64) -> Jet {
    let mut jet = Jet::new(path.dof());
    path.eval(lambda, &mut jet);
    jet
}

/// Random waypoints: `count` points of `dof` joints, each step at least 0.05 rad long.
fn random_waypoints(rng: &mut StdRng, count: usize, dof: usize) -> Vec<Vec<f64>> {
    let mut points = vec![(0..dof)
        .map(|_| rng.random_range(-1.0..1.0))
        .collect::<Vec<_>>()];
    while points.len() < count {
        let last = points.last().unwrap();
        let step: Vec<f64> = (0..dof).map(|_| rng.random_range(-0.6..0.6)).collect();
        if step.iter().map(|s| s * s).sum::<f64>().sqrt() > 0.05 {
            points.push(last.iter().zip(&step).map(|(a, s)| a + s).collect());
        }
    }
    points
}

#[test]
fn line_is_exact() {
    let line = JointLine::new(&Q_A, &Q_B).unwrap();
    for &lambda in &[0.0, 0.3, 1.0] {
        let jet = eval(&line, lambda);
        for j in 0..7 {
            assert_relative_eq!(
                jet.order(0)[j],
                Q_A[j] + lambda * (Q_B[j] - Q_A[j]),
                epsilon = 1e-15
            );
            assert_relative_eq!(jet.order(1)[j], Q_B[j] - Q_A[j], epsilon = 1e-15);
            for k in 2..=4 {
                assert_eq!(jet.order(k)[j], 0.0);
            }
        }
    }
    assert_eq!(line.end(), Q_B.to_vec());
}

/// Central differences of order k − 1 against the analytic order k, at random λ off the knots.
fn check_finite_differences<P: Path>(path: &P, knots: &[f64], rng: &mut StdRng) {
    let step = 1e-5;
    for _ in 0..20 {
        let lambda: f64 = rng.random_range(0.01..0.99);
        if knots.iter().any(|k| (k - lambda).abs() < 3.0 * step) {
            continue;
        }
        let (lo, mid, hi) = (
            eval(path, lambda - step),
            eval(path, lambda),
            eval(path, lambda + step),
        );
        for k in 1..=4 {
            for j in 0..path.dof() {
                let fd = (hi.order(k - 1)[j] - lo.order(k - 1)[j]) / (2.0 * step);
                let exact = mid.order(k)[j];
                // Error of the central difference: step²/6 · |q^(k+2)|, plus rounding.
                let scale = 1.0 + exact.abs() + mid.order(k.min(3) + 1)[j].abs();
                assert!(
                    (fd - exact).abs() < 1e-5 * scale,
                    "order {k}, joint {j}, λ = {lambda}: fd {fd} vs exact {exact}"
                );
            }
        }
    }
}

#[test]
fn spline_derivatives_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(1);
    for _ in 0..stress_cases(10) {
        let count = rng.random_range(2..9);
        let points = random_waypoints(&mut rng, count, 3);
        let spline = QuinticSpline::new(&points, Knots::ChordLength).unwrap();
        check_finite_differences(&spline, spline.knots(), &mut rng);
    }
}

#[test]
fn spline_interpolates_and_is_natural_at_the_ends() {
    let mut rng = StdRng::seed_from_u64(2);
    for _ in 0..stress_cases(20) {
        let count = rng.random_range(2..12);
        let points = random_waypoints(&mut rng, count, 4);
        for knots in [Knots::ChordLength, Knots::Uniform] {
            let spline = QuinticSpline::new(&points, knots).unwrap();
            for (i, &knot) in spline.knots().iter().enumerate() {
                let jet = eval(&spline, knot);
                for (q, waypoint) in jet.order(0).iter().zip(&points[i]) {
                    assert_relative_eq!(*q, *waypoint, epsilon = 1e-12);
                }
            }
            for end in [0.0, 1.0] {
                let jet = eval(&spline, end);
                // q‴ and q⁗ vanish at the ends, to 1e-9 of the size of the interior values.
                let scale = (0..spline.pieces())
                    .map(|i| {
                        eval(&spline, spline.knots()[i])
                            .order(4)
                            .iter()
                            .fold(1.0f64, |m, v| m.max(v.abs()))
                    })
                    .fold(1.0, f64::max);
                for j in 0..4 {
                    assert!(
                        jet.order(3)[j].abs() < 1e-9 * scale,
                        "q‴({end}) = {}",
                        jet.order(3)[j]
                    );
                    assert!(
                        jet.order(4)[j].abs() < 1e-9 * scale,
                        "q⁗({end}) = {}",
                        jet.order(4)[j]
                    );
                }
            }
        }
    }
}

/// The one-sided limit at `knot` of derivative `k` of joint `j`, from the side `side` (±1).
///
/// On a piece the k-th derivative is a polynomial of degree 5 − k, so Lagrange extrapolation from
/// 6 − k points inside the piece (at knot + side·m·δ, m = 1 … 6 − k) is exact up to rounding.
fn one_sided(spline: &QuinticSpline, knot: f64, delta: f64, side: f64, k: usize, j: usize) -> f64 {
    let count = 6 - k;
    (1..=count)
        .map(|m| {
            let weight: f64 = (1..=count)
                .filter(|&l| l != m)
                .map(|l| (0.0 - l as f64) / (m as f64 - l as f64))
                .product();
            weight * eval(spline, knot + side * m as f64 * delta).order(k)[j]
        })
        .sum()
}

#[test]
fn spline_is_c4_at_the_knots() {
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..stress_cases(20) {
        let count = rng.random_range(3..10);
        let points = random_waypoints(&mut rng, count, 3);
        let spline = QuinticSpline::new(&points, Knots::ChordLength).unwrap();
        let knots = spline.knots();
        for i in 1..spline.pieces() {
            let delta = 0.1 * (knots[i] - knots[i - 1]).min(knots[i + 1] - knots[i]);
            let at_knot = eval(&spline, knots[i]);
            for k in 0..=4 {
                for j in 0..3 {
                    let left = one_sided(&spline, knots[i], delta, -1.0, k, j);
                    let right = one_sided(&spline, knots[i], delta, 1.0, k, j);
                    let scale = 1.0 + at_knot.order(k)[j].abs();
                    assert!(
                        (left - right).abs() < 1e-8 * scale,
                        "order {k}, joint {j}: {left} vs {right} at λ = {}",
                        knots[i]
                    );
                }
            }
            // q⁽⁵⁾ does jump: the extrapolation would see a jump of order 4 if one existed.
        }
    }
}

#[test]
fn spline_reproduces_quadratics_for_any_knots() {
    // A quadratic has q‴ = q⁗ = 0, so it is its own natural quintic spline.
    let mut rng = StdRng::seed_from_u64(4);
    for _ in 0..stress_cases(20) {
        let count = rng.random_range(3..10);
        let mut knots: Vec<f64> = (0..count - 2).map(|_| rng.random_range(0.0..1.0)).collect();
        knots.push(0.0);
        knots.push(1.0);
        knots.sort_by(f64::total_cmp);
        let h_min = knots.windows(2).map(|w| w[1] - w[0]).fold(1.0, f64::min);
        if h_min < 0.02 {
            continue;
        }
        // Rounding is amplified by 1/h^k in the k-th derivative and by the conditioning of
        // the interpolation for intervals from 0.02 to 0.9 side by side: the tolerance is
        // 1e-11 of the derivative scale 1/h_min^k of unit data.
        let tolerance = |k: usize| 1e-11 / h_min.powi(k as i32);
        let coef: Vec<[f64; 3]> = (0..2)
            .map(|_| {
                [
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-3.0..3.0),
                ]
            })
            .collect();
        let quad = |j: usize, l: f64| {
            [
                coef[j][0] + coef[j][1] * l + coef[j][2] * l * l,
                coef[j][1] + 2.0 * coef[j][2] * l,
                2.0 * coef[j][2],
            ]
        };
        let points: Vec<Vec<f64>> = knots
            .iter()
            .map(|&l| (0..2).map(|j| quad(j, l)[0]).collect())
            .collect();
        let spline = QuinticSpline::new(&points, Knots::Given(knots.clone())).unwrap();
        for s in 0..=50 {
            let lambda = s as f64 / 50.0;
            let jet = eval(&spline, lambda);
            for j in 0..2 {
                let exact = quad(j, lambda);
                for (k, exact) in exact.iter().enumerate() {
                    assert_relative_eq!(jet.order(k)[j], *exact, epsilon = tolerance(k));
                }
                assert!(
                    jet.order(3)[j].abs() < tolerance(3),
                    "q‴ = {}",
                    jet.order(3)[j]
                );
                assert!(
                    jet.order(4)[j].abs() < tolerance(4),
                    "q⁗ = {}",
                    jet.order(4)[j]
                );
            }
        }
    }
}

#[test]
fn collinear_waypoints_give_the_straight_line() {
    let fractions = [0.0, 0.1, 0.35, 0.4, 0.8, 1.0];
    let points: Vec<Vec<f64>> = fractions
        .iter()
        .map(|&f| Q_A.iter().zip(&Q_B).map(|(a, b)| a + f * (b - a)).collect())
        .collect();
    let spline = QuinticSpline::new(&points, Knots::ChordLength).unwrap();
    for (k, f) in spline.knots().iter().zip(fractions) {
        assert_relative_eq!(*k, f, epsilon = 1e-14);
    }
    let line = JointLine::new(&Q_A, &Q_B).unwrap();
    // Rounding in the piece coefficients is amplified by 1/h^k (shortest piece h = 0.05).
    let tolerance = |k: usize| 1e-12 / 0.05f64.powi(k as i32);
    for s in 0..=100 {
        let lambda = s as f64 / 100.0;
        let (a, b) = (eval(&spline, lambda), eval(&line, lambda));
        for k in 0..=4 {
            for j in 0..7 {
                assert_relative_eq!(a.order(k)[j], b.order(k)[j], epsilon = tolerance(k));
            }
        }
    }
    // Two waypoints are the line itself.
    let two = QuinticSpline::new(&[Q_A, Q_B], Knots::Uniform).unwrap();
    for s in 0..=10 {
        let (a, b) = (eval(&two, s as f64 / 10.0), eval(&line, s as f64 / 10.0));
        for k in 0..=4 {
            for j in 0..7 {
                assert_relative_eq!(a.order(k)[j], b.order(k)[j], epsilon = 1e-13);
            }
        }
    }
}

/// The natural quintic spline of one joint by a different construction: all 6n power-basis
/// coefficients as unknowns in one dense system (interpolation at both ends of every piece,
/// continuity of orders 1–4 at interior knots, q‴ = q⁗ = 0 at the ends).
fn dense_natural_quintic(knots: &[f64], values: &[f64]) -> Vec<[f64; 6]> {
    let n = knots.len() - 1;
    let h: Vec<f64> = knots.windows(2).map(|w| w[1] - w[0]).collect();
    let mut a = DMatrix::<f64>::zeros(6 * n, 6 * n);
    let mut b = DVector::<f64>::zeros(6 * n);
    // d^m/dλ^m of σ^k at σ (piece i): k!/(k−m)! σ^(k−m) / h^m.
    let deriv = |k: usize, m: usize, sigma: f64, h: f64| -> f64 {
        if k < m {
            return 0.0;
        }
        let ff: f64 = ((k - m + 1)..=k).map(|x| x as f64).product();
        ff * sigma.powi((k - m) as i32) / h.powi(m as i32)
    };
    let mut row = 0;
    for i in 0..n {
        for (sigma, value) in [(0.0, values[i]), (1.0, values[i + 1])] {
            for k in 0..6 {
                a[(row, 6 * i + k)] = deriv(k, 0, sigma, h[i]);
            }
            b[row] = value;
            row += 1;
        }
    }
    for i in 1..n {
        for m in 1..=4 {
            for k in 0..6 {
                a[(row, 6 * (i - 1) + k)] = deriv(k, m, 1.0, h[i - 1]);
                a[(row, 6 * i + k)] = -deriv(k, m, 0.0, h[i]);
            }
            row += 1;
        }
    }
    for m in [3, 4] {
        for k in 0..6 {
            a[(row, k)] = deriv(k, m, 0.0, h[0]);
            a[(row + 1, 6 * (n - 1) + k)] = deriv(k, m, 1.0, h[n - 1]);
        }
        row += 2;
    }
    assert_eq!(row, 6 * n);
    let x = a.lu().solve(&b).expect("dense system solvable");
    (0..n)
        .map(|i| std::array::from_fn(|k| x[6 * i + k]))
        .collect()
}

#[test]
fn spline_matches_an_independent_dense_construction() {
    let mut rng = StdRng::seed_from_u64(5);
    for _ in 0..stress_cases(20) {
        // Two waypoints leave the dense system singular (a free quadratic); see the line test.
        let count = rng.random_range(3..10);
        let points = random_waypoints(&mut rng, count, 2);
        let spline = QuinticSpline::new(&points, Knots::ChordLength).unwrap();
        let knots = spline.knots();
        for j in 0..2 {
            let values: Vec<f64> = points.iter().map(|p| p[j]).collect();
            let pieces = dense_natural_quintic(knots, &values);
            for s in 0..=200 {
                let lambda = s as f64 / 200.0;
                let i = knots[1..knots.len() - 1].partition_point(|&k| k <= lambda);
                let sigma = (lambda - knots[i]) / (knots[i + 1] - knots[i]);
                let reference: f64 = (0..6).map(|k| pieces[i][k] * sigma.powi(k as i32)).sum();
                assert_relative_eq!(
                    eval(&spline, lambda).order(0)[j],
                    reference,
                    epsilon = 1e-10
                );
            }
        }
    }
}

#[test]
fn many_waypoints_are_solved_in_linear_time() {
    // 5000 waypoints: a dense solve would need a 10002² matrix; the band solve is O(n).
    let count = 5000;
    let points: Vec<Vec<f64>> = (0..count)
        .map(|i| {
            let s = i as f64 / (count - 1) as f64;
            vec![(6.0 * s).sin(), s * s]
        })
        .collect();
    let spline = QuinticSpline::new(&points, Knots::Uniform).unwrap();
    for i in [0, 1, 1234, 2500, count - 2, count - 1] {
        let jet = eval(&spline, spline.knots()[i]);
        assert_relative_eq!(jet.order(0)[0], points[i][0], epsilon = 1e-12);
        assert_relative_eq!(jet.order(0)[1], points[i][1], epsilon = 1e-12);
    }
    // Dense smooth data: away from the natural ends the slope is the data's, 6 cos 6s and 2s.
    for i in [1234, 2500] {
        let (s, jet) = (spline.knots()[i], eval(&spline, spline.knots()[i]));
        assert_relative_eq!(jet.order(1)[0], 6.0 * (6.0 * s).cos(), epsilon = 1e-9);
        assert_relative_eq!(jet.order(1)[1], 2.0 * s, epsilon = 1e-9);
    }
}

#[test]
fn line_limit_exit_is_exact() {
    let line = JointLine::new(&Q_A, &Q_B).unwrap();
    let names = ["s0", "s1", "e0", "e1", "w0", "w1", "w2"];
    let mut lower = [-10.0; 7];
    let mut upper = [10.0; 7];
    assert!(check_limits(&line, &lower, &upper, &names).is_ok());
    // e1 rises from 1.2 to 1.45: an upper limit of 1.3 is crossed at λ = 0.4.
    upper[3] = 1.3;
    // w2 rises from 0 to 0.9: an upper limit of 0.6 is crossed later, at λ = 2/3.
    upper[6] = 0.6;
    match check_limits(&line, &lower, &upper, &names) {
        Err(PathError::JointLimit {
            joint,
            lambda_exit,
            lambda_worst,
            value_worst,
            ..
        }) => {
            assert_eq!(joint, "e1");
            assert_relative_eq!(lambda_exit, 0.4, epsilon = 1e-12);
            assert_eq!(lambda_worst, 1.0);
            assert_relative_eq!(value_worst, 1.45, epsilon = 1e-15);
        }
        other => panic!("expected a joint-limit error, got {other:?}"),
    }
    // A start outside the limits exits at λ = 0.
    lower[1] = -0.5;
    let err = check_limits(&line, &lower, &upper, &names).unwrap_err();
    assert!(
        matches!(&err, PathError::JointLimit { joint, lambda_exit, .. } if joint == "s1" && *lambda_exit == 0.0)
    );
    let message = err.to_string();
    assert!(
        message.contains("'s1'") && message.contains("λ = 0.000000"),
        "{message}"
    );
}

/// Brute-force reference: sample densely, find the first sample outside and the worst sample.
fn brute_exit<P: Path>(
    path: &P,
    lower: &[f64],
    upper: &[f64],
    samples: usize,
) -> Option<(usize, f64, f64)> {
    let mut first: Option<(usize, f64, f64)> = None;
    for j in 0..path.dof() {
        let mut worst: Option<(f64, f64)> = None;
        let mut exit = None;
        for s in 0..=samples {
            let lambda = s as f64 / samples as f64;
            let q = eval(path, lambda).order(0)[j];
            let beyond = (q - upper[j]).max(lower[j] - q);
            if beyond > 0.0 {
                exit.get_or_insert(lambda);
                if worst.is_none_or(|(_, w)| beyond > (w - upper[j]).max(lower[j] - w)) {
                    worst = Some((lambda, q));
                }
            }
        }
        if let (Some(e), Some((_, w))) = (exit, worst) {
            if first.is_none_or(|(_, fe, _)| e < fe) {
                first = Some((j, e, w));
            }
        }
    }
    first
}

#[test]
fn spline_limit_exit_matches_brute_force() {
    let mut rng = StdRng::seed_from_u64(6);
    let samples = 20_000;
    for _ in 0..stress_cases(10) {
        let count = rng.random_range(3..8);
        let points = random_waypoints(&mut rng, count, 3);
        let spline = QuinticSpline::new(&points, Knots::ChordLength).unwrap();
        // Limits set just inside the range of each joint, so that some joint overshoots.
        let mut lower = [0.0; 3];
        let mut upper = [0.0; 3];
        for j in 0..3 {
            let values: Vec<f64> = (0..=1000)
                .map(|s| eval(&spline, s as f64 / 1000.0).order(0)[j])
                .collect();
            let (lo, hi) = values
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
            lower[j] = lo + rng.random_range(0.0..0.2) * (hi - lo);
            upper[j] = hi - rng.random_range(0.0..0.2) * (hi - lo);
        }
        let exact = spline.first_exit(&lower, &upper);
        let brute = brute_exit(&spline, &lower, &upper, samples);
        match (exact, brute) {
            (Some(e), Some((j, lambda, worst))) => {
                assert_eq!(e.joint, j);
                assert!(
                    e.lambda_exit <= lambda + 1e-12
                        && lambda - e.lambda_exit <= 1.0 / samples as f64 + 1e-12
                );
                // The exact worst is at least as far out as any sample, and samples come close.
                let beyond = |q: f64| (q - upper[j]).max(lower[j] - q);
                assert!(beyond(e.value_worst) >= beyond(worst) - 1e-15);
                assert!(beyond(e.value_worst) - beyond(worst) < 1e-6);
                assert_relative_eq!(
                    eval(&spline, e.lambda_worst).order(0)[j],
                    e.value_worst,
                    epsilon = 1e-14
                );
            }
            (None, None) => {}
            other => panic!("exact and brute force disagree: {other:?}"),
        }
    }
}

#[test]
fn spline_limit_check_sees_an_overshoot_between_waypoints() {
    // All waypoints within [−1, 1], but the spline swings beyond 1 between them.
    let points = [[0.0], [1.0], [1.0], [0.0]];
    let spline = QuinticSpline::new(&points, Knots::Uniform).unwrap();
    let peak = (0..=10_000)
        .map(|s| eval(&spline, s as f64 / 10_000.0).order(0)[0])
        .fold(f64::MIN, f64::max);
    assert!(peak > 1.0);
    let err = check_limits(&spline, &[-1.0], &[1.0], &["j"]).unwrap_err();
    match err {
        PathError::JointLimit {
            lambda_exit,
            lambda_worst,
            value_worst,
            ..
        } => {
            assert!(lambda_exit > 1.0 / 3.0 - 1e-9 && lambda_exit < 0.5);
            assert_relative_eq!(lambda_worst, 0.5, epsilon = 1e-9); // symmetric data
            assert_relative_eq!(value_worst, peak, epsilon = 1e-9);
        }
        other => panic!("unexpected {other:?}"),
    }
}

/// A path that only has the default limit scan: q(λ) = A sin(ω λ) for one joint.
struct Sine {
    amplitude: f64,
    omega: f64,
}

impl Path for Sine {
    fn dof(&self) -> usize {
        1
    }
    fn eval(&self, lambda: f64, out: &mut Jet) {
        let (s, c) = (self.omega * lambda).sin_cos();
        let values = [s, c, -s, -c, s];
        for (k, v) in values.iter().enumerate() {
            out.order_mut(k)[0] = self.amplitude * self.omega.powi(k as i32) * v;
        }
    }
}

#[test]
fn default_scan_finds_crossing_and_extremum() {
    let sine = Sine {
        amplitude: 2.0,
        omega: 5.0,
    };
    check_finite_differences(&sine, &[], &mut StdRng::seed_from_u64(7));
    // 2 sin(5λ) reaches 1.5 at λ = asin(0.75)/5 and peaks at λ = π/10 with value 2.
    let exit: LimitExit = sine.first_exit(&[-3.0], &[1.5]).unwrap();
    assert_relative_eq!(exit.lambda_exit, 0.75f64.asin() / 5.0, epsilon = 1e-12);
    assert_relative_eq!(
        exit.lambda_worst,
        std::f64::consts::PI / 10.0,
        epsilon = 1e-9
    );
    assert_relative_eq!(exit.value_worst, 2.0, epsilon = 1e-14);
    assert!(sine.first_exit(&[-2.5], &[2.5]).is_none());
}

#[test]
fn a_spline_needs_two_waypoints() {
    assert_eq!(
        QuinticSpline::new(&[[0.0]], Knots::Uniform),
        Err(PathError::TooFewWaypoints { got: 1 })
    );
}

#[test]
fn waypoints_of_different_lengths_are_an_error() {
    assert_eq!(
        QuinticSpline::new(&[vec![0.0, 1.0], vec![1.0]], Knots::Uniform),
        Err(PathError::DofMismatch {
            waypoint: 1,
            got: 1,
            expected: 2
        })
    );
}

#[test]
fn a_non_finite_waypoint_is_an_error() {
    assert!(matches!(
        QuinticSpline::new(&[[0.0], [f64::NAN]], Knots::Uniform),
        Err(PathError::NonFinite {
            waypoint: 1,
            joint: 0,
            ..
        })
    ));
}

#[test]
fn a_repeated_waypoint_is_an_error() {
    assert_eq!(
        QuinticSpline::new(&[[0.0], [1.0], [1.0]], Knots::ChordLength),
        Err(PathError::RepeatedWaypoint { index: 1 })
    );
}

#[test]
fn given_knots_must_match_the_waypoints() {
    assert_eq!(
        QuinticSpline::new(&[[0.0], [1.0]], Knots::Given(vec![0.0, 0.5, 1.0])),
        Err(PathError::KnotCount {
            got: 3,
            expected: 2
        })
    );
}

#[test]
fn given_knots_must_increase() {
    assert!(matches!(
        QuinticSpline::new(&[[0.0], [1.0], [2.0]], Knots::Given(vec![0.0, 1.0, 1.0])),
        Err(PathError::KnotOrder { index: 2, .. })
    ));
}

#[test]
fn a_line_needs_joints() {
    assert_eq!(JointLine::new(&[], &[]), Err(PathError::NoJoints));
}

#[test]
fn limits_of_the_wrong_length_are_an_error() {
    let line = JointLine::new(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
    assert!(matches!(
        check_limits(&line, &[0.0], &[1.0, 1.0], &["a", "b"]),
        Err(PathError::LimitsLength {
            what: "lower limits",
            got: 1,
            expected: 2
        })
    ));
}

#[test]
fn a_lower_limit_above_the_upper_names_the_joint() {
    let line = JointLine::new(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
    assert!(matches!(
        check_limits(&line, &[0.0, 2.0], &[1.0, 1.0], &["a", "b"]),
        Err(PathError::LimitsOrder { ref joint, .. }) if joint == "b"
    ));
}

#[test]
fn infinite_limits_are_no_limit() {
    let line = JointLine::new(&[0.0, 0.0], &[1.0, 1.0]).unwrap();
    assert!(check_limits(
        &line,
        &[f64::NEG_INFINITY; 2],
        &[f64::INFINITY; 2],
        &["a", "b"]
    )
    .is_ok());
}

// ---------------------------------------------------------------------------------------------
// The desired trajectory q_d(t) = q(λ(t)) by the chain rule
// ---------------------------------------------------------------------------------------------

/// Polynomial coefficients (lowest degree first) helpers.
fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut c = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            c[i + j] += x * y;
        }
    }
    c
}

fn poly_derivative(a: &[f64]) -> Vec<f64> {
    a.iter()
        .enumerate()
        .skip(1)
        .map(|(k, c)| k as f64 * c)
        .collect()
}

fn poly_eval(a: &[f64], x: f64) -> f64 {
    a.iter().rev().fold(0.0, |acc, c| acc * x + c)
}

/// A one-joint polynomial path q(λ) = Σ c_k λᵏ.
struct PolyPath(Vec<f64>);

impl Path for PolyPath {
    fn dof(&self) -> usize {
        1
    }
    fn eval(&self, lambda: f64, out: &mut Jet) {
        let mut p = self.0.clone();
        for k in 0..=4 {
            out.order_mut(k)[0] = poly_eval(&p, lambda);
            p = poly_derivative(&p);
            if p.is_empty() {
                p.push(0.0);
            }
        }
    }
}

#[test]
fn chain_rule_is_exact_on_composed_polynomials() {
    // q(λ) = 0.5 − λ + 2λ² − 0.7λ³ + 0.3λ⁴ and λ(t) = 0.1 + 0.3t + 0.2t² − 0.05t³ + 0.01t⁴:
    // q(λ(t)) is a polynomial of degree 16 in t, expanded here by polynomial arithmetic.
    let q = vec![0.5, -1.0, 2.0, -0.7, 0.3];
    let lam = vec![0.1, 0.3, 0.2, -0.05, 0.01];
    let mut composed = vec![0.0];
    let mut power = vec![1.0];
    for c in &q {
        let term: Vec<f64> = power.iter().map(|p| p * c).collect();
        composed.resize(composed.len().max(term.len()), 0.0);
        for (a, b) in composed.iter_mut().zip(&term) {
            *a += b;
        }
        power = poly_mul(&power, &lam);
    }
    let path = PolyPath(q);
    let (mut scratch, mut out) = (Jet::new(1), Jet::new(1));
    for &t in &[0.0, 0.4, 1.3, 2.0] {
        let mut law = [0.0; 5];
        let mut d = lam.clone();
        for slot in law.iter_mut() {
            *slot = poly_eval(&d, t);
            d = poly_derivative(&d);
        }
        desired(&path, &law, &mut scratch, &mut out);
        let mut d = composed.clone();
        for k in 0..=4 {
            let exact = poly_eval(&d, t);
            assert_relative_eq!(
                out.order(k)[0],
                exact,
                epsilon = 1e-12,
                max_relative = 1e-12
            );
            d = poly_derivative(&d);
        }
    }
}

#[test]
fn chain_rule_matches_finite_differences_on_a_spline() {
    // A spline path and the smooth time law λ(t) = (1 − cos t)/2 on t ∈ [0, π].
    let mut rng = StdRng::seed_from_u64(8);
    let points = random_waypoints(&mut rng, 5, 3);
    let spline = QuinticSpline::new(&points, Knots::ChordLength).unwrap();
    let law = |t: f64| {
        let (s, c) = t.sin_cos();
        [0.5 * (1.0 - c), 0.5 * s, 0.5 * c, -0.5 * s, -0.5 * c]
    };
    let at = |t: f64| {
        let (mut scratch, mut out) = (Jet::new(3), Jet::new(3));
        desired(&spline, &law(t), &mut scratch, &mut out);
        out
    };
    let step = 1e-5;
    for _ in 0..50 {
        let t: f64 = rng.random_range(0.1..3.0);
        let lambda = law(t)[0];
        if spline.knots().iter().any(|k| (k - lambda).abs() < 1e-3) {
            continue;
        }
        let (lo, mid, hi) = (at(t - step), at(t), at(t + step));
        let jet = eval(&spline, lambda);
        for j in 0..3 {
            assert_eq!(mid.order(0)[j], jet.order(0)[j]);
            for k in 1..=4 {
                let fd = (hi.order(k - 1)[j] - lo.order(k - 1)[j]) / (2.0 * step);
                let scale = 1.0 + mid.order(k)[j].abs();
                assert!(
                    (fd - mid.order(k)[j]).abs() < 1e-5 * scale,
                    "order {k}: {fd} vs {}",
                    mid.order(k)[j]
                );
            }
        }
    }
    // chain_rule alone on the same data gives the same answer as desired().
    let mut out = Jet::new(3);
    chain_rule(&eval(&spline, law(1.0)[0]), &law(1.0), &mut out);
    assert_eq!(out, at(1.0));
}
