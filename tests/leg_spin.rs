//! The legs' spin about their own axes (`[mechanism] leg_spin = "exact"`): every type against
//! independent formulations with the real universal joints and large axial moments — Lagrange's
//! equations built from the joint's frame at the position level (pardyn::lagrange), the joint
//! angles' rates by finite differences, and the conservation of energy along a free run — and
//! the model file's checks of the new keys.

use super::common;

use common::*;
use nalgebra::Vector6;
use pardyn::model::{LegSpin, ModelSpec};
use pardyn::{Error, Model, forward_dynamics_fast, inverse_dynamics_fast, lagrange};
use proptest::prelude::*;

/// The momentum model against Lagrange: both exact, so rounding only (the bar is 1e-9).
const LAGRANGE_RELATIVE: f64 = 1e-9;
/// The spin must matter on these models, by far more than the bar: with the thick legs below the
/// no-spin model's forces are 9e-7 (hexaglide, whose weight dominates) and more away (measured),
/// so a dropped spin term fails by at least 100 times the bar.
const SPIN_EFFECT_MIN: f64 = 100.0 * LAGRANGE_RELATIVE;
/// Forward∘inverse dynamics: a Cholesky and an LU solve of well-conditioned 6×6 systems.
const ROUND_TRIP_RELATIVE: f64 = 1e-10;

/// The same model with `leg_spin = "none"`.
fn without_spin(model: &Model) -> Model {
    let mut spec = model.spec().clone();
    spec.mechanism.as_mut().unwrap().leg_spin = Some(LegSpin::Neglected);
    Model::from_spec(&spec).unwrap()
}

/// A state of `model` from a state drawn on the thick hexaglide.
fn mapped(model: &Model, s: (Vector6<f64>, Vector6<f64>, Vector6<f64>)) -> [Vector6<f64>; 3] {
    common::mapped(&thick("hexaglide"), model, s)
}

proptest! {
    #![proptest_config(seeded(24))]

    #[test]
    fn every_type_spins_as_lagrange_with_the_joint_frame(i in 0usize..4, s in scaled_state(&thick("hexaglide"), 1.0, 1.0)) {
        let (name, model) = &spinning()[i];
        let [x, xd, xdd] = mapped(model, s);
        let tau = inverse_dynamics_fast(model, &x, &xd, &xdd, None).unwrap_or_else(|e| panic!("{name}: {e}"));
        let lag = lagrange::dynamics(model, &x, &xd, &xdd).unwrap();
        let pk = pardyn::kinematics::PoseKinematics::new(model, &x).unwrap();
        let tau_lag = pk.actuator_forces(&lag.force);
        let d = rel_diff(tau.as_slice(), tau_lag.as_slice(), 0.0);
        prop_assert!(d < LAGRANGE_RELATIVE, "{name}: tau vs Lagrange {d:e}: {tau} vs {tau_lag}");
        // The spin matters: the paper's no-spin legs are far from it.
        let none = inverse_dynamics_fast(&without_spin(model), &x, &xd, &xdd, None).unwrap();
        let effect = rel_diff(none.as_slice(), tau.as_slice(), 0.0);
        prop_assert!(effect > SPIN_EFFECT_MIN, "{name}: the spin changes tau by only {effect:e}");
        // The inertia of the forward dynamics is the same energy's: ∂²K/∂ẋ² = J_Eᵀ M_q J_E, checked
        // through forward∘inverse and against Lagrange's inertia applied to ẍ.
        let back = forward_dynamics_fast(model, &x, &xd, &tau, None).unwrap();
        prop_assert!(rel_diff(back.as_slice(), xdd.as_slice(), 1.0) < ROUND_TRIP_RELATIVE, "{name}: FD(ID) {back} vs {xdd}");
        let zero = Vector6::zeros();
        let bias = inverse_dynamics_fast(model, &x, &xd, &zero, None).unwrap();
        let inertial = pk.actuator_forces(&(lag.inertia * xdd));
        let d = rel_diff((tau - bias).as_slice(), inertial.as_slice(), 0.0);
        prop_assert!(d < LAGRANGE_RELATIVE, "{name}: inertial part vs Lagrange's I_E {d:e}");
    }

    #[test]
    fn the_breakdown_of_a_spinning_model_adds_up(i in 0usize..4, s in scaled_state(&thick("hexaglide"), 1.0, 1.0)) {
        let (name, model) = &spinning()[i];
        let [x, xd, xdd] = mapped(model, s);
        let tau = inverse_dynamics_fast(model, &x, &xd, &xdd, None).unwrap();
        let mut ws = pardyn::Workspace::new(model);
        let f = *pardyn::inverse_dynamics(model, &mut ws, &x, &xd, &xdd, None).unwrap();
        let sum = f.platform + f.legs[0] + f.legs[1] + f.legs[2] + f.gravity + f.wrench + f.friction + f.rotors;
        prop_assert!(rel_diff(sum.as_slice(), tau.as_slice(), 1e-9) < ROUND_TRIP_RELATIVE, "{name}: breakdown");
        // Each inertial share is its own bodies' Lagrange force: a share computed with another
        // body's moments (a cylinder's spin with the piston's I_xx) adds up and still fails here.
        for (share, d) in share_differences(model, &x, &xd, &xdd, &f) {
            prop_assert!(d < LAGRANGE_RELATIVE, "{name}: share {share} vs its bodies' Lagrange force {d:e}");
        }
    }
}

