//! `pardyn demo`: the main job, on the built-in RCID or any `--model`. Plans the tour of the
//! model's task workspace, computes its actuator forces by inverse dynamics, simulates the
//! manipulator under computed-torque control and under the actuator-space PD baseline, and writes
//! a results folder with the time histories (CSV), plots (PNG and SVG) and a summary.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Result, anyhow};
use clap::Args;
use nalgebra::Vector6;

use pardyn::simulate::{ActuatorPd, ComputedTorque, Config, FreeSpace, Integrator, State};
use pardyn::trajectory::{Trajectory, check_reachable, workspace_tour};

use super::run::{
    Interrupted, catch_interrupts, plan, plot_planned_forces, plot_runs, results_dir, run_simulation,
    summary_of, write_text,
};

/// Arguments of `pardyn demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    #[command(flatten)]
    model: super::ModelArg,
    /// Folder for the results (created if needed).
    #[arg(long, default_value = "pardyn-demo")]
    output_dir: PathBuf,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// Seconds per move of the tour (each of the 24 moves, rest to rest).
const MOVE_TIME: f64 = 0.4;
/// Control period, s (1 kHz).
const CONTROL_PERIOD: f64 = 1e-3;
/// Integration step, s.
const STEP: f64 = 2.5e-4;

/// Runs the subcommand.
pub fn run(args: &DemoArgs) -> Result<()> {
    let start = Instant::now();
    let model = args.model.load()?;
    let dir = results_dir(&args.output_dir)?;
    let [radius, angle] = pardyn::task_space::task_workspace(&model);
    let tour = workspace_tour(&model, MOVE_TIME);
    check_reachable(&model, &tour, CONTROL_PERIOD).map_err(|e| anyhow!("{e}"))?;
    let planned = plan(&model, &tour, CONTROL_PERIOD, &dir.join("planned_forces.csv"))?;
    plot_planned_forces(&dir, &planned, &model)?;

    let s0 = tour.sample(0.0);
    let initial = State { x: s0.x, x_dot: s0.x_dot };
    let config = Config {
        duration: tour.duration(),
        control_period: CONTROL_PERIOD,
        integrator: Integrator::Rk4 { step: STEP },
        force_limit: None,
    };
    // Critically damped task-space poles at 20 rad/s.
    let mut ct = ComputedTorque {
        model: model.clone(),
        kp: Vector6::repeat(ComputedTorque::DEFAULT_KP),
        kd: Vector6::repeat(ComputedTorque::DEFAULT_KD),
    };
    // Each actuator's PD about its planned position: the RCID's gains, scaled by the actuator-space
    // inertia so that every model's loop has the same bandwidth.
    let mut pd = ActuatorPd::for_model(&model);
    let (kp, kd) = (pd.kp, pd.kd);
    catch_interrupts();
    let ct_run = run_simulation(
        "computed torque",
        &model,
        &tour,
        &mut ct,
        &FreeSpace,
        initial,
        &config,
        args.quiet,
        &dir.join("simulation_computed_torque.csv"),
    )?;
    let pd_run = run_simulation(
        "actuator PD",
        &model,
        &tour,
        &mut pd,
        &FreeSpace,
        initial,
        &config,
        args.quiet,
        &dir.join("simulation_actuator_pd.csv"),
    )?;
    plot_runs(&dir, &[("computed torque", &ct_run.outcome), ("actuator PD", &pd_run.outcome)], &model)?;
    for (file, label, run) in [
        ("view_computed_torque.html", "computed torque", &ct_run),
        ("view_actuator_pd.html", "actuator PD", &pd_run),
    ] {
        let title = format!("{}, {label}: the demo's tour", model.kind().name());
        let html = super::view::run_page(&model, &run.outcome.records, &title)?;
        write_text(&dir.join(file), &html)?;
    }

    let planned_peak =
        planned.forces.iter().fold(Vector6::<f64>::zeros(), |p, f| p.zip_map(&f.tau, |a, b| a.max(b.abs())));
    let name = args.model.model.as_ref().map_or("the RCID".to_string(), |p| p.display().to_string());
    let mut text = format!(
        "pardyn demo: task-workspace tour of {name}, a {} ({} moves of {MOVE_TIME} s, {:.1} s: +-{:.1} mm along x, y, z and +-{:.1} deg about x, y, z)\n\
         task workspace {}\n\
         control at {:.0} Hz, RK4 step {:.2} ms; results in {}\n\n",
        model.kind().name(),
        24,
        tour.duration(),
        radius * 1e3,
        angle.to_degrees(),
        if model.workspace().is_some() {
            "from the model file ([mechanism] workspace)".to_string()
        } else {
            format!(
                "found by pardyn (the file gives none): [{radius:.6}, {angle:.6}], {:.0} % of the probed limits",
                pardyn::task_space::MARGIN * 100.0
            )
        },
        1.0 / CONTROL_PERIOD,
        STEP * 1e3,
        dir.display()
    );
    let unit = model.kind().force_unit();
    text += &format!(
        "planned (inverse dynamics): peak |tau| per actuator ({unit}): {}\n\n",
        planned_peak.iter().map(|v| format!("{v:.3}")).collect::<Vec<_>>().join(", ")
    );
    text += &summary_of("computed torque (Kp 400 1/s^2, Kd 40 1/s)", &ct_run, &model);
    let q_unit = model.kind().coordinate_unit();
    text += &summary_of(
        &format!(
            "actuator PD + gravity compensation (Kp {kp:.4} {unit}/{q_unit}, Kd {kd:.4} {unit} s/{q_unit})"
        ),
        &pd_run,
        &model,
    );
    text += &format!(
        "\nfiles: planned_forces.csv, simulation_computed_torque.csv, simulation_actuator_pd.csv, summary.txt,\n\
         plots (png and svg): pose, tracking_error, actuator_forces, actuator_forces_inertial, actuator_positions\n\
         3D views (open in a browser): view_computed_torque.html, view_actuator_pd.html\n\
         total wall time {:.2} s\n",
        start.elapsed().as_secs_f64()
    );
    write_text(&dir.join("summary.txt"), &text)?;
    super::say(&text)?;
    let interrupted = |r: &super::run::RunResult| {
        matches!(r.outcome.stop, Some(pardyn::simulate::Stop::Interrupted { .. }))
    };
    if interrupted(&ct_run) || interrupted(&pd_run) {
        return Err(Interrupted(dir.display().to_string()).into());
    }
    Ok(())
}
