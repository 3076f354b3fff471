//! The control loop's cycle, without its clock and sockets: from the newest robot state to the
//! next command, with the safety checks (`pardyn control` runs it at a fixed rate over UDP).
//!
//! Each cycle: the pose by forward kinematics from the previous cycle's pose (a jump larger than
//! [`LoopSettings::max_jump`] is another assembly mode reached, a fault), its rate
//! ẋ = J_E⁻¹ q̇, the reference at the loop's time, the controller (the same implementations as
//! `simulate`, [`crate::simulate::build_controller`]), the force limits, and the command. Any
//! fault latches the [safe action](SafeAction) until the loop is restarted: no fresh robot state
//! for [`LoopSettings::watchdog`] s, a failed forward kinematics, a branch jump, a pose outside
//! the strokes' soft limits or beyond the conditioning bound, an actuator faster than its limit,
//! a reference that cannot be taken, a controller error or a stop asked for.
//!
//! The reference is a trajectory, or live setpoints ([`ControlLoop::streaming`]): each setpoint
//! is checked on arrival (the pose within the strokes' soft limits and the conditioning bound;
//! one that is not is dropped and counted, and the target stays), the newest becomes the target
//! of a jerk-limited smoother ([`crate::setpoint`]) that starts at rest at the measured pose, and
//! each smoothed pose is checked again before it is commanded. Once setpoints have come, none for
//! [`LoopSettings::setpoint_watchdog`] s is a fault.
//!
//! The cycle does not allocate (tested with a counting allocator) and returns, never panics.

use nalgebra::Vector6;

use crate::dynamics::inverse_dynamics_fast;
use crate::kinematics::{ForwardKinematicsOptions, forward_kinematics_into};
use crate::kinematics::{PoseKinematics, in_stroke};
use crate::model::Model;
use crate::protocol::{Command, CommandMode, LoopState, RobotState, Setpoint};
use crate::setpoint::{SetpointSmoother, SmoothingLimits};
use crate::simulate::{Controller, Measurement, State, reference_at};
use crate::trajectory::{Sample, Trajectory};

/// What the loop commands once a fault has latched (and when it stops).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SafeAction {
    /// Hold with damping: the gravity forces at the last good pose minus `damping` × q̇
    /// ([`CommandMode::SafeHold`]).
    Hold,
    /// No force at all ([`CommandMode::Zero`]): for drives with brakes that engage on it.
    Zero,
}

/// Why the loop is in its safe action (the status message's `reason` byte).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Reason {
    /// No fault.
    None = 0,
    /// No fresh robot state within the watchdog time.
    Watchdog = 1,
    /// Forward kinematics failed (no convergence, a q outside the strokes).
    Kinematics = 2,
    /// The pose jumped farther than `max_jump` in one cycle: another assembly mode.
    BranchJump = 3,
    /// The pose is beyond the conditioning bound (next to a singularity).
    Singular = 4,
    /// An actuator entered the soft limit zone of its stroke.
    Stroke = 5,
    /// An actuator is faster than its speed limit.
    Speed = 6,
    /// The controller failed (its model cannot take the pose or the reference).
    Controller = 7,
    /// The reference starts away from the robot, or cannot be taken.
    Reference = 8,
    /// A stop was asked for (a signal, the end of the run).
    Stop = 9,
    /// Streaming, and no setpoint within the setpoint watchdog time.
    SetpointWatchdog = 10,
}

impl Reason {
    /// What it means, for messages.
    pub fn describe(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Watchdog => "watchdog: no fresh robot state",
            Self::Kinematics => "forward kinematics failed",
            Self::BranchJump => "the pose jumped to another assembly mode",
            Self::Singular => "the pose is next to a singularity",
            Self::Stroke => "an actuator entered its stroke's soft limit",
            Self::Speed => "an actuator exceeded its speed limit",
            Self::Controller => "the controller failed",
            Self::Reference => "the reference cannot be taken",
            Self::Stop => "stopped",
            Self::SetpointWatchdog => "setpoint watchdog: the setpoints stopped coming",
        }
    }
}

