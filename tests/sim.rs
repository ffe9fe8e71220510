//! Tests of the forward simulator against closed forms, conservation laws and identities between
//! independent computations.
//!
//! Random cases: `FLEXTRAJ_STRESS_CASES` (default 3) sets how many random trees
//! `random_trees_conserve_momentum_and_balance_energy` simulates, e.g.
//! `FLEXTRAJ_STRESS_CASES=200 cargo test --release --test sim random_trees`.

use flextraj::dynamics::algorithms::momentum;
use flextraj::dynamics::{
    Base, Body, Chain, Drive, Inertia, Joint, Model, ModelSpec, Motion, Transform,
};
use flextraj::scenario::{BaseMode, Scenario};
use flextraj::sim::*;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::cell::Cell;

// ---------------------------------------------------------------------------------------------
// Allocation counting (per thread, so that parallel tests do not disturb each other).

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl std::alloc::GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

// ---------------------------------------------------------------------------------------------
// Fixtures.

const Q_A: [f64; 7] = [0.0, -0.6, 0.0, 1.2, 0.0, 0.6, 0.0];
const Q_B: [f64; 7] = [0.7, -0.85, 0.5, 1.45, -0.6, 0.85, 0.9];

fn stress_cases(default: usize) -> usize {
    std::env::var("FLEXTRAJ_STRESS_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn case_study() -> Model {
    Scenario::load(None).expect("built-in scenario").model
}

/// The case study with drive `i` changed by `f`.
fn with_drives(model: &Model, f: impl Fn(&mut Drive)) -> Model {
    let mut spec = model.clone().into_spec();
    spec.drives.iter_mut().for_each(f);
    Model::new(spec).unwrap()
}

/// One link on one revolute joint about z through the base origin; link inertia about the
/// axis `j` (kg·m², COM on the axis); base: a box of inertia `base_izz` about z.
fn one_joint(j: f64, drive: Drive, base_izz: f64) -> Model {
    let link = Inertia::from_com(
        2.0,
        Vector3::new(0.0, 0.0, 0.3),
        Matrix3::from_diagonal(&Vector3::new(j, j, j)),
    );
    let chain = Chain::new(
        "root",
        vec![Body {
            name: "link".into(),
            inertia: link,
            merged: vec![],
        }],
        vec![Joint {
            name: "joint".into(),
            parent: None,
            origin: Transform::identity(),
            axis: Vector3::z(),
            lower: -10.0,
            upper: 10.0,
            velocity_limit: 100.0,
        }],
    )
    .unwrap();
    Model::new(ModelSpec {
        chain,
        drives: vec![drive],
        motor_torque_limit: vec![f64::INFINITY],
        base: Base {
            inertia: Inertia::from_com(
                50.0,
                Vector3::zeros(),
                Matrix3::from_diagonal(&Vector3::new(base_izz, base_izz, base_izz)),
            ),
            root_pose: Transform::identity(),
        },
        payload: None,
        gravity: Vector3::zeros(),
    })
    .unwrap()
}

fn drive(k: f64, b_l: f64, n: f64) -> Drive {
    Drive {
        stiffness: k,
        link_damping: b_l,
        gear_ratio: n,
        motor_inertia: 1e-4,
        motor_damping: 0.5,
    }
}

/// The septic smoothstep s(x) = 35x⁴ − 84x⁵ + 70x⁶ − 20x⁷ on [0, 1] and its first two
/// derivatives (zero velocity, acceleration and jerk at both ends).
fn smoothstep(x: f64) -> [f64; 3] {
    if x <= 0.0 {
        return [0.0; 3];
    }
    if x >= 1.0 {
        return [1.0, 0.0, 0.0];
    }
    let x3 = x * x * x;
    [
        x3 * x * (35.0 - 84.0 * x + 70.0 * x * x - 20.0 * x3),
        x3 * (140.0 - 420.0 * x + 420.0 * x * x - 140.0 * x3),
        x * x * (420.0 - 1680.0 * x + 2100.0 * x * x - 840.0 * x3),
    ]
}

/// q_d(t) = q_a + s(t/T)(q_b − q_a) as an analytic signal (control period `period`).
struct Smooth {
    q_a: DVector<f64>,
    q_b: DVector<f64>,
    duration: f64,
    period: f64,
    /// Each channel multiplied by this (e.g. gear ratios for the naive command).
    scale: DVector<f64>,
}

impl Smooth {
    fn case_study(duration: f64, period: f64, scale: DVector<f64>) -> Self {
        Self {
            q_a: DVector::from_row_slice(&Q_A),
            q_b: DVector::from_row_slice(&Q_B),
            duration,
            period,
            scale,
        }
    }

    fn at(&self, t: f64, out: &mut SignalPoint) {
        let [s, ds, dds] = smoothstep(t / self.duration);
        for i in 0..self.q_a.len() {
            let d = (self.q_b[i] - self.q_a[i]) * self.scale[i];
            out.value[i] = self.q_a[i] * self.scale[i] + d * s;
            out.rate[i] = d * ds / self.duration;
            out.accel[i] = d * dds / (self.duration * self.duration);
        }
    }

    /// Samples at the control instants up to T, channels × K.
    fn samples(&self) -> DMatrix<f64> {
        let k = (self.duration / self.period).round() as usize + 1;
        let mut p = SignalPoint::zeros(self.q_a.len());
        let mut m = DMatrix::zeros(self.q_a.len(), k);
        for j in 0..k {
            self.at(j as f64 * self.period, &mut p);
            m.set_column(j, &p.value);
        }
        m
    }
}

impl Signal for Smooth {
    fn channels(&self) -> usize {
        self.q_a.len()
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn eval(&self, interval: usize, local: f64, out: &mut SignalPoint) {
        self.at(interval as f64 * self.period + local, out);
    }
}

fn gear_ratios(model: &Model) -> DVector<f64> {
    DVector::from_iterator(model.dof(), model.drives().iter().map(|d| d.gear_ratio))
}

/// The initial state at rest at q (no spring deflection): q_m = N q.
fn at_rest(model: &Model, q: &[f64]) -> State {
    let q = DVector::from_row_slice(q);
    let q_m = q.component_mul(&gear_ratios(model));
    State::at_rest(q, q_m)
}

fn settings(base: BaseMode, motion_end: f64, settle: f64) -> Settings {
    Settings {
        base,
        motion_end,
        settle,
        substeps: Substeps::default(),
    }
}

fn run(model: &Model, command: Command<'_>, initial: &State, settings: &Settings) -> Run {
    let mut sim = Simulator::new(model);
    let run = sim.run(command, initial, settings, &mut |_| {}).unwrap();
    assert_eq!(run.status, Status::Completed);
    run
}

// ---------------------------------------------------------------------------------------------
// Closed forms.

/// One link of inertia J (kg·m²) on a spring K (N·m/rad) and damper b_l (N·m·s/rad).
struct Oscillator {
    j: f64,
    k: f64,
    b_l: f64,
}

impl Oscillator {
    /// Exact response of J q̈ = K (c − q) + b_l (ċ − q̇) (underdamped) over time t with the
    /// link-side command c(t) = c₀ + s t, from (q, q̇) = `start`.
    fn advance(&self, c0: f64, s: f64, start: (f64, f64), t: f64) -> (f64, f64) {
        // x = q − c(t) solves J ẍ + b_l ẋ + K x = 0 (c̈ = 0)
        let (x0, w0) = (start.0 - c0, start.1 - s);
        let sigma = self.b_l / (2.0 * self.j);
        let wd = (self.k / self.j - sigma * sigma).sqrt();
        let (sn, cs) = (wd * t).sin_cos();
        let e = (-sigma * t).exp();
        let b = (w0 + sigma * x0) / wd;
        let x = e * (x0 * cs + b * sn);
        let xd = e * (-sigma * (x0 * cs + b * sn) + (-x0 * wd * sn + b * wd * cs));
        (x + c0 + s * t, xd + s)
    }
}

fn single_joint_against_closed_form(hold: Hold, b_l: f64) {
    let (j, k, n) = (0.5, 100.0, 10.0);
    let model = one_joint(j, drive(k, b_l, n), 20.0);
    let period = 0.02;
    let mut rng = StdRng::seed_from_u64(7);
    let samples = DMatrix::from_fn(1, 60, |_, _| rng.random_range(-2.0..2.0));
    let command = Sampled::new("command", period, samples.clone(), hold).unwrap();
    let initial = State::at_rest(DVector::from_element(1, 0.1), DVector::from_element(1, 0.3));
    // at the default step (ω h ≤ 0.02) the error is the RK4 phase error, ~1e-8 rad after 23
    // periods of a 0.2 rad swing; with 100 steps per interval it falls below 1e-11
    for (substeps, tolerance) in [(Substeps::default(), 3e-8), (Substeps::Fixed(100), 1e-11)] {
        let s = Settings {
            substeps,
            ..settings(BaseMode::Fixed, 59.0 * period, 0.4)
        };
        let run = run(&model, Command::MotorPosition(&command), &initial, &s);
        let (mut q, mut v) = (0.1, 0.0);
        let mut worst = 0.0_f64;
        for jj in 0..run.record.len() {
            worst = worst
                .max((run.record.q[(0, jj)] - q).abs())
                .max((run.record.qd[(0, jj)] - v).abs() * period);
            let last = samples.ncols() - 1;
            let u0 = samples[(0, jj.min(last))] / n;
            let u1 = samples[(0, (jj + 1).min(last))] / n;
            let slope = match hold {
                Hold::Zoh => 0.0,
                _ => (u1 - u0) / period,
            };
            (q, v) = Oscillator { j, k, b_l }.advance(u0, slope, (q, v), period);
        }
        assert!(
            worst < tolerance,
            "{hold} b_l = {b_l}, {substeps:?}: largest deviation {worst:e}"
        );
    }
}

#[test]
fn single_elastic_joint_matches_zoh_closed_form() {
    single_joint_against_closed_form(Hold::Zoh, 0.0);
}

#[test]
fn single_damped_joint_matches_zoh_closed_form() {
    single_joint_against_closed_form(Hold::Zoh, 0.8);
}

#[test]
fn single_joint_matches_ramp_closed_form_with_linear_hold() {
    single_joint_against_closed_form(Hold::Linear, 0.0);
    single_joint_against_closed_form(Hold::Linear, 0.8);
}

#[test]
fn locked_motor_frequency_of_one_joint() {
    let (j, k, base_izz) = (0.5, 100.0, 2.0);
    let model = one_joint(j, drive(k, 0.0, 10.0), base_izz);
    let mut ws = flextraj::dynamics::Workspace::new(&model);
    let fixed = locked_motor_frequencies(&model, &mut ws, &[0.3], BaseMode::Fixed).unwrap();
    let two_pi = 2.0 * std::f64::consts::PI;
    assert!((fixed[0] - (k / j).sqrt() / two_pi).abs() < 1e-12);
    // free base: link and base counter-rotate on the spring, ω² = K (1/J + 1/I_B) with I_B the
    // base's own inertia about the joint axis
    let free = locked_motor_frequencies(&model, &mut ws, &[0.3], BaseMode::Free).unwrap();
    let expected = (k * (1.0 / j + 1.0 / base_izz)).sqrt() / two_pi;
    assert!(
        (free[0] - expected).abs() < 1e-12 * expected,
        "{} vs {expected}",
        free[0]
    );
}

#[test]
fn locked_motor_frequencies_solve_the_generalised_problem() {
    let model = case_study();
    let mut ws = flextraj::dynamics::Workspace::new(&model);
    let k = DMatrix::from_diagonal(&DVector::from_iterator(
        7,
        model.drives().iter().map(|d| d.stiffness),
    ));
    for base in [BaseMode::Fixed, BaseMode::Free] {
        let f = locked_motor_frequencies(&model, &mut ws, &Q_A, base).unwrap();
        let m = joint_space_inertia(&model, &mut ws, &Q_A, base).unwrap();
        for w in f.iter().map(|f| 2.0 * std::f64::consts::PI * f) {
            // det(K − ω² M) = 0 ⇔ the smallest singular value of M⁻¹K − ω² vanishes
            let a = m.clone().lu().solve(&k).unwrap() - DMatrix::identity(7, 7) * (w * w);
            let smallest = a.singular_values().min();
            assert!(
                smallest < 1e-9 * (w * w).max(1.0),
                "{base}: ω = {w}, σ_min = {smallest:e}"
            );
        }
        assert!(f.as_slice().windows(2).all(|p| p[0] <= p[1]));
    }
}

// ---------------------------------------------------------------------------------------------
// Conservation and balance.

#[test]
fn free_vibration_conserves_energy_and_momentum() {
    // motors held at a deflected position, links released at rest: no work, no damping
    let model = case_study();
    let hold = DVector::from_iterator(
        7,
        Q_A.iter()
            .zip(gear_ratios(&model).iter())
            .map(|(q, n)| (q + 0.02) * n),
    );
    let command = Sampled::new(
        "held",
        1.0 / 400.0,
        DMatrix::from_column_slice(7, 1, hold.as_slice()),
        Hold::Zoh,
    )
    .unwrap();
    let initial = State::at_rest(DVector::from_row_slice(&Q_A), hold);
    for base in [BaseMode::Fixed, BaseMode::Free] {
        let run = run(
            &model,
            Command::MotorPosition(&command),
            &initial,
            &settings(base, 0.0, 20.0),
        );
        let h = &run.health;
        assert!(h.relative_energy_residual() < 1e-8, "{base}: energy {h:?}");
        if base == BaseMode::Free {
            assert!(
                h.relative_momentum_drift().unwrap() < 1e-9,
                "momentum {h:?}"
            );
        }
    }
}

#[test]
fn free_base_momentum_stays_constant_under_the_naive_command() {
    let model = case_study();
    let period = 1.0 / 400.0;
    let command = Sampled::new(
        "naive",
        period,
        Smooth::case_study(28.0, period, gear_ratios(&model)).samples(),
        Hold::Zoh,
    )
    .unwrap();
    let run = run(
        &model,
        Command::MotorPosition(&command),
        &at_rest(&model, &Q_A),
        &settings(BaseMode::Free, 28.0, 5.0),
    );
    let drift = run.health.relative_momentum_drift().unwrap();
    assert!(
        drift <= 1e-9,
        "relative momentum drift {drift:e} ({:?})",
        run.health
    );
    // the base really moved: the arm's motion gave it a sizeable momentum
    assert!(run.health.momentum_scale.unwrap()[0] > 10.0);
    assert!(
        run.health.relative_energy_residual() < 1e-9,
        "{:?}",
        run.health
    );
}

#[test]
fn energy_balance_holds_with_link_damping_and_in_the_torque_drive() {
    let model = with_drives(&case_study(), |d| d.link_damping = 0.5);
    let period = 1.0 / 400.0;
    let smooth = Smooth::case_study(6.0, period, gear_ratios(&model));
    let command = Sampled::new("naive", period, smooth.samples(), Hold::Zoh).unwrap();
    let position = run(
        &model,
        Command::MotorPosition(&command),
        &at_rest(&model, &Q_A),
        &settings(BaseMode::Free, 6.0, 2.0),
    );
    assert!(
        position.health.relative_energy_residual() < 1e-8,
        "{:?}",
        position.health
    );
    // torque drive without dampers (with b_m > 0 the motor's 20 µs transients after each
    // torque step make the dissipation integral a coarse figure: see `Health`)
    let undamped = with_drives(&case_study(), |d| d.motor_damping = 0.0);
    let torque = Sampled::new(
        "torque",
        period,
        DMatrix::from_fn(7, 800, |i, k| 0.2 * ((k as f64) * 0.01 + i as f64).sin()),
        Hold::Zoh,
    )
    .unwrap();
    let t_run = run(
        &undamped,
        Command::MotorTorque(&torque),
        &at_rest(&undamped, &Q_A),
        &settings(BaseMode::Free, 2.0, 1.0),
    );
    assert!(
        t_run.health.relative_energy_residual() < 1e-8,
        "{:?}",
        t_run.health
    );
    assert!(
        t_run.health.relative_momentum_drift().unwrap() < 1e-8,
        "{:?}",
        t_run.health
    );
}

#[test]
fn random_trees_conserve_momentum_and_balance_energy() {
    let mut rng = StdRng::seed_from_u64(2024);
    for case in 0..stress_cases(3) {
        let model = random_model(&mut rng);
        let n = model.dof();
        let period = 0.01;
        let q0 = DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0));
        // q_m = N (q0 + a sin ωt) per joint, a ≤ 0.3 rad, ω ≤ 4 rad/s, held per 10 ms
        let waves: Vec<(f64, f64)> = (0..n)
            .map(|_| (rng.random_range(-0.3..0.3), rng.random_range(0.5..4.0)))
            .collect();
        let samples = DMatrix::from_fn(n, 101, |i, k| {
            let (a, w) = waves[i];
            model.drives()[i].gear_ratio * (q0[i] + a * (w * k as f64 * period).sin())
        });
        let command = Sampled::new("random", period, samples, Hold::Zoh).unwrap();
        let initial = State::at_rest(q0.clone(), q0.component_mul(&gear_ratios(&model)));
        let run = run(
            &model,
            Command::MotorPosition(&command),
            &initial,
            &settings(BaseMode::Free, 1.0, 1.0),
        );
        let h = &run.health;
        assert!(
            h.relative_momentum_drift().unwrap() < 1e-9,
            "case {case}: {h:?}"
        );
        assert!(h.relative_energy_residual() < 1e-9, "case {case}: {h:?}");
    }
}

