//! Actuator friction on every leg type: the model file's `[friction]` section, the inverse and
//! forward dynamics against the closed form τ_f = v q̇ + c tanh(q̇ / v_s) + o, the power balance
//! against the Lagrange energies with the friction's dissipation, and the breakdown.

use super::common;

use common::*;
use nalgebra::Vector6;
use num_dual::Dual64;
use pardyn::effort::sample_states;
use pardyn::kinematics::PoseKinematics;
use pardyn::model::{FrictionSpec, ModelSpec, PerActuator};
use pardyn::{
    Error, Model, Workspace, forward_dynamics_fast, inverse_dynamics, inverse_dynamics_fast, lagrange,
};

/// The friction share against the closed form: both exact; the difference of two τ of size up
/// to ~10³ N is rounded to ~1e-13 of them.
const FRICTION_RELATIVE: f64 = 1e-10;
/// Forward ∘ inverse dynamics: one Cholesky and one J_C solve on matrices with condition numbers
/// up to ~10³: ẍ comes back to ~1e-12 of its scale.
const ROUND_TRIP_RELATIVE: f64 = 1e-9;
/// Power balance (τ − τ_f)·q̇ + w·u = dE/dt: exact, rounding only.
const POWER_RELATIVE: f64 = 1e-9;

/// The coefficients used here, per actuator (scaled to the model's forces by `scale`).
fn coefficients(scale: f64) -> ([f64; 6], [f64; 6], [f64; 6], f64) {
    let viscous = [2.0, 2.5, 1.5, 3.0, 2.2, 1.8].map(|v| v * scale);
    let coulomb = [0.8, 0.8, 0.9, 0.7, 0.8, 0.85].map(|v| v * scale);
    let offset = [0.1, -0.2, 0.05, 0.0, 0.3, -0.1].map(|v| v * scale);
    (viscous, coulomb, offset, 0.02)
}

/// `model` with the friction of [`coefficients`].
fn with_friction(model: &Model) -> Model {
    let mut spec = model.spec().clone();
    let (viscous, coulomb, offset, vs) = coefficients(model.moving_mass());
    spec.friction = Some(FrictionSpec {
        viscous: Some(PerActuator::Each(viscous)),
        coulomb: Some(PerActuator::Each(coulomb)),
        offset: Some(PerActuator::Each(offset)),
        velocity_scale: Some(vs),
    });
    Model::from_spec(&spec).unwrap()
}

/// τ_f written out from the formula of the model file.
fn closed_form(model: &Model, q_dot: &Vector6<f64>) -> Vector6<f64> {
    let (v, c, o, vs) = coefficients(model.moving_mass());
    Vector6::from_fn(|i, _| v[i] * q_dot[i] + c[i] * (q_dot[i] / vs).tanh() + o[i])
}

fn every_type() -> Vec<(String, Model)> {
    let mut out: Vec<(String, Model)> = family().into_iter().map(|(n, m)| (n.to_string(), m)).collect();
    out.push(("rcid".into(), Model::rcid()));
    out
}

#[test]
fn friction_adds_the_closed_form_to_the_rigid_forces() {
    for (name, rigid) in every_type() {
        let model = with_friction(&rigid);
        for (x, xd, xdd) in sample_states(&rigid, 12) {
            let with = inverse_dynamics_fast(&model, &x, &xd, &xdd, None).unwrap();
            let without = inverse_dynamics_fast(&rigid, &x, &xd, &xdd, None).unwrap();
            // q̇ = J_E ẋ from the kinematics (verified against finite differences elsewhere).
            let q_dot = PoseKinematics::new(&rigid, &x).unwrap().j_e() * xd;
            let expected = closed_form(&rigid, &q_dot);
            let scale = with.abs().max() + without.abs().max();
            let d = ((with - without) - expected).abs().max() / scale;
            assert!(d < FRICTION_RELATIVE, "{name}: friction off by {d:e} (relative)");
            // The breakdown names the same share and still adds up.
            let mut ws = Workspace::new(&model);
            let f = *inverse_dynamics(&model, &mut ws, &x, &xd, &xdd, None).unwrap();
            let d = (f.friction - expected).abs().max() / scale;
            assert!(d < FRICTION_RELATIVE, "{name}: breakdown's friction off by {d:e}");
            let sum = f.shares(&model).fold(Vector6::zeros(), |a, (_, v)| a + v);
            assert!((sum - f.tau).abs().max() / scale < FRICTION_RELATIVE, "{name}: shares do not add up");
            assert!((f.tau - with).abs().max() / scale < FRICTION_RELATIVE, "{name}: breakdown ≠ fast path");
        }
    }
}

#[test]
fn forward_dynamics_inverts_the_inverse_dynamics_with_friction() {
    for (name, rigid) in every_type() {
        let model = with_friction(&rigid);
        for (x, xd, xdd) in sample_states(&rigid, 12) {
            let tau = inverse_dynamics_fast(&model, &x, &xd, &xdd, None).unwrap();
            let back = forward_dynamics_fast(&model, &x, &xd, &tau, None).unwrap();
            let d = (back - xdd).abs().max() / xdd.abs().max();
            assert!(d < ROUND_TRIP_RELATIVE, "{name}: FD(ID(ẍ)) off by {d:e}");
            // And the rigid model, driven by the same τ, moves differently: friction matters.
            let rigid_back = forward_dynamics_fast(&rigid, &x, &xd, &tau, None).unwrap();
            assert!((rigid_back - xdd).abs().max() / xdd.abs().max() > 1e3 * ROUND_TRIP_RELATIVE, "{name}");
        }
    }
}

