//! Plane geometry in image coordinates (pixels, x to the right, y downwards): rectangles,
//! segment clipping, min/max decimation of dense series and dash patterns.

/// A point in image coordinates, pixels.
pub(crate) type Pt = (f64, f64);

/// An axis-aligned rectangle `[x0, x1] × [y0, y1]`, pixels, `x0 ≤ x1`, `y0 ≤ y1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl Rect {
    pub fn new(x0: f64, y0: f64, x1: f64, y1: f64) -> Self {
        Self { x0, y0, x1, y1 }
    }
    pub fn width(&self) -> f64 {
        self.x1 - self.x0
    }
    pub fn height(&self) -> f64 {
        self.y1 - self.y0
    }
    pub fn contains(&self, p: Pt) -> bool {
        p.0 >= self.x0 && p.0 <= self.x1 && p.1 >= self.y0 && p.1 <= self.y1
    }
    /// The rectangle grown by `d` on every side (shrunk when `d < 0`).
    pub fn inflate(&self, d: f64) -> Self {
        Self::new(self.x0 - d, self.y0 - d, self.x1 + d, self.y1 + d)
    }
}

/// The part of segment `a → b` inside `r` (Liang–Barsky), or `None` if it misses `r`.
pub(crate) fn clip_segment(a: Pt, b: Pt, r: &Rect) -> Option<(Pt, Pt)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    for (p, q) in [
        (-dx, a.0 - r.x0),
        (dx, r.x1 - a.0),
        (-dy, a.1 - r.y0),
        (dy, r.y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// Splits the polyline `points` into its pieces inside `r`, appended to `out`.
pub(crate) fn clip_polyline(points: &[Pt], r: &Rect, out: &mut Vec<Vec<Pt>>) {
    if points.len() == 1 {
        if r.contains(points[0]) {
            out.push(vec![points[0]]);
        }
        return;
    }
    let mut piece: Vec<Pt> = Vec::new();
    for w in points.windows(2) {
        match clip_segment(w[0], w[1], r) {
            Some((a, b)) => {
                if piece.last() != Some(&a) {
                    if piece.len() > 1 {
                        out.push(std::mem::take(&mut piece));
                    }
                    piece.clear();
                    piece.push(a);
                }
                piece.push(b);
                if b != w[1] {
                    out.push(std::mem::take(&mut piece));
                }
            }
            None => {
                if piece.len() > 1 {
                    out.push(std::mem::take(&mut piece));
                }
                piece.clear();
            }
        }
    }
    if piece.len() > 1 {
        out.push(piece);
    }
}

/// Min/max decimation of a polyline whose x never decreases: within each pixel column
/// `⌊x⌋` of more than four points, only the first, lowest, highest and last points are kept, in
/// their original order. The drawn envelope is unchanged to within a pixel, and a line of
/// `n` points costs at most `4 × width` vertices. `out` is cleared first.
pub(crate) fn decimate(points: &[Pt], out: &mut Vec<Pt>) {
    out.clear();
    let mut start = 0;
    while start < points.len() {
        let column = points[start].0.floor();
        let mut end = start + 1;
        while end < points.len() && points[end].0.floor() == column {
            end += 1;
        }
        let group = &points[start..end];
        if group.len() <= 4 {
            out.extend_from_slice(group);
        } else {
            let (mut lo, mut hi) = (0, 0);
            for (i, p) in group.iter().enumerate() {
                if p.1 < group[lo].1 {
                    lo = i;
                }
                if p.1 > group[hi].1 {
                    hi = i;
                }
            }
            let mut keep = [0, lo.min(hi), lo.max(hi), group.len() - 1];
            keep.sort_unstable();
            let mut previous = usize::MAX;
            for k in keep {
                if k != previous {
                    out.push(group[k]);
                    previous = k;
                }
            }
        }
        start = end;
    }
}

/// True if the x coordinates of `points` never decrease.
pub(crate) fn x_monotone(points: &[Pt]) -> bool {
    points.windows(2).all(|w| w[1].0 >= w[0].0)
}

/// Calls `emit` with each dash of the polyline for the pattern `on`, `off` (pixels along the
/// line), the pattern starting afresh at the first point. `scratch` holds the current dash.
pub(crate) fn dashes(
    points: &[Pt],
    on: f64,
    off: f64,
    scratch: &mut Vec<Pt>,
    mut emit: impl FnMut(&[Pt]),
) {
    scratch.clear();
    let Some(&first) = points.first() else {
        return;
    };
    let mut drawing = true;
    let mut left = on; // length left in the current dash or gap
    scratch.push(first);
    for w in points.windows(2) {
        let (mut a, b) = (w[0], w[1]);
        let mut length = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        while length > left {
            let t = left / length;
            let p = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            if drawing {
                scratch.push(p);
                emit(scratch);
                scratch.clear();
            } else {
                scratch.push(p);
            }
            length -= left;
            a = p;
            drawing = !drawing;
            left = if drawing { on } else { off };
        }
        left -= length;
        if drawing {
            scratch.push(b);
        } else {
            scratch.clear();
            scratch.push(b);
        }
    }
    if drawing && scratch.len() > 1 {
        emit(scratch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: Rect = Rect {
        x0: 0.0,
        y0: 0.0,
        x1: 10.0,
        y1: 10.0,
    };

    #[test]
    fn clipping_keeps_inside_cuts_crossing_and_drops_outside() {
        assert_eq!(
            clip_segment((1.0, 1.0), (2.0, 2.0), &R),
            Some(((1.0, 1.0), (2.0, 2.0)))
        );
        assert_eq!(
            clip_segment((-5.0, 5.0), (15.0, 5.0), &R),
            Some(((0.0, 5.0), (10.0, 5.0)))
        );
        assert_eq!(clip_segment((-5.0, -1.0), (15.0, -1.0), &R), None);
        assert_eq!(clip_segment((11.0, 0.0), (20.0, 9.0), &R), None);
    }

    #[test]
    fn a_polyline_leaving_and_reentering_splits_in_two() {
        let line = [(1.0, 5.0), (5.0, 15.0), (9.0, 5.0)];
        let mut out = Vec::new();
        clip_polyline(&line, &R, &mut out);
        assert_eq!(out.len(), 2);
        assert_eq!(out[0], vec![(1.0, 5.0), (3.0, 10.0)]);
        assert_eq!(out[1], vec![(7.0, 10.0), (9.0, 5.0)]);
        for piece in &out {
            assert!(piece.iter().all(|&p| R.contains(p)));
        }
    }

    #[test]
    fn decimation_keeps_each_column_extremes_in_order() {
        // 1000 points of a sine sweep over 10 pixel columns.
        let points: Vec<Pt> = (0..1000)
            .map(|k| {
                let x = k as f64 / 100.0;
                (x, (x * 37.0).sin() * 5.0)
            })
            .collect();
        let mut out = Vec::new();
        decimate(&points, &mut out);
        assert!(out.len() <= 40, "{}", out.len());
        assert!(x_monotone(&out));
        for column in 0..10 {
            let in_col = |p: &&Pt| p.0.floor() == column as f64;
            let original: Vec<&Pt> = points.iter().filter(in_col).collect();
            let kept: Vec<&Pt> = out.iter().filter(in_col).collect();
            let min = |v: &[&Pt]| v.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            let max = |v: &[&Pt]| v.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
            assert_eq!(min(&original), min(&kept));
            assert_eq!(max(&original), max(&kept));
            assert_eq!(original.first(), kept.first());
            assert_eq!(original.last(), kept.last());
        }
    }

    #[test]
    fn dashes_alternate_with_the_pattern_lengths() {
        let line = [(0.0, 0.0), (25.0, 0.0)];
        let mut scratch = Vec::new();
        let mut got = Vec::new();
        dashes(&line, 6.0, 4.0, &mut scratch, |d| got.push(d.to_vec()));
        // Dashes on [0,6], [10,16], [20,25].
        assert_eq!(got.len(), 3);
        assert_eq!(got[0], vec![(0.0, 0.0), (6.0, 0.0)]);
        assert_eq!(got[1], vec![(10.0, 0.0), (16.0, 0.0)]);
        assert_eq!(got[2], vec![(20.0, 0.0), (25.0, 0.0)]);
    }

    #[test]
    fn dashes_follow_corners() {
        let line = [(0.0, 0.0), (3.0, 0.0), (3.0, 10.0)];
        let mut scratch = Vec::new();
        let mut got = Vec::new();
        dashes(&line, 5.0, 5.0, &mut scratch, |d| got.push(d.to_vec()));
        assert_eq!(got[0], vec![(0.0, 0.0), (3.0, 0.0), (3.0, 2.0)]);
        assert_eq!(got[1], vec![(3.0, 7.0), (3.0, 10.0)]);
    }
}
