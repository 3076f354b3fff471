//! The fixed-length link of 6-PUS and 6-RUS legs: a rigid, axisymmetric body from the lower joint
//! centre u_i (on the slider or at the crank end) to the spherical joint s_i, a_i = s_i − u_i,
//! |a_i| = L_i. The lower joint moves along a path u_i(q_i) with tangent t_i = ∂u_i/∂q_i and
//! t′_i = ∂t_i/∂q_i (0 on a straight rail).
//!
//! Kinematics (from |a_i| = L_i, differentiated twice):
//! - q̇ = w·ṡ with w = a/(a·t); ȧ = ṡ − q̇ t;
//! - q̈ = (a·s̈ + |ȧ|² − q̇² a·t′)/(a·t); ä = s̈ − q̈ t − q̇² t′;
//! - ẇ = (ȧ − w ρ̇)/ρ with ρ = a·t, ρ̇ = ȧ·t + q̇ a·t′.
//!
//! Bodies (the paper's sections 3.3 and 3.4 for a vertical rail, eqs. 42–74): the centre of mass
//! at p_L = s − k a (k = b_cm/L, b_cm from the spherical joint), so p̈_L = s̈ − k ä and its
//! velocity is (1 − k) ṡ + k q̇ t: the force f_L = m_L (p̈_L − g) loads the spherical joint with
//! (1 − k) f_L and the actuator with k t·f_L. The link turns with ω_L = a × ȧ / L² + σ n
//! (n = a/L): the paper's eq. 64 has no spin (σ = 0); with a universal joint at the lower end
//! (`leg_spin = "exact"`) σ is the spin it imposes ([`super::spin`]). For the axisymmetric link
//! (I_yy = I_zz = I⊥) the rate of its angular momentum does the power Ḣ·δω = δa·g with
//! g = (I⊥/L²)(ä − a (a·ä)/L²), plus I_xx (l_n·δn + l_Ω·δΩ) with the spin's loads l_n, l_Ω
//! ([`super::spin::load`]): since δa = δs − t δq, g + I_xx l_n/L loads the spherical joint and
//! −t·(g + I_xx l_n/L) + I_xx l_Ω·k the actuator (k the crank's axis, where the joint stands on
//! a crank).

use nalgebra::{Matrix3, Vector3};

use super::spin::{self, BaseTurn, Bend};
use super::{BodyForce, LegInertia, LegMotion, LegPose, normal_projection, reject};
use crate::scalar::Real;

/// The universal joint at a link's lower end, as a leg gives it at one pose: the joint's first
/// axis y in {B}, its bend, and the crank it stands on (`None` on a slider, which does not turn).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LowerJoint<'a, S: Real> {
    /// y, unit, in {B}.
    pub y: &'a Vector3<S>,
    /// p = n·y and 1/D ([`Bend`]).
    pub bend: Bend<S>,
    /// The crank it stands on (6-RUS): its unit axis k and y·k, a constant of the crank.
    pub crank: Option<(&'a Vector3<f64>, f64)>,
}

impl<'a, S: Real> LowerJoint<'a, S> {
    /// The joint on a slider, which does not turn, whose first axis is `y` (if any), its bend
    /// as the leg pose `lp` keeps it ([`Bend::stored`]).
    #[inline(always)]
    pub fn on_slider(y: Option<&'a Vector3<S>>, lp: &LegPose<S>) -> Option<Self> {
        y.map(|y| LowerJoint { y, bend: Bend::from_stored(&lp.y), crank: None })
    }
}

/// The link of one leg, with the constants its terms use.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// L_i, m.
    pub length: f64,
    /// m_L, kg.
    pub mass: f64,
    /// b_cm, the distance of the centre of mass from the spherical joint, m.
    pub com_offset: f64,
    /// I⊥ = I_yy = I_zz about the centre of mass, kg·m².
    pub inertia_perp: f64,
    /// I_xx, about the link axis, kg·m²: it enters where the link spins (a universal joint at
    /// its lower end with `leg_spin = "exact"`); without spin (eq. 64) it never does (the paper's
    /// matrix form carries it in eq. 57).
    pub inertia_axial: f64,
    /// k = b_cm / L.
    pub k: f64,
    /// 1 / L, 1/m.
    pub inv_l: f64,
    /// 1 / L², 1/m².
    pub inv_l2: f64,
    /// β = I⊥ / L², kg.
    pub(crate) beta: f64,
}

