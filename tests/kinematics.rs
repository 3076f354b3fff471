//! Kinematics against independent references: elemental rotations, central finite differences,
//! dual-number derivatives of the position-level code, and round trips.

use super::common;

use common::*;
use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};
use num_dual::Dual64;
use pardyn::dynamics::paper::{PaperModel, links_rotation, links_translation, platform};
use pardyn::kinematics::{
    self, ForwardKinematicsOptions, PoseKinematics, RateKinematics, euler_angles, euler_rate_jacobian,
    rotation,
};
use pardyn::{Error, Model, forward_kinematics, inverse_kinematics};
use proptest::prelude::*;

/// Eq. 4 against the product of nalgebra's elemental rotations: both are exact, so only rounding
/// of a few products of sines and cosines remains.
const ROTATION_TOLERANCE: f64 = 1e-15;

/// The closed form of ω = J_A ė against the matrix product: both exact, a few products of
/// sines and cosines each, so rounding only (a few ulps).
const CLOSED_FORM_RELATIVE: f64 = 1e-14;

/// Central differences with step h have truncation error ~ h² f''' / 6 and rounding ~ ε f / h.
/// With h = 1e-6 (m or rad) on functions whose scale is the link length (0.1 m) both are
/// ≲ 1e-9 relative (≤ 1.4e-10 observed); 1e-7 leaves a margin of two orders and still catches any
/// wrong term (a wrong term is O(1) relative).
const FD_STEP: f64 = 1e-6;
const FD_RELATIVE: f64 = 1e-7;

/// Analytic time derivatives against dual numbers: both exact, so they agree to rounding of the
/// ~100 operations involved (≲ 1e-13 relative observed); 1e-11 leaves a margin.
const DUAL_RELATIVE: f64 = 1e-11;

/// Forward kinematics is asked for 1e-12 m in l; with the well-conditioned J_E of the workspace
/// (scaled condition number < 50) that is < 1e-10 in the pose (m and rad).
const FK_POSE_TOLERANCE: f64 = 1e-10;
/// The residual forward kinematics is asked to reach, m.
const FK_RESIDUAL: f64 = 1e-12;

/// Velocity and acceleration maps round trip through one LU solve of a well-conditioned 6×6
/// system: rounding only (< 1e-14 observed).
const MAP_RELATIVE: f64 = 1e-12;

fn pose_kin(model: &Model, x: &Vector6<f64>) -> PoseKinematics<f64> {
    PoseKinematics::new(model, x).unwrap()
}

/// Central difference of a matrix-valued function along the direction `dir` of x.
fn central<const R: usize, const C: usize>(
    f: impl Fn(&Vector6<f64>) -> nalgebra::SMatrix<f64, R, C>,
    x: &Vector6<f64>,
    dir: &Vector6<f64>,
) -> nalgebra::SMatrix<f64, R, C> {
    (f(&(x + dir * FD_STEP)) - f(&(x - dir * FD_STEP))) / (2.0 * FD_STEP)
}

fn dual_pose(x: &Vector6<f64>, xd: &Vector6<f64>) -> Vector6<Dual64> {
    Vector6::from_fn(|k, _| Dual64::new(x[k], xd[k]))
}

#[test]
fn rotation_is_rz_ry_rx() {
    for &(psi, theta, phi) in &[(0.3, -0.2, 0.1), (-1.2, 0.7, 2.5), (3.0, -1.4, -0.4)] {
        let reference = Rotation3::from_axis_angle(&Vector3::z_axis(), psi)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), theta)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), phi);
        let r = rotation(psi, theta, phi);
        assert!((r - reference.matrix()).amax() < ROTATION_TOLERANCE);
        let e = euler_angles(&r);
        assert!((e - Vector3::new(psi, theta, phi)).amax() < 1e-12, "{e} vs {psi} {theta} {phi}");
    }
}

#[test]
fn home_pose_puts_every_actuator_mid_stroke() {
    // rcid-model.md: z0 = 0.035 + sqrt(L² − d²) = 0.11326598 m, so l_i = 0.035 m at home.
    let model = rcid();
    assert!((model.home_pose()[2] - 0.11326598).abs() < 1e-8);
    let l = inverse_kinematics(&model, &model.home_pose()).unwrap();
    for i in 0..6 {
        assert!((l[i] - 0.035).abs() < 1e-15, "leg {}: {}", i + 1, l[i]);
    }
}

