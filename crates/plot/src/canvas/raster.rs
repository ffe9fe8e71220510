//! An anti-aliased 8-bit RGB raster.
//!
//! Every shape (stroke, disc, rectangle) is reduced to closed polygons whose exact pixel
//! coverage is accumulated by `ab_glyph_rasterizer` (signed-area accumulation, the method of
//! font rasterisers); the colour is then blended into the image with that coverage as alpha:
//! `c ← c (1 − α) + c_shape α`, in sRGB. A stroke is the union of one quadrilateral per segment
//! (plus round joins at sharp corners), so lines keep their fractional width and sub-pixel
//! position. Text is rasterised glyph by glyph from the embedded font ([`crate::font`]).

use ab_glyph::FontRef;
use ab_glyph_rasterizer::{point, Rasterizer};

use super::{Canvas, HAlign, Label, Stroke};
use crate::color::Color;
use crate::font;
use crate::geometry::{dashes, Pt, Rect};
use crate::markup::spans;

/// An RGB image being drawn, with the buffers its drawing reuses.
pub(crate) struct Raster {
    width: usize,
    height: usize,
    /// Row-major RGB, 3 bytes per pixel.
    rgb: Vec<u8>,
    coverage: Rasterizer,
    /// Origin of the coverage window in the image, pixels.
    window: (i64, i64),
    dash: Vec<Pt>,
    font: &'static FontRef<'static>,
}

impl Raster {
    /// A `width × height` image filled with `background`.
    pub fn new(
        width: u32,
        height: u32,
        background: Color,
        font: &'static FontRef<'static>,
    ) -> Self {
        let (width, height) = (width as usize, height as usize);
        let rgb = [background.r, background.g, background.b].repeat(width * height);
        Self {
            width,
            height,
            rgb,
            coverage: Rasterizer::new(1, 1),
            window: (0, 0),
            dash: Vec::new(),
            font,
        }
    }

    /// The RGB bytes, row-major.
    pub fn into_rgb(self) -> Vec<u8> {
        self.rgb
    }

    /// Prepares the coverage window for shapes inside `bounds` (image pixels).
    fn begin(&mut self, bounds: Rect) -> bool {
        let x0 = (bounds.x0.floor() as i64 - 2).max(0);
        let y0 = (bounds.y0.floor() as i64 - 2).max(0);
        let x1 = (bounds.x1.ceil() as i64 + 3).min(self.width as i64);
        let y1 = (bounds.y1.ceil() as i64 + 3).min(self.height as i64);
        // Shapes need a window at least two pixels wide (a one-pixel sliver at the image edge
        // is not drawn).
        if x1 - x0 < 2 || y1 <= y0 {
            return false;
        }
        self.window = (x0, y0);
        self.coverage.reset((x1 - x0) as usize, (y1 - y0) as usize);
        true
    }

