//! The clearance figure: the smallest distance of each group of checked pairs against t, with
//! the group's clearance, the closest pair of each group named.
//!
//! A group is the checked pairs of one kind (base–payload, base–arm, payload–arm, arm–arm, and
//! a keep-out against the rest) that share one clearance, so that a pair given its own
//! clearance in `[geometry] pairs` is drawn against its own line. The distances are those of
//! the geometry's queries at the plan's samples (at most [`INSTANTS`] of them, evenly spaced),
//! not the certified minimum of `summary.json`, which the caption quotes.

use super::PlanData;
use crate::geometry::{BodyKind, Geometry};
use crate::scenario::Scenario;
use crate::Error;
use flextraj_plot::color::{self, Color};
use flextraj_plot::{Figure, Panel, RefLine, Series};

/// Most instants at which the distances are drawn.
pub const INSTANTS: usize = 600;

fn kind_name(kind: BodyKind) -> &'static str {
    match kind {
        BodyKind::Base => "base",
        BodyKind::Link => "arm",
        BodyKind::Payload => "payload",
        BodyKind::KeepOut => "keep-out",
    }
}

/// One group of pairs: its label, its clearance and the pairs' indices.
struct Group {
    label: String,
    clearance: f64,
    pairs: Vec<usize>,
}

fn groups(g: &Geometry) -> Vec<Group> {
    let mut out: Vec<Group> = Vec::new();
    for (k, p) in g.pairs().iter().enumerate() {
        if !p.check {
            continue;
        }
        let (a, b) = (&g.bodies()[p.a], &g.bodies()[p.b]);
        let label = format!("{}–{}", kind_name(a.kind), kind_name(b.kind));
        match out
            .iter_mut()
            .find(|x| x.label == label && x.clearance == p.clearance)
        {
            Some(x) => x.pairs.push(k),
            None => out.push(Group {
                label,
                clearance: p.clearance,
                pairs: vec![k],
            }),
        }
    }
    // A kind with more than one clearance: name the pairs' clearance in each label.
    let labels: Vec<String> = out.iter().map(|x| x.label.clone()).collect();
    for x in &mut out {
        if labels.iter().filter(|l| **l == x.label).count() > 1 {
            x.label = format!("{} ({} m)", x.label, x.clearance);
        }
    }
    out
}

/// The figure for `plan` (`None` when the scenario checks no pair).
pub fn clearance_figure(plan: &PlanData, scenario: &Scenario) -> Result<Option<Figure>, Error> {
    let g = &scenario.geometry;
    let groups = groups(g);
    if groups.is_empty() || plan.t.is_empty() {
        return Ok(None);
    }
    let n = plan.t.len();
    let step = n.div_ceil(INSTANTS).max(1);
    let mut index: Vec<usize> = (0..n).step_by(step).collect();
    if index.last() != Some(&(n - 1)) {
        index.push(n - 1);
    }
    let mut ws = g.distance_workspace();
    let mut d = vec![0.0; g.pairs().len()];
    let t: Vec<f64> = index.iter().map(|&k| plan.t[k]).collect();
    let mut series = vec![Vec::with_capacity(index.len()); groups.len()];
    // Per group, the closest pair seen: (distance, pair, t).
    let mut closest = vec![(f64::INFINITY, 0usize, 0.0); groups.len()];
    for &k in &index {
        let q = plan.configuration(k);
        g.pair_distances(&q, &mut ws, &mut d)
            .map_err(|e| Error::Usage(format!("clearance figure: {e}")))?;
        for (gi, group) in groups.iter().enumerate() {
            let (m, at) = group
                .pairs
                .iter()
                .map(|&p| (d[p], p))
                .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
            series[gi].push(m);
            if m < closest[gi].0 {
                closest[gi] = (m, at, plan.t[k]);
            }
        }
    }
    let columns = if groups.len() > 1 { 2 } else { 1 };
    let rows = groups.len().div_ceil(columns) as u32;
    let mut figure = Figure::new(
        "Smallest distance of each group of checked pairs",
        if columns == 2 { 1400 } else { 900 },
        120 + 300 * rows,
    )
    .columns(columns);
    for (gi, group) in groups.iter().enumerate() {
        let (m, p, at) = closest[gi];
        let pair = &g.pairs()[p];
        let colour: Color = color::palette(gi);
        figure = figure.panel(
            Panel::new(format!(
                "{}: closest {}–{}, {:.3} m at {:.2} s",
                group.label,
                g.bodies()[pair.a].name,
                g.bodies()[pair.b].name,
                m,
                at
            ))
            .labels("t [s]", "distance [m]")
            .series(
                Series::line(
                    "smallest distance",
                    t.clone(),
                    std::mem::take(&mut series[gi]),
                )
                .color(colour),
            )
            .hline(RefLine::new(
                format!("clearance {} m", group.clearance),
                vec![group.clearance],
                color::LIMIT_RED,
            )),
        );
    }
    Ok(Some(figure))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_split_a_kind_by_clearance_and_skip_unchecked_pairs() {
        let sc = Scenario::load(None).unwrap();
        let g = &sc.geometry;
        let gs = groups(g);
        let checked = g.pairs().iter().filter(|p| p.check).count();
        assert_eq!(gs.iter().map(|x| x.pairs.len()).sum::<usize>(), checked);
        for x in &gs {
            for &k in &x.pairs {
                assert_eq!(g.pairs()[k].clearance, x.clearance, "{}", x.label);
            }
        }
    }
}
