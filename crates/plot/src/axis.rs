//! Axis ranges, the data-to-axis map, tick positions and tick labels.
//!
//! A value `v` on an axis spanning `[min, max]` maps to the fraction
//! `u = (v − min) / (max − min)` (linear) or `u = (log₁₀ v − log₁₀ min) / (log₁₀ max − log₁₀ min)`
//! (log), `u ∈ [0, 1]` across the plot area.
//!
//! Linear ticks are "nice" numbers `m·10ᵏ`, `m ∈ {1, 2, 2.5, 5}`, about `target` of them.
//! Labels carry just enough decimals for the step; when the largest tick is `≥ 10⁴` or below
//! `10⁻²` in magnitude the labels are divided by a common `10ᵉ`, written once as `×10ᵉ` at the
//! end of the axis. Log ticks are whole decades (every k-th decade when there are many, with the
//! other decades, or the mantissas 2…9, as minor ticks); an axis spanning less than two decades
//! gets `1, 2, 5 × 10ᵏ` ticks, or linear ticks if it is narrower still. Log labels read `10⁻⁹`
//! (superscripts), or plain decimals when every tick lies in `[10⁻³, 10⁴)`.

use crate::figure::Scale;

/// The range of one axis and its map to `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Axis {
    pub scale: Scale,
    pub min: f64,
    pub max: f64,
}

impl Axis {
    /// Fraction of the axis length at which `v` sits (outside `[0, 1]` when `v` is off-axis).
    pub fn fraction(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => (v - self.min) / (self.max - self.min),
            Scale::Log10 => (v.log10() - self.min.log10()) / (self.max.log10() - self.min.log10()),
        }
    }

    /// An axis enclosing the values `[lo, hi]` (both drawable on `scale`), widened when the span
    /// is degenerate and padded by `margin` (a fraction of the span, of the decades on a log
    /// axis) on each side.
    pub fn enclosing(scale: Scale, lo: f64, hi: f64, margin: f64) -> Self {
        match scale {
            Scale::Linear => {
                let (lo, hi) = if hi > lo {
                    (lo, hi)
                } else if lo == 0.0 {
                    (-1.0, 1.0)
                } else {
                    (lo - 0.1 * lo.abs(), hi + 0.1 * hi.abs())
                };
                let pad = margin * (hi - lo);
                let (min, max) = (lo - pad, hi + pad);
                // Near the ends of the f64 range the margin is dropped rather than overflow.
                Self {
                    scale,
                    min: if min.is_finite() { min } else { lo },
                    max: if max.is_finite() { max } else { hi },
                }
            }
            Scale::Log10 => {
                let (a, b) = if hi > lo {
                    (lo.log10(), hi.log10())
                } else {
                    (lo.log10() - 0.5, hi.log10() + 0.5)
                };
                let pad = margin * (b - a);
                Self {
                    scale,
                    min: 10f64.powf(a - pad),
                    max: 10f64.powf(b + pad),
                }
            }
        }
    }
}

/// A major tick: its value and its label.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tick {
    pub value: f64,
    pub label: String,
}

/// All ticks of an axis.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Ticks {
    pub major: Vec<Tick>,
    /// Minor tick values (grid lines only, no label).
    pub minor: Vec<f64>,
    /// Common factor of the labels, e.g. `×10⁻⁵`, or `None`.
    pub multiplier: Option<String>,
}

/// Ticks for `axis`, about `target` major ones.
pub(crate) fn ticks(axis: &Axis, target: usize) -> Ticks {
    let target = target.max(2);
    match axis.scale {
        Scale::Linear => linear_ticks(axis.min, axis.max, target),
        Scale::Log10 => log_ticks(axis.min, axis.max, target),
    }
}

/// The nice step `m·10ᵏ`, `m ∈ {1, 2, 2.5, 5}`, that puts closest to `target` ticks in
/// `[min, max]` (too few ticks weigh more than too many; 2.5 is disfavoured).
pub(crate) fn nice_step(min: f64, max: f64, target: usize) -> f64 {
    let raw = (max - min) / target as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return f64::NAN;
    }
    let k0 = raw.log10().floor() as i32;
    let mut best = (f64::INFINITY, raw);
    for k in k0 - 1..=k0 + 1 {
        for m in [1.0, 2.0, 2.5, 5.0] {
            let step = m * 10f64.powi(k);
            let count = ((max / step + 1e-9).floor() - (min / step - 1e-9).ceil() + 1.0).max(0.0);
            let target = target as f64;
            let miss = if count < target {
                1.5 * (target - count)
            } else {
                count - target
            };
            let score = miss + if m == 2.5 { 1.0 } else { 0.0 };
            if score < best.0 {
                best = (score, step);
            }
        }
    }
    best.1
}

