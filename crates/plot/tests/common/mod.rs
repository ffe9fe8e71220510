//! Synthetic data shaped like flextraj's built-in case study (seven Baxter joints, a 27.9 s
//! bounded-snap motion at 400 Hz, then rest), and every ready-made figure built from it.
//! Shared by the integration tests and the `gallery` example.

#![allow(dead_code)]

use flextraj_plot::figures::{self, Curve, FrequencyResponse, Traces};
use flextraj_plot::spectrum::motion_magnitude;
use flextraj_plot::Figure;

pub const JOINTS: [&str; 7] = [
    "left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2",
];
const Q_A: [f64; 7] = [0.0, -0.6, 0.0, 1.2, 0.0, 0.6, 0.0];
const Q_B: [f64; 7] = [0.7, -0.85, 0.5, 1.45, -0.6, 0.85, 0.9];
pub const T_F: f64 = 27.9;
const T_END: f64 = 36.0;
const RATE_HZ: f64 = 400.0;
pub const TAU_MAX: [f64; 7] = [75.0, 75.0, 75.0, 75.0, 50.0, 50.0, 50.0];
/// Natural frequencies used for the spectrum figure, Hz (placeholders of the right order).
pub const NATURAL_HZ: [f64; 7] = [0.07, 0.12, 0.21, 0.33, 0.58, 0.94, 1.6];

/// The rest-to-rest polynomial λ(s) = 35s⁴ − 84s⁵ + 70s⁶ − 20s⁷ and its derivatives in s.
fn lambda(s: f64) -> [f64; 5] {
    if s <= 0.0 {
        return [0.0; 5];
    }
    if s >= 1.0 {
        return [1.0, 0.0, 0.0, 0.0, 0.0];
    }
    [
        35.0 * s.powi(4) - 84.0 * s.powi(5) + 70.0 * s.powi(6) - 20.0 * s.powi(7),
        140.0 * s.powi(3) - 420.0 * s.powi(4) + 420.0 * s.powi(5) - 140.0 * s.powi(6),
        420.0 * s.powi(2) - 1680.0 * s.powi(3) + 2100.0 * s.powi(4) - 840.0 * s.powi(5),
        840.0 * s - 5040.0 * s.powi(2) + 8400.0 * s.powi(3) - 4200.0 * s.powi(4),
        840.0 - 10080.0 * s + 25200.0 * s.powi(2) - 16800.0 * s.powi(3),
    ]
}

pub struct CaseStudy {
    pub t: Vec<f64>,
    /// λ and its time derivatives.
    pub lambda: [Vec<f64>; 5],
    pub q_d: Vec<Vec<f64>>,
    pub qd_d: Vec<Vec<f64>>,
    pub q_naive: Vec<Vec<f64>>,
    pub q_ff: Vec<Vec<f64>>,
    pub e_naive: Vec<Vec<f64>>,
    pub e_ff: Vec<Vec<f64>>,
    pub tau: Vec<Vec<f64>>,
    pub wrench: Vec<Vec<f64>>,
}

impl CaseStudy {
    pub fn new() -> Self {
        let n = (T_END * RATE_HZ) as usize + 1;
        let t: Vec<f64> = (0..n).map(|k| k as f64 / RATE_HZ).collect();
        let mut lam: [Vec<f64>; 5] = Default::default();
        for &tk in &t {
            let l = lambda(tk / T_F);
            for (d, v) in l.iter().enumerate() {
                lam[d].push(v / T_F.powi(d as i32));
            }
        }
        let per_joint = |f: &dyn Fn(usize, usize) -> f64| -> Vec<Vec<f64>> {
            (0..7).map(|j| (0..n).map(|k| f(j, k)).collect()).collect()
        };
        let dq = |j: usize| Q_B[j] - Q_A[j];
        let q_d = per_joint(&|j, k| Q_A[j] + lam[0][k] * dq(j));
        let qd_d = per_joint(&|j, k| lam[1][k] * dq(j));
        // Naive command: a lightly damped oscillation excited by the acceleration.
        let e_naive = per_joint(&|j, k| {
            let w = std::f64::consts::TAU * NATURAL_HZ[j] * 1.7;
            let excitation = lam[2][k] * dq(j) * 8.0 + lam[1][k] * dq(j) * 0.02;
            excitation * (w * t[k]).sin() * 0.5
                + 0.004 * dq(j) * (1.0 - (-t[k] / 8.0).exp()) * (w * t[k]).cos()
        });
        // Feedforward command: tiny, decaying numerical residue.
        let e_ff = per_joint(&|j, k| {
            let w = std::f64::consts::TAU * (0.9 + 0.13 * j as f64);
            2e-7 * (1.0 + j as f64) * lam[3][k].abs().sqrt() * (w * t[k]).sin()
                + 3e-9 * (w * 3.1 * t[k]).cos()
        });
        let q_naive = per_joint(&|j, k| q_d[j][k] + e_naive[j][k]);
        let q_ff = per_joint(&|j, k| q_d[j][k] + e_ff[j][k]);
        let inertia = [5.9e3, 1.24e4, 9.3e3, 1.45e4, 4.3e3, 1.45e4, 2.3e3];
        let tau = per_joint(&|j, k| {
            inertia[j] * lam[2][k] * dq(j) + 300.0 * lam[1][k] * lam[1][k] * dq(j).signum()
        });
        let wrench: Vec<Vec<f64>> = (0..6)
            .map(|c| {
                let gain = if c < 3 { 1.2e5 } else { 1.6e4 };
                (0..n)
                    .map(|k| {
                        gain * (lam[2][k] * (0.4 + 0.3 * c as f64).sin()
                            + 0.3 * lam[3][k] * T_F / 6.0 * (1.3 * c as f64).cos())
                    })
                    .collect()
            })
            .collect();
        Self {
            t,
            lambda: lam,
            q_d,
            qd_d,
            q_naive,
            q_ff,
            e_naive,
            e_ff,
            tau,
            wrench,
        }
    }