/// A random chain or tree of 2–5 bodies with random drives on a random base.
fn random_model(rng: &mut StdRng) -> Model {
    let n = rng.random_range(2..=5);
    let unit = |rng: &mut StdRng| {
        let v: Vector3<f64> = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        v / v.norm().max(1e-3)
    };
    let inertia = |rng: &mut StdRng| {
        let m: f64 = rng.random_range(0.5..5.0);
        let d = Vector3::new(
            rng.random_range(0.01..0.1),
            rng.random_range(0.01..0.1),
            rng.random_range(0.01..0.1),
        );
        // principal moments of a box: always physical
        let i = Matrix3::from_diagonal(&Vector3::new(d.y + d.z, d.x + d.z, d.x + d.y)) * m;
        Inertia::from_com(
            m,
            Vector3::new(
                rng.random_range(-0.2..0.2),
                0.1,
                rng.random_range(-0.2..0.2),
            ),
            i,
        )
    };
    let bodies = (0..n)
        .map(|i| Body {
            name: format!("b{i}"),
            inertia: inertia(rng),
            merged: vec![],
        })
        .collect();
    let joints = (0..n)
        .map(|i| Joint {
            name: format!("j{i}"),
            parent: if i == 0 {
                None
            } else {
                Some(rng.random_range(0..i))
            },
            origin: Transform::new(
                nalgebra::Rotation3::from_scaled_axis(unit(rng) * rng.random_range(0.0..3.0)),
                Vector3::new(0.0, 0.0, rng.random_range(0.1..0.4)),
            ),
            axis: unit(rng),
            lower: -10.0,
            upper: 10.0,
            velocity_limit: 10.0,
        })
        .collect();
    let chain = Chain::new("root", bodies, joints).unwrap();
    let drives = (0..n)
        .map(|_| Drive {
            stiffness: rng.random_range(50.0..500.0),
            link_damping: rng.random_range(0.0..0.2),
            gear_ratio: rng.random_range(5.0..50.0),
            motor_inertia: 1e-4,
            motor_damping: 1.0,
        })
        .collect();
    Model::new(ModelSpec {
        chain,
        drives,
        motor_torque_limit: vec![f64::INFINITY; n],
        base: Base {
            // a base a few tens of times heavier than a link
            inertia: {
                let b = inertia(rng);
                Inertia::from_com(b.mass() * 40.0, b.com(), b.inertia_com() * 40.0)
            },
            root_pose: Transform::from_translation(Vector3::new(0.1, -0.2, 0.3)),
        },
        payload: None,
        gravity: Vector3::zeros(),
    })
    .unwrap()
}

