//! Colours and the default palette.
//!
//! The palette is the colour-blind-safe set of Okabe & Ito (2008), reordered so that the first
//! seven entries (one per joint of a 7-DoF arm) are the most distinct on a white background; its
//! pale yellow is replaced by a darker gold that stays legible as a thin line.

/// An opaque sRGB colour, 8 bits per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Color {
    /// Red, 0..=255.
    pub r: u8,
    /// Green, 0..=255.
    pub g: u8,
    /// Blue, 0..=255.
    pub b: u8,
}

impl Color {
    /// A colour from its three channels.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Self {
        Self { r, g, b }
    }

    /// The `#rrggbb` form used by HTML and SVG.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.r, self.g, self.b)
    }

    /// Mix with white: `t = 0` gives the colour itself, `t = 1` gives white.
    pub fn lighten(self, t: f64) -> Self {
        let t = t.clamp(0.0, 1.0);
        let mix = |c: u8| (f64::from(c) + (255.0 - f64::from(c)) * t).round() as u8;
        Self::rgb(mix(self.r), mix(self.g), mix(self.b))
    }
}

/// Black, for desired (reference) trajectories.
pub const BLACK: Color = Color::rgb(0, 0, 0);
/// Dark red, for limits.
pub const LIMIT_RED: Color = Color::rgb(0xc0, 0x1c, 0x28);
/// Neutral dark grey, for markers such as the end of a motion.
pub const GREY: Color = Color::rgb(0x55, 0x55, 0x55);

/// The default series palette: eight colours, distinguishable by colour-blind readers.
///
/// Series without an explicit colour take `PALETTE[i % PALETTE.len()]`, `i` being their index
/// among the panel's series without a colour.
pub const PALETTE: [Color; 8] = [
    Color::rgb(0x00, 0x72, 0xb2), // blue
    Color::rgb(0xd5, 0x5e, 0x00), // vermilion
    Color::rgb(0x00, 0x9e, 0x73), // bluish green
    Color::rgb(0xcc, 0x79, 0xa7), // reddish purple
    Color::rgb(0xe6, 0x9f, 0x00), // orange
    Color::rgb(0x56, 0xb4, 0xe9), // sky blue
    Color::rgb(0x7a, 0x5c, 0x00), // dark gold (in place of the pale yellow)
    Color::rgb(0x44, 0x44, 0x44), // dark grey
];

/// The palette colour for index `i` (wraps around).
pub fn palette(i: usize) -> Color {
    PALETTE[i % PALETTE.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Euclidean distance in RGB, a crude but monotone proxy for distinctness.
    fn distance(a: Color, b: Color) -> f64 {
        let d = |x: u8, y: u8| f64::from(x) - f64::from(y);
        (d(a.r, b.r).powi(2) + d(a.g, b.g).powi(2) + d(a.b, b.b).powi(2)).sqrt()
    }

    #[test]
    fn first_seven_colours_are_pairwise_distinct_and_visible_on_white() {
        let white = Color::rgb(255, 255, 255);
        for (i, &a) in PALETTE.iter().take(7).enumerate() {
            assert!(distance(a, white) > 150.0, "colour {i} too pale");
            for (j, &b) in PALETTE.iter().take(i).enumerate() {
                assert!(distance(a, b) > 60.0, "colours {i} and {j} too close");
            }
        }
    }

    #[test]
    fn hex_and_lighten() {
        assert_eq!(Color::rgb(0, 0x72, 0xb2).hex(), "#0072b2");
        assert_eq!(BLACK.lighten(1.0), Color::rgb(255, 255, 255));
        assert_eq!(BLACK.lighten(0.0), BLACK);
        assert_eq!(BLACK.lighten(0.5), Color::rgb(128, 128, 128));
    }
}
