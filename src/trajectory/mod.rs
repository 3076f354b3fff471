//! Trajectories in pose space with exact velocities and accelerations.
//!
//! A [`Trajectory`] gives (x, ẋ, ẍ) at any time. Provided: rest-to-rest minimum-jerk moves
//! through waypoints ([`Waypoints`], with the paper's [`workspace_tour`]), a circle of the
//! platform centre ([`Circle`]), an oscillating rotation about a fixed axis ([`Oscillation`]), and
//! tables read from CSV ([`Table`]). [`check_reachable`] rejects a trajectory that leaves the
//! reachable set or the stroke before anything runs, naming the time and the leg.

mod fourier;
mod table;

pub use fourier::Fourier;
pub use table::Table;

use std::f64::consts::PI;

use nalgebra::{Rotation3, Unit, Vector3, Vector6};

use crate::error::Error;
use crate::kinematics::orientation::EulerTrig;
use crate::kinematics::{PoseKinematics, euler_angles};
use crate::model::Model;

/// Pose, rate and acceleration at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// x (m, rad).
    pub x: Vector6<f64>,
    /// ẋ (m/s, rad/s).
    pub x_dot: Vector6<f64>,
    /// ẍ (m/s², rad/s²).
    pub x_ddot: Vector6<f64>,
}

/// A motion of the platform in pose space, defined on [0, duration].
pub trait Trajectory: Send + Sync {
    /// Length in time, s.
    fn duration(&self) -> f64;
    /// x, ẋ, ẍ at time t (clamped to [0, duration]: before the start the first pose at rest,
    /// after the end the last pose, with its rates as defined there).
    fn sample(&self, t: f64) -> Sample;
}

/// The most samples a trajectory is sampled at without the caller allowing more (`--allow-large`
/// on the command line, `allow_large=True` in Python): about 3 GB of CSV at 300 bytes a row.
pub const LARGE_SAMPLES: f64 = 1e7;

/// Refuses sampling `duration` s at `rate` Hz when that is more than [`LARGE_SAMPLES`] samples,
/// unless `allow_large`: the error gives the count.
pub fn check_samples(duration: f64, rate: f64, allow_large: bool) -> Result<(), Error> {
    let samples = duration * rate;
    if samples > LARGE_SAMPLES && !allow_large {
        return Err(Error::InvalidInput {
            name: "rate",
            reason: format!(
                "{} s at {} Hz is {} samples, more than {}: give a lower rate, or allow a large output \
                 (--allow-large, allow_large=True)",
                crate::number::readable(duration),
                crate::number::readable(rate),
                crate::number::readable(samples.ceil()),
                crate::number::readable(LARGE_SAMPLES)
            ),
        });
    }
    Ok(())
}

/// The samples of `trajectory` at `rate` Hz over [0, duration]: t_k = k / rate for
/// k = 0 ..= round(duration · rate), the times exact multiples of the period (no accumulated
/// rounding).
pub fn sampled(trajectory: &dyn Trajectory, rate: f64) -> impl Iterator<Item = (f64, Sample)> + '_ {
    let n = (trajectory.duration() * rate).round() as usize;
    (0..=n).map(move |k| {
        let t = k as f64 / rate;
        (t, trajectory.sample(t))
    })
}

/// s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its first two derivatives: the minimum-jerk profile.
fn min_jerk(tau: f64) -> (f64, f64, f64) {
    let t = tau.clamp(0.0, 1.0);
    let (t2, t3) = (t * t, t * t * t);
    (
        10.0 * t3 - 15.0 * t3 * t + 6.0 * t3 * t2,
        30.0 * t2 - 60.0 * t3 + 30.0 * t2 * t2,
        60.0 * t - 180.0 * t2 + 120.0 * t3,
    )
}

/// Rest-to-rest minimum-jerk moves through waypoints: the platform stops at each waypoint.
/// The path between two waypoints is straight in pose coordinates (position and Euler angles).
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoints {
    /// (arrival time, pose), times increasing from 0.
    knots: Vec<(f64, Vector6<f64>)>,
}

impl Waypoints {
    /// Waypoints `poses` reached one after the other, each move taking `move_time` s.
    pub fn evenly(poses: &[Vector6<f64>], move_time: f64) -> Result<Self, String> {
        Self::new(poses.iter().enumerate().map(|(k, p)| (k as f64 * move_time, *p)).collect())
    }

