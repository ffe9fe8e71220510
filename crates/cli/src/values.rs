//! Command-line values of the library's enums: the library names its values (`as_str`, `ALL`)
//! and parses them (`FromStr`) without depending on clap; these parsers list them in `--help`.

use clap::builder::{PossibleValuesParser, TypedValueParser};
use flextraj::scenario::BaseMode;
use flextraj::sim::{Hold, Integrator};
use flextraj::study::{CommandKind, Drive, TimeLawFamily};

/// `--base fixed|controlled|free`.
pub fn base_mode() -> impl TypedValueParser<Value = BaseMode> {
    PossibleValuesParser::new(BaseMode::ALL.map(BaseMode::as_str)).map(|name| {
        BaseMode::ALL
            .into_iter()
            .find(|m| m.as_str() == name)
            .unwrap_or(BaseMode::Free)
    })
}

/// `--hold zoh|linear|cubic`.
pub fn hold() -> impl TypedValueParser<Value = Hold> {
    PossibleValuesParser::new(Hold::ALL.map(Hold::as_str)).map(|name| {
        Hold::ALL
            .into_iter()
            .find(|h| h.as_str() == name)
            .unwrap_or(Hold::Zoh)
    })
}

/// `--command feedforward|naive|fixed-base`.
pub fn command_kind() -> impl TypedValueParser<Value = CommandKind> {
    PossibleValuesParser::new(CommandKind::ALL.map(CommandKind::as_str)).map(|name| {
        CommandKind::ALL
            .into_iter()
            .find(|c| c.as_str() == name)
            .unwrap_or(CommandKind::Feedforward)
    })
}

/// `--drive position|torque`.
pub fn drive() -> impl TypedValueParser<Value = Drive> {
    PossibleValuesParser::new(Drive::ALL.map(Drive::as_str)).map(|name| {
        Drive::ALL
            .into_iter()
            .find(|d| d.as_str() == name)
            .unwrap_or(Drive::Position)
    })
}

/// `--integrator rk6|rk4|modal`.
pub fn integrator() -> impl TypedValueParser<Value = Integrator> {
    PossibleValuesParser::new(Integrator::ALL.map(Integrator::as_str)).map(|name| {
        Integrator::ALL
            .into_iter()
            .find(|i| i.as_str() == name)
            .unwrap_or_default()
    })
}

/// `--time-law bounded-snap|free`.
pub fn time_law_family() -> impl TypedValueParser<Value = TimeLawFamily> {
    PossibleValuesParser::new(TimeLawFamily::ALL.map(TimeLawFamily::as_str)).map(|name| {
        TimeLawFamily::ALL
            .into_iter()
            .find(|f| f.as_str() == name)
            .unwrap_or(TimeLawFamily::BoundedSnap)
    })
}
