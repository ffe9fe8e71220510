//! `flextraj report`: the figures of the paper (Figs. 5–10) and a self-contained HTML report
//! from a folder written by `plan`, `optimize`, `simulate` or `compare`. The folder is read and
//! the report built by [`flextraj::report`]; this command parses its arguments, writes the
//! figures and the page through [`flextraj::io`] and prints what it wrote.

use anyhow::Context;
use flextraj::io::{ensure_dir, write_atomic, FolderKind, OutputFolder};
use flextraj::report::{build, Contents};
use flextraj::scenario::Scenario;
use std::path::PathBuf;

/// Image formats written for each figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// PNG only.
    Png,
    /// SVG only.
    Svg,
    /// Both PNG and SVG.
    Both,
}

/// Arguments of `flextraj report`.
#[derive(clap::Args)]
#[command(after_help = "\
Reads a folder written by `flextraj plan`, `optimize`, `simulate` or `compare`. Writes into --out
(DIR by default):
  figures/<name>.png and/or .svg   joint-angles-<base>-base, tracking-error (simulate, compare),
                                   motor-torques, joint-speeds, base-wrench (controlled base),
                                   profile, spectrum, bodies (start and end poses)
  report.html                      scenario, results, binding constraints, a 3D view of the
                                   motion and every figure, in one file that refers to no other
                                   resource.")]
pub struct Args {
    /// Folder written by plan, optimize, simulate or compare.
    pub dir: PathBuf,
    /// Scenario file (TOML) the folder was made from; by default the folder's own copy
    /// (DIR/scenario.toml), or the built-in case study for a folder without one.
    pub scenario: Option<PathBuf>,
    /// Output folder (created if needed); DIR when omitted.
    #[arg(long, value_name = "DIR2")]
    pub out: Option<PathBuf>,
    /// Image formats of the figure files.
    #[arg(long, value_enum, default_value_t = Format::Both)]
    pub format: Format,
}

/// Runs `flextraj report`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let own = flextraj::io::provenance::read(&args.dir)?;
    let scenario = match (own, &args.scenario) {
        (Some(own), None) => own,
        (None, path) => Scenario::load(path.as_deref())?,
        (Some(own), Some(path)) => {
            // A folder that records its scenario is reported with that one: another would
            // draw its figures against limits and joints it was not made with.
            let given = Scenario::load(Some(path))?;
            if !flextraj::io::provenance::same_scenario(&given, &own) {
                anyhow::bail!(
                    "'{}' was made from scenario '{}' (its {}), not from '{}' ({}): leave the \
                     scenario out to use the folder's own",
                    args.dir.display(),
                    own.name,
                    flextraj::io::SCENARIO_FILE,
                    given.name,
                    path.display()
                );
            }
            given
        }
    };
    let contents = Contents::read(&args.dir, scenario.base_mode)?;
    contents.check_scenario(&args.dir, &scenario)?;
    let (report, figs) = build(&contents, &scenario)?;
    let out = args.out.unwrap_or_else(|| args.dir.clone());
    let figures_dir = out.join("figures");
    ensure_dir(&out)?;
    // The figures are written as one folder, swapped in whole; then the page that shows them.
    let folder = OutputFolder::begin(&figures_dir, FolderKind::Figures, &[])?;
    for f in &figs {
        if matches!(args.format, Format::Png | Format::Both) {
            let bytes = flextraj::plot::to_png_bytes(&f.figure)
                .with_context(|| format!("figure '{}'", f.stem))?;
            folder.file(&format!("{}.png", f.stem), &bytes)?;
        }
        if matches!(args.format, Format::Svg | Format::Both) {
            let svg = flextraj::plot::to_svg_string(&f.figure)
                .with_context(|| format!("figure '{}'", f.stem))?;
            folder.file(&format!("{}.svg", f.stem), svg.as_bytes())?;
        }
    }
    let html = report.to_html().context("report.html")?;
    folder.commit()?;
    write_atomic(&out.join("report.html"), html.as_bytes())?;
    eprintln!(
        "report: {} figures ({}) -> {}, report -> {}",
        figs.len(),
        figs.iter()
            .map(|f| f.stem.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        figures_dir.display(),
        out.join("report.html").display()
    );
    Ok(())
}
