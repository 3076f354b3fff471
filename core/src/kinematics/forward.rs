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
    forward_kinematics_into(model, l, guess, options, &mut PoseKinematics::zeroed())
}

/// [`forward_kinematics_from`] that leaves the kinematics of the pose it returns in `pk` (every
/// check of [`PoseKinematics::new`] passed), for a caller that needs them next (the control
/// loop's cycle). The iterates are formed in place, in `pk` and one scratch of the same kind, so
/// no pose kinematics is copied on the way (2 kB each: about 500 instructions a copy); after an
/// error `pk` is scratch.
pub fn forward_kinematics_into<M: AsRef<Mechanism> + ?Sized>(
    model: &M,
    l: &Vector6<f64>,
    guess: &Vector6<f64>,
    options: &ForwardKinematicsOptions,
    pk: &mut PoseKinematics<f64>,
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
    let mut scratch = PoseKinematics::zeroed();
    // The current iterate's kinematics and the trial's: the two buffers trade places on an
    // accepted step.
    let (mut current, mut trial) = (&mut *pk, &mut scratch);
    let mut in_scratch = false;
    let mut x = *guess;
    current.set_ignoring_stroke(mechanism, &x)?;
    let mut residual = (current.l - l).amax();
    for iteration in 0..options.max_iterations {
        if residual <= options.tolerance {
            break;
        }
        let step = -current.platform_velocity(&(current.l - l));
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..MAX_BACKTRACKS {
            let x_trial = x + step * alpha;
            if trial.set_ignoring_stroke(mechanism, &x_trial).is_ok() {
                let trial_residual = (trial.l - l).amax();
                if trial_residual < residual {
                    x = x_trial;
                    core::mem::swap(&mut current, &mut trial);
                    in_scratch = !in_scratch;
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
    if !(residual <= options.tolerance) {
        return Err(Error::NotConverged {
            iterations: options.max_iterations,
            residual,
            tolerance: options.tolerance,
        });
    }
    current.check_stroke(mechanism)?;
    // An odd number of accepted steps leaves the solution's kinematics in the scratch.
    if in_scratch {
        *pk = scratch;
    }
    Ok(x)
}

/// Steps of the continuation in actuator space that finds the guess's assembly mode
/// ([`forward_kinematics_in_mode`]).
pub const CONTINUATION_STEPS: usize = 8;

/// Two poses closer than this (m, rad, max-norm) are the same solution.
const SAME_SOLUTION: f64 = 1e-7;

/// Forward kinematics that keeps the assembly mode of `guess`: the solution connected to it.
///
/// Newton's method from a guess converges to some solution of the leg lengths, not always the
/// one of the guess's assembly mode (from the home pose, on the Hexaglide at twice its task
/// workspace, to another mode on 310 of 2300 reachable poses). Here the leg lengths are moved
/// from the guess's own, l_g = q(guess), to `l` in `CONTINUATION_STEPS` (8) equal steps, each
/// solved by Newton from the previous pose with the sign of det J_C kept: the end is the pose of
/// the guess's mode (the straight path in actuator space meets no platform singularity). Returns
/// it with `true`; where that path meets a singularity (the sign changes, a step fails), no pose
/// of the guess's mode is found along it, and Newton's direct solution is returned with `false`.
/// A guess the legs cannot take starts from home.
pub fn forward_kinematics_in_mode<M: AsRef<Mechanism> + ?Sized>(
    model: &M,
    l: &Vector6<f64>,
    guess: &Vector6<f64>,
    options: &ForwardKinematicsOptions,
) -> Result<(Vector6<f64>, bool)> {
    let mechanism = model.as_ref();
    let direct = forward_kinematics_from(mechanism, l, guess, options)?;
    let start = PoseKinematics::new_ignoring_stroke(mechanism, guess)
        .map(|pk| (*guess, pk))
        .or_else(|_| PoseKinematics::new(mechanism, &mechanism.home).map(|pk| (mechanism.home, pk)));
    let Ok((mut x, start_pk)) = start else { return Ok((direct, false)) };
    let (l_g, sign) = (start_pk.l, start_pk.orientation_sign());
    // Each step's lengths are inside the strokes' hull of l_g and l; the ends are checked.
    let inner = ForwardKinematicsOptions { tolerance: options.tolerance.max(1e-10), ..*options };
    for k in 1..=CONTINUATION_STEPS {
        let s = k as f64 / CONTINUATION_STEPS as f64;
        let target = l_g + (l - l_g) * s;
        let step = if k == CONTINUATION_STEPS {
            forward_kinematics_from(mechanism, l, &x, options)
        } else {
            solve_ignoring_stroke(mechanism, &target, &x, &inner)
        };
        match step.and_then(|y| PoseKinematics::new_ignoring_stroke(mechanism, &y).map(|pk| (y, pk))) {
            Ok((y, pk)) if pk.orientation_sign() == sign => x = y,
            _ => return Ok((direct, false)),
        }
    }
    let same = (x - direct).amax() <= SAME_SOLUTION;
    Ok((if same { direct } else { x }, true))
}

/// Newton's method for the lengths `l` from `guess` without the stroke checks (the continuation's
/// inner steps).
fn solve_ignoring_stroke(
    mechanism: &Mechanism,
    l: &Vector6<f64>,
    guess: &Vector6<f64>,
    options: &ForwardKinematicsOptions,
) -> Result<Vector6<f64>> {
    let mut x = *guess;
    let mut pk = PoseKinematics::new_ignoring_stroke(mechanism, &x)?;
    let mut residual = (pk.l - l).amax();
    for iteration in 0..options.max_iterations {
        if residual <= options.tolerance {
            return Ok(x);
        }
        let step = -pk.platform_velocity(&(pk.l - l));
        x += step;
        pk = PoseKinematics::new_ignoring_stroke(mechanism, &x)?;
        let next = (pk.l - l).amax();
        if !(next < residual) {
            return Err(Error::NotConverged {
                iterations: iteration + 1,
                residual: next,
                tolerance: options.tolerance,
            });
        }
        residual = next;
    }
    Err(Error::NotConverged { iterations: options.max_iterations, residual, tolerance: options.tolerance })
}