/// The loop's limits and safety settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopSettings {
    /// A robot state older than this (s) trips the watchdog.
    pub watchdog: f64,
    /// Streaming setpoints: once they have come, none for this long (s) is a fault.
    pub setpoint_watchdog: f64,
    /// The safe action.
    pub safe_action: SafeAction,
    /// Damping of [`SafeAction::Hold`], N·s/m (N·m·s/rad for 6-RUS).
    pub damping: f64,
    /// |τ_i| is clamped to this (N or N·m); `None` for no clamp.
    pub force_limit: Option<[f64; 6]>,
    /// |q̇_i| above this (m/s or rad/s) is a fault; `None` for no limit.
    pub speed_limit: Option<[f64; 6]>,
    /// The soft limits: an actuator within this fraction of its stroke's span from either end is
    /// a fault.
    pub stroke_margin: f64,
    /// The largest pose change in one cycle (m; rad times the characteristic length) that is still
    /// the same assembly mode.
    pub max_jump: f64,
    /// The conditioning index above which a pose is a fault.
    pub max_condition: f64,
    /// Commands in position mode ([`CommandMode::Position`]), for drives that close their own
    /// position loop: the reference's actuator positions and rates (its inverse kinematics) with
    /// the controller's force as their feedforward (the feedforward law's: the inverse dynamics
    /// of the reference). `false`: force commands.
    pub position_mode: bool,
}

impl LoopSettings {
    /// The defaults for `model`: a 50 ms watchdog (250 ms for setpoints), hold with the actuator
    /// PD's default damping, the model file's force and speed limits, 2 % stroke margins, jumps of
    /// a tenth of the characteristic length, and the analysis's conditioning bound of 1,000.
    pub fn for_model(model: &Model) -> Self {
        let ratings = model.ratings();
        LoopSettings {
            watchdog: 0.05,
            setpoint_watchdog: 0.25,
            safe_action: SafeAction::Hold,
            damping: crate::simulate::ActuatorPd::default_gains(model).1,
            force_limit: ratings.force,
            speed_limit: ratings.speed,
            stroke_margin: 0.02,
            max_jump: 0.1 * model.mechanism().characteristic_length,
            max_condition: crate::analysis::MAX_CONDITION,
            position_mode: false,
        }
    }
}

/// What one cycle did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    /// The command to send (`None` before the first robot state: nothing is commanded).
    pub command: Option<Command>,
    /// The loop's state after the cycle.
    pub state: LoopState,
    /// Why it is in the safe action.
    pub reason: Reason,
    /// The pose and its rate used (the last good ones in the safe action).
    pub x: Vector6<f64>,
    /// ẋ.
    pub x_dot: Vector6<f64>,
    /// The reference pose.
    pub x_ref: Vector6<f64>,
    /// The actuator positions and rates of the robot state used.
    pub q: Vector6<f64>,
    /// q̇.
    pub q_dot: Vector6<f64>,
    /// The forces commanded.
    pub tau: Vector6<f64>,
    /// Whether a force limit clamped the command.
    pub saturated: bool,
    /// How old the robot state used is, s (NaN before the first).
    pub state_age: f64,
}

/// Whether the loop may command pose `x`: reachable, every actuator within its stroke's soft
/// limits, within the conditioning bound (in the loop, a [`Reason::Reference`] otherwise).
pub fn check_pose(model: &Model, s: &LoopSettings, x: &Vector6<f64>) -> Result<(), PoseFault> {
    let pk = PoseKinematics::new(model, x).map_err(PoseFault::Kinematics)?;
    for i in 0..6 {
        let [min, max] = soft_stroke(model, s, i);
        if !in_stroke(pk.l[i], [min, max]) {
            return Err(PoseFault::Stroke { actuator: i + 1, q: pk.l[i], min, max });
        }
    }
    pk.check_condition(s.max_condition).map_err(PoseFault::Kinematics)
}

/// Actuator `i`'s stroke less the soft limits' margin at both ends.
fn soft_stroke(model: &Model, s: &LoopSettings, i: usize) -> [f64; 2] {
    let [min, max] = model.mechanism().stroke(i);
    let margin = s.stroke_margin * (max - min);
    [min + margin, max - margin]
}

