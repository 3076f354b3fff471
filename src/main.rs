//! `pardyn`: kinematics and dynamics of RCID-type 6-dof parallel manipulators from the command line.

// `!(x >= limit)` is how the checks reject NaN along with values below the limit.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Kinematics and dynamics of 6-dof parallel manipulators of the RCID family (Lopes & Almeida,
/// 2008). All values SI: m, rad, kg, s, N. Tables are CSV with a header row; columns are found by
/// name and input columns a command does not write are copied through; `-` is standard input or
/// output. A file output is replaced only when the command succeeds.
///
/// Exit status: 0 success; 1 an error (the message says what and where: the line, the column,
/// the leg); 2 a wrong command line; 3 `--on-error skip` skipped rows (all others written);
/// 130 stopped by a signal (SIGINT, SIGTERM, SIGHUP: no temporary left; a simulation's results so
/// far written, marked as interrupted). A closed output pipe ends the command quietly with 0.
#[derive(Debug, Parser)]
#[command(name = "pardyn", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// The main job: plan the workspace tour, its inverse dynamics, simulate computed-torque and
    /// PD control, and write a results folder with CSV, plots and a summary.
    Demo(cli::demo::DemoArgs),
    /// Simulate the manipulator under a controller along a trajectory (the general demo).
    Simulate(Box<cli::simulate::SimulateArgs>),
    /// An exciting trajectory for identification: a Fourier series optimized for the condition
    /// number of the base regressor, inside the workspace, the strokes and the limits.
    Excite(cli::excite::ExciteArgs),
    /// Identify the robot's dynamic parameters (inertias, friction) from its log of encoder
    /// positions and actuator forces, and write the identified model file.
    Identify(Box<cli::identify::IdentifyArgs>),
    /// Write a built-in trajectory (tour, circle, oscillation, hold) as CSV with its derivatives.
    Trajectory(cli::trajectory::TrajectoryArgs),
    /// Print a model file (the built-in RCID, or the validated --model): a template to edit.
    Model(cli::model::ModelArgs),
    /// Pose x,y,z,psi,theta,phi → actuator positions l1..l6.
    InverseKinematics(cli::inverse_kinematics::InverseKinematicsArgs),
    /// Actuator positions l1..l6 → pose x,y,z,psi,theta,phi (Newton–Raphson).
    ForwardKinematics(cli::forward_kinematics::ForwardKinematicsArgs),
    /// Pose, dx..dphi, ddx..ddphi [, fx..mz] → actuator forces tau1..tau6 and l, dl, ddl.
    InverseDynamics(cli::inverse_dynamics::InverseDynamicsArgs),
    /// Pose, dx..dphi, tau1..tau6 [, fx..mz] → platform acceleration ddx..ddphi.
    ForwardDynamics(cli::forward_dynamics::ForwardDynamicsArgs),
    /// Write the model as a MuJoCo MJCF file (slide actuators, universal joints, free platform,
    /// spherical joints as connect constraints).
    ExportMjcf(cli::export_mjcf::ExportMjcfArgs),
    /// The robot in 3D in one self-contained HTML page (three.js): at a pose, along a simulation
    /// (time slider, play/pause, q and tau), over a workspace map.
    View(cli::view::ViewArgs),
    /// The workspace on a grid (constant orientation or a tilt cone): volume and its convergence,
    /// what limits each boundary cell, slices as heat maps, the reachable tilt per direction.
    Workspace(cli::workspace::WorkspaceArgs),
    /// Per pose: the conditioning index, the singularity measures, and the worst-direction
    /// force, moment, speeds and resolution errors for the actuator ratings given.
    Capability(cli::capability::CapabilityArgs),
    /// A trajectory against every limit: reach, strokes (each leg's margin), singularities (the
    /// worst conditioning and where), actuator speeds and forces; fails when one is exceeded.
    Check(cli::check::CheckArgs),
    /// A design sweep: the workspace volume, conditioning and force capability over a grid of
    /// geometric parameters (radii, half-angles, link length, rail inclination), on every core.
    Sweep(cli::sweep::SweepArgs),
    /// The control loop: a fixed-rate model-based controller that talks to a robot (or `pardyn
    /// plant`) over UDP (docs/protocol.md), with a watchdog, limits and telemetry.
    Control(Box<cli::control::ControlArgs>),
    /// A simulated robot on UDP that speaks the control protocol (docs/protocol.md): it takes
    /// its controller's commands, integrates the model and sends its actuators' state back.
    Plant(cli::plant::PlantArgs),
    /// Operation counts: the paper's Table 2 next to pardyn's measured counts.
    Ops(cli::ops::OpsArgs),
    /// Time the main calls on this machine (ns per call) and the batch throughput.
    Bench(cli::bench::BenchArgs),
}

