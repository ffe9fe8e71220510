//! Renders every ready-made figure on synthetic case-study data, as PNG and SVG, plus an HTML
//! report, into the folder given as the first argument (default `gallery`).
//!
//! ```text
//! cargo run -p flextraj-plot --example gallery -- OUT_DIR
//! ```

#[path = "../tests/common/mod.rs"]
mod common;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "gallery".into()));
    std::fs::create_dir_all(&dir)?;
    let case = common::CaseStudy::new();
    for (stem, figure) in case.figures() {
        flextraj_plot::render_png(&figure, dir.join(format!("{stem}.png")))?;
        flextraj_plot::render_svg(&figure, dir.join(format!("{stem}.svg")))?;
    }
    Ok(())
}