/// Why a pose may not be commanded ([`check_pose`]).
#[derive(Debug, thiserror::Error)]
pub enum PoseFault {
    /// Unreachable, singular or beyond the conditioning bound.
    #[error("{0}")]
    Kinematics(crate::error::Error),
    /// An actuator within its stroke's soft limit.
    #[error(
        "actuator {actuator} at {q:.6} is in its stroke's soft limit (the loop commands {min:.6} to {max:.6})"
    )]
    Stroke {
        /// 1 to 6.
        actuator: usize,
        /// Its position, m or rad.
        q: f64,
        /// The soft limits, m or rad.
        min: f64,
        /// See `min`.
        max: f64,
    },
}

/// The most poses [`check_reference`] checks (about 10 s of checks; 2,500 s at 4 kHz).
pub const MAX_CHECKED: f64 = 1e7;

/// Why a trajectory may not be commanded ([`check_reference`]).
#[derive(Debug, thiserror::Error)]
pub enum ReferenceFault {
    /// A pose that may not be commanded, at time `t`.
    #[error("at t = {} s, {fault}", crate::number::readable(*.t))]
    Pose {
        /// s.
        t: f64,
        /// What is wrong with it.
        fault: PoseFault,
    },
    /// More than [`MAX_CHECKED`] poses to check.
    #[error(
        "the reference lasts {} s: at one pose every {} s that is more than {} poses to check; split it",
        crate::number::readable(*.duration),
        crate::number::readable(*.period),
        crate::number::readable(MAX_CHECKED)
    )]
    TooLong {
        /// The trajectory's duration, s.
        duration: f64,
        /// The sampling period, s.
        period: f64,
    },
}

/// The whole trajectory checked before the loop commands any of it: every pose sampled each
/// `period` s and at the end ([`check_pose`]); the first that may not be commanded is returned
/// with its time. It costs one inverse kinematics and conditioning per sample (about a
/// microsecond), and refuses more than [`MAX_CHECKED`] samples.
pub fn check_reference(
    model: &Model,
    s: &LoopSettings,
    trajectory: &dyn Trajectory,
    period: f64,
) -> Result<(), ReferenceFault> {
    let end = trajectory.duration();
    let samples = (end / period).ceil();
    if !(samples <= MAX_CHECKED) {
        return Err(ReferenceFault::TooLong { duration: end, period });
    }
    for k in 0..=samples.max(0.0) as usize {
        let t = (k as f64 * period).min(end);
        check_pose(model, s, &trajectory.sample(t).x).map_err(|fault| ReferenceFault::Pose { t, fault })?;
    }
    Ok(())
}

/// The largest difference of two poses, the angles weighted by the characteristic length `ell`
/// (m).
fn pose_distance(a: &Vector6<f64>, b: &Vector6<f64>, ell: f64) -> f64 {
    (0..6).map(|k| (a[k] - b[k]).abs() * if k < 3 { 1.0 } else { ell }).fold(0.0, f64::max)
}

/// Where the reference comes from.
enum Source {
    /// A trajectory, from the loop's start.
    Trajectory(Box<dyn Trajectory>),
    /// Live setpoints, smoothed.
    Stream {
        smoother: Box<SetpointSmoother>,
        /// When the newest accepted setpoint came (s, the loop's clock).
        last: Option<f64>,
    },
}

/// What a running cycle commands.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tracked {
    /// The force (the feedforward in position mode), clamped.
    tau: Vector6<f64>,
    /// Whether the clamp changed it.
    saturated: bool,
    /// Position mode: the actuator positions and rates wanted.
    position: Option<(Vector6<f64>, Vector6<f64>)>,
}

