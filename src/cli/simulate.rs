//! `pardyn simulate`: the general form of the demo — a model, a trajectory, a controller and its
//! gains, an optional wall to push against — writing the time histories, plots and a summary.

use std::path::PathBuf;

use anyhow::{Result, anyhow, bail};
use clap::{Args, ValueEnum};
use nalgebra::{Vector3, Vector6};

use pardyn::simulate::{
    ActuatorPd, ComputedTorque, Config, Controller, Environment, Feedforward, FreeSpace, Impedance,
    Integrator, State, Tolerances, Wall,
};
use pardyn::trajectory::{Circle, Oscillation, Trajectory, Waypoints, check_reachable, workspace_tour};

use super::Io;
use super::run::{
    metrics, plot_runs, read_trajectory, results_dir, run_simulation, summary_of, write_records, write_text,
};

/// The controllers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ControllerKind {
    /// Computed torque in the task space: --kp (1/s²) and --kd (1/s) per pose coordinate.
    ComputedTorque,
    /// PD per actuator with gravity compensation: --kp (N/m), --kd (N·s/m).
    ActuatorPd,
    /// Impedance of the platform: --stiffness (N/m), --damping (N·s/m), --mass (kg).
    Impedance,
    /// Open loop: the inverse dynamics of the reference, no feedback (short horizons only).
    Feedforward,
}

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
    io: Io,
    /// Trajectory CSV (t and x..phi, optionally dx..dphi and ddx..ddphi); overrides --builtin.
    #[arg(long, value_name = "FILE.csv")]
    trajectory: Option<PathBuf>,
    /// Built-in trajectory when no file is given.
    #[arg(long, value_enum, default_value = "tour")]
    builtin: Builtin,
    /// z offset of the `hold` trajectory from home, m.
    #[arg(long, default_value_t = 0.0)]
    hold_offset: f64,
    /// Controller.
    #[arg(long, value_enum, default_value = "computed-torque")]
    controller: ControllerKind,
    /// Proportional gain (computed torque: 1/s²; actuator PD: N/m).
    #[arg(long)]
    kp: Option<f64>,
    /// Derivative gain (computed torque: 1/s; actuator PD: N·s/m).
    #[arg(long)]
    kd: Option<f64>,
    /// Impedance stiffness along x, y, z, N/m (about the axes: times r_P², N·m/rad).
    #[arg(long, default_value_t = 1500.0)]
    stiffness: f64,
    /// Impedance damping, N·s/m (about the axes: times r_P²).
    #[arg(long, default_value_t = 110.0)]
    damping: f64,
    /// Impedance apparent mass, kg (about the axes: times r_P²).
    #[arg(long, default_value_t = 2.0)]
    mass: f64,
    /// A ceiling (normal −z_B) at this height above the home position of P, m.
    #[arg(long)]
    wall_height: Option<f64>,
    /// Wall stiffness, N/m.
    #[arg(long, default_value_t = 2.0e4)]
    wall_stiffness: f64,
    /// Wall damping, N·s/m.
    #[arg(long, default_value_t = 20.0)]
    wall_damping: f64,
    /// Control rate, Hz.
    #[arg(long, default_value_t = 1000.0)]
    rate: f64,
    /// Integrator.
    #[arg(long, value_enum, default_value = "rk4")]
    integrator: IntegratorKind,
    /// RK4 step, s (default: a quarter of the control period).
    #[arg(long)]
    step: Option<f64>,
    /// Dopri5 relative tolerance.
    #[arg(long, default_value_t = 1e-8)]
    rtol: f64,
    /// Simulated time, s (default: the trajectory's duration).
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

/// Runs the subcommand.
pub fn run(args: &SimulateArgs) -> Result<()> {
    let model = args.io.model()?;
    let home = model.home_pose();
    let rate = positive("--rate", args.rate)?;
    let period = 1.0 / rate;
    non_negative("--payload-mismatch", args.payload_mismatch)?;
    let trajectory: Box<dyn Trajectory> = match &args.trajectory {
        Some(path) => Box::new(read_trajectory(path)?),
        None => builtin_trajectory(&model, args.builtin, args.hold_offset)?,
    };
    check_reachable(&model, trajectory.as_ref(), period).map_err(|e| anyhow!("{e}"))?;

    // The plant may carry an unmodelled payload; the controller keeps `model`.
    let plant = model.with_platform_scaled(1.0 + args.payload_mismatch)?;

    let r2 = model.mechanism().characteristic_length.powi(2);
    let per_axis = |v: f64| Vector6::new(v, v, v, v * r2, v * r2, v * r2);
    let mut controller: Box<dyn Controller> = match args.controller {
        ControllerKind::ComputedTorque => Box::new(ComputedTorque {
            model: model.clone(),
            kp: Vector6::repeat(non_negative("--kp", args.kp.unwrap_or(400.0))?),
            kd: Vector6::repeat(non_negative("--kd", args.kd.unwrap_or(40.0))?),
        }),
        ControllerKind::ActuatorPd => Box::new(ActuatorPd {
            model: model.clone(),
            kp: non_negative("--kp", args.kp.unwrap_or(3000.0))?,
            kd: non_negative("--kd", args.kd.unwrap_or(60.0))?,
        }),
        ControllerKind::Impedance => Box::new(Impedance {
            model: model.clone(),
            mass: per_axis(positive("--mass", args.mass)?),
            damping: per_axis(non_negative("--damping", args.damping)?),
            stiffness: per_axis(non_negative("--stiffness", args.stiffness)?),
        }),
        ControllerKind::Feedforward => Box::new(Feedforward { model: model.clone() }),
    };
    let wall = match args.wall_height {
        Some(h) => Some(Wall {
            point: Vector3::new(0.0, 0.0, home[2] + h),
            normal: Vector3::new(0.0, 0.0, -1.0),
            stiffness: non_negative("--wall-stiffness", args.wall_stiffness)?,
            damping: non_negative("--wall-damping", args.wall_damping)?,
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
        IntegratorKind::Dopri5 => {
            Integrator::Dopri5(Tolerances { relative: positive("--rtol", args.rtol)?, absolute: 1e-12 })
        }
    };
    let duration = positive("--duration", args.duration.unwrap_or(trajectory.duration()))?;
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
    let (outcome, wall_time) = run_simulation(
        name,
        &plant,
        trajectory.as_ref(),
        controller.as_mut(),
        environment,
        initial,
        &config,
        args.quiet,
    );
    write_records(&dir.join("simulation.csv"), &outcome)?;
    if !outcome.records.is_empty() {
        plot_runs(&dir, &[(name, &outcome)], &plant)?;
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
    text += &summary_of(name, &outcome, &metrics(&outcome, period), wall_time);
    if let (Some(last), Some(_)) = (outcome.records.last(), &wall) {
        text += &format!("  final contact force {:.4} N along -z_B\n", -last.wrench[2]);
    }
    text += &format!("results in {}\n", dir.display());
    write_text(&dir.join("summary.txt"), &text)?;
    print!("{text}");
    if let Some(stop) = &outcome.stop {
        bail!("{stop} (the records up to that point are in {})", dir.join("simulation.csv").display());
    }
    Ok(())
}
