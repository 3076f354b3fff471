//! Dynamics identities: forward∘inverse, statics against the weight of the moving parts, power
//! balance along a smooth trajectory, virtual work of the external wrench, and the structure of
//! I_E and V_E.

use super::common;

use common::*;
use nalgebra::Vector6;
use num_dual::Dual64;
use pardyn::{Model, Workspace, equation_of_motion, forward_dynamics, inverse_dynamics, lagrange};
use proptest::prelude::*;

/// Forward and inverse dynamics are exact inverses up to the rounding of two 6×6 solves of
/// well-conditioned systems (≲ 1e-13 relative observed).
const ROUND_TRIP_RELATIVE: f64 = 1e-11;

/// Statics: Σ τ_i is a sum of six forces of a few N, each exact to rounding (≤ 2e-14 N observed).
const STATIC_FORCE_TOLERANCE: f64 = 1e-11;

/// Power balance τ·l̇ + w·(Tẋ) = dE/dt, both sides exact (dE/dt by dual numbers on the energies of
/// pardyn::lagrange): rounding only (≤ 3e-14 relative to the largest power term observed).
const POWER_RELATIVE: f64 = 1e-10;

/// ∫ τ·l̇ dt by composite Simpson with 4000 intervals over 2 s of a motion whose highest frequency
/// is 1.5 Hz: the quadrature error ~ (Δt)⁴ f⁗ / 180 is < 1e-12 J; the energy change is ~1e-2 J.
const WORK_ENERGY_TOLERANCE: f64 = 1e-10;

/// Each share of the breakdown against the Lagrange formulation (second-order dual numbers on
/// the energies): both exact, so rounding only (the τ check of tests/lagrange_vs_momentum.rs
/// observes ≤ 6e-16); the bar is that suite's 1e-9.
const LAGRANGE_RELATIVE: f64 = 1e-9;

/// Symmetry and the energy identity ẋᵀ(İ_E − 2 V_E)ẋ = 0 hold to rounding.
const STRUCTURE_RELATIVE: f64 = 1e-12;

fn forces(
    model: &Model,
    x: &Vector6<f64>,
    xd: &Vector6<f64>,
    xdd: &Vector6<f64>,
    w: Option<&Vector6<f64>>,
) -> pardyn::ActuatorForces<f64> {
    let mut ws = Workspace::new(model);
    *inverse_dynamics(model, &mut ws, x, xd, xdd, w).unwrap()
}

fn wrench() -> impl Strategy<Value = Vector6<f64>> {
    (prop::array::uniform3(-20.0f64..20.0), prop::array::uniform3(-1.0f64..1.0))
        .prop_map(|(f, m)| Vector6::new(f[0], f[1], f[2], m[0], m[1], m[2]))
}

