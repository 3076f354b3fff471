//! What `pardyn demo` and `pardyn simulate` share: reading trajectories, running a simulation with
//! a progress bar, the result files, the plots and the summary.

use std::io::{IsTerminal, Write};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use nalgebra::Vector6;

use pardyn::number::{shortest, write_shortest};
use pardyn::simulate::{
    Config, Controller, Environment, Metrics, MetricsSum, Outcome, Record, State, Stop, simulate_streaming,
};
use pardyn::trajectory::{Table, Trajectory};
use pardyn::{ActuatorForces, Model, Workspace, inverse_dynamics};

use super::files::{Sink, write_file};
use super::plots::{Panel, Series, figure, series};
use super::table::{ACCEL, Layout, POSE, RATE, numbered, read_table};

/// Reads a trajectory table: `t` and the pose columns, optionally `dx..dphi` and `ddx..ddphi`
/// (both or neither). Errors name the file, the line and the column.
pub fn read_trajectory(path: &Path) -> Result<Table> {
    let file = std::fs::File::open(path)
        .with_context(|| format!("cannot open the trajectory {}", path.display()))?;
    let layout = Layout {
        required: std::iter::once("t").chain(POSE).collect(),
        optional: vec![RATE.iter().chain(ACCEL.iter()).copied().collect()],
        outputs: vec![],
        ..Default::default()
    };
    let (mut t, mut x, mut xd, mut xdd) = (vec![], vec![], vec![], vec![]);
    let mut with_derivatives = false;
    read_table(file, &layout, None, |_, row, _| {
        let v = row.values();
        t.push(v[0]);
        x.push(Vector6::from_column_slice(&v[1..7]));
        if let Some(d) = row.group(0) {
            with_derivatives = true;
            xd.push(Vector6::from_column_slice(&d[..6]));
            xdd.push(Vector6::from_column_slice(&d[6..]));
        }
        Ok(())
    })
    .with_context(|| format!("trajectory file {}", path.display()))?;
    Table::new(t, x, with_derivatives.then_some((xd, xdd))).map_err(|e| anyhow!("{}: {e}", path.display()))
}

/// Makes SIGINT, SIGTERM and SIGHUP stop simulations cleanly at their next tick
/// ([`super::files::catch_signals`], installed for every command by `main`).
pub fn catch_interrupts() {
    super::files::catch_signals();
}

/// A run ended by a signal (Ctrl-C, SIGTERM, SIGHUP): its results were written, marked as
/// interrupted.
#[derive(Debug, thiserror::Error)]
#[error("interrupted by a signal: the results computed so far are in {0}, marked as interrupted")]
pub struct Interrupted(pub String);

/// Records kept for the plots: at most about this many per run (evenly thinned, the last kept).
pub const PLOT_POINTS: u64 = 20_000;

/// A simulation's results: the metrics of every record, the thinned records for the plots.
pub struct RunResult {
    /// The thinned records (at most [`PLOT_POINTS`] + 1), the stop and the integrator's steps.
    pub outcome: Outcome,
    /// Tracking and effort figures over every record.
    pub metrics: Metrics,
    /// Records made (control ticks run).
    pub records: u64,
    /// Wall time, s.
    pub wall: f64,
}

/// The header of a records file.
fn records_header() -> Vec<String> {
    let mut header = vec!["t".to_string()];
    header.extend(POSE.iter().map(|s| s.to_string()));
    header.extend(RATE.iter().map(|s| s.to_string()));
    header.extend(POSE.iter().map(|s| format!("ref_{s}")));
    header.extend(POSE.iter().map(|s| format!("err_{s}")));
    for p in ["tau", "l", "dl"] {
        header.extend(numbered(p));
    }
    header.extend(["fx", "fy", "fz", "mx", "my", "mz"].map(String::from));
    header
}

/// One records row: state, reference, error, τ, l, l̇, contact wrench.
fn write_record(out: &mut Vec<u8>, r: &Record) {
    write_shortest(out, r.t);
    let error = r.state.x - r.reference.x;
    for v in [&r.state.x, &r.state.x_dot, &r.reference.x, &error, &r.tau, &r.l, &r.l_dot, &r.wrench] {
        for &x in v.iter() {
            out.push(b',');
            write_shortest(out, x);
        }
    }
    out.push(b'\n');
}

