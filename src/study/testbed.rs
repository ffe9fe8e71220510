//! The single flexible-joint testbed of the paper's sections 5.2 and 6.2 as library calls:
//! [`identify`] fits G(s) = q/q_m to a multisine record, [`multisine`] designs the
//! identification command (and, optionally, its virtual measurement through a plant). The
//! virtual experiment itself is [`crate::testbed::run_testbed`].

use crate::testbed::{
    estimate_frf, fit_second_order, simulate_measurement, Fit, FitSettings, FrequencyResponse,
    FrfSettings, ModelFamily, Multisine, MultisineDesign, Record, SecondOrder,
};
use crate::Error;

/// Settings of [`identify`] (`flextraj identify`'s options).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IdentifyOptions {
    /// The excitation's period (s), a whole number of the record's samples; `None`: the record
    /// is one period.
    pub period: Option<f64>,
    /// Periods discarded at the start as transient (`None`: the estimator's default).
    pub discard: Option<usize>,
    /// Frequency band of the lines used (Hz); `None`: every excited line.
    pub band: Option<[f64; 2]>,
    /// The command is a sampled signal through no zero-order hold.
    pub no_hold: bool,
    /// Fit a model with a left-half-plane zero.
    pub zero: bool,
}

/// The result of [`identify`]: the measured frequency response and the fitted model.
#[derive(Clone, Debug)]
pub struct IdentifyOutcome {
    /// The lines of the measured response.
    pub frf: FrequencyResponse,
    /// The second-order fit.
    pub fit: Fit,
}

/// G(s) = q/q_m of `record` (columns t, q_m, q): the frequency response at the excited lines,
/// then a second-order fit.
pub fn identify(record: &Record, options: &IdentifyOptions) -> Result<IdentifyOutcome, Error> {
    let samples_per_period = options
        .period
        .map(|p| record.samples_per_period(p))
        .transpose()?;
    let defaults = FrfSettings::default();
    let frf = estimate_frf(
        record,
        &FrfSettings {
            samples_per_period,
            discard_periods: options.discard.unwrap_or(defaults.discard_periods),
            band_hz: options.band.or(defaults.band_hz),
            zero_order_hold: !options.no_hold,
            ..defaults
        },
    )?;
    let settings = FitSettings {
        family: if options.zero {
            ModelFamily::LeftHalfPlaneZero
        } else {
            ModelFamily::NoZero
        },
        ..FitSettings::default()
    };
    let fit = fit_second_order(&frf, &settings)?;
    Ok(IdentifyOutcome { frf, fit })
}

/// The result of [`multisine`]: the designed signal, its samples at the design's rate, and
/// with a measurement asked for, the record through the plant.
#[derive(Clone, Debug)]
pub struct MultisineOutcome {
    /// The designed signal.
    pub signal: Multisine,
    /// q_m at k / rate, k = 0 … (rad).
    pub samples: Vec<f64>,
    /// The virtual measurement (columns t, q_m, q), when asked for.
    pub measured: Option<Record>,
}

/// A virtual measurement of a multisine through `plant`, with vision noise (rad, standard
/// deviation) from `seed`.
#[derive(Clone, Debug, PartialEq)]
pub struct VirtualMeasurement {
    /// The plant the command goes through.
    pub plant: SecondOrder,
    /// Standard deviation of the link-angle noise (rad).
    pub noise: f64,
    /// Seed of the noise.
    pub seed: u64,
}

/// A Schroeder-phased multisine of `design`, sampled at its rate, and optionally measured.
pub fn multisine(
    design: MultisineDesign,
    measurement: Option<&VirtualMeasurement>,
) -> Result<MultisineOutcome, Error> {
    let rate = design.rate_hz;
    let signal = Multisine::design(design)?;
    let mut samples = Vec::new();
    signal.sample_into(&mut samples);
    let measured = measurement
        .map(|m| simulate_measurement(&m.plant, &samples, rate, m.noise, m.seed))
        .transpose()?;
    Ok(MultisineOutcome {
        signal,
        samples,
        measured,
    })
}
