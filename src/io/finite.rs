//! The guard before a record is written: no NaN or ±inf where a result belongs.
//!
//! JSON has no NaN: serde_json writes a non-finite number as `null`, which reads back as a
//! missing value, so a diverged figure would leave a summary looking whole with exit 0.
//! [`first_non_finite`] walks a record as serde sees it and returns the first non-finite
//! number with its path (`peaks.motor_torque[3]`); the writers of [`super`] turn it into
//! [`super::IoError::NonFinite`], naming the file and the field, before anything is written.
//! Where a non-finite figure is a documented status (a robustness trial or sensitivity run that
//! diverged, the percentiles of a command none of whose trials completed), the writer passes
//! the paths it allows.

use serde::ser::{self, Serialize};
use std::fmt;

/// The first non-finite number of `record` whose path `allowed` does not accept, with that
/// path (keys joined by `.`, sequence indices in brackets: `rows[2].peak`).
pub fn first_non_finite(
    record: &impl Serialize,
    allowed: &dyn Fn(&str) -> bool,
) -> Option<(String, f64)> {
    let mut walker = Walker {
        path: Vec::new(),
        found: None,
        allowed,
    };
    let _ = record.serialize(&mut walker);
    walker.found
}

enum Segment {
    Key(String),
    Index(usize),
}

struct Walker<'a> {
    path: Vec<Segment>,
    found: Option<(String, f64)>,
    allowed: &'a dyn Fn(&str) -> bool,
}

impl Walker<'_> {
    fn path_text(&self) -> String {
        let mut s = String::new();
        for seg in &self.path {
            match seg {
                Segment::Key(k) => {
                    if !s.is_empty() {
                        s.push('.');
                    }
                    s.push_str(k);
                }
                Segment::Index(i) => s.push_str(&format!("[{i}]")),
            }
        }
        s
    }

    fn number(&mut self, x: f64) -> Result<(), Found> {
        if x.is_finite() {
            return Ok(());
        }
        let path = self.path_text();
        if (self.allowed)(&path) {
            return Ok(());
        }
        self.found = Some((path, x));
        Err(Found)
    }

    fn within(&mut self, seg: Segment, value: &(impl Serialize + ?Sized)) -> Result<(), Found> {
        self.path.push(seg);
        let r = value.serialize(&mut *self);
        self.path.pop();
        r
    }
}

/// Stops the walk at the first non-finite number (or carries a record's own error).
#[derive(Debug)]
struct Found;

impl fmt::Display for Found {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a non-finite number")
    }
}

impl std::error::Error for Found {}

impl ser::Error for Found {
    fn custom<T: fmt::Display>(_: T) -> Self {
        Found
    }
}

/// The text of a map key (a string, a number or a unit variant).
fn key_text(key: &(impl Serialize + ?Sized)) -> String {
    match serde_json::to_value(key) {
        Ok(serde_json::Value::String(s)) => s,
        Ok(v) => v.to_string(),
        Err(_) => "?".to_string(),
    }
}

struct Compound<'w, 'a> {
    walker: &'w mut Walker<'a>,
    index: usize,
    key: Option<String>,
    variant: bool,
}

impl Compound<'_, '_> {
    fn element(&mut self, value: &(impl Serialize + ?Sized)) -> Result<(), Found> {
        let i = self.index;
        self.index += 1;
        self.walker.within(Segment::Index(i), value)
    }

    fn field(&mut self, key: &str, value: &(impl Serialize + ?Sized)) -> Result<(), Found> {
        self.walker.within(Segment::Key(key.to_string()), value)
    }

    fn finish(self) -> Result<(), Found> {
        if self.variant {
            self.walker.path.pop();
        }
        Ok(())
    }
}

impl<'w, 'a> ser::Serializer for &'w mut Walker<'a> {
    type Ok = ();
    type Error = Found;
    type SerializeSeq = Compound<'w, 'a>;
    type SerializeTuple = Compound<'w, 'a>;
    type SerializeTupleStruct = Compound<'w, 'a>;
    type SerializeTupleVariant = Compound<'w, 'a>;
    type SerializeMap = Compound<'w, 'a>;
    type SerializeStruct = Compound<'w, 'a>;
    type SerializeStructVariant = Compound<'w, 'a>;

