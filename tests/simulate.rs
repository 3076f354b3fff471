//! Simulation: conservation, open-loop replay, closed-loop convergence, impedance contact, stops.

use super::common;

use common::*;
use nalgebra::{Vector3, Vector6};
use pardyn::model::ModelSpec;
use pardyn::simulate::{
    ComputedTorque, Config, Controller, Feedforward, FreeSpace, Impedance, Integrator, Measurement, State,
    Stop, Tolerances, Wall, simulate,
};
use pardyn::trajectory::{Circle, Trajectory, Waypoints, check_reachable, workspace_tour};
use pardyn::{Error, Model, lagrange};

struct Zero;
impl Controller for Zero {
    fn name(&self) -> &'static str {
        "zero"
    }
    fn control(&mut self, _: &Measurement) -> pardyn::Result<Vector6<f64>> {
        Ok(Vector6::zeros())
    }
}

fn weightless(spec: ModelSpec) -> Model {
    Model::from_spec(&spec).unwrap().with_gravity(Vector3::zeros()).unwrap()
}

fn energy(model: &Model, s: &State) -> f64 {
    let e = lagrange::energies(model, &s.x, &s.x_dot).unwrap();
    e.kinetic + e.potential
}

fn hold(x: Vector6<f64>, duration: f64) -> Waypoints {
    Waypoints::new(vec![(0.0, x), (duration, x)]).unwrap()
}

/// Energy drift with τ = 0 and no gravity over 0.2 s from a coasting state (kinetic energy
/// ~1e-3 J). RK4 at 0.1 ms has a local error ~ (ω h)⁵ with ω ≲ 50 rad/s: drift ≲ 1e-9 relative
/// (2e-12 observed); Dopri5 at rtol 1e-10 keeps it at its tolerance (≲ 1e-10 observed).
const RK4_ENERGY_DRIFT: f64 = 1e-9;
const DOPRI_ENERGY_DRIFT: f64 = 1e-8;

#[test]
fn free_motion_without_gravity_conserves_energy() {
    for (name, spec) in [("rcid", ModelSpec::default()), ("other", other_spec())] {
        let model = weightless(spec);
        let x0 = model.home_pose() + Vector6::new(0.002, -0.001, 0.001, 0.05, -0.03, 0.02);
        let start = State { x: x0, x_dot: Vector6::new(0.02, 0.01, -0.015, 0.3, -0.2, 0.25) };
        let e0 = energy(&model, &start);
        for (integrator, bound) in [
            (Integrator::Rk4 { step: 1e-4 }, RK4_ENERGY_DRIFT),
            (Integrator::Dopri5(Tolerances { relative: 1e-10, absolute: 1e-13 }), DOPRI_ENERGY_DRIFT),
        ] {
            let cfg = Config { duration: 0.2, control_period: 1e-3, integrator, force_limit: None };
            let out = simulate(&model, &hold(x0, 0.2), &mut Zero, &FreeSpace, start, &cfg, &mut |_| {});
            assert!(out.stop.is_none(), "{name}: {:?}", out.stop);
            let drift =
                out.records.iter().map(|r| (energy(&model, &r.state) - e0).abs() / e0).fold(0.0, f64::max);
            assert!(drift < bound, "{name} {integrator:?}: relative energy drift {drift:e}");
            // The platform really moved.
            assert!((out.records.last().unwrap().state.x - x0).amax() > 1e-3);
        }
    }
}

/// Forces replayed open loop from the inverse dynamics track the trajectory over a 0.2 s horizon,
/// limited by the zero-order hold only: its error is first order in the hold period and the
/// instability amplifies it by about e^{0.2/0.08} ≈ 12. Observed: 2.4e-6 m at a 0.1 ms hold on
/// the RCID. The bound is set from that at 0.1 ms, and halving the hold must halve the error.
const REPLAY_POSITION_TOLERANCE: f64 = 5e-6;

fn replay_error(model: &Model, hold_period: f64) -> f64 {
    let circle =
        Circle { centre: model.home_pose(), radius: 0.008, frequency: 1.0, duration: 0.4, ramp: 0.1 };
    let s0 = circle.sample(0.0);
    let cfg = Config {
        duration: 0.2,
        control_period: hold_period,
        integrator: Integrator::Rk4 { step: hold_period },
        force_limit: None,
    };
    let mut ff = Feedforward { model: model.clone() };
    let out =
        simulate(model, &circle, &mut ff, &FreeSpace, State { x: s0.x, x_dot: s0.x_dot }, &cfg, &mut |_| {});
    assert!(out.stop.is_none());
    let end = out.records.last().unwrap();
    assert!((end.reference.x - s0.x).amax() > 1e-3, "the circle moved the platform");
    out.records.iter().map(|r| (r.state.x - r.reference.x).fixed_rows::<3>(0).amax()).fold(0.0, f64::max)
}

