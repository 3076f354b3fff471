//! Writes the example trajectory `examples/trajectory.csv` (to standard output):
//! 2 s at 100 Hz on the RCID, the platform centre on a circle of 8 mm radius at 0.5 Hz while it
//! bobs ±4 mm and tilts, with exact velocities and accelerations.
//!
//! `cargo run --example make_trajectory > examples/trajectory.csv`

use std::f64::consts::PI;

use pardyn::Model;
use pardyn::number::shortest;

fn main() {
    let z0 = Model::rcid().home_pose()[2];
    // Each coordinate is offset + a sin(w t + p): (offset, amplitude, angular frequency, phase).
    let terms: [(f64, f64, f64, f64); 6] = [
        (0.0, 0.008, PI, PI / 2.0),                   // x: circle, cos
        (0.0, 0.008, PI, 0.0),                        // y: circle, sin
        (z0, 0.004, 2.0 * PI, 0.0),                   // z: bob
        (0.0, 10f64.to_radians(), PI, 0.0),           // psi
        (0.0, 8f64.to_radians(), 2.0 * PI, 0.0),      // theta
        (0.0, 8f64.to_radians(), 2.0 * PI, PI / 2.0), // phi
    ];
    let names = ["x", "y", "z", "psi", "theta", "phi"];
    let mut header = vec!["t".to_string()];
    for prefix in ["", "d", "dd"] {
        header.extend(names.iter().map(|n| format!("{prefix}{n}")));
    }
    println!("{}", header.join(","));
    for k in 0..=200 {
        let t = k as f64 * 0.01;
        let mut row = vec![shortest(t)];
        for order in 0..3 {
            for &(offset, a, w, p) in &terms {
                let phase = w * t + p;
                let v = match order {
                    0 => offset + a * phase.sin(),
                    1 => a * w * phase.cos(),
                    _ => -a * w * w * phase.sin(),
                };
                row.push(shortest(v + 0.0)); // + 0.0 writes −0 as 0
            }
        }
        println!("{}", row.join(","));
    }
}
