//! The feedforward against closed forms and against the rigid-body dynamics evaluated directly.

mod common;

use common::scratch_dir;
use flextraj::dynamics::algorithms as alg;
use flextraj::dynamics::Workspace;
use flextraj::feedforward::{Feedforward, Instant};
use flextraj::plan::{peaks, sample, PeakScratch};
use flextraj::profile::{Limits, Profile};
use flextraj::scenario::{BaseMode, Scenario};

const ONE_LINK_URDF: &str = r#"<robot name="one">
  <link name="base"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="2"/>
    <inertia ixx="0.01" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="5" effort="1"/></joint>
</robot>"#;

fn one_link_scenario(mode: &str) -> Scenario {
    let dir = scratch_dir(&format!("ff-test-{mode}"));
    std::fs::write(dir.join("one.urdf"), ONE_LINK_URDF).unwrap();
    let toml = format!(
        r#"name = "one-link"
[robot]
urdf = "one.urdf"
root = "base"
tip = "arm"
[drives]
stiffness = 50.0
gear_ratio = 10.0
motor_inertia = 1e-3
motor_damping = 0.2
[base]
mode = "{mode}"
body = {{ cylinder = {{ mass = 100.0, radius = 0.5, length = 1.0 }} }}
[path]
waypoints = [[0.0], [1.0]]
[profile]
eta = [0.5, 0.5, 1.0, 4.0]
[control]
rate = 100.0
"#
    );
    let path = dir.join("s.toml");
    std::fs::write(&path, toml).unwrap();
    Scenario::load(Some(&path)).unwrap()
}

#[test]
fn single_elastic_joint_matches_its_closed_form() {
    let s = one_link_scenario("fixed");
    let ff = Feedforward::new(&s.model, &s.path, BaseMode::Fixed).unwrap();
    let profile = Profile::recursive(s.eta, 1.0).unwrap();
    let (k, n, im, bm) = (50.0, 10.0, 1e-3, 0.2);
    let j = 0.1 + 2.0 * 0.25; // inertia about the joint axis
    let mut sc = ff.scratch();
    let mut at = Instant::new(1);
    for i in 0..=200 {
        let t = profile.duration() * i as f64 / 200.0;
        let lam = profile.eval(t);
        ff.eval(&lam, &mut sc, &mut at);
        // q = λ (unit line): q̇ = λ̇, …
        let (q, q2, q3, q4) = (lam[0], lam[2], lam[3], lam[4]);
        let q1 = lam[1];
        let tau = j * q2;
        let q_m = n * (tau + k * q) / k;
        let q_m1 = n * (j * q3 + k * q1) / k;
        let q_m2 = n * (j * q4 + k * q2) / k;
        let tau_m = im * q_m2 + bm * q_m1 + k / n * (q_m / n - q);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-10 * b.abs().max(1.0);
        assert!(
            close(at.tau[0], tau),
            "tau at t={t}: {} vs {tau}",
            at.tau[0]
        );
        assert!(close(at.q_m[0], q_m), "q_m at t={t}");
        assert!(close(at.q_m_d1[0], q_m1), "q̇_m at t={t}");
        assert!(
            close(at.q_m_d2[0], q_m2),
            "q̈_m at t={t}: {} vs {q_m2}",
            at.q_m_d2[0]
        );
        assert!(close(at.tau_m[0], tau_m), "τ_m at t={t}");
    }
}

/// Direct rigid-body outputs [τ; f_b] at the time-law state `lam`.
fn direct(
    s: &Scenario,
    mode: BaseMode,
    ws: &mut Workspace,
    lam: &[f64; 5],
) -> (Vec<f64>, [f64; 6]) {
    let path = s.path.as_path();
    let mut jet = flextraj::path::Jet::new(7);
    path.eval(lam[0], &mut jet);
    let q = jet.order(0).to_vec();
    let qd: Vec<f64> = jet.order(1).iter().map(|x| x * lam[1]).collect();
    let qdd: Vec<f64> = (0..7)
        .map(|i| jet.order(1)[i] * lam[2] + jet.order(2)[i] * lam[1] * lam[1])
        .collect();
    let m = &s.model;
    match mode {
        BaseMode::Fixed => (
            alg::rnea(m, ws, &q, &qd, &qdd).unwrap().as_slice().to_vec(),
            [0.0; 6],
        ),
        BaseMode::Controlled => {
            let f = alg::hold_wrench(m, ws, &q, &qd, &qdd).unwrap().to_vector();
            let mut fb = [0.0; 6];
            fb.copy_from_slice(f.as_slice());
            (ws.tau().as_slice().to_vec(), fb)
        }
        BaseMode::Free => {
            let r = alg::free_inverse_dynamics_zero_momentum(m, ws, &q, &qd, &qdd).unwrap();
            let tau = r.tau.as_slice().to_vec();
            let w = r.base_twist;
            // The free-floating feedforward keeps the system momentum at zero.
            let h = alg::momentum(m, ws, &q, &qd, &w).unwrap().to_vector();
            let scale = alg::momentum(m, ws, &q, &qd, &flextraj::dynamics::Motion::zero())
                .unwrap()
                .to_vector()
                .norm();
            assert!(
                h.norm() <= 1e-9 * scale.max(1e-12),
                "momentum {h:?} (scale {scale})"
            );
            (tau, [0.0; 6])
        }
    }
}