#[test]
fn replayed_inverse_dynamics_forces_follow_the_trajectory() {
    for (name, model) in models() {
        let coarse = replay_error(&model, 1e-4);
        assert!(coarse < REPLAY_POSITION_TOLERANCE, "{name}: open-loop replay error {coarse:e} m");
        let fine = replay_error(&model, 5e-5);
        let order = coarse / fine;
        assert!(
            (1.7..2.3).contains(&order),
            "{name}: error ratio {order} for half the hold (first order expected)"
        );
    }
}

/// With the exact model every coordinate's error obeys ë + 2ω ė + ω² e = 0, so from e(0) = e₀,
/// ė(0) = 0: e(t) = e₀ (1 + ωt) e^{−ωt}. The zero-order hold at 1 kHz perturbs this by
/// ~ ωΔt/2 = 1 % of the initial error at most.
const CT_ANALYTIC_TOLERANCE: f64 = 0.02;

#[test]
fn computed_torque_converges_like_the_linear_closed_loop() {
    let model = rcid();
    let omega = 20.0;
    let e0 = Vector6::new(0.002, -0.0015, 0.001, 0.02, -0.015, 0.01);
    let target = model.home_pose();
    let mut ct = ComputedTorque {
        model: model.clone(),
        kp: Vector6::repeat(omega * omega),
        kd: Vector6::repeat(2.0 * omega),
    };
    let cfg = Config {
        duration: 0.6,
        control_period: 1e-3,
        integrator: Integrator::Rk4 { step: 2.5e-4 },
        force_limit: None,
    };
    let start = State { x: target + e0, x_dot: Vector6::zeros() };
    let out = simulate(&model, &hold(target, 0.6), &mut ct, &FreeSpace, start, &cfg, &mut |_| {});
    assert!(out.stop.is_none(), "{:?}", out.stop);
    for r in out.records.iter().step_by(50) {
        let expected = e0 * ((1.0 + omega * r.t) * (-omega * r.t).exp());
        let err = r.state.x - target;
        let d = (err - expected).amax() / e0.amax();
        assert!(d < CT_ANALYTIC_TOLERANCE, "t = {}: error {err} vs {expected}", r.t);
    }
    let last = out.records.last().unwrap();
    assert!((last.state.x - target).amax() < 1e-3 * e0.amax());
}

/// Steady contact force against a wall of stiffness k_w with the impedance stiffness K_d and a
/// commanded penetration p: K_d (p − δ) = k_w δ, so F = k_w K_d p / (k_w + K_d). After 1.5 s
/// (time constants ≤ 0.1 s) the transient has decayed below 0.1 %; 0.5 % bounds the rest
/// (the hold and the wall's damping of the last oscillation); < 1e-4 observed.
const IMPEDANCE_FORCE_RELATIVE: f64 = 5e-3;

#[test]
fn impedance_control_reaches_the_expected_contact_force() {
    for (name, model) in models() {
        let home = model.home_pose();
        // A ceiling 3 mm above the platform centre at home, pushing down on contact.
        let wall = Wall {
            point: Vector3::new(0.0, 0.0, home[2] + 0.003),
            normal: Vector3::new(0.0, 0.0, -1.0),
            stiffness: 2.0e4,
            damping: 20.0,
        };
        let (k_d, p) = (1500.0, 0.002);
        let mut commanded = home;
        commanded[2] += 0.003 + p;
        let mut imp = Impedance {
            model: model.clone(),
            mass: Vector6::new(2.0, 2.0, 2.0, 0.01, 0.01, 0.01),
            damping: Vector6::new(80.0, 80.0, 110.0, 0.5, 0.5, 0.5),
            stiffness: Vector6::new(k_d, k_d, k_d, 10.0, 10.0, 10.0),
        };
        let cfg = Config {
            duration: 1.5,
            control_period: 1e-3,
            integrator: Integrator::Rk4 { step: 2.5e-4 },
            force_limit: None,
        };
        let out = simulate(
            &model,
            &hold(commanded, 1.5),
            &mut imp,
            &wall,
            State { x: home, x_dot: Vector6::zeros() },
            &cfg,
            &mut |_| {},
        );
        assert!(out.stop.is_none(), "{name}: {:?}", out.stop);
        let expected = wall.stiffness * k_d * p / (wall.stiffness + k_d);
        let force = -out.records.last().unwrap().wrench[2];
        assert!(
            (force - expected).abs() < IMPEDANCE_FORCE_RELATIVE * expected,
            "{name}: {force} N vs {expected} N"
        );
    }
}

