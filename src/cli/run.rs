//! What `pardyn demo` and `pardyn simulate` share: reading trajectories, running a simulation with
//! a progress bar, the result files, the plots and the summary.

use std::fs::File;
use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use nalgebra::Vector6;

use pardyn::number::shortest;
use pardyn::simulate::{Config, Controller, Environment, Outcome, State, simulate};
use pardyn::trajectory::{Table, Trajectory};
use pardyn::{ActuatorForces, Model, Workspace, inverse_dynamics};

use super::plots::{PALETTE, Panel, Series, figure};
use super::table::{ACCEL, POSE, RATE, numbered, parse_field};

/// Reads a trajectory table: `t` and the pose columns, optionally `dx..dphi` and `ddx..ddphi`
/// (both or neither). Errors name the line and the column.
pub fn read_trajectory(path: &Path) -> Result<Table> {
    let mut reader =
        csv::Reader::from_path(path).with_context(|| format!("cannot open {}", path.display()))?;
    let headers = reader.headers()?.clone();
    let names: Vec<&str> = headers.iter().map(str::trim).collect();
    let find = |c: &str| names.iter().position(|n| *n == c);
    let need: Vec<&str> = std::iter::once("t").chain(POSE).collect();
    let missing: Vec<&str> = need.iter().copied().filter(|c| find(c).is_none()).collect();
    if !missing.is_empty() {
        bail!("{}: missing column(s) {}", path.display(), missing.join(", "));
    }
    let rates: Vec<Option<usize>> = RATE.iter().chain(ACCEL.iter()).map(|c| find(c)).collect();
    let with_derivatives = rates.iter().all(Option::is_some);
    if !with_derivatives && rates.iter().any(Option::is_some) {
        bail!("{}: give all of dx..dphi and ddx..ddphi, or none", path.display());
    }
    let (mut t, mut x, mut xd, mut xdd) = (vec![], vec![], vec![], vec![]);
    for record in reader.records() {
        let record = record.map_err(|e| anyhow!("{}: malformed CSV: {e}", path.display()))?;
        let line = record.position().map_or(0, |p| p.line());
        let get = |k: usize| parse_field(&record[k], line, names[k]);
        t.push(get(find("t").expect("checked"))?);
        let six = |cols: &[&str]| -> Result<Vector6<f64>> {
            let mut v = Vector6::zeros();
            for (i, c) in cols.iter().enumerate() {
                v[i] = get(find(c).expect("checked"))?;
            }
            Ok(v)
        };
        x.push(six(&POSE)?);
        if with_derivatives {
            xd.push(six(&RATE)?);
            xdd.push(six(&ACCEL)?);
        }
    }
    Table::new(t, x, with_derivatives.then_some((xd, xdd))).map_err(|e| anyhow!("{}: {e}", path.display()))
}

/// Runs a simulation with a progress bar on standard error when that is a terminal and the run
/// is long enough to matter (and `quiet` is off).
#[allow(clippy::too_many_arguments)]
pub fn run_simulation(
    label: &str,
    plant: &Model,
    trajectory: &dyn Trajectory,
    controller: &mut dyn Controller,
    environment: &dyn Environment,
    initial: State,
    config: &Config,
    quiet: bool,
) -> (Outcome, f64) {
    let ticks = (config.duration / config.control_period).round() as u64;
    let bar = if quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::with_draw_target(Some(ticks), ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template("{prefix:>18} [{bar:40}] {percent:>3}% sim t {msg} ({eta} left)")
                .expect("valid template")
                .progress_chars("=> "),
        );
        bar.set_prefix(label.to_owned());
        bar
    };
    let start = Instant::now();
    let mut count = 0u64;
    let outcome = simulate(plant, trajectory, controller, environment, initial, config, &mut |t| {
        count += 1;
        if count.is_multiple_of(64) {
            bar.set_position(count);
            bar.set_message(format!("{t:.2} s"));
        }
    });
    bar.finish_and_clear();
    (outcome, start.elapsed().as_secs_f64())
}

