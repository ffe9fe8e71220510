//! `flextraj testbed`, `flextraj identify` and `flextraj multisine`: the single flexible-joint
//! testbed of the paper's sections 5.2 and 6.2.
//!
//! - `multisine` designs the identification command (CSV `t,q_m`) and can also write a virtual
//!   measurement of it through a plant (CSV `t,q_m,q`).
//! - `identify` reads a record (CSV with columns `t`, `q_m`, `q`), prints the fitted G(s), its
//!   natural frequency and damping and the fit's quality; `--bode-csv` writes the measured and
//!   fitted frequency response and `--plot FILE.png|svg` draws the Bode diagram.
//! - `testbed` runs the virtual experiment of a scenario (default: the paper's, as in
//!   `scenarios/testbed.toml`) and prints the virtual Table 3; `--out DIR` writes `table3.csv`,
//!   `moves.csv`, `spectrum.csv` and `spectrum.png` (the moves' spectra against the mode, the
//!   paper's Figure 10), `trace_<T>s.csv` and `summary.json` (written by
//!   `flextraj::io::testbed`); `--mismatch-grid` adds the inverted/naive RMSE ratio over a grid
//!   of ω_n and ζ factors (`mismatch_grid.csv`, `mismatch_grid.png`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use flextraj::io::testbed::{read_scenario, write_testbed_folder};
use flextraj::study::{
    self, IdentifyOptions, IdentifyOutcome, MultisineOutcome, VirtualMeasurement,
};
use flextraj::testbed::{
    mismatch_grid, run_testbed, Coefficients, FitRecord, GridPoint, MismatchGrid, MultisineDesign,
    Scenario, SecondOrder, TestbedReport,
};

/// The paper's Table 3: mean RMSE and STD (rad) for 10 s naive, 10 s inverted, 20 s naive,
/// 20 s inverted.
const PAPER_TABLE_3: [[f64; 4]; 2] = [[0.308, 0.242, 0.107, 0.082], [0.03, 0.02, 0.01, 0.003]];

/// The testbed subcommands, flattened into the top-level command list.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Virtual air-bearing testbed: naive vs inverted command, the paper's Table 3.
    Testbed(TestbedArgs),
    /// Identify G(s) = q/q_m from a multisine record (CSV with columns t, q_m, q).
    Identify(IdentifyArgs),
    /// Design a Schroeder-phased multisine identification command (CSV t,q_m).
    Multisine(MultisineArgs),
}

/// Arguments of `flextraj testbed`.
#[derive(clap::Args)]
pub struct TestbedArgs {
    /// Scenario file (TOML, the format of scenarios/testbed.toml); default: the paper's experiment.
    pub scenario: Option<PathBuf>,
    /// Folder for table3.csv, moves.csv, spectrum.csv, spectrum.png, `trace_<T>s.csv` and
    /// summary.json.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the report as JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also run the scenario over a grid of true/model ω_n and ζ factors and print the
    /// inverted/naive RMSE ratio of each move; with --out, write mismatch_grid.csv and
    /// mismatch_grid.png.
    #[arg(long)]
    pub mismatch_grid: bool,
    /// ω_n factors of the grid (comma-separated); default 0.5, 0.55, …, 1.5.
    #[arg(long, value_delimiter = ',', requires = "mismatch_grid")]
    pub omega_factors: Option<Vec<f64>>,
    /// ζ factors of the grid (comma-separated); default 0.25, 0.5, 1, 2, 4.
    #[arg(long, value_delimiter = ',', requires = "mismatch_grid")]
    pub zeta_factors: Option<Vec<f64>>,
}

/// Arguments of `flextraj identify`.
#[derive(clap::Args)]
pub struct IdentifyArgs {
    /// Record: CSV with a header naming columns t (s), q_m (rad) and q (rad), uniformly sampled.
    pub data: PathBuf,
    /// Use only lines in this band, LO,HI in Hz.
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true)]
    pub band: Option<[f64; 2]>,
    /// Excitation period in seconds (default: found from the command's exact periodicity).
    #[arg(long, allow_hyphen_values = true)]
    pub period: Option<f64>,
    /// Leading periods discarded as start-up transient.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    pub discard: usize,
    /// Fit a left-half-plane zero too: G = (b1 s + ω²)/(s² + 2ζω s + ω²), b1 ≥ 0.
    #[arg(long)]
    pub zero: bool,
    /// The command was not zero-order held (skip the hold correction).
    #[arg(long)]
    pub no_hold: bool,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write the Bode data (measured and fitted, per line) to this CSV file.
    #[arg(long)]
    pub bode_csv: Option<PathBuf>,
    /// Draw the Bode diagram (fitted model and measured lines) to this PNG or SVG file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Arguments of `flextraj multisine`.
