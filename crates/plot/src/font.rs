//! The embedded font (DejaVu Sans, Bitstream Vera licence, see `assets/DejaVuSans-LICENSE.txt`)
//! and text layout with it.
//!
//! Sizes are em sizes in pixels (the CSS `font-size`). A run of text is laid out on a baseline
//! with the font's advance widths and kerning; every glyph keeps its own side bearings. The
//! same measurements serve PNG (rasterised here) and SVG (where a viewer draws the text with
//! its own copy of the font, or a sans-serif fallback), so layouts agree between the two.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use std::sync::OnceLock;

use crate::error::Error;

/// The TrueType file of DejaVu Sans, compiled into the crate.
pub static DEJAVU_SANS: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// The CSS font-family list written into SVG and HTML: the embedded face first.
pub(crate) const FONT_FAMILY: &str = "'DejaVu Sans', Verdana, sans-serif";

/// Height of the capital letters of DejaVu Sans, in em (capHeight 1493 / 2048 units).
pub(crate) const CAP_HEIGHT: f64 = 1493.0 / 2048.0;

/// The parsed embedded font.
pub(crate) fn font() -> Result<&'static FontRef<'static>, Error> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(DEJAVU_SANS).ok())
        .as_ref()
        .ok_or_else(|| Error::Render {
            figure: String::new(),
            message: "the embedded DejaVu Sans font does not parse".into(),
        })
}

/// The ab_glyph scale for an em size of `em` pixels (ab_glyph scales by ascent − descent).
fn scale_for(font: &FontRef<'static>, em: f64) -> PxScale {
    let units_per_em = font.units_per_em().unwrap_or(2048.0);
    PxScale::from((em * f64::from(font.height_unscaled() / units_per_em)) as f32)
}

/// Advance width of `text` at em size `em`, pixels.
pub(crate) fn text_width(font: &FontRef<'static>, text: &str, em: f64) -> f64 {
    let scaled = font.as_scaled(scale_for(font, em));
    let mut width = 0.0f32;
    let mut previous = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = previous {
            width += scaled.kern(p, id);
        }
        width += scaled.h_advance(id);
        previous = Some(id);
    }
    f64::from(width)
}

/// Width of a label that may hold sub- and superscripts ([`crate::markup`]), pixels.
pub(crate) fn label_width(font: &FontRef<'static>, text: &str, em: f64) -> f64 {
    crate::markup::spans(text)
        .into_iter()
        .map(|(run, script)| text_width(font, run, script.em(em)))
        .sum()
}

/// Rasterises `text` with its baseline starting at the origin: calls `pixel(dx, dy, coverage)`
/// for every pixel a glyph touches, `(dx, dy)` relative to the origin (y downwards) and
/// `(fx, fy)` the sub-pixel position of the origin (`0 ≤ fx, fy < 1`).
pub(crate) fn rasterise(
    font: &FontRef<'static>,
    text: &str,
    em: f64,
    (fx, fy): (f64, f64),
    mut pixel: impl FnMut(i32, i32, f32),
) {
    let scale = scale_for(font, em);
    let scaled = font.as_scaled(scale);
    let mut pen = fx as f32;
    let mut previous = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = previous {
            pen += scaled.kern(p, id);
        }
        let glyph = id.with_scale_and_position(scale, ab_glyph::point(pen, fy as f32));
        if let Some(outlined) = font.outline_glyph(glyph) {
            let bounds = outlined.px_bounds();
            let (x0, y0) = (bounds.min.x as i32, bounds.min.y as i32);
            outlined.draw(|x, y, coverage| pixel(x0 + x as i32, y0 + y as i32, coverage));
        }
        pen += scaled.h_advance(id);
        previous = Some(id);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_font_parses_and_has_the_glyphs_the_figures_use() {
        let f = font().unwrap();
        for c in "λτ·²³⁴⁻⁰¹⁵⁶⁷⁸⁹×−±°ωΔ|[]".chars() {
            assert_ne!(f.glyph_id(c).0, 0, "missing glyph {c:?}");
        }
    }

    #[test]
    fn cap_height_matches_the_outline_of_h() {
        let f = font().unwrap();
        let outline = f.outline(f.glyph_id('H')).unwrap();
        let units = f.units_per_em().unwrap();
        let height =
            f64::from((outline.bounds.max.y - outline.bounds.min.y).abs()) / f64::from(units);
        assert!((height - CAP_HEIGHT).abs() < 0.01, "{height}");
    }

    #[test]
    fn widths_scale_with_size_and_add_up() {
        let f = font().unwrap();
        let w10 = text_width(f, "Joint", 10.0);
        let w20 = text_width(f, "Joint", 20.0);
        assert!(w10 > 10.0 && (w20 / w10 - 2.0).abs() < 1e-3);
        // No kerning pair between these: widths add.
        let sum = text_width(f, "ab", 12.0) + text_width(f, "cd", 12.0);
        assert!((text_width(f, "abcd", 12.0) - sum).abs() < 1e-3);
    }

    #[test]
    fn scripts_are_narrower_than_normal_text() {
        let f = font().unwrap();
        let plain = text_width(f, "τm", 12.0);
        let marked = label_width(f, "τ_{m}", 12.0);
        let expected = text_width(f, "τ", 12.0) + text_width(f, "m", 12.0 * 0.7);
        assert!(marked < plain);
        assert!((marked - expected).abs() < 1e-9);
    }

    #[test]
    fn rasterised_ink_stays_within_the_advance_box() {
        let f = font().unwrap();
        let em = 20.0;
        let width = text_width(f, "Hx", em);
        let (mut xmin, mut xmax, mut ymin, mut ymax) = (i32::MAX, i32::MIN, i32::MAX, i32::MIN);
        rasterise(f, "Hx", em, (0.0, 0.0), |x, y, c| {
            if c > 0.0 {
                xmin = xmin.min(x);
                xmax = xmax.max(x);
                ymin = ymin.min(y);
                ymax = ymax.max(y);
            }
        });
        assert!(xmin >= 0 && f64::from(xmax) <= width + 1.0);
        // Ink above the baseline up to the cap height, nothing below for "Hx".
        assert!((f64::from(-ymin) - CAP_HEIGHT * em).abs() <= 1.5, "{ymin}");
        assert!(ymax <= 0);
    }
}