    /// Waypoints with their arrival times (the first at t = 0, strictly increasing).
    pub fn new(knots: Vec<(f64, Vector6<f64>)>) -> Result<Self, String> {
        if knots.is_empty() {
            return Err("a trajectory needs at least one waypoint".into());
        }
        if knots[0].0 != 0.0 {
            return Err(format!("the first waypoint must be at t = 0, got {}", knots[0].0));
        }
        for w in knots.windows(2) {
            if w[1].0 <= w[0].0 || w[1].0.is_nan() {
                return Err(format!("waypoint times must increase: {} then {}", w[0].0, w[1].0));
            }
        }
        if knots.iter().any(|(t, p)| !t.is_finite() || p.iter().any(|v| !v.is_finite())) {
            return Err("waypoints must be finite".into());
        }
        Ok(Waypoints { knots })
    }
}

impl Trajectory for Waypoints {
    fn duration(&self) -> f64 {
        self.knots.last().map_or(0.0, |k| k.0)
    }
    fn sample(&self, t: f64) -> Sample {
        let k = self.knots.partition_point(|(tk, _)| *tk <= t).clamp(1, self.knots.len().max(2) - 1);
        if self.knots.len() == 1 {
            return Sample { x: self.knots[0].1, x_dot: Vector6::zeros(), x_ddot: Vector6::zeros() };
        }
        let (t0, x0) = self.knots[k - 1];
        let (t1, x1) = self.knots[k];
        let span = t1 - t0;
        let (s, ds, dds) = min_jerk((t - t0) / span);
        let d = x1 - x0;
        Sample { x: x0 + d * s, x_dot: d * (ds / span), x_ddot: d * (dds / (span * span)) }
    }
}

/// The model's task workspace visited at its limits (for the RCID the paper's, section 2): from
/// home, minimum-jerk moves to ±r along x_B, y_B and z_B and to ±α about x, y and z, back home
/// after each, with [r, α] = [`crate::task_space::task_workspace`] (±10 mm and ±15° for the RCID).
pub fn workspace_tour(model: &Model, move_time: f64) -> Waypoints {
    let home = model.home_pose();
    let [r, a] = crate::task_space::task_workspace(model);
    let mut poses = vec![home];
    // Position excursions, then rotations about x (φ), y (θ), z (ψ).
    for (k, amp) in [(0, r), (1, r), (2, r), (5, a), (4, a), (3, a)] {
        for sign in [1.0, -1.0] {
            let mut p = home;
            p[k] += sign * amp;
            poses.push(p);
            poses.push(home);
        }
    }
    Waypoints::evenly(&poses, move_time).expect("the tour's waypoints are valid")
}

/// The platform centre on a circle in the x_B–y_B plane through `centre` (which it starts from, on
/// the circle's +x side: the circle's own centre is `centre` − radius·x_B), orientation fixed. It
/// starts at rest: the angular rate follows a minimum-jerk ramp over the first `ramp` s to full
/// speed, and the same ramp down at the end (`duration` ≥ 2 `ramp`).
#[derive(Debug, Clone, PartialEq)]
pub struct Circle {
    /// Centre pose (the orientation is kept).
    pub centre: Vector6<f64>,
    /// Radius, m.
    pub radius: f64,
    /// Revolutions per second at full speed.
    pub frequency: f64,
    /// Total time, s.
    pub duration: f64,
    /// Ramp-up (and ramp-down) time, s.
    pub ramp: f64,
}

impl Circle {
    /// Phase angle φ(t), with its rates: full-speed ω between the ramps, which integrate the
    /// minimum-jerk velocity profile.
    fn phase(&self, t: f64) -> (f64, f64, f64) {
        let w = 2.0 * PI * self.frequency;
        let (tr, tt) = (self.ramp.max(1e-9), self.duration);
        let t = t.clamp(0.0, tt);
        // Velocity profile v(t) = ω s(t/tr) on the ramp up, ω on the plateau, ω s((T − t)/tr) down.
        // Angle = ∫ v; ∫_0^u s(τ) dτ tr with ∫ s = 2.5τ⁴ − 3τ⁵ + τ⁶.
        let int_s = |u: f64| 2.5 * u.powi(4) - 3.0 * u.powi(5) + u.powi(6);
        let up_angle = w * tr * int_s(1.0);
        if t < tr {
            let (s, ds, _) = min_jerk(t / tr);
            (w * tr * int_s(t / tr), w * s, w * ds / tr)
        } else if t <= tt - tr {
            (up_angle + w * (t - tr), w, 0.0)
        } else {
            let u = (tt - t) / tr;
            let (s, ds, _) = min_jerk(u);
            let total = 2.0 * up_angle + w * (tt - 2.0 * tr);
            (total - w * tr * int_s(u), w * s, -w * ds / tr)
        }
    }
}