#[test]
fn friction_takes_the_power_the_bodies_do_not_receive() {
    // (τ − τ_f)·q̇ + w·u = dE/dt with E from pardyn::lagrange (body positions only), and
    // τ_f·q̇ ≥ 0 where there is no offset.
    for (name, rigid) in every_type() {
        let model = with_friction(&rigid);
        let ell = model.mechanism().characteristic_length;
        let w = Vector6::new(20.0, -10.0, 30.0, 2.0 * ell, -ell, 1.5 * ell) * model.moving_mass();
        for (x, xd, xdd) in sample_states(&rigid, 12) {
            let tau = inverse_dynamics_fast(&model, &x, &xd, &xdd, Some(&w)).unwrap();
            let pk = PoseKinematics::new(&model, &x).unwrap();
            let q_dot = pk.j_e() * xd;
            let friction = closed_form(&rigid, &q_dot);
            let bodies = (tau - friction).dot(&q_dot) + w.dot(&(pk.t() * xd));
            let q = Vector6::from_fn(|k, _| Dual64::new(x[k], xd[k]));
            let qd = Vector6::from_fn(|k, _| Dual64::new(xd[k], xdd[k]));
            let e = lagrange::energies(&model, &q, &qd).unwrap();
            let de_dt = (e.kinetic + e.potential).eps;
            let scale = tau.dot(&q_dot).abs().max(de_dt.abs());
            let d = (bodies - de_dt).abs() / scale;
            assert!(d < POWER_RELATIVE, "{name}: power balance off by {d:e}");
            let (v, c, _, vs) = coefficients(model.moving_mass());
            let dissipated: f64 =
                (0..6).map(|i| (v[i] * q_dot[i] + c[i] * (q_dot[i] / vs).tanh()) * q_dot[i]).sum();
            assert!(dissipated > 0.0, "{name}: friction without offset takes power");
        }
    }
}

#[test]
fn a_model_without_friction_is_unchanged_and_a_zero_section_changes_nothing() {
    for (name, rigid) in every_type() {
        assert!(rigid.friction().is_none(), "{name}");
        let mut spec = rigid.spec().clone();
        spec.friction = Some(FrictionSpec::default());
        let zero = Model::from_spec(&spec).unwrap();
        for (x, xd, xdd) in sample_states(&rigid, 4) {
            let a = inverse_dynamics_fast(&rigid, &x, &xd, &xdd, None).unwrap();
            let b = inverse_dynamics_fast(&zero, &x, &xd, &xdd, None).unwrap();
            assert_eq!(a, b, "{name}: zero friction is exactly no friction");
        }
    }
}

#[test]
fn the_friction_section_reads_one_value_or_six_and_writes_back() {
    let text = format!(
        "{}\n[friction]\nviscous = 2.0\ncoulomb = [0.8, 0.8, 0.9, 0.7, 0.8, 0.8]\noffset = -0.5\n",
        pardyn::model::preset_text("gough-stewart").unwrap()
    );
    let model = Model::from_toml(&text).unwrap();
    let f = model.friction().unwrap();
    assert_eq!(f.viscous, [2.0; 6]);
    assert_eq!(f.coulomb, [0.8, 0.8, 0.9, 0.7, 0.8, 0.8]);
    assert_eq!(f.offset, [-0.5; 6]);
    assert_eq!(f.velocity_scale, 1e-3, "the documented default");
    let back = Model::from_toml(&model.spec().to_toml()).unwrap();
    assert_eq!(back.friction(), model.friction());
    assert_eq!(back.spec(), model.spec());
}

#[test]
fn friction_that_gives_power_or_has_no_scale_is_refused_with_its_key() {
    let preset = pardyn::model::preset_text("servo-hexapod").unwrap();
    let cases = [
        ("viscous = [1, 1, 1, -0.1, 1, 1]", "friction.viscous", "actuator 4"),
        ("coulomb = -1.0", "friction.coulomb", "actuator 1"),
        ("velocity_scale = 0.0", "friction.velocity_scale", "positive"),
        ("offset = nan", "friction.offset", "finite"),
    ];
    for (line, key, says) in cases {
        let text = format!("{preset}\n[friction]\n{line}\n");
        match Model::from_toml(&text) {
            Err(Error::InvalidModel { field, reason }) => {
                assert_eq!(field, key, "{line}");
                assert!(reason.contains(says), "{line}: {reason}");
            }
            other => panic!("{line}: expected an invalid model, got {other:?}"),
        }
    }
    let text = format!("{preset}\n[friction]\nstiction = 1.0\n");
    let err = ModelSpec::from_toml(&text).unwrap_err().to_string();
    assert!(err.contains("stiction"), "{err}");
}
