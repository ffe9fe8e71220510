//! The values of the scenario format that other modules' sections share: one number with a
//! message free of Rust type names, exact-length lists, and a frame pose ([`PoseSpec`], used by
//! the mount, the payload's grasp and the keep-out volumes of [`crate::geometry::spec`]).
//! Depends on serde and the dynamics crate only, so that a section's format can live with the
//! module that builds it.

use serde::{Deserialize, Serialize};

/// One number of a list, integer or float, with a message free of Rust type names.
pub(crate) struct Number(pub(crate) f64);

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = f64;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<f64, E> {
                Ok(v)
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<f64, E> {
                Ok(v as f64)
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<f64, E> {
                Ok(v as f64)
            }
        }
        d.deserialize_any(V).map(Number)
    }
}

/// Exact-length lists of numbers: serde's arrays drop the elements past their length, these
/// refuse them with the length expected.
pub(crate) mod exact {
    use super::Number;
    use serde::{Deserialize, Deserializer};

    fn list<'de, D: Deserializer<'de>, const N: usize>(
        d: D,
        expected: &'static str,
    ) -> Result<[f64; N], D::Error> {
        struct V<const N: usize>(&'static str);
        impl<'de, const N: usize> serde::de::Visitor<'de> for V<N> {
            type Value = [f64; N];
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(self.0)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<[f64; N], A::Error> {
                let mut out = [0.0; N];
                let mut len = 0;
                while let Some(x) = seq.next_element::<Number>()? {
                    if len < N {
                        out[len] = x.0;
                    }
                    len += 1;
                }
                if len != N {
                    return Err(serde::de::Error::invalid_length(len, &self.0));
                }
                Ok(out)
            }
        }
        d.deserialize_seq(V::<N>(expected))
    }

    /// `[x, y, z]`.
    pub fn xyz<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
        list::<D, 3>(d, "a list of exactly 3 numbers [x, y, z]")
    }

    /// `[roll, pitch, yaw]`.
    pub fn rpy<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
        list::<D, 3>(d, "a list of exactly 3 numbers [roll, pitch, yaw]")
    }

    /// `[v, a, j, s]`.
    pub fn eta<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 4], D::Error> {
        list::<D, 4>(d, "a list of exactly 4 numbers [v, a, j, s]")
    }

    /// `[ωx, ωy, ωz, vx, vy, vz]`.
    pub fn twist<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 6], D::Error> {
        list::<D, 6>(d, "a list of exactly 6 numbers [ωx, ωy, ωz, vx, vy, vz]")
    }

    /// `[ixx, iyy, izz, ixy, ixz, iyz]`.
    pub fn inertia<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 6], D::Error> {
        list::<D, 6>(
            d,
            "a list of exactly 6 numbers [ixx, iyy, izz, ixy, ixz, iyz]",
        )
    }

    /// A `Vec<Vec<f64>>` of waypoints, with messages free of Rust type names.
    pub fn waypoints<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec<f64>>, D::Error> {
        struct Row(Vec<f64>);
        impl<'de> Deserialize<'de> for Row {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                struct V;
                impl<'de> serde::de::Visitor<'de> for V {
                    type Value = Vec<f64>;
                    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                        f.write_str("a waypoint: a list of joint angles (rad), one per joint")
                    }
                    fn visit_seq<A: serde::de::SeqAccess<'de>>(
                        self,
                        mut seq: A,
                    ) -> Result<Vec<f64>, A::Error> {
                        let mut v = Vec::new();
                        while let Some(x) = seq.next_element::<Number>()? {
                            v.push(x.0);
                        }
                        Ok(v)
                    }
                }
                d.deserialize_seq(V).map(Row)
            }
        }
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Vec<Vec<f64>>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a list of waypoints, each a list of joint angles (rad)")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Vec<Vec<f64>>, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = seq.next_element::<Row>()? {
                    if v.len() == crate::limits::MAX_WAYPOINTS {
                        return Err(serde::de::Error::custom(format!(
                            "more than {} waypoints, the limit \
                             (flextraj::limits::MAX_WAYPOINTS)",
                            crate::limits::MAX_WAYPOINTS
                        )));
                    }
                    v.push(x.0);
                }
                Ok(v)
            }
        }
        d.deserialize_seq(V)
    }
}

/// A frame pose: translation (m) and roll–pitch–yaw (rad, URDF convention R = Rz(y) Ry(p) Rx(r)).
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Translation, m.
    #[serde(default, deserialize_with = "exact::xyz")]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw, rad.
    #[serde(default, deserialize_with = "exact::rpy")]
    pub rpy: [f64; 3],
}

impl PoseSpec {
    /// The pose as a transform; `Err` names the first entry that is not finite (`xyz[0]`,
    /// `rpy[2]`) and its value.
    pub fn transform(&self) -> Result<flextraj_dynamics::Transform, (String, f64)> {
        for (i, x) in self.xyz.iter().chain(self.rpy.iter()).enumerate() {
            if !x.is_finite() {
                let name = if i < 3 { "xyz" } else { "rpy" };
                return Err((format!("{name}[{}]", i % 3), *x));
            }
        }
        Ok(flextraj_dynamics::Transform::from_xyz_rpy(
            self.xyz.into(),
            self.rpy.into(),
        ))
    }
}