fn writer(path: &Path) -> Result<csv::Writer<BufWriter<File>>> {
    let f = File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    Ok(csv::Writer::from_writer(BufWriter::new(f)))
}

fn push6(row: &mut Vec<String>, v: &Vector6<f64>) {
    row.extend(v.iter().map(|&x| shortest(x)));
}

/// Writes the time histories of a run: state, reference, error, τ, l, l̇, contact wrench.
pub fn write_records(path: &Path, outcome: &Outcome) -> Result<()> {
    let mut w = writer(path)?;
    let mut header = vec!["t".to_string()];
    header.extend(POSE.iter().map(|s| s.to_string()));
    header.extend(RATE.iter().map(|s| s.to_string()));
    header.extend(POSE.iter().map(|s| format!("ref_{s}")));
    header.extend(POSE.iter().map(|s| format!("err_{s}")));
    for p in ["tau", "l", "dl"] {
        header.extend(numbered(p));
    }
    header.extend(["fx", "fy", "fz", "mx", "my", "mz"].map(String::from));
    w.write_record(&header)?;
    for r in &outcome.records {
        let mut row = vec![shortest(r.t)];
        for v in [
            &r.state.x,
            &r.state.x_dot,
            &r.reference.x,
            &(r.state.x - r.reference.x),
            &r.tau,
            &r.l,
            &r.l_dot,
            &r.wrench,
        ] {
            push6(&mut row, v);
        }
        w.write_record(&row)?;
    }
    w.flush()?;
    Ok(())
}

/// The planned motion: the trajectory sampled every `dt` with its inverse dynamics.
pub struct Planned {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// τ and its breakdown at each time.
    pub forces: Vec<ActuatorForces<f64>>,
    /// Actuator positions, m.
    pub l: Vec<Vector6<f64>>,
    /// Actuator rates, m/s.
    pub l_dot: Vec<Vector6<f64>>,
}

/// Inverse dynamics of the trajectory every `dt` s, written with the breakdown to `path`.
pub fn plan(model: &Model, trajectory: &dyn Trajectory, dt: f64, path: &Path) -> Result<Planned> {
    let n = (trajectory.duration() / dt).round() as usize;
    let mut ws = Workspace::new(model);
    let mut planned = Planned { t: vec![], forces: vec![], l: vec![], l_dot: vec![] };
    let mut w = writer(path)?;
    let mut header = vec!["t".to_string()];
    for names in [&POSE, &RATE, &ACCEL] {
        header.extend(names.iter().map(|s| s.to_string()));
    }
    let groups = model.mechanism().groups();
    let mut prefixes = vec!["tau".to_string(), "tau_platform".to_string()];
    prefixes.extend(groups.iter().map(|g| format!("tau_{g}")));
    prefixes.extend(["tau_gravity", "l", "dl"].map(String::from));
    for p in &prefixes {
        header.extend(numbered(p));
    }
    w.write_record(&header)?;
    for k in 0..=n {
        let t = k as f64 * dt;
        let s = trajectory.sample(t);
        let f = *inverse_dynamics(model, &mut ws, &s.x, &s.x_dot, &s.x_ddot, None)
            .map_err(|e| anyhow!("inverse dynamics of the trajectory at t = {t:.4} s: {e}"))?;
        let mut row = vec![shortest(t)];
        for v in [&s.x, &s.x_dot, &s.x_ddot, &f.tau, &f.platform].into_iter().chain(&f.legs[..groups.len()]) {
            push6(&mut row, v);
        }
        for v in [&f.gravity, &ws.pose.l, &ws.rates.l_dot] {
            push6(&mut row, v);
        }
        w.write_record(&row)?;
        planned.t.push(t);
        planned.forces.push(f);
        planned.l.push(ws.pose.l);
        planned.l_dot.push(ws.rates.l_dot);
    }
    w.flush()?;
    Ok(planned)
}

