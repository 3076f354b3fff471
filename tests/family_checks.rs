//! Every leg type against independent references, on the presets and on deliberately
//! non-symmetric models: Jacobians and their rates against finite differences and dual numbers,
//! FK∘IK, power balance against the Lagrange energies, and the errors of each type.

use super::common;

use common::*;
use nalgebra::{Matrix6, Vector3, Vector6};
use num_dual::Dual64;
use pardyn::effort::sample_states;
use pardyn::kinematics::{PoseKinematics, RateKinematics, actuator_acceleration};
use pardyn::{Error, Model, forward_kinematics, inverse_dynamics_fast, lagrange};

/// Central differences with h = 1e-7 of the characteristic length: truncation ~ h² and rounding
/// ~ ε/h are both ≲ 1e-8 relative; 1e-6 still catches any wrong term (O(1) relative).
const FD_RELATIVE: f64 = 1e-6;
/// Analytic rates against dual numbers: both exact, rounding of ~100 operations only.
const DUAL_RELATIVE: f64 = 1e-11;
/// Forward kinematics to 1e-12 of the characteristic length in q, on Jacobians with condition
/// numbers up to 10× their home value (≤ 260): the pose comes back to ≲ 3e-10 of the length.
const FK_RELATIVE: f64 = 1e-9;
/// Power balance τ·q̇ + w·u = dE/dt: exact, rounding only (≲ 1e-13 observed on the RCID).
const POWER_RELATIVE: f64 = 1e-9;

/// The presets and the skewed models, with 16 states each over their task workspace.
/// A state (x, ẋ, ẍ).
type State = (Vector6<f64>, Vector6<f64>, Vector6<f64>);

fn cases() -> Vec<(String, Model, Vec<State>)> {
    let mut out = vec![];
    for (name, model) in family() {
        let states = sample_states(&model, 16);
        out.push((name.to_string(), model, states));
    }
    for name in ["hexaglide", "gough-stewart", "servo-hexapod"] {
        let model = Model::preset(name).unwrap();
        let states = sample_states(&model, 16);
        out.push((name.to_string(), model, states));
    }
    out
}

#[test]
fn jacobians_and_rates_agree_with_finite_differences_and_dual_numbers() {
    for (name, model, states) in cases() {
        let h = 1e-7 * model.mechanism().characteristic_length.max(1e-3);
        for (x, xd, xdd) in states {
            let pk = PoseKinematics::new(&model, &x).unwrap();
            let rk = RateKinematics::new(&model, &pk, &xd).unwrap();
            // Direction of the finite difference: the velocity, scaled to the step.
            let dir = xd / xd.amax();
            let q = |x: &Vector6<f64>| PoseKinematics::new(&model, x).unwrap().l;
            let fd = (q(&(x + dir * h)) - q(&(x - dir * h))) / (2.0 * h);
            let d = rel_diff((pk.j_e() * dir).as_slice(), fd.as_slice(), 0.0);
            assert!(d < FD_RELATIVE, "{name}: J_E vs FD {d:e}");
            // J_C maps the twist (J_E = J_C T).
            let d = rel_diff((pk.j_c * (pk.t() * xd)).as_slice(), rk.l_dot.as_slice(), 0.0);
            assert!(d < DUAL_RELATIVE, "{name}: J_C T vs J_E {d:e}");
            // Rates against dual numbers on the position-level code.
            let xdual = Vector6::from_fn(|k, _| Dual64::new(x[k], xd[k]));
            let pkd = PoseKinematics::new(&model, &xdual).unwrap();
            let eps = |m: &Matrix6<Dual64>| m.map(|e| e.eps);
            let d = rel_diff(rk.j_c_dot.as_slice(), eps(&pkd.j_c).as_slice(), 0.0);
            assert!(d < DUAL_RELATIVE, "{name}: J_C rate {d:e}");
            let d = rel_diff(rk.j_e_dot.as_slice(), eps(&pkd.j_e()).as_slice(), 0.0);
            assert!(d < DUAL_RELATIVE, "{name}: J_E rate {d:e}");
            let d = rel_diff(rk.l_dot.as_slice(), pkd.l.map(|e| e.eps).as_slice(), 0.0);
            assert!(d < DUAL_RELATIVE, "{name}: q rate {d:e}");
            for i in 0..6 {
                let a_dot = pkd.legs[i].a.map(|e| e.eps);
                let d = rel_diff(rk.b_a_i_dot[i].as_slice(), a_dot.as_slice(), 1e-9);
                assert!(d < DUAL_RELATIVE, "{name}: a{} rate {d:e}", i + 1);
            }
            // q̈ against a central difference of q̇ along x + ẋ t + ½ ẍ t².
            let q_ddot = actuator_acceleration(&pk, &rk, &xdd);
            let tau = 1e-6;
            let q_dot_at = |t: f64| {
                let xt = x + xd * t + xdd * (0.5 * t * t);
                let p = PoseKinematics::new(&model, &xt).unwrap();
                RateKinematics::new(&model, &p, &(xd + xdd * t)).unwrap().l_dot
            };
            let fd = (q_dot_at(tau) - q_dot_at(-tau)) / (2.0 * tau);
            let d = rel_diff(q_ddot.as_slice(), fd.as_slice(), 0.0);
            assert!(d < FD_RELATIVE, "{name}: q acceleration vs FD {d:e}");
        }
    }
}