proptest! {
    #![proptest_config(seeded(64))]

    #[test]
    fn forward_dynamics_inverts_inverse_dynamics((x, xd, xdd) in state(rcid().home_pose()), w in wrench()) {
        for (name, model) in models() {
            let x = x + (model.home_pose() - rcid().home_pose());
            for wrench in [None, Some(&w)] {
                let f = forces(&model, &x, &xd, &xdd, wrench);
                let mut ws = Workspace::new(&model);
                let back = forward_dynamics(&model, &mut ws, &x, &xd, &f.tau, wrench).unwrap();
                let d = rel_diff(back.as_slice(), xdd.as_slice(), 1.0);
                prop_assert!(d < ROUND_TRIP_RELATIVE, "{name}: xdd {back} vs {xdd} ({d:e})");
                // And the other way: τ → ẍ → τ.
                let tau2 = forces(&model, &x, &xd, &back, wrench).tau;
                prop_assert!(rel_diff(tau2.as_slice(), f.tau.as_slice(), 1.0) < ROUND_TRIP_RELATIVE);
            }
        }
    }

    #[test]
    fn actuators_carry_the_weight_of_the_moving_parts_at_rest(x in pose_in_workspace(rcid().home_pose())) {
        // The actuator guides react horizontally only, so at rest Σ τ_i = −M g_z, M = m_P + 6 m_A + 6 m_L.
        for (name, model) in models() {
            let x = x + (model.home_pose() - rcid().home_pose());
            let zero = Vector6::zeros();
            let f = forces(&model, &x, &zero, &zero, None);
            let weight = -model.moving_mass() * model.gravity().z;
            prop_assert!((f.tau.sum() - weight).abs() < STATIC_FORCE_TOLERANCE, "{name}: {} vs {weight}", f.tau.sum());
            // At rest only gravity acts.
            prop_assert!((f.tau - f.gravity).amax() < STATIC_FORCE_TOLERANCE);
        }
    }

    #[test]
    fn contributions_add_up_to_tau((x, xd, xdd) in state(rcid().home_pose()), w in wrench()) {
        for (name, model) in models() {
            let x = x + (model.home_pose() - rcid().home_pose());
            let f = forces(&model, &x, &xd, &xdd, Some(&w));
            // Each share against an independent expectation, mapped to the Euler system by J_Eᵀ:
            // gravity's is Lagrange's ∂U/∂x; the inertial shares together are Lagrange's
            // d/dt(∂K/∂ẋ) − ∂K/∂x; the wrench's is −Tᵀ w (virtual work).
            let pk = pardyn::PoseKinematics::new(&model, &x).unwrap();
            let lag = lagrange::dynamics(&model, &x, &xd, &xdd).unwrap();
            let scale = lag.force.amax().max(lag.gravity.amax());
            let close = |a: &Vector6<f64>, b: &Vector6<f64>| (a - b).amax() <= LAGRANGE_RELATIVE * scale;
            prop_assert!(close(&pk.j_e().tr_mul(&f.gravity), &lag.gravity), "{name}: gravity share");
            let inertial = f.platform + f.legs[0] + f.legs[1] + f.legs[2];
            prop_assert!(close(&pk.j_e().tr_mul(&inertial), &(lag.force - lag.gravity)), "{name}: inertial shares");
            let t_w = pk.t().tr_mul(&w);
            prop_assert!((pk.j_e().tr_mul(&f.wrench) + t_w).amax() <= LAGRANGE_RELATIVE * t_w.amax().max(1.0), "{name}: wrench share");
            // And they add up to the fast path's τ, which projects everything at once.
            let sum = inertial + f.gravity + f.wrench;
            let tau = pardyn::inverse_dynamics_fast(&model, &x, &xd, &xdd, Some(&w)).unwrap();
            prop_assert!(rel_diff(sum.as_slice(), tau.as_slice(), 1.0) < ROUND_TRIP_RELATIVE, "{name}");
        }
    }

    #[test]
    fn the_matrix_form_agrees_with_the_fast_path_under_a_wrench((x, xd, xdd) in state(rcid().home_pose()), w in wrench()) {
        // Eq. 27, τ = J_E⁻ᵀ (I_E ẍ + V_E ẋ + G_E − Tᵀ w), and its forward form, against the
        // fast path, which projects each body's momentum rate and the wrench leg by leg.
        for (name, model) in models() {
            let x = x + (model.home_pose() - rcid().home_pose());
            let tau = pardyn::inverse_dynamics_fast(&model, &x, &xd, &xdd, Some(&w)).unwrap();
            let matrix = pardyn::dynamics::paper::inverse_dynamics(&model, &x, &xd, &xdd, Some(&w)).unwrap();
            prop_assert!(rel_diff(matrix.as_slice(), tau.as_slice(), 1.0) < ROUND_TRIP_RELATIVE, "{name}: {matrix} vs {tau}");
            let back = pardyn::dynamics::paper::forward_dynamics(&model, &x, &xd, &tau, Some(&w)).unwrap();
            prop_assert!(rel_diff(back.as_slice(), xdd.as_slice(), 1.0) < ROUND_TRIP_RELATIVE, "{name}: {back} vs {xdd}");
            // Each group's inertial force I_E ẍ + V_E ẋ, summed with G_E: Lagrange's generalized force.
            let eom = equation_of_motion(&model, &x, &xd).unwrap();
            let groups = [eom.platform, eom.actuators, eom.links_translation, eom.links_rotation];
            let total = groups.iter().map(|g| g.inertial_force(&xd, &xdd)).sum::<Vector6<f64>>() + eom.g_e;
            let lag = lagrange::dynamics(&model, &x, &xd, &xdd).unwrap();
            let scale = lag.force.amax().max(lag.gravity.amax());
            prop_assert!((total - lag.force).amax() <= LAGRANGE_RELATIVE * scale, "{name}: {total} vs {}", lag.force);
        }
    }

    #[test]
    fn wrench_does_virtual_work_through_the_actuators(x in pose_in_workspace(rcid().home_pose()), xd in velocity(), w in wrench()) {
        // Power of the wrench share of τ equals minus the power of the wrench on the platform:
        // τ_w · l̇ = −w · [v; ω].
        for (name, model) in models() {
            let x = x + (model.home_pose() - rcid().home_pose());
            let zero = Vector6::zeros();
            let f = forces(&model, &x, &xd, &zero, Some(&w));
            let ws = equation_of_motion(&model, &x, &xd).unwrap();
            let twist = ws.pose.t() * xd;
            let lhs = f.wrench.dot(&ws.rates.l_dot);
            let rhs = -w.dot(&twist);
            prop_assert!((lhs - rhs).abs() < POWER_RELATIVE * rhs.abs().max(1.0), "{name}: {lhs} vs {rhs}");
        }
    }

    #[test]
    fn inertia_is_symmetric_positive_definite_and_v_is_energy_consistent((x, xd, _) in state(rcid().home_pose())) {
        for (name, model) in models() {
            let x = x + (model.home_pose() - rcid().home_pose());
            let eom = equation_of_motion(&model, &x, &xd).unwrap();
            let scale = eom.i_e.amax();
            prop_assert!((eom.i_e - eom.i_e.transpose()).amax() < STRUCTURE_RELATIVE * scale, "{name}");
            prop_assert!(eom.i_e.cholesky().is_some(), "{name}: I_E not positive definite");
            // İ_E by dual numbers on the same model code, then ẋᵀ(İ_E − 2V_E)ẋ = 0.
                        let xdual = Vector6::from_fn(|k, _| Dual64::new(x[k], xd[k]));
            let i_dot = equation_of_motion(&model, &xdual, &xd.map(Dual64::from)).unwrap().i_e.map(|e| e.eps);
            let q = xd.dot(&((i_dot - eom.v_e * 2.0) * xd));
            let size = xd.dot(&(i_dot * xd)).abs() + xd.dot(&(eom.v_e * xd)).abs();
            prop_assert!(q.abs() <= STRUCTURE_RELATIVE * size.max(1e-12), "{name}: {q:e} vs {size:e}");
        }
    }
}