/// L of a `[geometry]` model.
#[allow(non_snake_case)]
fn RCID_FAMILY_LINK(model: &Model) -> f64 {
    model.spec().geometry.as_ref().unwrap().link_length.unwrap()
}

fn check_jacobians(model: &Model, x: Vector6<f64>, xd: Vector6<f64>) -> Result<(), TestCaseError> {
    let pk = pose_kin(model, &x);
    let rk = RateKinematics::new(model, &pk, &xd).unwrap();
    // J_A: ω from Ṙ Rᵀ (finite differences of eq. 4 along the Euler rates).
    let r_dot = central(|q| rotation(q[3], q[4], q[5]), &x, &xd);
    let w = r_dot * pk.b_r_p.transpose();
    let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
    prop_assert!(rel_diff(rk.b_w_p.as_slice(), omega.as_slice(), 1e-3) < FD_RELATIVE);
    // J_E: each column is ∂l/∂x_k.
    for k in 0..6 {
        let dir = Vector6::from_fn(|r, _| if r == k { 1.0 } else { 0.0 });
        let col = central(|q| inverse_kinematics(model, q).unwrap(), &x, &dir);
        let d = rel_diff(pk.j_e().column(k).as_slice(), col.as_slice(), 1e-3);
        prop_assert!(d < FD_RELATIVE, "J_E column {k}: {d:e}");
    }
    // J_C: l̇ under a pure twist [v; ω] applied to the platform.
    let twist = Vector6::new(0.1, -0.05, 0.07, 0.8, -0.5, 1.1);
    let moved = |h: f64| {
        let r = Rotation3::new(Vector3::new(twist[3], twist[4], twist[5]) * h).matrix() * pk.b_r_p;
        let e = euler_angles(&r);
        let p = Vector3::new(x[0], x[1], x[2]) + Vector3::new(twist[0], twist[1], twist[2]) * h;
        inverse_kinematics(model, &Vector6::new(p.x, p.y, p.z, e.x, e.y, e.z)).unwrap()
    };
    let l_dot_fd = (moved(FD_STEP) - moved(-FD_STEP)) / (2.0 * FD_STEP);
    prop_assert!(rel_diff((pk.j_c * twist).as_slice(), l_dot_fd.as_slice(), 1e-3) < FD_RELATIVE);
    // J̇_E, J̇_C, J̇_A along ẋ.
    let j_e_dot = central(|q| pose_kin(model, q).j_e(), &x, &xd);
    prop_assert!(rel_diff(rk.j_e_dot.as_slice(), j_e_dot.as_slice(), 1e-3) < FD_RELATIVE);
    let j_c_dot = central(|q| pose_kin(model, q).j_c, &x, &xd);
    prop_assert!(rel_diff(rk.j_c_dot.as_slice(), j_c_dot.as_slice(), 1e-3) < FD_RELATIVE);
    let j_a_dot = central(|q| euler_rate_jacobian(q[3], q[4]), &x, &xd);
    prop_assert!(rel_diff(rk.j_a_dot.as_slice(), j_a_dot.as_slice(), 1e-3) < FD_RELATIVE);
    Ok(())
}

