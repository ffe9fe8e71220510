//! The rigid-body dynamics of a model at one state, every quantity `flextraj inspect` reports,
//! computed and checked here so that the command only formats them.
//!
//! Inputs must be finite; outputs that are not (a state so far out that f64 overflows, such as
//! q̇ = 1e200 rad/s, whose squares are infinite) are an error naming the output and the inputs,
//! never a `null` in the JSON.

use flextraj_dynamics::algorithms as alg;
use flextraj_dynamics::{Model, Motion, Workspace};
use nalgebra::DMatrix;

/// Why a state could not be inspected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InspectError {
    /// An input vector has the wrong length or a non-finite entry.
    #[error("{input}: {message}")]
    Input {
        /// The input (`q`, `qd`, `qdd`, `tau`, `base_twist`).
        input: &'static str,
        /// What is wrong, with the value and what was expected.
        message: String,
    },
    /// A dynamics algorithm refused the state.
    #[error(transparent)]
    Dynamics(#[from] flextraj_dynamics::Error),
    /// An output is not finite: the state is outside the range of f64 arithmetic.
    #[error(
        "{output}[{index}] = {value} is not finite: the state (largest |entry| of q {q_max:e}, \
         q̇ {qd_max:e}, q̈ {qdd_max:e}, τ {tau_max:e}, W {w_max:e}) is outside the range of f64 \
         arithmetic"
    )]
    NotFinite {
        /// The output's key.
        output: &'static str,
        /// Index of the entry (row-major for matrices).
        index: usize,
        /// The value.
        value: f64,
        /// Largest |q_i|.
        q_max: f64,
        /// Largest |q̇_i|.
        qd_max: f64,
        /// Largest |q̈_i|.
        qdd_max: f64,
        /// Largest |τ_i|.
        tau_max: f64,
        /// Largest |W_i|.
        w_max: f64,
    },
}

/// Every output of `flextraj inspect` (see its help for the meaning of each).
#[derive(Clone, Debug, PartialEq)]
pub struct Inspection {
    /// M(q), n × n.
    pub mass_matrix: DMatrix<f64>,
    /// RNEA(q, q̇, 0).
    pub bias: Vec<f64>,
    /// RNEA(q, q̇, q̈).
    pub tau: Vec<f64>,
    /// (6+n) × (6+n) floating-base mass matrix.
    pub floating_mass_matrix: DMatrix<f64>,
    /// Wrench holding the base still, [n; f].
    pub hold_wrench: Vec<f64>,
    /// Free-floating forward dynamics: base acceleration.
    pub free_base_acc: Vec<f64>,
    /// Free-floating forward dynamics: q̈.
    pub free_qdd: Vec<f64>,
    /// Free-floating inverse dynamics at zero momentum: τ.
    pub free_tau_zero_momentum: Vec<f64>,
    /// … its base twist.
    pub free_base_twist_zero_momentum: Vec<f64>,
    /// … its base acceleration.
    pub free_base_acc_zero_momentum: Vec<f64>,
    /// System momentum at base twist W.
    pub momentum: Vec<f64>,
    /// Kinetic energy at base twist W, J.
    pub kinetic_energy: f64,
}

/// One input of [`inspect`] (`q`, `qd`, `qdd`, `tau`, `base_twist`) as given (`None`: zeros),
/// checked: `len` finite values, or an
/// error naming `input` with the count or the entry and what was expected. The command line
/// and the Python package both take their inputs through here.
pub fn input(
    input: &'static str,
    values: Option<Vec<f64>>,
    len: usize,
) -> Result<Vec<f64>, InspectError> {
    let values = values.unwrap_or_else(|| vec![0.0; len]);
    check_input(input, &values, len)?;
    Ok(values)
}

