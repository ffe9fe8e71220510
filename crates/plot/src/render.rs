//! Rendering a [`Figure`] to PNG or SVG, in memory.
//!
//! # Layout
//!
//! The title sits centred at the top; the panels fill a grid of equal cells below it, row by
//! row. Within a grid column the plot areas share their left edge, within a grid row their top
//! and bottom edges, so that stacked panels line up. Each panel shows a light grid at the major
//! ticks (and at the minor ticks of log axes), a darker line at zero on a linear y axis,
//! reference lines dashed in their colour, the series on top, then a frame with outward ticks,
//! tick labels, axis labels and the panel title. Text is DejaVu Sans, embedded in the crate.
//!
//! Dense series (more than four points per pixel column, as a 400 Hz simulation over tens of
//! seconds) are reduced by min/max decimation before drawing, which leaves the drawn envelope
//! unchanged and keeps SVG files small. Everything is clipped to the plot area.
//!
//! The crate writes no file: [`to_png_bytes`] and [`to_svg_string`] return the image, and the
//! caller writes it (in flextraj, through `flextraj::io`).

use crate::axis::{ticks, Axis, Ticks};
use crate::canvas::raster::{encode_png, Raster};
use crate::canvas::svg::Svg;
use crate::canvas::{Canvas, HAlign, Label, Stroke, VAlign};
use crate::color::{palette, Color};
use crate::error::Error;
use crate::figure::{drawable, Figure, FigureLegend, LegendPosition, Panel, Scale, Series, Style};
use crate::font::{self, CAP_HEIGHT};
use crate::geometry::{clip_polyline, clip_segment, decimate, x_monotone, Pt, Rect};

/// Visual constants, pixels.
mod theme {
    use crate::color::Color;

    pub const PAD: f64 = 10.0;
    pub const TITLE_EM: f64 = 19.0;
    pub const PANEL_TITLE_EM: f64 = 14.0;
    pub const LABEL_EM: f64 = 13.0;
    pub const TICK_EM: f64 = 12.0;
    pub const LEGEND_EM: f64 = 12.0;
    pub const TICK_LENGTH: f64 = 4.0;
    pub const LINE_WIDTH: f64 = 1.6;
    pub const REF_WIDTH: f64 = 1.3;
    pub const DASH: (f64, f64) = (7.0, 4.0);
    pub const REF_DASH: (f64, f64) = (5.0, 3.5);
    pub const MARKER_RADIUS: f64 = 3.2;
    pub const BACKGROUND: Color = Color::rgb(255, 255, 255);
    pub const TEXT: Color = Color::rgb(0x22, 0x22, 0x22);
    pub const TICK_TEXT: Color = Color::rgb(0x3a, 0x3a, 0x3a);
    pub const FRAME: Color = Color::rgb(0x80, 0x80, 0x80);
    pub const GRID: Color = Color::rgb(0xe3, 0xe3, 0xe3);
    pub const MINOR_GRID: Color = Color::rgb(0xf1, 0xf1, 0xf1);
    pub const ZERO_LINE: Color = Color::rgb(0xb0, 0xb0, 0xb0);
    pub const LEGEND_BORDER: Color = Color::rgb(0xc8, 0xc8, 0xc8);
}

/// Renders `figure` as a PNG image of exactly `width × height` pixels.
pub fn to_png_bytes(figure: &Figure) -> Result<Vec<u8>, Error> {
    figure.validate()?;
    let font = font::font()?;
    let mut raster = Raster::new(figure.width, figure.height, theme::BACKGROUND, font);
    draw_figure(figure, &mut raster)?;
    encode_png(figure.width, figure.height, &raster.into_rgb()).map_err(|message| Error::Render {
        figure: figure.title.clone(),
        message,
    })
}

/// Renders `figure` as an SVG document whose `width` and `height` are the figure's.
pub fn to_svg_string(figure: &Figure) -> Result<String, Error> {
    figure.validate()?;
    let mut svg = Svg::new(
        figure.width,
        figure.height,
        &figure.title,
        theme::BACKGROUND,
    );
    draw_figure(figure, &mut svg)?;
    Ok(svg.finish())
}

