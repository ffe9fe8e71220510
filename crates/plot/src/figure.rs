//! The declarative figure model: a [`Figure`] is a grid of [`Panel`]s, each a set of
//! [`Series`] and reference lines ([`RefLine`]) on linear or base-10 logarithmic axes.
//!
//! Titles, axis labels, legend labels and report cells may hold sub- and superscripts written
//! `q_{d}` and `10^{-3}`; a plain underscore (`left_w1`) is no markup.
//!
//! The model holds plain data and knows nothing of rendering; [`crate::render`] turns it into
//! PNG or SVG.
//!
//! # Data rules (what is drawn, what is refused)
//!
//! - A series' `x` and `y` must have the same length, otherwise [`Error::LengthMismatch`].
//! - A point with a NaN or infinite coordinate is **dropped** and breaks the line: the series
//!   is drawn as separate pieces on either side of it (a gap shows missing data).
//! - On a [`Scale::Log10`] axis a point whose coordinate is `≤ 0` is dropped the same way (a
//!   tracking error of exactly zero at `t = 0` is a typical case); a reference line value `≤ 0`
//!   on a log axis is not drawn (a `−τ_max` limit on a log axis has no place).
//! - Reference line values must be finite, otherwise [`Error::InvalidReference`].
//! - A panel with no drawable point at all and no explicit ranges is an error
//!   ([`Error::NothingToDraw`]); a single empty series among others is not.
//! - Explicit ranges must be finite with `min < max` (and `min > 0` on a log axis).
//! - Image sides must lie in [`MIN_SIDE`]`..=`[`MAX_SIDE`] pixels.
//!
//! Axis ranges not given explicitly enclose all drawable points and every drawable reference
//! line, so that limits are always visible (the x range also takes the points whose y is
//! dropped from a log axis, so that a time axis keeps its start). The y range gets a 5 % margin (a log axis: 5 % of
//! its decades); the x range is tight unless the panel shows markers.

use crate::color::Color;
use crate::error::Error;

/// Smallest accepted image side, in pixels.
pub const MIN_SIDE: u32 = 64;
/// Largest accepted image side, in pixels.
pub const MAX_SIDE: u32 = 8192;

/// A figure: a title over a grid of panels, `columns` wide, filled row by row.
///
/// `width` and `height` are the size of the PNG in pixels and of the SVG in user units (CSS
/// pixels).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title drawn centred at the top; may be empty.
    pub title: String,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Number of grid columns (≥ 1); the number of rows follows from the number of panels.
    pub columns: usize,
    /// The panels, in reading order.
    pub panels: Vec<Panel>,
    /// One legend per panel, or one legend for the whole figure.
    pub legend: FigureLegend,
}

/// Where a figure's legends go.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FigureLegend {
    /// Each panel draws its own legend, placed by [`Panel::legend`].
    #[default]
    PerPanel,
    /// One legend of all distinct entries for the whole figure: in the first empty grid cell
    /// if the grid has one, otherwise in a strip under the title. Panels then draw none.
    Shared,
}

/// An axis scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    /// Linear axis.
    #[default]
    Linear,
    /// Base-10 logarithmic axis; only positive values are drawn.
    Log10,
}

/// Where a panel's legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LegendPosition {
    /// The inside corner that hides the fewest data points.
    #[default]
    Auto,
    /// Inside, upper left corner.
    UpperLeft,
    /// Inside, upper right corner.
    UpperRight,
    /// Inside, lower left corner.
    LowerLeft,
    /// Inside, lower right corner.
    LowerRight,
    /// No legend.
    Hidden,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// A solid line through the points.
    #[default]
    Line,
    /// A dashed line through the points.
    Dashed,
    /// A filled circle at each point, no line (measured data).
    Markers,
}

/// One data series: points `(x[k], y[k])` drawn in one style and colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text; an empty label gives no legend entry.
    pub label: String,
    /// Abscissae, in the unit of the panel's x label.
    pub x: Vec<f64>,
    /// Ordinates, in the unit of the panel's y label.
    pub y: Vec<f64>,
    /// Line, dashed line or markers.
    pub style: Style,
    /// Colour; `None` takes the next palette colour (see [`crate::color::PALETTE`]).
    pub color: Option<Color>,
}

impl Series {
    /// A series drawn in `style`, with a palette colour.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, style: Style) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            style,
            color: None,
        }
    }

    /// A solid line.
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self::new(label, x, y, Style::Line)
    }

    /// A dashed line.
    pub fn dashed(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self::new(label, x, y, Style::Dashed)
    }

    /// Markers only.
    pub fn markers(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self::new(label, x, y, Style::Markers)
    }

    /// Sets the colour.
    pub fn color(mut self, color: Color) -> Self {
        self.color = Some(color);
        self
    }
}