// ---------------------------------------------------------------------------------------------
// Identities between drives and bases.

/// τ_m(t) = I_m q̈_m + b_m q̇_m + (K/N)(q_m/N − q(t)) + (b_l/N)(q̇_m/N − q̇(t)) for a known
/// motor motion and the link motion q(t) of a position-drive run (cubic Hermite between its
/// record instants).
struct TorqueForMotion<'a> {
    motion: &'a Smooth,
    link: Sampled,
    drives: Vec<Drive>,
}

impl Signal for TorqueForMotion<'_> {
    fn channels(&self) -> usize {
        self.drives.len()
    }
    fn period(&self) -> f64 {
        self.motion.period
    }
    fn eval(&self, interval: usize, local: f64, out: &mut SignalPoint) {
        let mut m = SignalPoint::zeros(self.drives.len());
        let mut l = SignalPoint::zeros(self.drives.len());
        self.motion.eval(interval, local, &mut m);
        self.link.eval(interval, local, &mut l);
        for (i, d) in self.drives.iter().enumerate() {
            let n = d.gear_ratio;
            out.value[i] = d.motor_inertia * m.accel[i]
                + d.motor_damping * m.rate[i]
                + d.stiffness / n * (m.value[i] / n - l.value[i])
                + d.link_damping / n * (m.rate[i] / n - l.rate[i]);
        }
        out.rate.fill(0.0);
        out.accel.fill(0.0);
    }
}

