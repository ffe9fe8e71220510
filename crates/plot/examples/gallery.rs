//! Renders every ready-made figure on synthetic case-study data, as PNG and SVG, plus an HTML
//! report, into the folder given as the first argument (default `gallery`).
//!
//! ```text
//! cargo run -p flextraj-plot --example gallery -- OUT_DIR
//! ```

use flextraj_plot::{Report, Table};

#[path = "../tests/common/mod.rs"]
mod common;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "gallery".into()));
    std::fs::create_dir_all(&dir)?;
    let case = common::CaseStudy::new();
    let mut report =
        Report::new("flextraj-plot gallery: synthetic case-study data")
            .section("Scenario")
            .key_values([
                ("arm", "Baxter left arm, 7 joints"),
                ("base", "free-floating"),
                ("η", "[0.04, 0.05, 0.02, 0.3]"),
                ("T_{f}", "27.9 s"),
            ])
            .section("Results")
            .table(
                Table::new("Final times", ["case", "T_{f} [s]", "change"])
                    .row(["initial guess η_{0}", "27.9", "—"])
                    .row(["τ_{m} limits", "12.2", "−56 %"]),
            )
            .section("Binding constraints")
            .table(
                Table::new("Binding constraints", ["constraint", "peak", "limit"])
                    .emphasized_row(["τ_{m}, left_w0", "50.0 N·m", "50 N·m"]),
            )
            .section("Figures");
    for (stem, figure) in case.figures() {
        std::fs::write(
            dir.join(format!("{stem}.png")),
            flextraj_plot::to_png_bytes(&figure)?,
        )?;
        std::fs::write(
            dir.join(format!("{stem}.svg")),
            flextraj_plot::to_svg_string(&figure)?,
        )?;
        report = report.figure(figure, stem);
    }
    std::fs::write(dir.join("report.html"), report.to_html()?)?;
    Ok(())
}