#[test]
fn an_end_stop_stops_the_run_and_keeps_what_was_computed() {
    // No forces under gravity: the platform falls until an actuator reaches l = 0.
    let model = rcid();
    let cfg = Config {
        duration: 2.0,
        control_period: 1e-3,
        integrator: Integrator::Rk4 { step: 1e-3 },
        force_limit: None,
    };
    let start = State { x: model.home_pose(), x_dot: Vector6::zeros() };
    let out =
        simulate(&model, &hold(model.home_pose(), 2.0), &mut Zero, &FreeSpace, start, &cfg, &mut |_| {});
    match &out.stop {
        Some(Stop::Plant { time, error: Error::OutsideStroke { leg, .. } }) => {
            assert!((1..=6).contains(leg));
            // Free fall over 35 mm takes about sqrt(2 · 0.035 / 9.81) ≈ 85 ms (the links add inertia).
            assert!(*time > 0.05 && *time < 0.5, "stopped at {time}");
            assert!(out.records.len() > 50 && out.records.last().unwrap().t <= *time);
        }
        other => panic!("expected an end-stop, got {other:?}"),
    }
}

/// A computed-torque controller (kp 400, kd 40) holding the pose `x` from rest for `duration`,
/// RK4 at 1 ms, under the actuator force limit `limit`.
fn hold_under(
    model: &Model,
    x: Vector6<f64>,
    duration: f64,
    limit: Option<f64>,
) -> pardyn::simulate::Outcome {
    let mut ct =
        ComputedTorque { model: model.clone(), kp: Vector6::repeat(400.0), kd: Vector6::repeat(40.0) };
    let cfg = Config {
        duration,
        control_period: 1e-3,
        integrator: Integrator::Rk4 { step: 1e-3 },
        force_limit: limit,
    };
    let start = State { x, x_dot: Vector6::zeros() };
    simulate(model, &hold(x, duration), &mut ct, &FreeSpace, start, &cfg, &mut |_| {})
}

#[test]
fn a_saturated_actuator_stops_the_run() {
    let model = rcid();
    let out = hold_under(&model, model.home_pose(), 0.5, Some(1.0));
    // Holding the platform needs 2.943 N per actuator, above the 1 N limit.
    match out.stop {
        Some(Stop::Saturation { time, force, limit, .. }) => {
            assert_eq!(time, 0.0);
            assert!((force - 2.943).abs() < 1e-9 && limit == 1.0);
        }
        other => panic!("{other:?}"),
    }
}

/// Off centre the six actuators hold different forces: a limit between the largest and the
/// next stops the run naming the one actuator over it (legs numbered from 1), with its force.
#[test]
fn a_saturation_names_the_actuator_over_its_limit() {
    let model = rcid();
    let mut x = model.home_pose();
    x[0] += 0.004;
    x[1] -= 0.003;
    x[3] += 0.03;
    x[4] += 0.05;
    let run = |limit: Option<f64>| hold_under(&model, x, 0.01, limit);
    let free = run(None);
    assert!(free.stop.is_none(), "{:?}", free.stop);
    let tau = free.records[0].tau.abs();
    let mut order: Vec<usize> = (0..6).collect();
    order.sort_by(|&a, &b| tau[b].total_cmp(&tau[a]));
    let (first, second) = (order[0], order[1]);
    assert!(tau[first] > 1.01 * tau[second], "distinct forces off centre: {tau}");
    let limit = (tau[first] + tau[second]) / 2.0;
    match run(Some(limit)).stop {
        Some(Stop::Saturation { time, actuator, force, limit: l }) => {
            assert_eq!((time, actuator, l), (0.0, first + 1, limit));
            assert_eq!(force.abs(), tau[first]);
        }
        other => panic!("{other:?}"),
    }
}

