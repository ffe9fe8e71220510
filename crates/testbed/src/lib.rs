//! # flextraj-testbed: the single flexible joint on an air-bearing table
//!
//! Tools for the experiment of Carabis & Wen (2022), sections 5.2 and 6.2: a position-controlled
//! motor drives a link through a soft coupling, and vision measures the link angle.
//!
//! 1. [`multisine`]: design the identification test, a Schroeder-phased multisine command.
//! 2. [`record`], [`frf`], [`fit`]: from a measured record (t, q_m, q), the frequency response at
//!    the excited lines and a second-order fit G(s) = (b₁s + ω_n²)/(s² + 2ζω_n s + ω_n²) with DC
//!    gain 1 and a left-half-plane zero (or none), with the fit's quality.
//! 3. [`inversion`]: the motor command q_m(t) that makes the model follow a desired q_d(t),
//!    sampled for a zero-order-held command.
//! 4. [`experiment`]: the virtual testbed that reproduces the paper's Table 3 — naive versus
//!    inverted command, 10 s and 20 s bounded-snap moves, noisy vision, several trials — and
//!    [`spectrum`], how much of a move's spectrum reaches the flexible mode.
//! 5. [`mismatch`]: the virtual testbed over a grid of plant/model factors of ω_n and ζ — how
//!    fast the gain of inversion decays with mis-identification.
//!
//! [`plant`] holds the transfer-function model and its exact zero-order-hold discretisation.
//!
//! ```
//! use flextraj_testbed::*;
//!
//! // Design the test, run it on a virtual plant with 0.01 rad vision noise, identify.
//! let design = MultisineDesign {
//!     base_frequency_hz: 0.01, band_hz: [0.01, 0.4], peak: 0.3, periods: 4, rate_hz: 20.0,
//! };
//! let mut command = Vec::new();
//! Multisine::design(design)?.sample_into(&mut command);
//! let record = simulate_measurement(&SecondOrder::paper(), &command, 20.0, 0.01, 7)?;
//! let frf = estimate_frf(&record, &FrfSettings::default())?;
//! let fit = fit_second_order(&frf, &FitSettings::default())?;
//! assert!((fit.model.natural_frequency_hz() - 0.0792).abs() < 1e-3);
//!
//! // The virtual Table 3 of the paper's experiment.
//! let report = run_testbed(&Scenario::default())?;
//! let naive = report.case(10.0, CommandKind::Naive).unwrap().mean_rmse;
//! let inverted = report.case(10.0, CommandKind::Inverted).unwrap().mean_rmse;
//! assert!(inverted < 0.5 * naive);
//! # Ok::<(), TestbedError>(())
//! ```
//!
//! Command line: `flextraj multisine`, `flextraj identify` and `flextraj testbed`.
//!
//! Evidence: unit tests against closed forms (step response, resonance, move spectra); end-to-end
//! identification from simulated noisy vision, with calibrated standard errors; inversion
//! convergence orders; the Table 3 pattern on the shipped scenario and under model error. The
//! random identification stress test reads its case count from `FLEXTRAJ_STRESS_CASES`
//! (default 8): `FLEXTRAJ_STRESS_CASES=500 cargo test --release -p flextraj-testbed`.
//! Benchmarks: `cargo bench -p flextraj-testbed --bench testbed`.
//!
//! Conventions: SI units, angles in rad, frequencies in Hz where the name says `_hz` and in
//! rad/s otherwise. The library validates its inputs and returns [`TestbedError`]; it never
//! panics on user data, prints, or touches files.
#![warn(missing_docs)]

pub mod error;
pub mod experiment;
pub mod fit;
pub mod frf;
pub mod inversion;
pub mod limits;
pub mod mismatch;
pub mod moves;
pub mod multisine;
pub mod plant;
pub mod record;
pub mod spectrum;

pub use error::{Result, TestbedError};
pub use experiment::{
    run_testbed, simulate_measurement, CaseResult, CommandKind, MoveResult, Scenario,
    TestbedReport, Trace,
};
pub use fit::{
    fit_second_order, Fit, FitRecord, FitSettings, FitStatus, LineFit, LineRecord, ModelFamily,
    ModelRecord, Weighting,
};
pub use frf::{estimate_frf, FrequencyResponse, FrfLine, FrfSettings};
pub use inversion::{inverse_command_into, naive_command_into, CommandGrid, HoldSample, Reference};
pub use mismatch::{mismatch_grid, GridPoint, MismatchGrid};
pub use moves::BoundedSnapMove;
pub use multisine::{Multisine, MultisineDesign};
pub use plant::{Coefficients, Discrete, SecondOrder};
pub use record::Record;
pub use spectrum::MoveSpectrum;
