//! A trajectory against every limit of the model (`pardyn check`): reach and the strokes (each
//! leg's margin to the nearer end), the leg and platform singularities (the worst conditioning
//! index and the nearest leg singularity, [`mod@super::conditioning`]), and, with actuator ratings,
//! the speeds (q̇ = J_E ẋ) and forces (the inverse dynamics) it needs; with a `[drive]` that gives
//! the motors' constants, what it asks of each motor ([`crate::drive::Duty`]).
//!
//! [`TrajectoryCheck`] takes the trajectory one sample at a time, so that any reader (the command
//! line's tables, Python's arrays) feeds it, and keeps the worst value of each quantity with the
//! sample it is at; it can also keep every sample's values for a plot.

use nalgebra::Vector6;

use super::conditioning;
use crate::drive::Duty;
use crate::dynamics::{Workspace, inverse_dynamics};
use crate::error::{Error, Result};
use crate::kinematics::PoseKinematics;
use crate::model::Model;

/// The worst value of a quantity along the trajectory and where: the sample's line (or record)
/// and time, and the leg (1..6; 0 where the quantity is not a leg's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Worst {
    /// The value.
    pub value: f64,
    /// The line (or record) of the sample.
    pub line: u64,
    /// Its time, where the trajectory has one.
    pub t: Option<f64>,
    /// The leg, 1..6 (0: none).
    pub leg: usize,
}

impl Worst {
    fn new(start: f64) -> Self {
        Worst { value: start, line: 0, t: None, leg: 0 }
    }

    /// Raises the worst ratio to the largest |values_i| / limit_i of this sample if it is larger.
    fn raise(&mut self, values: &Vector6<f64>, limit: &[f64; 6], line: u64, t: Option<f64>) {
        for (i, (v, l)) in values.iter().zip(limit).enumerate() {
            let r = v.abs() / l;
            if r > self.value {
                *self = Worst { value: r, line, t, leg: i + 1 };
            }
        }
    }
}

/// Every sample's values, for a plot.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct History {
    /// t, or the sample's number where the trajectory has no t.
    pub at: Vec<f64>,
    /// κ.
    pub condition: Vec<f64>,
    /// The smallest leg measure μ_i.
    pub measure: Vec<f64>,
    /// (q_i − q_min) / (q_max − q_min) per leg.
    pub stroke: [Vec<f64>; 6],
    /// |q̇_i| / limit per leg, where there is a speed limit.
    pub speed: [Vec<f64>; 6],
    /// |τ_i| / limit per leg, where there is a force limit.
    pub force: [Vec<f64>; 6],
}

/// A trajectory checked so far.
#[derive(Debug, Clone)]
pub struct TrajectoryCheck<'a> {
    model: &'a Model,
    force_limit: Option<[f64; 6]>,
    speed_limit: Option<[f64; 6]>,
    ws: Workspace<f64>,
    /// The samples taken.
    pub samples: u64,
    /// The poses the mechanism cannot take: the first [`TrajectoryCheck::UNREACHABLE_KEPT`], with
    /// their lines.
    pub unreachable: Vec<(u64, Error)>,
    /// The worst conditioning index κ.
    pub condition: Worst,
    /// The nearest leg singularity: the smallest measure μ_i and its leg.
    pub measure: Worst,
    /// Each leg's smallest margin to the nearer end of its stroke (negative: outside it), m or rad.
    pub margin: [Worst; 6],
    /// The largest |q̇_i| / limit, where there is a speed limit.
    pub speed_ratio: Worst,
    /// The largest |τ_i| / limit, where there is a force limit.
    pub force_ratio: Worst,
    /// Whether every sample had the rates ẋ.
    pub has_rates: bool,
    /// Whether every sample had the accelerations ẍ.
    pub has_accel: bool,
    /// Whether every sample had a time.
    pub timed: bool,
    /// The motors' duty where the model's drive gives what it needs, else why not (an empty
    /// message where the model has no drive).
    pub duty: std::result::Result<Duty, String>,
    /// Every sample's values, where asked for.
    pub history: Option<History>,
}

impl<'a> TrajectoryCheck<'a> {
    /// How many unreachable poses are kept with their errors.
    pub const UNREACHABLE_KEPT: usize = 10;

