//! Inverse and forward kinematics of the RCID: a pose to actuator positions and back.
//!
//! `cargo run --example ik_fk`

use nalgebra::Vector6;
use pardyn::{Model, forward_kinematics, inverse_kinematics};

fn main() -> Result<(), pardyn::Error> {
    let model = Model::rcid();
    // 5 mm along x, 3 mm up, and 8° about z from the home pose.
    let x = model.home_pose() + Vector6::new(0.005, 0.0, 0.003, 8f64.to_radians(), 0.0, 0.0);
    let l = inverse_kinematics(&model, &x)?;
    println!("actuator positions (mm): {:.4?}", (l * 1e3).as_slice());
    let back = forward_kinematics(&model, &l)?;
    println!("forward kinematics recovers the pose to {:.1e}", (back - x).amax());
    assert!((back - x).amax() < 1e-10);
    // An unreachable pose is an error that names the leg.
    let far = Vector6::new(0.06, 0.0, 0.11, 0.0, 0.0, 0.0);
    println!("{}", inverse_kinematics(&model, &far).unwrap_err());
    Ok(())
}
