//! The figures of a path-optimiser folder: the joint paths before and after (q against λ, the
//! fixed path the search started from and the optimised one), and both time laws (λ and λ̇
//! against t).

use super::{PlanData, ReportFigure};
use crate::path::{Jet, Path};
use crate::scenario::Scenario;
use crate::Error;
use flextraj_plot::color;
use flextraj_plot::{Figure, Panel, Series};

/// Points per curve against λ.
const LAMBDA_POINTS: usize = 401;
/// Points per curve against t.
const TIME_POINTS: usize = 801;

/// The two figures, when `plan` is a path optimiser's result (`None` otherwise): the scenario
/// is the folder's, whose path is the optimised one.
pub(super) fn path_figures(
    plan: &PlanData,
    scenario: &Scenario,
) -> Result<Option<[ReportFigure; 2]>, Error> {
    let Some(change) = &plan.path_change else {
        return Ok(None);
    };
    let n = plan.joints.len();
    if change.start.dof() != n || scenario.path.dof() != n {
        return Err(Error::Usage(format!(
            "path figures: the start path has {} joints and the scenario's {}, the plan {n}",
            change.start.dof(),
            scenario.path.dof()
        )));
    }
    let lambda: Vec<f64> = (0..LAMBDA_POINTS)
        .map(|k| k as f64 / (LAMBDA_POINTS - 1) as f64)
        .collect();
    let sample = |path: &dyn Path| -> Vec<Vec<f64>> {
        let mut jet = Jet::new(n);
        let mut out = vec![Vec::with_capacity(LAMBDA_POINTS); n];
        for &l in &lambda {
            path.eval(l, &mut jet);
            for (j, q) in jet.order(0).iter().enumerate() {
                out[j].push(*q);
            }
        }
        out
    };
    let (before, after) = (sample(&change.start), sample(&scenario.path));
    let rows = n.div_ceil(2) as u32;
    let mut paths = Figure::new(
        "Joint paths: the fixed path the search started from, and the optimised one",
        1400,
        120 + 240 * rows,
    )
    .columns(2);
    for j in 0..n {
        paths = paths.panel(
            Panel::new(plan.joints[j].clone())
                .labels("λ", "q [rad]")
                .series(
                    Series::dashed("fixed path", lambda.clone(), before[j].clone())
                        .color(color::palette(7)),
                )
                .series(
                    Series::line("optimised path", lambda.clone(), after[j].clone())
                        .color(color::palette(0)),
                ),
        );
    }
    let law = |p: &flextraj_profile::Profile| -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let d = p.duration();
        let t: Vec<f64> = (0..TIME_POINTS)
            .map(|k| d * k as f64 / (TIME_POINTS - 1) as f64)
            .collect();
        let (mut l, mut ld) = (Vec::with_capacity(t.len()), Vec::with_capacity(t.len()));
        for &tk in &t {
            let s = p.eval(tk);
            l.push(s[0]);
            ld.push(s[1]);
        }
        (t, l, ld)
    };
    let (t0, l0, ld0) = law(&change.fixed_law);
    let (t1, l1, ld1) = law(&plan.profile);
    let fixed = format!("fixed path, T_f = {:.4} s", change.fixed_law.duration());
    let optimised = format!("optimised path, T_f = {:.4} s", plan.profile.duration());
    let laws = Figure::new("Time laws along the two paths", 1100, 720)
        .panel(
            Panel::new("λ(t)")
                .labels("t [s]", "λ")
                .series(Series::dashed(fixed.clone(), t0.clone(), l0).color(color::palette(7)))
                .series(Series::line(optimised.clone(), t1.clone(), l1).color(color::palette(0))),
        )
        .panel(
            Panel::new("λ̇(t)")
                .labels("t [s]", "λ̇ [1/s]")
                .series(Series::dashed(fixed, t0, ld0).color(color::palette(7)))
                .series(Series::line(optimised, t1, ld1).color(color::palette(0))),
        );
    Ok(Some([
        ReportFigure {
            stem: "path-shape".into(),
            figure: paths,
            caption: "Each joint's angle against the path parameter λ: the fixed path the \
                      optimiser started from (dashed; a line between the end configurations \
                      for the shipped cases) and the optimised B-spline path (solid), both \
                      between the same ends."
                .into(),
        },
        ReportFigure {
            stem: "time-laws".into(),
            figure: laws,
            caption: "The free-form time laws λ(t) and their speeds λ̇(t): along the fixed path \
                      (its optimum, the search's start, dashed) and along the optimised path \
                      (solid)."
                .into(),
        },
    ]))
}