#[test]
fn case_study_terms_match_direct_dynamics_in_every_base_mode() {
    let s = Scenario::load(None).unwrap();
    let profile = Profile::recursive(s.eta, 1.0).unwrap();
    let mut ws = Workspace::new(&s.model);
    for mode in [BaseMode::Fixed, BaseMode::Controlled, BaseMode::Free] {
        let ff = Feedforward::new(&s.model, &s.path, mode).unwrap();
        let mut sc = ff.scratch();
        let mut at = Instant::new(7);
        let t_f = profile.duration();
        let mut worst = 0.0f64;
        for i in 0..=97 {
            let t = t_f * i as f64 / 97.0;
            let lam = profile.eval(t);
            ff.eval(&lam, &mut sc, &mut at);
            let (tau, fb) = direct(&s, mode, &mut ws, &lam);
            let scale = tau.iter().fold(1.0f64, |a, x| a.max(x.abs()));
            for (a, b) in at.tau.iter().zip(&tau) {
                worst = worst.max((a - b).abs() / scale);
            }
            if mode == BaseMode::Controlled {
                let fscale = fb.iter().fold(1.0f64, |a, x| a.max(x.abs()));
                for (a, b) in at.f_b.iter().zip(&fb) {
                    assert!((a - b).abs() <= 1e-9 * fscale, "f_b at t={t}: {a} vs {b}");
                }
            }
            // Time derivatives of the torque demand against central differences of direct
            // evaluations (away from snap switches, where τ̈ jumps).
            // (h small enough for the case study's faster joints: the truncation error h²/6·τ⃛
            // stays below 1e-6 of the torque scale.)
            let h = 2.5e-4;
            if t > 2.0 * h && t < t_f - 2.0 * h {
                let (tp, _) = direct(&s, mode, &mut ws, &profile.eval(t + h));
                let (tm, _) = direct(&s, mode, &mut ws, &profile.eval(t - h));
                for j in 0..7 {
                    let fd1 = (tp[j] - tm[j]) / (2.0 * h);
                    let v1 = (at.q_m_d1[j] * s.model.drives()[j].stiffness
                        / s.model.drives()[j].gear_ratio)
                        - s.model.drives()[j].stiffness * at.q.order(1)[j];
                    assert!(
                        (v1 - fd1).abs() <= 1e-5 * scale,
                        "τ̇[{j}] at t={t}: {v1} vs {fd1}"
                    );
                }
            }
        }
        assert!(worst <= 1e-9, "{mode}: τ relative error {worst:e}");
    }
}

#[test]
fn continuous_peaks_bound_dense_samples_and_are_attained() {
    let s = Scenario::load(None).unwrap();
    for (mode, eta) in [
        (BaseMode::Free, s.eta),
        // Very short snap phases: a sampled check at 400 Hz would miss them.
        (
            BaseMode::Controlled,
            Limits {
                v: 0.08,
                a: 0.2,
                j: 0.3,
                s: 400.0,
            },
        ),
    ] {
        let ff = Feedforward::new(&s.model, &s.path, mode).unwrap();
        let profile = Profile::recursive(eta, 1.0).unwrap();
        let mut ps = PeakScratch::new(&ff);
        let pk = peaks(&ff, &profile, &mut ps);
        // Dense sampling, on both sides of every switch.
        let mut sc = ff.scratch();
        let mut at = Instant::new(7);
        let mut dense = [0.0f64; 7];
        for seg in profile.segments().iter().filter(|g| g.duration > 0.0) {
            for i in 0..=400 {
                ff.eval(
                    &seg.state_at(seg.duration * i as f64 / 400.0),
                    &mut sc,
                    &mut at,
                );
                for (d, t) in dense.iter_mut().zip(&at.tau_m) {
                    *d = d.max(t.abs());
                }
            }
        }
        for (j, (peak, d)) in pk.tau_m.iter().zip(dense).enumerate() {
            let p = peak.abs;
            assert!(
                p >= d * (1.0 - 1e-9),
                "{mode} joint {j}: peak {p} below dense {d}"
            );
            assert!(
                p <= d * (1.0 + 1e-3),
                "{mode} joint {j}: peak {p} above dense {d}"
            );
        }
        // The samples of the plan never exceed the continuous peaks.
        let plan = sample(&ff, &profile, 400.0).unwrap();
        for k in 0..plan.t.len() {
            for j in 0..7 {
                assert!(plan.tau_m[k * 7 + j].abs() <= pk.tau_m[j].abs * (1.0 + 1e-9));
            }
        }
    }
}

