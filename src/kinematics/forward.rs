//! Forward kinematics: the pose from the actuator positions, by Newton–Raphson on l(x) = l with
//! the Jacobian ∂l/∂x = J_E (eq. 5) and a backtracking line search.

use nalgebra::Vector6;

use super::{PoseKinematics, check_finite, in_stroke};
use crate::error::{Error, Result};
use crate::legs::Mechanism;

/// Controls of the Newton–Raphson iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForwardKinematicsOptions {
    /// Converged when max_i |l_i(x) − l_i| ≤ tolerance, m.
    pub tolerance: f64,
    /// Newton steps allowed.
    pub max_iterations: usize,
}

impl Default for ForwardKinematicsOptions {
    fn default() -> Self {
        // Newton converges quadratically near the solution: from the home pose, poses of the
        // workspace take 4–6 steps, so 50 only bounds pathological starts.
        Self { tolerance: 1e-12, max_iterations: 50 }
    }
}

/// Halvings of the Newton step tried before giving up on an iteration.
const MAX_BACKTRACKS: usize = 40;

/// Forward kinematics from the home pose, to 1e-12 m in l.
pub fn forward_kinematics<M: AsRef<Mechanism> + ?Sized>(model: &M, l: &Vector6<f64>) -> Result<Vector6<f64>> {
    let home = model.as_ref().home;
    forward_kinematics_from(model, l, &home, &ForwardKinematicsOptions::default())
}

/// Forward kinematics from a given guess. The solution found is the assembly mode reached by
/// Newton's method from `guess` (the nearest one in practice); it is verified: on success
/// max_i |l_i(x) − l_i| ≤ `options.tolerance`, and otherwise the error reports the residual.
pub fn forward_kinematics_from<M: AsRef<Mechanism> + ?Sized>(
    model: &M,
    l: &Vector6<f64>,
    guess: &Vector6<f64>,
    options: &ForwardKinematicsOptions,
) -> Result<Vector6<f64>> {
    check_finite("actuator positions", l)?;
    let mechanism = model.as_ref();
    if let Some(i) = (0..6).find(|&i| !in_stroke(l[i], mechanism.stroke(i))) {
        let [min, max] = mechanism.stroke(i);
        return Err(Error::OutsideStroke {
            leg: i + 1,
            angular: mechanism.kind() == crate::LegKind::Rus,
            length: l[i],
            min,
            max,
        });
    }
    let mut x = *guess;
    let mut pk = PoseKinematics::new_ignoring_stroke(mechanism, &x)?;
    let mut residual = (pk.l - l).amax();
    for iteration in 0..options.max_iterations {
        if residual <= options.tolerance {
            pk.check_stroke(mechanism)?;
            return Ok(x);
        }
        let step = -pk.platform_velocity(&(pk.l - l));
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..MAX_BACKTRACKS {
            let trial = x + step * alpha;
            if let Ok(trial_pk) = PoseKinematics::new_ignoring_stroke(mechanism, &trial) {
                let trial_residual = (trial_pk.l - l).amax();
                if trial_residual < residual {
                    x = trial;
                    pk = trial_pk;
                    residual = trial_residual;
                    accepted = true;
                    break;
                }
            }
            alpha *= 0.5;
        }
        if !accepted {
            return Err(Error::NotConverged {
                iterations: iteration + 1,
                residual,
                tolerance: options.tolerance,
            });
        }
    }
    if residual <= options.tolerance {
        pk.check_stroke(mechanism)?;
        return Ok(x);
    }
    Err(Error::NotConverged { iterations: options.max_iterations, residual, tolerance: options.tolerance })
}