#[derive(clap::Args)]
pub struct MultisineArgs {
    /// Base frequency f0 (Hz): line spacing and inverse period; rate / f0 must be an integer.
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    pub f0: f64,
    /// Excited band LO,HI (Hz).
    #[arg(long, value_parser = parse_pair, default_value = "0.01,0.4", allow_hyphen_values = true)]
    pub band: [f64; 2],
    /// Peak motor command (rad).
    #[arg(long, default_value_t = 0.3, allow_hyphen_values = true)]
    pub peak: f64,
    /// Number of periods (the first is discarded by `identify` as transient).
    #[arg(long, default_value_t = 4, allow_hyphen_values = true)]
    pub periods: usize,
    /// Command rate (Hz).
    #[arg(long, default_value_t = 20.0, allow_hyphen_values = true)]
    pub rate: f64,
    /// Output CSV t,q_m.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write a virtual measurement t,q_m,q of the command through the paper's plant.
    #[arg(long)]
    pub measured: Option<PathBuf>,
    /// Vision noise of the virtual measurement (rad, standard deviation).
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    pub noise: f64,
    /// Seed of the virtual measurement's noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// Runs one testbed subcommand.
pub fn run(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Testbed(args) => testbed(args),
        Command::Identify(args) => identify(args),
        Command::Multisine(args) => multisine(args),
    }
}

fn parse_pair(text: &str) -> Result<[f64; 2], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [lo, hi] = parts.as_slice() else {
        return Err(format!("'{text}': expected two numbers LO,HI"));
    };
    let parse = |s: &str| s.parse::<f64>().map_err(|e| format!("'{s}': {e}"));
    let (lo, hi) = (parse(lo)?, parse(hi)?);
    if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo < hi) {
        return Err(format!("'{text}': expected 0 ≤ LO < HI"));
    }
    Ok([lo, hi])
}

fn testbed(args: TestbedArgs) -> anyhow::Result<()> {
    let scenario = match &args.scenario {
        Some(path) => read_scenario(path)?,
        None => Scenario::default(),
    };
    let report = run_testbed(&scenario)?;
    let grid = if args.mismatch_grid {
        let default = MismatchGrid::default();
        let grid = MismatchGrid {
            natural_frequency_factors: args
                .omega_factors
                .unwrap_or(default.natural_frequency_factors),
            damping_ratio_factors: args.zeta_factors.unwrap_or(default.damping_ratio_factors),
        };
        Some(mismatch_grid(&scenario, &grid)?)
    } else {
        None
    };
    if let Some(dir) = &args.out {
        let inputs: Vec<&Path> = args.scenario.as_deref().into_iter().collect();
        write_testbed_folder(dir, &report, grid.as_deref(), &inputs)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", testbed_table(&report));
        if let Some(points) = &grid {
            print!("{}", grid_table(points));
        }
        if let Some(dir) = &args.out {
            println!("results written to {}", dir.display());
        }
    }
    Ok(())
}

