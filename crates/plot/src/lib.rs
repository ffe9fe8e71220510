//! Figures and reports for flextraj: a small declarative figure model, rendered to PNG and SVG
//! with an embedded font, figure builders in the vocabulary of Carabis & Wen (2022), the
//! spectrum of a motion, and a self-contained HTML report.
//!
//! The crate knows nothing of robots: it draws the plain arrays it is given. Units are the
//! caller's and appear in the axis labels; the builders of [`figures`] take SI quantities and
//! say which.
//!
//! ```
//! use flextraj_plot::{Figure, Panel, Series, RefLine, color};
//!
//! let t: Vec<f64> = (0..=100).map(|k| k as f64 * 0.1).collect();
//! let tau: Vec<f64> = t.iter().map(|t| 40.0 * (0.6 * t).sin()).collect();
//! let figure = Figure::new("Motor torque", 800, 400).panel(
//!     Panel::new("left_w1")
//!         .labels("t [s]", "τ_m [N·m]")
//!         .series(Series::line("τ_m", t, tau))
//!         .hline(RefLine::new("limit ±50 N·m", vec![-50.0, 50.0], color::LIMIT_RED)),
//! );
//! let png = flextraj_plot::to_png_bytes(&figure)?;
//! assert_eq!(&png[1..4], b"PNG");
//! let svg = flextraj_plot::to_svg_string(&figure)?;
//! assert!(svg.contains("limit ±50 N·m"));
//! # Ok::<(), flextraj_plot::Error>(())
//! ```
//!
//! Modules: [`figure`] (the model and its data rules), [`render`] (layout, PNG, SVG, atomic
//! files), [`figures`] (ready-made figures of the paper), [`spectrum`] (Fourier magnitude of a
//! sampled motion), [`report`] (HTML), [`color`] (palette).
//!
//! # Rendering
//!
//! Text is set in DejaVu Sans, compiled into the crate (`assets/DejaVuSans.ttf`, licence in
//! `assets/DejaVuSans-LICENSE.txt`): rendering needs no system font library. PNGs are drawn by
//! the crate itself: every line, disc and glyph is reduced to polygons whose exact pixel
//! coverage (signed-area accumulation, `ab_glyph_rasterizer`) gives anti-aliased edges at
//! fractional widths and positions; glyphs keep their side bearings and kerning. SVGs are
//! written directly, with real `<text>` naming the embedded face first in their font list, and
//! the layout of both comes from the same font metrics, so the two formats match.
//!
//! # Tests
//!
//! `cargo test -p flextraj-plot` renders every ready-made figure on data shaped like the case
//! study and checks the files (PNG header and size, SVG as XML, the report's lack of external
//! references). The seeded stress test of hostile figures runs `FLEXTRAJ_STRESS_CASES` cases
//! (default 40), e.g. `FLEXTRAJ_STRESS_CASES=5000 cargo test -p flextraj-plot --release --test
//! stress`. `cargo run -p flextraj-plot --example gallery -- DIR` writes every figure and a
//! report into `DIR` to look at; `cargo bench -p flextraj-plot` times the largest figure.
#![warn(missing_docs)]

mod axis;
mod canvas;
pub mod color;
mod error;
pub mod figure;
pub mod figures;
mod font;
mod geometry;
mod markup;
pub mod render;
pub mod report;
pub mod spectrum;

pub use color::Color;
pub use error::Error;
pub use figure::{Figure, FigureLegend, LegendPosition, Panel, RefLine, Scale, Series, Style};
pub use font::DEJAVU_SANS;
pub use render::{render_png, render_svg, to_png_bytes, to_svg_string};
pub use report::{Embed, Report, Table};