/// Tracking and effort figures of a run.
#[derive(Debug, Clone)]
pub struct Metrics {
    /// RMS of |position error|, m.
    pub rms_position: f64,
    /// Largest |position error|, m.
    pub max_position: f64,
    /// RMS of the largest Euler-angle error, rad.
    pub rms_orientation: f64,
    /// Peak |τ_i| per actuator, N.
    pub peak_tau: Vector6<f64>,
    /// Net work of the actuators ∫ τ·l̇ dt, J.
    pub work: f64,
    /// Energy the actuators deliver or absorb, ∫ Σ|τ_i l̇_i| dt, J.
    pub energy: f64,
}

/// Metrics of a run from its records.
pub fn metrics(outcome: &Outcome, dt: f64) -> Metrics {
    let n = outcome.records.len().max(1) as f64;
    let (mut sp, mut so, mut mp, mut work, mut energy) = (0.0, 0.0, 0.0f64, 0.0, 0.0);
    let mut peak = Vector6::zeros();
    for r in &outcome.records {
        let e = r.state.x - r.reference.x;
        let ep = e.fixed_rows::<3>(0).norm();
        let eo = e.fixed_rows::<3>(3).amax();
        sp += ep * ep;
        so += eo * eo;
        mp = mp.max(ep);
        peak = peak.zip_map(&r.tau, |p: f64, t: f64| p.max(t.abs()));
        let p = r.tau.component_mul(&r.l_dot);
        work += p.sum() * dt;
        energy += p.abs().sum() * dt;
    }
    Metrics {
        rms_position: (sp / n).sqrt(),
        max_position: mp,
        rms_orientation: (so / n).sqrt(),
        peak_tau: peak,
        work,
        energy,
    }
}

/// Makes (or reuses) the results folder.
pub fn results_dir(dir: &Path) -> Result<PathBuf> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create the folder {}", dir.display()))?;
    Ok(dir.to_path_buf())
}

fn series(name: &str, color: usize, points: Vec<(f64, f64)>, dashed: bool) -> Series {
    Series { name: name.to_string(), color: PALETTE[color % PALETTE.len()], points, dashed }
}

/// Figures of one or more runs against their reference: pose, tracking error, actuator positions.
pub fn plot_runs(dir: &Path, runs: &[(&str, &Outcome)], model: &Model) -> Result<()> {
    let labels = ["x", "y", "z", "psi", "theta", "phi"];
    let conv = |k: usize| if k < 3 { (1e3, "mm") } else { (180.0 / std::f64::consts::PI, "deg") };
    let mut pose_panels = vec![];
    let mut err_panels = vec![];
    for (k, label) in labels.iter().enumerate() {
        let (s, u) = conv(k);
        let Some((_, first)) = runs.first() else { bail!("no run to plot") };
        let mut pose = vec![series(
            "reference",
            7,
            first.records.iter().map(|r| (r.t, r.reference.x[k] * s)).collect(),
            true,
        )];
        let mut err = vec![];
        for (i, (name, out)) in runs.iter().enumerate() {
            pose.push(series(name, i, out.records.iter().map(|r| (r.t, r.state.x[k] * s)).collect(), false));
            err.push(series(
                name,
                i,
                out.records.iter().map(|r| (r.t, (r.state.x[k] - r.reference.x[k]) * s)).collect(),
                false,
            ));
        }
        pose_panels.push(Panel { title: label.to_string(), y_label: format!("{label} ({u})"), series: pose });
        err_panels.push(Panel {
            title: format!("{label} error"),
            y_label: format!("error ({u})"),
            series: err,
        });
    }
    figure(dir, "pose", "Platform pose: reference and simulation", &pose_panels, 3)?;
    figure(dir, "tracking_error", "Tracking error (simulated − reference)", &err_panels, 3)?;
    let (lmin, lmax) = (0..6).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), i| {
        let [a, b] = model.stroke(i);
        (lo.min(a), hi.max(b))
    });
    let (q_scale, q_unit) = match model.kind() {
        pardyn::LegKind::Rus => (180.0 / std::f64::consts::PI, "deg"),
        _ => (1e3, "mm"),
    };
    let mut l_panels = vec![];
    for (name, out) in runs {
        let mut s: Vec<Series> = (0..6)
            .map(|a| {
                series(
                    &format!("l{}", a + 1),
                    a,
                    out.records.iter().map(|r| (r.t, r.l[a] * q_scale)).collect(),
                    false,
                )
            })
            .collect();
        let (t0, t1) = (out.records.first().map_or(0.0, |r| r.t), out.records.last().map_or(1.0, |r| r.t));
        s.push(series("stroke limits", 7, vec![(t0, lmin * q_scale), (t1, lmin * q_scale)], true));
        s.push(series("", 7, vec![(t0, lmax * q_scale), (t1, lmax * q_scale)], true));
        l_panels.push(Panel {
            title: format!("actuator positions, {name}"),
            y_label: format!("q ({q_unit})"),
            series: s,
        });
    }
    figure(dir, "actuator_positions", "Actuator positions against the stroke", &l_panels, 1)?;
    Ok(())
}