#[test]
fn torque_drive_reproduces_the_position_drive() {
    let model = with_drives(&case_study(), |d| d.link_damping = 0.2);
    let period = 1.0 / 400.0;
    let motion = Smooth::case_study(10.0, period, gear_ratios(&model));
    let initial = at_rest(&model, &Q_A);
    for base in [BaseMode::Fixed, BaseMode::Free] {
        let s = settings(base, 10.0, 2.0);
        let position = run(&model, Command::MotorPosition(&motion), &initial, &s);
        let link = Sampled::hermite(
            "link",
            period,
            position.record.q.clone(),
            position.record.qd.clone(),
        )
        .unwrap();
        let torque = TorqueForMotion {
            motion: &motion,
            link,
            drives: model.drives().to_vec(),
        };
        let driven = run(&model, Command::MotorTorque(&torque), &initial, &s);
        let dq = (&driven.record.q - &position.record.q).abs().max();
        let dqm = (&driven.record.q_m - &position.record.q_m).abs().max();
        assert!(dq < 1e-8, "{base}: link deviation {dq:e}");
        assert!(dqm < 1e-6, "{base}: motor deviation {dqm:e}");
    }
}

#[test]
fn controlled_base_moves_like_a_fixed_one_and_its_wrench_is_the_momentum_rate() {
    let model = case_study();
    let period = 1.0 / 400.0;
    let motion = Smooth::case_study(4.0, period, gear_ratios(&model));
    let command = Sampled::new("naive", period, motion.samples(), Hold::Linear).unwrap();
    let initial = at_rest(&model, &Q_A);
    let fixed = run(
        &model,
        Command::MotorPosition(&command),
        &initial,
        &settings(BaseMode::Fixed, 4.0, 0.0),
    );
    let held = run(
        &model,
        Command::MotorPosition(&command),
        &initial,
        &settings(BaseMode::Controlled, 4.0, 0.0),
    );
    assert_eq!(fixed.record.q, held.record.q);
    // f_b = dh/dt with h the momentum of the arm in B (the base is still): central differences
    let mut ws = flextraj::dynamics::Workspace::new(&model);
    let rec = &held.record;
    let h = |j: usize, ws: &mut flextraj::dynamics::Workspace| {
        momentum(
            &model,
            ws,
            rec.q.column(j).as_slice(),
            rec.qd.column(j).as_slice(),
            &Motion::zero(),
        )
        .unwrap()
        .to_vector()
    };
    let peak = rec
        .hold_wrench
        .iter()
        .map(|f| f.abs().max())
        .fold(0.0, f64::max);
    let mut worst = 0.0_f64;
    for j in 1..rec.len() - 1 {
        let rate = (h(j + 1, &mut ws) - h(j - 1, &mut ws)) / (2.0 * period);
        worst = worst.max((rate - rec.hold_wrench[j]).abs().max());
    }
    assert!(peak > 1.0, "the arm moved: peak wrench {peak}");
    assert!(
        worst < 1e-3 * peak,
        "largest mismatch {worst:e} N/N·m of peak {peak:e}"
    );
}

