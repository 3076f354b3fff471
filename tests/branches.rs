//! Every branch of every type against references that do not share its code. The suite's other
//! models bend all their 6-RUS legs the same way; here legs take the other elbow, mixed with the
//! default one, on the 6-RUS (ball and universal lower joints) and the 6-PUS (every elbow of the
//! hexaglide flipped, on skewed, inclined rails). Each is checked against
//! - the inverse kinematics' two roots solved in closed form here, from the geometry in the model
//!   file and the family's definitions (`docs/model/family-model.md`), the elbow picking the one
//!   its sign names;
//! - the actuator rates and accelerations by central differences of those roots along a motion;
//! - Lagrange's equations (pardyn::lagrange), whole and per body group, for the inverse dynamics
//!   and its breakdown, and forward∘inverse dynamics.

use super::common;

use common::*;
use nalgebra::Vector6;
use pardyn::{Model, RateKinematics, forward_dynamics_fast, inverse_dynamics_fast, lagrange};
use proptest::prelude::*;

/// The momentum model against Lagrange: both exact, so rounding only.
const LAGRANGE_RELATIVE: f64 = 1e-9;
/// Forward∘inverse dynamics: a Cholesky and an LU solve of well-conditioned 6×6 systems.
const ROUND_TRIP_RELATIVE: f64 = 1e-10;
/// The closed-form roots against pardyn's inverse kinematics: both solve the same quadratic (or
/// the same a cos q + b sin q = c) in a few operations; rounding of O(1) numbers.
const ROOT_ABSOLUTE: f64 = 1e-12;
/// The two roots of each leg at home are this far apart (m, or rad): far from a leg singularity,
/// so that the elbow's choice is not a matter of rounding.
const DISTINCT_ROOTS: f64 = 0.1;
/// Central differences of the closed-form roots with step H: the truncation error of the rate is
/// O(H² q⃛) and of the acceleration O(H² q⁗), rounding O(ε/H) and O(ε/H²) (ε ≈ 1e-16 on q ~ 1);
/// measured over the cases at H = 1e-5: 2.0e-8 of the rates' scale and 4.9e-7 of the
/// accelerations' (H = 1e-4 gave 1.3e-7 on the rates: truncation).
const H: f64 = 1e-5;
const RATE_RELATIVE: f64 = 1e-7;
const ACCELERATION_RELATIVE: f64 = 1e-5;

/// Leg i's actuator coordinate at pose x from the family's definitions alone: both roots in closed
/// form ([`ClosedForm`]), and the one the elbow's sign names.
fn closed_form_q(model: &Model, x: &Vector6<f64>, i: usize) -> (f64, f64) {
    let leg = &ClosedForm::of(model).legs_at(x)[i];
    if model.spec().legs.as_ref().unwrap()[i].rail.is_some() {
        let elbow = model.spec().legs.as_ref().unwrap()[i].elbow.unwrap_or(1.0);
        assert_eq!(leg.a.dot(&leg.t.unwrap()).signum(), elbow, "leg {}: a·d has the elbow's sign", i + 1);
    }
    (leg.q, leg.other)
}

/// A state about home of the model, mapped from one drawn on the skewed hexaglide.
fn mapped(model: &Model, s: (Vector6<f64>, Vector6<f64>, Vector6<f64>)) -> [Vector6<f64>; 3] {
    common::mapped(&skewed("hexaglide"), model, s)
}

#[test]
fn the_models_take_the_other_roots() {
    for (name, model) in branched() {
        let x = model.home_pose();
        let q = pardyn::inverse_kinematics(&model, &x).unwrap();
        let mut flipped_legs = 0;
        for i in 0..6 {
            let (chosen, other) = closed_form_q(&model, &x, i);
            assert!(
                (q[i] - chosen).abs() < ROOT_ABSOLUTE,
                "{name}, leg {}: q {} vs the elbow's root {chosen}",
                i + 1,
                q[i]
            );
            assert!(
                (chosen - other).abs() > DISTINCT_ROOTS,
                "{name}, leg {}: the roots {chosen} and {other} are distinct",
                i + 1
            );
            flipped_legs += usize::from(model.spec().legs.as_ref().unwrap()[i].elbow == Some(-1.0));
        }
        assert!(flipped_legs > 0, "{name}: some leg is on elbow −1");
    }
}

proptest! {
    #![proptest_config(seeded(24))]

    #[test]
    fn rates_are_the_closed_form_roots_differentiated(i in 0usize..4, s in scaled_state(&skewed("hexaglide"), 1.0, 1.0)) {
        let (name, model) = &branched()[i];
        let [x, xd, xdd] = mapped(model, s);
        let pk = pardyn::PoseKinematics::new(model, &x).unwrap();
        let rk = RateKinematics::new(model, &pk, &xd).unwrap();
        let q_dot = pk.j_e() * xd;
        let q_ddot = pk.j_e() * xdd + rk.j_e_dot * xd;
        // Along x(t) = x + t ẋ + t²/2 ẍ.
        let at = |t: f64| {
            let xt = x + xd * t + xdd * (t * t / 2.0);
            Vector6::from_fn(|k, _| closed_form_q(model, &xt, k).0)
        };
        let (qm, q0, qp) = (at(-H), at(0.0), at(H));
        let fd_rate = (qp - qm) / (2.0 * H);
        let fd_acc = (qp - 2.0 * q0 + qm) / (H * H);
        let d = rel_diff(q_dot.as_slice(), fd_rate.as_slice(), 1e-3);
        prop_assert!(d < RATE_RELATIVE, "{name}: J_E ẋ {q_dot} vs differences {fd_rate}: {d:e}");
        let d = rel_diff(q_ddot.as_slice(), fd_acc.as_slice(), 1e-2);
        prop_assert!(d < ACCELERATION_RELATIVE, "{name}: q̈ {q_ddot} vs differences {fd_acc}: {d:e}");
    }

    #[test]
    fn dynamics_on_the_other_elbows_is_lagrange_body_by_body(i in 0usize..4, s in scaled_state(&skewed("hexaglide"), 1.0, 1.0)) {
        let (name, model) = &branched()[i];
        let [x, xd, xdd] = mapped(model, s);
        let tau = inverse_dynamics_fast(model, &x, &xd, &xdd, None).unwrap_or_else(|e| panic!("{name}: {e}"));
        let pk = pardyn::PoseKinematics::new(model, &x).unwrap();
        let lag = pk.actuator_forces(&lagrange::dynamics(model, &x, &xd, &xdd).unwrap().force);
        let d = rel_diff(tau.as_slice(), lag.as_slice(), 0.0);
        prop_assert!(d < LAGRANGE_RELATIVE, "{name}: tau vs Lagrange {d:e}: {tau} vs {lag}");
        let back = forward_dynamics_fast(model, &x, &xd, &tau, None).unwrap();
        prop_assert!(rel_diff(back.as_slice(), xdd.as_slice(), 1.0) < ROUND_TRIP_RELATIVE, "{name}: FD(ID) {back} vs {xdd}");
        let mut ws = pardyn::Workspace::new(model);
        let f = *pardyn::inverse_dynamics(model, &mut ws, &x, &xd, &xdd, None).unwrap();
        for (share, d) in share_differences(model, &x, &xd, &xdd, &f) {
            prop_assert!(d < LAGRANGE_RELATIVE, "{name}: share {share} vs its bodies' Lagrange force {d:e}");
        }
    }
}
