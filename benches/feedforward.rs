//! Cost of the feedforward on the built-in case study at η0, 400 Hz, per base mode: what
//! depends on the path only (fitting the rigid-body terms, once per path), the whole sampled
//! plan (about 11 000 samples) beside the sampling loop it replaced, the feedforward at one
//! instant (the optimisers' kernel), and the continuous-time peak search (once per optimiser
//! candidate).

#[path = "../tests/common/reference_plan.rs"]
mod reference_plan;

use criterion::{criterion_group, criterion_main, Criterion};
use flextraj::feedforward::Feedforward;
use flextraj::plan::{peaks, sample, PeakScratch};
use flextraj::profile::Profile;
use flextraj::scenario::{BaseMode, Scenario};
use std::hint::black_box;

fn feedforward(c: &mut Criterion) {
    let s = Scenario::load(None).expect("built-in scenario");
    let profile = Profile::recursive(s.eta, 1.0).expect("η0");
    for mode in [BaseMode::Fixed, BaseMode::Controlled, BaseMode::Free] {
        let mut g = c.benchmark_group(format!("feedforward/{mode}"));
        g.bench_function("fit path terms (once per path)", |b| {
            b.iter(|| Feedforward::new(black_box(&s.model), &s.path, mode).unwrap())
        });
        let ff = Feedforward::new(&s.model, &s.path, mode).unwrap();
        g.bench_function("sample plan at 400 Hz", |b| {
            b.iter(|| sample(black_box(&ff), &profile, 400.0).unwrap())
        });
        // The sampling loop as it was before (tests/common/reference_plan.rs), on the same
        // feedforward: the gain of the loop itself, beside the one above.
        g.bench_function("sample plan at 400 Hz, previous loop", |b| {
            b.iter(|| reference_plan::reference(black_box(&ff), &profile, 400.0))
        });
        let (mut scratch, mut at) = (ff.scratch(), flextraj::feedforward::Instant::new(ff.dof()));
        let lam = profile.eval(0.4 * profile.duration());
        g.bench_function("feedforward at one instant", |b| {
            b.iter(|| {
                ff.eval(black_box(&lam), &mut scratch, &mut at);
                at.tau_m[0]
            })
        });
        let mut ps = PeakScratch::new(&ff);
        g.bench_function("continuous-time peaks", |b| {
            b.iter(|| peaks(black_box(&ff), &profile, &mut ps))
        });
        g.finish();
    }
}

criterion_group!(benches, feedforward);
criterion_main!(benches);
