//! Forward simulation of the manipulator under a controller: the state (x, ẋ) integrated from
//! the fast forward dynamics, the controller sampled at its own rate with a zero-order hold, an
//! environment wrench evaluated continuously. A run that meets an end-stop, a singularity or an
//! actuator force above the limit stops there with a message, and keeps what was computed.
//!
//! The reference is sampled as the run goes and checked at each tick (an unreachable reference
//! stops the run at that time). Past the end of the trajectory it holds the final pose at rest
//! (zero velocity and acceleration), so that a run longer than its trajectory settles there.
//! [`simulate_streaming`] hands each record to the caller as it is made (bounded memory for any
//! duration, and a way to stop); [`simulate`] collects them.
//!
//! Know the plant: under constant actuator forces the RCID is open-loop unstable about its
//! balanced home pose (disturbances grow with e-folding times of roughly 80–200 ms), so forces
//! replayed open loop track a trajectory only over a short horizon; longer runs need feedback.

pub mod contact;
pub mod control;
pub mod integrators;
pub mod metrics;

pub use contact::{Environment, FreeSpace, Wall};
pub use control::{
    ActuatorPd, ComputedTorque, Controller, ControllerKind, Feedforward, ForceTable, Gains, Impedance,
    Measurement, build_controller,
};
pub use integrators::{State, StepStats, Tolerances, rk4_step};
pub use metrics::{Metrics, MetricsSum};

use std::ops::ControlFlow;

use nalgebra::{SVector, Vector6};

use crate::dynamics::forward_dynamics_fast;
use crate::error::Error;
use crate::kinematics::PoseKinematics;
use crate::model::Model;
use crate::trajectory::{Sample, Trajectory};

/// How the state is advanced between control ticks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Classical RK4 with a fixed step (s); the control period must be a multiple of it.
    Rk4 {
        /// Step, s.
        step: f64,
    },
    /// Dormand–Prince 5(4) with error control.
    Dopri5(Tolerances),
}

/// Settings of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// Simulated time, s.
    pub duration: f64,
    /// Control period (1 / control rate), s.
    pub control_period: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Largest |τ_i| the actuators can give, N; a command above it stops the run.
    pub force_limit: Option<f64>,
}

/// One control tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record {
    /// Time, s.
    pub t: f64,
    /// Simulated state.
    pub state: State,
    /// Reference.
    pub reference: Sample,
    /// Commanded actuator forces, N (held until the next tick).
    pub tau: Vector6<f64>,
    /// Actuator positions, m.
    pub l: Vector6<f64>,
    /// Actuator rates, m/s.
    pub l_dot: Vector6<f64>,
    /// Wrench of the environment on the platform.
    pub wrench: Vector6<f64>,
}

/// Why a run ended early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Stop {
    /// The plant left the reachable set or the stroke (an end-stop) or met a singularity.
    #[error("the simulation stopped at t = {time:.4} s: {error}")]
    Plant {
        /// Time, s.
        time: f64,
        /// What happened (names the leg).
        error: Error,
    },
    /// The controller could not compute forces (its model met the error).
    #[error("the controller failed at t = {time:.4} s: {error}")]
    Controller {
        /// Time, s.
        time: f64,
        /// What happened.
        error: Error,
    },
    /// The reference itself is out of reach (outside the stroke, unreachable or singular).
    #[error("the reference is out of reach at t = {time:.4} s: {error}")]
    Reference {
        /// Time, s.
        time: f64,
        /// What happened (names the leg).
        error: Error,
    },
    /// The caller stopped the run (Ctrl-C at the command line).
    #[error("interrupted at t = {time:.4} s")]
    Interrupted {
        /// Time of the last record, s.
        time: f64,
    },
    /// An actuator was commanded above its force limit.
    #[error("actuator {actuator} saturated at t = {time:.4} s: commanded {force:.3} N, limit {limit:.3} N")]
    Saturation {
        /// Time, s.
        time: f64,
        /// Actuator 1..6.
        actuator: usize,
        /// The command, N.
        force: f64,
        /// The limit, N.
        limit: f64,
    },
}

/// The result of a run: the records up to the end or the stop.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// One record per control tick.
    pub records: Vec<Record>,
    /// `None` when the run reached its duration.
    pub stop: Option<Stop>,
    /// Steps of the adaptive integrator (zero for RK4).
    pub stats: StepStats,
}

/// How a streamed run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// `None` when the run reached its duration.
    pub stop: Option<Stop>,
    /// Steps of the adaptive integrator (zero for RK4).
    pub stats: StepStats,
    /// Records made.
    pub records: u64,
}

