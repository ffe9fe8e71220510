//! Rendering cost of the largest ready-made figure (7 joint panels, 3 series of 14 401
//! samples each) to PNG and to SVG.
//!
//! ```text
//! cargo bench -p flextraj-plot -- --warm-up-time 1 --measurement-time 3
//! ```

use criterion::{criterion_group, criterion_main, Criterion};

#[path = "../tests/common/mod.rs"]
mod common;

fn render(c: &mut Criterion) {
    let case = common::CaseStudy::new();
    let figures = case.figures();
    let (_, joint_angles) = &figures[0];
    c.bench_function("joint_angles to PNG", |b| {
        b.iter(|| flextraj_plot::to_png_bytes(joint_angles).unwrap())
    });
    c.bench_function("joint_angles to SVG", |b| {
        b.iter(|| flextraj_plot::to_svg_string(joint_angles).unwrap())
    });
}

criterion_group!(benches, render);
criterion_main!(benches);