/// Multiples of a nice step inside `[min, max]`.
fn linear_values(min: f64, max: f64, target: usize) -> (Vec<f64>, f64) {
    let step = nice_step(min, max, target);
    let (first, last) = ((min / step - 1e-9).ceil(), (max / step + 1e-9).floor());
    // Spans beyond floating-point resolution (or overflowing) get no ticks rather than
    // millions of them.
    if !(step.is_finite() && step > 0.0 && (last - first).abs() <= 1000.0) {
        return (Vec::new(), f64::NAN);
    }
    let (first, last) = (first as i64, last as i64);
    let values = (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            if v.abs() < step * 1e-9 {
                0.0
            } else {
                v
            }
        })
        .collect();
    (values, step)
}

fn linear_ticks(min: f64, max: f64, target: usize) -> Ticks {
    let (values, step) = linear_values(min, max, target);
    let largest = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let exponent = if largest > 0.0 {
        largest.log10().floor() as i32
    } else {
        0
    };
    let (scale, multiplier) = if largest >= 1e4 || (largest > 0.0 && largest < 1e-2) {
        (
            10f64.powi(exponent),
            Some(format!("×10{}", superscript(exponent))),
        )
    } else {
        (1.0, None)
    };
    let decimals = if step.is_finite() {
        decimals_for(step / scale)
    } else {
        0
    };
    let major = values
        .into_iter()
        .map(|value| Tick {
            value,
            label: format_fixed(value / scale, decimals),
        })
        .collect();
    Ticks {
        major,
        minor: Vec::new(),
        multiplier,
    }
}

fn log_ticks(min: f64, max: f64, target: usize) -> Ticks {
    let (lo, hi) = (min.log10(), max.log10());
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return Ticks::default();
    }
    let first = (lo - 1e-9).ceil() as i32;
    let last = (hi + 1e-9).floor() as i32;
    let decades = last - first + 1;
    let in_range = |v: f64| v >= min * (1.0 - 1e-9) && v <= max * (1.0 + 1e-9);
    let (values, minor): (Vec<f64>, Vec<f64>) = if decades >= 2 {
        let every = (decades as usize).div_ceil(target).max(1) as i32;
        let major: Vec<f64> = (first..=last)
            .filter(|n| n.rem_euclid(every) == 0)
            .map(|n| 10f64.powi(n))
            .collect();
        let minor = if every == 1 {
            (first - 1..=last)
                .flat_map(|n| (2..10).map(move |m| f64::from(m) * 10f64.powi(n)))
                .filter(|&v| in_range(v))
                .collect()
        } else {
            (first..=last)
                .filter(|n| n.rem_euclid(every) != 0)
                .map(|n| 10f64.powi(n))
                .collect()
        };
        (major, minor)
    } else {
        let with = |mantissas: &[f64]| -> Vec<f64> {
            (first - 1..=last)
                .flat_map(|n| mantissas.iter().map(move |m| m * 10f64.powi(n)))
                .filter(|&v| in_range(v))
                .collect()
        };
        let coarse = with(&[1.0, 2.0, 5.0]);
        if coarse.len() >= 3 {
            (coarse, Vec::new())
        } else {
            let fine = with(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
            if fine.len() >= 2 {
                (fine, Vec::new())
            } else {
                let mut t = linear_ticks(min, max, target);
                t.major.retain(|tick| tick.value > 0.0);
                return t;
            }
        }
    };
    let plain = values.iter().all(|&v| (1e-3..1e4).contains(&v));
    let major = values
        .into_iter()
        .map(|value| Tick {
            value,
            label: if plain {
                format_fixed(value, decimals_for(value))
            } else {
                power_label(value)
            },
        })
        .collect();
    Ticks {
        major,
        minor,
        multiplier: None,
    }
}

/// Smallest number of decimals (≤ 12) that writes `v` exactly to 1e-6 relative.
fn decimals_for(v: f64) -> usize {
    let v = v.abs();
    if v == 0.0 {
        return 0;
    }
    (0..12)
        .find(|&d| {
            let scaled = v * 10f64.powi(d as i32);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0)
        })
        .unwrap_or(12)
}

/// `v` with `decimals` decimals, a typographic minus and no negative zero.
pub(crate) fn format_fixed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    let negative_zero = s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.');
    if negative_zero {
        s[1..].to_string()
    } else {
        s.replace('-', "\u{2212}")
    }
}

/// `10ⁿ` or `m×10ⁿ` for a log tick.
fn power_label(v: f64) -> String {
    let n = v.log10().floor() as i32;
    let mantissa = (v / 10f64.powi(n)).round() as i64;
    if mantissa == 1 {
        format!("10{}", superscript(n))
    } else {
        format!("{mantissa}×10{}", superscript(n))
    }
}