/// Every analytic time derivative of the model equals the dual-number derivative of the
/// position-level function it differentiates.
fn check_exact_rates(model: &Model, x: Vector6<f64>, xd: Vector6<f64>) -> Result<(), TestCaseError> {
    let pk = pose_kin(model, &x);
    let rk = RateKinematics::new(model, &pk, &xd).unwrap();
    let pkd = PoseKinematics::new(model, &dual_pose(&x, &xd)).unwrap();
    let pm = PaperModel::new(model).unwrap();
    let pm = &pm;
    let eps6 = |m: &Matrix6<Dual64>| m.map(|e| e.eps);
    let close = |a: &[f64], b: &[f64]| rel_diff(a, b, 1e-6) < DUAL_RELATIVE;
    prop_assert!(close(rk.j_e_dot.as_slice(), eps6(&pkd.j_e()).as_slice()), "J_E rate");
    prop_assert!(close(rk.j_c_dot.as_slice(), eps6(&pkd.j_c).as_slice()), "J_C rate");
    prop_assert!(close(rk.j_a_dot.as_slice(), pkd.j_a.map(|e| e.eps).as_slice()), "J_A rate");
    prop_assert!(close(rk.l_dot.as_slice(), pkd.l.map(|e| e.eps).as_slice()), "l rate");
    let i_pb = platform::inertia_in_base(pm, &pk);
    let i_pb_dot = platform::inertia_in_base_dot(pm, &pk, &rk);
    let i_pb_d = platform::inertia_in_base(pm, &pkd);
    prop_assert!(close(i_pb_dot.as_slice(), i_pb_d.map(|e| e.eps).as_slice()), "platform inertia rate");
    prop_assert!(close(i_pb.as_slice(), i_pb_d.map(|e| e.re).as_slice()));
    for i in 0..6 {
        let j_b_dot = links_translation::com_jacobian_dot(pm, &rk, i);
        let j_b_d = links_translation::com_jacobian(pm, &pkd, i);
        prop_assert!(close(j_b_dot.as_slice(), j_b_d.map(|e| e.eps).as_slice()), "J_B{} rate", i + 1);
        let j_d_dot = links_rotation::angular_velocity_jacobian_dot(pm, &pk, &rk, i);
        let j_d_d = links_rotation::angular_velocity_jacobian(pm, &pkd, i);
        prop_assert!(close(j_d_dot.as_slice(), j_d_d.map(|e| e.eps).as_slice()), "J_D{} rate", i + 1);
        let i_l_dot = links_rotation::inertia_in_base_dot(pm, &pk, &rk, i);
        let i_l_d = links_rotation::inertia_in_base(pm, &pkd, i);
        prop_assert!(close(i_l_dot.as_slice(), i_l_d.map(|e| e.eps).as_slice()), "I_L{} rate", i + 1);
        // a_i moves with ȧ_i, which J_D ω-maps consistently: ω_L × a_i = ȧ_i and ω_L ⊥ a_i (eqs. 63–64).
        let a_dot = pkd.legs[i].a.map(|e| e.eps);
        // ȧ_i is of the size |a_i| |ẋ| for a generic motion; for a motion that leaves this leg
        // nearly still (ẋ = (0, 0, 0, 0, 0, −1.0996) at home: rounding gives ȧ_z = −1.4e-17
        // against 0), a floor of 1e-6 would make that rounding a 1.4e-11 relative error. The
        // floor is the size of the state's rates instead.
        let rate_floor = pk.legs[i].a.norm() * xd.amax();
        let d = rel_diff(rk.b_a_i_dot[i].as_slice(), a_dot.as_slice(), rate_floor.max(1e-300));
        prop_assert!(d < DUAL_RELATIVE, "a{} rate: {d:e}", i + 1);
        let twist = pk.t() * xd;
        let w_l = links_rotation::angular_velocity_jacobian(pm, &pk, i) * twist;
        prop_assert!(close(w_l.cross(&pk.legs[i].a).as_slice(), a_dot.as_slice()), "eq. 63, leg {}", i + 1);
        prop_assert!(w_l.dot(&pk.legs[i].a).abs() < 1e-14 * w_l.norm().max(1.0));
        // J_B maps the twist to the velocity of the link's centre of mass (eq. 42 differentiated).
        let k = model.spec().link.as_ref().unwrap().com_offset.unwrap() / RCID_FAMILY_LINK(model);
        let s_i = |p: &PoseKinematics<Dual64>| {
            Vector3::new(p.x[0], p.x[1], p.x[2]) + p.b_p_i[i] - p.legs[i].a * Dual64::from(k)
        };
        let v_l = s_i(&pkd).map(|e| e.eps);
        let j_b = links_translation::com_jacobian(pm, &pk, i);
        prop_assert!(close((j_b * twist).as_slice(), v_l.as_slice()), "J_B{}", i + 1);
    }
    Ok(())
}

/// A state like the one the shrinker found (issue 10): a pure yaw rate at home leaves the legs' ȧ at
/// the rounding level (ȧ_z = ∓1.4e-17 against an exact 0), which a fixed floor of 1e-6 read as a
/// 1.4e-11 relative error.
#[test]
fn analytic_rates_hold_where_a_leg_barely_moves() {
    let xd = Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, -1.099600011);
    check_exact_rates(&rcid(), rcid().home_pose(), xd).unwrap();
}

