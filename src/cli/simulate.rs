//! `pardyn simulate`: the general form of the demo — a model, a trajectory, a controller and its
//! gains, an optional wall to push against — writing the time histories, plots and a summary.

use std::path::PathBuf;

use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, ValueEnum};
use nalgebra::{Vector3, Vector6};

use pardyn::simulate::{
    Config, Controller, Environment, ForceTable, FreeSpace, Integrator, State, Stop, Tolerances, Wall,
};
use pardyn::trajectory::{Circle, Oscillation, Trajectory, Waypoints, workspace_tour};

use super::ModelArg;
use super::controller::ControllerArgs;
use super::run::{
    Interrupted, catch_interrupts, plot_runs, read_trajectory, results_dir, run_simulation, summary_of,
    write_text,
};
use super::table::{Layout, TAU, increasing, read_table};

/// Built-in trajectories.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Builtin {
    /// The workspace tour of the demo: ±r along and ±α about each axis of the task workspace.
    Tour,
    /// A circle of the platform centre through home, of radius r/2 (so that it stays in the task
    /// workspace; 5 mm for the RCID), at 0.5 Hz.
    Circle,
    /// ±α about the axis (1, 1, 0) at 0.5 Hz (±15° for the RCID).
    Oscillation,
    /// Hold home + (0, 0, --hold-offset).
    Hold,
}

/// The integrators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum IntegratorKind {
    /// Fixed-step RK4 (--step).
    Rk4,
    /// Dormand–Prince 5(4) with error control (--rtol).
    Dopri5,
}

/// Arguments of `pardyn simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    model: ModelArg,
    /// Trajectory CSV (t and x..phi, optionally dx..dphi and ddx..ddphi). Past its end (with a
    /// longer --duration) the reference holds the final pose at rest.
    #[arg(long, value_name = "FILE.csv", conflicts_with = "builtin")]
    trajectory: Option<PathBuf>,
    /// Built-in trajectory when no file is given [default: tour].
    #[arg(long, value_enum)]
    builtin: Option<Builtin>,
    /// z offset of the `hold` trajectory from home, m [default: 0; only with --builtin hold].
    #[arg(long)]
    hold_offset: Option<f64>,
    #[command(flatten)]
    control: ControllerArgs,
    /// Replay this force table open loop instead of a controller: a CSV with t (s) and
    /// tau1..tau6 (N, or N·m for 6-RUS), each row held until the next. The run starts from the
    /// trajectory's first pose (--trajectory or --builtin; without either, home at rest), which
    /// stays the reference the tracking error is measured against, and lasts until the table's
    /// last time unless --duration says otherwise.
    #[arg(long, value_name = "FILE.csv", conflicts_with_all = ["controller", "kp", "kd", "stiffness", "damping", "mass"])]
    forces: Option<PathBuf>,
    /// A ceiling (normal −z_B) at this height above the home position of P, m.
    #[arg(long)]
    wall_height: Option<f64>,
    /// Wall stiffness, N/m [default: 20000; only with --wall-height].
    #[arg(long, requires = "wall_height")]
    wall_stiffness: Option<f64>,
    /// Wall damping, N·s/m [default: 20; only with --wall-height].
    #[arg(long, requires = "wall_height")]
    wall_damping: Option<f64>,
    /// Control rate, Hz.
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
    /// Integrator.
    #[arg(long, value_enum, default_value = "rk4")]
    integrator: IntegratorKind,
    /// RK4 step, s [default: a quarter of the control period; only with --integrator rk4].
    #[arg(long)]
    step: Option<f64>,
    /// Dopri5 relative tolerance [default: 1e-8; only with --integrator dopri5].
    #[arg(long)]
    rtol: Option<f64>,
    /// Simulated time, s [default: the trajectory's duration]. Past the trajectory's end the
    /// reference holds its final pose at rest. Records stream to disk: any duration runs in
    /// bounded memory, and Ctrl-C stops the run keeping what was computed.
    #[arg(long)]
    duration: Option<f64>,
    /// Actuator force limit, N: a command above it stops the run.
    #[arg(long)]
    force_limit: Option<f64>,
    /// The plant's platform mass and inertia are (1 + this) times the controller's model's
    /// (e.g. 0.5: an unmodelled payload of +50 %).
    #[arg(long, default_value_t = 0.0)]
    payload_mismatch: f64,
    /// Initial offset of the platform from the reference along z, m (to show convergence).
    #[arg(long, default_value_t = 0.0)]
    initial_offset: f64,
    /// Folder for the results.
    #[arg(long, default_value = "pardyn-simulation")]
    output_dir: PathBuf,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// A built-in trajectory on `model` (around its home pose).
