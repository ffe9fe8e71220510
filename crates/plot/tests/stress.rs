//! Seeded random figures, hostile on purpose: NaN and infinite values, zeros and negatives on
//! log axes, constant series, spans from 1e-300 to 1e300, one-point series, tiny images and
//! crowded grids. Every case must either render (a PNG of the requested size that decodes,
//! an SVG that parses) or be refused with one of the documented errors; never panic.
//!
//! The number of cases is read from `FLEXTRAJ_STRESS_CASES` (default 40):
//! `FLEXTRAJ_STRESS_CASES=5000 cargo test -p flextraj-plot --release --test stress`.

use flextraj_plot::{
    to_png_bytes, to_svg_string, Error, Figure, FigureLegend, LegendPosition, Panel, RefLine,
    Scale, Series, Style,
};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn cases() -> usize {
    std::env::var("FLEXTRAJ_STRESS_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(40)
}

/// A value from a hostile distribution.
fn value(rng: &mut impl Rng, magnitude: f64) -> f64 {
    match rng.random_range(0..40) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => f64::NEG_INFINITY,
        3 => 0.0,
        4 => -magnitude,
        _ => magnitude * rng.random_range(-1.0..1.0),
    }
}

fn scale(rng: &mut impl Rng) -> Scale {
    if rng.random_bool(0.3) {
        Scale::Log10
    } else {
        Scale::Linear
    }
}

fn random_panel(rng: &mut impl Rng) -> Panel {
    let magnitude = 10f64.powi(rng.random_range(-300..300));
    let x_magnitude = 10f64.powi(rng.random_range(-12..12));
    let mut p = Panel::new(if rng.random_bool(0.5) {
        "panel q_{d}"
    } else {
        ""
    })
    .labels("x [unit]", "y^{2} [unit]")
    .scales(scale(rng), scale(rng));
    p.legend = [
        LegendPosition::Auto,
        LegendPosition::UpperLeft,
        LegendPosition::LowerRight,
        LegendPosition::Hidden,
    ][rng.random_range(0..4)];
    for s in 0..rng.random_range(0..5) {
        let n = [0, 1, 2, 10, 500, 5000][rng.random_range(0..6)];
        let monotone = rng.random_bool(0.7);
        let constant = rng.random_bool(0.1);
        let x: Vec<f64> = (0..n)
            .map(|k| {
                if monotone {
                    x_magnitude * k as f64
                } else {
                    value(rng, x_magnitude)
                }
            })
            .collect();
        let y: Vec<f64> = (0..n)
            .map(|_| {
                if constant {
                    magnitude
                } else {
                    value(rng, magnitude)
                }
            })
            .collect();
        let style = [Style::Line, Style::Dashed, Style::Markers][rng.random_range(0..3)];
        p = p.series(Series::new(format!("series {s}"), x, y, style));
    }
    if rng.random_bool(0.4) {
        let v = magnitude * rng.random_range(0.1..2.0);
        p = p.hline(RefLine::new(
            "limit",
            vec![-v, v],
            flextraj_plot::color::LIMIT_RED,
        ));
    }
    if rng.random_bool(0.2) {
        p = p.vline(RefLine::new(
            "mark",
            vec![x_magnitude],
            flextraj_plot::color::GREY,
        ));
    }
    if rng.random_bool(0.15) {
        let a = value(rng, magnitude);
        let b = value(rng, magnitude);
        p = p.y_range(a.min(b), a.max(b));
    }
    p
}

fn random_figure(rng: &mut impl Rng) -> Figure {
    let mut f = Figure::new(
        if rng.random_bool(0.7) {
            "Stress τ_{m}"
        } else {
            ""
        },
        rng.random_range(64..1300),
        rng.random_range(64..1000),
    )
    .columns(rng.random_range(0..4));
    if rng.random_bool(0.5) {
        f = f.legend(FigureLegend::Shared);
    }
    for _ in 0..rng.random_range(0..9) {
        f = f.panel(random_panel(rng));
    }
    f
}

fn documented_refusal(e: &Error) -> bool {
    matches!(
        e,
        Error::InvalidLayout { .. }
            | Error::NothingToDraw { .. }
            | Error::InvalidRange { .. }
            | Error::InvalidReference { .. }
            | Error::LengthMismatch { .. }
    )
}

#[test]
fn random_hostile_figures_render_or_are_refused_cleanly() {
    let mut rng = StdRng::seed_from_u64(0x5eed_f1e7);
    let (mut rendered, mut refused) = (0, 0);
    for case in 0..cases() {
        let figure = random_figure(&mut rng);
        match (to_png_bytes(&figure), to_svg_string(&figure)) {
            (Ok(png), Ok(svg)) => {
                rendered += 1;
                let mut reader = png::Decoder::new(std::io::Cursor::new(png))
                    .read_info()
                    .unwrap();
                let mut buf = vec![0; reader.output_buffer_size()];
                let info = reader.next_frame(&mut buf).unwrap();
                assert_eq!(
                    (info.width, info.height),
                    (figure.width, figure.height),
                    "case {case}"
                );
                assert!(!svg.contains("NaN") && !svg.contains("inf"), "case {case}");
                let mut xml = quick_xml::Reader::from_str(&svg);
                loop {
                    match xml.read_event() {
                        Ok(quick_xml::events::Event::Eof) => break,
                        Ok(_) => {}
                        Err(e) => panic!("case {case}: SVG does not parse: {e}"),
                    }
                }
            }
            (Err(a), Err(b)) => {
                refused += 1;
                assert!(documented_refusal(&a), "case {case}: {a}");
                assert_eq!(a.to_string(), b.to_string(), "case {case}");
            }
            (a, b) => panic!("case {case}: PNG {:?} but SVG {:?}", a.err(), b.err()),
        }
    }
    assert!(
        rendered > 0 || cases() < 10,
        "{rendered} rendered, {refused} refused"
    );
}