#[test]
fn a_very_heavy_free_base_behaves_like_a_fixed_one() {
    let mut spec = case_study().into_spec();
    let inertia = spec.base.inertia;
    spec.base.inertia = Inertia::from_com(
        inertia.mass() * 1e9,
        inertia.com(),
        inertia.inertia_com() * 1e9,
    );
    let model = Model::new(spec).unwrap();
    let period = 1.0 / 400.0;
    let command = Sampled::new(
        "naive",
        period,
        Smooth::case_study(4.0, period, gear_ratios(&model)).samples(),
        Hold::Zoh,
    )
    .unwrap();
    let initial = at_rest(&model, &Q_A);
    let fixed = run(
        &model,
        Command::MotorPosition(&command),
        &initial,
        &settings(BaseMode::Fixed, 4.0, 1.0),
    );
    let free = run(
        &model,
        Command::MotorPosition(&command),
        &initial,
        &settings(BaseMode::Free, 4.0, 1.0),
    );
    let dq = (&fixed.record.q - &free.record.q).abs().max();
    assert!(dq < 1e-7, "deviation {dq:e}");
    let swing = (fixed.record.q.column(0) - fixed.record.q.column(fixed.record.len() - 1))
        .abs()
        .max();
    assert!(swing > 0.1);
}