#[test]
fn each_actuator_carries_2_943_n_at_the_rcid_home_pose() {
    // rcid-model.md: (0.60 + 0.90 + 0.30) · 9.81 / 6 = 2.943 N.
    let model = rcid();
    let zero = Vector6::zeros();
    let f = forces(&model, &model.home_pose(), &zero, &zero, None);
    for i in 0..6 {
        assert!((f.tau[i] - 2.943).abs() < STATIC_FORCE_TOLERANCE, "actuator {}: {}", i + 1, f.tau[i]);
    }
}

/// A smooth motion through the workspace: sums of sines with exact derivatives.
fn trajectory(home: &Vector6<f64>, t: f64) -> (Vector6<f64>, Vector6<f64>, Vector6<f64>) {
    let amp = Vector6::new(0.006, 0.005, 0.004, 0.15, 0.12, 0.10);
    let freq = Vector6::new(0.5, 0.7, 1.1, 0.9, 1.3, 1.5).map(|f| 2.0 * std::f64::consts::PI * f);
    let phase = Vector6::new(0.0, 1.0, 0.3, 2.0, 0.5, 1.2);
    let mut x = *home;
    let mut xd = Vector6::zeros();
    let mut xdd = Vector6::zeros();
    for k in 0..6 {
        let a = freq[k] * t + phase[k];
        x[k] += amp[k] * a.sin();
        xd[k] = amp[k] * freq[k] * a.cos();
        xdd[k] = -amp[k] * freq[k] * freq[k] * a.sin();
    }
    (x, xd, xdd)
}