/// The reference at time t: the trajectory's sample, or past its end its final pose at rest.
pub fn reference_at(trajectory: &dyn Trajectory, t: f64) -> Sample {
    let end = trajectory.duration();
    if t <= end {
        trajectory.sample(t)
    } else {
        Sample { x: trajectory.sample(end).x, x_dot: Vector6::zeros(), x_ddot: Vector6::zeros() }
    }
}

/// Runs the closed loop from `initial` for `config.duration` s, collecting the records.
/// `progress` is called after each tick with the simulated time.
pub fn simulate(
    plant: &Model,
    trajectory: &dyn Trajectory,
    controller: &mut dyn Controller,
    environment: &dyn Environment,
    initial: State,
    config: &Config,
    progress: &mut dyn FnMut(f64),
) -> Outcome {
    let ticks = (config.duration / config.control_period).round() as usize;
    // Reserve for the run, but never more than a million records up front (a huge duration must
    // not abort on allocation before the first step).
    let mut records = Vec::with_capacity(ticks.saturating_add(1).min(1 << 20));
    let run = simulate_streaming(plant, trajectory, controller, environment, initial, config, &mut |r| {
        records.push(*r);
        progress(r.t);
        ControlFlow::Continue(())
    });
    Outcome { records, stop: run.stop, stats: run.stats }
}

/// Runs the closed loop from `initial` for `config.duration` s, handing each record to
/// `on_record` as it is made; `ControlFlow::Break` stops the run ([`Stop::Interrupted`]).
pub fn simulate_streaming(
    plant: &Model,
    trajectory: &dyn Trajectory,
    controller: &mut dyn Controller,
    environment: &dyn Environment,
    initial: State,
    config: &Config,
    on_record: &mut dyn FnMut(&Record) -> ControlFlow<()>,
) -> Run {
    let ticks = (config.duration / config.control_period).round() as u64;
    let mut made = 0u64;
    let mut stats = StepStats::default();
    let mut state = initial;
    let mut h = config.control_period / 4.0;
    let stop = 'run: {
        for k in 0..=ticks {
            let t = k as f64 * config.control_period;
            let pk = match PoseKinematics::new(plant, &state.x) {
                Ok(pk) => pk,
                Err(error) => break 'run Some(Stop::Plant { time: t, error }),
            };
            let wrench = environment.wrench(&state.x, &state.x_dot);
            let reference = reference_at(trajectory, t);
            if let Err(error) = PoseKinematics::new(plant, &reference.x) {
                break 'run Some(Stop::Reference { time: t, error });
            }
            let m =
                Measurement { t, state: &state, reference: &reference, wrench: &wrench, kinematics: None };
            let tau = match controller.control(&m) {
                Ok(tau) => tau,
                Err(error) => break 'run Some(Stop::Controller { time: t, error }),
            };
            let record = Record { t, state, reference, tau, l: pk.l, l_dot: pk.j_e() * state.x_dot, wrench };
            made += 1;
            let wanted = on_record(&record);
            let limit = config.force_limit.unwrap_or(f64::INFINITY);
            if let Some(i) = (0..6).find(|&i| tau[i].abs() > limit) {
                break 'run Some(Stop::Saturation { time: t, actuator: i + 1, force: tau[i], limit });
            }
            if wanted.is_break() {
                break 'run Some(Stop::Interrupted { time: t });
            }
            if k == ticks {
                break;
            }
            let mut f = |_t: f64, y: &SVector<f64, 12>| -> Result<SVector<f64, 12>, Error> {
                let s = integrators::unpack(y);
                let w = environment.wrench(&s.x, &s.x_dot);
                let acc = forward_dynamics_fast(plant, &s.x, &s.x_dot, &tau, Some(&w))?;
                Ok(SVector::<f64, 12>::from_fn(|i, _| if i < 6 { s.x_dot[i] } else { acc[i - 6] }))
            };
            let y0 = integrators::pack(&state);
            let advanced = match config.integrator {
                Integrator::Rk4 { step } => {
                    let n = (config.control_period / step).round().max(1.0) as usize;
                    let dt = config.control_period / n as f64;
                    (0..n).try_fold(y0, |y, j| integrators::rk4(&mut f, t + j as f64 * dt, &y, dt))
                }
                Integrator::Dopri5(tol) => {
                    integrators::dopri5(&mut f, t, t + config.control_period, &y0, &mut h, &tol, &mut stats)
                }
            };
            match advanced {
                Ok(y) => state = integrators::unpack(&y),
                Err(error) => break 'run Some(Stop::Plant { time: t, error }),
            }
        }
        None
    };
    Run { stop, stats, records: made }
}
