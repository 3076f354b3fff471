//! Forward simulation of the manipulator under a controller: the state (x, ẋ) integrated from
//! the fast forward dynamics, the controller sampled at its own rate with a zero-order hold, an
//! environment wrench evaluated continuously. A run that meets an end-stop, a singularity or an
//! actuator force above the limit stops there with a message, and keeps what was computed.
//!
//! Know the plant: under constant actuator forces the RCID is open-loop unstable about its
//! balanced home pose (disturbances grow with e-folding times of roughly 80–200 ms), so forces
//! replayed open loop track a trajectory only over a short horizon; longer runs need feedback.

pub mod contact;
pub mod control;
pub mod integrators;

pub use contact::{Environment, FreeSpace, Wall};
pub use control::{ActuatorPd, ComputedTorque, Controller, Feedforward, Impedance, Measurement};
pub use integrators::{State, StepStats, Tolerances, rk4_step};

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

/// Runs the closed loop from `initial` for `config.duration` s. `progress` is called after each
/// tick with the simulated time.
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
            let reference = trajectory.sample(t);
            let m = Measurement { t, state: &state, reference: &reference, wrench: &wrench };
            let tau = match controller.control(&m) {
                Ok(tau) => tau,
                Err(error) => break 'run Some(Stop::Controller { time: t, error }),
            };
            records.push(Record { t, state, reference, tau, l: pk.l, l_dot: pk.j_e * state.x_dot, wrench });
            let limit = config.force_limit.unwrap_or(f64::INFINITY);
            if let Some(i) = (0..6).find(|&i| tau[i].abs() > limit) {
                break 'run Some(Stop::Saturation { time: t, actuator: i + 1, force: tau[i], limit });
            }
            progress(t);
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
    Outcome { records, stop, stats }
}