fn testbed_table(report: &TestbedReport) -> String {
    let mut s = String::new();
    let trials = report.cases.first().map_or(0, |c| c.rmse.len());
    let _ = writeln!(s, "{}", report.name);
    let _ = writeln!(
        s,
        "true plant: f_n = {:.4} Hz (ω_n = {:.4} rad/s), ζ = {:.4}\n",
        report.plant_natural_frequency_hz,
        report.plant_natural_frequency,
        report.plant_damping_ratio
    );
    let _ = writeln!(
        s,
        "Table 3 (virtual): tracking error RMSE over {trials} trials, rad"
    );
    let mut header = format!("{:<22}", "");
    for c in &report.cases {
        header += &format!("{:>15}", format!("{} s {}", c.duration, c.command.label()));
    }
    let _ = writeln!(s, "{header}");
    type Column = fn(&flextraj::testbed::CaseResult) -> f64;
    let rows: [(&str, Column); 5] = [
        ("RMSE (mean)", |c| c.mean_rmse),
        ("STD", |c| c.std_rmse),
        ("RMSE without noise", |c| c.noise_free_rmse),
        ("max |q − q_d|", |c| c.max_error),
        ("residual amplitude", |c| c.residual_amplitude),
    ];
    for (label, value) in rows {
        let mut line = format!("{label:<22}");
        for c in &report.cases {
            line += &format!("{:>15.4}", value(c));
        }
        let _ = writeln!(s, "{line}");
    }
    let paper_layout = report.cases.len() == 4
        && report
            .cases
            .iter()
            .zip([10.0, 10.0, 20.0, 20.0])
            .all(|(c, d)| c.duration == d);
    if paper_layout {
        for (label, row) in [
            ("paper RMSE", PAPER_TABLE_3[0]),
            ("paper STD", PAPER_TABLE_3[1]),
        ] {
            let mut line = format!("{label:<22}");
            for v in row {
                line += &format!("{v:>15.3}");
            }
            let _ = writeln!(s, "{line}");
        }
    }
    let _ = writeln!(
        s,
        "\nmove spectra against the mode at {:.4} Hz:",
        report.plant_natural_frequency_hz
    );
    for m in &report.moves {
        let reaches = if m.main_lobe_hz > report.plant_natural_frequency_hz {
            "reaches the mode"
        } else {
            "stops short of the mode"
        };
        let _ = writeln!(
            s,
            "  {:>5} s move: peak rate {:.4} rad/s, S(f_n) = {:.3} ({:.1} dB), main lobe up to \
             {:.4} Hz: {reaches}",
            m.duration,
            m.peak_rate,
            m.spectrum_at_mode,
            20.0 * m.spectrum_at_mode.log10(),
            m.main_lobe_hz
        );
    }
    s
}

/// The inverted/naive RMSE ratio per ω_n factor (rows) and per move and ζ factor (columns).
fn grid_table(points: &[GridPoint]) -> String {
    let mut columns: Vec<(f64, f64)> = Vec::new();
    let mut rows: Vec<f64> = Vec::new();
    for p in points {
        if !columns.contains(&(p.duration, p.damping_ratio_factor)) {
            columns.push((p.duration, p.damping_ratio_factor));
        }
        if !rows.contains(&p.natural_frequency_factor) {
            rows.push(p.natural_frequency_factor);
        }
    }
    let mut s = String::from(
        "\ngain of inversion under mis-identification: RMSE inverted / naive (paper: 0.79 at \
         10 s, 0.77 at 20 s)\n",
    );
    let mut header = format!("{:<10}", "ω_n ×");
    for (d, z) in &columns {
        header += &format!("{:>16}", format!("{d} s, ζ × {z}"));
    }
    let _ = writeln!(s, "{header}");
    for w in rows {
        let mut line = format!("{w:<10}");
        for (d, z) in &columns {
            let p = points.iter().find(|p| {
                p.natural_frequency_factor == w && p.duration == *d && p.damping_ratio_factor == *z
            });
            line += &format!("{:>16.3}", p.map_or(f64::NAN, |p| p.ratio));
        }
        let _ = writeln!(s, "{line}");
    }
    s
}

fn write_file(path: &Path, contents: &str) -> anyhow::Result<()> {
    Ok(flextraj::io::write_atomic(path, contents.as_bytes())?)
}

