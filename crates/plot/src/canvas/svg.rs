//! An SVG 1.1 document written as text.
//!
//! Coordinates are CSS pixels with two decimals; strokes use `stroke-dasharray` for dashes and
//! round joins; text is real `<text>` (searchable, selectable) in the family list
//! [`crate::font::FONT_FAMILY`], its baseline placed with the embedded font's metrics.

use std::fmt::Write;

use super::{Canvas, HAlign, Label, Stroke};
use crate::color::Color;
use crate::font::FONT_FAMILY;
use crate::geometry::{Pt, Rect};
use crate::markup::escape_xml;
use crate::markup::{spans, Script};

/// An SVG document being written.
pub(crate) struct Svg {
    out: String,
}

/// A coordinate or length with at most two decimals and no trailing zeros.
fn num(v: f64) -> String {
    let s = format!("{:.2}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

impl Svg {
    /// A `width × height` document with a `background` fill.
    pub fn new(width: u32, height: u32, title: &str, background: Color) -> Self {
        let mut out = String::with_capacity(64 * 1024);
        // Writing to a String cannot fail.
        let _ = writeln!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" \
             viewBox=\"0 0 {width} {height}\" font-family=\"{FONT_FAMILY}\">"
        );
        if !title.is_empty() {
            let _ = writeln!(out, "<title>{}</title>", escape_xml(title));
        }
        let mut svg = Self { out };
        svg.fill_rect(
            Rect::new(0.0, 0.0, f64::from(width), f64::from(height)),
            background,
            1.0,
        );
        svg
    }

    /// Closes the document and returns its text.
    pub fn finish(mut self) -> String {
        self.out.push_str("</svg>\n");
        self.out
    }
}

impl Canvas for Svg {
    fn fill_rect(&mut self, r: Rect, color: Color, opacity: f64) {
        let _ = write!(
            self.out,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\"",
            num(r.x0),
            num(r.y0),
            num(r.width()),
            num(r.height()),
            color.hex()
        );
        if opacity < 1.0 {
            let _ = write!(self.out, " fill-opacity=\"{}\"", num(opacity));
        }
        self.out.push_str("/>\n");
    }

    fn polylines(&mut self, pieces: &[Vec<Pt>], stroke: &Stroke) {
        let pieces: Vec<&Vec<Pt>> = pieces.iter().filter(|p| p.len() > 1).collect();
        if pieces.is_empty() {
            return;
        }
        let _ = write!(
            self.out,
            "<g fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\"",
            stroke.color.hex(),
            num(stroke.width)
        );
        if let Some((on, off)) = stroke.dash {
            let _ = write!(self.out, " stroke-dasharray=\"{} {}\"", num(on), num(off));
        }
        self.out.push_str(">\n");
        for piece in pieces {
            self.out.push_str("<polyline points=\"");
            for (i, p) in piece.iter().enumerate() {
                if i > 0 {
                    self.out.push(' ');
                }
                let _ = write!(self.out, "{},{}", num(p.0), num(p.1));
            }
            self.out.push_str("\"/>\n");
        }
        self.out.push_str("</g>\n");
    }

    fn markers(&mut self, centres: &[Pt], radius: f64, color: Color) {
        if centres.is_empty() {
            return;
        }
        let _ = writeln!(self.out, "<g fill=\"{}\">", color.hex());
        for c in centres {
            let _ = writeln!(
                self.out,
                "<circle cx=\"{}\" cy=\"{}\" r=\"{}\"/>",
                num(c.0),
                num(c.1),
                num(radius)
            );
        }
        self.out.push_str("</g>\n");
    }

    fn text(&mut self, label: &Label<'_>) {
        let anchor = match label.h {
            HAlign::Left => "start",
            HAlign::Center => "middle",
            HAlign::Right => "end",
        };
        let (x, y) = label.at;
        let (x, y) = if label.vertical {
            (x + label.baseline_offset(), y)
        } else {
            (x, y + label.baseline_offset())
        };
        let _ = write!(
            self.out,
            "<text x=\"{}\" y=\"{}\" font-size=\"{}\" fill=\"{}\" text-anchor=\"{anchor}\"",
            num(x),
            num(y),
            num(label.em),
            label.color.hex()
        );
        if label.vertical {
            let _ = write!(self.out, " transform=\"rotate(-90 {} {})\"", num(x), num(y));
        }
        self.out.push('>');
        let mut shift = 0.0;
        for (run, script) in spans(label.text) {
            let drop = script.drop(label.em);
            let text = escape_xml(run);
            if script == Script::Normal && drop == shift {
                self.out.push_str(&text);
            } else {
                let _ = write!(self.out, "<tspan dy=\"{}\"", num(drop - shift));
                if script != Script::Normal {
                    let _ = write!(self.out, " font-size=\"{}\"", num(script.em(label.em)));
                }
                let _ = write!(self.out, ">{text}</tspan>");
            }
            shift = drop;
        }
        self.out.push_str("</text>\n");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::canvas::VAlign;

    #[test]
    fn numbers_are_short() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(1.256), "1.26");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(12.5), "12.5");
    }

    #[test]
    fn text_is_escaped_and_anchored() {
        let mut svg = Svg::new(100, 50, "a < b", Color::rgb(255, 255, 255));
        svg.text(&Label {
            text: "τ <limit> & \"q\"",
            at: (10.0, 20.0),
            em: 10.0,
            color: Color::rgb(0, 0, 0),
            h: HAlign::Right,
            v: VAlign::Baseline,
            vertical: false,
        });
        let s = svg.finish();
        assert!(s.contains("τ &lt;limit&gt; &amp; &quot;q&quot;"), "{s}");
        assert!(s.contains("<title>a &lt; b</title>"));
        assert!(s.contains("text-anchor=\"end\""));
        assert!(s.contains("x=\"10\" y=\"20\""));
    }

    #[test]
    fn scripts_become_shifted_tspans_and_the_baseline_returns() {
        let mut svg = Svg::new(100, 50, "", Color::rgb(255, 255, 255));
        svg.text(&Label {
            text: "q_{d} [rad]",
            at: (10.0, 20.0),
            em: 10.0,
            color: Color::rgb(0, 0, 0),
            h: HAlign::Left,
            v: VAlign::Baseline,
            vertical: false,
        });
        let s = svg.finish();
        assert!(
            s.contains(
                ">q<tspan dy=\"2\" font-size=\"7\">d</tspan><tspan dy=\"-2\"> [rad]</tspan></text>"
            ),
            "{s}"
        );
    }

    #[test]
    fn dashed_polylines_use_a_dash_array() {
        let mut svg = Svg::new(100, 50, "", Color::rgb(255, 255, 255));
        let stroke = Stroke {
            width: 1.5,
            color: Color::rgb(1, 2, 3),
            dash: Some((6.0, 4.0)),
        };
        svg.polylines(&[vec![(0.0, 0.0), (10.0, 5.5)], vec![(1.0, 1.0)]], &stroke);
        let s = svg.finish();
        assert!(s.contains("stroke-dasharray=\"6 4\""));
        assert!(s.contains("points=\"0,0 10,5.5\""));
        assert_eq!(
            s.matches("<polyline").count(),
            1,
            "single points are not lines"
        );
    }
}