fn run(cli: &Cli) -> anyhow::Result<()> {
    match &cli.command {
        Command::Demo(a) => cli::demo::run(a),
        Command::Simulate(a) => cli::simulate::run(a),
        Command::Excite(a) => cli::excite::run(a),
        Command::Identify(a) => cli::identify::run(a),
        Command::Trajectory(a) => cli::trajectory::run(a),
        Command::Model(a) => cli::model::run(a),
        Command::InverseKinematics(a) => cli::inverse_kinematics::run(a),
        Command::ForwardKinematics(a) => cli::forward_kinematics::run(a),
        Command::InverseDynamics(a) => cli::inverse_dynamics::run(a),
        Command::ForwardDynamics(a) => cli::forward_dynamics::run(a),
        Command::ExportMjcf(a) => cli::export_mjcf::run(a),
        Command::View(a) => cli::view::run(a),
        Command::Workspace(a) => cli::workspace::run(a),
        Command::Capability(a) => cli::capability::run(a),
        Command::Check(a) => cli::check::run(a),
        Command::Sweep(a) => cli::sweep::run(a),
        Command::Control(a) => cli::control::run(a),
        Command::Plant(a) => cli::plant::run(a),
        Command::Ops(a) => cli::ops::run(a),
        Command::Bench(a) => cli::bench::run(a),
    }
}

/// True when the error is a closed output pipe (`pardyn … | head`), which is not a failure.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    }) || e.chain().any(|c| {
        c.downcast_ref::<csv::Error>().is_some_and(
            |ce| matches!(ce.kind(), csv::ErrorKind::Io(io) if io.kind() == std::io::ErrorKind::BrokenPipe),
        )
    })
}

/// Whether `token` is a negative number or a comma-separated list that starts with one
/// (`-0.01`, `-1e-3`, `-0.1,0,0.2`): never one of pardyn's flags, always an option's value.
fn is_negative_value(token: &str) -> bool {
    let rest = match token.strip_prefix('-') {
        Some(r) => r,
        None => return false,
    };
    let first = rest.split(',').next().unwrap_or("");
    (first.starts_with(|c: char| c.is_ascii_digit()) || first.starts_with('.'))
        && first.parse::<f64>().is_ok()
}

/// The command line with every negative value joined to its option (`--hold-offset -0.01` →
/// `--hold-offset=-0.01`), so that negative numbers need no `=`.
fn with_negative_values(args: impl Iterator<Item = std::ffi::OsString>) -> Vec<std::ffi::OsString> {
    let mut out: Vec<std::ffi::OsString> = Vec::new();
    for arg in args {
        let joined = match (out.last().and_then(|p| p.to_str()), arg.to_str()) {
            (Some(prev), Some(value))
                if prev.starts_with("--") && !prev.contains('=') && is_negative_value(value) =>
            {
                Some(format!("{prev}={value}"))
            }
            _ => None,
        };
        match joined {
            Some(j) => *out.last_mut().expect("checked") = j.into(),
            None => out.push(arg),
        }
    }
    out
}

/// The commands whose `-o` was once their results folder (`--output-dir`); everywhere else `-o`
/// is `--output`, a file.
const OLD_FOLDER_SHORT: [&str; 2] = ["sweep", "workspace"];

/// Warns about an old spelling: `-o` for a results folder.
fn warn_old_spellings(args: &[std::ffi::OsString]) {
    let command = args.get(1).and_then(|a| a.to_str());
    let short_o = args.iter().skip(2).any(|a| a.to_str().is_some_and(|a| a == "-o" || a.starts_with("-o")));
    if let Some(c) = command.filter(|c| OLD_FOLDER_SHORT.contains(c))
        && short_o
    {
        eprintln!(
            "pardyn: warning: `{c} -o` is an old spelling of `--output-dir` (a folder); give `--output-dir`: \
             in every other command -o is --output, a file"
        );
    }
}

fn main() -> ExitCode {
    let args = with_negative_values(std::env::args_os());
    warn_old_spellings(&args);
    let cli = Cli::parse_from(args);
    // SIGINT, SIGTERM and SIGHUP: long commands stop at their next check, and no temporary
    // output is left behind.
    cli::files::catch_signals();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) if e.downcast_ref::<cli::run::Interrupted>().is_some() || cli::files::interrupted() => {
            eprintln!("pardyn: {e:#}");
            ExitCode::from(cli::files::SIGNAL_STATUS as u8)
        }
        Err(e) if e.downcast_ref::<cli::table::SkippedRows>().is_some() => {
            eprintln!("pardyn: {e:#}");
            ExitCode::from(3)
        }
        Err(e) => {
            eprintln!("pardyn: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
