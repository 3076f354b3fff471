//! Actuator forces of one state, with the share of each body group, and the fast path.
//!
//! `cargo run --example inverse_dynamics`

use nalgebra::Vector6;
use pardyn::{Model, Workspace, inverse_dynamics, inverse_dynamics_fast};

fn main() -> Result<(), pardyn::Error> {
    let model = Model::rcid();
    let mut ws = Workspace::new(&model);
    let x = model.home_pose() + Vector6::new(0.004, -0.002, 0.001, 0.05, -0.04, 0.03);
    let x_dot = Vector6::new(0.05, 0.02, -0.03, 0.4, -0.2, 0.3);
    let x_ddot = Vector6::new(0.8, -0.5, 1.2, 6.0, -4.0, 5.0);
    let f = *inverse_dynamics(&model, &mut ws, &x, &x_dot, &x_ddot, None)?;
    println!("tau (N):            {:.5?}", f.tau.as_slice());
    println!("  platform:         {:.5?}", f.platform.as_slice());
    for (name, share) in model.mechanism().groups().iter().zip(&f.legs) {
        println!("  {:<17} {:.5?}", format!("{name}:"), share.as_slice());
    }
    println!("  gravity:          {:.5?}", f.gravity.as_slice());
    let fast = inverse_dynamics_fast(&model, &x, &x_dot, &x_ddot, None)?;
    println!("fast path agrees to {:.1e} N", (fast - f.tau).amax());
    assert!((fast - f.tau).amax() < 1e-12);
    Ok(())
}