/// The planned actuator forces with the share of each body group, one panel per actuator.
pub fn plot_planned_forces(dir: &Path, planned: &Planned, model: &Model) -> Result<()> {
    let groups = model.mechanism().groups();
    let unit = model.kind().force_unit();
    let mut panels: Vec<Panel> = vec![];
    for a in 0..6 {
        let pick = |f: &dyn Fn(&ActuatorForces<f64>) -> f64| -> Vec<(f64, f64)> {
            planned.t.iter().zip(&planned.forces).map(|(t, fo)| (*t, f(fo))).collect()
        };
        panels.push(Panel {
            title: format!("actuator {}", a + 1),
            y_label: format!("force ({unit})"),
            series: [
                series("total", 7, pick(&|f| f.tau[a]), false),
                series("platform", 0, pick(&|f| f.platform[a]), false),
            ]
            .into_iter()
            .chain(
                groups
                    .iter()
                    .enumerate()
                    .map(|(k, g)| series(&g.replace('_', " "), k + 1, pick(&|f| f.legs[k][a]), false)),
            )
            .chain([series("gravity", 4, pick(&|f| f.gravity[a]), true)])
            .collect(),
        });
    }
    figure(dir, "actuator_forces", "Planned actuator forces by body group (inverse dynamics)", &panels, 3)?;
    // The inertial shares alone, on their own scale (gravity dominates the figure above).
    for p in &mut panels {
        p.series.retain(|s| s.name != "total" && s.name != "gravity");
        p.title = format!("{} (inertial shares)", p.title);
    }
    figure(
        dir,
        "actuator_forces_inertial",
        "Inertial share of each body group in the planned forces",
        &panels,
        3,
    )
}

/// Writes `text` to `path` and returns it.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    let mut f = File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    f.write_all(text.as_bytes())?;
    Ok(())
}

/// One summary block for a run.
pub fn summary_of(name: &str, outcome: &Outcome, m: &Metrics, wall: f64) -> String {
    let mut s = format!(
        "{name}:\n  RMS position error {:.4} mm (max {:.4} mm), RMS orientation error {:.4} deg\n  peak |tau| per actuator (N): {}\n  actuator work {:.4} J net, {:.4} J delivered or absorbed\n  wall time {:.3} s for {} control ticks",
        m.rms_position * 1e3,
        m.max_position * 1e3,
        m.rms_orientation.to_degrees(),
        m.peak_tau.iter().map(|v| format!("{v:.3}")).collect::<Vec<_>>().join(", "),
        m.work,
        m.energy,
        wall,
        outcome.records.len()
    );
    if let Some(stop) = &outcome.stop {
        s += &format!("\n  STOPPED EARLY: {stop}");
    }
    s + "\n"
}