/// The universal joint's angles of a leg along `n`: θ1 about the first axis y0 and θ2 about the
/// second, n = cos θ2 (cos θ1 x0 − sin θ1 z0) + sin θ2 y0 in the home frame (x0, y0, z0).
fn joint_angles(
    n: &nalgebra::Vector3<f64>,
    x0: &nalgebra::Vector3<f64>,
    y0: &nalgebra::Vector3<f64>,
) -> (f64, f64) {
    let z0 = x0.cross(y0);
    ((-n.dot(&z0)).atan2(n.dot(x0)), n.dot(y0).asin())
}

/// The spin rate σ = ω·n = θ̇1 sin θ2 of each 6-UPS leg, with θ̇1 by central differences of the
/// joint angles along a motion, against the momentum model's spin rate ([`pardyn::legs::spin`]):
/// the closed form of σ checked against the joint itself.
#[test]
fn the_spin_rate_is_the_joint_angles_rate() {
    // Central differences of smooth angles at h = 1e-5 s: truncation ~1e-10 relative.
    const FINITE_DIFFERENCE_RELATIVE: f64 = 1e-7;
    let model = thick("gough-stewart");
    let home = pardyn::kinematics::PoseKinematics::new(&model, &model.home_pose()).unwrap();
    let x0 = model.home_pose() + Vector6::new(0.05, -0.04, 0.03, 0.08, -0.06, 0.1);
    let xd = Vector6::new(0.3, 0.2, -0.25, 0.4, -0.5, 0.3);
    let pose = |t: f64| pardyn::kinematics::PoseKinematics::new(&model, &(x0 + xd * t)).unwrap();
    let h = 1e-5;
    let (before, now, after) = (pose(-h), pose(0.0), pose(h));
    let mut largest = 0.0f64;
    for i in 0..6 {
        let n = |pk: &pardyn::kinematics::PoseKinematics<f64>| pk.legs[i].a.normalize();
        let (x_home, y0) = (home.legs[i].a.normalize(), model.mechanism().joint_axes[i]);
        let (a1, _) = joint_angles(&n(&before), &x_home, &y0);
        let (a2, _) = joint_angles(&n(&after), &x_home, &y0);
        let (_, theta2) = joint_angles(&n(&now), &x_home, &y0);
        let sigma_fd = (a2 - a1) / (2.0 * h) * theta2.sin();
        let n_dot = (n(&after) - n(&before)) / (2.0 * h);
        let zero = nalgebra::Vector3::zeros();
        let bend = pardyn::legs::spin::Bend::of(&n(&now), 1.0, &y0);
        let sigma = pardyn::legs::spin::load(&n(&now), &n_dot, &zero, 1.0, &y0, bend, None).sigma;
        largest = largest.max(sigma.abs());
        assert!(
            (sigma - sigma_fd).abs() <= FINITE_DIFFERENCE_RELATIVE * sigma_fd.abs().max(1e-3),
            "leg {}: sigma {sigma} vs the joint angles' {sigma_fd}",
            i + 1
        );
    }
    assert!(largest > 1e-3, "the motion bends the joints: largest spin rate {largest} rad/s");
}

