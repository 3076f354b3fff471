//! Kinematics of the family, written once over the [`Leg`] trait: inverse kinematics leg by
//! leg, the Jacobians J_C and J_E (eqs. 5–9) and their exact time derivatives, forward
//! kinematics, and the velocity and acceleration maps between the platform and the actuators.
//!
//! Row i of J_C is c_i = [w_iᵀ, (ᴮR_P p_i × w_i)ᵀ], where w_i is the leg's Jacobian row
//! direction (q̇_i = w_i · ṡ_i, [`crate::legs::LegPose`]); for the RCID w_i = a_i / a_iz, the
//! paper's eq. 6. The computation is staged as the dynamics needs it:
//! [`PoseKinematics`] depends on the pose x only, [`RateKinematics`] on x and ẋ. This module
//! knows the legs ([`crate::legs`]), not the model: a model validates itself through it.

mod forward;
pub mod orientation;

pub use forward::{
    ForwardKinematicsOptions, forward_kinematics, forward_kinematics_from, forward_kinematics_in_mode,
    forward_kinematics_into,
};
pub use orientation::{euler_angles, euler_rate_jacobian, euler_rate_jacobian_dot, rotation};

use nalgebra::{Matrix3, Matrix6, RowVector6, Vector3, Vector6};

use crate::error::{Error, Result};
pub use crate::legs::LEG_SINGULARITY_MEASURE as LEG_SINGULARITY_ELEVATION;
use crate::legs::{Leg, LegKind, LegPose, Mechanism};
use crate::linalg::Lu;
use crate::scalar::Real;
use crate::with_legs;

/// Smallest |cos θ| accepted: J_A (eq. 9) has det = −cos θ, singular at θ = ±90°.
pub const EULER_SINGULARITY_COS: f64 = 1e-3;

/// Smallest min/max LU-pivot ratio of the scaled J_C accepted. Over the RCID workspace the scaled
/// J_C has a condition number of at most 2.4 (pivot ratios of order 0.1); the ratio falls roughly
/// as the distance to a platform singularity, so 10⁻⁸ refuses only poses within a hair of one
/// (e.g. the RCID's at θ ≈ −61.8° at the home position), where τ would lose 8 digits.
pub const PLATFORM_SINGULARITY_PIVOT_RATIO: f64 = 1e-8;

/// A stroke limit accepts values within this fraction of the stroke's span beyond it: the
/// rounding of a value computed from, or typed at, the limit (1e-12 of a 70 mm stroke is 70 fm).
pub const STROKE_RELATIVE_TOLERANCE: f64 = 1e-12;

/// Everything that depends on the pose x only (stage 1).
///
/// Names carry frames: `b_r_p` is ᴮR_P, `b_p_i[i]` is the platform joint offset p_i expressed in
/// {B} (the paper's ᴾp_i|_B), `legs[i].a` the link (or leg) vector a_i in {B}.
#[derive(Debug, Clone, Copy)]
pub struct PoseKinematics<S: Real> {
    /// The pose x = [x, y, z, ψ, θ, φ] (m, rad).
    pub x: Vector6<S>,
    /// Sines and cosines of ψ, θ, φ.
    pub trig: orientation::EulerTrig<S>,
    /// ᴮR_P (eq. 4).
    pub b_r_p: Matrix3<S>,
    /// J_A (eq. 9).
    pub j_a: Matrix3<S>,
    /// ᴮR_P · p_i: the platform joint points relative to P, in {B}, m.
    pub b_p_i: [Vector3<S>; 6],
    /// Each leg's inverse kinematics: q_i, u_i, a_i, t_i, w_i.
    pub legs: [LegPose<S>; 6],
    /// q: the actuator coordinates (m, or rad for 6-RUS).
    pub l: Vector6<S>,
    /// J_C (eq. 6): q̇ = J_C [v; ω]; row i is [w_iᵀ, (ᴮR_P p_i × w_i)ᵀ].
    pub j_c: Matrix6<S>,
    /// LU of J_C·D, D = diag(1, 1, 1, 1/ℓ, 1/ℓ, 1/ℓ) (columns made consistent by the
    /// characteristic length ℓ). J_E = J_C T ([`PoseKinematics::j_e`]) is singular exactly where
    /// J_C is (T is regular away from θ = ±90°, checked separately), and every solve with J_E
    /// goes through J_C and J_A.
    pub(crate) j_c_lu: Lu<S>,
    /// 1/ℓ, the column scale of `j_c_lu`.
    pub(crate) scale: S,
}