impl Trajectory for Circle {
    fn duration(&self) -> f64 {
        self.duration
    }
    fn sample(&self, t: f64) -> Sample {
        let (a, da, dda) = self.phase(t);
        let (s, c) = a.sin_cos();
        let r = self.radius;
        // In the x–y plane, starting at the centre + r x_B.
        let p = Vector3::new(r * c, r * s, 0.0);
        let v = Vector3::new(-r * s, r * c, 0.0) * da;
        let acc = Vector3::new(-r * s, r * c, 0.0) * dda - Vector3::new(r * c, r * s, 0.0) * (da * da);
        let mut x = self.centre;
        x[0] += p.x - r;
        x[1] += p.y;
        x[2] += p.z;
        Sample {
            x,
            x_dot: Vector6::new(v.x, v.y, v.z, 0.0, 0.0, 0.0),
            x_ddot: Vector6::new(acc.x, acc.y, acc.z, 0.0, 0.0, 0.0),
        }
    }
}

/// A rotation of the platform about a fixed axis through P: angle(t) = amplitude · sin(2π f t),
/// position fixed. Euler rates from ω = anglė n exactly: ė = J_A⁻¹ ω, ë = J_A⁻¹ (ω̇ − J̇_A ė).
#[derive(Debug, Clone, PartialEq)]
pub struct Oscillation {
    /// Pose at angle 0.
    pub centre: Vector6<f64>,
    /// Rotation axis in {B} (normalized on use).
    pub axis: Vector3<f64>,
    /// Amplitude, rad.
    pub amplitude: f64,
    /// Frequency, Hz.
    pub frequency: f64,
    /// Total time, s.
    pub duration: f64,
}

impl Trajectory for Oscillation {
    fn duration(&self) -> f64 {
        self.duration
    }
    fn sample(&self, t: f64) -> Sample {
        let w = 2.0 * PI * self.frequency;
        let t = t.clamp(0.0, self.duration);
        let (s, c) = (w * t).sin_cos();
        let (ang, dang, ddang) = (self.amplitude * s, self.amplitude * w * c, -self.amplitude * w * w * s);
        let n = Unit::new_normalize(self.axis);
        let r0 = crate::kinematics::rotation(self.centre[3], self.centre[4], self.centre[5]);
        let r = Rotation3::from_axis_angle(&n, ang).into_inner() * r0;
        let e = euler_angles(&r);
        let trig = EulerTrig::new(e.x, e.y, e.z);
        let omega = n.into_inner() * dang;
        let omega_dot = n.into_inner() * ddang;
        let e_dot = trig.euler_rates(&omega);
        let j_a_dot = trig.euler_rate_jacobian_dot(e_dot.x, e_dot.y);
        let e_ddot = trig.euler_rates(&(omega_dot - j_a_dot * e_dot));
        let mut x = self.centre;
        x[3] = e.x;
        x[4] = e.y;
        x[5] = e.z;
        Sample {
            x,
            x_dot: Vector6::new(0.0, 0.0, 0.0, e_dot.x, e_dot.y, e_dot.z),
            x_ddot: Vector6::new(0.0, 0.0, 0.0, e_ddot.x, e_ddot.y, e_ddot.z),
        }
    }
}

/// Where a trajectory fails the kinematic checks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the trajectory is not feasible at t = {time:.4} s: {error}")]
pub struct InfeasibleTrajectory {
    /// Time of the first failing sample, s.
    pub time: f64,
    /// What failed (names the leg).
    pub error: Error,
}

/// Checks every `step` s (and the end) that the trajectory is finite, reachable, inside the
/// stroke and away from singularities.
pub fn check_reachable(
    model: &Model,
    trajectory: &dyn Trajectory,
    step: f64,
) -> Result<(), InfeasibleTrajectory> {
    let n = (trajectory.duration() / step).ceil().max(0.0) as usize;
    for k in 0..=n {
        let t = (k as f64 * step).min(trajectory.duration());
        let s = trajectory.sample(t);
        let fail = |error| InfeasibleTrajectory { time: t, error };
        crate::kinematics::check_finite("trajectory velocity", &s.x_dot).map_err(fail)?;
        crate::kinematics::check_finite("trajectory acceleration", &s.x_ddot).map_err(fail)?;
        PoseKinematics::new(model, &s.x).map_err(fail)?;
    }
    Ok(())
}
