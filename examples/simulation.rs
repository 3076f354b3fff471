//! A simulation: computed-torque control along a circle, from an initial error of 2 mm.
//!
//! `cargo run --example simulation`

use nalgebra::Vector6;
use pardyn::Model;
use pardyn::simulate::{ComputedTorque, Config, FreeSpace, Integrator, State, simulate};
use pardyn::trajectory::{Circle, Trajectory};

fn main() {
    let model = Model::rcid();
    let circle = Circle { centre: model.home_pose(), radius: 0.01, frequency: 0.5, duration: 3.0, ramp: 0.5 };
    let mut controller =
        ComputedTorque { model: model.clone(), kp: Vector6::repeat(400.0), kd: Vector6::repeat(40.0) };
    let start = circle.sample(0.0);
    let mut x0 = start.x;
    x0[2] += 0.002;
    let config = Config {
        duration: circle.duration(),
        control_period: 1e-3,
        integrator: Integrator::Rk4 { step: 2.5e-4 },
        force_limit: Some(20.0),
    };
    let out = simulate(
        &model,
        &circle,
        &mut controller,
        &FreeSpace,
        State { x: x0, x_dot: start.x_dot },
        &config,
        &mut |_| {},
    );
    assert!(out.stop.is_none(), "{:?}", out.stop);
    for r in out.records.iter().step_by(500) {
        let e = (r.state.x - r.reference.x).fixed_rows::<3>(0).norm();
        println!("t = {:.1} s  position error {:.4} mm  tau1 = {:.3} N", r.t, e * 1e3, r.tau[0]);
    }
    let last = out.records.last().expect("records");
    assert!((last.state.x - last.reference.x).amax() < 1e-5);
}