/// The loop's state between cycles.
pub struct ControlLoop {
    model: Model,
    controller: Box<dyn Controller>,
    reference: Source,
    /// Setpoints dropped on arrival: beyond the strokes' soft limits or the conditioning bound.
    setpoints_rejected: u64,
    settings: LoopSettings,
    options: ForwardKinematicsOptions,
    state: LoopState,
    reason: Reason,
    /// The newest robot state and when it came (s, the loop's clock).
    newest: Option<(RobotState, f64)>,
    /// Whether `newest` came since the last cycle.
    fresh: bool,
    /// The last command computed from a fresh state: held through a cycle that has no newer
    /// state.
    held: Option<Tracked>,
    /// When the controller started (the reference's time 0), s.
    start: Option<f64>,
    pose: Vector6<f64>,
    x_dot: Vector6<f64>,
    x_ref: Vector6<f64>,
    /// The kinematics at `pose`, which the forward kinematics leaves (preallocated, reused).
    pk: PoseKinematics<f64>,
    /// When `pose` was measured (s, the loop's clock); `None` before the first.
    pose_time: Option<f64>,
}

impl ControlLoop {
    /// A loop of `controller` along `reference` on `model`, starting from its home pose as the
    /// forward kinematics' first guess.
    pub fn new(
        model: Model,
        controller: Box<dyn Controller>,
        reference: Box<dyn Trajectory>,
        settings: LoopSettings,
    ) -> Self {
        Self::with_source(model, controller, Source::Trajectory(reference), settings)
    }

    fn with_source(
        model: Model,
        controller: Box<dyn Controller>,
        reference: Source,
        settings: LoopSettings,
    ) -> Self {
        let pose = model.home_pose();
        // Newton from the previous cycle's pose converges in one or two steps; five bound it.
        let options = ForwardKinematicsOptions { tolerance: 1e-10, max_iterations: 5 };
        ControlLoop {
            model,
            controller,
            reference,
            setpoints_rejected: 0,
            settings,
            options,
            state: LoopState::Starting,
            reason: Reason::None,
            newest: None,
            start: None,
            pose,
            x_dot: Vector6::zeros(),
            x_ref: pose,
            pk: PoseKinematics::zeroed(),
            pose_time: None,
            fresh: false,
            held: None,
        }
    }

    /// A loop of `controller` that tracks live setpoints ([`ControlLoop::receive_setpoint`])
    /// smoothed within `limits`, the loop running every `period` s; until the first setpoint it
    /// holds the pose it starts at.
    pub fn streaming(
        model: Model,
        controller: Box<dyn Controller>,
        limits: &SmoothingLimits,
        period: f64,
        settings: LoopSettings,
    ) -> crate::error::Result<Self> {
        let smoother = Box::new(SetpointSmoother::new(limits, period, &model.home_pose())?);
        Ok(Self::with_source(model, controller, Source::Stream { smoother, last: None }, settings))
    }

    /// Takes a setpoint received at `t` (s): checked, it becomes the smoother's target (a loop
    /// that follows a trajectory ignores setpoints). Returns whether it was taken.
    pub fn receive_setpoint(&mut self, setpoint: &Setpoint, t: f64) -> bool {
        let Source::Stream { smoother, last } = &mut self.reference else {
            return false;
        };
        if check_pose(&self.model, &self.settings, &Vector6::from(setpoint.x)).is_err() {
            self.setpoints_rejected += 1;
            return false;
        }
        smoother.set_target(setpoint);
        *last = Some(t);
        true
    }

    /// Setpoints dropped on arrival (beyond the strokes' soft limits or the conditioning bound).
    pub fn setpoints_rejected(&self) -> u64 {
        self.setpoints_rejected
    }

    /// Takes a robot state received at `t` (s): the newest wins.
    pub fn receive(&mut self, state: RobotState, t: f64) {
        self.newest = Some((state, t));
        self.fresh = true;
    }

    /// The loop's state.
    pub fn state(&self) -> LoopState {
        self.state
    }

    /// Why the loop is in its safe action.
    pub fn reason(&self) -> Reason {
        self.reason
    }

    /// The reference's duration, s (infinite for setpoints).
    pub fn duration(&self) -> f64 {
        match &self.reference {
            Source::Trajectory(t) => t.duration(),
            Source::Stream { .. } => f64::INFINITY,
        }
    }

    /// Latches the safe action for `reason` (a fault already latched keeps its reason).
    pub fn stop(&mut self, reason: Reason) {
        if self.state != LoopState::Safe {
            self.state = LoopState::Safe;
            self.reason = reason;
        }
    }