pub fn builtin_trajectory(
    model: &pardyn::Model,
    which: Builtin,
    hold_offset: f64,
) -> Result<Box<dyn Trajectory>> {
    let home = model.home_pose();
    // Sized to the model's task workspace (the RCID's: 10 mm and 15°).
    let [radius, angle] = pardyn::task_space::task_workspace(model);
    Ok(match which {
        Builtin::Tour => Box::new(workspace_tour(model, 0.4)),
        Builtin::Circle => {
            Box::new(Circle { centre: home, radius: 0.5 * radius, frequency: 0.5, duration: 6.0, ramp: 0.5 })
        }
        Builtin::Oscillation => Box::new(Oscillation {
            centre: home,
            axis: Vector3::new(1.0, 1.0, 0.0),
            amplitude: angle,
            frequency: 0.5,
            duration: 4.0,
        }),
        Builtin::Hold => {
            if !hold_offset.is_finite() {
                bail!("--hold-offset must be finite, got {hold_offset}");
            }
            let mut x = home;
            x[2] += hold_offset;
            Box::new(Waypoints::new(vec![(0.0, x), (2.0, x)]).map_err(|e| anyhow!(e))?)
        }
    })
}

fn non_negative(name: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        bail!("{name} must be a finite non-negative number, got {v}")
    }
}

fn positive(name: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 { Ok(v) } else { bail!("{name} must be a finite positive number, got {v}") }
}

/// Refuses an option that the chosen setting does not use (it would be silently ignored).
fn unused(given: bool, option: &str, why: &str) -> Result<()> {
    if given {
        bail!("{option} does not apply: {why}");
    }
    Ok(())
}

/// Checks that every option given is used by the chosen controller, integrator and trajectory.
fn check_options(args: &SimulateArgs) -> Result<()> {
    unused(args.integrator != IntegratorKind::Rk4 && args.step.is_some(), "--step", "it sets the RK4 step")?;
    unused(
        args.integrator != IntegratorKind::Dopri5 && args.rtol.is_some(),
        "--rtol",
        "it sets the Dopri5 tolerance",
    )?;
    unused(
        args.hold_offset.is_some() && args.builtin != Some(Builtin::Hold),
        "--hold-offset",
        "it offsets the `--builtin hold` trajectory",
    )
}

/// Reads a force table: t and tau1..tau6, times increasing.
fn read_force_table(path: &std::path::Path) -> Result<ForceTable> {
    let file = std::fs::File::open(path)
        .with_context(|| format!("cannot open the force table {}", path.display()))?;
    let layout = Layout {
        required: std::iter::once("t").chain(TAU).collect(),
        optional: vec![],
        outputs: vec![],
        ..Default::default()
    };
    let (mut t, mut tau) = (vec![], vec![]);
    read_table(file, &layout, None, |line, row, _| {
        let v = row.values();
        increasing(line, v[0], t.last())?;
        t.push(v[0]);
        tau.push(Vector6::from_column_slice(&v[1..7]));
        Ok(())
    })
    .with_context(|| format!("force table {}", path.display()))?;
    ForceTable::new(t, tau).map_err(|e| anyhow!("force table {}: {e}", path.display()))
}