// ---------------------------------------------------------------------------------------------
// Accuracy of the integrator.

/// Largest link-angle difference between runs at m and 2m steps per control period.
fn self_convergence(model: &Model, command: Command<'_>, base: BaseMode, m: usize) -> f64 {
    let initial = at_rest(model, &Q_A);
    let at = |m| {
        let s = Settings {
            substeps: Substeps::Fixed(m),
            ..settings(base, 3.0, 1.0)
        };
        run(model, command, &initial, &s).record.q
    };
    (at(m) - at(2 * m)).abs().max()
}

/// Largest link-angle difference between the default step and half of it.
fn default_self_convergence(model: &Model, command: Command<'_>, base: BaseMode) -> f64 {
    let initial = at_rest(model, &Q_A);
    let default = run(model, command, &initial, &settings(base, 3.0, 1.0));
    let s = Settings {
        substeps: Substeps::Fixed(2 * default.substeps),
        ..settings(base, 3.0, 1.0)
    };
    (default.record.q - run(model, command, &initial, &s).record.q)
        .abs()
        .max()
}

#[test]
fn convergence_in_step_size() {
    let model = case_study();
    let period = 1.0 / 400.0;
    let motion = Smooth::case_study(3.0, period, gear_ratios(&model));
    let zoh = Sampled::new("naive", period, motion.samples(), Hold::Zoh).unwrap();
    let torque_samples =
        DMatrix::from_fn(7, 1200, |i, k| 2.0 * ((k as f64) * 0.01 + i as f64).sin());
    let torque = Sampled::new("torque", period, torque_samples, Hold::Zoh).unwrap();
    for (name, command) in [
        ("position", Command::MotorPosition(&zoh)),
        ("torque", Command::MotorTorque(&torque)),
    ] {
        for base in [BaseMode::Fixed, BaseMode::Free] {
            let (e1, e2) = (
                self_convergence(&model, command, base, 1),
                self_convergence(&model, command, base, 2),
            );
            let order = (e1 / e2).log2();
            assert!(
                order > 3.6 && order < 4.6,
                "{name}, {base}: order {order:.2} ({e1:e}, {e2:e})"
            );
            // at the default step (11 per control period here) the link angles are converged
            let default = default_self_convergence(&model, command, base);
            assert!(
                default < 1e-9,
                "{name}, {base}: {default:e} at the default step"
            );
        }
    }
}

