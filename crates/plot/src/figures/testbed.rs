//! The testbed's figures: the Bode diagram of an identification and the ratio panels of the
//! mismatch grid (Table 3).

use super::*;

/// Bode diagram: magnitude in dB and phase in degrees against log frequency, the model as a
/// line and measured data (if any) as markers (paper Fig. 10, testbed identification).
pub fn bode(
    model: &FrequencyResponse<'_>,
    data: Option<&FrequencyResponse<'_>>,
) -> Result<Figure, Error> {
    let responses: Vec<&FrequencyResponse<'_>> = std::iter::once(model).chain(data).collect();
    for r in &responses {
        for (what, v) in [("gains", r.gain), ("phases", r.phase)] {
            if v.len() != r.frequency.len() {
                return Err(Error::Shape {
                    item: format!("frequency response '{}'", r.label),
                    what,
                    got: v.len(),
                    expected: r.frequency.len(),
                });
            }
        }
    }
    let db = |r: &FrequencyResponse<'_>| r.gain.iter().map(|g| 20.0 * g.log10()).collect();
    let deg = |r: &FrequencyResponse<'_>| r.phase.iter().map(|p| p.to_degrees()).collect();
    let mut magnitude = Panel::new("Magnitude")
        .labels("", "|G| [dB]")
        .scales(Scale::Log10, Scale::Linear)
        .series(Series::line(model.label, model.frequency.to_vec(), db(model)).color(PALETTE[0]));
    let mut phase = Panel::new("Phase")
        .labels("f [Hz]", "∠G [deg]")
        .scales(Scale::Log10, Scale::Linear)
        .series(Series::line(model.label, model.frequency.to_vec(), deg(model)).color(PALETTE[0]));
    if let Some(d) = data {
        magnitude = magnitude
            .series(Series::markers(d.label, d.frequency.to_vec(), db(d)).color(PALETTE[1]));
        phase =
            phase.series(Series::markers(d.label, d.frequency.to_vec(), deg(d)).color(PALETTE[1]));
    }
    Ok(Figure {
        title: "Frequency response".into(),
        width: 1000,
        height: HEADER + 2 * 320,
        columns: 1,
        panels: vec![magnitude, phase],
        legend: FigureLegend::PerPanel,
    })
}

/// One panel of [`ratio_panels`]: a title and its curves.
#[derive(Debug, Clone, Copy)]
pub struct RatioPanel<'a> {
    /// Panel title (e.g. `"10 s move"`).
    pub title: &'a str,
    /// The curves, one per value of a second parameter.
    pub curves: &'a [Curve<'a>],
    /// Ratios marked by black lines (e.g. measured ones to compare with); may be empty.
    pub marks: &'a [f64],
    /// Legend text of the marks.
    pub marks_label: &'a str,
}

/// A dimensionless ratio (e.g. the RMSE of one command over another's) against a factor, one
/// panel per case side by side, a grey line at ratio 1 (no difference) and black lines at the
/// panel's marks. Axis labels carry their meaning.
pub fn ratio_panels(
    title: &str,
    x_label: &str,
    y_label: &str,
    panels: &[RatioPanel<'_>],
) -> Result<Figure, Error> {
    let mut out = Vec::with_capacity(panels.len());
    for p in panels {
        let mut panel = Panel::new(p.title).labels(x_label, y_label);
        for (i, c) in p.curves.iter().enumerate() {
            if c.x.len() != c.y.len() {
                return Err(Error::Shape {
                    item: format!("ratio curve '{}' of '{}'", c.label, p.title),
                    what: "ratios",
                    got: c.y.len(),
                    expected: c.x.len(),
                });
            }
            panel =
                panel.series(Series::line(c.label, c.x.to_vec(), c.y.to_vec()).color(palette(i)));
        }
        panel = panel.hline(RefLine::new("no gain", vec![1.0], GREY));
        if !p.marks.is_empty() {
            panel = panel.hline(RefLine::new(p.marks_label, p.marks.to_vec(), BLACK));
        }
        out.push(panel);
    }
    let columns = panels.len().clamp(1, 2);
    let rows = panels.len().div_ceil(columns).max(1) as u32;
    Ok(Figure {
        title: title.into(),
        width: WIDTH,
        height: HEADER + rows * 420,
        columns,
        panels: out,
        legend: FigureLegend::PerPanel,
    })
}