    fn serialize_bool(self, _: bool) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_i8(self, _: i8) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_i16(self, _: i16) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_i32(self, _: i32) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_i64(self, _: i64) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_u8(self, _: u8) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_u16(self, _: u16) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_u32(self, _: u32) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_u64(self, _: u64) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_f32(self, v: f32) -> Result<(), Found> {
        self.number(f64::from(v))
    }
    fn serialize_f64(self, v: f64) -> Result<(), Found> {
        self.number(v)
    }
    fn serialize_char(self, _: char) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_str(self, _: &str) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_none(self) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), Found> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<(), Found> {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<(), Found> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<(), Found> {
        self.within(Segment::Key(variant.to_string()), value)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Compound<'w, 'a>, Found> {
        Ok(Compound {
            walker: self,
            index: 0,
            key: None,
            variant: false,
        })
    }
    fn serialize_tuple(self, len: usize) -> Result<Compound<'w, 'a>, Found> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        len: usize,
    ) -> Result<Compound<'w, 'a>, Found> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Compound<'w, 'a>, Found> {
        self.path.push(Segment::Key(variant.to_string()));
        Ok(Compound {
            walker: self,
            index: 0,
            key: None,
            variant: true,
        })
    }
    fn serialize_map(self, len: Option<usize>) -> Result<Compound<'w, 'a>, Found> {
        self.serialize_seq(len)
    }
    fn serialize_struct(self, _: &'static str, len: usize) -> Result<Compound<'w, 'a>, Found> {
        self.serialize_seq(Some(len))
    }
    fn serialize_struct_variant(
        self,
        name: &'static str,
        index: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<Compound<'w, 'a>, Found> {
        self.serialize_tuple_variant(name, index, variant, len)
    }
}

impl ser::SerializeSeq for Compound<'_, '_> {
    type Ok = ();
    type Error = Found;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        self.element(value)
    }
    fn end(self) -> Result<(), Found> {
        self.finish()
    }
}

impl ser::SerializeTuple for Compound<'_, '_> {
    type Ok = ();
    type Error = Found;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        self.element(value)
    }
    fn end(self) -> Result<(), Found> {
        self.finish()
    }
}

impl ser::SerializeTupleStruct for Compound<'_, '_> {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        self.element(value)
    }
    fn end(self) -> Result<(), Found> {
        self.finish()
    }
}

impl ser::SerializeTupleVariant for Compound<'_, '_> {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        self.element(value)
    }
    fn end(self) -> Result<(), Found> {
        self.finish()
    }
}

impl ser::SerializeMap for Compound<'_, '_> {
    type Ok = ();
    type Error = Found;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Found> {
        self.key = Some(key_text(key));
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        let key = self.key.take().unwrap_or_default();
        self.field(&key, value)
    }
    fn end(self) -> Result<(), Found> {
        self.finish()
    }
}

impl ser::SerializeStruct for Compound<'_, '_> {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), Found> {
        self.field(key, value)
    }
    fn end(self) -> Result<(), Found> {
        self.finish()
    }
}

impl ser::SerializeStructVariant for Compound<'_, '_> {
    type Ok = ();
    type Error = Found;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), Found> {
        self.field(key, value)
    }
    fn end(self) -> Result<(), Found> {
        self.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::first_non_finite;
    use std::collections::BTreeMap;

    #[derive(serde::Serialize)]
    struct Peaks {
        motor_torque: Vec<f64>,
        binding: Option<f64>,
    }

    #[derive(serde::Serialize)]
    enum Status {
        Done { time: f64 },
    }

    #[derive(serde::Serialize)]
    struct Summary {
        name: String,
        peaks: Peaks,
        pair: (f64, f32),
        status: Status,
        by_name: BTreeMap<String, f64>,
    }

    fn summary() -> Summary {
        Summary {
            name: "x".into(),
            peaks: Peaks {
                motor_torque: vec![1.0, 2.0, 3.0, 4.0],
                binding: None,
            },
            pair: (1.0, 2.0),
            status: Status::Done { time: 1.0 },
            by_name: [("a".to_string(), 1.0)].into_iter().collect(),
        }
    }

    #[test]
    fn names_the_path_of_every_kind_of_place() {
        let none = |_: &str| false;
        assert_eq!(first_non_finite(&summary(), &none), None);
        let mut s = summary();
        s.peaks.motor_torque[3] = f64::NAN;
        let (path, x) = first_non_finite(&s, &none).unwrap();
        assert_eq!(path, "peaks.motor_torque[3]");
        assert!(x.is_nan());
        let mut s = summary();
        s.peaks.binding = Some(f64::INFINITY);
        assert_eq!(
            first_non_finite(&s, &none),
            Some(("peaks.binding".into(), f64::INFINITY))
        );
        let mut s = summary();
        s.pair.1 = f32::NEG_INFINITY;
        assert_eq!(
            first_non_finite(&s, &none),
            Some(("pair[1]".into(), f64::NEG_INFINITY))
        );
        let mut s = summary();
        s.status = Status::Done { time: f64::NAN };
        assert_eq!(first_non_finite(&s, &none).unwrap().0, "status.Done.time");
        let mut s = summary();
        s.by_name.insert("b c".into(), f64::NAN);
        assert_eq!(first_non_finite(&s, &none).unwrap().0, "by_name.b c");
    }

    #[test]
    fn allowed_paths_are_passed_over() {
        let mut s = summary();
        s.peaks.motor_torque[1] = f64::NAN;
        s.peaks.motor_torque[2] = f64::NAN;
        let allow_1 = |p: &str| p == "peaks.motor_torque[1]";
        assert_eq!(
            first_non_finite(&s, &allow_1).unwrap().0,
            "peaks.motor_torque[2]"
        );
        let allow_all = |p: &str| p.starts_with("peaks.");
        assert_eq!(first_non_finite(&s, &allow_all), None);
    }
}
