//! # flextraj-profile: bounded-snap rest-to-rest motion profiles
//!
//! The time law λ(t) of Carabis & Wen (2022, section 4): λ moves from 0 at rest to a distance
//! D at rest (D = 1 for a path parameter λ ∈ [0, 1]) under the limits
//! η = [v, a, j, s] (SI: units/s … units/s⁴),
//!
//! ```text
//! |λ̇| ≤ v,   |λ̈| ≤ a,   |λ⃛| ≤ j,   λ⁗ ∈ {+s, 0, −s} piecewise constant,
//! ```
//!
//! so λ, λ̇, λ̈ and λ⃛ are continuous and λ⁗ jumps only at the phase boundaries.
//!
//! The stages, one module each:
//!
//! 1. [`recursive`] — the construction of Nguyen, Ng & Chen (2008) used by the paper: the
//!    order-k profile is built from the order-(k − 1) profile of its derivative, each limit
//!    reached or not. 15 phases; T_f in closed form. The trapezoid (v, a) and the S-curve
//!    (v, a, j) come from the same code ([`Profile::trapezoid`], [`Profile::s_curve`]).
//! 2. [`optimal`] — the truly minimum-time profile under the same limits, where it has a finite
//!    structure (|D| ≤ [`optimal_max_distance`]: the velocity limit inactive). 11 phases.
//! 3. [`Profile`] — either one as a function of time: its phases ([`Segment`]s with their
//!    switch times and start states), [`Profile::eval`] at any time and
//!    [`Profile::sample_into`] at a sample rate without allocation per sample.
//! 4. [`free`] — the free-form law of [`Kind::Free`]: any number of pieces of constant snap
//!    from rest to rest, and the exact record ([`TimeLaw`]) of any profile, with its
//!    validated inverse.
//!
//! ```
//! use flextraj_profile::{Limits, Profile};
//!
//! let eta = Limits::new(0.04, 0.05, 0.02, 0.3)?;
//! let profile = Profile::recursive(eta, 1.0)?;
//! assert!((profile.duration() - 27.9).abs() < 0.05);
//! let [lambda, ..] = profile.eval(profile.duration());
//! assert_eq!(lambda, 1.0);
//! # Ok::<(), flextraj_profile::ProfileError>(())
//! ```
//!
//! Invalid input (a limit that is not finite and > 0, a zero or non-finite distance) is a
//! [`ProfileError`] naming the item and its value; nothing here panics on user data, prints or
//! touches files.
//!
//! Scaling laws, exact for both kinds: η scaled by (c, c², c³, c⁴) divides T_f by c; D and η
//! both scaled by k leave T_f unchanged.
//!
//! Tests: `cargo test -p flextraj-profile` runs 300 seeded random cases per stress test and
//! 10 linear programmes per minimality test;
//! `FLEXTRAJ_STRESS_CASES=1000000 cargo test --release -p flextraj-profile --test stress` runs a
//! million, `FLEXTRAJ_LP_CASES=300 … --test minimality` three hundred LPs.
#![warn(missing_docs)]

mod error;
pub mod free;
mod limits;
pub mod optimal;
mod profile;
pub mod recursive;
mod roots;
mod segment;

pub use error::ProfileError;
pub use free::{Piece, TimeLaw, MAX_RECORD_PIECES};
pub use limits::{Limits, Reached};
pub use optimal::optimal_max_distance;
pub use profile::{duration, Kind, ParseKindError, Profile, MAX_SAMPLES, MAX_SEGMENTS};
pub use segment::Segment;