#[test]
fn forward_kinematics_inverts_inverse_kinematics() {
    for (name, model, states) in cases() {
        let ell = model.mechanism().characteristic_length;
        for (x, _, _) in states {
            let q = PoseKinematics::new(&model, &x).unwrap().l;
            let back = forward_kinematics(&model, &q).unwrap_or_else(|e| panic!("{name}: {e}"));
            let mut diff = back - x;
            for k in 0..3 {
                diff[k] /= ell;
            }
            assert!(diff.amax() < FK_RELATIVE, "{name}: FK(IK(x)) - x = {diff}");
        }
    }
}

#[test]
fn actuator_power_is_the_rate_of_the_lagrange_energy() {
    // τ·q̇ + w·[v; ω] = dE/dt, E from body positions only (pardyn::lagrange), differentiated in
    // time by a dual number.
    for (name, model, states) in cases() {
        let ell = model.mechanism().characteristic_length;
        let w = Vector6::new(20.0, -10.0, 30.0, 2.0 * ell, -ell, 1.5 * ell) * model.moving_mass();
        for (x, xd, xdd) in states {
            let tau = inverse_dynamics_fast(&model, &x, &xd, &xdd, Some(&w)).unwrap();
            let pk = PoseKinematics::new(&model, &x).unwrap();
            let actuator = tau.dot(&(pk.j_e() * xd));
            let wrench = w.dot(&(pk.t() * xd));
            let q = Vector6::from_fn(|k, _| Dual64::new(x[k], xd[k]));
            let qd = Vector6::from_fn(|k, _| Dual64::new(xd[k], xdd[k]));
            let e = lagrange::energies(&model, &q, &qd).unwrap();
            let de_dt = (e.kinetic + e.potential).eps;
            let scale = actuator.abs().max(wrench.abs()).max(de_dt.abs());
            let d = (actuator + wrench - de_dt).abs() / scale;
            assert!(d < POWER_RELATIVE, "{name}: power balance off by {d:e}");
        }
    }
}

/// The platform joint of leg 1 moved to `s` (in {B}) by translating the home pose.
fn pose_with_joint_1_at(model: &Model, s: Vector3<f64>) -> Vector6<f64> {
    let mut x = model.home_pose();
    let p1 = PoseKinematics::new(model, &x).unwrap().b_p_i[0];
    let pos = s - p1;
    x[0] = pos.x;
    x[1] = pos.y;
    x[2] = pos.z;
    x
}

