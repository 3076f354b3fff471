//! 6-PUS: a slider on a fixed rail, a universal joint, a fixed-length link, a spherical joint
//! (the RCID is the member with vertical rails, d_i = z_B).
//!
//! The universal-joint centre is u_i = b_i + q_i d_i. Inverse kinematics, with w = s_i − b_i:
//! q_i = d_i·w − elbow_i · sqrt((d_i·w)² − |w|² + L_i²), so that a_i·d_i = elbow_i · sqrt(…):
//! the link leans to the side of the rail the elbow names. The root vanishes where the link is
//! normal to the rail (a leg singularity); a negative radicand means the platform joint is farther
//! from the rail's line than L_i (unreachable).
//!
//! Bodies: the slider, a point mass m_A at u_i (its momentum rate m_A q̈_i d_i less its weight
//! loads the actuator with m_A (q̈_i − g·d_i)), and the link ([`super::link`]), which spins as the
//! universal joint on the slider makes it where the model says so (`leg_spin = "exact"`: the
//! joint's first axis y_i is fixed in the slider, which does not turn, so y_i is constant in {B}).

use nalgebra::Vector3;

use super::link::LowerJoint;
use super::spin::Bend;
use super::{
    BodyForce, LEG_SINGULARITY_MEASURE, Leg, LegInertia, LegKind, LegMotion, LegPose, Link,
    MAX_LEG_PARAMETERS,
};
use crate::error::{Error, Result};
use crate::scalar::Real;

/// One 6-PUS leg.
#[derive(Debug, Clone, PartialEq)]
pub struct PusLeg {
    /// b_i, the rail point where q_i = 0, in {B}, m.
    pub base: Vector3<f64>,
    /// d_i, the unit rail direction in {B}.
    pub rail: Vector3<f64>,
    /// p_i, the platform joint centre in {P}, m.
    pub platform: Vector3<f64>,
    /// [q_min, q_max], m.
    pub stroke: [f64; 2],
    /// +1 or −1: the sign of a_i·d_i.
    pub elbow: f64,
    /// m_A, the slider's mass (a point mass at u_i), kg.
    pub slider_mass: f64,
    /// The link.
    pub link: Link,
    /// y_i, the first axis of the universal joint on the slider (unit, in {B}), where the link
    /// spins as the joint makes it (`leg_spin = "exact"`); `None` for the paper's link without
    /// spin (eq. 64).
    pub joint_axis: Option<Vector3<f64>>,
}

impl PusLeg {
    /// The first axis of the universal joint as the link's terms take it ([`LowerJoint`]).
    #[inline(always)]
    fn joint_y<S: Real>(&self) -> Option<Vector3<S>> {
        self.joint_axis.map(|y| y.map(S::constant))
    }
}

impl Leg for PusLeg {
    const KIND: LegKind = LegKind::Pus;
    const GROUPS: &'static [&'static str] = &["actuators", "links_translation", "links_rotation"];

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
        self.slider_mass + self.link.mass
    }

    fn base_side(&self, q: f64) -> (Vector3<f64>, f64) {
        (self.base + self.rail * q, self.link.length)
    }

    #[inline(always)]
    fn pose<S: Real>(&self, leg: usize, b_s_i: &Vector3<S>) -> Result<LegPose<S>> {
        let d = self.rail.map(S::constant);
        let w = b_s_i - self.base.map(S::constant);
        let big_l = self.link.length;
        let dw = d.dot(&w);
        let disc = dw * dw - w.dot(&w) + S::constant(big_l * big_l);
        if !disc.value().is_finite() {
            return Err(Error::Overflow {
                leg,
                quantity: "the discriminant of the link's closure",
                value: disc.value(),
            });
        }
        if !(disc.value() >= 0.0) {
            let wv = super::norm_value(&w);
            let distance = (wv * wv - dw.value() * dw.value()).max(0.0).sqrt();
            return Err(Error::Unreachable { leg, distance, link_length: big_l, excess: distance - big_l });
        }
        let root = disc.sqrt();
        let measure = root.value() / big_l;
        if measure < LEG_SINGULARITY_MEASURE {
            return Err(Error::LegSingular { leg, elevation: measure, limit: LEG_SINGULARITY_MEASURE });
        }
        let elbow = S::constant(self.elbow);
        let q = dw - elbow * root;
        let u = b_s_i - w + d * q;
        let a = b_s_i - u;
        // The joint's bend, kept in the leg pose (the axis is the leg's constant).
        let bend = match &self.joint_axis {
            Some(y) => {
                Bend::checked(leg, a.dot(&y.map(S::constant)) * S::constant(self.link.inv_l))?.stored()
            }
            None => Vector3::zeros(),
        };
        // a·d = elbow · root
        Ok(Link::pose(q, u, a, d, elbow * root, bend))
    }

    #[inline(always)]
    fn rates<S: Real>(&self, lp: &LegPose<S>, s_dot: &Vector3<S>, q_dot: S) -> (Vector3<S>, Vector3<S>) {
        Link::rates(lp, s_dot, q_dot, None)
    }

    #[inline(always)]
    fn motion<S: Real>(&self, lp: &LegPose<S>, s_dot: &Vector3<S>, s_ddot: &Vector3<S>) -> LegMotion<S> {
        Link::motion(lp, s_dot, s_ddot, None)
    }

    #[inline(always)]
    fn forces<S: Real>(
        &self,
        lp: &LegPose<S>,
        m: &LegMotion<S>,
        s_ddot: &Vector3<S>,
        g: &Vector3<S>,
    ) -> [BodyForce<S>; 3] {
        let slider =
            BodyForce { f: Vector3::zeros(), tau: (m.q_ddot - lp.t.dot(g)) * S::constant(self.slider_mass) };
        let (translation, rotation) =
            self.link.forces(lp, m, s_ddot, g, LowerJoint::on_slider(self.joint_y().as_ref(), lp).as_ref());
        [slider, translation, rotation]
    }

    #[inline(always)]
    fn inertia<S: Real>(&self, lp: &LegPose<S>) -> LegInertia<S> {
        let mut i = self.link.inertia(lp, LowerJoint::on_slider(self.joint_y().as_ref(), lp).as_ref());
        i.qq += S::constant(self.slider_mass);
        i
    }

    const PARAMETERS: &'static [&'static str] = &[
        "actuator.mass",
        "link.mass",
        "link.first_moment",
        "link.inertia_about_joint",
        "link.axial_inertia",
    ];

    fn parameters(&self) -> [f64; MAX_LEG_PARAMETERS] {
        let [m, h, j, a] = self.link.parameters();
        [self.slider_mass, m, h, j, a, 0.0]
    }

    #[inline(always)]
    fn regressor_loads<S: Real>(
        &self,
        lp: &LegPose<S>,
        m: &LegMotion<S>,
        s_ddot: &Vector3<S>,
        g: &Vector3<S>,
    ) -> [BodyForce<S>; MAX_LEG_PARAMETERS] {
        // The slider: m_A (q̈ − g·d) along the rail.
        let slider = BodyForce { f: Vector3::zeros(), tau: m.q_ddot - lp.t.dot(g) };
        let [lm, lh, lj, la] = self.link.regressor_loads(
            lp,
            m,
            s_ddot,
            g,
            LowerJoint::on_slider(self.joint_y().as_ref(), lp).as_ref(),
        );
        [slider, lm, lh, lj, la, BodyForce::zero()]
    }
}
