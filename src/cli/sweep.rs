//! `pardyn sweep`: a design sweep over a grid of geometric parameters
//! ([`pardyn::analysis::sweep`]), in parallel on every core: the workspace volume, the
//! conditioning and the force capability of every design, to CSV, a summary and plots.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;

use pardyn::analysis::MAX_CONDITION;
use pardyn::analysis::sweep::{Outcome, Parameter, sweep};
use pardyn::number::readable;

use super::ModelArg;
use super::files::write_file;
use super::plots::{self, MapPanel, Panel};

/// Arguments of `pardyn sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    model: ModelArg,
    /// A parameter and its values, `NAME=FROM:TO:COUNT` (COUNT evenly spaced values; repeat for a
    /// grid): base_radius, platform_radius, link_length (factors on the model's own, 1 = as
    /// built), base_half_angle, platform_half_angle, rail_inclination (offsets, rad).
    #[arg(long = "vary", value_name = "NAME=FROM:TO:COUNT", required = true)]
    vary: Vec<String>,
    /// Cells of each design's workspace grid.
    #[arg(long, default_value_t = 50_000.0)]
    cells: f64,
    /// The largest conditioning index κ of a usable pose.
    #[arg(long, default_value_t = MAX_CONDITION)]
    max_condition: f64,
    /// Actuator force limit (N, or N·m for 6-RUS), one value or six: adds each design's smallest
    /// worst-direction force over its workspace. Default: `force` in the model file's `[limits]`.
    #[arg(long, value_name = "TAU")]
    force_limit: Option<String>,
    /// With `--force-limit`: the force ratings first hold the robot's own weight at rest (see
    /// `pardyn capability --hold-weight`).
    #[arg(long)]
    hold_weight: bool,
    /// Folder for sweep.csv, sweep.png/svg and summary.txt (`-o` is an old spelling, kept with a
    /// warning: elsewhere `-o` is `--output`, a file).
    #[arg(long, short_alias = 'o', default_value = "pardyn-sweep")]
    output_dir: PathBuf,
    /// Allow a sweep of more than 5·10⁷ cells in all (designs × cells; refused otherwise, with
    /// an estimate of the time it would take).
    #[arg(long)]
    allow_large: bool,
}

/// The most cells in all (designs × cells per design) without `--allow-large`: about 10 CPU-minutes
/// at the 10 µs a cell costs with its force capability.
const LARGE_SWEEP_CELLS: f64 = 5e7;

/// Most designs a sweep evaluates.
const MAX_DESIGNS: usize = 10_000;

fn parse_axis(text: &str) -> Result<(Parameter, Vec<f64>)> {
    let (name, range) =
        text.split_once('=').with_context(|| format!("--vary takes NAME=FROM:TO:COUNT, got `{text}`"))?;
    let p = Parameter::from_name(name.trim()).with_context(|| {
        let names: Vec<&str> = Parameter::ALL.iter().map(|p| p.name()).collect();
        format!("--vary: unknown parameter `{name}` (one of {})", names.join(", "))
    })?;
    let parts: Vec<&str> = range.split(':').map(str::trim).collect();
    if parts.len() != 3 {
        bail!("--vary {name}: takes FROM:TO:COUNT, got `{range}`");
    }
    let num = |s: &str, what: &str| -> Result<f64> {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .with_context(|| format!("--vary {name}: {what} `{s}` is not a finite number"))
    };
    let (from, to) = (num(parts[0], "FROM")?, num(parts[1], "TO")?);
    let count: usize = parts[2]
        .parse()
        .ok()
        .filter(|&c| c >= 1)
        .with_context(|| format!("--vary {name}: COUNT `{}` is not a positive integer", parts[2]))?;
    let values = if count == 1 {
        vec![from]
    } else {
        (0..count).map(|k| from + (to - from) * k as f64 / (count - 1) as f64).collect()
    };
    Ok((p, values))
}