fn identify(args: IdentifyArgs) -> anyhow::Result<()> {
    let record = flextraj::io::record::read(&args.data)?;
    for out in args.bode_csv.iter().chain(&args.plot) {
        flextraj::io::refuse_overwriting_input(out, &[&args.data])?;
    }
    let IdentifyOutcome { frf, fit } = study::identify(
        &record,
        &IdentifyOptions {
            period: args.period,
            discard: Some(args.discard),
            band: args.band,
            no_hold: args.no_hold,
            zero: args.zero,
        },
    )?;
    if let Some(path) = &args.bode_csv {
        flextraj::io::write_atomic(path, flextraj::io::testbed::bode_csv(&fit).as_bytes())?;
    }
    if let Some(path) = &args.plot {
        flextraj::io::write_figure(path, &flextraj::report::bode_figure(&fit)?)?;
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&FitRecord::new(&fit, &frf))?
        );
        return Ok(());
    }
    let g = &fit.model;
    let (a1, a0) = g.denominator();
    let numerator = if g.zero_coefficient() > 0.0 {
        format!("{:.5} s + {a0:.5}", g.zero_coefficient())
    } else {
        format!("{a0:.5}")
    };
    println!("G(s) = q/q_m = ({numerator}) / (s² + {a1:.5} s + {a0:.5})");
    let paper = g.coefficients(Coefficients::PAPER.b0);
    println!(
        "       in the paper's scaling: {:.4} / ({:.4} s² + {:.4} s + {:.4}){}",
        paper.b0,
        paper.a2,
        paper.a1,
        paper.b0,
        if paper.b1 > 0.0 {
            format!(", numerator + {:.4} s", paper.b1)
        } else {
            String::new()
        }
    );
    println!(
        "natural frequency: {:.5} Hz = {:.5} rad/s (± {:.2e} rad/s)",
        g.natural_frequency_hz(),
        g.natural_frequency(),
        fit.natural_frequency_std
    );
    println!(
        "damping ratio:     {:.5} (± {:.2e})",
        g.damping_ratio(),
        fit.damping_ratio_std
    );
    if let Some(z) = g.zero() {
        println!("zero:              {z:.5} rad/s");
    }
    if fit.zero_constraint_active {
        println!("zero constraint b1 ≥ 0 active: the data favour no zero");
    }
    println!(
        "fit: {} lines {:.4}–{:.4} Hz, {} periods of {} samples averaged, {:?} weighting, \
         {:?} after {} iterations",
        fit.lines.len(),
        fit.lines.first().map_or(0.0, |l| l.frequency_hz),
        fit.lines.last().map_or(0.0, |l| l.frequency_hz),
        frf.periods_used,
        frf.samples_per_period,
        fit.weighting,
        fit.status,
        fit.iterations
    );
    let worst = fit
        .lines
        .iter()
        .fold(0.0f64, |m, l| m.max(l.relative_error));
    println!(
        "quality: normalised residual {:.3e}, cost per degree of freedom {:.3}, worst line \
         error {:.2} %",
        fit.normalised_residual,
        fit.cost_per_dof,
        100.0 * worst
    );
    Ok(())
}

fn multisine(args: MultisineArgs) -> anyhow::Result<()> {
    if let Some(measured) = &args.measured {
        flextraj::io::refuse_overwriting_input(measured, &[&args.out])?;
    }
    let measurement = args.measured.as_ref().map(|_| VirtualMeasurement {
        plant: SecondOrder::paper(),
        noise: args.noise,
        seed: args.seed,
    });
    let MultisineOutcome {
        signal,
        samples: u,
        measured,
    } = study::multisine(
        MultisineDesign {
            base_frequency_hz: args.f0,
            band_hz: args.band,
            peak: args.peak,
            periods: args.periods,
            rate_hz: args.rate,
        },
        measurement.as_ref(),
    )?;
    write_file(
        &args.out,
        &flextraj::io::testbed::command_csv(&u, args.rate),
    )?;
    let h = signal.harmonics();
    println!(
        "multisine: {} lines {}–{} Hz (spacing {} Hz), line amplitude {:.5} rad, peak {} rad, \
         crest factor {:.3}, {} periods of {} s = {} samples at {} Hz → {}",
        h.len(),
        h[0] as f64 * args.f0,
        h[h.len() - 1] as f64 * args.f0,
        args.f0,
        signal.line_amplitude(),
        args.peak,
        signal.crest_factor(),
        args.periods,
        1.0 / args.f0,
        u.len(),
        args.rate,
        args.out.display()
    );
    if let (Some(path), Some(record)) = (&args.measured, &measured) {
        write_file(path, &flextraj::io::record::write(record))?;
        println!(
            "virtual measurement through the paper's G(s), vision noise {} rad → {}",
            args.noise,
            path.display()
        );
    }
    Ok(())
}