proptest! {
    #![proptest_config(seeded(32))]

    #[test]
    fn jacobians_match_finite_differences_rcid(x in pose_in_workspace(rcid().home_pose()), xd in velocity()) {
        check_jacobians(&rcid(), x, xd)?;
    }

    #[test]
    fn jacobians_match_finite_differences_other(x in pose_in_workspace(other().home_pose()), xd in velocity()) {
        check_jacobians(&other(), x, xd)?;
    }

    /// The fast path's closed forms of ω = J_A ė and J̇_A ė against the matrix J_A (itself
    /// checked by finite differences above) and a central difference of J_A ė along ė: every
    /// term of either closed form is O(1) of the result, so a dropped or mis-signed one fails.
    #[test]
    fn closed_form_angular_velocity_and_its_bias_match_the_matrices(x in pose_in_workspace(rcid().home_pose()), xd in velocity()) {
        let pk = pose_kin(&rcid(), &x);
        let e_dot = Vector3::new(xd[3], xd[4], xd[5]);
        let omega = euler_rate_jacobian(x[3], x[4]) * e_dot;
        prop_assert!(rel_diff(pk.trig.angular_velocity(&e_dot).as_slice(), omega.as_slice(), 1e-3) < CLOSED_FORM_RELATIVE);
        let bias = central(|q| euler_rate_jacobian(q[3], q[4]) * e_dot, &x, &xd);
        prop_assert!(rel_diff(pk.trig.angular_velocity_bias(&e_dot).as_slice(), bias.as_slice(), 1e-3) < FD_RELATIVE);
    }

    #[test]
    fn analytic_rates_equal_dual_number_derivatives(x in pose_in_workspace(rcid().home_pose()), xd in velocity()) {
        check_exact_rates(&rcid(), x, xd)?;
        let shift = other().home_pose() - rcid().home_pose();
        check_exact_rates(&other(), x + shift, xd)?;
        // The platform's centre of mass off P brings in the blocks m [ρ̇]× of d/dt I_P|B.
        check_exact_rates(&other_with_offset_com(), x + shift, xd)?;
    }

    #[test]
    fn forward_kinematics_inverts_inverse_kinematics(x in pose_in_workspace(rcid().home_pose())) {
        for (name, model) in models() {
            let x = x + (model.home_pose() - rcid().home_pose());
            let l = inverse_kinematics(&model, &x).unwrap();
            let found = forward_kinematics(&model, &l).unwrap();
            prop_assert!((found - x).amax() < FK_POSE_TOLERANCE, "{name}: {found} vs {x}");
            let residual = (inverse_kinematics(&model, &found).unwrap() - l).amax();
            prop_assert!(residual <= FK_RESIDUAL, "{name}: residual {residual:e}");
        }
    }

    #[test]
    fn velocity_and_acceleration_maps_round_trip((x, xd, xdd) in state(rcid().home_pose())) {
        for (_, model) in models() {
            let x = x + (model.home_pose() - rcid().home_pose());
            let pk = pose_kin(&model, &x);
            let rk = RateKinematics::new(&model, &pk, &xd).unwrap();
            let back = pk.platform_velocity(&rk.l_dot);
            prop_assert!(rel_diff(back.as_slice(), xd.as_slice(), 1e-3) < MAP_RELATIVE);
            let l_ddot = kinematics::actuator_acceleration(&pk, &rk, &xdd);
            let back = kinematics::platform_acceleration(&pk, &rk, &l_ddot);
            prop_assert!(rel_diff(back.as_slice(), xdd.as_slice(), 1e-3) < MAP_RELATIVE);
            // l̈ against a central difference of l̇ along the motion x + ẋ t + ½ ẍ t².
            let l_dot_at = |h: f64| {
                let q = x + xd * h + xdd * (0.5 * h * h);
                let p = pose_kin(&model, &q);
                RateKinematics::new(&model, &p, &(xd + xdd * h)).unwrap().l_dot
            };
            let fd = (l_dot_at(FD_STEP) - l_dot_at(-FD_STEP)) / (2.0 * FD_STEP);
            prop_assert!(rel_diff(l_ddot.as_slice(), fd.as_slice(), 1e-3) < FD_RELATIVE);
        }
    }
}

