//! Drawing surfaces: the few primitives a figure needs, in image coordinates (pixels, origin at
//! the top left, y downwards), implemented for an anti-aliased RGB raster ([`raster::Raster`],
//! encoded as PNG) and for SVG text ([`svg::Svg`]).

pub(crate) mod raster;
pub(crate) mod svg;

use crate::color::Color;
use crate::geometry::{Pt, Rect};

/// How a line is stroked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Stroke {
    /// Line width, pixels.
    pub width: f64,
    pub color: Color,
    /// `(on, off)` dash lengths in pixels, or `None` for a solid line.
    pub dash: Option<(f64, f64)>,
}

/// Horizontal anchoring of a text run at its reference point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum HAlign {
    Left,
    Center,
    Right,
}

/// Vertical anchoring of a text run: which line of the text sits at the reference point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum VAlign {
    /// The top of the capitals.
    Top,
    /// Half the cap height above the baseline.
    Middle,
    /// The baseline.
    Baseline,
}

/// A text run to draw.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Label<'a> {
    pub text: &'a str,
    /// Reference point, pixels.
    pub at: Pt,
    /// Em size, pixels.
    pub em: f64,
    pub color: Color,
    pub h: HAlign,
    pub v: VAlign,
    /// Rotated a quarter turn anticlockwise (reading upwards), as for a y axis label.
    pub vertical: bool,
}

impl Label<'_> {
    /// Distance from the reference point to the baseline, pixels, across the reading direction.
    pub fn baseline_offset(&self) -> f64 {
        let cap = crate::font::CAP_HEIGHT * self.em;
        match self.v {
            VAlign::Top => cap,
            VAlign::Middle => 0.5 * cap,
            VAlign::Baseline => 0.0,
        }
    }
}

/// A drawing surface.
pub(crate) trait Canvas {
    /// Fills `r` with `color` at `opacity` (0..=1).
    fn fill_rect(&mut self, r: Rect, color: Color, opacity: f64);
    /// Strokes each polyline of `pieces`.
    fn polylines(&mut self, pieces: &[Vec<Pt>], stroke: &Stroke);
    /// Filled discs of `radius` pixels at `centres`.
    fn markers(&mut self, centres: &[Pt], radius: f64, color: Color);
    /// Draws a text run.
    fn text(&mut self, label: &Label<'_>);
}
