//! 6-UPS: the Gough–Stewart platform. A universal joint at the base point b_i, a prismatic leg
//! (a cylinder hinged at the base and a piston held by the spherical joint), the spherical joint.
//!
//! q_i = |s_i − b_i|, n_i = (s_i − b_i)/q_i; there is no branch, so every pose is reachable and
//! only the stroke limits it (q_i → 0 would be a leg singularity). With a = s − b (ȧ = ṡ):
//! q̇ = n·ṡ, ṅ = (ṡ − n q̇)/q, q̈ = n·s̈ + q |ṅ|², n̈ = (s̈ − 2 q̇ ṅ − n q̈)/q.
//!
//! Bodies, both axisymmetric about n and turning with ω = n × ṅ (no spin about the leg axis, as
//! the paper's link, eq. 64; then Ḣ × n = I⊥ ω̇ × n = I⊥ P⊥ n̈ with P⊥ = 𝟙 − n nᵀ, so each body's
//! rotation loads the spherical joint with (I⊥/q) P⊥ n̈):
//! - the cylinder, centre of mass at b + e_c n: velocity (e_c/q) P⊥ ṡ, so f_c = m_c (e_c n̈ − g)
//!   loads the joint with (e_c/q) P⊥ f_c;
//! - the piston, centre of mass at s − e_p n: velocity (𝟙 − (e_p/q) P⊥) ṡ, so
//!   f_p = m_p (s̈ − e_p n̈ − g) loads the joint with (𝟙 − (e_p/q) P⊥) f_p.
//!
//! Everything moves with ṡ alone: nothing loads the actuator directly (τ_i acts along n_i between
//! the two bodies, and its power is τ_i q̇_i).
//!
//! With `leg_spin = "exact"` both bodies also spin together about n with the rate σ that the
//! universal joint at the base imposes ([`super::spin`]; its first axis y_i is fixed in {B}):
//! each adds I_xx (l_n·δn) with δn = P⊥ δs / q, i.e. the load I_xx l_n / q on the spherical joint
//! (l_n is normal to n), and ½ I_xx σ² to the kinetic energy.

use nalgebra::{Matrix3, Vector3};

use super::spin::{self, Bend};
use super::{
    BodyForce, LEG_SINGULARITY_MEASURE, Leg, LegInertia, LegKind, LegMotion, LegPose, MAX_LEG_PARAMETERS,
    reject,
};
use crate::error::{Error, Result};
use crate::scalar::Real;

/// An axisymmetric body of a 6-UPS leg (cylinder or piston).
#[derive(Debug, Clone, PartialEq)]
pub struct LegBody {
    /// Mass, kg.
    pub mass: f64,
    /// Distance of the centre of mass from its joint centre (the base joint for the cylinder,
    /// the platform joint for the piston), m.
    pub com_offset: f64,
    /// I⊥ = I_yy = I_zz about the centre of mass, kg·m².
    pub inertia_perp: f64,
    /// I_xx about the leg axis, kg·m²: it enters where the leg spins (`leg_spin = "exact"`);
    /// without spin (as eq. 64's link) it never does.
    pub inertia_axial: f64,
}

/// One 6-UPS leg.
#[derive(Debug, Clone, PartialEq)]
pub struct UpsLeg {
    /// b_i, the universal-joint centre in {B}, m.
    pub base: Vector3<f64>,
    /// p_i, the platform joint centre in {P}, m.
    pub platform: Vector3<f64>,
    /// [q_min, q_max], the range of |s_i − b_i|, m.
    pub stroke: [f64; 2],
    /// The cylinder (hinged at the base).
    pub cylinder: LegBody,
    /// The piston (held by the spherical joint).
    pub piston: LegBody,
    /// y_i, the first axis of the universal joint at the base (unit, in {B}), where the leg spins
    /// as the joint makes it (`leg_spin = "exact"`); `None` for the paper's leg without spin.
    pub joint_axis: Option<Vector3<f64>>,
}

impl UpsLeg {
    /// ṅ and n̈ from the leg pose and motion.
    #[inline(always)]
    fn n_rates<S: Real>(lp: &LegPose<S>, m: &LegMotion<S>) -> (Vector3<S>, Vector3<S>) {
        let inv_q = S::one() / lp.q;
        let n_dot = (m.a_dot - lp.w * m.q_dot) * inv_q;
        let n_ddot = (m.a_ddot - n_dot * (m.q_dot + m.q_dot) - lp.w * m.q_ddot) * inv_q;
        (n_dot, n_ddot)
    }

