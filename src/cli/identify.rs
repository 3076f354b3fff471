//! `pardyn identify`: a robot's own dynamic parameters from its log (`t, l1..l6, tau1..tau6`
//! [, `fx..mz`]), written as a complete model file, with a report of the fit
//! ([`pardyn::identification`]).

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, ValueEnum};
use nalgebra::Vector6;

use pardyn::identification::{ForceTiming, Identification, Log, Settings, identify, names, prepare};
use pardyn::number::readable;

use super::ModelArg;
use super::files::{Sink, write_file};
use super::plots::{Panel, figure, series};
use super::table::{Layout, TAU, WRENCH, increasing, read_table};

/// What the log's force columns are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Forces {
    /// Commands of a digital controller, each held until the next sample (as `pardyn simulate`
    /// writes them).
    Held,
    /// Measurements at the sample instants.
    Sampled,
}

/// Arguments of `pardyn identify`.
#[derive(Debug, Args)]
pub struct IdentifyArgs {
    #[command(flatten)]
    model: ModelArg,
    /// The log: t (s, uniformly sampled), l1..l6 (the encoders: m, or rad for 6-RUS),
    /// tau1..tau6 (N, or N·m), optionally fx..mz (a force/torque sensor on the platform: N, N·m,
    /// in {B}, at P). `pardyn simulate` writes such a file (simulation.csv).
    #[arg(long, short, value_name = "LOG.csv")]
    input: PathBuf,
    /// The identified model file (complete: every command loads it), replaced only on success.
    #[arg(long, short, value_name = "IDENTIFIED.toml")]
    output: PathBuf,
    /// A folder for the report: parameters.csv, base_parameters.csv, the measured and predicted
    /// forces and their residuals (PNG and SVG), summary.txt.
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
    /// Cutoff of the zero-phase low-pass applied to the motion, Hz.
    #[arg(long, default_value_t = 20.0)]
    cutoff: f64,
    /// Leave out the samples where an actuator moves at less than this fraction of its RMS
    /// speed (near a reversal the Coulomb jump kinks the motion); 0 keeps every sample.
    #[arg(long, default_value_t = 0.15)]
    reversal_band: f64,
    /// What the force columns are.
    #[arg(long, value_enum, default_value = "held")]
    forces: Forces,
}

/// Reads a log: t, l1..l6, tau1..tau6 and optionally the wrench.
fn read_log(path: &Path) -> Result<Log> {
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot open the log {}", path.display()))?;
    let l = ["l1", "l2", "l3", "l4", "l5", "l6"];
    let layout = Layout {
        required: std::iter::once("t").chain(l).chain(TAU).collect(),
        optional: vec![WRENCH.to_vec()],
        outputs: vec![],
        ..Default::default()
    };
    let mut log = Log::default();
    let mut wrench = vec![];
    read_table(file, &layout, None, |line, row, _| {
        let v = row.values();
        increasing(line, v[0], log.t.last())?;
        log.t.push(v[0]);
        log.q.push(Vector6::from_column_slice(&v[1..7]));
        log.tau.push(Vector6::from_column_slice(&v[7..13]));
        if let Some(w) = row.group(0) {
            wrench.push(Vector6::from_column_slice(w));
        }
        Ok(())
    })
    .with_context(|| format!("log {}", path.display()))?;
    if !wrench.is_empty() {
        log.wrench = Some(wrench);
    }
    Ok(log)
}

/// Runs the subcommand.
pub fn run(args: &IdentifyArgs) -> Result<()> {
    let nominal = args.model.load()?;
    let mut inputs: Vec<&Path> = vec![&args.input];
    inputs.extend(args.model.path());
    // Refused before anything is read or written: the output may not be the log or the model.
    let mut sink = Sink::open(Some(&args.output), &inputs)?;
    let log = read_log(&args.input)?;
    let forces = match args.forces {
        Forces::Held => ForceTiming::Held,
        Forces::Sampled => ForceTiming::Sampled,
    };
    if !(args.reversal_band.is_finite() && (0.0..1.0).contains(&args.reversal_band)) {
        bail!("--reversal-band must be in [0, 1), got {}", args.reversal_band);
    }
    let settings =
        Settings { cutoff: args.cutoff, forces, reversal_band: args.reversal_band, ..Settings::default() };
    let samples = prepare(&nominal, &log, &settings).map_err(|e| anyhow!("{}: {e}", args.input.display()))?;
    let id = identify(&nominal, samples).map_err(|e| anyhow!("{}: {e}", args.input.display()))?;
    let header = format!(
        "# identified by pardyn identify from {} ({} samples used, cutoff {} Hz)\n",
        args.input.display(),
        id.samples.t.len(),
        args.cutoff
    );
    sink.write_all(header.as_bytes())?;
    sink.write_all(id.model.spec().to_toml().as_bytes())?;
    sink.commit()?;
    let text = summary(&id, &args.output);
    if let Some(dir) = &args.report {
        report(dir, &id, &text)?;
    }
    super::say(&text)?;
    Ok(())
}