/// E = K + U from pardyn::lagrange (body positions only, no model Jacobians), and its exact
/// time derivative along (x, ẋ, ẍ) by a dual number in time.
fn energy_and_rate(model: &Model, x: &Vector6<f64>, xd: &Vector6<f64>, xdd: &Vector6<f64>) -> (f64, f64) {
    let q = Vector6::from_fn(|k, _| Dual64::new(x[k], xd[k]));
    let qd = Vector6::from_fn(|k, _| Dual64::new(xd[k], xdd[k]));
    let e = lagrange::energies(model, &q, &qd).unwrap();
    let total = e.kinetic + e.potential;
    (total.re, total.eps)
}

#[test]
fn power_balance_along_a_smooth_trajectory() {
    for (name, model) in models() {
        let home = model.home_pose();
        let w = Vector6::new(2.0, -1.0, 3.0, 0.05, -0.02, 0.04);
        for wrench in [None, Some(&w)] {
            let mut worst = 0.0f64;
            for step in 0..=200 {
                let t = step as f64 * 0.01;
                let (x, xd, xdd) = trajectory(&home, t);
                let f = forces(&model, &x, &xd, &xdd, wrench);
                let ws = equation_of_motion(&model, &x, &xd).unwrap();
                let actuator_power = f.tau.dot(&ws.rates.l_dot);
                let wrench_power = wrench.map_or(0.0, |w| w.dot(&(ws.pose.t() * xd)));
                let (_, de_dt) = energy_and_rate(&model, &x, &xd, &xdd);
                let scale = actuator_power.abs().max(wrench_power.abs()).max(de_dt.abs()).max(1e-6);
                let d = (actuator_power + wrench_power - de_dt).abs() / scale;
                worst = worst.max(d);
            }
            assert!(worst < POWER_RELATIVE, "{name}: power balance off by {worst:e} (relative)");
        }
    }
}