#[test]
fn a_servo_leg_that_cannot_reach_says_which_and_by_how_much() {
    let model = Model::preset("servo-hexapod").unwrap();
    let pardyn::legs::Legs::Rus(legs) = &model.mechanism().legs else { panic!("a 6-RUS") };
    let (b, k, h, big_l) = (legs[0].base, legs[0].axis, legs[0].crank_length, legs[0].link.length);
    // Too far: the joint on the motor axis, L + 5 mm from the pivot. For s on the axis every point
    // of the crank circle is at sqrt(|s − b|² + h²) from it.
    let s_far = b + k * (big_l + 0.005);
    let x = pose_with_joint_1_at(&model, s_far);
    match PoseKinematics::new_ignoring_stroke(&model, &x) {
        Err(Error::Unreachable { leg, distance, excess, .. }) => {
            assert_eq!(leg, 1);
            let expected = ((big_l + 0.005).powi(2) + h * h).sqrt();
            assert!((distance - expected).abs() < 1e-12, "{distance} vs {expected}");
            assert!((excess - (expected - big_l)).abs() < 1e-12);
        }
        other => panic!("expected leg 1 unreachable, got {other:?}"),
    }
    // Too near: the joint on the axis, closer than L to every point of the crank circle.
    let s_near = b + k * 0.01;
    let x = pose_with_joint_1_at(&model, s_near);
    match PoseKinematics::new_ignoring_stroke(&model, &x) {
        Err(Error::Unreachable { leg, distance, excess, .. }) => {
            assert_eq!(leg, 1);
            let expected = (0.01f64.powi(2) + h * h).sqrt();
            assert!((distance - expected).abs() < 1e-12 && (excess - (big_l - expected)).abs() < 1e-12);
        }
        other => panic!("expected leg 1 unreachable, got {other:?}"),
    }
}

#[test]
fn servo_roots_merging_is_a_leg_singularity() {
    // The joint in the crank plane at distance L + h from the pivot: the two roots merge with the
    // crank pointing at it.
    let model = Model::preset("servo-hexapod").unwrap();
    let pardyn::legs::Legs::Rus(legs) = &model.mechanism().legs else { panic!("a 6-RUS") };
    let leg = &legs[0];
    let s = leg.base + leg.crank_zero * (leg.crank_length + leg.link.length * (1.0 - 1e-9));
    let x = pose_with_joint_1_at(&model, s);
    match PoseKinematics::new_ignoring_stroke(&model, &x) {
        Err(Error::LegSingular { leg: 1, elevation, limit }) => assert!(elevation < limit, "{elevation}"),
        other => panic!("expected a leg singularity of leg 1, got {other:?}"),
    }
}

#[test]
fn an_inclined_rail_out_of_reach_names_the_leg_and_the_distance() {
    let model = Model::preset("hexaglide").unwrap();
    let pardyn::legs::Legs::Pus(legs) = &model.mechanism().legs else { panic!("a 6-PUS") };
    let leg = &legs[0];
    // 0.1 m beyond the link's reach, normal to the rail in the horizontal plane... and up.
    let normal = leg.rail.cross(&Vector3::z()).normalize();
    let s =
        leg.base + leg.rail * 0.2 + (normal * 0.6 + Vector3::z() * 0.8).normalize() * (leg.link.length + 0.1);
    let x = pose_with_joint_1_at(&model, s);
    match PoseKinematics::new_ignoring_stroke(&model, &x) {
        Err(Error::Unreachable { leg: 1, distance, excess, link_length }) => {
            assert!((distance - (link_length + 0.1)).abs() < 1e-12, "{distance}");
            assert!((excess - 0.1).abs() < 1e-12);
        }
        other => panic!("expected leg 1 unreachable, got {other:?}"),
    }
}