/// Reference lines across a panel (limits, natural frequencies, the end of a motion): one
/// dashed line at each of `values`, all under one legend entry.
///
/// In [`Panel::hlines`] the values are ordinates (e.g. `±τ_max`); in [`Panel::vlines`] they are
/// abscissae.
#[derive(Debug, Clone, PartialEq)]
pub struct RefLine {
    /// Legend text; an empty label gives no legend entry.
    pub label: String,
    /// Where the lines are drawn, in the unit of the axis they cross.
    pub values: Vec<f64>,
    /// Line colour.
    pub color: Color,
}

impl RefLine {
    /// Reference lines at `values`, in `color`.
    pub fn new(label: impl Into<String>, values: Vec<f64>, color: Color) -> Self {
        Self {
            label: label.into(),
            values,
            color,
        }
    }
}

/// One set of axes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Title above the axes; may be empty.
    pub title: String,
    /// x axis label, with its unit, e.g. `"t [s]"`.
    pub x_label: String,
    /// y axis label, with its unit, e.g. `"τ_m [N·m]"`.
    pub y_label: String,
    /// x axis scale.
    pub x_scale: Scale,
    /// y axis scale.
    pub y_scale: Scale,
    /// Explicit x range `(min, max)`; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// Explicit y range `(min, max)`; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
    /// The data, drawn in order (later series on top).
    pub series: Vec<Series>,
    /// Horizontal reference lines (values are ordinates).
    pub hlines: Vec<RefLine>,
    /// Vertical reference lines (values are abscissae).
    pub vlines: Vec<RefLine>,
    /// Legend placement.
    pub legend: LegendPosition,
}

impl Panel {
    /// An empty panel with a title and linear axes.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            ..Self::default()
        }
    }

    /// Sets both axis labels (give the units).
    pub fn labels(mut self, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        self.x_label = x_label.into();
        self.y_label = y_label.into();
        self
    }

    /// Sets the axis scales.
    pub fn scales(mut self, x_scale: Scale, y_scale: Scale) -> Self {
        self.x_scale = x_scale;
        self.y_scale = y_scale;
        self
    }

    /// Fixes the x range.
    pub fn x_range(mut self, min: f64, max: f64) -> Self {
        self.x_range = Some((min, max));
        self
    }

    /// Fixes the y range.
    pub fn y_range(mut self, min: f64, max: f64) -> Self {
        self.y_range = Some((min, max));
        self
    }

    /// Adds a series.
    pub fn series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Adds horizontal reference lines.
    pub fn hline(mut self, line: RefLine) -> Self {
        self.hlines.push(line);
        self
    }

    /// Adds vertical reference lines.
    pub fn vline(mut self, line: RefLine) -> Self {
        self.vlines.push(line);
        self
    }

    /// Sets the legend placement.
    pub fn legend(mut self, legend: LegendPosition) -> Self {
        self.legend = legend;
        self
    }

    /// Checks the panel against the data rules of the module docs.
    pub fn validate(&self) -> Result<(), Error> {
        for s in &self.series {
            if s.x.len() != s.y.len() {
                return Err(Error::LengthMismatch {
                    panel: self.title.clone(),
                    series: s.label.clone(),
                    x_len: s.x.len(),
                    y_len: s.y.len(),
                });
            }
        }
        for line in self.hlines.iter().chain(&self.vlines) {
            if let Some(&value) = line.values.iter().find(|v| !v.is_finite()) {
                return Err(Error::InvalidReference {
                    panel: self.title.clone(),
                    line: line.label.clone(),
                    value,
                });
            }
        }
        self.check_range("x", self.x_range, self.x_scale)?;
        self.check_range("y", self.y_range, self.y_scale)?;
        let has_point = self.series.iter().any(|s| {
            s.x.iter()
                .zip(&s.y)
                .any(|(&x, &y)| drawable(x, self.x_scale) && drawable(y, self.y_scale))
        });
        if !has_point && (self.x_range.is_none() || self.y_range.is_none()) {
            return Err(Error::NothingToDraw {
                panel: self.title.clone(),
            });
        }
        Ok(())
    }

    fn check_range(
        &self,
        axis: &'static str,
        range: Option<(f64, f64)>,
        scale: Scale,
    ) -> Result<(), Error> {
        let Some((min, max)) = range else {
            return Ok(());
        };
        let log = scale == Scale::Log10;
        let ok = min.is_finite() && max.is_finite() && min < max && (!log || min > 0.0);
        if ok {
            Ok(())
        } else {
            Err(Error::InvalidRange {
                panel: self.title.clone(),
                axis,
                min,
                max,
                log_note: if log { " and min > 0 (log axis)" } else { "" },
            })
        }
    }
}

/// True if `v` can be placed on an axis of `scale` (finite, and positive on a log axis).
pub(crate) fn drawable(v: f64, scale: Scale) -> bool {
    v.is_finite() && (scale == Scale::Linear || v > 0.0)
}