#[test]
fn unreachable_pose_names_the_leg_and_the_excess() {
    let model = rcid();
    let x = Vector6::new(0.06, 0.0, 0.11, 0.0, 0.0, 0.0);
    match inverse_kinematics(&model, &x) {
        Err(Error::Unreachable { leg, distance, link_length, excess }) => {
            assert!((1..=6).contains(&leg));
            // Reference for that leg, written out from the joint geometry of rcid-model.md.
            let b = model.base_point(leg - 1);
            let s = Vector3::new(0.06, 0.0, 0.11) + model.platform_point(leg - 1);
            let d = (s - b).xy().norm();
            assert!((distance - d).abs() < 1e-15 && (excess - (d - link_length)).abs() < 1e-15);
            assert!(excess > 0.0);
        }
        other => panic!("expected an unreachable leg, got {other:?}"),
    }
}

#[test]
fn pose_outside_the_stroke_is_an_error() {
    let model = rcid();
    // Raised by 4 cm: every leg needs l = 0.075 m > 0.070 m.
    let x = model.home_pose() + Vector6::new(0.0, 0.0, 0.04, 0.0, 0.0, 0.0);
    match inverse_kinematics(&model, &x) {
        Err(Error::OutsideStroke { leg: 1, length, max, .. }) => {
            assert!((length - 0.075).abs() < 1e-12 && max == 0.070);
        }
        other => panic!("expected leg 1 outside the stroke, got {other:?}"),
    }
    // The same pose is fine when the stroke is not checked (a study beyond the device's range).
    assert!(PoseKinematics::new_ignoring_stroke(&model, &x).is_ok());
}

#[test]
fn nearly_horizontal_link_is_a_leg_singularity() {
    let model = rcid();
    // Move the platform along x_B until leg 1's horizontal span is L (1 − 1e-8): a_1z/L ≈ 1.4e-4.
    let home = model.home_pose();
    let span =
        |dx: f64| ((Vector3::new(dx, 0.0, 0.0) + model.platform_point(0)) - model.base_point(0)).xy().norm();
    let (mut lo, mut hi) = (-0.1, 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if span(mid) > RCID_FAMILY_LINK(&model) * (1.0 - 1e-8) { lo = mid } else { hi = mid }
    }
    let x = Vector6::new(hi, 0.0, home[2], 0.0, 0.0, 0.0);
    match PoseKinematics::new_ignoring_stroke(&model, &x) {
        Err(Error::LegSingular { leg: 1, elevation, limit }) => assert!(elevation < limit),
        other => panic!("expected leg 1 singular, got {other:?}"),
    }
}

#[test]
fn euler_singularity_and_non_finite_poses_are_errors() {
    let model = rcid();
    let mut x = model.home_pose();
    x[4] = std::f64::consts::FRAC_PI_2;
    assert!(matches!(inverse_kinematics(&model, &x), Err(Error::EulerSingular { .. })));
    let mut x = model.home_pose();
    x[0] = f64::NAN;
    assert!(matches!(inverse_kinematics(&model, &x), Err(Error::NonFinite { field: "pose", .. })));
}

#[test]
fn forward_kinematics_reports_its_residual_when_it_cannot_converge() {
    let model = rcid();
    let x = model.home_pose() + Vector6::new(0.008, -0.004, 0.005, 0.2, -0.15, 0.1);
    let l = inverse_kinematics(&model, &x).unwrap();
    let options = ForwardKinematicsOptions { max_iterations: 1, ..Default::default() };
    match kinematics::forward_kinematics_from(&model, &l, &model.home_pose(), &options) {
        Err(Error::NotConverged { iterations: 1, residual, tolerance }) => {
            assert!(residual > tolerance && residual.is_finite());
        }
        other => panic!("expected non-convergence, got {other:?}"),
    }
    // Outside the stroke, the input itself is refused.
    let mut l_bad = l;
    l_bad[3] = 0.09;
    assert!(matches!(forward_kinematics(&model, &l_bad), Err(Error::OutsideStroke { leg: 4, .. })));
}

