//! Options chosen by name (`--base free`, `drive="loop"`): one trait for the enums a user picks
//! by name, so that every front end lists the same names and parses them with the same message.
//!
//! The command line builds its parsers from [`Named::ALL`] and [`Named::as_str`]; Python parses
//! its keyword arguments with [`parse`]. The error of [`parse`] names the setting, the text and
//! the names expected: `drive 'fast': expected position, torque or loop`.

use crate::Error;

/// An option chosen by name.
pub trait Named: Copy + Sized + 'static {
    /// What the option sets, as messages name it (`base`, `time law`, …).
    const SETTING: &'static str;
    /// Every value, in the order listed to the user.
    const ALL: &'static [Self];
    /// The name of this value, on the command line and in files.
    fn as_str(self) -> &'static str;
}

/// The value of `T` named `text`, or an error naming the setting, `text` and the names of
/// [`Named::ALL`].
pub fn parse<T: Named>(text: &str) -> Result<T, Error> {
    T::ALL
        .iter()
        .copied()
        .find(|v| v.as_str() == text)
        .ok_or_else(|| Error::Invalid {
            item: T::SETTING.into(),
            value: format!("'{text}'"),
            expected: names::<T>(),
        })
}

/// The names of `T`'s values as a sentence: `a, b or c`.
pub fn names<T: Named>() -> String {
    let all: Vec<&str> = T::ALL.iter().map(|v| v.as_str()).collect();
    match all.split_last() {
        None => String::new(),
        Some((last, [])) => (*last).to_owned(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}

macro_rules! named {
    ($($t:ty => $setting:literal),* $(,)?) => {$(
        impl Named for $t {
            const SETTING: &'static str = $setting;
            const ALL: &'static [Self] = &<$t>::ALL;
            fn as_str(self) -> &'static str {
                <$t>::as_str(self)
            }
        }
    )*};
}

named! {
    crate::scenario::BaseMode => "base",
    crate::sim::Hold => "hold",
    crate::sim::Integrator => "integrator",
    crate::study::CommandKind => "command",
    crate::study::Drive => "drive",
    crate::study::TimeLawFamily => "time law",
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::{Drive, TimeLawFamily};

    #[test]
    fn every_name_parses_back_and_others_are_refused_by_name() {
        for &d in Drive::ALL.iter() {
            assert_eq!(parse::<Drive>(d.as_str()).unwrap(), d);
        }
        let e = parse::<Drive>("fast").unwrap_err().to_string();
        assert_eq!(
            e,
            "drive 'fast': expected position, torque, loop, state-feedback, torque-feedback or \
             coupled-feedback"
        );
        assert_eq!(names::<TimeLawFamily>(), "bounded-snap or free");
    }
}