    /// One cycle at time `t` (s, the loop's clock).
    pub fn cycle(&mut self, t: f64) -> Cycle {
        let Some((robot, received)) = self.newest else {
            if self.state == LoopState::Starting && t > self.settings.watchdog {
                // Never heard from the robot: nothing is commanded, but the loop says why.
                self.reason = Reason::Watchdog;
            }
            return self.output(t, None, Vector6::zeros(), Vector6::zeros(), Vector6::zeros(), false);
        };
        let (q, q_dot) = (Vector6::from(robot.q), Vector6::from(robot.q_dot));
        if self.state == LoopState::Safe {
            return self.safe(t, q, q_dot);
        }
        if t - received > self.settings.watchdog {
            self.stop(Reason::Watchdog);
            return self.safe(t, q, q_dot);
        }
        let fresh = core::mem::replace(&mut self.fresh, false);
        // A cycle with no newer state than the last cycle's (a state and a deadline straddling
        // each other, a lost datagram) holds the command computed from that state, while the
        // reference moves on: the controller has nothing new to act on, and acting on the older
        // pose against the reference of now would command a correction of the reference's speed
        // times a period, a kick to the robot each time (MuJoCo's plant tracked 119 µm RMS
        // instead of 7.5 µm when one cycle in ten went so; `tests/control.rs`).
        // (Position commands are the reference's alone and go on with it.)
        let hold = !fresh && self.state == LoopState::Running && !self.settings.position_mode;
        let result = match self.held.filter(|_| hold) {
            Some(held) => self.step_reference(t, None).map(|_| held),
            None => self.track(t, &q, &q_dot),
        };
        self.held = result.ok();
        match result {
            Ok(Tracked { tau, saturated, position }) => {
                let command = match position {
                    Some((q_ref, q_dot_ref)) => Command {
                        mode: CommandMode::Position,
                        tau: tau.into(),
                        q: q_ref.into(),
                        q_dot: q_dot_ref.into(),
                        state_sequence: None,
                    },
                    None => Command {
                        mode: CommandMode::Force,
                        tau: tau.into(),
                        q: robot.q,
                        q_dot: [0.0; 6],
                        state_sequence: None,
                    },
                };
                self.output(t, Some(command), q, q_dot, tau, saturated)
            }
            Err(reason) => {
                self.stop(reason);
                self.safe(t, q, q_dot)
            }
        }
    }

    /// The running cycle: the pose, the checks, the controller and the limits.
    fn track(&mut self, t: f64, q: &Vector6<f64>, q_dot: &Vector6<f64>) -> Result<Tracked, Reason> {
        let s = &self.settings;
        let mechanism = self.model.mechanism();
        for i in 0..6 {
            if !in_stroke(q[i], soft_stroke(&self.model, s, i)) {
                return Err(Reason::Stroke);
            }
            if s.speed_limit.is_some_and(|v| q_dot[i].abs() > v[i]) {
                return Err(Reason::Speed);
            }
        }
        let (ell, max_jump) = (mechanism.characteristic_length, s.max_jump);
        // Newton's first guess: the previous pose moved on at its rate for the time since (one
        // pose formation fewer a cycle than from the pose itself, BENCHMARKS.md), unless that
        // moves it by more than a tenth of a jump.
        let guess = match self.pose_time {
            Some(t0) => {
                let ahead = self.pose + self.x_dot * (t - t0);
                if pose_distance(&ahead, &self.pose, ell) <= 0.1 * max_jump { ahead } else { self.pose }
            }
            None => self.pose,
        };
        let x = forward_kinematics_into(&self.model, q, &guess, &self.options, &mut self.pk)
            .map_err(|_| Reason::Kinematics)?;
        if self.start.is_some() && pose_distance(&x, &self.pose, ell) > max_jump {
            return Err(Reason::BranchJump);
        }
        self.pk.check_condition(s.max_condition).map_err(|_| Reason::Singular)?;
        let x_dot = self.pk.platform_velocity(q_dot);
        let (r, start) = self.step_reference(t, Some(&x))?;
        if t == start && pose_distance(&x, &r.x, ell) > max_jump {
            return Err(Reason::Reference);
        }
        self.pose = x;
        self.pose_time = Some(t);
        self.x_dot = x_dot;
        // Running: the starting loop's "never heard from the robot" no longer holds.
        (self.state, self.reason) = (LoopState::Running, Reason::None);
        let state = State { x, x_dot };
        let zero = Vector6::zeros();
        // Position mode: the reference's inverse kinematics (its pose was checked against the
        // strokes and the conditioning bound before it was commanded), formed once for the
        // positions sent and the feedforward law, which takes them where they are its pose's.
        let reference_pk = if self.settings.position_mode {
            Some(PoseKinematics::new(&self.model, &r.x).map_err(|_| Reason::Reference)?)
        } else {
            None
        };
        let m = Measurement {
            t: t - start,
            state: &state,
            reference: &r,
            wrench: &zero,
            kinematics: Some(reference_pk.as_ref().unwrap_or(&self.pk)),
        };
        let mut tau = self.controller.control(&m).map_err(|_| Reason::Controller)?;
        if !tau.iter().all(|v| v.is_finite()) {
            return Err(Reason::Controller);
        }
        let mut saturated = false;
        if let Some(limit) = self.settings.force_limit {
            for i in 0..6 {
                let clamped = tau[i].clamp(-limit[i], limit[i]);
                saturated |= clamped != tau[i];
                tau[i] = clamped;
            }
        }
        let position = reference_pk.map(|pk| (pk.l, pk.actuator_rates(&r.x_dot)));
        Ok(Tracked { tau, saturated, position })
    }

