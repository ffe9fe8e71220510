//! The uncertainty file, and the seeded draws of every trial.

use super::RobustnessError;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::path::Path;

/// An uncertain parameter of the plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Parameter {
    /// Joint stiffness K, relative, per joint.
    Stiffness,
    /// Motor damping b_m, relative, per joint.
    MotorDamping,
    /// Motor inertia I_m, relative, per joint.
    MotorInertia,
    /// Gear ratio N, relative, per joint.
    GearRatio,
    /// Link damping b_l, absolute (N·m·s/rad), per joint.
    LinkDamping,
    /// Payload mass, relative.
    PayloadMass,
    /// Payload COM position, absolute (m), per axis.
    PayloadCom,
    /// Payload rotational inertia, relative.
    PayloadInertia,
    /// Base mass, relative.
    BaseMass,
    /// Base rotational inertia, relative.
    BaseInertia,
    /// Mount attitude of the arm's root in the base, absolute rotation vector (rad).
    MountAngle,
    /// Mount position of the arm's root in the base, absolute (m), per axis.
    MountPosition,
}

impl Parameter {
    /// Every parameter, in the order of the tables.
    pub const ALL: [Parameter; 12] = [
        Parameter::Stiffness,
        Parameter::MotorDamping,
        Parameter::MotorInertia,
        Parameter::GearRatio,
        Parameter::LinkDamping,
        Parameter::PayloadMass,
        Parameter::PayloadCom,
        Parameter::PayloadInertia,
        Parameter::BaseMass,
        Parameter::BaseInertia,
        Parameter::MountAngle,
        Parameter::MountPosition,
    ];

    /// The name in the uncertainty file.
    pub fn name(self) -> &'static str {
        match self {
            Parameter::Stiffness => "stiffness",
            Parameter::MotorDamping => "motor_damping",
            Parameter::MotorInertia => "motor_inertia",
            Parameter::GearRatio => "gear_ratio",
            Parameter::LinkDamping => "link_damping",
            Parameter::PayloadMass => "payload_mass",
            Parameter::PayloadCom => "payload_com",
            Parameter::PayloadInertia => "payload_inertia",
            Parameter::BaseMass => "base_mass",
            Parameter::BaseInertia => "base_inertia",
            Parameter::MountAngle => "mount_angle",
            Parameter::MountPosition => "mount_position",
        }
    }

    /// For a relative parameter, the symbol of the nominal value it scales and whether a zero
    /// factor 1 + δ = 0 is allowed (a damping may vanish; a stiffness, an inertia, a mass or a
    /// gear ratio may not); `None` for an absolute parameter.
    fn scaled(self) -> Option<(&'static str, bool)> {
        match self {
            Parameter::Stiffness => Some(("K", false)),
            Parameter::MotorDamping => Some(("b_m", true)),
            Parameter::MotorInertia => Some(("I_m", false)),
            Parameter::GearRatio => Some(("N", false)),
            Parameter::PayloadMass => Some(("the payload mass", false)),
            Parameter::PayloadInertia => Some(("the payload inertia", false)),
            Parameter::BaseMass => Some(("the base mass", false)),
            Parameter::BaseInertia => Some(("the base inertia", false)),
            Parameter::LinkDamping
            | Parameter::PayloadCom
            | Parameter::MountAngle
            | Parameter::MountPosition => None,
        }
    }

    fn from_name(name: &str) -> Option<Parameter> {
        Parameter::ALL.into_iter().find(|p| p.name() == name)
    }

    /// How many values one draw has for a model of `n` joints.
    pub(super) fn width(self, n: usize) -> usize {
        match self {
            Parameter::Stiffness
            | Parameter::MotorDamping
            | Parameter::MotorInertia
            | Parameter::GearRatio
            | Parameter::LinkDamping => n,
            Parameter::PayloadCom | Parameter::MountAngle | Parameter::MountPosition => 3,
            _ => 1,
        }
    }
}

