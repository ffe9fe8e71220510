//! Dotted paths into a scenario file (`base.mount.xyz[0]`, `path.waypoints[-1][2]`), read and
//! written through the file's serde form, so that every field of the format is reachable without
//! a list of names to keep in step with it.

use super::SweepError;
use crate::scenario::ScenarioFile;
use serde_json::Value;

/// One step of a path: a table key or an array index (negative: from the end).
#[derive(Clone, Debug, PartialEq)]
enum Step {
    Key(String),
    Index(i64),
}

/// A parsed dotted path.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldPath {
    text: String,
    steps: Vec<Step>,
}

impl FieldPath {
    /// Parses `a.b[1].c[-1]`.
    pub fn parse(text: &str) -> Result<FieldPath, SweepError> {
        let bad = |message: String| SweepError::Field {
            path: text.to_owned(),
            message,
        };
        let mut steps = Vec::new();
        for part in text.split('.') {
            let (key, mut rest) = match part.find('[') {
                Some(i) => (&part[..i], &part[i..]),
                None => (part, ""),
            };
            if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(bad(format!(
                    "'{part}' is not a key, expected a dotted path such as base.mount.xyz[0]"
                )));
            }
            steps.push(Step::Key(key.to_owned()));
            while !rest.is_empty() {
                let close = rest
                    .find(']')
                    .filter(|_| rest.starts_with('['))
                    .ok_or_else(|| bad(format!("'{rest}' is not an index such as [0]")))?;
                let index: i64 = rest[1..close]
                    .trim()
                    .parse()
                    .map_err(|_| bad(format!("'{}' is not an integer index", &rest[1..close])))?;
                steps.push(Step::Index(index));
                rest = &rest[close + 1..];
            }
        }
        Ok(FieldPath {
            text: text.to_owned(),
            steps,
        })
    }

    /// The path as written.
    pub fn text(&self) -> &str {
        &self.text
    }

    fn err(&self, message: String) -> SweepError {
        SweepError::Field {
            path: self.text.clone(),
            message,
        }
    }

    /// The value the path names; an error says which step does not exist.
    fn locate<'a>(&self, doc: &'a mut Value) -> Result<&'a mut Value, SweepError> {
        let mut at = doc;
        let mut so_far = String::new();
        for step in &self.steps {
            let here = if so_far.is_empty() {
                "the scenario".to_string()
            } else {
                format!("'{so_far}'")
            };
            at = match (step, at) {
                (Step::Key(k), Value::Object(map)) => {
                    let keys: Vec<String> = map.keys().cloned().collect();
                    map.get_mut(k).filter(|v| !v.is_null()).ok_or_else(|| {
                        self.err(format!("{here} has no '{k}' (it has: {})", keys.join(", ")))
                    })?
                }
                (Step::Index(i), Value::Array(items)) => {
                    let len = items.len() as i64;
                    let j = if *i < 0 { len + i } else { *i };
                    if !(0..len).contains(&j) {
                        return Err(
                            self.err(format!("index {i} out of range: {here} has {len} entries"))
                        );
                    }
                    &mut items[j as usize]
                }
                (Step::Index(i), Value::Number(_)) => {
                    return Err(self.err(format!(
                        "{here} is a single number for every joint, not a list: name it \
                         without [{i}], or give one value per joint in the scenario"
                    )))
                }
                (Step::Key(k), v) => {
                    return Err(self.err(format!("{here} is {}, it has no key '{k}'", kind(v))))
                }
                (Step::Index(i), v) => {
                    return Err(self.err(format!("{here} is {}, it has no index [{i}]", kind(v))))
                }
            };
            match step {
                Step::Key(k) if so_far.is_empty() => so_far.push_str(k),
                Step::Key(k) => {
                    so_far.push('.');
                    so_far.push_str(k);
                }
                Step::Index(i) => so_far.push_str(&format!("[{i}]")),
            }
        }
        Ok(at)
    }

    /// The number at this path of `doc`.
    pub fn get(&self, doc: &Value) -> Result<f64, SweepError> {
        let mut copy = doc.clone();
        let v = self.locate(&mut copy)?;
        v.as_f64().ok_or_else(|| {
            self.err(format!(
                "is {}, expected a number (name one element of a list, e.g. {}[0])",
                kind(v),
                self.text
            ))
        })
    }

    /// Sets the number at this path of `doc`.
    pub fn set(&self, doc: &mut Value, value: f64) -> Result<(), SweepError> {
        if !value.is_finite() {
            return Err(self.err(format!("value {value}, expected a finite number")));
        }
        let text = self.text.clone();
        let v = self.locate(doc)?;
        if !v.is_number() {
            return Err(SweepError::Field {
                path: text.clone(),
                message: format!(
                    "is {}, expected a number (name one element of a list, e.g. {text}[0])",
                    kind(v)
                ),
            });
        }
        *v = Value::from(value);
        Ok(())
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "absent",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "a list",
        Value::Object(_) => "a table",
    }
}

