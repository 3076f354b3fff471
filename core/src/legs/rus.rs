//! 6-RUS: a crank turned by a motor on the base, a fixed-length link with ball joints (servo
//! hexapods).
//!
//! The crank end is c_i = b_i + h_i (cos q_i e_i + sin q_i f_i), f_i = k_i × e_i, with k_i the
//! motor axis and e_i the crank direction at q_i = 0 (both unit, e_i ⊥ k_i). With w = s_i − b_i,
//! A = w·e_i, B = w·f_i, C = (|w|² + h_i² − L_i²)/(2 h_i), R² = A² + B², the closure
//! |s_i − c_i| = L_i reads A cos q + B sin q = C. Its roots are cos q = (A C + ε B S)/R²,
//! sin q = (B C − ε A S)/R² with S = sqrt(R² − C²) and ε = ±1; on them
//! k_i·((c_i − b_i) × a_i) = ε h_i S, so the model's `elbow` picks ε. R² < C² means the link
//! cannot reach the crank circle (unreachable); S → 0 is where the two roots merge (a leg
//! singularity: the link lies in the plane of k_i and the crank).
//!
//! Bodies: the crank with everything turning with it, moment of inertia J about the motor axis
//! (its momentum rate J q̈_i) and weight m_c at e_c from the axis along the crank (its potential
//! gives −m_c e_c g·(k_i × ρ_i), ρ_i the unit crank direction); and the link ([`super::link`]),
//! on the path u = c_i(q) with t = k_i × (c_i − b_i) and t′ = −(c_i − b_i). The link's ball
//! joints leave its spin free and undriven (it stays zero); with `[mechanism] rus_lower_joint =
//! "universal"` and `leg_spin = "exact"` the joint at the crank end makes it spin
//! ([`super::spin`]): its first axis y_i is fixed in the crank, which turns with Ω = q̇_i k_i, so
//! y_i = α (c_i − b_i) + β t_i + γ k_i with constants α, β, γ.

use nalgebra::Vector3;

use super::link::LowerJoint;
use super::spin::Bend;
use super::{
    BodyForce, LEG_SINGULARITY_MEASURE, Leg, LegInertia, LegKind, LegMotion, LegPose, Link,
    MAX_LEG_PARAMETERS,
};
use crate::error::{Error, Result};
use crate::scalar::Real;

/// One 6-RUS leg.
#[derive(Debug, Clone, PartialEq)]
pub struct RusLeg {
    /// b_i, the crank pivot (a point on the motor axis), in {B}, m.
    pub base: Vector3<f64>,
    /// k_i, the unit motor axis in {B}.
    pub axis: Vector3<f64>,
    /// e_i, the unit crank direction at q_i = 0 (normal to k_i).
    pub crank_zero: Vector3<f64>,
    /// f_i = k_i × e_i.
    pub(crate) crank_normal: Vector3<f64>,
    /// h_i, the crank length, m.
    pub crank_length: f64,
    /// p_i, the platform joint centre in {P}, m.
    pub platform: Vector3<f64>,
    /// [q_min, q_max], rad, within (−π, π].
    pub stroke: [f64; 2],
    /// +1 or −1: the sign of k_i·((c_i − b_i) × a_i).
    pub elbow: f64,
    /// J, the moment of inertia of the crank and what turns with it about the motor axis, kg·m².
    pub crank_inertia: f64,
    /// m_c, the crank's mass (enters through its weight), kg.
    pub crank_mass: f64,
    /// e_c, the distance of the crank's centre of mass from the axis, along the crank, m.
    pub crank_com_offset: f64,
    /// The link.
    pub link: Link,
    /// (α, β, γ): the first axis of a universal joint at the crank end, fixed in the crank,
    /// y_i = α (c_i − b_i) + β t_i + γ k_i (1/m, 1/m, 1), where the link spins as that joint makes
    /// it (`rus_lower_joint = "universal"`, `leg_spin = "exact"`); `None` for ball joints at both
    /// ends (a free spin that nothing drives) or the paper's link without spin.
    pub joint_axis: Option<Vector3<f64>>,
}