impl Link {
    /// A link of length `length` with mass `mass`, centre of mass `com_offset` from the spherical
    /// joint and moment of inertia `inertia_perp` about any axis normal to it through the centre
    /// of mass (and `inertia_axial` about its axis). The model validates the values.
    pub const fn new(
        length: f64,
        mass: f64,
        com_offset: f64,
        [inertia_axial, inertia_perp]: [f64; 2],
    ) -> Self {
        let inv_l2 = 1.0 / (length * length);
        Link {
            length,
            mass,
            com_offset,
            inertia_perp,
            inertia_axial,
            k: com_offset / length,
            inv_l: 1.0 / length,
            inv_l2,
            beta: inertia_perp * inv_l2,
        }
    }

    /// The link's leg pose from q, u, a and the path tangent t: w = a/(a·t) (`rho` = a·t), with
    /// the joint axis `y` where the leg forms one ([`LegPose::y`]).
    #[inline(always)]
    pub(crate) fn pose<S: Real>(
        q: S,
        u: Vector3<S>,
        a: Vector3<S>,
        t: Vector3<S>,
        rho: S,
        y: Vector3<S>,
    ) -> LegPose<S> {
        LegPose { q, u, a, t, w: a * (S::one() / rho), y }
    }

    /// (ȧ, ẇ), with `a_t1` = a·t′ and `t1` = t′ (`None` on a straight rail).
    #[inline(always)]
    pub(crate) fn rates<S: Real>(
        lp: &LegPose<S>,
        s_dot: &Vector3<S>,
        q_dot: S,
        t1: Option<&Vector3<S>>,
    ) -> (Vector3<S>, Vector3<S>) {
        let a_dot = s_dot - lp.t * q_dot;
        let rho = lp.a.dot(&lp.t);
        let mut rho_dot = a_dot.dot(&lp.t);
        if let Some(t1) = t1 {
            rho_dot += q_dot * lp.a.dot(t1);
        }
        (a_dot, (a_dot - lp.w * rho_dot) * (S::one() / rho))
    }

    /// q̇, q̈, ȧ, ä from ṡ, s̈ (`t1` as in [`Link::rates`]).
    #[inline(always)]
    pub(crate) fn motion<S: Real>(
        lp: &LegPose<S>,
        s_dot: &Vector3<S>,
        s_ddot: &Vector3<S>,
        t1: Option<&Vector3<S>>,
    ) -> LegMotion<S> {
        let q_dot = lp.w.dot(s_dot);
        let a_dot = s_dot - lp.t * q_dot;
        // q̈ (a·t) = a·s̈ + |ȧ|² − q̇² a·t′
        let mut num = lp.a.dot(s_ddot) + a_dot.dot(&a_dot);
        if let Some(t1) = t1 {
            num -= q_dot * q_dot * lp.a.dot(t1);
        }
        let q_ddot = num * (S::one() / lp.a.dot(&lp.t));
        let mut a_ddot = s_ddot - lp.t * q_ddot;
        if let Some(t1) = t1 {
            a_ddot -= t1 * (q_dot * q_dot);
        }
        LegMotion { q_dot, q_ddot, a_dot, a_ddot }
    }

    /// (translation, rotation): the link's momentum rates minus its weight on the two ports, the
    /// rotation with the spin that `joint` imposes (none where it is `None` or I_xx = 0).
    #[inline(always)]
    pub(crate) fn forces<S: Real>(
        &self,
        lp: &LegPose<S>,
        m: &LegMotion<S>,
        s_ddot: &Vector3<S>,
        g: &Vector3<S>,
        joint: Option<&LowerJoint<'_, S>>,
    ) -> (BodyForce<S>, BodyForce<S>) {
        let k = S::constant(self.k);
        // f_L = m_L (s̈ − k ä − g)
        let f_l = (s_ddot - m.a_ddot * k - g) * S::constant(self.mass);
        let translation = BodyForce { f: f_l * S::constant(1.0 - self.k), tau: k * lp.t.dot(&f_l) };
        // g = β (ä − a (a·ä)/L²)
        let mut q = reject(&m.a_ddot, &lp.a, S::constant(self.inv_l2)) * S::constant(self.beta);
        let mut direct = S::zero();
        if let Some(j) = joint.filter(|_| self.inertia_axial != 0.0) {
            let (on_joint, on_actuator) = self.spin_loads(lp, m, j);
            let i_xx = S::constant(self.inertia_axial);
            q += on_joint * i_xx;
            direct = on_actuator * i_xx;
        }
        let rotation = BodyForce { f: q, tau: direct - lp.t.dot(&q) };
        (translation, rotation)
    }