    fn traces<'a>(&'a self, label: &'a str, channels: &'a [Vec<f64>]) -> Traces<'a> {
        Traces {
            label,
            t: &self.t,
            channels,
        }
    }

    /// Every ready-made figure, with a file stem.
    pub fn figures(&self) -> Vec<(&'static str, Figure)> {
        let desired = self.traces("desired q_{d}", &self.q_d);
        let runs = [
            self.traces("naive, q_{m} = N q_{d}", &self.q_naive),
            self.traces("feedforward, eq. 8", &self.q_ff),
        ];
        let errors = [
            self.traces("naive", &self.e_naive),
            self.traces("feedforward", &self.e_ff),
        ];
        let dt = 1.0 / RATE_HZ;
        let spectra: Vec<_> = self
            .qd_d
            .iter()
            .map(|rate| motion_magnitude(rate, dt).unwrap())
            .collect();
        let curves: Vec<Curve> = spectra
            .iter()
            .zip(JOINTS)
            .map(|(s, name)| Curve {
                label: name,
                x: &s.frequency,
                y: &s.magnitude,
            })
            .collect();
        let (f_model, g_model, p_model) = testbed_response(200, 0.0);
        let (f_data, g_data, p_data) = testbed_response(30, 0.04);
        let model = FrequencyResponse {
            label: "model G(s), eq. 20",
            frequency: &f_model,
            gain: &g_model,
            phase: &p_model,
        };
        let data = FrequencyResponse {
            label: "measured",
            frequency: &f_data,
            gain: &g_data,
            phase: &p_data,
        };
        let l = &self.lambda;
        vec![
            (
                "joint_angles",
                figures::joint_angles(&JOINTS, &desired, &runs, Some(T_F)).unwrap(),
            ),
            (
                "tracking_error",
                figures::tracking_error(&JOINTS, &errors, Some(T_F)).unwrap(),
            ),
            (
                "motor_torques",
                figures::motor_torques(&JOINTS, &self.traces("plan", &self.tau), &TAU_MAX).unwrap(),
            ),
            (
                "joint_speeds",
                figures::joint_speeds(&JOINTS, &self.traces("plan", &self.qd_d), Some(&[0.1; 7]))
                    .unwrap(),
            ),
            (
                "base_wrench",
                figures::base_wrench(
                    &self.traces("plan", &self.wrench),
                    Some(&[1500.0, 1500.0, 1500.0, 200.0, 200.0, 200.0]),
                )
                .unwrap(),
            ),
            (
                "profile",
                figures::profile(
                    &self.t,
                    [&l[0], &l[1], &l[2], &l[3], &l[4]],
                    Some(&[0.04, 0.05, 0.02, 0.3]),
                )
                .unwrap(),
            ),
            ("spectrum", figures::spectrum(&curves, &NATURAL_HZ).unwrap()),
            ("bode", figures::bode(&model, Some(&data)).unwrap()),
        ]
    }
}

/// Frequency response of the testbed model G(s) = 0.0695 / (0.281 s² + 0.0322 s + 0.0695) on
/// `n` log-spaced frequencies in [0.01, 1] Hz, with a deterministic relative perturbation of
/// amplitude `noise` (to mimic measurements).
pub fn testbed_response(n: usize, noise: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut f = Vec::new();
    let mut gain = Vec::new();
    let mut phase = Vec::new();
    for i in 0..n {
        let hz = 10f64.powf(-2.0 + 2.0 * i as f64 / (n - 1) as f64);
        let w = std::f64::consts::TAU * hz;
        let (re, im) = (0.0695 - 0.281 * w * w, 0.0322 * w);
        let wiggle = noise * ((i as f64) * 2.39).sin();
        f.push(hz);
        gain.push(0.0695 / (re * re + im * im).sqrt() * (1.0 + wiggle));
        phase.push(-im.atan2(re) * (1.0 + 0.5 * wiggle));
    }
    (f, gain, phase)
}