    /// The spin's load on the spherical joint per unit I_xx, l_n / q, where the leg spins.
    #[inline(always)]
    fn spin_load<S: Real>(
        &self,
        lp: &LegPose<S>,
        n_dot: &Vector3<S>,
        n_ddot: &Vector3<S>,
    ) -> Option<Vector3<S>> {
        self.joint_axis.map(|y| {
            let bend = Bend::from_stored(&lp.y);
            spin::load(&lp.w, n_dot, n_ddot, S::one(), &y.map(S::constant), bend, None).on_axis
                * (S::one() / lp.q)
        })
    }

    /// Σ I_xx of the two bodies, which spin together.
    fn axial_inertia(&self) -> f64 {
        self.cylinder.inertia_axial + self.piston.inertia_axial
    }
}

impl Leg for UpsLeg {
    const KIND: LegKind = LegKind::Ups;
    const GROUPS: &'static [&'static str] = &["cylinders", "pistons"];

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
        self.cylinder.mass + self.piston.mass
    }

    fn base_side(&self, q: f64) -> (Vector3<f64>, f64) {
        (self.base, q)
    }

    #[inline(always)]
    fn pose<S: Real>(&self, leg: usize, b_s_i: &Vector3<S>) -> Result<LegPose<S>> {
        let u = self.base.map(S::constant);
        let a = b_s_i - u;
        let q = a.dot(&a).sqrt();
        if !q.value().is_finite() {
            return Err(Error::Overflow { leg, quantity: "the leg length", value: q.value() });
        }
        let measure = q.value() / self.stroke[1];
        if !(measure >= LEG_SINGULARITY_MEASURE) {
            return Err(Error::LegSingular { leg, elevation: measure, limit: LEG_SINGULARITY_MEASURE });
        }
        let n = a * (S::one() / q);
        // The joint's bend, kept in the leg pose (the axis is the leg's constant).
        let y = match &self.joint_axis {
            Some(y) => Bend::checked(leg, n.dot(&y.map(S::constant)))?.stored(),
            None => Vector3::zeros(),
        };
        Ok(LegPose { q, u, a, t: Vector3::zeros(), w: n, y })
    }

    #[inline(always)]
    fn rates<S: Real>(&self, lp: &LegPose<S>, s_dot: &Vector3<S>, q_dot: S) -> (Vector3<S>, Vector3<S>) {
        // w = n: ẇ = ṅ = (ṡ − n q̇)/q
        (*s_dot, (s_dot - lp.w * q_dot) * (S::one() / lp.q))
    }

    #[inline(always)]
    fn motion<S: Real>(&self, lp: &LegPose<S>, s_dot: &Vector3<S>, s_ddot: &Vector3<S>) -> LegMotion<S> {
        let q_dot = lp.w.dot(s_dot);
        let n_dot = (s_dot - lp.w * q_dot) * (S::one() / lp.q);
        let q_ddot = lp.w.dot(s_ddot) + lp.q * n_dot.dot(&n_dot);
        LegMotion { q_dot, q_ddot, a_dot: *s_dot, a_ddot: *s_ddot }
    }

    #[inline(always)]
    fn forces<S: Real>(
        &self,
        lp: &LegPose<S>,
        m: &LegMotion<S>,
        s_ddot: &Vector3<S>,
        g: &Vector3<S>,
    ) -> [BodyForce<S>; 3] {
        let n = &lp.w;
        let inv_q = S::one() / lp.q;
        let (n_dot, n_ddot) = Self::n_rates(lp, m);
        let pn_ddot = reject(&n_ddot, n, S::one());
        let (c, p) = (&self.cylinder, &self.piston);
        // Cylinder: (e_c/q) P⊥ m_c (e_c n̈ − g) + (I⊥c/q) P⊥ n̈
        let f_c = (n_ddot * S::constant(c.com_offset) - g) * S::constant(c.mass);
        let mut cylinder = reject(&f_c, n, S::one()) * (S::constant(c.com_offset) * inv_q)
            + pn_ddot * (S::constant(c.inertia_perp) * inv_q);
        // Piston: (𝟙 − (e_p/q) P⊥) m_p (s̈ − e_p n̈ − g) + (I⊥p/q) P⊥ n̈
        let f_p = (s_ddot - n_ddot * S::constant(p.com_offset) - g) * S::constant(p.mass);
        let mut piston = f_p - reject(&f_p, n, S::one()) * (S::constant(p.com_offset) * inv_q)
            + pn_ddot * (S::constant(p.inertia_perp) * inv_q);
        // The spin: I_xx l_n / q for each body.
        if self.axial_inertia() != 0.0
            && let Some(l) = self.spin_load(lp, &n_dot, &n_ddot)
        {
            cylinder += l * S::constant(c.inertia_axial);
            piston += l * S::constant(p.inertia_axial);
        }
        let z = S::zero();
        [BodyForce { f: cylinder, tau: z }, BodyForce { f: piston, tau: z }, BodyForce::zero()]
    }

    #[inline(always)]
    fn inertia<S: Real>(&self, lp: &LegPose<S>) -> LegInertia<S> {
        let n = &lp.w;
        let inv_q = S::one() / lp.q;
        let (c, p) = (&self.cylinder, &self.piston);
        let nn = n * n.transpose();
        let perp = Matrix3::identity() - nn;
        // m_c (e_c/q)² + m_p (1 − e_p/q)² + (I⊥c + I⊥p)/q² on P⊥, and m_p on n nᵀ
        let ec = S::constant(c.com_offset) * inv_q;
        let one_ep = S::one() - S::constant(p.com_offset) * inv_q;
        let coef = S::constant(c.mass) * ec * ec
            + S::constant(p.mass) * one_ep * one_ep
            + S::constant(c.inertia_perp + p.inertia_perp) * inv_q * inv_q;
        let mut out =
            LegInertia { ss: perp * coef + nn * S::constant(p.mass), sq: Vector3::zeros(), qq: S::zero() };
        // The spin: σ = Σ_n·ṅ with ṅ = P⊥ ṡ / q and Σ_n normal to n, so σ = (Σ_n / q)·ṡ.
        if let Some(y) = self.joint_axis.filter(|_| self.axial_inertia() != 0.0) {
            let jac = spin::jacobian(n, S::one(), &y.map(S::constant), Bend::from_stored(&lp.y), None);
            out.add_rank_one(&(jac.a * inv_q), S::zero(), self.axial_inertia());
        }
        out
    }

    const PARAMETERS: &'static [&'static str] = &[
        "cylinder.first_moment",
        "cylinder.inertia_about_joint",
        "piston.mass",
        "piston.first_moment",
        "piston.inertia_about_joint",
        "leg.axial_inertia",
    ];

    fn parameters(&self) -> [f64; MAX_LEG_PARAMETERS] {
        let (c, p) = (&self.cylinder, &self.piston);
        [
            c.mass * c.com_offset,
            c.inertia_perp + c.mass * c.com_offset * c.com_offset,
            p.mass,
            p.mass * p.com_offset,
            p.inertia_perp + p.mass * p.com_offset * p.com_offset,
            self.axial_inertia(),
        ]
    }

    /// The cylinder turns about b (its mass alone never enters): a point at b + λ n moves by
    /// λ P⊥ δs / q, so its first moment h_c and its moment of inertia about the base joint J_c
    /// load the joint with P⊥ (J_c n̈ − h_c g)/q. A piston point at s − λ n moves by
    /// (𝟙 − (λ/q) P⊥) δs: m_p loads it with s̈ − g, h_p with −n̈ − P⊥ (s̈ − g)/q and J_p (about the
    /// platform joint) with P⊥ n̈ / q. The two bodies' axial moments I_xx (leg.axial_inertia,
    /// their sum: they spin together) load it with l_n / q where the leg spins, and not at all
    /// otherwise.
    #[inline(always)]
    fn regressor_loads<S: Real>(
        &self,
        lp: &LegPose<S>,
        m: &LegMotion<S>,
        s_ddot: &Vector3<S>,
        g: &Vector3<S>,
    ) -> [BodyForce<S>; MAX_LEG_PARAMETERS] {
        let n = &lp.w;
        let inv_q = S::one() / lp.q;
        let (n_dot, n_ddot) = Self::n_rates(lp, m);
        let turn = reject(&n_ddot, n, S::one()) * inv_q;
        let acc = s_ddot - g;
        let z = S::zero();
        let load = |f: Vector3<S>| BodyForce { f, tau: z };
        [
            load(-reject(g, n, S::one()) * inv_q),
            load(turn),
            load(acc),
            load(-(n_ddot + reject(&acc, n, S::one()) * inv_q)),
            load(turn),
            load(self.spin_load(lp, &n_dot, &n_ddot).unwrap_or_else(Vector3::zeros)),
        ]
    }
}