    /// The reference at `t` (the stream's smoother stepped, started at the measured pose `x` on
    /// the first cycle), checked, and kept as the cycle's; with the reference's time 0 (`t` on
    /// the first cycle).
    fn step_reference(&mut self, t: f64, x: Option<&Vector6<f64>>) -> Result<(Sample, f64), Reason> {
        let s = &self.settings;
        let start = *self.start.get_or_insert(t);
        let r = match &mut self.reference {
            Source::Trajectory(tr) => reference_at(tr.as_ref(), t - start),
            Source::Stream { smoother, last } => {
                if t == start
                    && let Some(x) = x
                {
                    smoother.start_at(x, last.is_none());
                }
                if last.is_some_and(|t0| t - t0 > s.setpoint_watchdog) {
                    return Err(Reason::SetpointWatchdog);
                }
                let r: Sample = smoother.step().ok_or(Reason::Reference)?;
                // A settled smoother holds its target, checked when it came.
                if !smoother.settled() {
                    check_pose(&self.model, s, &r.x).map_err(|_| Reason::Reference)?;
                }
                r
            }
        };
        self.x_ref = r.x;
        Ok((r, start))
    }

    /// The safe action's command from the robot's q, q̇.
    fn safe(&self, t: f64, q: Vector6<f64>, q_dot: Vector6<f64>) -> Cycle {
        let zero = Vector6::zeros();
        let (mode, tau) = match self.settings.safe_action {
            SafeAction::Zero => (CommandMode::Zero, zero),
            SafeAction::Hold => match inverse_dynamics_fast(&self.model, &self.pose, &zero, &zero, None) {
                Ok(g) => (CommandMode::SafeHold, g - q_dot * self.settings.damping),
                Err(_) => (CommandMode::Zero, zero),
            },
        };
        let command = Command { mode, tau: tau.into(), q: q.into(), q_dot: [0.0; 6], state_sequence: None };
        self.output(t, Some(command), q, q_dot, tau, false)
    }

    fn output(
        &self,
        t: f64,
        command: Option<Command>,
        q: Vector6<f64>,
        q_dot: Vector6<f64>,
        tau: Vector6<f64>,
        saturated: bool,
    ) -> Cycle {
        Cycle {
            command,
            state: self.state,
            reason: self.reason,
            x: self.pose,
            x_dot: self.x_dot,
            x_ref: self.x_ref,
            q,
            q_dot,
            tau,
            saturated,
            state_age: self.newest.map_or(f64::NAN, |(_, received)| t - received),
        }
    }
}