/// Runs a simulation, streaming its records to `records_path` (CSV, put in place when the run
/// ends, also when it stops early or is interrupted), with a progress bar on standard error when
/// that is a terminal (and `quiet` is off). Memory does not grow with the duration.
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
    records_path: &Path,
) -> Result<RunResult> {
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
    let mut sink = Sink::open(Some(records_path), &[])?;
    let mut line = records_header().join(",").into_bytes();
    line.push(b'\n');
    sink.write_all(&line)?;
    let stride = (ticks + 1).div_ceil(PLOT_POINTS).max(1);
    let mut kept: Vec<Record> = Vec::with_capacity((ticks / stride + 2).min(PLOT_POINTS + 2) as usize);
    let mut sums = MetricsSum::new(config.control_period, plant);
    let mut failure: Option<std::io::Error> = None;
    let mut last: Option<Record> = None;
    let start = Instant::now();
    let run = simulate_streaming(plant, trajectory, controller, environment, initial, config, &mut |r| {
        line.clear();
        write_record(&mut line, r);
        if let Err(e) = sink.write_all(&line) {
            failure = Some(e);
            return ControlFlow::Break(());
        }
        sums.add(r);
        // Every stride-th record for the plots, and whichever is the last.
        if (sums.records() - 1).is_multiple_of(stride) {
            kept.push(*r);
            last = None;
        } else {
            last = Some(*r);
        }
        if sums.records().is_multiple_of(64) {
            bar.set_position(sums.records());
            bar.set_message(format!("{:.2} s", r.t));
        }
        if super::files::interrupted() { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    });
    bar.finish_and_clear();
    if let Some(e) = failure {
        return Err(e).with_context(|| format!("cannot write {}", records_path.display()));
    }
    sink.commit()?;
    kept.extend(last);
    Ok(RunResult {
        outcome: Outcome { records: kept, stop: run.stop, stats: run.stats },
        metrics: sums.finish(),
        records: run.records,
        wall: start.elapsed().as_secs_f64(),
    })
}

fn push6(row: &mut Vec<String>, v: &Vector6<f64>) {
    row.extend(v.iter().map(|&x| shortest(x)));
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
    let mut w = csv::Writer::from_writer(Sink::open(Some(path), &[])?);
    let mut header = vec!["t".to_string()];
    for names in [&POSE, &RATE, &ACCEL] {
        header.extend(names.iter().map(|s| s.to_string()));
    }
    // Free motion: every share but the wrench's.
    let shares = |f: &ActuatorForces<f64>| -> Vec<(&'static str, Vector6<f64>)> {
        f.shares(model).filter(|(name, _)| *name != "wrench").map(|(n, v)| (n, *v)).collect()
    };
    let mut prefixes = vec!["tau".to_string()];
    prefixes.extend(shares(&ActuatorForces::default()).iter().map(|(name, _)| format!("tau_{name}")));
    prefixes.extend(["l", "dl"].map(String::from));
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
        for v in [&s.x, &s.x_dot, &s.x_ddot, &f.tau] {
            push6(&mut row, v);
        }
        for (_, v) in shares(&f) {
            push6(&mut row, &v);
        }
        for v in [&ws.pose.l, &ws.rates.l_dot] {
            push6(&mut row, v);
        }
        w.write_record(&row)?;
        planned.t.push(t);
        planned.forces.push(f);
        planned.l.push(ws.pose.l);
        planned.l_dot.push(ws.rates.l_dot);
    }
    w.flush()?;
    w.into_inner().map_err(|e| anyhow!("cannot write {}: {e}", path.display()))?.commit()?;
    Ok(planned)
}

/// Every file a demo or a simulation writes in its results folder.
pub const RESULT_FILES: &[&str] = &[
    "summary.txt",
    "simulation.csv",
    "planned_forces.csv",
    "simulation_computed_torque.csv",
    "simulation_actuator_pd.csv",
    "view_computed_torque.html",
    "view_actuator_pd.html",
    "view.html",
];

/// Every figure (each as .png and .svg).
pub const RESULT_FIGURES: &[&str] =
    &["pose", "tracking_error", "actuator_positions", "actuator_forces", "actuator_forces_inertial"];

/// Makes (or reuses) the results folder, removing the files an earlier run left there (only
/// pardyn's own: [`RESULT_FILES`] and [`RESULT_FIGURES`]), so that a failed run never leaves
/// stale plots beside new results.
pub fn results_dir(dir: &Path) -> Result<PathBuf> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create the folder {}", dir.display()))?;
    let figures = RESULT_FIGURES.iter().flat_map(|f| [format!("{f}.png"), format!("{f}.svg")]);
    for name in RESULT_FILES.iter().map(|f| f.to_string()).chain(figures) {
        let path = dir.join(&name);
        match std::fs::remove_file(&path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(e).with_context(|| format!("cannot remove the earlier {}", path.display())),
        }
    }
    Ok(dir.to_path_buf())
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
    write_file(path, |f| Ok(f.write_all(text.as_bytes())?))
}

/// One summary block for a run of `model` (its actuators' forces in N, or N·m for 6-RUS cranks).
pub fn summary_of(name: &str, run: &RunResult, model: &Model) -> String {
    use pardyn::number::readable;
    let m = &run.metrics;
    let list = |v: &[f64]| v.iter().map(|&x| readable(x)).collect::<Vec<_>>().join(", ");
    let mut s = format!(
        "{name}:\n  RMS position error {} mm (max {} mm), RMS orientation error {} deg\n  peak |tau| per actuator ({}): {}\n  actuator work {} J net, {} J delivered or absorbed\n  wall time {:.3} s for {} control ticks",
        readable(m.rms_position * 1e3),
        readable(m.max_position * 1e3),
        readable(m.rms_orientation.to_degrees()),
        model.kind().force_unit(),
        list(m.peak_tau.as_slice()),
        readable(m.work),
        readable(m.energy),
        run.wall,
        run.records
    );
    if let Some(duty) = &m.duty {
        s += &format!(
            "\n  drives: peak current per actuator (A): {}\n  drives: RMS current per actuator (A): {}\n  drives: electrical energy {} J drawn, {} J regenerated",
            list(&duty.current.map(|p| p.value)),
            list(&duty.rms_current()),
            readable(duty.drawn),
            readable(duty.regenerated)
        );
        for e in duty.exceeded() {
            s += &format!(
                "\n  drives: actuator {} needs {} above drive.{} = {}",
                e.actuator,
                pardyn::number::readable(e.value),
                e.rating,
                pardyn::number::readable(e.limit)
            );
        }
    }
    match &run.outcome.stop {
        Some(stop @ Stop::Interrupted { .. }) => {
            s += &format!("\n  INTERRUPTED (a signal): {stop}; the figures cover the run up to there")
        }
        Some(stop) => s += &format!("\n  STOPPED EARLY: {stop}"),
        None => {}
    }
    s + "\n"
}