impl Figure {
    /// An empty one-column figure of `width × height` pixels.
    pub fn new(title: impl Into<String>, width: u32, height: u32) -> Self {
        Self {
            title: title.into(),
            width,
            height,
            columns: 1,
            panels: Vec::new(),
            legend: FigureLegend::PerPanel,
        }
    }

    /// Sets the number of grid columns.
    pub fn columns(mut self, columns: usize) -> Self {
        self.columns = columns;
        self
    }

    /// Adds a panel.
    pub fn panel(mut self, panel: Panel) -> Self {
        self.panels.push(panel);
        self
    }

    /// Sets the legend mode.
    pub fn legend(mut self, legend: FigureLegend) -> Self {
        self.legend = legend;
        self
    }

    /// Number of grid rows: `⌈panels / columns⌉`.
    pub fn rows(&self) -> usize {
        self.panels.len().div_ceil(self.columns.max(1))
    }

    /// Checks the figure and every panel against the data rules of the module docs.
    pub fn validate(&self) -> Result<(), Error> {
        let side_ok = |s: u32| (MIN_SIDE..=MAX_SIDE).contains(&s);
        if !side_ok(self.width) || !side_ok(self.height) {
            return Err(Error::InvalidSize {
                figure: self.title.clone(),
                width: self.width,
                height: self.height,
                min: MIN_SIDE,
                max: MAX_SIDE,
            });
        }
        if self.columns == 0 {
            return Err(Error::InvalidLayout {
                figure: self.title.clone(),
                what: "0 columns, expected at least 1".into(),
            });
        }
        if self.panels.is_empty() {
            return Err(Error::InvalidLayout {
                figure: self.title.clone(),
                what: "no panel, expected at least 1".into(),
            });
        }
        self.panels.iter().try_for_each(Panel::validate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn panel_with(x: Vec<f64>, y: Vec<f64>) -> Panel {
        Panel::new("p").series(Series::line("s", x, y))
    }

    #[test]
    fn mismatched_lengths_are_refused_with_names() {
        let err = panel_with(vec![0.0, 1.0], vec![0.0])
            .validate()
            .unwrap_err();
        let msg = err.to_string();
        assert!(matches!(
            err,
            Error::LengthMismatch {
                x_len: 2,
                y_len: 1,
                ..
            }
        ));
        assert!(msg.contains("'p'") && msg.contains("'s'"), "{msg}");
    }

    #[test]
    fn nan_points_are_dropped_but_an_all_nan_panel_is_refused() {
        assert!(panel_with(vec![0.0, 1.0], vec![f64::NAN, 2.0])
            .validate()
            .is_ok());
        let err = panel_with(vec![0.0, 1.0], vec![f64::NAN, f64::INFINITY]).validate();
        assert!(matches!(err, Err(Error::NothingToDraw { .. })));
    }

    #[test]
    fn log_axis_needs_a_positive_point() {
        let p = panel_with(vec![1.0, 2.0], vec![0.0, -1.0]).scales(Scale::Linear, Scale::Log10);
        assert!(matches!(p.validate(), Err(Error::NothingToDraw { .. })));
        let p = panel_with(vec![1.0, 2.0], vec![0.0, 1e-9]).scales(Scale::Linear, Scale::Log10);
        assert!(p.validate().is_ok());
    }

    #[test]
    fn bad_ranges_and_references_are_refused() {
        let p = panel_with(vec![1.0], vec![1.0]).y_range(2.0, 1.0);
        assert!(matches!(
            p.validate(),
            Err(Error::InvalidRange { axis: "y", .. })
        ));
        let p = panel_with(vec![1.0], vec![1.0])
            .scales(Scale::Log10, Scale::Linear)
            .x_range(0.0, 1.0);
        let msg = p.validate().unwrap_err().to_string();
        assert!(msg.contains("log axis"), "{msg}");
        let p = panel_with(vec![1.0], vec![1.0]).hline(RefLine::new(
            "limit",
            vec![f64::NAN],
            Color::rgb(0, 0, 0),
        ));
        assert!(matches!(p.validate(), Err(Error::InvalidReference { .. })));
    }

    #[test]
    fn figure_size_and_layout_are_checked() {
        let ok = Figure::new("f", 800, 600).panel(panel_with(vec![0.0], vec![0.0]));
        assert!(ok.validate().is_ok());
        let tiny = Figure {
            width: 10,
            ..ok.clone()
        };
        assert!(matches!(tiny.validate(), Err(Error::InvalidSize { .. })));
        let no_columns = ok.clone().columns(0);
        assert!(matches!(
            no_columns.validate(),
            Err(Error::InvalidLayout { .. })
        ));
        let empty = Figure::new("f", 800, 600);
        assert!(matches!(empty.validate(), Err(Error::InvalidLayout { .. })));
    }

    #[test]
    fn rows_follow_panels_and_columns() {
        let mut f = Figure::new("f", 800, 600).columns(2);
        for _ in 0..7 {
            f = f.panel(panel_with(vec![0.0], vec![0.0]));
        }
        assert_eq!(f.rows(), 4);
    }
}
