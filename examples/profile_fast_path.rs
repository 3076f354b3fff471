//! Profiling driver: runs one call N times over 64 workspace states, for `perf` or for counting
//! instructions with valgrind (the difference between two N gives instructions per call, a
//! figure that, unlike time, does not depend on the load of the machine):
//!
//! `cargo run --release --example profile_fast_path -- inverse 100000 [PRESET]`
//! (calls: `inverse`, `forward`, `rk4`, and `inverse-wrench`, `forward-wrench` with an external
//! wrench on the platform; `states` prints the sampled states as the CSV below and exits)
//! `valgrind --tool=callgrind target/release/examples/profile_fast_path inverse 10000 gough-stewart`
//!
//! Without a preset the model is the built-in RCID (`[geometry]`); a name ending in `.toml` is a
//! model file. A fourth argument, a CSV file with the columns x, y, z, psi, theta, phi, their
//! rates dx … dphi, accelerations ddx … ddphi and the forces tau1 … tau6, replaces the 64
//! sampled states (`benches/engines/compare.py` gives pardyn and MuJoCo the same states so).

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
    let (states, taus): (Vec<_>, Vec<_>) = match args.next() {
        Some(file) => read_states(&file).into_iter().unzip(),
        None => sample_states(&model, 64)
            .into_iter()
            .map(|(x, xd, xdd)| ((x, xd, xdd), inverse_dynamics_fast(&model, &x, &xd, &xdd, None).unwrap()))
            .unzip(),
    };
    if call == "states" {
        // The sampled states and their forces as the CSV that a fourth argument reads, every
        // number in its shortest round-trip form (so that a run from the file makes exactly the
        // calls a run from the sampling does, without the sampling's cost under valgrind).
        println!("{}", columns().join(","));
        for ((x, xd, xdd), tau) in states.iter().zip(&taus) {
            let row: Vec<String> =
                [x, xd, xdd, tau].iter().flat_map(|v| v.iter().map(|c| format!("{c:?}"))).collect();
            println!("{}", row.join(","));
        }
        return;
    }
    let count = states.len();
    // An external wrench on the platform for the calls that take one (`inverse-wrench`,
    // `forward-wrench`): a tenth of the platform's weight, sideways, and a small moment.
    let wrench = Vector6::new(0.1 * model.platform().mass * 9.81, 0.0, 0.0, 0.0, 0.0, 0.01);
    // The call chosen once, before the loop: the loop's own cost is an index and an indirect call.
    let run: Call = match call.as_str() {
        "inverse" => |m, x, xd, xdd, _, _| inverse_dynamics_fast(m, x, xd, xdd, None).unwrap()[0],
        "forward" => |m, x, xd, _, tau, _| forward_dynamics_fast(m, x, xd, tau, None).unwrap()[0],
        "rk4" => {
            |m, x, xd, _, tau, _| rk4_step(m, &State { x: *x, x_dot: *xd }, tau, None, 1e-3).unwrap().x[0]
        }
        "inverse-wrench" => |m, x, xd, xdd, _, w| inverse_dynamics_fast(m, x, xd, xdd, Some(w)).unwrap()[0],
        "forward-wrench" => |m, x, xd, _, tau, w| forward_dynamics_fast(m, x, xd, tau, Some(w)).unwrap()[0],
        other => {
            eprintln!("unknown call {other}: inverse, forward, rk4, inverse-wrench or forward-wrench");
            std::process::exit(2);
        }
    };
    let mut sum = 0.0;
    // The state's index wraps by a comparison, not a division (a few instructions fewer per call).
    let mut k = 0;
    for _ in 0..n {
        k = if k + 1 == count { 0 } else { k + 1 };
        let (x, xd, xdd) = &states[k];
        sum += run(&model, black_box(x), xd, xdd, &taus[k], &wrench);
    }
    println!("{sum}");
}

/// One profiled call: (model, x, ẋ, ẍ, τ, wrench) ↦ a component of its result.
type Call = fn(&Model, &Vector6<f64>, &Vector6<f64>, &Vector6<f64>, &Vector6<f64>, &Vector6<f64>) -> f64;

/// A state (x, ẋ, ẍ).
type StateRow = (Vector6<f64>, Vector6<f64>, Vector6<f64>);

/// The columns of a states file: x … phi, their rates dx … dphi, accelerations ddx … ddphi,
/// and the forces tau1 … tau6.
fn columns() -> Vec<String> {
    let pose = ["x", "y", "z", "psi", "theta", "phi"];
    [pose.map(String::from), pose.map(|c| format!("d{c}")), pose.map(|c| format!("dd{c}"))]
        .concat()
        .into_iter()
        .chain((1..=6).map(|i| format!("tau{i}")))
        .collect()
}

/// The states and forces of a CSV file with the columns named in the module's note.
fn read_states(file: &str) -> Vec<(StateRow, Vector6<f64>)> {
    let fail = |e: &dyn std::fmt::Display| -> ! {
        eprintln!("{file}: {e}");
        std::process::exit(2)
    };
    let mut reader = csv::Reader::from_path(file).unwrap_or_else(|e| fail(&e));
    let header = reader.headers().unwrap_or_else(|e| fail(&e)).clone();
    let index: Vec<usize> = columns()
        .iter()
        .map(|n| header.iter().position(|h| h == n).unwrap_or_else(|| fail(&format!("no column {n}"))))
        .collect();
    let rows: Vec<_> = reader
        .records()
        .map(|r| {
            let r = r.unwrap_or_else(|e| fail(&e));
            let v: Vec<f64> = index.iter().map(|&i| r[i].parse().unwrap_or_else(|e| fail(&e))).collect();
            let six = |k: usize| Vector6::from_column_slice(&v[6 * k..6 * k + 6]);
            ((six(0), six(1), six(2)), six(3))
        })
        .collect();
    if rows.is_empty() {
        fail(&"no states");
    }
    rows
}