/// The distribution of a parameter's error δ.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Distribution {
    /// Gaussian, standard deviation = spread.
    Normal,
    /// Uniform on [−spread, spread].
    Uniform,
}

/// Where a normal draw is truncated, in standard deviations: a unit draw beyond ±4 is drawn
/// again (a probability of 6.3 × 10⁻⁵ a draw), so that every draw lies in
/// [bias − 4·spread, bias + 4·spread] ([`Spread::support`]).
pub const NORMAL_TRUNCATION: f64 = 4.0;

/// How one parameter is uncertain.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Spread {
    /// The parameter.
    pub parameter: Parameter,
    /// Its distribution.
    pub distribution: Distribution,
    /// Standard deviation (normal) or half-width (uniform), ≥ 0.
    pub spread: f64,
    /// Added to every draw.
    pub bias: f64,
}

impl Spread {
    /// The smallest and largest δ a draw can take: bias ± spread (uniform), bias ±
    /// [`NORMAL_TRUNCATION`]·spread (normal).
    pub fn support(&self) -> (f64, f64) {
        let w = match self.distribution {
            Distribution::Normal => NORMAL_TRUNCATION * self.spread,
            Distribution::Uniform => self.spread,
        };
        (self.bias - w, self.bias + w)
    }

    /// Whether every draw keeps the plant meaningful: a relative parameter's factor 1 + δ
    /// stays > 0 (≥ 0 for the motor damping) over the whole [`Spread::support`]; `Err` names
    /// the parameter, its spread and what is allowed.
    pub fn check(&self) -> Result<(), String> {
        let name = self.parameter.name();
        if !(self.spread.is_finite() && self.spread >= 0.0 && self.bias.is_finite()) {
            return Err(format!(
                "[{name}]: spread = {}, bias = {}, expected a finite spread ≥ 0 and a finite bias",
                self.spread, self.bias
            ));
        }
        let Some((symbol, zero_allowed)) = self.parameter.scaled() else {
            return Ok(());
        };
        let (low, _) = self.support();
        if low > -1.0 || (zero_allowed && low == -1.0) {
            return Ok(());
        }
        let (how, width) = match self.distribution {
            Distribution::Normal => (
                format!(
                    "a normal spread of {} (truncated at ±{NORMAL_TRUNCATION} standard deviations)",
                    self.spread
                ),
                format!("{NORMAL_TRUNCATION}·spread"),
            ),
            Distribution::Uniform => (
                format!("a uniform spread of {}", self.spread),
                "spread".to_string(),
            ),
        };
        Err(format!(
            "[{name}]: {how} with bias {} draws δ down to {low}, a factor 1 + δ {} 0 on {symbol}; \
             expected bias − {width} {} −1",
            self.bias,
            if zero_allowed { "<" } else { "≤" },
            if zero_allowed { "≥" } else { ">" },
        ))
    }
}

/// The uncertain parameters (those not listed are exact).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Uncertainty {
    /// One entry per uncertain parameter, in file order.
    pub parameters: Vec<Spread>,
}

impl Uncertainty {
    /// Reads an uncertainty file (see the module docs of `flextraj::robustness`).
    pub fn read(path: &Path) -> Result<Uncertainty, crate::Error> {
        let text = crate::io::read_string(path).map_err(|e| RobustnessError::Uncertainty {
            file: path.display().to_string(),
            message: format!("cannot be read: {e}"),
        })?;
        Self::parse(&path.display().to_string(), &text)
    }