    /// The spin's loads per unit I_xx ([`spin::load`]) on the spherical joint, l_n/L, and on the
    /// actuator beyond −t·(l_n/L): l_Ω·k where the joint stands on a crank.
    #[inline(always)]
    fn spin_loads<S: Real>(
        &self,
        lp: &LegPose<S>,
        m: &LegMotion<S>,
        j: &LowerJoint<'_, S>,
    ) -> (Vector3<S>, S) {
        let turn =
            j.crank.map(|(axis, axis_dot_y)| BaseTurn { axis, axis_dot_y, q_dot: m.q_dot, q_ddot: m.q_ddot });
        let l = spin::load(&lp.a, &m.a_dot, &m.a_ddot, S::constant(self.inv_l), j.y, j.bend, turn.as_ref());
        (l.on_axis, l.on_base)
    }

    /// Per unit of (m_L, h_L = m_L b_cm, J_L = I⊥ + m_L b_cm², I_xx), the link's load. A point at
    /// s − λ a moves by (1 − λ) δs + λ t δq, so the inertia and weight of the mass distribution,
    /// (s̈ − λ ä − g) dm, do the virtual work
    /// μ₀ (s̈ − g)·δs + μ₁ [t·(s̈ − g) δq − (s̈ − g + ä)·δs] + μ₂ [ä·δs − t·ä δq]
    /// with μ₀ = m_L, μ₁ = h_L/L, μ₂ = J_L/L²; the rotation about the link axis does work only
    /// where the link spins (`joint`, [`Link::forces`]), and its load is zero otherwise.
    #[inline(always)]
    pub(crate) fn regressor_loads<S: Real>(
        &self,
        lp: &LegPose<S>,
        m: &LegMotion<S>,
        s_ddot: &Vector3<S>,
        g: &Vector3<S>,
        joint: Option<&LowerJoint<'_, S>>,
    ) -> [BodyForce<S>; 4] {
        let acc = s_ddot - g;
        let inv_l = S::constant(1.0 / self.length);
        let inv_l2 = S::constant(self.inv_l2);
        let axial = joint.map_or_else(BodyForce::zero, |j| {
            let (on_joint, on_actuator) = self.spin_loads(lp, m, j);
            BodyForce { f: on_joint, tau: on_actuator - lp.t.dot(&on_joint) }
        });
        [
            BodyForce { f: acc, tau: S::zero() },
            BodyForce { f: -(acc + m.a_ddot) * inv_l, tau: lp.t.dot(&acc) * inv_l },
            BodyForce { f: m.a_ddot * inv_l2, tau: -lp.t.dot(&m.a_ddot) * inv_l2 },
            axial,
        ]
    }

    /// (m_L, h_L = m_L b_cm, J_L = I⊥ + m_L b_cm², I_xx): the parameters of
    /// [`Link::regressor_loads`].
    pub(crate) fn parameters(&self) -> [f64; 4] {
        let b = self.com_offset;
        [self.mass, self.mass * b, self.inertia_perp + self.mass * b * b, self.inertia_axial]
    }

    /// The link's kinetic energy in (ṡ, q̇): velocity (1 − k) ṡ + k q̇ t,
    /// ½ β (ṡ − q̇ t)ᵀ P⊥ (ṡ − q̇ t) for the rotation normal to the link and, where the link spins,
    /// ½ I_xx σ² with σ = Σ_n·(ṡ − q̇ t)/L + q̇ Σ_Ω·k ([`spin::jacobian`]).
    #[inline(always)]
    pub(crate) fn inertia<S: Real>(
        &self,
        lp: &LegPose<S>,
        joint: Option<&LowerJoint<'_, S>>,
    ) -> LegInertia<S> {
        let (k, m) = (self.k, self.mass);
        let bp = normal_projection(&lp.a, S::constant(self.inv_l2)) * S::constant(self.beta);
        let bpt = bp * lp.t;
        let mut out = LegInertia {
            ss: bp + Matrix3::from_diagonal_element(S::constant(m * (1.0 - k) * (1.0 - k))),
            sq: lp.t * S::constant(m * k * (1.0 - k)) - bpt,
            qq: lp.t.dot(&lp.t) * S::constant(m * k * k) + lp.t.dot(&bpt),
        };
        if let Some(j) = joint.filter(|_| self.inertia_axial != 0.0) {
            let jac = spin::jacobian(&lp.a, S::constant(self.inv_l), j.y, j.bend, j.crank);
            out.add_rank_one(&jac.a, jac.turn - jac.a.dot(&lp.t), self.inertia_axial);
        }
        out
    }
}