/// Runs the subcommand.
pub fn run(args: &SweepArgs) -> Result<()> {
    let model = args.model.load()?;
    let axes: Vec<(Parameter, Vec<f64>)> = args.vary.iter().map(|t| parse_axis(t)).collect::<Result<_>>()?;
    for (k, (p, _)) in axes.iter().enumerate() {
        if axes[..k].iter().any(|(q, _)| q == p) {
            bail!("--vary {} is given twice", p.name());
        }
    }
    let designs: usize = axes.iter().map(|(_, v)| v.len()).product();
    if designs > MAX_DESIGNS {
        bail!("the grid has {designs} designs; at most {MAX_DESIGNS}");
    }
    if !(args.cells >= 1000.0 && args.cells <= pardyn::analysis::workspace::MAX_GRID_CELLS) {
        bail!(
            "--cells must be a number of cells in [1000, {:e}], got {}",
            pardyn::analysis::workspace::MAX_GRID_CELLS,
            args.cells
        );
    }
    let total = designs as f64 * args.cells;
    if total > LARGE_SWEEP_CELLS && !args.allow_large {
        bail!(
            "the sweep has {designs} designs of {} cells, {} cells in all: about {} CPU-s at 10 µs a cell; \
             give fewer designs or --cells, or --allow-large",
            readable(args.cells),
            readable(total),
            readable((total * 1e-5).round())
        );
    }
    let criteria = super::workspace::criteria(args.max_condition, false)?;
    // The sweep maps the force only: the file's other ratings are not used.
    let limits = pardyn::analysis::ActuatorLimits {
        speed: None,
        resolution: None,
        ..super::ratings(&model, args.force_limit.as_deref(), None, None, args.hold_weight)?
    };
    let dir = &args.output_dir;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create the folder {}", dir.display()))?;
    let started = std::time::Instant::now();
    let results = sweep(model.spec(), &axes, args.cells, &criteria, &limits);
    let seconds = started.elapsed().as_secs_f64();

    write_file(&dir.join("sweep.csv"), |f| {
        let mut header: Vec<String> = axes.iter().map(|(p, _)| p.name().to_string()).collect();
        header.extend(
            ["valid", "volume", "volume_bound", "condition_home", "condition_worst"].map(String::from),
        );
        if limits.force.is_some() {
            header.push("force_min".into());
        }
        header.push("reason".into());
        writeln!(f, "{}", header.join(","))?;
        for (design, outcome) in &results {
            let mut row: Vec<String> = design.iter().map(|(_, v)| v.to_string()).collect();
            match outcome {
                Ok(m) => {
                    row.extend(["1".into(), m.volume.to_string(), m.volume_bound.to_string()]);
                    row.extend([m.condition_home.to_string(), m.condition_worst.to_string()]);
                    if let Some(fm) = m.force_min {
                        row.push(fm.to_string());
                    } else if limits.force.is_some() {
                        row.push(String::new());
                    }
                    row.push(String::new());
                }
                Err(reason) => {
                    row.extend(["0".into(), String::new(), String::new(), String::new(), String::new()]);
                    if limits.force.is_some() {
                        row.push(String::new());
                    }
                    row.push(format!("\"{}\"", reason.replace('"', "'")));
                }
            }
            writeln!(f, "{}", row.join(","))?;
        }
        Ok(())
    })?;
    plot(dir, &axes, &results)?;
    let valid: Vec<_> = results.iter().filter_map(|(d, o)| o.as_ref().ok().map(|m| (d, m))).collect();
    let mut summary = format!(
        "pardyn sweep: {} designs of a {} model ({} valid) in {seconds:.1} s, about {} cells each\n",
        results.len(),
        model.kind().name(),
        valid.len(),
        args.cells
    );
    if let Some((d, m)) = valid.iter().max_by(|a, b| a.1.volume.total_cmp(&b.1.volume)) {
        let design: Vec<String> = d.iter().map(|(p, v)| format!("{} = {}", p.name(), readable(*v))).collect();
        summary += &format!(
            "largest workspace: {} m^3 (bound {} m^3) at {}; worst conditioning there {}\n",
            readable(m.volume),
            readable(m.volume_bound),
            design.join(", "),
            readable(m.condition_worst)
        );
    }
    write_file(&dir.join("summary.txt"), |f| Ok(f.write_all(summary.as_bytes())?))?;
    super::say(&format!("{summary}results in {}\n", dir.display()))?;
    Ok(())
}

/// One parameter: the volume and worst κ against it; two: heat maps of both over the grid.
fn plot(
    dir: &std::path::Path,
    axes: &[(Parameter, Vec<f64>)],
    results: &[(Vec<(Parameter, f64)>, Outcome)],
) -> Result<()> {
    let value =
        |o: &Outcome, k: usize| o.as_ref().ok().map(|m| if k == 0 { m.volume } else { m.condition_worst });
    match axes {
        [(p, _)] => {
            let panels: Vec<Panel> = ["workspace volume (m^3)", "worst conditioning index"]
                .iter()
                .enumerate()
                .map(|(k, label)| Panel {
                    title: label.to_string(),
                    y_label: label.to_string(),
                    series: vec![plots::series(
                        label,
                        k,
                        results.iter().filter_map(|(d, o)| value(o, k).map(|v| (d[0].1, v))).collect(),
                        false,
                    )],
                })
                .collect();
            plots::figure_over(dir, "sweep", "Design sweep", &panels, 2, p.name())
        }
        [(px, vx), (py, vy)] => {
            let step = |v: &[f64]| if v.len() > 1 { (v[1] - v[0]).abs() } else { 1.0 };
            let (hx, hy) = (step(vx), step(vy));
            let panels: Vec<MapPanel> = ["workspace volume", "worst conditioning index"]
                .iter()
                .enumerate()
                .map(|(k, title)| {
                    let values: Vec<f64> = results.iter().filter_map(|(_, o)| value(o, k)).collect();
                    let (lo, hi) = values
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
                    let cells = results
                        .iter()
                        .map(|(d, o)| {
                            let (x, y) = (d[0].1, d[1].1);
                            let color = match value(o, k) {
                                Some(v) => plots::scale_color((v - lo) / (hi - lo).max(f64::MIN_POSITIVE)),
                                None => plotters::style::RGBColor(225, 225, 225),
                            };
                            ([x - hx / 2.0, y - hy / 2.0, x + hx / 2.0, y + hy / 2.0], color)
                        })
                        .collect();
                    MapPanel {
                        title: format!("{title}: {} (blue) to {} (yellow)", readable(lo), readable(hi)),
                        x_label: px.name().into(),
                        y_label: py.name().into(),
                        cells,
                        legend: vec![],
                    }
                })
                .collect();
            plots::heat_maps(dir, "sweep", "Design sweep (grey: not a valid model)", &panels)
        }
        _ => Ok(()),
    }
}