impl RusLeg {
    /// Builds the leg; `axis` and `crank_zero` must already be unit and normal to each other.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        base: Vector3<f64>,
        axis: Vector3<f64>,
        crank_zero: Vector3<f64>,
        crank_length: f64,
        platform: Vector3<f64>,
        stroke: [f64; 2],
        elbow: f64,
        crank: [f64; 3],
        link: Link,
    ) -> Self {
        let [crank_inertia, crank_mass, crank_com_offset] = crank;
        RusLeg {
            base,
            axis,
            crank_zero,
            crank_normal: axis.cross(&crank_zero),
            crank_length,
            platform,
            stroke,
            elbow,
            crank_inertia,
            crank_mass,
            crank_com_offset,
            link,
            joint_axis: None,
        }
    }

    /// The universal joint as the link's terms take it (where there is one): its first axis
    /// y_i as the pose formed it ([`LegPose::y`]) on the crank turning about k_i, with
    /// y_i·k_i = γ (c_i − b_i and t_i are normal to k_i).
    #[inline(always)]
    fn lower_joint<'a, S: Real>(&'a self, lp: &'a LegPose<S>) -> Option<LowerJoint<'a, S>> {
        self.joint_axis.map(|c| LowerJoint {
            y: &lp.y,
            bend: Bend::of(&lp.a, S::constant(self.link.inv_l), &lp.y),
            crank: Some((&self.axis, c.z)),
        })
    }

    /// (α, β, γ) of a first axis `y` (unit, normal to the link) at the leg pose `lp` (f64).
    pub fn joint_axis_coefficients(&self, lp: &LegPose<f64>, y: &Vector3<f64>) -> Vector3<f64> {
        let h2 = self.crank_length * self.crank_length;
        Vector3::new(y.dot(&(lp.u - self.base)) / h2, y.dot(&lp.t) / h2, y.dot(&self.axis))
    }
}

