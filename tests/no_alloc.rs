//! The hot paths allocate nothing: a counting global allocator (per thread, so the test
//! harness's own threads do not interfere) watches them.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use nalgebra::Vector6;
use pardyn::dynamics::fast::{forward_dynamics_checked, inverse_dynamics_with_motion, twist_space_inertia};
use pardyn::dynamics::gravity_forces;
use pardyn::effort::sample_states;
use pardyn::kinematics::{
    ForwardKinematicsOptions, PoseKinematics, RateKinematics, forward_kinematics, forward_kinematics_from,
};
use pardyn::simulate::{State, rk4_step};
use pardyn::{
    Model, Workspace, forward_dynamics, forward_dynamics_fast, inverse_dynamics, inverse_dynamics_fast,
    inverse_kinematics,
};
use pardyn_core::control::{self as law, Tick};

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

struct Counting;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn hot_paths_do_not_allocate() {
    let mut models = vec![Model::rcid()];
    for (name, _) in pardyn::model::PRESETS {
        models.push(Model::preset(name).unwrap());
    }
    for model in &models {
        hot_paths_of(model);
    }
}

fn hot_paths_of(model: &Model) {
    let model = model.clone();
    let states = sample_states(&model, 32);
    let taus: Vec<Vector6<f64>> =
        states.iter().map(|(x, xd, xdd)| inverse_dynamics_fast(&model, x, xd, xdd, None).unwrap()).collect();
    let wrench = Vector6::new(1.0, -2.0, 3.0, 0.1, 0.0, -0.1);
    let mut ws = Workspace::new(&model);
    let mut sink = 0.0;
    let n = allocations_in(|| {
        for ((x, xd, xdd), tau) in states.iter().zip(&taus) {
            sink += inverse_dynamics_fast(&model, x, xd, xdd, Some(&wrench)).unwrap()[0];
            sink += forward_dynamics_fast(&model, x, xd, tau, None).unwrap()[0];
            sink += inverse_dynamics(&model, &mut ws, x, xd, xdd, Some(&wrench)).unwrap().tau[0];
            sink += forward_dynamics(&model, &mut ws, x, xd, tau, None).unwrap()[0];
            sink += rk4_step(&model, &State { x: *x, x_dot: *xd }, tau, None, 1e-3).unwrap().x[0];
            let pk = PoseKinematics::new(&model, x).unwrap();
            sink += forward_kinematics(&model, &pk.l).unwrap()[0];
            // Every other entry point of the core.
            sink += inverse_kinematics(&model, x).unwrap()[0];
            sink += RateKinematics::new(&model, &pk, xd).unwrap().b_v_p[0];
            let options = ForwardKinematicsOptions::default();
            sink += forward_kinematics_from(&model, &pk.l, &model.home_pose(), &options).unwrap()[0];
            sink += gravity_forces(&model, &pk)[0] + twist_space_inertia(&model, &pk)[(0, 0)];
            sink += inverse_dynamics_with_motion(&model, x, xd, xdd, None, 1e3).unwrap().1.q_dot[0];
            sink += forward_dynamics_checked(&model, x, xd, tau, Some(&wrench), 1e3).unwrap()[0];
            // One step of each control law, about the state's own pose as the reference.
            let tick = Tick {
                x,
                x_dot: xd,
                x_ref: x,
                x_dot_ref: xd,
                x_ddot_ref: xdd,
                wrench: &wrench,
                kinematics: None,
            };
            let gains = Vector6::repeat(100.0);
            sink += law::feedforward(&model, &tick).unwrap()[0];
            sink += law::computed_torque(&model, &gains, &gains, &tick).unwrap()[0];
            sink += law::actuator_pd(&model, 3000.0, 60.0, &tick).unwrap()[0];
            sink += law::impedance(&model, &gains, &gains, &gains, &tick).unwrap()[0];
        }
    });
    assert!(sink.is_finite());
    assert_eq!(n, 0, "{n} heap allocations on the hot paths");
    // The errors of the hot path (a pose out of reach or stroke) do not allocate either.
    let mut far = model.home_pose();
    far[0] += 10.0 * model.mechanism().characteristic_length;
    let zero = Vector6::zeros();
    let n = allocations_in(|| {
        assert!(inverse_dynamics_fast(&model, &far, &zero, &zero, None).is_err());
    });
    assert_eq!(n, 0);
}