/// A legend entry: a sample of how something is drawn, and its text.
#[derive(Debug, Clone, PartialEq)]
struct Entry {
    label: String,
    sample: Sample,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Sample {
    Line(Stroke),
    Marker(Color),
}

/// A series resolved for drawing: colour, sample and the pieces in image coordinates.
struct Drawn {
    sample: Sample,
    /// Polylines (lines) or single points (markers), clipped to the plot area.
    pieces: Vec<Vec<Pt>>,
}

/// A panel's axes and ticks, and the margins they need.
struct PanelAxes {
    x: Axis,
    y: Axis,
    x_ticks: Ticks,
    y_ticks: Ticks,
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
}

fn stroke_of(series: &Series, color: Color) -> Sample {
    match series.style {
        Style::Line => Sample::Line(Stroke {
            width: theme::LINE_WIDTH,
            color,
            dash: None,
        }),
        Style::Dashed => Sample::Line(Stroke {
            width: theme::LINE_WIDTH,
            color,
            dash: Some(theme::DASH),
        }),
        Style::Markers => Sample::Marker(color),
    }
}

fn ref_stroke(color: Color) -> Stroke {
    Stroke {
        width: theme::REF_WIDTH,
        color,
        dash: Some(theme::REF_DASH),
    }
}

/// Colours of the series of a panel: explicit ones, palette colours for the others.
fn series_colors(panel: &Panel) -> Vec<Color> {
    let mut next = 0;
    panel
        .series
        .iter()
        .map(|s| {
            s.color.unwrap_or_else(|| {
                next += 1;
                palette(next - 1)
            })
        })
        .collect()
}

/// The legend entries of a panel, in drawing order: series first, then reference lines that
/// have at least one value on the axes.
fn panel_entries(panel: &Panel) -> Vec<Entry> {
    let colors = series_colors(panel);
    let mut entries: Vec<Entry> = panel
        .series
        .iter()
        .zip(colors)
        .filter(|(s, _)| !s.label.is_empty())
        .map(|(s, c)| Entry {
            label: s.label.clone(),
            sample: stroke_of(s, c),
        })
        .collect();
    let refs = panel
        .hlines
        .iter()
        .map(|l| (l, panel.y_scale))
        .chain(panel.vlines.iter().map(|l| (l, panel.x_scale)));
    for (line, scale) in refs {
        if !line.label.is_empty() && line.values.iter().any(|&v| drawable(v, scale)) {
            entries.push(Entry {
                label: line.label.clone(),
                sample: Sample::Line(ref_stroke(line.color)),
            });
        }
    }
    entries
}

/// Extent of the drawable data and reference lines along one axis, or `None`.
fn extent(panel: &Panel, along_x: bool) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    // The x extent spans every point with a finite ordinate, so that a time axis keeps its
    // start even where a log y axis drops the values (an error of zero at t = 0).
    for s in &panel.series {
        for (&x, &y) in s.x.iter().zip(&s.y) {
            let counted = if along_x {
                drawable(x, panel.x_scale) && y.is_finite()
            } else {
                drawable(x, panel.x_scale) && drawable(y, panel.y_scale)
            };
            if counted {
                let v = if along_x { x } else { y };
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    let (lines, scale) = if along_x {
        (&panel.vlines, panel.x_scale)
    } else {
        (&panel.hlines, panel.y_scale)
    };
    for &v in lines.iter().flat_map(|l| &l.values) {
        if drawable(v, scale) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    (lo <= hi).then_some((lo, hi))
}

fn panel_axis(panel: &Panel, along_x: bool) -> Axis {
    let (range, scale) = if along_x {
        (panel.x_range, panel.x_scale)
    } else {
        (panel.y_range, panel.y_scale)
    };
    if let Some((min, max)) = range {
        return Axis { scale, min, max };
    }
    let has_markers = panel.series.iter().any(|s| s.style == Style::Markers);
    let margin = if !along_x {
        0.05
    } else if has_markers {
        0.03
    } else {
        0.0
    };
    // `validate` guarantees a drawable point when no range is given.
    let (lo, hi) = extent(panel, along_x).unwrap_or((1.0, 10.0));
    Axis::enclosing(scale, lo, hi, margin)
}

fn widest(font: &ab_glyph::FontRef<'static>, labels: &Ticks, em: f64) -> f64 {
    labels
        .major
        .iter()
        .map(|t| font::label_width(font, &t.label, em))
        .fold(0.0, f64::max)
}

/// Axes, ticks and margins of a panel laid out in a cell of `cell_w × cell_h` pixels.
fn panel_axes(
    font: &ab_glyph::FontRef<'static>,
    panel: &Panel,
    cell_w: f64,
    cell_h: f64,
) -> PanelAxes {
    let x = panel_axis(panel, true);
    let y = panel_axis(panel, false);
    let plot_h = (cell_h - 70.0).max(40.0);
    let y_target = ((plot_h / 42.0).round() as usize).clamp(3, 8);
    let y_ticks = ticks(&y, y_target);
    let y_label_band = if panel.y_label.is_empty() {
        0.0
    } else {
        theme::LABEL_EM + 8.0
    };
    let left =
        6.0 + y_label_band + widest(font, &y_ticks, theme::TICK_EM) + 6.0 + theme::TICK_LENGTH;
    // Fewer x ticks until their labels leave a gap between them.
    let plot_w = (cell_w - left - 16.0).max(40.0);
    let mut x_target = ((plot_w / 100.0).round() as usize).clamp(3, 10);
    let mut x_ticks = ticks(&x, x_target);
    while x_target > 2 {
        let spacing = plot_w / (x_ticks.major.len().max(2) - 1) as f64;
        if widest(font, &x_ticks, theme::TICK_EM) + 12.0 <= spacing {
            break;
        }
        x_target -= 1;
        x_ticks = ticks(&x, x_target);
    }
    let last_half = x_ticks
        .major
        .last()
        .map(|t| 0.5 * font::label_width(font, &t.label, theme::TICK_EM))
        .unwrap_or(0.0);
    let right = (last_half + 4.0).max(14.0);
    let needs_top_text = !panel.title.is_empty() || y_ticks.multiplier.is_some();
    let top = if needs_top_text {
        10.0 + CAP_HEIGHT * theme::PANEL_TITLE_EM + 8.0
    } else {
        10.0
    };
    let x_label_band = if panel.x_label.is_empty() {
        0.0
    } else {
        CAP_HEIGHT * theme::LABEL_EM + 10.0
    };
    let bottom = theme::TICK_LENGTH + 6.0 + CAP_HEIGHT * theme::TICK_EM + x_label_band + 8.0;
    PanelAxes {
        x,
        y,
        x_ticks,
        y_ticks,
        left,
        right,
        top,
        bottom,
    }
}

/// Image position of data point `(x, y)` in `plot`.
fn to_image(axes: &PanelAxes, plot: &Rect, x: f64, y: f64) -> Pt {
    (
        plot.x0 + axes.x.fraction(x) * plot.width(),
        plot.y1 - axes.y.fraction(y) * plot.height(),
    )
}

/// The drawable runs of a series, mapped, decimated and clipped to `plot`.
fn drawn_series(
    panel: &Panel,
    series: &Series,
    sample: Sample,
    axes: &PanelAxes,
    plot: &Rect,
) -> Drawn {
    let mut pieces = Vec::new();
    let mut run: Vec<Pt> = Vec::with_capacity(series.x.len());
    let mut reduced: Vec<Pt> = Vec::new();
    let markers = series.style == Style::Markers;
    let mut flush = |run: &mut Vec<Pt>, pieces: &mut Vec<Vec<Pt>>| {
        if markers {
            pieces.extend(run.iter().filter(|&&p| plot.contains(p)).map(|&p| vec![p]));
        } else if x_monotone(run) {
            decimate(run, &mut reduced);
            clip_polyline(&reduced, plot, pieces);
        } else {
            clip_polyline(run, plot, pieces);
        }
        run.clear();
    };
    for (&x, &y) in series.x.iter().zip(&series.y) {
        let p = to_image(axes, plot, x, y);
        let placed = p.0.is_finite() && p.1.is_finite();
        if drawable(x, panel.x_scale) && drawable(y, panel.y_scale) && placed {
            run.push(p);
        } else if !run.is_empty() {
            flush(&mut run, &mut pieces);
        }
    }
    if !run.is_empty() {
        flush(&mut run, &mut pieces);
    }
    Drawn { sample, pieces }
}

/// Pixel-centre coordinate for a crisp one-pixel line near `v`.
fn crisp(v: f64) -> f64 {
    v.floor() + 0.5
}

fn hline(canvas: &mut impl Canvas, x0: f64, x1: f64, y: f64, color: Color) {
    let y = crisp(y);
    canvas.fill_rect(Rect::new(x0, y - 0.5, x1, y + 0.5), color, 1.0);
}

fn vline(canvas: &mut impl Canvas, x: f64, y0: f64, y1: f64, color: Color) {
    let x = crisp(x);
    canvas.fill_rect(Rect::new(x - 0.5, y0, x + 0.5, y1), color, 1.0);
}

fn text(canvas: &mut impl Canvas, s: &str, at: Pt, em: f64, color: Color, h: HAlign, v: VAlign) {
    canvas.text(&Label {
        text: s,
        at,
        em,
        color,
        h,
        v,
        vertical: false,
    });
}

/// Size of a one-column legend box, pixels.
fn legend_size(font: &ab_glyph::FontRef<'static>, entries: &[Entry], em: f64) -> (f64, f64) {
    let text = entries
        .iter()
        .map(|e| font::label_width(font, &e.label, em))
        .fold(0.0, f64::max);
    let row = legend_row_height(em);
    (
        8.0 + 26.0 + 6.0 + text + 8.0,
        6.0 + row * entries.len() as f64 + 2.0,
    )
}

fn legend_row_height(em: f64) -> f64 {
    em * 1.45
}

/// Draws the sample of an entry, `x` its left end, `y` its centre line.
fn draw_sample(canvas: &mut impl Canvas, sample: &Sample, x: f64, y: f64) {
    match sample {
        Sample::Line(stroke) => {
            let stroke = Stroke {
                dash: stroke.dash.map(|(on, off)| (on.min(8.0), off.min(4.0))),
                ..*stroke
            };
            canvas.polylines(&[vec![(x, y), (x + 26.0, y)]], &stroke);
        }
        Sample::Marker(color) => canvas.markers(&[(x + 13.0, y)], theme::MARKER_RADIUS, *color),
    }
}

fn draw_box(canvas: &mut impl Canvas, r: Rect) {
    canvas.fill_rect(r, theme::BACKGROUND, 0.88);
    hline(canvas, r.x0, r.x1, r.y0, theme::LEGEND_BORDER);
    hline(canvas, r.x0, r.x1, r.y1 - 1.0, theme::LEGEND_BORDER);
    vline(canvas, r.x0, r.y0, r.y1, theme::LEGEND_BORDER);
    vline(canvas, r.x1 - 1.0, r.y0, r.y1, theme::LEGEND_BORDER);
}

/// Draws a one-column legend of text size `em` in the box `r`.
fn draw_legend(canvas: &mut impl Canvas, entries: &[Entry], r: Rect, em: f64) {
    draw_box(canvas, r);
    let row = legend_row_height(em);
    for (i, e) in entries.iter().enumerate() {
        let cy = r.y0 + 4.0 + row * (i as f64 + 0.5);
        draw_sample(canvas, &e.sample, r.x0 + 8.0, cy);
        text(
            canvas,
            &e.label,
            (r.x0 + 8.0 + 26.0 + 6.0, cy),
            em,
            theme::TEXT,
            HAlign::Left,
            VAlign::Middle,
        );
    }
}

/// Length of ink of `drawn` (and of the reference lines `refs`) inside `r`: how much a legend
/// placed there would hide.
fn ink_inside(drawn: &[Drawn], refs: &[Vec<Pt>], r: &Rect) -> f64 {
    let mut ink = 0.0;
    for piece in drawn.iter().flat_map(|d| &d.pieces).chain(refs) {
        if piece.len() == 1 {
            if r.contains(piece[0]) {
                ink += 2.0 * theme::MARKER_RADIUS;
            }
            continue;
        }
        for w in piece.windows(2) {
            if let Some((a, b)) = clip_segment(w[0], w[1], r) {
                ink += ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
            }
        }
    }
    ink
}

/// Where a panel legend of `size` goes in `plot`.
fn legend_rect(
    position: LegendPosition,
    size: (f64, f64),
    plot: &Rect,
    drawn: &[Drawn],
    refs: &[Vec<Pt>],
) -> Rect {
    let inset = 6.0;
    let at = |right: bool, bottom: bool| {
        let x0 = if right {
            plot.x1 - inset - size.0
        } else {
            plot.x0 + inset
        };
        let y0 = if bottom {
            plot.y1 - inset - size.1
        } else {
            plot.y0 + inset
        };
        Rect::new(x0, y0, x0 + size.0, y0 + size.1)
    };
    match position {
        LegendPosition::UpperLeft => at(false, false),
        LegendPosition::UpperRight => at(true, false),
        LegendPosition::LowerLeft => at(false, true),
        LegendPosition::LowerRight | LegendPosition::Hidden => at(true, true),
        LegendPosition::Auto => {
            let candidates = [
                at(true, false),
                at(false, false),
                at(true, true),
                at(false, true),
            ];
            let mut best = candidates[0];
            let mut best_ink = f64::INFINITY;
            for c in candidates {
                let ink = ink_inside(drawn, refs, &c.inflate(2.0));
                if ink < best_ink - 1e-9 {
                    best = c;
                    best_ink = ink;
                }
            }
            best
        }
    }
}

/// Draws one panel with its plot area `plot`.
fn draw_panel(
    canvas: &mut impl Canvas,
    font: &ab_glyph::FontRef<'static>,
    panel: &Panel,
    axes: &PanelAxes,
    plot: Rect,
    left_margin: f64,
    own_legend: bool,
) {
    // Grid: minor, then major, then zero.
    for &v in &axes.x_ticks.minor {
        let (x, _) = to_image(axes, &plot, v, axes.y.min.max(f64::MIN_POSITIVE));
        if x > plot.x0 + 1.0 && x < plot.x1 - 1.0 {
            vline(canvas, x, plot.y0, plot.y1, theme::MINOR_GRID);
        }
    }
    for &v in &axes.y_ticks.minor {
        let y = plot.y1 - axes.y.fraction(v) * plot.height();
        if y > plot.y0 + 1.0 && y < plot.y1 - 1.0 {
            hline(canvas, plot.x0, plot.x1, y, theme::MINOR_GRID);
        }
    }
    let x_major: Vec<f64> = axes
        .x_ticks
        .major
        .iter()
        .map(|t| plot.x0 + axes.x.fraction(t.value) * plot.width())
        .collect();
    let y_major: Vec<f64> = axes
        .y_ticks
        .major
        .iter()
        .map(|t| plot.y1 - axes.y.fraction(t.value) * plot.height())
        .collect();
    for &x in &x_major {
        vline(canvas, x, plot.y0, plot.y1, theme::GRID);
    }
    for &y in &y_major {
        hline(canvas, plot.x0, plot.x1, y, theme::GRID);
    }
    if panel.y_scale == Scale::Linear && axes.y.min < 0.0 && axes.y.max > 0.0 {
        let y = plot.y1 - axes.y.fraction(0.0) * plot.height();
        hline(canvas, plot.x0, plot.x1, y, theme::ZERO_LINE);
    }

    // Reference lines.
    let mut refs: Vec<Vec<Pt>> = Vec::new();
    for line in &panel.hlines {
        let pieces: Vec<Vec<Pt>> = line
            .values
            .iter()
            .filter(|&&v| drawable(v, panel.y_scale))
            .map(|&v| plot.y1 - axes.y.fraction(v) * plot.height())
            .filter(|&y| y >= plot.y0 - 0.5 && y <= plot.y1 + 0.5)
            .map(|y| vec![(plot.x0, y), (plot.x1, y)])
            .collect();
        canvas.polylines(&pieces, &ref_stroke(line.color));
        refs.extend(pieces);
    }
    for line in &panel.vlines {
        let pieces: Vec<Vec<Pt>> = line
            .values
            .iter()
            .filter(|&&v| drawable(v, panel.x_scale))
            .map(|&v| plot.x0 + axes.x.fraction(v) * plot.width())
            .filter(|&x| x >= plot.x0 - 0.5 && x <= plot.x1 + 0.5)
            .map(|x| vec![(x, plot.y0), (x, plot.y1)])
            .collect();
        canvas.polylines(&pieces, &ref_stroke(line.color));
        refs.extend(pieces);
    }

    // Series.
    let colors = series_colors(panel);
    let drawn: Vec<Drawn> = panel
        .series
        .iter()
        .zip(&colors)
        .map(|(s, &c)| drawn_series(panel, s, stroke_of(s, c), axes, &plot))
        .collect();
    for d in &drawn {
        match &d.sample {
            Sample::Line(stroke) => canvas.polylines(&d.pieces, stroke),
            Sample::Marker(color) => {
                let centres: Vec<Pt> = d.pieces.iter().map(|p| p[0]).collect();
                canvas.markers(&centres, theme::MARKER_RADIUS, *color);
            }
        }
    }

    // Frame and ticks.
    hline(canvas, plot.x0, plot.x1, plot.y0, theme::FRAME);
    hline(canvas, plot.x0, plot.x1 + 1.0, plot.y1, theme::FRAME);
    vline(canvas, plot.x0, plot.y0, plot.y1, theme::FRAME);
    vline(canvas, plot.x1, plot.y0, plot.y1, theme::FRAME);
    let tick_label_top = plot.y1 + theme::TICK_LENGTH + 6.0;
    for (tick, &x) in axes.x_ticks.major.iter().zip(&x_major) {
        vline(
            canvas,
            x,
            plot.y1,
            plot.y1 + theme::TICK_LENGTH,
            theme::FRAME,
        );
        text(
            canvas,
            &tick.label,
            (x, tick_label_top),
            theme::TICK_EM,
            theme::TICK_TEXT,
            HAlign::Center,
            VAlign::Top,
        );
    }
    for (tick, &y) in axes.y_ticks.major.iter().zip(&y_major) {
        hline(
            canvas,
            plot.x0 - theme::TICK_LENGTH,
            plot.x0,
            y,
            theme::FRAME,
        );
        text(
            canvas,
            &tick.label,
            (plot.x0 - theme::TICK_LENGTH - 5.0, y),
            theme::TICK_EM,
            theme::TICK_TEXT,
            HAlign::Right,
            VAlign::Middle,
        );
    }

    // Axis labels, multipliers, title.
    let x_label_top = tick_label_top + CAP_HEIGHT * theme::TICK_EM + 10.0;
    if !panel.x_label.is_empty() {
        text(
            canvas,
            &panel.x_label,
            (0.5 * (plot.x0 + plot.x1), x_label_top),
            theme::LABEL_EM,
            theme::TEXT,
            HAlign::Center,
            VAlign::Top,
        );
    }
    if let Some(m) = &axes.x_ticks.multiplier {
        text(
            canvas,
            m,
            (plot.x1, x_label_top),
            theme::TICK_EM,
            theme::TICK_TEXT,
            HAlign::Right,
            VAlign::Top,
        );
    }
    if !panel.y_label.is_empty() {
        // At the same place for every panel of a grid column.
        canvas.text(&Label {
            text: &panel.y_label,
            at: (plot.x0 - left_margin + 6.0, 0.5 * (plot.y0 + plot.y1)),
            em: theme::LABEL_EM,
            color: theme::TEXT,
            h: HAlign::Center,
            v: VAlign::Top,
            vertical: true,
        });
    }
    if let Some(m) = &axes.y_ticks.multiplier {
        text(
            canvas,
            m,
            (plot.x0, plot.y0 - 6.0),
            theme::TICK_EM,
            theme::TICK_TEXT,
            HAlign::Left,
            VAlign::Baseline,
        );
    }
    if !panel.title.is_empty() {
        text(
            canvas,
            &panel.title,
            (0.5 * (plot.x0 + plot.x1), plot.y0 - 8.0),
            theme::PANEL_TITLE_EM,
            theme::TEXT,
            HAlign::Center,
            VAlign::Baseline,
        );
    }

    // Legend.
    let entries = panel_entries(panel);
    if own_legend && panel.legend != LegendPosition::Hidden && !entries.is_empty() {
        let size = legend_size(font, &entries, theme::LEGEND_EM);
        let r = legend_rect(panel.legend, size, &plot, &drawn, &refs);
        draw_legend(canvas, &entries, r, theme::LEGEND_EM);
    }
}

/// The distinct legend entries of all panels, in order of first appearance.
fn shared_entries(figure: &Figure) -> Vec<Entry> {
    let mut entries: Vec<Entry> = Vec::new();
    for e in figure.panels.iter().flat_map(panel_entries) {
        if !entries.contains(&e) {
            entries.push(e);
        }
    }
    entries
}

/// Lays a shared legend out in rows no wider than `max_width`: the entries of each row.
fn legend_rows(
    font: &ab_glyph::FontRef<'static>,
    entries: &[Entry],
    max_width: f64,
) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = vec![Vec::new()];
    let mut width = 0.0;
    for (i, e) in entries.iter().enumerate() {
        let w = entry_width(font, e);
        let row = rows.last_mut().expect("rows is never empty");
        if !row.is_empty() && width + w > max_width {
            rows.push(vec![i]);
            width = w;
        } else {
            row.push(i);
            width += w;
        }
    }
    rows
}

fn entry_width(font: &ab_glyph::FontRef<'static>, e: &Entry) -> f64 {
    26.0 + 6.0 + font::label_width(font, &e.label, theme::LEGEND_EM) + 22.0
}

/// Draws a shared legend as centred rows of entries in `area`.
fn draw_shared_legend(
    canvas: &mut impl Canvas,
    font: &ab_glyph::FontRef<'static>,
    entries: &[Entry],
    rows: &[Vec<usize>],
    area: Rect,
) {
    let row_h = legend_row_height(theme::LEGEND_EM);
    let total_h = row_h * rows.len() as f64;
    let mut y = 0.5 * (area.y0 + area.y1) - 0.5 * total_h + 0.5 * row_h;
    for row in rows {
        let width: f64 = row
            .iter()
            .map(|&i| entry_width(font, &entries[i]))
            .sum::<f64>()
            - 22.0;
        let mut x = 0.5 * (area.x0 + area.x1) - 0.5 * width;
        for &i in row {
            let e = &entries[i];
            draw_sample(canvas, &e.sample, x, y);
            text(
                canvas,
                &e.label,
                (x + 32.0, y),
                theme::LEGEND_EM,
                theme::TEXT,
                HAlign::Left,
                VAlign::Middle,
            );
            x += entry_width(font, e);
        }
        y += row_h;
    }
}

/// Lays out and draws the whole figure.
fn draw_figure(figure: &Figure, canvas: &mut impl Canvas) -> Result<(), Error> {
    let font = font::font()?;
    let (w, h) = (f64::from(figure.width), f64::from(figure.height));
    let mut top = theme::PAD;
    if !figure.title.is_empty() {
        let baseline = top + 6.0 + CAP_HEIGHT * theme::TITLE_EM;
        text(
            canvas,
            &figure.title,
            (0.5 * w, baseline),
            theme::TITLE_EM,
            theme::TEXT,
            HAlign::Center,
            VAlign::Baseline,
        );
        top = baseline + 8.0;
    }

    let columns = figure.columns.min(figure.panels.len()).max(1);
    let rows = figure.panels.len().div_ceil(columns);
    let shared = figure.legend == FigureLegend::Shared;
    let entries = if shared {
        shared_entries(figure)
    } else {
        Vec::new()
    };
    let free_cell = rows * columns > figure.panels.len();
    if shared && !entries.is_empty() && !free_cell {
        let legend_rows = legend_rows(font, &entries, w - 2.0 * theme::PAD);
        let strip = legend_row_height(theme::LEGEND_EM) * legend_rows.len() as f64 + 6.0;
        let area = Rect::new(theme::PAD, top, w - theme::PAD, top + strip);
        draw_shared_legend(canvas, font, &entries, &legend_rows, area);
        top += strip;
    }

    let grid = Rect::new(theme::PAD, top, w - theme::PAD, h - theme::PAD);
    let cell_w = grid.width() / columns as f64;
    let cell_h = grid.height() / rows as f64;
    let axes: Vec<PanelAxes> = figure
        .panels
        .iter()
        .map(|p| panel_axes(font, p, cell_w, cell_h))
        .collect();
    // Align plot areas: shared left/right edges per column, top/bottom per row.
    let per = |f: &dyn Fn(&PanelAxes) -> f64, same: &dyn Fn(usize) -> usize, key: usize| {
        axes.iter()
            .enumerate()
            .filter(|(i, _)| same(*i) == key)
            .map(|(_, a)| f(a))
            .fold(0.0, f64::max)
    };
    for (i, (panel, a)) in figure.panels.iter().zip(&axes).enumerate() {
        let (r, c) = (i / columns, i % columns);
        let left = per(&|a| a.left, &|j| j % columns, c);
        let right = per(&|a| a.right, &|j| j % columns, c);
        let top = per(&|a| a.top, &|j| j / columns, r);
        let bottom = per(&|a| a.bottom, &|j| j / columns, r);
        let cell = Rect::new(
            grid.x0 + c as f64 * cell_w,
            grid.y0 + r as f64 * cell_h,
            grid.x0 + (c + 1) as f64 * cell_w,
            grid.y0 + (r + 1) as f64 * cell_h,
        );
        let plot = Rect::new(
            (cell.x0 + left).round(),
            (cell.y0 + top).round(),
            (cell.x1 - right).round().max(cell.x0 + left + 10.0),
            (cell.y1 - bottom).round().max(cell.y0 + top + 10.0),
        );
        draw_panel(canvas, font, panel, a, plot, left, !shared);
    }

    if shared && !entries.is_empty() && free_cell {
        let i = figure.panels.len();
        let (r, c) = (i / columns, i % columns);
        let cell = Rect::new(
            grid.x0 + c as f64 * cell_w,
            grid.y0 + r as f64 * cell_h,
            grid.x0 + (c + 1) as f64 * cell_w,
            grid.y0 + (r + 1) as f64 * cell_h,
        );
        // A legend in its own grid cell can afford larger text.
        let em = theme::PANEL_TITLE_EM;
        let size = legend_size(font, &entries, em);
        let (cx, cy) = (0.5 * (cell.x0 + cell.x1), 0.5 * (cell.y0 + cell.y1));
        let r = Rect::new(
            cx - 0.5 * size.0,
            cy - 0.5 * size.1,
            cx + 0.5 * size.0,
            cy + 0.5 * size.1,
        );
        draw_legend(canvas, &entries, r, em);
    }
    Ok(())
}