impl Leg for RusLeg {
    const KIND: LegKind = LegKind::Rus;
    const GROUPS: &'static [&'static str] = &["cranks", "links_translation", "links_rotation"];

    fn platform_point(&self) -> &Vector3<f64> {
        &self.platform
    }
    fn base_point(&self) -> &Vector3<f64> {
        &self.base
    }
    fn stroke(&self) -> [f64; 2] {
        self.stroke
    }
    fn moving_mass(&self) -> f64 {
        self.link.mass
    }

    fn base_side(&self, q: f64) -> (Vector3<f64>, f64) {
        let (sin_q, cos_q) = crate::math::sin_cos(q);
        let rho = (self.crank_zero * cos_q + self.crank_normal * sin_q) * self.crank_length;
        (self.base + rho, self.link.length)
    }

    #[inline(always)]
    fn pose<S: Real>(&self, leg: usize, b_s_i: &Vector3<S>) -> Result<LegPose<S>> {
        let h = self.crank_length;
        let big_l = self.link.length;
        let (e, f) = (self.crank_zero.map(S::constant), self.crank_normal.map(S::constant));
        let w = b_s_i - self.base.map(S::constant);
        let (a_, b_) = (w.dot(&e), w.dot(&f));
        let w2 = w.dot(&w);
        let c_ = (w2 + S::constant(h * h - big_l * big_l)) * S::constant(0.5 / h);
        let r2 = a_ * a_ + b_ * b_;
        let disc = r2 - c_ * c_;
        if !disc.value().is_finite() {
            return Err(Error::Overflow {
                leg,
                quantity: "the discriminant of the link's closure",
                value: disc.value(),
            });
        }
        if !(disc.value() >= 0.0) {
            // The circle of the crank end is out of the link's reach: too far (C > R) or too close
            // (C < −R) at every point of it.
            let (w2v, rv) = (w2.value(), r2.value().max(0.0).sqrt());
            let (distance, excess) = if c_.value() > 0.0 {
                let d = (w2v + h * h - 2.0 * h * rv).max(0.0).sqrt();
                (d, d - big_l)
            } else {
                let d = (w2v + h * h + 2.0 * h * rv).sqrt();
                (d, big_l - d)
            };
            return Err(Error::Unreachable { leg, distance, link_length: big_l, excess });
        }
        let root = disc.sqrt();
        let measure = root.value() / big_l;
        if measure < LEG_SINGULARITY_MEASURE {
            return Err(Error::LegSingular { leg, elevation: measure, limit: LEG_SINGULARITY_MEASURE });
        }
        let eps = S::constant(self.elbow);
        let inv_r2 = S::one() / r2;
        let cos_q = (a_ * c_ + eps * b_ * root) * inv_r2;
        let sin_q = (b_ * c_ - eps * a_ * root) * inv_r2;
        let q = sin_q.atan2(cos_q);
        // c − b = h ρ; t = k × (c − b) = h (cos q f − sin q e)
        let hs = S::constant(h);
        let rho = (e * cos_q + f * sin_q) * hs;
        let t = (f * cos_q - e * sin_q) * hs;
        let u = self.base.map(S::constant) + rho;
        let a = b_s_i - u;
        // y = α (c − b) + β t + γ k, fixed in the crank.
        let y = match self.joint_axis {
            Some(c) => {
                let y =
                    rho * S::constant(c.x) + t * S::constant(c.y) + self.axis.map(|k| S::constant(k * c.z));
                Bend::checked(leg, a.dot(&y) * S::constant(self.link.inv_l))?;
                y
            }
            None => Vector3::zeros(),
        };
        // a·t = ε h S
        Ok(Link::pose(q, u, a, t, eps * hs * root, y))
    }

    #[inline(always)]
    fn rates<S: Real>(&self, lp: &LegPose<S>, s_dot: &Vector3<S>, q_dot: S) -> (Vector3<S>, Vector3<S>) {
        let t1 = self.base.map(S::constant) - lp.u;
        Link::rates(lp, s_dot, q_dot, Some(&t1))
    }

    #[inline(always)]
    fn motion<S: Real>(&self, lp: &LegPose<S>, s_dot: &Vector3<S>, s_ddot: &Vector3<S>) -> LegMotion<S> {
        let t1 = self.base.map(S::constant) - lp.u;
        Link::motion(lp, s_dot, s_ddot, Some(&t1))
    }

    #[inline(always)]
    fn forces<S: Real>(
        &self,
        lp: &LegPose<S>,
        m: &LegMotion<S>,
        s_ddot: &Vector3<S>,
        g: &Vector3<S>,
    ) -> [BodyForce<S>; 3] {
        // t = h k × ρ, so −m_c e_c g·(k × ρ) = −(m_c e_c / h) g·t.
        let weight = S::constant(self.crank_mass * self.crank_com_offset / self.crank_length);
        let crank = BodyForce {
            f: Vector3::zeros(),
            tau: m.q_ddot * S::constant(self.crank_inertia) - weight * lp.t.dot(g),
        };
        let (translation, rotation) = self.link.forces(lp, m, s_ddot, g, self.lower_joint(lp).as_ref());
        [crank, translation, rotation]
    }

    #[inline(always)]
    fn inertia<S: Real>(&self, lp: &LegPose<S>) -> LegInertia<S> {
        let mut i = self.link.inertia(lp, self.lower_joint(lp).as_ref());
        i.qq += S::constant(self.crank_inertia);
        i
    }

    const PARAMETERS: &'static [&'static str] = &[
        "crank.inertia",
        "crank.first_moment",
        "link.mass",
        "link.first_moment",
        "link.inertia_about_joint",
        "link.axial_inertia",
    ];

    fn parameters(&self) -> [f64; MAX_LEG_PARAMETERS] {
        let [m, h, j, a] = self.link.parameters();
        [self.crank_inertia, self.crank_mass * self.crank_com_offset, m, h, j, a]
    }

    #[inline(always)]
    fn regressor_loads<S: Real>(
        &self,
        lp: &LegPose<S>,
        m: &LegMotion<S>,
        s_ddot: &Vector3<S>,
        g: &Vector3<S>,
    ) -> [BodyForce<S>; MAX_LEG_PARAMETERS] {
        // The crank: J q̈ about the axis, and the weight of its first moment m_c e_c, −g·t / h.
        let z = Vector3::zeros();
        let inertia = BodyForce { f: z, tau: m.q_ddot };
        let weight = BodyForce { f: z, tau: -lp.t.dot(g) * S::constant(1.0 / self.crank_length) };
        let [lm, lh, lj, la] = self.link.regressor_loads(lp, m, s_ddot, g, self.lower_joint(lp).as_ref());
        [inertia, weight, lm, lh, lj, la]
    }
}