#[test]
fn work_of_the_actuators_equals_the_energy_change() {
    // The integral form of the power balance, over 2 s: ∫ τ·l̇ dt = E(2 s) − E(0).
    for (name, model) in models() {
        let home = model.home_pose();
        let n = 4000;
        let dt = 2.0 / n as f64;
        let power = |t: f64| {
            let (x, xd, xdd) = trajectory(&home, t);
            let mut ws = Workspace::new(&model);
            let f = *inverse_dynamics(&model, &mut ws, &x, &xd, &xdd, None).unwrap();
            f.tau.dot(&ws.rates.l_dot)
        };
        let mut work = power(0.0) + power(2.0);
        for k in 1..n {
            work += power(k as f64 * dt) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        work *= dt / 3.0;
        let e = |t: f64| {
            let (x, xd, xdd) = trajectory(&home, t);
            energy_and_rate(&model, &x, &xd, &xdd).0
        };
        let de = e(2.0) - e(0.0);
        assert!((work - de).abs() < WORK_ENERGY_TOLERANCE, "{name}: work {work} J vs energy change {de} J");
    }
}

#[test]
fn non_finite_inputs_are_errors_not_nan() {
    let model = rcid();
    let mut ws = Workspace::new(&model);
    let x = model.home_pose();
    let zero = Vector6::zeros();
    let mut bad = zero;
    bad[2] = f64::INFINITY;
    for (xd, xdd, w) in [(bad, zero, None), (zero, bad, None), (zero, zero, Some(bad))] {
        let r = inverse_dynamics(&model, &mut ws, &x, &xd, &xdd, w.as_ref());
        assert!(matches!(r, Err(pardyn::Error::NonFinite { .. })), "{r:?}");
    }
    let r = forward_dynamics(&model, &mut ws, &x, &zero, &bad, None);
    assert!(matches!(r, Err(pardyn::Error::NonFinite { field: "actuator forces", .. })));
}

/// The bar for the fast path against the matrix form: 1e-12 relative. Both are exact;
/// they differ by the order of their floating-point operations only (< 1e-13 observed).
const FAST_RELATIVE: f64 = 1e-12;

proptest! {
    #![proptest_config(seeded(128))]

    #[test]
    fn fast_path_equals_the_matrix_form((x, xd, xdd) in state(rcid().home_pose()), w in wrench()) {
        for (name, model) in models() {
            let x = x + (model.home_pose() - rcid().home_pose());
            for wrench in [None, Some(&w)] {
                let f = forces(&model, &x, &xd, &xdd, wrench);
                let fast = pardyn::inverse_dynamics_fast(&model, &x, &xd, &xdd, wrench).unwrap();
                let d = rel_diff(fast.as_slice(), f.tau.as_slice(), 0.0);
                prop_assert!(d < FAST_RELATIVE, "{name}: tau {fast} vs {} ({d:e})", f.tau);
                let mut ws = Workspace::new(&model);
                let acc = forward_dynamics(&model, &mut ws, &x, &xd, &f.tau, wrench).unwrap();
                let acc_fast = pardyn::forward_dynamics_fast(&model, &x, &xd, &f.tau, wrench).unwrap();
                let d = rel_diff(acc_fast.as_slice(), acc.as_slice(), 0.0);
                prop_assert!(d < FAST_RELATIVE, "{name}: xdd {acc_fast} vs {acc} ({d:e})");
            }
        }
    }
}

/// The breakdown and the fast path refuse the same poses: tilting the RCID (strokes widened so
/// that only the kinematics can refuse) through its platform singularity near θ = −61.9°, found
/// where det J_C changes sign, both accept and refuse the same of 2 001 poses 1e-10 rad apart
/// across it, with the same error; forward dynamics refuses the same poses.
#[test]
fn breakdown_and_fast_path_refuse_the_same_poses_near_a_singularity() {
    let model = Model::from_toml("[geometry]\nstroke = [-1.0, 1.0]\nhome_height = 0.13").unwrap();
    let home = model.home_pose();
    let pose = |theta: f64| Vector6::new(home[0], home[1], home[2], 0.0, theta, 0.0);
    let det = |theta: f64| {
        pardyn::PoseKinematics::new_ignoring_stroke(&model, &pose(theta)).map(|pk| pk.j_c.determinant())
    };
    let (mut a, mut b) = (-1.075, -1.085);
    assert!(det(a).unwrap() * det(b).unwrap() < 0.0, "det J_C changes sign between {a} and {b}");
    while (a - b).abs() > 1e-13 {
        let m = 0.5 * (a + b);
        match det(m) {
            Ok(d) if d * det(a).unwrap() > 0.0 => a = m,
            _ => b = m,
        }
    }
    let zero = Vector6::zeros();
    let mut ws = Workspace::new(&model);
    let mut refused = 0;
    for k in -1000..=1000 {
        let x = pose(a + 1e-10 * k as f64);
        let fast = pardyn::inverse_dynamics_fast(&model, &x, &zero, &zero, None);
        let breakdown = inverse_dynamics(&model, &mut ws, &x, &zero, &zero, None).map(|f| f.tau);
        assert_eq!(fast.is_ok(), breakdown.is_ok(), "theta = {}: {fast:?} against {breakdown:?}", x[4]);
        if let (Err(e), Err(f)) = (&fast, &breakdown) {
            assert!(matches!(e, pardyn::Error::PlatformSingular { .. }), "{e}");
            assert_eq!(e.to_string(), f.to_string());
            refused += 1;
        }
        // Forward dynamics (which the workspace form calls) refuses where inverse dynamics does.
        let forward = pardyn::forward_dynamics_fast(&model, &x, &zero, &zero, None);
        assert_eq!(forward.is_ok(), fast.is_ok(), "theta = {}: {forward:?} against {fast:?}", x[4]);
        if let (Err(e), Err(f)) = (&forward, &fast) {
            assert_eq!(e.to_string(), f.to_string());
        }
    }
    assert!(refused > 0 && refused < 2001, "the sweep crosses the singularity: {refused} refused");
}
