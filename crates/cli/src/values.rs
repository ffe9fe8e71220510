//! Command-line values of the library's named options ([`flextraj::named::Named`]): the library
//! names its values and parses them without depending on clap; this parser lists them in
//! `--help` (`--base fixed|controlled|free`, `--drive position|torque|loop`, …).

use clap::builder::{PossibleValuesParser, TypedValueParser};
use flextraj::named::Named;

/// The parser of a named option: its possible values are `T::ALL`'s names.
pub fn named<T: Named + Send + Sync>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(T::ALL.iter().map(|v| v.as_str())).map(|name| {
        // clap only passes on one of the names listed above
        flextraj::named::parse::<T>(&name).unwrap_or(T::ALL[0])
    })
}
