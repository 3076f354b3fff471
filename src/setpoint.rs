//! Live setpoints, smoothed for the loop: whatever a setpoint source sends (a game, a motion
//! cueing filter, a teleoperation master: late, jumping, at its own rate), the reference the
//! controller tracks moves within speed, acceleration and jerk limits per pose coordinate.
//!
//! The smoother is Ruckig's online trajectory generation ([`rsruckig`]'s tracking interface):
//! every cycle a time-optimal, jerk-limited profile is computed from the reference's current
//! position, velocity and acceleration toward the newest setpoint (its pose, and its rates where
//! the source gives them), and the reference advances one period along it. A target it cannot
//! follow (faster than the limits) is clamped into what the limits allow: the reference lags at
//! its speed limit instead of jumping. The six coordinates are smoothed independently (each its
//! own time-optimal profile): the limits hold per coordinate, x, y, z in m and ψ, θ, φ in rad.
//! The steady-state cycle does not allocate.

use nalgebra::Vector6;
use rsruckig::prelude::*;

use crate::error::{Error, Result};
use crate::protocol::Setpoint;
use crate::trajectory::Sample;

/// The smoother's limits: `[speed, acceleration, jerk]` of the translation (m/s, m/s², m/s³) and
/// of the Euler angles (rad/s, rad/s², rad/s³).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothingLimits {
    /// x, y, z: speed, acceleration, jerk.
    pub linear: [f64; 3],
    /// ψ, θ, φ: speed, acceleration, jerk.
    pub angular: [f64; 3],
}

impl Default for SmoothingLimits {
    /// A motion simulator's platform: 0.5 m/s, 5 m/s², 50 m/s³ and 1 rad/s, 10 rad/s²,
    /// 100 rad/s³ (half a g in a tenth of a second).
    fn default() -> Self {
        SmoothingLimits { linear: [0.5, 5.0, 50.0], angular: [1.0, 10.0, 100.0] }
    }
}

impl SmoothingLimits {
    /// Each limit positive and finite.
    pub fn validate(&self) -> Result<()> {
        let names = ["speed", "acceleration", "jerk"];
        for (group, values) in [("linear", &self.linear), ("angular", &self.angular)] {
            for (name, v) in names.iter().zip(values) {
                if !(v.is_finite() && *v > 0.0) {
                    return Err(Error::InvalidInput {
                        name: "smoothing limits",
                        reason: format!("the {group} {name} limit must be a positive number, got {v}"),
                    });
                }
            }
        }
        Ok(())
    }

    /// Limit `k` (0 speed, 1 acceleration, 2 jerk) of pose coordinate `axis`.
    fn of(&self, axis: usize, k: usize) -> f64 {
        if axis < 3 { self.linear[k] } else { self.angular[k] }
    }
}

/// The reference made from live setpoints, one period at a time.
pub struct SetpointSmoother {
    otg: Trackig<6, IgnoreErrorHandler>,
    input: InputParameter<6>,
    output: OutputParameter<6>,
    target: TargetState<6>,
    /// At the target and at rest there: nothing to compute until the target changes.
    settled: bool,
}

impl std::fmt::Debug for SetpointSmoother {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SetpointSmoother").field("position", &self.position()).finish_non_exhaustive()
    }
}

impl SetpointSmoother {
    /// A smoother that steps `period` s per call, at rest at `x` with `x` its target.
    pub fn new(limits: &SmoothingLimits, period: f64, x: &Vector6<f64>) -> Result<Self> {
        limits.validate()?;
        if !(period.is_finite() && period > 0.0) {
            return Err(Error::InvalidInput {
                name: "period",
                reason: format!("must be a positive number of seconds, got {period}"),
            });
        }
        let mut input = InputParameter::new(None);
        input.synchronization = Synchronization::None;
        for k in 0..6 {
            input.max_velocity[k] = limits.of(k, 0);
            input.max_acceleration[k] = limits.of(k, 1);
            input.max_jerk[k] = limits.of(k, 2);
        }
        let mut s = SetpointSmoother {
            otg: Trackig::new(None, period),
            input,
            output: OutputParameter::new(None),
            target: TargetState::new(None),
            settled: false,
        };
        s.start_at(x, true);
        Ok(s)
    }

    /// Whether the target is reached and held (nothing computed until it changes).
    pub fn settled(&self) -> bool {
        self.settled
    }

    /// At rest at `x`; the target too when `and_target` (else the target already set stays).
    pub fn start_at(&mut self, x: &Vector6<f64>, and_target: bool) {
        self.otg.reset();
        self.settled = false;
        for k in 0..6 {
            self.input.current_position[k] = x[k];
            self.input.current_velocity[k] = 0.0;
            self.input.current_acceleration[k] = 0.0;
        }
        if and_target {
            self.target.position.copy_from_slice(x.as_slice());
            for k in 0..6 {
                self.target.velocity[k] = 0.0;
                self.target.acceleration[k] = 0.0;
            }
        }
    }