/// Max over samples and joints of |τ_m,discrete − τ_m,continuous|, relative to the peak.
fn discrete_vs_continuous(s: &Scenario, ff: &Feedforward, profile: &Profile, rate: f64) -> f64 {
    let plan = sample(ff, profile, rate).unwrap();
    let n = s.model.dof();
    let peak = plan.tau_m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    // The discrete torque is held over [t_k, t_k + h): compare with the continuous torque at
    // the middle of the hold, interpolated from the samples.
    let mut worst = 0.0f64;
    for k in 0..plan.t.len() - 1 {
        for j in 0..n {
            let mid = 0.5 * (plan.tau_m[k * n + j] + plan.tau_m[(k + 1) * n + j]);
            worst = worst.max((plan.tau_m_discrete[k * n + j] - mid).abs());
        }
    }
    worst / peak
}

#[test]
fn discrete_and_continuous_motor_torques_agree_to_the_order_of_the_discretisation() {
    let s = Scenario::load(None).unwrap();
    let ff = Feedforward::new(&s.model, &s.path, BaseMode::Free).unwrap();
    let profile = Profile::recursive(s.eta, 1.0).unwrap();
    let e400 = discrete_vs_continuous(&s, &ff, &profile, 400.0);
    let e100 = discrete_vs_continuous(&s, &ff, &profile, 100.0);
    assert!(e400 < 5e-3, "400 Hz: relative difference {e400:e}");
    // Halving h at least halves the difference (it is O(h) or better).
    assert!(
        e400 < 0.5 * e100,
        "not converging: {e100:e} at 100 Hz, {e400:e} at 400 Hz"
    );
}

#[test]
fn small_link_damping_tends_to_the_undamped_command() {
    let s0 = Scenario::load(None).unwrap();
    let text =
        flextraj::scenario::BUILTIN_SCENARIO.replace("link_damping = 0.0", "link_damping = 1e-6");
    let file = flextraj::scenario::ScenarioFile::parse(&text, &flextraj::scenario::Origin::Builtin)
        .unwrap();
    let s1 = Scenario::build(file, flextraj::scenario::Origin::Builtin).unwrap();
    let profile = Profile::recursive(s0.eta, 1.0).unwrap();
    let p0 = sample(
        &Feedforward::new(&s0.model, &s0.path, BaseMode::Fixed).unwrap(),
        &profile,
        400.0,
    )
    .unwrap();
    let p1 = sample(
        &Feedforward::new(&s1.model, &s1.path, BaseMode::Fixed).unwrap(),
        &profile,
        400.0,
    )
    .unwrap();
    let worst = p0
        .q_m
        .iter()
        .zip(&p1.q_m)
        .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
    assert!(
        worst < 1e-6,
        "q_m differs by {worst:e} rad between b_l = 0 and b_l = 1e-6"
    );
}

/// A caller's own path type: the case study's straight line between its two waypoints,
/// evaluated here, not by the scenario's path.
#[derive(Clone)]
struct OwnLine {
    a: Vec<f64>,
    b: Vec<f64>,
}

impl flextraj::path::Path for OwnLine {
    fn dof(&self) -> usize {
        self.a.len()
    }

    fn eval(&self, lambda: f64, out: &mut flextraj::path::Jet) {
        let n = self.a.len();
        for i in 0..n {
            let d = self.b[i] - self.a[i];
            out.order_mut(0)[i] = self.a[i] + lambda * d;
            out.order_mut(1)[i] = d;
            for k in 2..5 {
                out.order_mut(k)[i] = 0.0;
            }
        }
    }
}

#[test]
fn the_feedforward_accepts_any_path() {
    let s = Scenario::load(None).unwrap();
    let w = &s.file.path.waypoints;
    assert_eq!(w.len(), 2, "the case study is a straight line");
    let own = OwnLine {
        a: w[0].clone(),
        b: w[1].clone(),
    };
    let theirs = Feedforward::new(&s.model, &s.path, BaseMode::Free).unwrap();
    let mine = Feedforward::new(&s.model, &own, BaseMode::Free).unwrap();
    let profile = Profile::recursive(s.eta, 1.0).unwrap();
    let (a, b) = (
        sample(&theirs, &profile, 400.0).unwrap(),
        sample(&mine, &profile, 400.0).unwrap(),
    );
    let worst = a
        .tau_m
        .iter()
        .zip(&b.tau_m)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst:e}");
    assert_eq!(a.t.len(), b.t.len());
}