fn check_input(input: &'static str, v: &[f64], len: usize) -> Result<(), InspectError> {
    if v.len() != len {
        return Err(InspectError::Input {
            input,
            message: format!("{} values given, expected {len}", v.len()),
        });
    }
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(InspectError::Input {
            input,
            message: format!("entry {i} is {x}, expected a finite number"),
        });
    }
    Ok(())
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Computes every output at state (q, q̇, q̈), with τ for the free-floating forward dynamics and
/// base twist `w` = [ω_B; v_B]; errors name a bad input or the first output that is not finite.
pub fn inspect(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau_in: &[f64],
    w: &[f64],
) -> Result<Inspection, InspectError> {
    let n = model.dof();
    check_input("q", q, n)?;
    check_input("qd", qd, n)?;
    check_input("qdd", qdd, n)?;
    check_input("tau", tau_in, n)?;
    check_input("base_twist", w, 6)?;
    let twist = Motion::from_slice(w).ok_or_else(|| InspectError::Input {
        input: "base_twist",
        message: format!("{} values given, expected 6", w.len()),
    })?;
    let mut ws = Workspace::new(model);
    let mass_matrix = alg::crba(model, &mut ws, q)?.clone();
    let bias = alg::rnea(model, &mut ws, q, qd, &vec![0.0; n])?
        .as_slice()
        .to_vec();
    let tau = alg::rnea(model, &mut ws, q, qd, qdd)?.as_slice().to_vec();
    let floating_mass_matrix = alg::floating_mass_matrix(model, &mut ws, q)?
        .matrix()
        .clone();
    let hold_wrench = alg::hold_wrench(model, &mut ws, q, qd, qdd)?
        .to_vector()
        .as_slice()
        .to_vec();
    let (free_base_acc, free_qdd) = {
        let (acc, qdd) = alg::free_forward_dynamics(model, &mut ws, q, qd, tau_in, &twist)?;
        (acc.to_vector().as_slice().to_vec(), qdd.as_slice().to_vec())
    };
    let zm = alg::free_inverse_dynamics_zero_momentum(model, &mut ws, q, qd, qdd)?;
    let free_tau_zero_momentum = zm.tau.as_slice().to_vec();
    let free_base_twist_zero_momentum = zm.base_twist.to_vector().as_slice().to_vec();
    let free_base_acc_zero_momentum = zm.base_acc.to_vector().as_slice().to_vec();
    let momentum = alg::momentum(model, &mut ws, q, qd, &twist)?
        .to_vector()
        .as_slice()
        .to_vec();
    let kinetic_energy = alg::kinetic_energy(model, &mut ws, q, qd, &twist)?;
    let out = Inspection {
        mass_matrix,
        bias,
        tau,
        floating_mass_matrix,
        hold_wrench,
        free_base_acc,
        free_qdd,
        free_tau_zero_momentum,
        free_base_twist_zero_momentum,
        free_base_acc_zero_momentum,
        momentum,
        kinetic_energy,
    };
    let mass_rows = out.mass_matrix.transpose();
    let floating_rows = out.floating_mass_matrix.transpose();
    let outputs: [(&'static str, &[f64]); 12] = [
        ("mass_matrix", mass_rows.as_slice()),
        ("bias", &out.bias),
        ("tau", &out.tau),
        ("floating_mass_matrix", floating_rows.as_slice()),
        ("hold_wrench", &out.hold_wrench),
        ("free_base_acc", &out.free_base_acc),
        ("free_qdd", &out.free_qdd),
        ("free_tau_zero_momentum", &out.free_tau_zero_momentum),
        (
            "free_base_twist_zero_momentum",
            &out.free_base_twist_zero_momentum,
        ),
        (
            "free_base_acc_zero_momentum",
            &out.free_base_acc_zero_momentum,
        ),
        ("momentum", &out.momentum),
        ("kinetic_energy", std::slice::from_ref(&out.kinetic_energy)),
    ];
    for (output, values) in outputs {
        if let Some((index, &value)) = values.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(InspectError::NotFinite {
                output,
                index,
                value,
                q_max: max_abs(q),
                qd_max: max_abs(qd),
                qdd_max: max_abs(qdd),
                tau_max: max_abs(tau_in),
                w_max: max_abs(w),
            });
        }
    }
    Ok(out)
}

/// The JSON object of `flextraj inspect` (and of the Python package's `inspect`): the scenario's
/// name, joints and warnings, the inputs as used (q, q̇, q̈, τ, W) and every output of `r`, in
/// that order; matrices as lists of rows.
pub fn to_json(
    scenario: &crate::scenario::Scenario,
    inputs: [&[f64]; 5],
    r: &Inspection,
) -> serde_json::Value {
    let rows = |m: &DMatrix<f64>| {
        m.row_iter()
            .map(|r| r.iter().copied().collect::<Vec<f64>>())
            .collect::<Vec<_>>()
    };
    let [q, qd, qdd, tau_in, w] = inputs;
    serde_json::json!({
        "scenario": scenario.name,
        "joints": scenario.joint_names,
        "q": q,
        "qd": qd,
        "qdd": qdd,
        "tau_in": tau_in,
        "base_twist": w,
        "mass_matrix": rows(&r.mass_matrix),
        "bias": r.bias,
        "tau": r.tau,
        "floating_mass_matrix": rows(&r.floating_mass_matrix),
        "hold_wrench": r.hold_wrench,
        "free_base_acc": r.free_base_acc,
        "free_qdd": r.free_qdd,
        "free_tau_zero_momentum": r.free_tau_zero_momentum,
        "free_base_twist_zero_momentum": r.free_base_twist_zero_momentum,
        "free_base_acc_zero_momentum": r.free_base_acc_zero_momentum,
        "momentum": r.momentum,
        "kinetic_energy": r.kinetic_energy,
        "warnings": scenario.warnings,
    })
}