/// Runs the subcommand.
pub fn run(args: &SimulateArgs) -> Result<()> {
    check_options(args)?;
    let model = args.model.load()?;
    let home = model.home_pose();
    let rate = positive("--rate", args.rate)?;
    let period = 1.0 / rate;
    non_negative("--payload-mismatch", args.payload_mismatch)?;
    // The reference is sampled and checked as the run goes (no pre-pass over the trajectory): an
    // unreachable reference stops the run at its time.
    let table = args.forces.as_deref().map(read_force_table).transpose()?;
    let trajectory: Box<dyn Trajectory> = match (&args.trajectory, args.builtin, &table) {
        (Some(path), ..) => Box::new(read_trajectory(path)?),
        // A force table without a trajectory starts from home at rest and holds it as reference.
        (None, None, Some(table)) => {
            let home = model.home_pose();
            Box::new(
                Waypoints::new(vec![(0.0, home), (table.end().max(1e-3), home)]).map_err(|e| anyhow!(e))?,
            )
        }
        (None, builtin, _) => {
            builtin_trajectory(&model, builtin.unwrap_or(Builtin::Tour), args.hold_offset.unwrap_or(0.0))?
        }
    };

    // The plant may carry an unmodelled payload; the controller keeps `model`.
    let plant = model.with_platform_scaled(1.0 + args.payload_mismatch)?;

    let mut controller: Box<dyn Controller> = match table.clone() {
        Some(table) => Box::new(table),
        None => args.control.build(&model)?,
    };
    let wall = match args.wall_height {
        Some(h) => Some(Wall {
            point: Vector3::new(0.0, 0.0, home[2] + h),
            normal: Vector3::new(0.0, 0.0, -1.0),
            stiffness: non_negative("--wall-stiffness", args.wall_stiffness.unwrap_or(2.0e4))?,
            damping: non_negative("--wall-damping", args.wall_damping.unwrap_or(20.0))?,
        }),
        None => None,
    };
    let environment: &dyn Environment = match &wall {
        Some(w) => w,
        None => &FreeSpace,
    };
    let integrator = match args.integrator {
        IntegratorKind::Rk4 => {
            let step = positive("--step", args.step.unwrap_or(period / 4.0))?;
            if step > period {
                bail!("--step ({step} s) must not exceed the control period ({period} s)");
            }
            Integrator::Rk4 { step }
        }
        IntegratorKind::Dopri5 => Integrator::Dopri5(Tolerances {
            relative: positive("--rtol", args.rtol.unwrap_or(1e-8))?,
            absolute: 1e-12,
        }),
    };
    let default_duration = table.as_ref().map_or(trajectory.duration(), |t| t.end());
    let duration = positive("--duration", args.duration.unwrap_or(default_duration))?;
    if let Some(limit) = args.force_limit {
        positive("--force-limit", limit)?;
    }
    let config = Config { duration, control_period: period, integrator, force_limit: args.force_limit };
    let s0 = trajectory.sample(0.0);
    let mut x0 = s0.x;
    x0[2] += args.initial_offset;
    let initial = State { x: x0, x_dot: s0.x_dot };

    let dir = results_dir(&args.output_dir)?;
    let name = controller.name();
    catch_interrupts();
    let records = dir.join("simulation.csv");
    let run = run_simulation(
        name,
        &plant,
        trajectory.as_ref(),
        controller.as_mut(),
        environment,
        initial,
        &config,
        args.quiet,
        &records,
    )?;
    if !run.outcome.records.is_empty() {
        plot_runs(&dir, &[(name, &run.outcome)], &plant)?;
    }
    let mut text = format!(
        "pardyn simulate: {name}, {:.3} s at {rate:.0} Hz, {}; payload mismatch {:+.0} %\n",
        duration,
        match integrator {
            Integrator::Rk4 { step } => format!("RK4 step {:.3} ms", step * 1e3),
            Integrator::Dopri5(t) => format!("Dopri5 rtol {:e}", t.relative),
        },
        args.payload_mismatch * 100.0
    );
    if duration > trajectory.duration() {
        text += &format!(
            "  the trajectory ends at {:.3} s; from there the reference holds its final pose at rest\n",
            trajectory.duration()
        );
    }
    text += &summary_of(name, &run, &plant);
    if let (Some(last), Some(_)) = (run.outcome.records.last(), &wall) {
        text += &format!("  final contact force {:.4} N along -z_B\n", -last.wrench[2]);
    }
    text += &format!("results in {}\n", dir.display());
    write_text(&dir.join("summary.txt"), &text)?;
    super::say(&text)?;
    match &run.outcome.stop {
        Some(Stop::Interrupted { .. }) => return Err(Interrupted(dir.display().to_string()).into()),
        Some(stop) => bail!("{stop} (the records up to that point are in {})", records.display()),
        None => {}
    }
    Ok(())
}
