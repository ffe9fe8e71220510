//! The crate's own rasteriser against its SVG rasterised by resvg (tiny-skia, text shaped from
//! the embedded DejaVu Sans through a font database holding only that face), side by side on
//! every ready-made figure: the measurement behind "Why this renderer" in the crate docs.
//!
//! ```text
//! cargo bench -p flextraj-plot --features resvg-comparison --bench renderers -- \
//!     --warm-up-time 1 --measurement-time 3
//! ```
//!
//! With `RENDERERS_OUT=DIR` set, both PNGs of every figure are first written into `DIR`
//! (`NAME.own.png`, `NAME.resvg.png`) to compare by eye.

use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use flextraj_plot::Figure;
use resvg::{tiny_skia, usvg};

#[path = "../tests/common/mod.rs"]
mod common;

/// usvg options whose only font is the embedded one (no system fonts).
fn options() -> usvg::Options<'static> {
    let mut fonts = usvg::fontdb::Database::new();
    fonts.load_font_data(flextraj_plot::DEJAVU_SANS.to_vec());
    usvg::Options {
        font_family: "DejaVu Sans".into(),
        fontdb: Arc::new(fonts),
        ..usvg::Options::default()
    }
}

/// The figure as SVG, parsed and rasterised by resvg, encoded as PNG: the whole path a switch
/// would take, against [`flextraj_plot::to_png_bytes`].
fn via_resvg(figure: &Figure, options: &usvg::Options) -> Vec<u8> {
    let svg = flextraj_plot::to_svg_string(figure).expect("figure renders");
    let tree = usvg::Tree::from_str(&svg, options).expect("own SVG parses");
    let mut pixmap = tiny_skia::Pixmap::new(figure.width, figure.height).expect("nonzero size");
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    pixmap.encode_png().expect("PNG encodes")
}

fn renderers(c: &mut Criterion) {
    let case = common::CaseStudy::new();
    let options = options();
    let figures = case.figures();
    if let Ok(dir) = std::env::var("RENDERERS_OUT") {
        let dir = std::path::Path::new(&dir);
        for (stem, figure) in &figures {
            let own = flextraj_plot::to_png_bytes(figure).expect("figure renders");
            std::fs::write(dir.join(format!("{stem}.own.png")), own).expect("writable folder");
            let other = via_resvg(figure, &options);
            std::fs::write(dir.join(format!("{stem}.resvg.png")), other).expect("writable folder");
        }
    }
    for (stem, figure) in &figures {
        let mut g = c.benchmark_group(*stem);
        g.bench_function("own rasteriser", |b| {
            b.iter(|| flextraj_plot::to_png_bytes(figure).expect("figure renders"))
        });
        g.bench_function("SVG + resvg", |b| b.iter(|| via_resvg(figure, &options)));
        g.finish();
    }
}

criterion_group!(benches, renderers);
criterion_main!(benches);