/// Free motion in zero gravity under zero actuator force conserves the kinetic energy of the
/// exact model (Lagrange's energies, written from positions): RK4 of the fast forward dynamics
/// keeps it to its truncation error, while the no-spin dynamics, run on the same bodies, loses
/// the energy the spin holds.
#[test]
fn a_free_run_keeps_the_energy_of_the_spinning_legs() {
    // RK4 at 0.1 ms over 50 ms of motion at rates of order 1/s: its truncation is below the
    // rounding of the energy (1e-15 measured on every model); 1e-12 bounds the drift with room.
    const ENERGY_RELATIVE: f64 = 1e-12;
    for (name, model) in spinning() {
        let model = model.with_gravity(nalgebra::Vector3::zeros()).unwrap();
        let ell = model.mechanism().characteristic_length;
        let x = model.home_pose() + Vector6::new(0.02 * ell, -0.01 * ell, 0.01 * ell, 0.02, -0.03, 0.01);
        let xd = Vector6::new(0.2 * ell, 0.3 * ell, -0.2 * ell, 0.6, -0.4, 0.5);
        let energy =
            |m: &Model, x: &Vector6<f64>, xd: &Vector6<f64>| lagrange::energies(m, x, xd).unwrap().kinetic;
        let run = |dynamics: &Model| {
            let (mut x, mut xd) = (x, xd);
            let f = |x: &Vector6<f64>, xd: &Vector6<f64>| {
                forward_dynamics_fast(dynamics, x, xd, &Vector6::zeros(), None).unwrap()
            };
            let h = 1e-4;
            for _ in 0..500 {
                let k1 = (xd, f(&x, &xd));
                let k2 = (xd + k1.1 * (h / 2.0), f(&(x + k1.0 * (h / 2.0)), &(xd + k1.1 * (h / 2.0))));
                let k3 = (xd + k2.1 * (h / 2.0), f(&(x + k2.0 * (h / 2.0)), &(xd + k2.1 * (h / 2.0))));
                let k4 = (xd + k3.1 * h, f(&(x + k3.0 * h), &(xd + k3.1 * h)));
                x += (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * (h / 6.0);
                xd += (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * (h / 6.0);
            }
            (x, xd)
        };
        let e0 = energy(&model, &x, &xd);
        let (x1, xd1) = run(&model);
        let drift = (energy(&model, &x1, &xd1) - e0).abs() / e0;
        assert!(drift < ENERGY_RELATIVE, "{name}: the exact model's energy drifts by {drift:e}");
        let (x2, xd2) = run(&without_spin(&model));
        let wrong = (energy(&model, &x2, &xd2) - e0).abs() / e0;
        // Measured: 9e-8 (Gough–Stewart) to 3e-4 (servo hexapod) without spin.
        assert!(wrong > 1e3 * ENERGY_RELATIVE, "{name}: without spin the energy drifts only {wrong:e}");
    }
}

/// A 6-RUS link with ball joints at both ends has a free, undriven spin: "exact" and "none" are
/// the same dynamics, bit for bit.
#[test]
fn ball_jointed_links_do_not_spin() {
    let exact = skewed("servo-hexapod");
    assert_eq!(exact.leg_spin(), LegSpin::Exact);
    let none = without_spin(&exact);
    let home = exact.home_pose();
    let x = home + Vector6::new(0.002, -0.001, 0.001, 0.03, -0.02, 0.04);
    let (xd, xdd) =
        (Vector6::new(0.02, 0.03, -0.01, 0.5, -0.4, 0.3), Vector6::new(0.3, -0.2, 0.1, 5.0, 4.0, -6.0));
    assert_eq!(
        inverse_dynamics_fast(&exact, &x, &xd, &xdd, None).unwrap(),
        inverse_dynamics_fast(&none, &x, &xd, &xdd, None).unwrap()
    );
}

/// The defaults: `[[legs]]` files spin, the `[geometry]` RCID and the rcid preset do not, and the
/// resolved file says which.
#[test]
fn the_spin_defaults_follow_the_file_form() {
    assert_eq!(Model::rcid().leg_spin(), LegSpin::Neglected);
    assert_eq!(Model::preset("rcid").unwrap().leg_spin(), LegSpin::Neglected);
    for name in ["hexaglide", "gough-stewart", "servo-hexapod"] {
        let m = Model::preset(name).unwrap();
        assert_eq!(m.leg_spin(), LegSpin::Exact, "{name}");
        assert!(m.spec().to_toml().contains("leg_spin = \"exact\""), "{name}: the resolved file says it");
    }
    let text = Model::preset("servo-hexapod").unwrap().spec().to_toml();
    assert!(text.contains("rus_lower_joint = \"ball\""));
    // The [geometry] RCID may spin where the file says so: its links then carry I_xx.
    let mut spec = ModelSpec::from_toml("[geometry]\n[mechanism]\nleg_spin = \"exact\"\n").unwrap();
    let spinning = Model::from_spec(&spec).unwrap();
    let x = spinning.home_pose() + Vector6::new(0.004, 0.0, 0.0, 0.0, 0.1, 0.0);
    let xd = Vector6::new(0.1, 0.0, 0.0, 1.0, 2.0, 0.0);
    let zero = Vector6::zeros();
    let a = inverse_dynamics_fast(&spinning, &x, &xd, &zero, None).unwrap();
    let b = inverse_dynamics_fast(&Model::rcid(), &x, &xd, &zero, None).unwrap();
    assert!(rel_diff(a.as_slice(), b.as_slice(), 0.0) > 1e-9, "the RCID's links spin: {a} vs {b}");
    spec.mechanism.as_mut().unwrap().leg_spin = Some(LegSpin::Neglected);
    assert_eq!(inverse_dynamics_fast(&Model::from_spec(&spec).unwrap(), &x, &xd, &zero, None).unwrap(), b);
}

fn invalid(text: &str) -> (String, String) {
    match Model::from_toml(text) {
        Err(Error::InvalidModel { field, reason }) => (field, reason),
        other => panic!("expected an invalid model, got {other:?}"),
    }
}

/// The preset's text with `edit` applied to its `[[legs]]` number `leg` (1..6) or its
/// `[mechanism]` (leg 0).
fn edited(preset: &str, leg: usize, line: &str) -> String {
    let text = pardyn::model::preset_text(preset).unwrap();
    let mut out = String::new();
    let mut count = 0;
    for l in text.lines() {
        out.push_str(l);
        out.push('\n');
        if l.starts_with("[[legs]]") {
            count += 1;
            if count == leg {
                out.push_str(line);
                out.push('\n');
            }
        } else if leg == 0 && l.starts_with("[mechanism]") {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

#[test]
fn the_new_keys_are_checked_with_their_names() {
    let (field, reason) = invalid(&edited("servo-hexapod", 3, "u_axis = [1.0, 0.0, 0.0]"));
    assert_eq!(field, "legs[3].u_axis");
    assert!(reason.contains("ball joints at both ends"), "{reason}");
    // The remedy in one line, as the user types it (the message once held a run of spaces there).
    assert!(reason.contains("(give [mechanism] rus_lower_joint = \"universal\" for one"), "{reason}");
    let (field, reason) = invalid(&edited("hexaglide", 0, "rus_lower_joint = \"universal\""));
    assert_eq!(field, "mechanism.rus_lower_joint");
    assert!(reason.contains("6-PUS"), "{reason}");
    // Along the leg at home: not a joint axis.
    let pk = pardyn::kinematics::PoseKinematics::new(
        &Model::preset("gough-stewart").unwrap(),
        &Model::preset("gough-stewart").unwrap().home_pose(),
    )
    .unwrap();
    let along = pk.legs[1].a.normalize();
    let line = format!("u_axis = [{}, {}, {}]", along.x, along.y, along.z);
    let (field, reason) = invalid(&edited("gough-stewart", 2, &line));
    assert_eq!(field, "legs[2].u_axis");
    assert!(reason.contains("normal to the leg"), "{reason}");
    let (field, _) = invalid(&edited("gough-stewart", 4, "u_axis = [0.0, 0.0, 0.0]"));
    assert_eq!(field, "legs[4].u_axis");
    // An unknown mode is the parser's error, naming the value.
    match Model::from_toml(&edited("gough-stewart", 0, "leg_spin = \"partial\"")) {
        Err(Error::ModelFile(m)) => assert!(m.contains("partial") && m.contains("leg_spin"), "{m}"),
        other => panic!("{other:?}"),
    }
    // A given axis a hair off normal (four typed digits) is taken, made normal to the leg.
    let y = nalgebra::Vector3::z().cross(&along).normalize();
    let line = format!("u_axis = [{:.4}, {:.4}, {:.4}]", y.x, y.y, y.z);
    let m = Model::from_toml(&edited("gough-stewart", 2, &line)).unwrap();
    assert!(m.mechanism().joint_axes[1].dot(&along).abs() < 1e-15);
    assert!((m.mechanism().joint_axes[1] - y).norm() < 1e-4);
}

/// A leg lying along its joint's first axis locks the joint: an error that names the leg, at the
/// pose where it happens, and a workspace limit.
#[test]
fn a_locked_joint_is_an_error_naming_the_leg() {
    let model = Model::preset("gough-stewart").unwrap();
    let pk = pardyn::kinematics::PoseKinematics::new(&model, &model.home_pose()).unwrap();
    // Move the platform so that leg 5's joint centre-to-joint-centre line is along its first axis.
    let b = model.base_point(4);
    let y = model.mechanism().joint_axes[4];
    let target = b + y * pk.legs[4].q;
    let shift = target - (model.home_pose().xyz() + pk.b_p_i[4]);
    let x = model.home_pose() + Vector6::new(shift.x, shift.y, shift.z, 0.0, 0.0, 0.0);
    match pardyn::kinematics::PoseKinematics::new_ignoring_stroke(&model, &x) {
        Err(Error::JointLock { leg, measure, .. }) => {
            assert_eq!(leg, 5);
            assert!(measure < 1e-9, "{measure}");
            assert_eq!(
                pardyn::analysis::Limit::of_error(&Error::JointLock { leg, measure, limit: 1e-3 }),
                Some(pardyn::analysis::Limit::JointLock(5))
            );
        }
        other => panic!("expected a joint lock, got {:?}", other.map(|_| ())),
    }
    // 0.03° off the axis (|n × y| = sin 0.03° = 5.2e-4, within the lock's 1e-3): the message
    // gives that angle in degrees.
    let angle = 0.03f64.to_radians();
    let normal = y.cross(&nalgebra::Vector3::z()).normalize();
    let target = b + (y * angle.cos() + normal * angle.sin()) * pk.legs[4].q;
    let shift = target - (model.home_pose().xyz() + pk.b_p_i[4]);
    let near = model.home_pose() + Vector6::new(shift.x, shift.y, shift.z, 0.0, 0.0, 0.0);
    match pardyn::kinematics::PoseKinematics::new_ignoring_stroke(&model, &near) {
        Err(e @ Error::JointLock { leg: 5, measure, .. }) => {
            assert!((measure - angle.sin()).abs() < 1e-9, "{measure}");
            assert!(e.to_string().contains("leg 5: the leg is 0.030 deg from the joint's first axis"), "{e}");
        }
        other => panic!("expected a joint lock, got {:?}", other.map(|_| ())),
    }
    // Without spin the joint is not modelled, and the same pose passes that check.
    let none = without_spin(&model);
    assert!(!matches!(
        pardyn::kinematics::PoseKinematics::new_ignoring_stroke(&none, &x),
        Err(Error::JointLock { .. })
    ));
}

/// The paper's matrix form with the universal joint's angular velocity in place of eq. 64 (its
/// J_Di extended by the spin column) gives the fast path's forces and accelerations on a spinning
/// 6-PUS: the generalized momentum approach holds as it stands.
#[test]
fn the_matrix_form_carries_the_spin() {
    // Two exact formulations, LU and Cholesky solves of 6×6 systems: rounding only.
    const MATRIX_FORM_RELATIVE: f64 = 1e-10;
    let model = thick("hexaglide");
    let none = without_spin(&model);
    let home = model.home_pose();
    let ell = model.mechanism().characteristic_length;
    let x = home + Vector6::new(0.05 * ell, -0.04 * ell, 0.03 * ell, 0.06, -0.05, 0.08);
    let xd = Vector6::new(0.4 * ell, 0.3 * ell, -0.2 * ell, 0.7, -0.5, 0.6);
    let xdd = Vector6::new(3.0 * ell, -2.0 * ell, 1.5 * ell, 5.0, 4.0, -6.0);
    let wrench = Vector6::new(10.0, -5.0, 20.0, 1.0, -2.0, 0.5);
    let fast = inverse_dynamics_fast(&model, &x, &xd, &xdd, Some(&wrench)).unwrap();
    let paper = pardyn::dynamics::paper::inverse_dynamics(&model, &x, &xd, &xdd, Some(&wrench)).unwrap();
    let d = rel_diff(paper.as_slice(), fast.as_slice(), 0.0);
    assert!(d < MATRIX_FORM_RELATIVE, "inverse: the matrix form is {d:e} from the fast path");
    let spinless = pardyn::dynamics::paper::inverse_dynamics(&none, &x, &xd, &xdd, Some(&wrench)).unwrap();
    assert!(rel_diff(spinless.as_slice(), fast.as_slice(), 0.0) > SPIN_EFFECT_MIN, "the spin shows");
    let back = pardyn::dynamics::paper::forward_dynamics(&model, &x, &xd, &fast, Some(&wrench)).unwrap();
    let d = rel_diff(back.as_slice(), xdd.as_slice(), 0.0);
    assert!(d < MATRIX_FORM_RELATIVE, "forward: {back} vs {xdd}");
}