/// A force beyond the limit pulling is a saturation as one pushing is: an open-loop command of
/// −5 N on actuator 3 (the others holding 2 N, within it) against a 4 N limit stops the run at
/// once, naming actuator 3 and its −5 N.
#[test]
fn a_saturation_pulling_stops_the_run_as_one_pushing() {
    use pardyn::simulate::ForceTable;
    let model = rcid();
    let mut tau = Vector6::repeat(2.0);
    tau[2] = -5.0;
    let mut table = ForceTable::new(vec![0.0, 1.0], vec![tau, tau]).unwrap();
    let cfg = Config {
        duration: 0.01,
        control_period: 1e-3,
        integrator: Integrator::Rk4 { step: 1e-3 },
        force_limit: Some(4.0),
    };
    let start = State { x: model.home_pose(), x_dot: Vector6::zeros() };
    let hold_home = hold(model.home_pose(), 0.01);
    match simulate(&model, &hold_home, &mut table, &FreeSpace, start, &cfg, &mut |_| {}).stop {
        Some(Stop::Saturation { time, actuator, force, limit }) => {
            assert_eq!((time, actuator, force, limit), (0.0, 3, -5.0, 4.0));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_trajectory_outside_the_workspace_is_rejected_with_its_time_and_leg() {
    let model = rcid();
    assert!(check_reachable(&model, &workspace_tour(&model, 0.4), 1e-3).is_ok());
    let mut far = model.home_pose();
    far[2] += 0.05;
    let bad = Waypoints::evenly(&[model.home_pose(), far], 1.0).unwrap();
    let e = check_reachable(&model, &bad, 1e-3).unwrap_err();
    assert!(e.time > 0.0 && e.time < 1.0);
    assert!(matches!(e.error, Error::OutsideStroke { .. }), "{e}");
}

/// The trajectories' velocities and accelerations are the derivatives of their poses (central
/// differences with h = 1e-5 s: error ~ h² x''' ≈ 1e-8 relative to the motion's scale).
const TRAJECTORY_FD_RELATIVE: f64 = 1e-6;

/// A Fourier series put through a pose starts there to the rounding of (start − x(0)) + x(0) on
/// poses of order one: a few units of 1e-16.
const FOURIER_START: f64 = 1e-14;

#[test]
fn trajectory_derivatives_are_exact() {
    let model = rcid();
    let home = model.home_pose();
    let trajectories: Vec<Box<dyn Trajectory>> = vec![
        Box::new(workspace_tour(&model, 0.4)),
        Box::new(Circle { centre: home, radius: 0.01, frequency: 0.5, duration: 4.0, ramp: 0.5 }),
        Box::new(pardyn::trajectory::Oscillation {
            centre: home,
            axis: Vector3::new(1.0, 1.0, 0.3),
            amplitude: 15f64.to_radians(),
            frequency: 0.5,
            duration: 4.0,
        }),
        Box::new(pardyn::trajectory::Fourier::through(
            home,
            2.0,
            vec![
                Vector6::new(0.01, -0.02, 0.005, 0.1, 0.05, -0.08),
                Vector6::new(-0.004, 0.01, 0.02, -0.05, 0.1, 0.02),
            ],
            vec![
                Vector6::new(0.02, 0.004, -0.01, -0.03, 0.07, 0.1),
                Vector6::new(0.01, -0.01, 0.006, 0.04, -0.02, 0.06),
            ],
            4.0,
        )),
    ];
    let h = 1e-5;
    // The Fourier series starts where it is put through.
    assert!((trajectories[3].sample(0.0).x - home).amax() <= FOURIER_START);
    for traj in &trajectories {
        // Off the waypoints' knots, where the jerk of a minimum-jerk move jumps.
        for k in 0..200 {
            let t = traj.duration() * (k as f64 + 0.5) / 200.0;
            let (a, b, s) = (traj.sample(t - h), traj.sample(t + h), traj.sample(t));
            let v_fd = (b.x - a.x) / (2.0 * h);
            let a_fd = (b.x_dot - a.x_dot) / (2.0 * h);
            let scale_v = s.x_dot.amax().max(1e-2);
            let scale_a = s.x_ddot.amax().max(1e-1);
            assert!(
                (v_fd - s.x_dot).amax() < TRAJECTORY_FD_RELATIVE * scale_v,
                "t = {t}: {v_fd} vs {}",
                s.x_dot
            );
            assert!(
                (a_fd - s.x_ddot).amax() < TRAJECTORY_FD_RELATIVE * scale_a,
                "t = {t}: {a_fd} vs {}",
                s.x_ddot
            );
        }
    }
}

/// Model mismatch: the plant carries +50 % platform mass and inertia that the controller does not
/// know. Holding a pose, computed torque then settles where its stiffness I_E,c K_p balances the
/// unmodelled weight: e = (I_E,c K_p)⁻¹ (G_plant − G_ctrl) to first order in e (the sag is a few
/// mm, so the prediction is good to a few per cent).
const MISMATCH_SAG_RELATIVE: f64 = 0.05;

#[test]
fn computed_torque_under_payload_mismatch_sags_as_predicted() {
    let model = rcid();
    let plant = model.with_platform_scaled(1.5).unwrap();
    let kp = 400.0;
    let mut ct = ComputedTorque { model: model.clone(), kp: Vector6::repeat(kp), kd: Vector6::repeat(40.0) };
    let target = model.home_pose();
    let cfg = Config {
        duration: 1.5,
        control_period: 1e-3,
        integrator: Integrator::Rk4 { step: 2.5e-4 },
        force_limit: None,
    };
    let out = simulate(
        &plant,
        &hold(target, 1.5),
        &mut ct,
        &FreeSpace,
        State { x: target, x_dot: Vector6::zeros() },
        &cfg,
        &mut |_| {},
    );
    assert!(out.stop.is_none(), "{:?}", out.stop);
    let sag = out.records.last().unwrap().state.x - target;
    let eom_c = pardyn::equation_of_motion(&model, &target, &Vector6::zeros()).unwrap();
    let eom_p = pardyn::equation_of_motion(&plant, &target, &Vector6::zeros()).unwrap();
    let predicted = (eom_c.i_e * kp).try_inverse().unwrap() * (eom_c.g_e - eom_p.g_e);
    assert!(predicted[2] < -1e-3, "the heavier plant sags: {predicted}");
    assert!(
        (sag - predicted).amax() < MISMATCH_SAG_RELATIVE * predicted.amax(),
        "sag {sag} vs predicted {predicted}"
    );
}

/// The law of one tick of `controller` at the measured state (x, ẋ) against the reference
/// (x_r, ẋ_r, 0) under the measured wrench `w`, with no kinematics given.
fn tick_of(
    controller: &mut dyn Controller,
    (x, x_dot): (Vector6<f64>, Vector6<f64>),
    (x_ref, x_dot_ref): (Vector6<f64>, Vector6<f64>),
    w: &Vector6<f64>,
) -> Vector6<f64> {
    let state = State { x, x_dot };
    let reference = pardyn::trajectory::Sample { x: x_ref, x_dot: x_dot_ref, x_ddot: Vector6::zeros() };
    let m = Measurement { t: 0.0, state: &state, reference: &reference, wrench: w, kinematics: None };
    controller.control(&m).unwrap()
}

/// Central-difference step of the pose (m, rad) for the tests' own Jacobians: the truncation
/// error h² q‴/6 is about 1e-13 of q on these legs, rounding 1e-16/h = 1e-10.
const POSE_STEP: f64 = 1e-6;
/// A law's τ against the tests' formula: the central differences' 1e-10, through gains and the
/// inverse dynamics of a heavy platform (forces of 1e2–1e4 N), 1e-8 of the largest.
const LAW_AGREEMENT: f64 = 1e-8;

/// The impedance law's generalized force of a measured moment, Tᵀ w = [F; J_Aᵀ M]: at rest on the
/// reference, ẍ_c = M_d⁻¹ Tᵀ w and τ = ID(x, 0, ẍ_c, w), with J_A (ω = J_A η̇, ω in {B}) at angles
/// where it is far from symmetric: J_A M and J_Aᵀ M differ by a third of the moment.
#[test]
fn impedance_takes_a_measured_moment_through_the_transposed_euler_rate_jacobian() {
    let model = Model::preset("gough-stewart").unwrap();
    let mut x = model.home_pose();
    (x[3], x[4], x[5]) = (0.2, -0.25, 0.15);
    let w = Vector6::new(3.0, -2.0, 1.0, 0.4, -0.7, 0.5);
    let mass = Vector6::new(2.0, 2.5, 3.0, 0.01, 0.02, 0.03);
    let mut imp = Impedance {
        model: model.clone(),
        mass,
        damping: Vector6::repeat(50.0),
        stiffness: Vector6::repeat(1000.0),
    };
    let zero = Vector6::zeros();
    let tau = tick_of(&mut imp, (x, zero), (x, zero), &w);
    // J_A, checked against central differences of R(η) in `kinematics.rs`.
    let j_a = pardyn::kinematics::euler_rate_jacobian(x[3], x[4]);
    let generalized = j_a.tr_mul(&Vector3::new(w[3], w[4], w[5]));
    let acc = Vector6::from_fn(|k, _| if k < 3 { w[k] } else { generalized[k - 3] }).component_div(&mass);
    let expected = pardyn::inverse_dynamics_fast(&model, &x, &zero, &acc, Some(&w)).unwrap();
    assert!((tau - expected).norm() <= LAW_AGREEMENT * expected.norm(), "τ = {tau:?}, expected {expected:?}");
}

/// The actuator PD on every type: τ = K_p (q_r − q) + K_d (q̇_r − q̇) + τ_g(x), with q and q̇ the
/// closed-form inverse kinematics of the test (`ClosedForm::q`, its rate by central differences
/// along ẋ) and τ_g the forces that hold the platform at the measured pose, not the reference's.
#[test]
fn the_actuator_pd_acts_on_the_closed_form_actuator_errors_and_holds_the_measured_pose() {
    for name in ["hexaglide", "gough-stewart", "servo-hexapod"] {
        let model = Model::preset(name).unwrap();
        let closed = ClosedForm::of(&model);
        let home = model.home_pose();
        let ell = model.mechanism().characteristic_length;
        let x = home + Vector6::new(0.02, -0.01, 0.015, 0.03, -0.02, 0.04) * ell;
        let x_ref = home + Vector6::new(-0.01, 0.02, -0.01, -0.02, 0.03, -0.01) * ell;
        let x_dot = Vector6::new(0.05, 0.02, -0.03, 0.1, -0.05, 0.08) * ell;
        let x_dot_ref = Vector6::new(-0.02, 0.04, 0.01, -0.06, 0.02, 0.05) * ell;
        let (kp, kd) = (4000.0, 90.0);
        let mut pd = pardyn::simulate::ActuatorPd { model: model.clone(), kp, kd };
        let tau = tick_of(&mut pd, (x, x_dot), (x_ref, x_dot_ref), &Vector6::zeros());
        let rate = |p: &Vector6<f64>, v: &Vector6<f64>| {
            (closed.q(&(p + v * POSE_STEP)) - closed.q(&(p - v * POSE_STEP))) / (2.0 * POSE_STEP)
        };
        let zero = Vector6::zeros();
        let hold = pardyn::inverse_dynamics_fast(&model, &x, &zero, &zero, None).unwrap();
        let expected = (closed.q(&x_ref) - closed.q(&x)) * kp
            + (rate(&x_ref, &x_dot_ref) - rate(&x, &x_dot)) * kd
            + hold;
        assert!(
            (tau - expected).norm() <= LAW_AGREEMENT * expected.norm(),
            "{name}: τ = {tau:?}, expected {expected:?}"
        );
    }
}

/// The actuator PD's default gains: the RCID's (3,000 N/m, 60 N·s/m), scaled by the ratio of the
/// model's actuator-space inertia at home to the RCID's, each the geometric mean of the extreme
/// eigenvalues of M_q, found here from the inverse dynamics alone: at rest, τ(ẍ) − τ(0) =
/// M_q q̈ with q̈ = J ẍ, J the central differences of the actuator coordinates (pardyn's inverse
/// kinematics, checked in closed form elsewhere), so M_q = [τ(J⁻¹ e_k) − τ(0)]_k.
#[test]
fn the_actuator_pd_defaults_scale_the_rcids_gains_by_the_actuator_inertia() {
    let inertia = |model: &Model| {
        let x = model.home_pose();
        let q = |p: &Vector6<f64>| pardyn::kinematics::PoseKinematics::new(model, p).unwrap().l;
        let j = nalgebra::Matrix6::from_fn(|r, c| {
            let mut e = Vector6::zeros();
            e[c] = POSE_STEP;
            (q(&(x + e)) - q(&(x - e)))[r] / (2.0 * POSE_STEP)
        });
        let j_inv = j.try_inverse().unwrap();
        let zero = Vector6::zeros();
        let rest = pardyn::inverse_dynamics_fast(model, &x, &zero, &zero, None).unwrap();
        let m_q = nalgebra::Matrix6::from_fn(|r, k| {
            let acc = j_inv.column(k).into_owned();
            (pardyn::inverse_dynamics_fast(model, &x, &zero, &acc, None).unwrap() - rest)[r]
        });
        let e = (0.5 * (m_q + m_q.transpose())).symmetric_eigenvalues();
        (e.min() * e.max()).sqrt()
    };
    let rcid = inertia(&Model::rcid());
    for name in ["hexaglide", "gough-stewart", "servo-hexapod"] {
        let model = Model::preset(name).unwrap();
        let scale = inertia(&model) / rcid;
        let (kp, kd) = pardyn::simulate::ActuatorPd::default_gains(&model);
        for (got, rcids) in [(kp, 3000.0), (kd, 60.0)] {
            assert!(
                (got - rcids * scale).abs() <= LAW_AGREEMENT * rcids * scale,
                "{name}: {got} against {} (scale {scale})",
                rcids * scale
            );
        }
    }
}

/// Relative agreement of two evaluations of one law with gains equal up to their rounding (the
/// defaults' products formed in another order): a few ulps through the inverse dynamics.
const SAME_LAW: f64 = 1e-12;

/// The impedance's defaults and given gains per pose coordinate: the RCID's 2 kg, 110 N·s/m and
/// 1,500 N/m scaled by the moving mass, a gain given by name taken along x, y, z and times ℓ²
/// about the axes (kg·m², N·m·s/rad, N·m/rad), each where its name says. The given gains are
/// compared through the law of one tick at a state off the reference in every coordinate, under
/// a measured wrench.
#[test]
fn the_impedance_gains_are_per_coordinate_with_the_angles_times_ell_squared() {
    use pardyn::simulate::{ControllerKind, Gains, build_controller};
    let close = |a: &Vector6<f64>, b: &Vector6<f64>| (a - b).norm() <= SAME_LAW * b.norm();
    for name in ["gough-stewart", "servo-hexapod"] {
        let model = Model::preset(name).unwrap();
        let ell2 = model.mechanism().characteristic_length.powi(2);
        let per = |v: f64| Vector6::new(v, v, v, v * ell2, v * ell2, v * ell2);
        let scale = model.moving_mass() / Model::rcid().moving_mass();
        let d = Impedance::for_model(&model);
        for (got, rcid) in [(d.mass, 2.0), (d.damping, 110.0), (d.stiffness, 1500.0)] {
            assert!(close(&got, &per(rcid * scale)), "{name}: {got:?} against the RCID's {rcid} × {scale}");
        }
        let gains =
            Gains { stiffness: Some(900.0), damping: Some(70.0), mass: Some(3.0), ..Gains::default() };
        let mut given = build_controller(&model, ControllerKind::Impedance, &gains).unwrap();
        let mut expected =
            Impedance { model: model.clone(), mass: per(3.0), damping: per(70.0), stiffness: per(900.0) };
        let home = model.home_pose();
        let ell = model.mechanism().characteristic_length;
        let x = home + Vector6::new(0.01, -0.02, 0.015, 0.03, -0.02, 0.025) * ell;
        let x_dot = Vector6::new(0.05, 0.02, -0.03, 0.1, -0.05, 0.08) * ell;
        // A measured wrench too: without one a factor common to the three gains of a coordinate
        // cancels in M_d⁻¹ (D_d ė + K_d e).
        let w = Vector6::new(1.0, -2.0, 0.5, 0.3, -0.2, 0.4);
        let (a, b) = (
            tick_of(given.as_mut(), (x, x_dot), (home, Vector6::zeros()), &w),
            tick_of(&mut expected, (x, x_dot), (home, Vector6::zeros()), &w),
        );
        assert!(close(&a, &b), "{name}: τ = {a:?} with the gains by name, {b:?} with them in place");
    }
}

/// A force table's times must increase strictly: a repeated one (two forces at one instant) is
/// refused, naming its row.
#[test]
fn a_force_table_refuses_a_repeated_time_naming_its_row() {
    let forces = vec![Vector6::zeros(); 3];
    let err = pardyn::simulate::ForceTable::new(vec![0.0, 0.5, 0.5], forces).unwrap_err();
    assert!(err.contains("row 3") && err.contains("does not increase"), "{err}");
}