    /// Parses the text of an uncertainty file; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<Uncertainty, crate::Error> {
        Ok(Self::parse_text(file, text)?)
    }

    fn parse_text(file: &str, text: &str) -> Result<Uncertainty, RobustnessError> {
        let fail = |message: String| RobustnessError::Uncertainty {
            file: file.to_string(),
            message,
        };
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| fail(format!("not valid TOML: {e}")))?;
        let valid = || {
            Parameter::ALL
                .iter()
                .map(|p| p.name())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut parameters = Vec::new();
        for (name, value) in &table {
            let parameter = Parameter::from_name(name).ok_or_else(|| {
                fail(format!(
                    "unknown parameter '{name}', expected one of {}",
                    valid()
                ))
            })?;
            let entry = value.as_table().ok_or_else(|| {
                fail(format!(
                    "[{name}] must be a table with distribution and spread"
                ))
            })?;
            for key in entry.keys() {
                if !["distribution", "spread", "bias"].contains(&key.as_str()) {
                    return Err(fail(format!(
                        "[{name}]: unknown key '{key}', expected distribution, spread, bias"
                    )));
                }
            }
            let number = |key: &str, default: Option<f64>| -> Result<f64, RobustnessError> {
                match entry.get(key) {
                    None => default.ok_or_else(|| fail(format!("[{name}]: missing '{key}'"))),
                    Some(v) => v
                        .as_float()
                        .or_else(|| v.as_integer().map(|i| i as f64))
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| {
                            fail(format!("[{name}].{key} = {v}, expected a finite number"))
                        }),
                }
            };
            let spread = number("spread", None)?;
            if spread < 0.0 {
                return Err(fail(format!("[{name}].spread = {spread}, expected ≥ 0")));
            }
            let bias = number("bias", Some(0.0))?;
            let distribution = match entry.get("distribution").map(|v| v.as_str()) {
                None => Distribution::Normal,
                Some(Some("normal")) => Distribution::Normal,
                Some(Some("uniform")) => Distribution::Uniform,
                Some(other) => {
                    return Err(fail(format!(
                        "[{name}].distribution = {}, expected \"normal\" or \"uniform\"",
                        other.map_or_else(
                            || entry["distribution"].to_string(),
                            |s| format!("\"{s}\"")
                        )
                    )))
                }
            };
            let entry = Spread {
                parameter,
                distribution,
                spread,
                bias,
            };
            entry.check().map_err(fail)?;
            parameters.push(entry);
        }
        Ok(Uncertainty { parameters })
    }

    /// Checks every entry ([`Spread::check`]): for an uncertainty built in code rather than
    /// read.
    pub fn check(&self) -> Result<(), RobustnessError> {
        for s in &self.parameters {
            s.check().map_err(|message| RobustnessError::Uncertainty {
                file: "uncertainty".into(),
                message,
            })?;
        }
        Ok(())
    }

    /// One draw for a model of `n` joints.
    pub fn draw(&self, rng: &mut StdRng, n: usize) -> Draw {
        Draw {
            values: self
                .parameters
                .iter()
                .map(|s| {
                    let v = (0..s.parameter.width(n))
                        .map(|_| {
                            let unit = match s.distribution {
                                Distribution::Normal => truncated_gaussian(rng),
                                Distribution::Uniform => rng.random_range(-1.0..=1.0),
                            };
                            s.bias + s.spread * unit
                        })
                        .collect();
                    (s.parameter, v)
                })
                .collect(),
        }
    }
}

/// A standard normal sample truncated to ±[`NORMAL_TRUNCATION`] (drawn again beyond).
fn truncated_gaussian(rng: &mut StdRng) -> f64 {
    loop {
        let z = gaussian(rng);
        if z.abs() <= NORMAL_TRUNCATION {
            return z;
        }
    }
}

/// A standard normal sample (Box–Muller).
fn gaussian(rng: &mut StdRng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// The RNG of trial `trial` for `seed`: independent of threads and order.
pub fn trial_rng(seed: u64, trial: usize) -> StdRng {
    let mix = |mut z: u64| {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    StdRng::seed_from_u64(mix(seed ^ mix(trial as u64)))
}

/// The seed of the encoder noise of trial `trial` (the loop execution): the same for every
/// command of the trial; `usize::MAX` for the nominal and sensitivity runs.
pub(super) fn noise_seed(seed: u64, trial: usize) -> u64 {
    trial_rng(seed ^ 0x006E_6F69_7365, trial).random()
}

/// The errors δ of one trial, per parameter.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Draw {
    /// (parameter, δ per joint or axis).
    pub values: Vec<(Parameter, Vec<f64>)>,
}
