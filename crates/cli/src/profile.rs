//! `flextraj profile`: the bounded-snap time law λ(t) for limits η = [v, a, j, s].
//!
//! Prints T_f, the phases and the reached limits (as one JSON object with `--json`) and, with
//! `--out`, writes the samples t, λ, λ̇, λ̈, λ⃛, λ⁗ as CSV. The file is written to a temporary
//! name beside the target and renamed into place, so a failure never leaves a partial file.

use std::path::{Path, PathBuf};

use anyhow::bail;
use flextraj::io::{csv_text, write_atomic};
use flextraj::profile::{Kind, Limits, Profile};
use serde_json::json;

/// The CSV header written by `--out`.
const CSV_HEADER: &str = "t,lambda,lambda_d1,lambda_d2,lambda_d3,lambda_d4";

/// Arguments of `flextraj profile`.
#[derive(clap::Args)]
pub struct Args {
    /// Limits η = V,A,J,S: bounds on |λ̇| (units/s), |λ̈| (units/s²), |λ⃛| (units/s³) and the snap
    /// |λ⁗| (units/s⁴); all finite and > 0.
    #[arg(
        long,
        value_name = "V,A,J,S",
        value_delimiter = ',',
        required = true,
        allow_hyphen_values = true
    )]
    eta: Vec<f64>,
    /// Distance D travelled from rest to rest (units; finite, nonzero; negative moves
    /// backwards).
    #[arg(
        long,
        value_name = "D",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    distance: f64,
    /// Sample rate of the CSV file, Hz.
    #[arg(
        long,
        value_name = "HZ",
        default_value_t = 400.0,
        allow_hyphen_values = true
    )]
    rate: f64,
    /// Construction: `recursive` (the paper's, Nguyen-Ng-Chen) or `optimal` (minimum time;
    /// exists while the velocity limit is inactive).
    #[arg(long, value_name = "KIND", default_value_t = Kind::Recursive)]
    kind: Kind,
    /// Write the samples to this CSV file, header
    /// `t,lambda,lambda_d1,lambda_d2,lambda_d3,lambda_d4` (t in s; λ and its first four time
    /// derivatives), one row per sample t_k = k/rate, k = 0 … ceil(T_f·rate).
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Print the result as one JSON object (total time under the key `T_f`).
    #[arg(long)]
    json: bool,
}

/// Runs `flextraj profile`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let eta = flextraj::study::eta_from_values(&args.eta)?;
    let limits = Limits::new(eta.v, eta.a, eta.j, eta.s)?;
    let profile = Profile::new(args.kind, limits, args.distance)?;
    let recursive = match args.kind {
        Kind::Recursive => None,
        Kind::Optimal | Kind::Free => Some(Profile::recursive(limits, args.distance)?),
    };
    if let Some(path) = &args.out {
        if !(args.rate.is_finite() && args.rate > 0.0) {
            bail!("--rate = {} Hz, expected a finite value > 0", args.rate);
        }
        write_csv(&profile, args.rate, path)?;
    }
    if args.json {
        println!("{}", to_json(&profile, limits, recursive.as_ref(), &args));
    } else {
        print_text(&profile, limits, recursive.as_ref(), &args);
    }
    Ok(())
}

/// The result as one JSON object.
fn to_json(
    profile: &Profile,
    limits: Limits,
    recursive: Option<&Profile>,
    args: &Args,
) -> serde_json::Value {
    let reached = profile.reached();
    let [vp, ap, jp, _] = profile.peaks();
    let phases: Vec<_> = profile
        .segments()
        .iter()
        .map(|s| json!({ "t0": s.t0, "duration": s.duration, "snap": s.snap }))
        .collect();
    let mut object = json!({
        "kind": profile.kind().as_str(),
        "eta": limits.to_array(),
        "distance": profile.distance(),
        "T_f": profile.duration(),
        "reached": { "v": reached.v, "a": reached.a, "j": reached.j },
        "peaks": { "v": vp, "a": ap, "j": jp },
        "phases": phases,
    });
    if let Some(recursive) = recursive {
        object["recursive_T_f"] = json!(recursive.duration());
        object["saving"] = json!(1.0 - profile.duration() / recursive.duration());
    }
    if let Some(path) = &args.out {
        object["csv"] = json!({ "path": path.display().to_string(), "rate": args.rate });
    }
    object
}

/// The result as text.
fn print_text(profile: &Profile, limits: Limits, recursive: Option<&Profile>, args: &Args) {
    let yes_no = |b: bool| if b { "yes" } else { "no" };
    let reached = profile.reached();
    let [vp, ap, jp, _] = profile.peaks();
    println!(
        "{} profile, eta = [{}, {}, {}, {}], D = {}",
        profile.kind(),
        limits.v,
        limits.a,
        limits.j,
        limits.s,
        profile.distance()
    );
    println!("T_f = {} s", profile.duration());
    if let Some(recursive) = recursive {
        println!(
            "recursive T_f = {} s: the minimum-time profile is {:.4} % shorter",
            recursive.duration(),
            100.0 * (1.0 - profile.duration() / recursive.duration())
        );
    }
    println!(
        "reached: v {}, a {}, j {}   (peaks |λ̇| {vp}, |λ̈| {ap}, |λ⃛| {jp})",
        yes_no(reached.v),
        yes_no(reached.a),
        yes_no(reached.j)
    );
    println!("phases:");
    println!(
        "  {:>2}  {:>20}  {:>20}  {:>10}",
        "#", "t0 [s]", "duration [s]", "snap"
    );
    for (i, s) in profile.segments().iter().enumerate() {
        println!(
            "  {:>2}  {:>20.12}  {:>20.12}  {:>10}",
            i + 1,
            s.t0,
            s.duration,
            s.snap
        );
    }
    if let Some(path) = &args.out {
        println!(
            "wrote {} ({} Hz, {} rows)",
            path.display(),
            args.rate,
            profile.sample_count(args.rate).unwrap_or(0)
        );
    }
}

/// Writes the samples to `path` through a temporary file renamed into place.
fn write_csv(profile: &Profile, rate: f64, path: &Path) -> anyhow::Result<()> {
    let mut samples = Vec::new();
    profile.sample_into(rate, &mut samples);
    if samples.is_empty() {
        bail!(
            "--rate = {rate} Hz gives too many samples for T_f = {} s",
            profile.duration()
        );
    }
    let header: Vec<String> = CSV_HEADER.split(',').map(String::from).collect();
    let rows = samples
        .iter()
        .enumerate()
        .map(|(k, [p, v, a, j, s])| vec![k as f64 / rate, *p, *v, *a, *j, *s]);
    write_atomic(path, csv_text(&header, rows).as_bytes())?;
    Ok(())
}
