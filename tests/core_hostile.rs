//! Every entry point of the no_std core (`pardyn-core`, which `pardyn` re-exports) on hostile
//! input: NaN, infinities, the largest and smallest doubles, subnormals and signed zeros in any
//! component of the state, the guess, the forces and the wrench, on every preset and on
//! degenerate models (no platform mass, a platform with no extent, links of no length, gravity
//! or home not finite). Each call returns a value or a typed error, never a panic, and a value
//! is finite: the property firmware relies on, where a panic halts the controller.

use super::common;

use common::seeded;
use nalgebra::{Matrix3, Vector3, Vector6};
use pardyn::dynamics::fast::{forward_dynamics_checked, inverse_dynamics_with_motion, twist_space_inertia};
use pardyn::dynamics::{Workspace, forward_dynamics, gravity_forces, inverse_dynamics};
use pardyn::kinematics::{ForwardKinematicsOptions, RateKinematics, forward_kinematics_from};
use pardyn::legs::{Legs, Link};
use pardyn::platform::Platform;
use pardyn::{
    PoseKinematics, forward_dynamics_fast, forward_kinematics, inverse_dynamics_fast, inverse_kinematics,
};
use pardyn_core::Model;
use pardyn_core::control::{self as law, Tick};
use proptest::prelude::*;

/// Cases per model.
const CASES: u32 = 384;

/// A hostile double: one of the values that break arithmetic, or an ordinary one.
fn hostile() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(f64::MAX),
        Just(-f64::MAX),
        Just(1e300),
        Just(-1e200),
        Just(1e-300),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(0.0),
        Just(-0.0),
        -1.0..1.0,
        -1e6..1e6,
    ]
}

/// A component near its nominal value (small offsets, so that many states are reachable) or a
/// hostile one.
fn component() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![4 => -0.01..0.01, 1 => hostile()]
}

fn vector(of: impl Strategy<Value = f64> + Clone) -> impl Strategy<Value = Vector6<f64>> {
    prop::array::uniform6(of).prop_map(Vector6::from)
}

/// What a hostile case gives the entry points.
#[derive(Debug, Clone)]
struct Case {
    dx: Vector6<f64>,
    x_dot: Vector6<f64>,
    x_ddot: Vector6<f64>,
    tau: Vector6<f64>,
    wrench: Option<Vector6<f64>>,
    q_offset: Vector6<f64>,
    guess_offset: Vector6<f64>,
    max_condition: f64,
}

fn case() -> impl Strategy<Value = Case> {
    (
        vector(component()),
        vector(component()),
        vector(component()),
        vector(prop_oneof![4 => -10.0..10.0, 1 => hostile()]),
        prop::option::of(vector(component())),
        vector(component()),
        vector(component()),
        prop_oneof![Just(f64::INFINITY), Just(1000.0), hostile()],
    )
        .prop_map(|(dx, x_dot, x_ddot, tau, wrench, q_offset, guess_offset, max_condition)| Case {
            dx,
            x_dot,
            x_ddot,
            tau,
            wrench,
            q_offset,
            guess_offset,
            max_condition,
        })
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|e| e.is_finite())
}