/// The value at dotted `path` of a scenario file, in its serde form (a number, a list, a table).
pub fn get_field(file: &ScenarioFile, path: &str) -> Result<Value, crate::Error> {
    let p = FieldPath::parse(path)?;
    let mut doc = serde_json::to_value(file).map_err(|e| p.err(e.to_string()))?;
    Ok(p.locate(&mut doc).map(|v| v.clone())?)
}

/// A copy of `file` with the value at dotted `path` replaced by `value` (any serde value: a
/// number, a list, a string such as a base mode). The path must exist; the new file must still
/// be of the scenario format, else the error names the path and what the format expected.
/// Ranges are checked later, by [`crate::scenario::Scenario::build`].
pub fn set_field(
    file: &ScenarioFile,
    path: &str,
    value: Value,
) -> Result<ScenarioFile, crate::Error> {
    let p = FieldPath::parse(path)?;
    let mut doc = serde_json::to_value(file).map_err(|e| p.err(e.to_string()))?;
    if let Value::Number(n) = &value {
        if n.as_f64().is_some_and(|x| !x.is_finite()) {
            return Err(p.err(format!("value {n}, expected a finite number")).into());
        }
    }
    // The value as the message quotes it: a list of 100,000 waypoints is not echoed whole.
    let shown = crate::limits::abridged(&value.to_string(), 200);
    *p.locate(&mut doc)? = value;
    Ok(serde_json::from_value(doc).map_err(|e| {
        // serde names Rust types ("expected f64"); the message speaks of the format's.
        let e = e.to_string().replace("expected f64", "expected a number");
        p.err(format!("value {shown}: {e}"))
    })?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{Origin, BUILTIN_SCENARIO};

    fn builtin() -> ScenarioFile {
        ScenarioFile::parse(BUILTIN_SCENARIO, &Origin::Builtin).unwrap()
    }

    #[test]
    fn get_and_set_round_trip() {
        let f = builtin();
        let m = get_field(&f, "payload.body.cylinder.mass").unwrap();
        assert_eq!(m.as_f64(), Some(2200.0));
        let g = set_field(&f, "payload.body.cylinder.mass", Value::from(1234.5)).unwrap();
        assert_eq!(
            get_field(&g, "payload.body.cylinder.mass")
                .unwrap()
                .as_f64(),
            Some(1234.5)
        );
        let last = get_field(&f, "path.waypoints[-1][6]").unwrap();
        assert_eq!(last.as_f64(), Some(f.path.waypoints[1][6]));
        let g = set_field(&f, "base.mode", Value::from("controlled")).unwrap();
        assert_eq!(g.base.mode, crate::scenario::BaseMode::Controlled);
    }

    #[test]
    fn errors_name_the_step() {
        let f = builtin();
        let e = get_field(&f, "payload.body.cylinder.mas")
            .unwrap_err()
            .to_string();
        assert!(e.contains("'payload.body.cylinder' has no 'mas'"), "{e}");
        assert!(e.contains("mass, radius, length"), "{e}");
        let e = get_field(&f, "path.waypoints[5]").unwrap_err().to_string();
        assert!(
            e.contains("index 5 out of range: 'path.waypoints' has 2 entries"),
            "{e}"
        );
        let e = set_field(&f, "base.mode", Value::from("floating"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("base.mode") && e.contains("floating"), "{e}");
        let e = FieldPath::parse("a..b").unwrap_err().to_string();
        assert!(e.contains("is not a key"), "{e}");
    }
}