#[test]
fn the_default_step_is_set_by_the_fastest_locked_motor_mode() {
    let model = case_study();
    let mut ws = flextraj::dynamics::Workspace::new(&model);
    let f_max = locked_motor_frequencies(&model, &mut ws, &Q_A, BaseMode::Free)
        .unwrap()
        .max();
    let period = 1.0 / 400.0;
    let command = Sampled::new(
        "held",
        period,
        DMatrix::from_column_slice(7, 1, at_rest(&model, &Q_A).q_m.as_slice()),
        Hold::Zoh,
    )
    .unwrap();
    let run = run(
        &model,
        Command::MotorPosition(&command),
        &at_rest(&model, &Q_A),
        &settings(BaseMode::Free, 0.0, 0.01),
    );
    let phase = 2.0 * std::f64::consts::PI * f_max * run.step();
    assert!(
        phase <= DEFAULT_MAX_PHASE && phase > 0.8 * DEFAULT_MAX_PHASE,
        "phase per step {phase}"
    );
}

// ---------------------------------------------------------------------------------------------
// Workspace discipline and errors.

#[test]
fn stepping_does_not_allocate() {
    let model = case_study();
    let period = 1.0 / 400.0;
    let command = Sampled::new(
        "naive",
        period,
        Smooth::case_study(1.0, period, gear_ratios(&model)).samples(),
        Hold::Cubic,
    )
    .unwrap();
    let initial = at_rest(&model, &Q_A);
    for base in [BaseMode::Fixed, BaseMode::Controlled, BaseMode::Free] {
        let mut sim = Simulator::new(&model);
        let mut count = |settle: f64| {
            let before = allocations();
            let r = sim
                .run(
                    Command::MotorPosition(&command),
                    &initial,
                    &settings(base, 0.5, settle),
                    &mut |_| {},
                )
                .unwrap();
            let n = allocations() - before;
            drop(r);
            n
        };
        let short = count(0.0);
        let long = count(0.5);
        assert_eq!(
            short, long,
            "{base}: {short} allocations for 200 intervals, {long} for 400"
        );
    }
}