#[test]
fn a_gough_stewart_leg_is_limited_by_its_stroke_only() {
    let model = Model::preset("gough-stewart").unwrap();
    // Far above: every leg longer than its stroke; the first failing leg is named, with q.
    let mut x = model.home_pose();
    x[2] += 1.0;
    match PoseKinematics::new(&model, &x) {
        Err(Error::OutsideStroke { leg: 1, length, max, .. }) => {
            let q1 = (model.platform_point(0) + Vector3::new(x[0], x[1], x[2]) - model.base_point(0)).norm();
            assert!((length - q1).abs() < 1e-12 && length > max);
        }
        other => panic!("{other:?}"),
    }
    // Without the stroke check the same pose is fine: a 6-UPS leg has no reach limit.
    assert!(PoseKinematics::new_ignoring_stroke(&model, &x).is_ok());
}

/// The sampled states fill the task workspace and stay in it, as their documentation says: the
/// platform centre within the ball of radius r about home, the rotation from home's orientation
/// at most α about any axis, the rates within 20 r/s and 3 rad/s and the accelerations within
/// 400 r/s² and 40 rad/s² per coordinate; and some centre beyond the inscribed cube's corner
/// direction, some rotation past half of α (the ball and the cone are used, not a corner of them).
#[test]
fn the_sampled_states_lie_in_the_task_workspace() {
    for name in ["rcid", "hexaglide", "gough-stewart", "servo-hexapod"] {
        let model = Model::preset(name).unwrap();
        let [r, alpha] = pardyn::task_space::task_workspace(&model);
        let home = model.home_pose();
        let r_home = pardyn::kinematics::rotation(home[3], home[4], home[5]);
        let (mut far, mut turned) = (0.0f64, 0.0f64);
        for (x, xd, xdd) in sample_states(&model, 400) {
            let d = (x.xyz() - home.xyz()).norm();
            let rel = pardyn::kinematics::rotation(x[3], x[4], x[5]) * r_home.transpose();
            let angle = ((rel.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
            assert!(d <= r * (1.0 + 1e-12), "{name}: the centre {d} m from home, radius {r}");
            assert!(angle <= alpha * (1.0 + 1e-9), "{name}: turned {angle} rad, bound {alpha}");
            (far, turned) = (far.max(d), turned.max(angle));
            for k in 0..3 {
                assert!(xd[k].abs() <= 20.0 * r && xdd[k].abs() <= 400.0 * r, "{name}: {xd} {xdd}");
            }
            // The Euler angles' rates and accelerations, drawn per coordinate.
            assert!(xd.fixed_rows::<3>(3).amax() <= 3.0 && xdd.fixed_rows::<3>(3).amax() <= 40.0, "{name}");
        }
        assert!(
            far > r * 0.9 && turned > alpha * 0.5,
            "{name}: the farthest {far} of {r}, turned {turned} of {alpha}"
        );
    }
}

/// The conditioning bound of the row commands is the conditioning index itself, not a bound on
/// it: at sampled states of each type, a pose is refused just below its κ (the σ_max/σ_min of
/// J_C D built by the test from the model file) and accepted just above it, whichever of the
/// check's two ways (its Frobenius shortcut or the singular values) decides.
#[test]
fn the_conditioning_bound_is_the_conditioning_index() {
    /// The index by two SVDs of the same matrix built two ways: rounding only.
    const KAPPA_RELATIVE: f64 = 1e-9;
    for name in ["hexaglide", "gough-stewart", "servo-hexapod"] {
        let model = Model::preset(name).unwrap();
        let closed = ClosedForm::of(&model);
        for (x, _, _) in sample_states(&model, 64) {
            let kappa = closed.condition(&x);
            let pk = PoseKinematics::new(&model, &x).unwrap();
            assert!(pk.check_condition(kappa * (1.0 + KAPPA_RELATIVE)).is_ok(), "{name}: κ {kappa} at {x}");
            match pk.check_condition(kappa * (1.0 - KAPPA_RELATIVE)) {
                Err(Error::IllConditioned { condition, .. }) => {
                    assert!(
                        (condition - kappa).abs() <= KAPPA_RELATIVE * kappa,
                        "{name}: {condition} vs {kappa}"
                    )
                }
                other => panic!("{name}: κ {kappa} at {x} passed a bound below it: {other:?}"),
            }
        }
    }
}
