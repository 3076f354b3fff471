//! Conditioning and singularities of a pose.
//!
//! J_C maps the platform twist to the actuator rates, q̇ = J_C [v; ω]; row i is
//! [w_iᵀ, (ᴮR_P p_i × w_i)ᵀ] with w_i along the leg's link (or leg) vector a_i, so the row is the
//! line of action of leg i's force on the platform (a Plücker line [â_i; r_i × â_i]) scaled by
//! |w_i|. Its angular columns carry a length; dividing them by the characteristic length ℓ (the
//! mean distance of the platform joints from P, [`crate::legs::Mechanism::characteristic_length`])
//! makes every entry dimensionless, so that a condition number of J_C D, D = diag(1, 1, 1, 1/ℓ,
//! 1/ℓ, 1/ℓ), compares a translation by ℓ with a rotation by one radian.
//!
//! - **Conditioning index** κ = σ_max/σ_min of J_C D (1 at best, ∞ at a singularity). Rows of one
//!   model share a unit, so κ does not depend on the unit of q.
//! - **Type-II (platform) singularity**: the legs' lines of action become dependent. Measured by
//!   κ_lines, the condition number of the matrix of unit lines L D (J_C's rows normalized).
//! - **Type-I (leg) singularity**: a leg's actuator stops moving its platform joint along the link,
//!   |w_i| → ∞. Measured per leg by μ_i ∈ [0, 1]: the sine of the angle between the link and the
//!   plane normal to the actuated joint's motion, |a_i · t_i| / (|a_i| |t_i|) (6-PUS, 6-RUS); for a
//!   6-UPS, whose leg has no such singularity inside its stroke, q_i / q_max as the kinematics
//!   defines it ([`crate::legs::LEG_SINGULARITY_MEASURE`]).

use nalgebra::Matrix6;

use crate::kinematics::PoseKinematics;
use crate::model::Model;

/// The conditioning of one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conditioning {
    /// κ, the condition number of J_C D.
    pub condition: f64,
    /// κ_lines, the condition number of the unit lines of action L D (Type-II measure).
    pub line_condition: f64,
    /// μ_i, each leg's Type-I measure (1 far from the singularity, 0 at it).
    pub leg_measure: [f64; 6],
    /// ℓ, m.
    pub characteristic_length: f64,
}

impl Conditioning {
    /// The leg (1..6) nearest its Type-I singularity and its measure.
    pub fn weakest_leg(&self) -> (usize, f64) {
        let (i, m) = self
            .leg_measure
            .iter()
            .enumerate()
            .fold((0, f64::INFINITY), |best, (i, &m)| if m < best.1 { (i, m) } else { best });
        (i + 1, m)
    }
}

fn condition_number(m: &Matrix6<f64>) -> f64 {
    pardyn_core::linalg::condition_number(m)
}

/// The conditioning of the pose whose kinematics is `pk`.
pub fn conditioning(model: &Model, pk: &PoseKinematics<f64>) -> Conditioning {
    let ell = model.mechanism().characteristic_length;
    let mut scaled = pk.j_c;
    for r in 0..6 {
        for c in 3..6 {
            scaled[(r, c)] /= ell;
        }
    }
    let mut lines = scaled;
    let mut leg_measure = [0.0; 6];
    for (i, lp) in pk.legs.iter().enumerate() {
        let norm = lp.w.norm();
        for c in 0..6 {
            lines[(i, c)] /= norm;
        }
        let t = lp.t.norm();
        leg_measure[i] =
            if t > 0.0 { lp.a.dot(&lp.t).abs() / (lp.a.norm() * t) } else { lp.q / model.stroke(i)[1] };
    }
    Conditioning {
        condition: condition_number(&scaled),
        line_condition: condition_number(&lines),
        leg_measure,
        characteristic_length: ell,
    }
}
