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
//! Modules: [`figure`] (the model and its data rules), [`render`] (layout, PNG and SVG in
//! memory: the crate writes no file), [`figures`] (ready-made figures of the paper), [`spectrum`] (Fourier magnitude of a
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
//! # Why this renderer
//!
//! The alternative to drawing PNGs here is to write only the SVG and rasterise it with resvg
//! (0.45, tiny-skia, text shaped from the embedded DejaVu Sans through a font database holding
//! only that face). Both were measured on the eight ready-made figures of the case-study data
//! (`benches/renderers.rs`; the table of times is in the workspace README, "Measured figures"):
//!
//! - Image quality: a tie. Looked at side by side at 3–4× zoom (legends with τ_{max}, tick
//!   labels with 10⁻², rotated y labels, 1-pixel grid lines, dashed limits, dense curves), the
//!   two cannot be told apart; the PSNR between them is 35–41 dB, the differences being
//!   sub-pixel placement of glyphs (most in the rotated labels) and anti-aliasing rounding.
//! - Speed: the own rasteriser is 1.2–5.6× faster on every figure, in both runs (resvg pays
//!   for parsing the SVG, shaping every text run and rasterising in RGBA).
//! - Dependencies and build: resvg brings 34 crates the workspace does not otherwise have
//!   (usvg, tiny-skia, rustybuzz, fontdb, roxmltree, kurbo, svgtypes, six Unicode tables, …),
//!   55 s of compiler CPU time (2 min 37 s wall at that load) on top of today's build.
//! - Code: switching would delete about 360 lines (the raster canvas, glyph rasterisation in
//!   `font.rs`, dash splitting in `geometry.rs`; 175 more of their tests) of 4.9 k and add
//!   about 40 of glue; the layout, the SVG writer and the font metrics stay either way.
//!
//! So the crate keeps its own rasteriser: the same images, faster, 34 fewer crates, for about
//! 320 lines of code.
//!
//! To redo the comparison: `cargo bench -p flextraj-plot --features resvg-comparison --bench
//! renderers` (the feature exists only for that bench; with `RENDERERS_OUT=DIR` it also writes
//! both PNGs of every figure into `DIR`).
//!
//! # Tests
//!
//! `cargo test -p flextraj-plot` renders every ready-made figure on data shaped like the case
//! study and checks the images (PNG header and size, SVG as XML, the report's lack of external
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
pub use render::{to_png_bytes, to_svg_string};
pub use report::{Embed, Report, Table};