/// Checks that every component of a state vector is finite. The test on the hot path is one sum
/// of the components times zero, NaN exactly when a component is NaN or infinite; the component
/// is looked for only then.
#[inline(always)]
pub fn check_finite<S: Real>(field: &'static str, v: &Vector6<S>) -> Result<()> {
    if v.iter().fold(0.0, |s, c| s + c.value() * 0.0) == 0.0 {
        return Ok(());
    }
    Err(non_finite(field, v))
}

/// The error of a vector with a component that is not finite.
#[cold]
fn non_finite<S: Real>(field: &'static str, v: &Vector6<S>) -> Error {
    let value = v.iter().map(|c| c.value()).find(|c| !c.is_finite()).unwrap_or(f64::NAN);
    Error::NonFinite { field, value }
}

/// Whether a result is finite: one sum of the six values on the hot path (NaN or ±∞ when any of
/// them is; a sum that overflows means values near 1e308, an overflow too). A result of finite
/// inputs that is not is an overflow inside the computation (velocity products of rates near
/// 1e154 and up), reported by [`overflow_of`].
#[inline]
pub fn finite_result<S: Real>(v: &Vector6<S>) -> bool {
    v.iter().fold(0.0, |s, c| s + c.value()).is_finite()
}

/// The error of a result `v` (named `output`) that is not finite: it names the result's first
/// non-finite component and the input of largest magnitude.
#[cold]
pub fn overflow_of<S: Real>(
    output: &'static str,
    v: &Vector6<S>,
    inputs: &[(&'static str, &Vector6<S>)],
) -> Error {
    let index = v.iter().position(|c| !c.value().is_finite()).unwrap_or(0);
    let (mut input, mut input_index, mut largest) = ("", 0, 0.0_f64);
    for (name, x) in inputs {
        for (k, c) in x.iter().enumerate() {
            if c.value().abs() > largest.abs() || input.is_empty() {
                (input, input_index, largest) = (name, k, c.value());
            }
        }
    }
    Error::ResultOverflow { output, index, value: v[index].value(), input, input_index, largest }
}

/// Checks the inputs of a dynamics call: every named vector and the wrench, if any, finite.
#[inline(always)]
pub fn check_inputs<S: Real>(
    named: &[(&'static str, &Vector6<S>)],
    wrench: Option<&Vector6<S>>,
) -> Result<()> {
    for (field, v) in named {
        check_finite(field, v)?;
    }
    wrench.map_or(Ok(()), |w| check_finite("wrench", w))
}

impl<S: Real> PoseKinematics<S> {
    /// Zeros (the identity for the rotation and the LU), for scratch that every call overwrites:
    /// a [`crate::dynamics::Workspace`] of a model whose home pose is not usable.
    #[inline(always)]
    pub fn zeroed() -> Self {
        let z3 = Vector3::zeros();
        let legs = [LegPose { q: S::zero(), u: z3, a: z3, t: z3, w: z3, y: z3 }; 6];
        let zero = S::zero();
        PoseKinematics {
            x: Vector6::zeros(),
            trig: orientation::EulerTrig {
                s_psi: zero,
                c_psi: S::one(),
                s_theta: zero,
                c_theta: S::one(),
                s_phi: zero,
                c_phi: S::one(),
            },
            b_r_p: Matrix3::identity(),
            j_a: Matrix3::identity(),
            b_p_i: [z3; 6],
            legs,
            l: Vector6::zeros(),
            j_c: Matrix6::zeros(),
            j_c_lu: Lu::identity(),
            scale: S::one(),
        }
    }

    /// Inverse kinematics and Jacobians at pose x, with every check: finite input, Euler
    /// singularity, reachability of each leg, leg singularity (and a universal joint's lock),
    /// stroke, platform singularity, the side of the base.
    #[inline]
    pub fn new<M: AsRef<Mechanism> + ?Sized>(mechanism: &M, x: &Vector6<S>) -> Result<Self> {
        let m = mechanism.as_ref();
        with_legs!(&m.legs, legs => Self::of_legs(m, legs, x, true))
    }

    /// [`PoseKinematics::new`] into `self`: the scratch reused, nothing copied (after an error
    /// `self` is scratch, not a result).
    #[inline]
    pub fn set<M: AsRef<Mechanism> + ?Sized>(&mut self, mechanism: &M, x: &Vector6<S>) -> Result<()> {
        let m = mechanism.as_ref();
        with_legs!(&m.legs, legs => self.set_of_legs(m, legs, x, true))
    }

    /// As [`PoseKinematics::new`] without the stroke check (for iterates of forward kinematics,
    /// or for studies beyond the actuators' range).
    #[inline]
    pub fn new_ignoring_stroke<M: AsRef<Mechanism> + ?Sized>(mechanism: &M, x: &Vector6<S>) -> Result<Self> {
        let m = mechanism.as_ref();
        with_legs!(&m.legs, legs => Self::of_legs(m, legs, x, false))
    }

    /// [`PoseKinematics::new_ignoring_stroke`] into `self` (after an error `self` is scratch).
    #[inline]
    pub fn set_ignoring_stroke<M: AsRef<Mechanism> + ?Sized>(
        &mut self,
        mechanism: &M,
        x: &Vector6<S>,
    ) -> Result<()> {
        let m = mechanism.as_ref();
        with_legs!(&m.legs, legs => self.set_of_legs(m, legs, x, false))
    }

    /// The kinematics of `mechanism`, whose six legs of one type are `legs`, with every check of
    /// [`PoseKinematics::new`] (the stroke's as `check_stroke` says): [`PoseKinematics::set_of_legs`]
    /// into fresh scratch, for the callers that keep the result.
    #[inline(always)]
    pub fn of_legs<L: Leg>(
        mechanism: &Mechanism,
        legs: &[L; 6],
        x: &Vector6<S>,
        check_stroke: bool,
    ) -> Result<Self> {
        let mut pk = Self::zeroed();
        pk.set_of_legs(mechanism, legs, x, check_stroke)?;
        Ok(pk)
    }

    /// Overwrites `self` with the kinematics at x of `mechanism`, whose six legs of one type are
    /// `legs`, with every check of [`PoseKinematics::new`] (the stroke's as `check_stroke` says),
    /// the side of the base last ([`Mechanism::check_side`]): the monomorphic core of
    /// [`PoseKinematics::new`], of the dynamics and of the regressor. Everything is written in
    /// place, J_C straight into its factorization's rows: the fast path's scratch is never
    /// copied (returned by value, its 2 kB cost about 500 instructions of `memcpy` per
    /// inverse-dynamics call). After an error `self` holds a partly updated pose: scratch, not
    /// a result.
    #[inline(always)]
    pub fn set_of_legs<L: Leg>(
        &mut self,
        mechanism: &Mechanism,
        legs: &[L; 6],
        x: &Vector6<S>,
        check_stroke: bool,
    ) -> Result<()> {
        check_finite("pose", x)?;
        let trig = orientation::EulerTrig::new(x[3], x[4], x[5]);
        let cos_theta = trig.c_theta.value().abs();
        if cos_theta < EULER_SINGULARITY_COS {
            return Err(Error::EulerSingular {
                theta: x[4].value(),
                cos_theta,
                limit: EULER_SINGULARITY_COS,
            });
        }
        self.x = *x;
        self.trig = trig;
        self.b_r_p = trig.rotation();
        self.j_a = trig.euler_rate_jacobian();
        let pos = Vector3::new(x[0], x[1], x[2]);
        let scale = S::constant(1.0 / mechanism.characteristic_length);
        self.scale = scale;
        for (i, leg) in legs.iter().enumerate() {
            let rp = self.b_r_p * leg.platform_point().map(S::constant);
            self.legs[i] = leg.pose(i + 1, &(pos + rp))?;
            let w = self.legs[i].w;
            // row i of J_C (eq. 6): [w_iᵀ, (R p_i × w_i)ᵀ], and of J_C·D for its factorization
            let m = rp.cross(&w);
            self.j_c.set_row(i, &RowVector6::new(w.x, w.y, w.z, m.x, m.y, m.z));
            self.j_c_lu.rows_mut()[i] = [w.x, w.y, w.z, m.x * scale, m.y * scale, m.z * scale];
            self.b_p_i[i] = rp;
            self.l[i] = self.legs[i].q;
        }
        // A pose outside the strokes is out of the device's reach, whatever J_C is (far away its
        // legs are nearly parallel and J_C singular): that is the error to report.
        if check_stroke {
            check_stroke_of(legs, &self.l)?;
        }
        self.j_c_lu.factor();
        // Written to reject NaN too (a model whose ℓ is 0 scales the columns by infinity).
        if !(self.j_c_lu.pivot_ratio() >= PLATFORM_SINGULARITY_PIVOT_RATIO) {
            return Err(Error::PlatformSingular {
                pivot_ratio: self.j_c_lu.pivot_ratio(),
                limit: PLATFORM_SINGULARITY_PIVOT_RATIO,
                condition: self.condition_number(),
            });
        }
        mechanism.check_side(x)
    }

    /// u = T ẋ = [v; ω], the twist of the platform at rate ẋ (ω = J_A ė in closed form, eq. 8).
    #[inline(always)]
    pub fn twist(&self, x_dot: &Vector6<S>) -> Vector6<S> {
        let w = self.trig.angular_velocity(&Vector3::new(x_dot[3], x_dot[4], x_dot[5]));
        Vector6::new(x_dot[0], x_dot[1], x_dot[2], w.x, w.y, w.z)
    }

    /// q̇ = J_C T ẋ (eq. 5), without forming J_E.
    pub fn actuator_rates(&self, x_dot: &Vector6<S>) -> Vector6<S> {
        self.j_c * self.twist(x_dot)
    }

    /// J_E = J_C · T (eq. 5): q̇ = J_E ẋ. The position columns are J_C's, the orientation
    /// columns J_C[:, 3..6] J_A.
    pub fn j_e(&self) -> Matrix6<S> {
        let mut j_e = self.j_c;
        j_e.fixed_view_mut::<6, 3>(0, 3).copy_from(&(self.j_c.fixed_view::<6, 3>(0, 3) * self.j_a));
        j_e
    }

    /// Checks every q_i against its leg's stroke.
    pub fn check_stroke<M: AsRef<Mechanism> + ?Sized>(&self, mechanism: &M) -> Result<()> {
        with_legs!(&mechanism.as_ref().legs, legs => check_stroke_of(legs, &self.l))
    }

    /// T = diag(𝟙, J_A) (eq. 23).
    pub fn t(&self) -> Matrix6<S> {
        orientation::twist_map(&self.j_a)
    }

    /// [v; ω] = J_C⁻¹ l̇ (inverse of eq. 6).
    pub fn twist_from_actuator_rates(&self, l_dot: &Vector6<S>) -> Vector6<S> {
        self.scale_angular(self.j_c_lu.solve(l_dot))
    }

    /// y = J_C⁻ᵀ f: actuator forces that balance a wrench-like generalized force f = [F; M] in {B}.
    pub fn actuator_forces_from_wrench(&self, f_b: &Vector6<S>) -> Vector6<S> {
        self.j_c_lu.solve_transpose(&self.scale_angular(*f_b))
    }

    /// ẋ = J_E⁻¹ l̇ = T⁻¹ J_C⁻¹ l̇ (inverse of eq. 5).
    pub fn platform_velocity(&self, l_dot: &Vector6<S>) -> Vector6<S> {
        let u = self.twist_from_actuator_rates(l_dot);
        let e_dot = self.trig.euler_rates(&Vector3::new(u[3], u[4], u[5]));
        Vector6::new(u[0], u[1], u[2], e_dot.x, e_dot.y, e_dot.z)
    }

    /// τ = J_E⁻ᵀ f_E = J_C⁻ᵀ T⁻ᵀ f_E: the map of eq. 27 from generalized forces (Euler system)
    /// to actuator forces.
    pub fn actuator_forces(&self, f_e: &Vector6<S>) -> Vector6<S> {
        let m = self.trig.moment_from_euler_torque(&Vector3::new(f_e[3], f_e[4], f_e[5]));
        self.actuator_forces_from_wrench(&Vector6::new(f_e[0], f_e[1], f_e[2], m.x, m.y, m.z))
    }

    /// Multiplies the angular components by 1/ℓ (the column scale D of `j_c_lu`).
    fn scale_angular(&self, mut v: Vector6<S>) -> Vector6<S> {
        for k in 3..6 {
            v[k] *= self.scale;
        }
        v
    }

    /// Refuses a pose whose conditioning index κ (the 2-norm condition number of J_C with its
    /// angular columns divided by ℓ, as the std crate's `pardyn::analysis::conditioning` gives it) exceeds
    /// `max` (`f64::INFINITY`: no bound). The test is exact and cheap where the pose is well
    /// conditioned: κ ≤ κ_F = ‖A‖_F ‖A⁻¹‖_F (A⁻¹ from the LU already made, six solves), and only a
    /// pose with κ_F > `max` has its singular values computed.
    pub fn check_condition(&self, max: f64) -> Result<()> {
        if max == f64::INFINITY {
            return Ok(());
        }
        let a_norm2: f64 = (0..6)
            .flat_map(|r| (0..6).map(move |c| (r, c)))
            .map(|(r, c)| {
                let v = self.j_c[(r, c)].value() * if c >= 3 { self.scale.value() } else { 1.0 };
                v * v
            })
            .sum();
        let mut inv_norm2 = 0.0;
        for k in 0..6 {
            let e = Vector6::from_fn(|i, _| if i == k { S::one() } else { S::zero() });
            inv_norm2 += self.j_c_lu.solve(&e).iter().map(|v| v.value() * v.value()).sum::<f64>();
        }
        if (a_norm2 * inv_norm2).sqrt() <= max {
            return Ok(());
        }
        let condition = self.condition_number();
        if condition <= max { Ok(()) } else { Err(Error::IllConditioned { condition, limit: max }) }
    }

    /// The sign of det J_C (+1 or −1; 0 at an exact singularity): two poses of the same leg
    /// lengths with opposite signs are in different assembly modes (a path between them crosses
    /// a platform singularity, where det J_C = 0).
    pub fn orientation_sign(&self) -> f64 {
        let d = Matrix6::from_fn(|r, c| self.j_c[(r, c)].value()).determinant();
        if d > 0.0 {
            1.0
        } else if d < 0.0 {
            -1.0
        } else {
            0.0
        }
    }

    /// Condition number (2-norm) of J_C with its angular columns divided by ℓ, in `f64`.
    pub fn condition_number(&self) -> f64 {
        crate::linalg::condition_number(&Matrix6::from_fn(|r, c| {
            let v = self.j_c[(r, c)].value();
            if c >= 3 { v * self.scale.value() } else { v }
        }))
    }
}

/// Everything that depends on the pose x and its rate ẋ (stage 2). All derivatives are analytic.
#[derive(Debug, Clone, Copy)]
pub struct RateKinematics<S: Real> {
    /// ẋ = [ẋ, ẏ, ż, ψ̇, θ̇, φ̇] (m/s, rad/s).
    pub x_dot: Vector6<S>,
    /// ᴮv_P, m/s.
    pub b_v_p: Vector3<S>,
    /// ᴮω_P = J_A ẋ_(o) (eq. 8), rad/s.
    pub b_w_p: Vector3<S>,
    /// J̇_A.
    pub j_a_dot: Matrix3<S>,
    /// d/dt(ᴮR_P p_i) = ω × ᴮR_P p_i, m/s.
    pub b_p_i_dot: [Vector3<S>; 6],
    /// ȧ_i, the rate of the link (or leg) vector, m/s.
    pub b_a_i_dot: [Vector3<S>; 6],
    /// q̇ = J_E ẋ (eq. 5), m/s (rad/s for 6-RUS).
    pub l_dot: Vector6<S>,
    /// J̇_C.
    pub j_c_dot: Matrix6<S>,
    /// J̇_E = J̇_C T + J_C Ṫ.
    pub j_e_dot: Matrix6<S>,
}

impl<S: Real> RateKinematics<S> {
    /// Zeros: scratch that every call overwrites (see [`PoseKinematics::zeroed`]).
    pub fn zeroed() -> Self {
        let z3 = Vector3::zeros();
        RateKinematics {
            x_dot: Vector6::zeros(),
            b_v_p: z3,
            b_w_p: z3,
            j_a_dot: Matrix3::zeros(),
            b_p_i_dot: [z3; 6],
            b_a_i_dot: [z3; 6],
            l_dot: Vector6::zeros(),
            j_c_dot: Matrix6::zeros(),
            j_e_dot: Matrix6::zeros(),
        }
    }

    /// Velocity kinematics at (x, ẋ). Row i of J_C is c_i = [w_i; r_i × w_i], so its rate is
    /// ċ_i = [ẇ_i; ṙ_i × w_i + r_i × ẇ_i], with ẇ_i from the leg ([`Leg::rates`]).
    pub fn new<M: AsRef<Mechanism> + ?Sized>(
        mechanism: &M,
        pk: &PoseKinematics<S>,
        x_dot: &Vector6<S>,
    ) -> Result<Self> {
        with_legs!(&mechanism.as_ref().legs, legs => Self::of_legs(legs, pk, x_dot))
    }

    /// The monomorphic core of [`RateKinematics::new`].
    pub fn of_legs<L: Leg>(legs: &[L; 6], pk: &PoseKinematics<S>, x_dot: &Vector6<S>) -> Result<Self> {
        check_finite("velocity", x_dot)?;
        let b_v_p = Vector3::new(x_dot[0], x_dot[1], x_dot[2]);
        let e_dot = Vector3::new(x_dot[3], x_dot[4], x_dot[5]);
        let b_w_p = pk.j_a * e_dot;
        let j_a_dot = pk.trig.euler_rate_jacobian_dot(x_dot[3], x_dot[4]);
        let l_dot = pk.j_c * Vector6::new(b_v_p.x, b_v_p.y, b_v_p.z, b_w_p.x, b_w_p.y, b_w_p.z);
        let mut b_p_i_dot = [Vector3::zeros(); 6];
        let mut b_a_i_dot = [Vector3::zeros(); 6];
        let mut j_c_dot = Matrix6::zeros();
        for (i, leg) in legs.iter().enumerate() {
            let r = &pk.b_p_i[i];
            let lp = &pk.legs[i];
            let r_dot = b_w_p.cross(r);
            let (a_dot, w_dot) = leg.rates(lp, &(b_v_p + r_dot), l_dot[i]);
            let m_dot = r_dot.cross(&lp.w) + r.cross(&w_dot);
            j_c_dot.set_row(i, &RowVector6::new(w_dot.x, w_dot.y, w_dot.z, m_dot.x, m_dot.y, m_dot.z));
            b_p_i_dot[i] = r_dot;
            b_a_i_dot[i] = a_dot;
        }
        let j_e_dot = j_c_dot * pk.t() + pk.j_c * orientation::twist_map_dot(&j_a_dot);
        Ok(RateKinematics {
            x_dot: *x_dot,
            b_v_p,
            b_w_p,
            j_a_dot,
            b_p_i_dot,
            b_a_i_dot,
            l_dot,
            j_c_dot,
            j_e_dot,
        })
    }

    /// Ṫ = diag(0, J̇_A).
    pub fn t_dot(&self) -> Matrix6<S> {
        orientation::twist_map_dot(&self.j_a_dot)
    }
}

/// l̈ = J_E ẍ + J̇_E ẋ (time derivative of eq. 5).
pub fn actuator_acceleration<S: Real>(
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
    x_ddot: &Vector6<S>,
) -> Vector6<S> {
    pk.j_e() * x_ddot + rk.j_e_dot * rk.x_dot
}

/// ẍ = J_E⁻¹ (l̈ − J̇_E ẋ): the platform acceleration from the actuator accelerations.
pub fn platform_acceleration<S: Real>(
    pk: &PoseKinematics<S>,
    rk: &RateKinematics<S>,
    l_ddot: &Vector6<S>,
) -> Vector6<S> {
    pk.platform_velocity(&(l_ddot - rk.j_e_dot * rk.x_dot))
}

/// Inverse kinematics: q(x), with every check of [`PoseKinematics::new`].
pub fn inverse_kinematics<S: Real, M: AsRef<Mechanism> + ?Sized>(
    mechanism: &M,
    x: &Vector6<S>,
) -> Result<Vector6<S>> {
    Ok(PoseKinematics::new(mechanism, x)?.l)
}

/// Whether q lies in [min, max], within [`STROKE_RELATIVE_TOLERANCE`] of the span (false for a
/// NaN q).
#[inline(always)]
pub fn in_stroke(q: f64, [min, max]: [f64; 2]) -> bool {
    let tol = STROKE_RELATIVE_TOLERANCE * (max - min);
    // `&`, not `&&`: both comparisons without a branch between them.
    (q >= min - tol) & (q <= max + tol)
}

/// Checks every q_i against its leg's stroke; the error names the first failing leg. The six
/// tests are combined without a branch; the failing leg is looked for only when one fails.
#[inline(always)]
pub fn check_stroke_of<S: Real, L: Leg>(legs: &[L; 6], q: &Vector6<S>) -> Result<()> {
    let mut inside = true;
    for (leg, q) in legs.iter().zip(q.iter()) {
        inside &= in_stroke(q.value(), leg.stroke());
    }
    if inside { Ok(()) } else { Err(outside_stroke(legs, q)) }
}

/// The error of [`check_stroke_of`] for the first leg outside its stroke.
#[cold]
fn outside_stroke<S: Real, L: Leg>(legs: &[L; 6], q: &Vector6<S>) -> Error {
    let (i, leg) = legs
        .iter()
        .enumerate()
        .find(|(i, leg)| !in_stroke(q[*i].value(), leg.stroke()))
        .unwrap_or((0, &legs[0]));
    let [min, max] = leg.stroke();
    Error::OutsideStroke { leg: i + 1, angular: L::KIND == LegKind::Rus, length: q[i].value(), min, max }
}