/// The control loop's cycle with every controller, the protocol's encoding and decoding, and the
/// safe action: no allocation once the loop is built (the plant that feeds it runs outside).
#[test]
fn the_control_loop_cycle_does_not_allocate() {
    use pardyn::control_loop::{ControlLoop, LoopSettings, Reason};
    use pardyn::plant::Plant;
    use pardyn::protocol::{self, Key, MAX_PACKET, Message};
    use pardyn::simulate::{ControllerKind, Gains, build_controller};
    use pardyn::trajectory::Circle;

    let key = Key::new(b"a shared key of 32 bytes, random").unwrap();
    for name in ["rcid", "gough-stewart", "servo-hexapod"] {
        let model = Model::preset(name).unwrap();
        let [radius, _] = pardyn::task_space::task_workspace(&model);
        for kind in ControllerKind::ALL {
            let controller = build_controller(&model, kind, &Gains::default()).unwrap();
            let home = model.home_pose();
            let circle =
                Circle { centre: home, radius: 0.5 * radius, frequency: 0.5, duration: 1.0, ramp: 0.2 };
            let settings = LoopSettings::for_model(&model);
            let mut lp = ControlLoop::new(model.clone(), controller, Box::new(circle), settings);
            let mut plant = Plant::new(model.clone());
            let mut buf = [0u8; MAX_PACKET];
            for k in 0..300 {
                let t = k as f64 * 1e-3;
                let state = plant.robot_state().unwrap();
                let mut sent = None;
                let n = allocations_in(|| {
                    let len = protocol::encode(&Message::RobotState(state), k, 0, Some(&key), &mut buf);
                    let (_, m) = protocol::decode(&buf[..len], Some(&key)).unwrap();
                    let Message::RobotState(s) = m else { panic!() };
                    lp.receive(s, t);
                    if k == 250 {
                        lp.stop(Reason::Stop);
                    }
                    let c = lp.cycle(t);
                    let command = c.command.unwrap();
                    sent = Some(command);
                    let len = protocol::encode(&Message::Command(command), k, 0, Some(&key), &mut buf);
                    let _ = protocol::decode(&buf[..len], Some(&key)).unwrap();
                    // The watchdog's path: no state for 0.1 s.
                    if k == 299 {
                        std::hint::black_box(lp.cycle(t + 0.1));
                    }
                });
                assert_eq!(n, 0, "{name} {}: cycle {k} allocated {n} times", kind.name());
                if k == 249 {
                    assert_eq!(lp.state(), pardyn::protocol::LoopState::Running, "{name} {}", kind.name());
                }
                plant.command(sent.unwrap());
                plant.advance(1e-3, 2).unwrap();
            }
            assert_eq!(lp.reason(), Reason::Stop, "{name} {}", kind.name());
        }
    }
}

/// The streaming loop: setpoints decoded and taken (one beyond the strokes refused), the
/// smoother's step and check, and the setpoint watchdog's fault: no allocation once built.
#[test]
fn the_streaming_loop_cycle_does_not_allocate() {
    use pardyn::control_loop::{ControlLoop, LoopSettings, Reason};
    use pardyn::plant::Plant;
    use pardyn::protocol::{self, MAX_PACKET, Message, Setpoint};
    use pardyn::setpoint::SmoothingLimits;
    use pardyn::simulate::{ControllerKind, Gains, build_controller};

    let model = Model::preset("gough-stewart").unwrap();
    let controller = build_controller(&model, ControllerKind::ComputedTorque, &Gains::default()).unwrap();
    let settings = LoopSettings::for_model(&model);
    let mut lp =
        ControlLoop::streaming(model.clone(), controller, &SmoothingLimits::default(), 1e-3, settings)
            .unwrap();
    let mut plant = Plant::new(model.clone());
    let home = model.home_pose();
    let mut buf = [0u8; MAX_PACKET];
    for k in 0..400u32 {
        let t = f64::from(k) * 1e-3;
        let state = plant.robot_state().unwrap();
        let mut sent = None;
        let n = allocations_in(|| {
            lp.receive(state, t);
            if k % 20 == 0 && k < 300 {
                // Jumps of 2 cm each time; one far above the strokes.
                let mut x: [f64; 6] = home.into();
                x[2] += if k == 100 { 1.0 } else { 0.02 * f64::from(k / 100) };
                let sp = Setpoint {
                    x,
                    x_dot: [0.0; 6],
                    x_ddot: [0.0; 6],
                    rates_valid: false,
                    accelerations_valid: false,
                };
                let len = protocol::encode(&Message::Setpoint(sp), k, 0, None, &mut buf);
                let Ok((_, Message::Setpoint(sp))) = protocol::decode(&buf[..len], None) else { panic!() };
                lp.receive_setpoint(&sp, t);
            }
            sent = lp.cycle(t).command;
        });
        assert_eq!(n, 0, "streaming cycle {k} allocated {n} times");
        plant.command(sent.unwrap());
        plant.advance(1e-3, 2).unwrap();
    }
    assert_eq!(lp.setpoints_rejected(), 1);
    // The last setpoint came at 0.28 s: the watchdog of 0.25 s tripped at 0.53 s, after the run.
    assert_eq!(lp.state(), pardyn::protocol::LoopState::Running);
    let state = plant.robot_state().unwrap();
    let n = allocations_in(|| {
        lp.receive(state, 0.6);
        std::hint::black_box(lp.cycle(0.6));
    });
    assert_eq!((n, lp.reason()), (0, Reason::SetpointWatchdog));
}