/// The forward kinematics that leaves the solution's kinematics (the control loop's call) leaves
/// exactly those of the pose it returns, whichever of its two buffers the last accepted Newton
/// step was formed in: guesses from the solution itself (no step) to a few centimetres away
/// (three to five steps) on every preset, each compared with the kinematics formed afresh.
#[test]
fn forward_kinematics_leaves_the_kinematics_of_its_solution() {
    let options = ForwardKinematicsOptions::default();
    let offset = Vector6::new(0.3, -0.2, 0.25, 0.2, -0.15, 0.1);
    for name in ["rcid", "hexaglide", "gough-stewart", "servo-hexapod"] {
        let model = Model::preset(name).unwrap();
        let ell = model.mechanism().characteristic_length;
        let home = model.home_pose();
        let x = home + Vector6::new(0.02 * ell, -0.01 * ell, 0.01 * ell, 0.05, -0.04, 0.03);
        let l = inverse_kinematics(&model, &x).unwrap();
        for scale in [0.0, 1e-7, 1e-5, 1e-3, 3e-2, 1e-1] {
            let guess = x + Vector6::new(ell, ell, ell, 1.0, 1.0, 1.0).component_mul(&offset) * scale;
            let mut pk = PoseKinematics::zeroed();
            let found = kinematics::forward_kinematics_into(&model, &l, &guess, &options, &mut pk).unwrap();
            let fresh = PoseKinematics::new(&model, &found).unwrap();
            assert_eq!(pk.x, found, "{name}, guess {scale}");
            assert_eq!(pk.l, fresh.l, "{name}, guess {scale}");
            assert_eq!(pk.j_c, fresh.j_c, "{name}, guess {scale}");
            assert!((pk.l - l).amax() <= options.tolerance, "{name}, guess {scale}");
            assert_eq!(found, kinematics::forward_kinematics_from(&model, &l, &guess, &options).unwrap());
        }
    }
}

#[test]
fn euler_angles_of_a_gimbal_lock_rotation_reproduce_it() {
    let r: Matrix3<f64> = rotation(0.4, std::f64::consts::FRAC_PI_2, 0.0);
    let e = euler_angles(&r);
    assert!((rotation(e.x, e.y, e.z) - r).amax() < 1e-12);
    // The same rotation with the entries that vanish at θ = 90° exactly zero (as a computed
    // rotation may have them, where cos θ's factor 6e-17 no longer carries ψ and φ).
    let mut exact = r;
    for (i, j) in [(0, 0), (1, 0), (2, 1), (2, 2)] {
        exact[(i, j)] = 0.0;
    }
    exact[(2, 0)] = -1.0;
    let e = euler_angles(&exact);
    assert!((rotation(e.x, e.y, e.z) - exact).amax() < 1e-12, "{e}");
}

#[test]
fn a_platform_singularity_is_reported_not_solved_through() {
    // Tilting the RCID about y_B at the home position, det J_C changes sign near θ = −61.8° with
    // every l_i inside the stroke: a platform (parallel) singularity. Bisect on the sign of
    // det J_C until pardyn refuses the pose.
    let model = rcid();
    let pose = |theta: f64| {
        let mut x = model.home_pose();
        x[4] = theta;
        x
    };
    let det = |theta: f64| PoseKinematics::new(&model, &pose(theta)).map(|pk| pk.j_c.determinant());
    let (mut lo, mut hi) = (-1.2, -0.9);
    assert!(det(lo).unwrap() < 0.0 && det(hi).unwrap() > 0.0);
    let mut refused = None;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        match det(mid) {
            Ok(d) if d < 0.0 => lo = mid,
            Ok(_) => hi = mid,
            Err(e) => {
                refused = Some((mid, e));
                break;
            }
        }
    }
    match refused {
        Some((theta, Error::PlatformSingular { pivot_ratio, limit, condition })) => {
            assert!((theta - (-1.079)).abs() < 2e-3, "singular at {theta}");
            assert!(pivot_ratio < limit && condition > 1e6, "{pivot_ratio:e} {condition:e}");
        }
        other => panic!("expected a platform singularity, got {other:?}"),
    }
}

proptest! {
    #![proptest_config(seeded(256))]

    #[test]
    fn the_workspace_is_far_from_every_singularity(x in pose_in_workspace(rcid().home_pose())) {
        // rcid-model.md: over the workspace l stays within about [0.011, 0.063] m.
        let pk = pose_kin(&rcid(), &x);
        prop_assert!(pk.condition_number() < 2.5, "cond {}", pk.condition_number());
        prop_assert!(pk.l.min() > 0.011 && pk.l.max() < 0.063, "{}", pk.l);
    }
}

