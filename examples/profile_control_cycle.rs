//! Profiling driver for the control loop's cycle (`ControlLoop::cycle`: the pose by forward
//! kinematics from the previous cycle's, the checks, the reference, the controller and the
//! limits), fed by the ideal plant in the same process at 1 kHz along a circle of half the task
//! workspace's radius. For counting the cycle's instructions with valgrind, only inside it:
//!
//! `valgrind --tool=callgrind --toggle-collect='*ControlLoop*cycle*' \
//!   target/release/examples/profile_control_cycle 2000 gough-stewart computed-torque`
//!
//! (`… 2000 gough-stewart feedforward position` for position mode).
//!
//! (the difference between two numbers of cycles, divided by their difference, is the cost of
//! one; the plant's own integration is outside the toggle).

use std::hint::black_box;

use pardyn::Model;
use pardyn::control_loop::{ControlLoop, LoopSettings};
use pardyn::plant::Plant;
use pardyn::simulate::{ControllerKind, Gains, build_controller};
use pardyn::trajectory::Circle;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(2000);
    let preset = args.next().unwrap_or_else(|| "gough-stewart".into());
    let kind = args.next().unwrap_or_else(|| "computed-torque".into());
    let model = Model::preset(&preset).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let Some(kind) = ControllerKind::from_name(&kind) else {
        eprintln!("no controller {kind}");
        std::process::exit(2)
    };
    let controller = build_controller(&model, kind, &Gains::default()).expect("controller");
    let [radius, _] = pardyn::task_space::task_workspace(&model);
    let circle =
        Circle { centre: model.home_pose(), radius: 0.5 * radius, frequency: 0.5, duration: 1e3, ramp: 0.2 };
    let period = 1e-3;
    let mut settings = LoopSettings::for_model(&model);
    // A fourth argument `position`: position mode (with the feedforward controller).
    settings.position_mode = args.next().as_deref() == Some("position");
    let mut lp = ControlLoop::new(model.clone(), controller, Box::new(circle), settings);
    let mut plant = Plant::new(model);
    for k in 0..n {
        let t = k as f64 * period;
        lp.receive(plant.robot_state().expect("plant state"), t);
        let c = black_box(lp.cycle(t));
        if let Some(command) = c.command {
            plant.command(command);
        }
        plant.advance(period, 1).expect("plant step");
    }
    eprintln!("{n} cycles, the loop {:?}", lp.state());
}