    /// The newest setpoint becomes the target: its pose, its rates and accelerations where it
    /// gives them (zeros where not).
    pub fn set_target(&mut self, setpoint: &Setpoint) {
        self.settled = false;
        for k in 0..6 {
            self.target.position[k] = setpoint.x[k];
            self.target.velocity[k] = if setpoint.rates_valid { setpoint.x_dot[k] } else { 0.0 };
            self.target.acceleration[k] = if setpoint.accelerations_valid { setpoint.x_ddot[k] } else { 0.0 };
        }
    }

    /// The reference's pose now.
    pub fn position(&self) -> Vector6<f64> {
        Vector6::from_fn(|k, _| self.input.current_position[k])
    }

    /// One period on: the reference's pose, rates and accelerations. `None` when no profile
    /// could be computed (the limits cannot be met from here); the state is then unchanged.
    pub fn step(&mut self) -> Option<Sample> {
        let zero = Vector6::zeros();
        if self.settled {
            return Some(Sample { x: self.position(), x_dot: zero, x_ddot: zero });
        }
        match self.otg.update(&self.target, &self.input, &mut self.output) {
            Ok(RuckigResult::Working) => {}
            // The target reached (to the profile's precision, ~1e-11) with no rates: from here
            // the target itself, checked when it came, is held until it changes.
            Ok(RuckigResult::Finished)
                if (0..6).all(|k| self.target.velocity[k] == 0.0 && self.target.acceleration[k] == 0.0) =>
            {
                let target = Vector6::from_fn(|k, _| self.target.position[k]);
                self.start_at(&target, false);
                self.settled = true;
                return Some(Sample { x: target, x_dot: zero, x_ddot: zero });
            }
            Ok(RuckigResult::Finished) => {}
            _ => return None,
        }
        let o = &self.output;
        let finite = (0..6).all(|k| {
            o.new_position[k].is_finite()
                && o.new_velocity[k].is_finite()
                && o.new_acceleration[k].is_finite()
        });
        if !finite {
            return None;
        }
        self.output.pass_to_input(&mut self.input);
        let o = &self.output;
        Some(Sample {
            x: Vector6::from_fn(|k, _| o.new_position[k]),
            x_dot: Vector6::from_fn(|k, _| o.new_velocity[k]),
            x_ddot: Vector6::from_fn(|k, _| o.new_acceleration[k]),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The period of the tests' loop, s.
    const PERIOD: f64 = 1e-3;
    /// The finite differences of the positions against the limits: a second difference of a
    /// profile whose jerk is limited is the mean acceleration over two periods, within the limit;
    /// rounding of positions near 1 m divided by dt³ = 1e-9 leaves ~1e-7 relative.
    const FD_SLACK: f64 = 1e-6;

    fn setpoint(x: [f64; 6]) -> Setpoint {
        Setpoint { x, x_dot: [0.0; 6], x_ddot: [0.0; 6], rates_valid: false, accelerations_valid: false }
    }

    /// Runs `n` periods, recording the positions only: the limits are then judged by the
    /// positions' own differences, not by the rates the smoother reports.
    fn run(s: &mut SetpointSmoother, n: usize) -> Vec<Vector6<f64>> {
        (0..n).map(|_| s.step().expect("a profile").x).collect()
    }

    /// Limits of which each binds on the jumps below: a²/j < v, so the acceleration limit is
    /// reached before the speed limit, and the jumps are long enough to cruise.
    const BINDING: SmoothingLimits = SmoothingLimits { linear: [0.5, 2.0, 50.0], angular: [1.0, 4.0, 100.0] };

    #[test]
    fn a_jump_is_followed_within_the_limits_and_reached() {
        let limits = BINDING;
        let home = Vector6::new(0.0, 0.0, 1.6, 0.0, 0.0, 0.0);
        let mut s = SetpointSmoother::new(&limits, PERIOD, &home).unwrap();
        // A source that jumps: 0.3 m up and 0.6 rad in yaw at once.
        s.set_target(&setpoint([0.0, 0.0, 1.9, 0.6, 0.0, 0.0]));
        let mut xs = vec![home];
        xs.extend(run(&mut s, 2000));
        let (mut v, mut a, mut j) = ([0.0_f64; 6], [0.0_f64; 6], [0.0_f64; 6]);
        for w in xs.windows(4) {
            for k in 0..6 {
                let d1 = (w[3][k] - w[2][k]) / PERIOD;
                let d2 = (w[3][k] - 2.0 * w[2][k] + w[1][k]) / PERIOD.powi(2);
                let d3 = (w[3][k] - 3.0 * w[2][k] + 3.0 * w[1][k] - w[0][k]) / PERIOD.powi(3);
                (v[k], a[k], j[k]) = (v[k].max(d1.abs()), a[k].max(d2.abs()), j[k].max(d3.abs()));
            }
        }
        // z moves within the translation's limits, ψ within the rotation's (as BINDING gives
        // them, not through the smoother's own lookup).
        for (k, [speed, acceleration, jerk]) in [(2, BINDING.linear), (3, BINDING.angular)] {
            assert!(v[k] <= speed * (1.0 + FD_SLACK), "axis {k}: speed {}", v[k]);
            assert!(a[k] <= acceleration * (1.0 + FD_SLACK), "axis {k}: acceleration {}", a[k]);
            assert!(j[k] <= jerk * (1.0 + FD_SLACK), "axis {k}: jerk {}", j[k]);
            // The limits are used, not just respected: a profile within 5 % of each.
            assert!(v[k] > 0.95 * speed && a[k] > 0.95 * acceleration, "axis {k}");
            assert!(j[k] > 0.95 * jerk, "axis {k}");
        }
        // The untouched axes stay; the target is reached and held.
        let last = xs.last().unwrap();
        assert_eq!([last[0], last[1], last[4], last[5]], [0.0; 4]);
        assert!((last[2] - 1.9).abs() < 1e-12 && (last[3] - 0.6).abs() < 1e-12, "{last:?}");
        // The time-optimal profile: d/v + v/a + a/j = 0.6 + 0.25 + 0.04 = 0.89 s for the 0.3 m.
        let reached = xs.iter().position(|x| (x[2] - 1.9).abs() < 1e-9).unwrap();
        assert!((885..=895).contains(&reached), "reached after {reached} periods");
    }

    #[test]
    fn a_source_faster_than_the_limits_is_followed_at_the_speed_limit() {
        let limits = BINDING;
        let mut s = SetpointSmoother::new(&limits, PERIOD, &Vector6::zeros()).unwrap();
        // The source runs away at 2 m/s along x, four times the limit, for 0.5 s.
        let mut xs = vec![Vector6::zeros()];
        for n in 1..=500 {
            let t = n as f64 * PERIOD;
            let mut sp = setpoint([2.0 * t, 0.0, 0.0, 0.0, 0.0, 0.0]);
            sp.x_dot[0] = 2.0;
            sp.rates_valid = true;
            s.set_target(&sp);
            xs.push(s.step().unwrap().x);
        }
        let speed = (xs[500][0] - xs[499][0]) / PERIOD;
        assert!((speed - 0.5).abs() < 1e-9, "cruising at {speed} m/s");
        assert!(xs.windows(2).all(|w| w[1][0] - w[0][0] <= 0.5 * PERIOD * (1.0 + FD_SLACK)));
    }

    #[test]
    fn a_settled_reference_holds_still_and_moves_again_on_a_new_target() {
        let mut s = SetpointSmoother::new(&BINDING, PERIOD, &Vector6::zeros()).unwrap();
        s.set_target(&setpoint([0.01, 0.0, 0.0, 0.0, 0.0, 0.0]));
        let held = run(&mut s, 500);
        assert!(s.settled(), "0.01 m takes well under 0.5 s");
        let still = run(&mut s, 10);
        assert!(still.iter().all(|x| *x == held[499]), "held still once settled");
        assert!((held[499][0] - 0.01).abs() < 1e-12, "at the target: {}", held[499][0]);
        s.set_target(&setpoint([0.0; 6]));
        let back = run(&mut s, 500);
        assert!(back[0][0] < held[499][0] && back[499][0].abs() < 1e-12, "back to 0: {}", back[499][0]);
    }

    /// Rates and accelerations a source leaves unflagged are not its: whatever the fields hold
    /// (the protocol decodes them as sent), the target is at rest and the reference settles on
    /// it, as with zeros there.
    #[test]
    fn unflagged_rates_and_accelerations_are_ignored() {
        let mut s = SetpointSmoother::new(&BINDING, PERIOD, &Vector6::zeros()).unwrap();
        let mut sp = setpoint([0.01, 0.0, 0.0, 0.02, 0.0, 0.0]);
        (sp.x_dot, sp.x_ddot) = ([0.3; 6], [2.0; 6]);
        s.set_target(&sp);
        let with_garbage = run(&mut s, 500);
        assert!(s.settled(), "settled on the target at rest");
        let mut clean = SetpointSmoother::new(&BINDING, PERIOD, &Vector6::zeros()).unwrap();
        clean.set_target(&setpoint(sp.x));
        assert_eq!(with_garbage, run(&mut clean, 500));
    }

    #[test]
    fn bad_limits_are_refused_naming_the_limit() {
        let mut limits = SmoothingLimits::default();
        limits.angular[2] = 0.0;
        let e = SetpointSmoother::new(&limits, PERIOD, &Vector6::zeros()).unwrap_err().to_string();
        assert!(e.contains("angular jerk limit must be a positive number, got 0"), "{e}");
        limits = SmoothingLimits::default();
        limits.linear[0] = f64::NAN;
        assert!(SetpointSmoother::new(&limits, PERIOD, &Vector6::zeros()).is_err());
        assert!(SetpointSmoother::new(&SmoothingLimits::default(), 0.0, &Vector6::zeros()).is_err());
    }
}