/// The conditioning index is the 2-norm condition number of the map from the platform's twist
/// (v, ω) to the actuator rates, its angular columns divided by the characteristic length ℓ
/// (m per rad): here that map comes from central differences of inverse kinematics along each
/// base axis and about each (the rotation from nalgebra's axis-angle, back to Euler angles), on
/// every preset at home and off it. The singular values do not depend on the frame ω is taken in.
#[test]
fn the_conditioning_index_is_the_condition_number_of_the_scaled_rate_map() {
    for (name, _) in pardyn::model::PRESETS {
        let model = Model::preset(name).unwrap();
        let ell = model.mechanism().characteristic_length;
        let home = model.home_pose();
        for off in [Vector6::zeros(), Vector6::new(0.02 * ell, -0.03 * ell, 0.01 * ell, 0.03, -0.02, 0.04)] {
            let x = home + off;
            let b_r_p = rotation(x[3], x[4], x[5]);
            let moved = |k: usize, h: f64| {
                let mut y = x;
                if k < 3 {
                    y[k] += h;
                } else {
                    let turn = Rotation3::new(Vector3::ith(k - 3, h)).into_inner() * b_r_p;
                    y.fixed_rows_mut::<3>(3).copy_from(&euler_angles(&turn));
                }
                inverse_kinematics(&model, &y).unwrap()
            };
            let rate_map = Matrix6::from_fn(|r, k| {
                let d = (moved(k, FD_STEP)[r] - moved(k, -FD_STEP)[r]) / (2.0 * FD_STEP);
                if k < 3 { d } else { d / ell }
            });
            let s = rate_map.singular_values();
            let expected = s.max() / s.min();
            let cond = pose_kin(&model, &x).condition_number();
            assert!(
                (cond - expected).abs() <= FD_RELATIVE * expected,
                "{name} at {x}: conditioning index {cond} against {expected} from differences"
            );
        }
    }
}

#[test]
fn forward_kinematics_returns_a_guess_that_already_solves_without_a_step() {
    // With no Newton step allowed, a guess within tolerance is the answer and any other is not.
    let model = Model::rcid();
    let x = Vector6::new(0.004, -0.003, 0.112, 0.05, -0.04, 0.03);
    let l = pardyn::inverse_kinematics(&model, &x).unwrap();
    let none = ForwardKinematicsOptions { max_iterations: 0, ..Default::default() };
    assert_eq!(kinematics::forward_kinematics_from(&model, &l, &x, &none).unwrap(), x);
    let off = x + Vector6::new(1e-6, 0.0, 0.0, 0.0, 0.0, 0.0);
    assert!(matches!(
        kinematics::forward_kinematics_from(&model, &l, &off, &none),
        Err(Error::NotConverged { iterations: 0, .. })
    ));
}

/// With a tolerance below rounding, Newton's residual stalls at the rounding level, where no
/// backtracked step lowers it: the error then counts the iterations done, the one that failed
/// included, whatever the budget beyond it; within a smaller budget it counts the budget. Some
/// cases land on a residual of exactly 0 and converge instead; at least one stalls.
#[test]
fn forward_kinematics_counts_its_iterations_when_it_stalls() {
    const BUDGET: usize = 30;
    let mut stalls = 0;
    for name in ["gough-stewart", "rcid", "servo-hexapod", "hexaglide"] {
        let model = Model::preset(name).unwrap();
        let s = model.mechanism().characteristic_length;
        for k in 0..4 {
            let f = k as f64 * 0.37 + 0.11;
            let x = model.home_pose()
                + Vector6::new(0.05 * s * f, -0.03 * s, 0.04 * s * f, 0.1 * f, -0.05, 0.08 * f);
            let l = inverse_kinematics(&model, &x).unwrap();
            let run = |m: usize| {
                let options = ForwardKinematicsOptions { max_iterations: m, tolerance: 1e-300 };
                match kinematics::forward_kinematics_from(&model, &l, &model.home_pose(), &options) {
                    Ok(_) => None,
                    Err(Error::NotConverged { iterations, residual, .. }) => Some((iterations, residual)),
                    Err(e) => panic!("{name} {k}: {e}"),
                }
            };
            let Some((stalled, residual)) = run(BUDGET) else { continue };
            assert!(
                stalled < BUDGET && residual > 0.0,
                "{name} {k}: {stalled} iterations, residual {residual:e}"
            );
            stalls += 1;
            for m in 1..BUDGET {
                let (iterations, r) = run(m).unwrap_or_else(|| panic!("{name} {k}: converged within {m}"));
                assert_eq!(iterations, m.min(stalled), "{name} {k}: budget {m}");
                if m >= stalled {
                    assert_eq!(r, residual, "{name} {k}: budget {m}");
                }
            }
        }
    }
    assert!(stalls >= 4, "only {stalls} cases stalled");
}
