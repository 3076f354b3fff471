//! A run's tracking and effort figures (`pardyn simulate`'s and `pardyn demo`'s summary), summed
//! one record at a time so that a run of any length is summarized in constant memory: the RMS
//! and the largest position error |p − p_ref|, the RMS of the largest Euler-angle error, each
//! actuator's peak |τ_i|, the net work Σ τ·l̇ h and the energy Σ |τ_i l̇_i| h the actuators deliver
//! or absorb (h the record's period), and, with a `[drive]` that gives the motors' constants, the
//! motors' duty ([`crate::drive::Duty`]).

use nalgebra::Vector6;

use super::Record;
use crate::model::Model;

/// Tracking and effort figures of a run.
#[derive(Debug, Clone)]
pub struct Metrics {
    /// RMS of |position error|, m.
    pub rms_position: f64,
    /// Largest |position error|, m.
    pub max_position: f64,
    /// RMS of the largest Euler-angle error, rad.
    pub rms_orientation: f64,
    /// Peak |τ_i| per actuator, N.
    pub peak_tau: Vector6<f64>,
    /// Net work of the actuators ∫ τ·l̇ dt, J.
    pub work: f64,
    /// Energy the actuators deliver or absorb, ∫ Σ|τ_i l̇_i| dt, J.
    pub energy: f64,
    /// What the run asked of the drives, where the plant's `[drive]` gives the motors' constants.
    pub duty: Option<crate::drive::Duty>,
}

/// The running sums behind [`Metrics`], one record at a time: [`MetricsSum::add`] each record
/// of a run (as [`super::simulate_streaming`] hands them over), then [`MetricsSum::finish`].
#[derive(Debug, Clone)]
pub struct MetricsSum {
    dt: f64,
    count: u64,
    position2: f64,
    orientation2: f64,
    max_position: f64,
    peak: Vector6<f64>,
    work: f64,
    energy: f64,
    duty: Option<crate::drive::Duty>,
}

impl MetricsSum {
    /// Sums for a run of `plant` recorded every `dt` s (the control period).
    pub fn new(dt: f64, plant: &Model) -> MetricsSum {
        MetricsSum {
            duty: plant.drive().and_then(|d| crate::drive::Duty::new(d).ok()),
            dt,
            count: 0,
            position2: 0.0,
            orientation2: 0.0,
            max_position: 0.0,
            peak: Vector6::zeros(),
            work: 0.0,
            energy: 0.0,
        }
    }

    /// Adds one record.
    pub fn add(&mut self, r: &Record) {
        let e = r.state.x - r.reference.x;
        let ep = e.fixed_rows::<3>(0).norm();
        let eo = e.fixed_rows::<3>(3).amax();
        self.count += 1;
        self.position2 += ep * ep;
        self.orientation2 += eo * eo;
        self.max_position = self.max_position.max(ep);
        self.peak = self.peak.zip_map(&r.tau, |p: f64, t: f64| p.max(t.abs()));
        let p = r.tau.component_mul(&r.l_dot);
        self.work += p.sum() * self.dt;
        self.energy += p.abs().sum() * self.dt;
        if let Some(duty) = self.duty.as_mut() {
            duty.add(r.t, self.count, true, &r.tau, &r.l_dot);
        }
    }

    /// The records added so far.
    pub fn records(&self) -> u64 {
        self.count
    }

    /// The figures over the records added.
    pub fn finish(&self) -> Metrics {
        let n = self.count.max(1) as f64;
        Metrics {
            rms_position: (self.position2 / n).sqrt(),
            max_position: self.max_position,
            rms_orientation: (self.orientation2 / n).sqrt(),
            peak_tau: self.peak,
            work: self.work,
            energy: self.energy,
            duty: self.duty.clone(),
        }
    }
}
