//! A simulated robot that takes the protocol's commands (`pardyn::protocol`) and gives its
//! robot states: the model's forward dynamics integrated by RK4, the command held between
//! commands (a zero-order hold, as a drive applies its last setpoint). `pardyn plant` runs it on
//! a UDP socket at a fixed rate.

use nalgebra::Vector6;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use crate::dynamics::inverse_dynamics_fast;
use crate::error::Result;
use crate::kinematics::PoseKinematics;
use crate::model::Model;
use crate::protocol::{Command, CommandMode, RobotState};
use crate::simulate::control::ActuatorPd;
use crate::simulate::integrators::{State, rk4_step};

/// What a real robot adds to the ideal one, each off by default.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Imperfections {
    /// Standard deviation of the Gaussian noise on every measured q (m, or rad for 6-RUS); the
    /// rates get it times √2 · rate, as a difference of two noisy readings would.
    pub noise: f64,
    /// The encoders' resolution: measured q rounded to multiples of it (m or rad; 0 for none).
    pub quantization: f64,
    /// The drives' force limit: the applied forces clamped to ±this (N or N·m; `None` for none).
    pub saturation: Option<f64>,
    /// The step rate the noise on the rates is scaled with, Hz.
    pub rate: f64,
    /// Seed of the noise.
    pub seed: u64,
}

/// A standard normal draw (Box–Muller; the `rand` crate has no normal distribution without
/// `rand_distr`, and one draw per coordinate needs no more).
fn normal(rng: &mut StdRng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]: ln finite
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The simulated robot.
#[derive(Debug)]
pub struct Plant {
    model: Model,
    imperfections: Imperfections,
    rng: StdRng,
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
        Self::with_imperfections(model, Imperfections::default())
    }

    /// The robot with the imperfections given.
    pub fn with_imperfections(model: Model, imperfections: Imperfections) -> Self {
        let state = State { x: model.home_pose(), x_dot: Vector6::zeros() };
        let position_gains = ActuatorPd::default_gains(&model);
        let rng = StdRng::seed_from_u64(imperfections.seed);
        Plant { model, imperfections, rng, state, command: None, position_gains, t: 0.0 }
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
    /// With a saturation, they are clamped to it.
    pub fn forces(&self) -> Result<Vector6<f64>> {
        let tau = self.commanded_forces()?;
        Ok(match self.imperfections.saturation {
            Some(limit) => tau.map(|v| v.clamp(-limit, limit)),
            None => tau,
        })
    }

    fn commanded_forces(&self) -> Result<Vector6<f64>> {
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
        Ok((pk.l, pk.j_e() * self.state.x_dot))
    }

    /// The robot state a robot sends: q, q̇ as its sensors read them (with the noise and the
    /// encoders' quantization) and the forces applied (as a drive's current sensor gives them).
    pub fn robot_state(&mut self) -> Result<RobotState> {
        let (mut q, mut q_dot) = self.actuators()?;
        let im = self.imperfections;
        if im.noise > 0.0 {
            let rate_noise = im.noise * std::f64::consts::SQRT_2 * im.rate;
            for i in 0..6 {
                q[i] += im.noise * normal(&mut self.rng);
                q_dot[i] += rate_noise * normal(&mut self.rng);
            }
        }
        if im.quantization > 0.0 {
            q = q.map(|v| (v / im.quantization).round() * im.quantization);
        }
        let tau = self.forces()?;
        Ok(RobotState { q: q.into(), q_dot: q_dot.into(), tau: tau.into(), tau_valid: true })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The encoders read the nearest count: with a resolution of 1 mm, each measured q is the
    /// multiple of 1 mm nearest the true one (within half a count, not a count below it).
    #[test]
    fn the_encoders_read_the_nearest_count() {
        let model = Model::preset("gough-stewart").unwrap();
        let count = 1e-3;
        let mut plant = Plant::with_imperfections(
            model,
            Imperfections { quantization: count, rate: 1000.0, ..Default::default() },
        );
        let (q, _) = plant.actuators().unwrap();
        let read = plant.robot_state().unwrap().q;
        for i in 0..6 {
            let n = read[i] / count;
            assert!((n - n.round()).abs() < 1e-6, "leg {}: {} is not on a count", i + 1, read[i]);
            assert!(
                (read[i] - q[i]).abs() <= 0.5 * count * (1.0 + 1e-9),
                "leg {}: {} read {}",
                i + 1,
                q[i],
                read[i]
            );
        }
        // Some leg's true q lies in the upper half of its count, where truncation would read low.
        assert!((0..6).any(|i| (q[i] / count).fract() > 0.5), "{q}");
    }
}
