//! Legends: the entries of a panel or a figure, their size, where a panel's legend goes (the
//! corner that hides the least ink), and drawing them.

use super::*;

/// Size of a one-column legend box, pixels.
pub(super) fn legend_size(
    font: &ab_glyph::FontRef<'static>,
    entries: &[Entry],
    em: f64,
) -> (f64, f64) {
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

pub(super) fn legend_row_height(em: f64) -> f64 {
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
pub(super) fn draw_legend(canvas: &mut impl Canvas, entries: &[Entry], r: Rect, em: f64) {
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
pub(super) fn legend_rect(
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

/// The distinct legend entries of all panels, in order of first appearance.
pub(super) fn shared_entries(figure: &Figure) -> Vec<Entry> {
    let mut entries: Vec<Entry> = Vec::new();
    for e in figure.panels.iter().flat_map(panel_entries) {
        if !entries.contains(&e) {
            entries.push(e);
        }
    }
    entries
}

/// Lays a shared legend out in rows no wider than `max_width`: the entries of each row.
pub(super) fn legend_rows(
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
pub(super) fn draw_shared_legend(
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