    /// A check of `model` against the actuator force and speed limits given (`None`: not
    /// checked), keeping every sample's values for a plot when `history` is set.
    pub fn new(
        model: &'a Model,
        force_limit: Option<[f64; 6]>,
        speed_limit: Option<[f64; 6]>,
        history: bool,
    ) -> Self {
        let duty = match model.drive() {
            Some(d) => Duty::new(d).map_err(|k| format!("the drive gives no {}", k.0)),
            None => Err(String::new()),
        };
        TrajectoryCheck {
            model,
            force_limit,
            speed_limit,
            ws: Workspace::new(model),
            samples: 0,
            unreachable: Vec::new(),
            condition: Worst::new(0.0),
            measure: Worst::new(f64::INFINITY),
            margin: [Worst::new(f64::INFINITY); 6],
            speed_ratio: Worst::new(0.0),
            force_ratio: Worst::new(0.0),
            has_rates: true,
            has_accel: true,
            timed: true,
            duty,
            history: history.then(History::default),
        }
    }

    /// Takes the sample at `line` (time `t`, where the trajectory has one): the pose `x`, and its
    /// rates and accelerations where the trajectory has them. A pose the mechanism cannot take is
    /// recorded ([`TrajectoryCheck::unreachable`]), not an error; an error is a state whose
    /// dynamics cannot be formed (a non-finite rate, say).
    pub fn add(
        &mut self,
        line: u64,
        t: Option<f64>,
        x: &Vector6<f64>,
        rate: Option<&Vector6<f64>>,
        accel: Option<&Vector6<f64>>,
    ) -> Result<()> {
        self.samples += 1;
        self.timed &= t.is_some();
        let model = self.model;
        let at = |value: f64, leg: usize| Worst { value, line, t, leg };
        let pk = match PoseKinematics::new_ignoring_stroke(model, x) {
            Ok(pk) => pk,
            Err(e) => {
                if self.unreachable.len() < Self::UNREACHABLE_KEPT {
                    self.unreachable.push((line, e));
                }
                return Ok(());
            }
        };
        let c = conditioning(model, &pk);
        let (leg, mu) = c.weakest_leg();
        if let Some(h) = self.history.as_mut() {
            h.at.push(t.unwrap_or(self.samples as f64));
            h.condition.push(c.condition);
            h.measure.push(mu);
            for i in 0..6 {
                let [lo, hi] = model.stroke(i);
                h.stroke[i].push((pk.l[i] - lo) / (hi - lo));
            }
        }
        if c.condition > self.condition.value {
            self.condition = at(c.condition, 0);
        }
        if mu < self.measure.value {
            self.measure = at(mu, leg);
        }
        for (i, worst) in self.margin.iter_mut().enumerate() {
            let [lo, hi] = model.stroke(i);
            let m = (pk.l[i] - lo).min(hi - pk.l[i]);
            if m < worst.value {
                *worst = at(m, i + 1);
            }
        }
        self.has_rates &= rate.is_some();
        self.has_accel &= accel.is_some();
        if let (Some(limit), Some(rate)) = (self.speed_limit, rate) {
            let q_dot = pk.j_e() * rate;
            self.speed_ratio.raise(&q_dot, &limit, line, t);
            if let Some(h) = self.history.as_mut() {
                (0..6).for_each(|i| h.speed[i].push(q_dot[i].abs() / limit[i]));
            }
        }
        if let (Some(rate), Some(accel)) = (rate, accel)
            && (self.force_limit.is_some() || self.duty.is_ok())
        {
            let tau = inverse_dynamics(model, &mut self.ws, x, rate, accel, None)?.tau;
            if let Some(limit) = self.force_limit {
                self.force_ratio.raise(&tau, &limit, line, t);
                if let Some(h) = self.history.as_mut() {
                    (0..6).for_each(|i| h.force[i].push(tau[i].abs() / limit[i]));
                }
            }
            if let Ok(duty) = self.duty.as_mut() {
                duty.add(t.unwrap_or(self.samples as f64), line, t.is_some(), &tau, &self.ws.rates.l_dot);
            }
        }
        Ok(())
    }
}