    /// Adds the closed polygon `vertices` to the coverage window. Every polygon is entered
    /// with the same orientation so that overlaps add up instead of cancelling.
    fn polygon(&mut self, vertices: &[Pt]) {
        let twice_area: f64 = (0..vertices.len())
            .map(|i| {
                let (a, b) = (vertices[i], vertices[(i + 1) % vertices.len()]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum();
        let (w, _) = self.coverage.dimensions();
        let (ox, oy) = (self.window.0 as f64, self.window.1 as f64);
        // Clamping x keeps every contour closed inside the window (it clips the shape
        // horizontally); rows above or below are skipped by the rasteriser itself.
        let map = |p: Pt| {
            point(
                ((p.0 - ox).clamp(0.0, w as f64 - 1.01)) as f32,
                (p.1 - oy) as f32,
            )
        };
        let n = vertices.len();
        for i in 0..n {
            let (a, b) = if twice_area <= 0.0 {
                (vertices[i], vertices[(i + 1) % n])
            } else {
                (vertices[(i + 1) % n], vertices[i])
            };
            self.coverage.draw_line(map(a), map(b));
        }
    }

    fn disc(&mut self, c: Pt, r: f64) {
        let sides = if r < 3.0 { 12 } else { 24 };
        let mut vertices = [(0.0, 0.0); 24];
        for (k, v) in vertices.iter_mut().take(sides).enumerate() {
            let t = std::f64::consts::TAU * k as f64 / sides as f64;
            *v = (c.0 + r * t.cos(), c.1 + r * t.sin());
        }
        self.polygon(&vertices[..sides]);
    }

    /// Adds the stroke of one polyline: a quadrilateral per segment, discs at sharp turns.
    fn stroke_path(&mut self, points: &[Pt], half: f64) {
        for (k, w) in points.windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let length = (dx * dx + dy * dy).sqrt();
            if length < 1e-9 {
                continue;
            }
            let (nx, ny) = (-dy / length * half, dx / length * half);
            self.polygon(&[
                (a.0 + nx, a.1 + ny),
                (b.0 + nx, b.1 + ny),
                (b.0 - nx, b.1 - ny),
                (a.0 - nx, a.1 - ny),
            ]);
            if let Some(&c) = points.get(k + 2) {
                let (ex, ey) = (c.0 - b.0, c.1 - b.1);
                let next = (ex * ex + ey * ey).sqrt();
                let cos_turn = (dx * ex + dy * ey) / (length * next).max(1e-12);
                if half >= 0.75 && cos_turn < 0.9 {
                    self.disc(b, half);
                }
            }
        }
    }

    /// Blends `color` into the image with the accumulated coverage.
    fn finish(&mut self, color: Color, opacity: f32) {
        let (ox, oy) = self.window;
        let (w, _) = self.coverage.dimensions();
        let size = (self.width, self.height);
        let rgb = &mut self.rgb;
        self.coverage.for_each_pixel(|i, a| {
            if a > 1.0 / 512.0 {
                let (x, y) = ((i % w) as i64, (i / w) as i64);
                blend(rgb, size, (ox + x, oy + y), color, a.min(1.0) * opacity);
            }
        });
    }
}

/// `c ← c (1 − α) + color α` at pixel `(x, y)` of a row-major RGB image; outside pixels and
/// `α ≤ 0` are ignored, `α` is capped at 1.
fn blend(
    rgb: &mut [u8],
    (width, height): (usize, usize),
    (x, y): (i64, i64),
    color: Color,
    alpha: f32,
) {
    if x < 0 || y < 0 || x >= width as i64 || y >= height as i64 || alpha <= 0.0 {
        return;
    }
    let a = alpha.min(1.0);
    let i = 3 * (y as usize * width + x as usize);
    for (c, target) in [color.r, color.g, color.b]
        .into_iter()
        .zip(&mut rgb[i..i + 3])
    {
        let v = f32::from(*target) * (1.0 - a) + f32::from(c) * a;
        *target = v.round() as u8;
    }
}

/// Smallest rectangle holding all `points`, grown by `margin`.
fn bounds_of<'a>(points: impl IntoIterator<Item = &'a Pt>, margin: f64) -> Rect {
    let mut r = Rect::new(
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for p in points {
        r = Rect::new(r.x0.min(p.0), r.y0.min(p.1), r.x1.max(p.0), r.y1.max(p.1));
    }
    r.inflate(margin)
}

impl Canvas for Raster {
    fn fill_rect(&mut self, r: Rect, color: Color, opacity: f64) {
        if self.begin(r) {
            self.polygon(&[(r.x0, r.y0), (r.x1, r.y0), (r.x1, r.y1), (r.x0, r.y1)]);
            self.finish(color, opacity as f32);
        }
    }

    fn polylines(&mut self, pieces: &[Vec<Pt>], stroke: &Stroke) {
        let bounds = bounds_of(pieces.iter().flatten(), stroke.width);
        if pieces.is_empty() || !self.begin(bounds) {
            return;
        }
        let half = 0.5 * stroke.width;
        let mut dash = std::mem::take(&mut self.dash);
        for piece in pieces {
            match stroke.dash {
                None => self.stroke_path(piece, half),
                Some((on, off)) => {
                    dashes(piece, on, off, &mut dash, |d| self.stroke_path(d, half));
                }
            }
        }
        self.dash = dash;
        self.finish(stroke.color, 1.0);
    }

    fn markers(&mut self, centres: &[Pt], radius: f64, color: Color) {
        if centres.is_empty() || !self.begin(bounds_of(centres, radius)) {
            return;
        }
        for &c in centres {
            self.disc(c, radius);
        }
        self.finish(color, 1.0);
    }

    fn text(&mut self, label: &Label<'_>) {
        let width = font::label_width(self.font, label.text, label.em);
        let lead = match label.h {
            HAlign::Left => 0.0,
            HAlign::Center => 0.5 * width,
            HAlign::Right => width,
        };
        let (x, y) = label.at;
        let size = (self.width, self.height);
        let rgb = &mut self.rgb;
        let color = label.color;
        let mut pen = 0.0;
        for (run, script) in spans(label.text) {
            let em = script.em(label.em);
            let drop = script.drop(label.em);
            if label.vertical {
                // Unrotated pixel (u, v) lands at (baseline_x + v, start_y − u − 1).
                let bx = (x + label.baseline_offset() + drop).round() as i64;
                let sy = (y + lead - pen).round() as i64;
                font::rasterise(self.font, run, em, (0.0, 0.0), |u, v, c| {
                    blend(
                        rgb,
                        size,
                        (bx + i64::from(v), sy - i64::from(u) - 1),
                        color,
                        c,
                    );
                });
            } else {
                let (sx, by) = (x - lead + pen, y + label.baseline_offset() + drop);
                let (ix, iy) = (sx.floor(), by.floor());
                font::rasterise(self.font, run, em, (sx - ix, by - iy), |u, v, c| {
                    let p = (ix as i64 + i64::from(u), iy as i64 + i64::from(v));
                    blend(rgb, size, p, color, c);
                });
            }
            pen += font::text_width(self.font, run, em);
        }
    }
}

/// Encodes 8-bit RGB rows as a PNG file in memory.
pub(crate) fn encode_png(width: u32, height: u32, rgb: &[u8]) -> Result<Vec<u8>, String> {
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(rgb).map_err(|e| e.to_string())?;
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::canvas::VAlign;

    const WHITE: Color = Color::rgb(255, 255, 255);
    const BLACK: Color = Color::rgb(0, 0, 0);

    fn raster(w: u32, h: u32) -> Raster {
        Raster::new(w, h, WHITE, font::font().unwrap())
    }

    fn pixel(r: &Raster, x: usize, y: usize) -> [u8; 3] {
        let i = 3 * (y * r.width + x);
        [r.rgb[i], r.rgb[i + 1], r.rgb[i + 2]]
    }

    /// Total darkness of the image: Σ (255 − red) / 255, i.e. covered area in pixels.
    fn ink(r: &Raster) -> f64 {
        r.rgb.chunks(3).map(|p| f64::from(255 - p[0]) / 255.0).sum()
    }

    #[test]
    fn a_rectangle_covers_its_area_exactly() {
        let mut r = raster(40, 30);
        r.fill_rect(Rect::new(5.25, 4.5, 25.75, 14.5), BLACK, 1.0);
        // 20.5 × 10 pixels of area; rounding of blended bytes costs < 1/255 per edge pixel.
        assert!((ink(&r) - 205.0).abs() < 0.5, "{}", ink(&r));
        assert_eq!(pixel(&r, 10, 10), [0, 0, 0]);
        assert_eq!(pixel(&r, 30, 10), [255, 255, 255]);
    }

    #[test]
    fn a_stroke_has_its_width_times_its_length_of_ink() {
        let mut r = raster(100, 60);
        let stroke = Stroke {
            width: 2.5,
            color: BLACK,
            dash: None,
        };
        r.polylines(&[vec![(10.0, 10.0), (90.0, 50.0)]], &stroke);
        let length = (80.0f64.powi(2) + 40.0f64.powi(2)).sqrt();
        assert!((ink(&r) - 2.5 * length).abs() < 1.0, "{}", ink(&r));
    }

    #[test]
    fn dashed_strokes_carry_the_on_fraction_of_the_ink() {
        let mut r = raster(120, 20);
        let stroke = Stroke {
            width: 2.0,
            color: BLACK,
            dash: Some((6.0, 4.0)),
        };
        r.polylines(&[vec![(10.0, 10.0), (110.0, 10.0)]], &stroke);
        // 100 px at 60 % duty cycle, 2 px wide.
        assert!((ink(&r) - 120.0).abs() < 1.0, "{}", ink(&r));
    }

    #[test]
    fn a_disc_has_the_area_of_a_circle() {
        let mut r = raster(40, 40);
        r.markers(&[(20.0, 20.0)], 8.0, BLACK);
        let polygon = 0.5 * 24.0 * 64.0 * (std::f64::consts::TAU / 24.0).sin();
        assert!((ink(&r) - polygon).abs() < 0.5, "{}", ink(&r));
    }

    #[test]
    fn text_leaves_ink_where_it_is_anchored() {
        let mut r = raster(200, 60);
        r.text(&Label {
            text: "Hello",
            at: (100.0, 30.0),
            em: 20.0,
            color: BLACK,
            h: HAlign::Center,
            v: VAlign::Middle,
            vertical: false,
        });
        let width = font::text_width(font::font().unwrap(), "Hello", 20.0);
        let mut columns = (usize::MAX, 0);
        let mut rows = (usize::MAX, 0);
        for y in 0..60 {
            for x in 0..200 {
                if pixel(&r, x, y)[0] < 128 {
                    columns = (columns.0.min(x), columns.1.max(x));
                    rows = (rows.0.min(y), rows.1.max(y));
                }
            }
        }
        let centre_x = 0.5 * (columns.0 + columns.1) as f64;
        let centre_y = 0.5 * (rows.0 + rows.1) as f64;
        assert!((centre_x - 100.0).abs() < 2.5, "{columns:?}");
        assert!((centre_y - 30.0).abs() < 1.5, "{rows:?}");
        // Ink is narrower than the advance box by the side bearings of "H" and "o".
        let ink = (columns.1 - columns.0) as f64;
        assert!(ink < width && ink > width - 6.0, "{columns:?} {width}");
    }

    #[test]
    fn vertical_text_reads_upwards_from_its_anchor() {
        let mut r = raster(60, 200);
        r.text(&Label {
            text: "Hello",
            at: (30.0, 100.0),
            em: 20.0,
            color: BLACK,
            h: HAlign::Center,
            v: VAlign::Middle,
            vertical: true,
        });
        let mut rows = (usize::MAX, 0);
        let mut columns = (usize::MAX, 0);
        for y in 0..200 {
            for x in 0..60 {
                if pixel(&r, x, y)[0] < 128 {
                    rows = (rows.0.min(y), rows.1.max(y));
                    columns = (columns.0.min(x), columns.1.max(x));
                }
            }
        }
        assert!(rows.1 - rows.0 > 40, "text runs along y: {rows:?}");
        assert!(columns.1 - columns.0 < 20, "{columns:?}");
        assert!((0.5 * (rows.0 + rows.1) as f64 - 100.0).abs() < 3.0);
    }

    #[test]
    fn png_encoding_writes_the_signature() {
        let bytes = encode_png(3, 2, &[0u8; 18]).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    }
}