/// Calls every entry point; a returned value must be finite.
fn every_entry_point(model: &Model, c: &Case) -> Result<(), TestCaseError> {
    let home = model.home_pose();
    let x = home + c.dx;
    let wrench = c.wrench.as_ref();
    if let Ok(q) = inverse_kinematics(model, &x) {
        prop_assert!(finite(q.as_slice()), "inverse kinematics {q:?}");
    }
    for pk in
        [PoseKinematics::new(model, &x), PoseKinematics::new_ignoring_stroke(model, &x)].into_iter().flatten()
    {
        prop_assert!(finite(pk.l.as_slice()) && finite(pk.j_c.as_slice()) && finite(pk.j_e().as_slice()));
        let _ = pk.check_condition(c.max_condition);
        let _ = pk.condition_number();
        if let Ok(rk) = RateKinematics::new(model, &pk, &c.x_dot) {
            prop_assert!(finite(rk.x_dot.as_slice()));
        }
        let g = gravity_forces(model, &pk);
        let m = twist_space_inertia(model, &pk);
        // Gravity and the inertia are finite wherever the model's numbers are.
        if model.gravity().iter().all(|g| g.is_finite()) && model.platform().mass.is_finite() {
            prop_assert!(finite(g.as_slice()) && finite(m.as_slice()), "gravity {g:?}, inertia {m:?}");
        }
    }
    // Actuator positions about home's (about zero where home is not usable).
    let q = inverse_kinematics(model, &home).unwrap_or_else(|_| Vector6::zeros()) + c.q_offset;
    if let Ok(pose) = forward_kinematics(model, &q) {
        prop_assert!(finite(pose.as_slice()), "forward kinematics {pose:?}");
    }
    let guess = home + c.guess_offset;
    if let Ok(pose) = forward_kinematics_from(model, &q, &guess, &ForwardKinematicsOptions::default()) {
        prop_assert!(finite(pose.as_slice()), "forward kinematics from a guess {pose:?}");
    }
    if let Ok(tau) = inverse_dynamics_fast(model, &x, &c.x_dot, &c.x_ddot, wrench) {
        prop_assert!(finite(tau.as_slice()), "inverse dynamics {tau:?}");
    }
    if let Ok((tau, motion)) =
        inverse_dynamics_with_motion(model, &x, &c.x_dot, &c.x_ddot, wrench, c.max_condition)
    {
        prop_assert!(
            finite(tau.as_slice()) && finite(motion.q_dot.as_slice()) && finite(motion.q_ddot.as_slice())
        );
    }
    if let Ok(acc) = forward_dynamics_fast(model, &x, &c.x_dot, &c.tau, wrench) {
        prop_assert!(finite(acc.as_slice()), "forward dynamics {acc:?}");
    }
    if let Ok(acc) = forward_dynamics_checked(model, &x, &c.x_dot, &c.tau, wrench, c.max_condition) {
        prop_assert!(finite(acc.as_slice()), "checked forward dynamics {acc:?}");
    }
    // One step of each control law, hostile gains included (the forces' and offsets' draws).
    let zero = Vector6::zeros();
    let reference = home + c.guess_offset;
    let tick = Tick {
        x: &x,
        x_dot: &c.x_dot,
        x_ref: &reference,
        x_dot_ref: &c.q_offset,
        x_ddot_ref: &c.x_ddot,
        wrench: wrench.unwrap_or(&zero),
        kinematics: None,
    };
    let steps = [
        law::feedforward(model, &tick),
        law::computed_torque(model, &c.tau, &c.q_offset, &tick),
        law::actuator_pd(model, c.tau[0], c.tau[1], &tick),
        law::impedance(model, &c.tau, &c.q_offset, &c.guess_offset, &tick),
    ];
    // The laws given the kinematics at x (the control loop's call) or at the reference (its
    // position mode's, which the feedforward takes) answer as without them, and kinematics of
    // another pose are not used.
    let laws = |tick: &Tick| {
        [
            law::feedforward(model, tick),
            law::computed_torque(model, &c.tau, &c.q_offset, tick),
            law::actuator_pd(model, c.tau[0], c.tau[1], tick),
            law::impedance(model, &c.tau, &c.q_offset, &c.guess_offset, tick),
        ]
        .map(|r| format!("{r:?}"))
    };
    let without = laws(&tick);
    if let Ok(pk) = PoseKinematics::new(model, &x) {
        prop_assert_eq!(&laws(&Tick { kinematics: Some(&pk), ..tick }), &without);
    }
    for pose in [home, reference] {
        if let Ok(pk) = PoseKinematics::new(model, &pose) {
            prop_assert_eq!(&laws(&Tick { kinematics: Some(&pk), ..tick }), &without);
        }
    }
    for (name, step) in ["feedforward", "computed torque", "actuator PD", "impedance"].iter().zip(steps) {
        if let Ok(tau) = step {
            prop_assert!(finite(tau.as_slice()), "{name}: {tau:?}");
        }
    }
    let mut ws = Workspace::new(model);
    if let Ok(f) = inverse_dynamics(model, &mut ws, &x, &c.x_dot, &c.x_ddot, wrench) {
        prop_assert!(finite(f.tau.as_slice()), "the breakdown's tau {:?}", f.tau);
    }
    if let Ok(acc) = forward_dynamics(model, &mut ws, &x, &c.x_dot, &c.tau, wrench) {
        prop_assert!(finite(acc.as_slice()), "forward dynamics with a workspace {acc:?}");
    }
    Ok(())
}

/// The presets' core models.
fn presets() -> Vec<(String, Model)> {
    pardyn::model::PRESETS
        .iter()
        .map(|(name, _)| (name.to_string(), (*pardyn::Model::preset(name).unwrap()).clone()))
        .collect()
}

/// Models no model file would give (the core's `Model::new` takes its parts as they come).
fn degenerate() -> Vec<(String, Model)> {
    let mut out = vec![];
    for (name, m) in presets() {
        let parts = |mechanism, platform: Platform, gravity| {
            Model::new(mechanism, platform, gravity, m.friction().cloned(), m.drive().cloned())
        };
        let (mech, platform, g) = (m.mechanism().clone(), m.platform().clone(), m.gravity());
        let massless = Platform { mass: 0.0, com: Vector3::zeros(), inertia: Matrix3::zeros() };
        out.push((format!("{name} without platform mass"), parts(mech.clone(), massless, g)));
        let mut pointlike = mech.clone();
        pointlike.characteristic_length = 0.0;
        out.push((format!("{name} with a platform of no extent"), parts(pointlike, platform.clone(), g)));
        let mut short = mech.clone();
        match &mut short.legs {
            Legs::Pus(legs) => legs.iter_mut().for_each(|l| l.link = Link::new(0.0, 0.05, 0.0, [0.0, 0.0])),
            Legs::Rus(legs) => legs.iter_mut().for_each(|l| l.link = Link::new(0.0, 0.05, 0.0, [0.0, 0.0])),
            Legs::Ups(legs) => legs.iter_mut().for_each(|l| l.stroke = [0.0, 0.0]),
        }
        out.push((
            format!("{name} with links of no length (6-UPS: no stroke)"),
            parts(short, platform.clone(), g),
        ));
        let nan_gravity = Vector3::new(0.0, f64::NAN, -9.81);
        out.push((format!("{name} with NaN gravity"), parts(mech.clone(), platform.clone(), nan_gravity)));
        let mut lost = mech.clone();
        lost.home = Vector6::repeat(f64::NAN);
        out.push((format!("{name} with no home"), parts(lost, platform.clone(), g)));
    }
    out
}

#[test]
fn every_core_entry_point_returns_a_status_on_hostile_input() {
    for (name, model) in presets().into_iter().chain(degenerate()) {
        let mut runner = proptest::test_runner::TestRunner::new(seeded(CASES));
        if let Err(e) = runner.run(&case(), |c| every_entry_point(&model, &c)) {
            panic!("{name}: {e}");
        }
    }
}
