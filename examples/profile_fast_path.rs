//! Profiling driver: runs one call N times over 64 workspace states, for `perf` or for counting
//! instructions with valgrind (the difference between two N gives instructions per call, a
//! figure that, unlike time, does not depend on the load of the machine):
//!
//! `cargo run --release --example profile_fast_path -- inverse 100000 [PRESET]`
//! `valgrind --tool=callgrind target/release/examples/profile_fast_path inverse 10000 gough-stewart`
//!
//! Without a preset the model is the built-in RCID (`[geometry]`); a name ending in `.toml` is a
//! model file.

use std::hint::black_box;

use nalgebra::Vector6;
use pardyn::effort::sample_states;
use pardyn::simulate::{State, rk4_step};
use pardyn::{Model, forward_dynamics_fast, inverse_dynamics_fast};

fn main() {
    let mut args = std::env::args().skip(1);
    let call = args.next().unwrap_or_else(|| "inverse".into());
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1_000_000);
    let model = match args.next() {
        Some(name) => {
            let model = if name.ends_with(".toml") {
                std::fs::read_to_string(&name)
                    .map_err(|e| pardyn::Error::ModelFile(format!("{name}: {e}")))
                    .and_then(|text| Model::from_toml(&text))
            } else {
                Model::preset(&name)
            };
            model.unwrap_or_else(|e| {
                eprintln!("{e}");
                std::process::exit(2)
            })
        }
        None => Model::rcid(),
    };
    let states = sample_states(&model, 64);
    let taus: Vec<Vector6<f64>> =
        states.iter().map(|(x, xd, xdd)| inverse_dynamics_fast(&model, x, xd, xdd, None).unwrap()).collect();
    let mut sum = 0.0;
    for k in 0..n {
        let (x, xd, xdd) = &states[k % 64];
        sum += match call.as_str() {
            "inverse" => inverse_dynamics_fast(&model, black_box(x), xd, xdd, None).unwrap()[0],
            "forward" => forward_dynamics_fast(&model, black_box(x), xd, &taus[k % 64], None).unwrap()[0],
            "rk4" => {
                rk4_step(&model, &State { x: *black_box(x), x_dot: *xd }, &taus[k % 64], None, 1e-3)
                    .unwrap()
                    .x[0]
            }
            other => {
                eprintln!("unknown call {other}: inverse, forward or rk4");
                std::process::exit(2);
            }
        };
    }
    println!("{sum}");
}