/// The summary printed and written to the report.
fn summary(id: &Identification, output: &Path) -> String {
    let kind = id.model.kind();
    let mut out = format!(
        "pardyn identify: {} base parameters of a {} from {} samples\n",
        id.base.len(),
        kind.name(),
        id.samples.t.len()
    );
    let _ =
        writeln!(out, "  {:<64} {:>12} {:>12} {:>9}", "base parameter", "nominal", "identified", "rel. std");
    for e in &id.estimates {
        let rel = if e.estimate != 0.0 { 100.0 * e.std / e.estimate.abs() } else { f64::INFINITY };
        let _ = writeln!(
            out,
            "  {:<64} {:>12} {:>12} {:>8.2}%{}",
            format!("{} ({})", e.expression, e.unit),
            readable(e.nominal),
            readable(e.estimate),
            rel,
            if e.determined { "" } else { "  not determined by the data" }
        );
    }
    let unit = kind.force_unit();
    let rms: Vec<String> = id.residual_rms.iter().map(|v| readable(*v)).collect();
    let _ = writeln!(out, "  RMS residual per actuator ({unit}): {}", rms.join(", "));
    let undetermined = id.estimates.iter().filter(|e| !e.determined).count();
    if undetermined > 0 {
        let _ = writeln!(
            out,
            "  {undetermined} base parameters are not determined (relative std above 10 %): they stay near the nominal model"
        );
    }
    let never: Vec<&str> = id.base.dependent.iter().map(|&i| id.base.names[i].as_str()).collect();
    if !never.is_empty() {
        let _ = writeln!(out, "  enter only through the combinations above: {}", never.join(", "));
    }
    if !id.clamped.is_empty() {
        let _ = writeln!(
            out,
            "  held at zero (an unconstrained fit makes them negative): {}",
            id.clamped.join(", ")
        );
    }
    let _ = writeln!(out, "identified model written to {}", output.display());
    out
}

/// The report folder: the parameter tables, the forces and residuals as plots, the summary.
fn report(dir: &Path, id: &Identification, text: &str) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create the folder {}", dir.display()))?;
    let kind = id.model.kind();
    write_file(&dir.join("parameters.csv"), |f| {
        let mut w = csv::Writer::from_writer(f);
        w.write_record(["parameter", "unit", "nominal", "identified"])?;
        for (j, name) in names(kind).iter().enumerate() {
            let unit = pardyn::identification::parameters::unit(name, kind);
            w.write_record([name.as_str(), unit, &readable(id.nominal[j]), &readable(id.identified[j])])?;
        }
        w.flush()?;
        Ok(())
    })?;
    write_file(&dir.join("base_parameters.csv"), |f| {
        let mut w = csv::Writer::from_writer(f);
        w.write_record(["base_parameter", "unit", "nominal", "identified", "std", "determined"])?;
        for e in &id.estimates {
            w.write_record([
                e.expression.as_str(),
                e.unit,
                &readable(e.nominal),
                &readable(e.estimate),
                &readable(e.std),
                if e.determined { "1" } else { "0" },
            ])?;
        }
        w.flush()?;
        Ok(())
    })?;
    let unit = kind.force_unit();
    let mut forces = vec![];
    let mut residuals = vec![];
    for a in 0..6 {
        let pick = |f: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
            id.samples.t.iter().enumerate().map(|(k, t)| (*t, f(k))).collect()
        };
        forces.push(Panel {
            title: format!("actuator {}", a + 1),
            y_label: format!("force ({unit})"),
            series: vec![
                series("measured", 0, pick(&|k| id.samples.tau[k][a]), false),
                series("identified model", 1, pick(&|k| id.predicted[k][a]), false),
            ],
        });
        residuals.push(Panel {
            title: format!("actuator {} (RMS {})", a + 1, readable(id.residual_rms[a])),
            y_label: format!("measured - predicted ({unit})"),
            series: vec![series("residual", 2, pick(&|k| id.samples.tau[k][a] - id.predicted[k][a]), false)],
        });
    }
    figure(dir, "forces", "Measured and predicted actuator forces", &forces, 2)?;
    figure(dir, "residuals", "Force residuals of the identified model", &residuals, 2)?;
    write_file(&dir.join("summary.txt"), |f| Ok(f.write_all(text.as_bytes())?))
}