#[test]
fn invalid_input_is_named() {
    let model = case_study();
    let mut sim = Simulator::new(&model);
    let period = 0.01;
    let command = Sampled::new("c", period, DMatrix::zeros(7, 2), Hold::Zoh).unwrap();
    let initial = at_rest(&model, &Q_A);
    let err = |s: Settings, c: Command<'_>, i: &State, sim: &mut Simulator<'_>| {
        sim.run(c, i, &s, &mut |_| {}).unwrap_err().to_string()
    };
    let msg = err(
        settings(BaseMode::Fixed, 1.0, -2.0),
        Command::MotorPosition(&command),
        &initial,
        &mut sim,
    );
    assert_eq!(msg, "settle time (s) = -2, expected finite and ≥ 0");
    let msg = err(
        settings(BaseMode::Fixed, 1.0, 1e9),
        Command::MotorPosition(&command),
        &initial,
        &mut sim,
    );
    assert!(
        msg.starts_with("control intervals in T_f + settle = 100000000100"),
        "{msg}"
    );
    let short = Sampled::new("c", period, DMatrix::zeros(6, 2), Hold::Zoh).unwrap();
    let msg = err(
        settings(BaseMode::Fixed, 1.0, 0.0),
        Command::MotorPosition(&short),
        &initial,
        &mut sim,
    );
    assert_eq!(msg, "command channels has 6 entries, expected 7");
    let mut bad = initial.clone();
    bad.q[2] = f64::NAN;
    let msg = err(
        settings(BaseMode::Fixed, 1.0, 0.0),
        Command::MotorPosition(&command),
        &bad,
        &mut sim,
    );
    assert_eq!(msg, "initial q_3 = NaN, expected finite");
    let no_rotor = with_drives(&model, |d| d.motor_inertia = 0.0);
    let mut sim = Simulator::new(&no_rotor);
    let msg = err(
        settings(BaseMode::Fixed, 1.0, 0.0),
        Command::MotorTorque(&command),
        &initial,
        &mut sim,
    );
    assert!(
        msg.starts_with("joint 'left_s0': motor inertia I_m = 0 kg·m², expected > 0"),
        "{msg}"
    );
}

#[test]
fn a_diverging_run_ends_with_a_status() {
    // a huge torque step on a light model: the state overflows long before the end
    let model = one_joint(1e-6, drive(1e6, 0.0, 1.0), 1.0);
    let command = Sampled::new("kick", 0.1, DMatrix::from_element(1, 2, 1e300), Hold::Zoh).unwrap();
    let s = Settings {
        substeps: Substeps::Fixed(1),
        ..settings(BaseMode::Fixed, 1.0, 1.0)
    };
    let mut sim = Simulator::new(&model);
    let out = sim
        .run(
            Command::MotorPosition(&command),
            &at_rest(&model, &[0.0]),
            &s,
            &mut |_| {},
        )
        .unwrap();
    assert!(
        matches!(out.status, Status::Diverged { .. }),
        "{:?}",
        out.status
    );
    assert!(out.record.len() < 20);
    assert!(out.record.q.iter().all(|x| x.is_finite()));
}

// ---------------------------------------------------------------------------------------------
// The `flextraj simulate` command, end to end, on a plan folder written here (the naive plan of
// a smooth motion: q_m = N q_d, τ_m from eq. 6 for rigid links).
