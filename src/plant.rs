//! A simulated robot that takes the protocol's commands (`pardyn::protocol`) and gives its
//! robot states: the model's forward dynamics integrated by RK4, the command held between
//! commands (a zero-order hold, as a drive applies its last setpoint). `pardyn plant` runs it on
//! a UDP socket at a fixed rate.

use nalgebra::Vector6;

use crate::dynamics::inverse_dynamics_fast;
use crate::error::Result;
use crate::kinematics::PoseKinematics;
use crate::model::Model;
use crate::protocol::{Command, CommandMode, RobotState};
use crate::simulate::control::ActuatorPd;
use crate::simulate::integrators::{State, rk4_step};

/// The simulated robot.
#[derive(Debug, Clone)]
pub struct Plant {
    model: Model,
    state: State,
    command: Option<Command>,
    /// K_p and K_d of the drives' own position loop (position mode), per actuator (N/m and
    /// N·s/m, or per rad for 6-RUS): [`ActuatorPd::default_gains`], scaled from the model.
    pub position_gains: (f64, f64),
    /// Simulated time, s.
    pub t: f64,
}

impl Plant {
    /// The robot at the model's home pose, at rest, with no command yet.
    pub fn new(model: Model) -> Self {
        let state = State { x: model.home_pose(), x_dot: Vector6::zeros() };
        let position_gains = ActuatorPd::default_gains(&model);
        Plant { model, state, command: None, position_gains, t: 0.0 }
    }

    /// The pose and pose rate.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Takes `command` from now on, until the next.
    pub fn command(&mut self, command: Command) {
        self.command = Some(command);
    }

    /// The actuator forces the drives apply now: the held command's (in position mode its
    /// feedforward plus the drives' PD about its q, q̇; zero in zero-force mode), or before any
    /// command the forces that hold the robot's weight at its pose (a robot on its brakes).
    pub fn forces(&self) -> Result<Vector6<f64>> {
        let Some(c) = &self.command else {
            let zero = Vector6::zeros();
            return inverse_dynamics_fast(&self.model, &self.state.x, &zero, &zero, None);
        };
        Ok(match c.mode {
            CommandMode::Force | CommandMode::SafeHold => Vector6::from(c.tau),
            CommandMode::Zero => Vector6::zeros(),
            CommandMode::Position => {
                let (q, q_dot) = self.actuators()?;
                let (kp, kd) = self.position_gains;
                Vector6::from(c.tau) + (Vector6::from(c.q) - q) * kp + (Vector6::from(c.q_dot) - q_dot) * kd
            }
        })
    }

    /// Advances the simulation by `dt` s in `substeps` RK4 steps, the forces evaluated at the start
    /// of each step. An error (a pose out of reach, a stroke left, a singularity) leaves the state
    /// where the last whole step put it.
    pub fn advance(&mut self, dt: f64, substeps: usize) -> Result<()> {
        let h = dt / substeps.max(1) as f64;
        for _ in 0..substeps.max(1) {
            let tau = self.forces()?;
            self.state = rk4_step(&self.model, &self.state, &tau, None, h)?;
            self.t += h;
        }
        Ok(())
    }

    /// The actuators' positions and rates: q by inverse kinematics, q̇ = J_E ẋ.
    pub fn actuators(&self) -> Result<(Vector6<f64>, Vector6<f64>)> {
        let pk = PoseKinematics::new(&self.model, &self.state.x)?;
        Ok((pk.l, pk.j_e * self.state.x_dot))
    }

    /// The robot state a robot sends: q, q̇ and the forces applied (measured, as a drive's
    /// current sensor gives them).
    pub fn robot_state(&self) -> Result<RobotState> {
        let (q, q_dot) = self.actuators()?;
        let tau = self.forces()?;
        Ok(RobotState { q: q.into(), q_dot: q_dot.into(), tau: tau.into(), tau_valid: true })
    }
}