/// An integer in Unicode superscript digits.
pub(crate) fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(t: &Ticks) -> Vec<&str> {
        t.major.iter().map(|m| m.label.as_str()).collect()
    }

    #[test]
    fn nice_steps_give_about_the_target_count() {
        assert_eq!(nice_step(0.0, 10.0, 5), 2.0);
        assert_eq!(nice_step(0.0, 27.9, 6), 5.0);
        assert_eq!(nice_step(-80.0, 80.0, 5), 25.0);
        assert!((nice_step(0.0, 0.0031, 6) - 0.0005).abs() < 1e-18);
        assert_eq!(nice_step(0.0, 6e4, 6), 1e4);
        for (min, max) in [(0.0, 1.0), (-3.3, 7.1), (1e-7, 9e-7), (-2e5, 3e6)] {
            for target in 3..10 {
                let (values, _) = linear_values(min, max, target);
                assert!(values.len() + 1 >= target.min(4) && values.len() <= 2 * target + 1);
            }
        }
    }

    #[test]
    fn linear_ticks_cover_the_range_with_clean_labels() {
        let t = linear_ticks(-80.0, 80.0, 4);
        assert_eq!(labels(&t), ["\u{2212}50", "0", "50"].map(String::from));
        let t = linear_ticks(-1.0, 1.0, 5);
        assert_eq!(
            labels(&t),
            ["\u{2212}1.0", "\u{2212}0.5", "0.0", "0.5", "1.0"]
        );
        let t = linear_ticks(0.0, 27.9, 6);
        assert_eq!(labels(&t), ["0", "5", "10", "15", "20", "25"]);
        let t = linear_ticks(-0.12, 0.12, 5);
        assert!(labels(&t).contains(&"0.05"), "{:?}", labels(&t));
        assert!(t.multiplier.is_none());
        for m in &t.major {
            assert!((-0.12..=0.12).contains(&m.value));
        }
    }

    #[test]
    fn tiny_and_huge_values_get_a_common_factor() {
        let t = linear_ticks(0.0, 3.2e-5, 4);
        assert_eq!(t.multiplier.as_deref(), Some("×10⁻⁵"));
        assert_eq!(labels(&t), ["0", "1", "2", "3"]);
        let t = linear_ticks(-2.0e6, 2.0e6, 4);
        assert_eq!(t.multiplier.as_deref(), Some("×10⁶"));
        assert_eq!(labels(&t), ["\u{2212}2", "\u{2212}1", "0", "1", "2"]);
    }

    #[test]
    fn log_ticks_over_many_decades_skip_decades() {
        let t = log_ticks(1e-9, 1e-1, 5);
        let l = labels(&t);
        assert!(l.len() >= 3 && l.len() <= 6, "{l:?}");
        assert!(l.iter().all(|s| s.starts_with("10")), "{l:?}");
        assert!(!t.minor.is_empty());
        let t = log_ticks(1e-3, 10.0, 8);
        assert_eq!(labels(&t), ["0.001", "0.01", "0.1", "1", "10"]);
        assert_eq!(t.minor.len(), 4 * 8);
    }

    #[test]
    fn narrow_log_axes_fall_back_to_mantissas() {
        let t = log_ticks(0.3, 4.0, 5);
        assert_eq!(labels(&t), ["0.5", "1", "2"]);
        let t = log_ticks(2.1e-7, 2.9e-7, 5);
        assert!(t.major.len() >= 2, "{:?}", t.major);
        assert!(t.major.iter().all(|m| m.value > 0.0));
    }

    #[test]
    fn fractions_map_the_ends_to_zero_and_one() {
        let a = Axis::enclosing(Scale::Log10, 1e-9, 1e-1, 0.0);
        assert!((a.fraction(1e-9)).abs() < 1e-12);
        assert!((a.fraction(1e-5) - 0.5).abs() < 1e-12);
        let a = Axis::enclosing(Scale::Linear, -1.0, 3.0, 0.05);
        assert!((a.min + 1.2).abs() < 1e-12 && (a.max - 3.2).abs() < 1e-12);
        assert!((a.fraction(1.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn degenerate_ranges_are_widened() {
        let a = Axis::enclosing(Scale::Linear, 0.0, 0.0, 0.0);
        assert_eq!((a.min, a.max), (-1.0, 1.0));
        let a = Axis::enclosing(Scale::Linear, 5.0, 5.0, 0.0);
        assert!(a.min < 5.0 && a.max > 5.0);
        let a = Axis::enclosing(Scale::Log10, 1e-3, 1e-3, 0.0);
        assert!(a.min < 1e-3 && a.max > 1e-3 && a.min > 0.0);
    }

    #[test]
    fn unresolvable_or_overflowing_spans_get_no_ticks_instead_of_millions() {
        assert!(linear_ticks(1.0, 1.0 + 4e-16, 5).major.len() <= 1000);
        assert!(linear_ticks(-f64::MAX, f64::MAX, 5).major.len() <= 1000);
        assert!(log_ticks(1e-300, 1e300, 5).major.len() <= 10);
        assert!(log_ticks(0.0, 1.0, 5).major.is_empty());
    }

    #[test]
    fn formatting_has_no_negative_zero() {
        assert_eq!(format_fixed(-0.0001, 2), "0.00");
        assert_eq!(format_fixed(-1.5, 1), "\u{2212}1.5");
        assert_eq!(superscript(-12), "⁻¹²");
        assert_eq!(power_label(2e-9), "2×10⁻⁹");
    }
}
