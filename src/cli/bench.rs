//! `pardyn bench`: times the main calls on this machine and prints ns per call (a quick look;
//! the reference figures come from `cargo bench --bench dynamics`, recorded in BENCHMARKS.md).

use std::hint::black_box;
use std::io::Write;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use nalgebra::Vector6;

use pardyn::dynamics::batch::inverse_dynamics_batch;
use pardyn::dynamics::paper;
use pardyn::effort::sample_states;
use pardyn::kinematics::{PoseKinematics, forward_kinematics};
use pardyn::lagrange::koditschek;
use pardyn::simulate::{State, rk4_step};
use pardyn::{Workspace, forward_dynamics_fast, inverse_dynamics, inverse_dynamics_fast, inverse_kinematics};

use super::OutputArg;

/// Arguments of `pardyn bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    #[command(flatten)]
    io: OutputArg,
    /// Seconds to spend on each measurement (split into 5 rounds; the median round is reported).
    #[arg(long, default_value_t = 0.5)]
    seconds: f64,
}

/// Median ns per call of `f` over 5 rounds of about `seconds / 5` each (at least one call each).
fn time_per_call(seconds: f64, mut f: impl FnMut(usize)) -> f64 {
    // Calibrate: double the calls until a batch takes a tenth of a round.
    let round = seconds / 5.0;
    let mut calls = 1usize;
    let per_call = loop {
        let t = Instant::now();
        for i in 0..calls {
            f(i);
        }
        let elapsed = t.elapsed().as_secs_f64();
        if elapsed > round / 10.0 || calls >= 1 << 28 {
            break elapsed / calls as f64;
        }
        calls *= 2;
    };
    let per_round = ((round / per_call.max(1e-12)) as usize).max(1);
    let mut rounds: Vec<f64> = (0..5)
        .map(|_| {
            let t = Instant::now();
            for i in 0..per_round {
                f(i);
            }
            t.elapsed().as_nanos() as f64 / per_round as f64
        })
        .collect();
    rounds.sort_by(f64::total_cmp);
    rounds[2]
}

/// Runs the subcommand.
pub fn run(args: &BenchArgs) -> Result<()> {
    if !(args.seconds.is_finite() && args.seconds > 0.0) {
        anyhow::bail!("--seconds must be a positive number, got {}", args.seconds);
    }
    let model = args.io.model()?;
    let states = sample_states(&model, 64);
    let taus: Vec<Vector6<f64>> = states
        .iter()
        .map(|(x, xd, xdd)| inverse_dynamics_fast(&model, x, xd, xdd, None))
        .collect::<Result<_, _>>()?;
    let ls: Vec<Vector6<f64>> =
        states.iter().map(|(x, _, _)| inverse_kinematics(&model, x)).collect::<Result<_, _>>()?;
    let s = args.seconds;
    let pick = |i: usize| i % states.len();
    let mut ws = Workspace::new(&model);
    let mut rows: Vec<(&str, f64)> = vec![
        (
            "inverse kinematics",
            time_per_call(s, |i| _ = black_box(inverse_kinematics(&model, &states[pick(i)].0))),
        ),
        (
            "forward kinematics (Newton, from home)",
            time_per_call(s, |i| _ = black_box(forward_kinematics(&model, &ls[pick(i)]))),
        ),
        (
            "pose kinematics (IK, J_C, J_E, checks)",
            time_per_call(s, |i| _ = black_box(PoseKinematics::new(&model, &states[pick(i)].0))),
        ),
    ];
    rows.push((
        "inverse dynamics, fast path",
        time_per_call(s, |i| {
            let (x, xd, xdd) = &states[pick(i)];
            _ = black_box(inverse_dynamics_fast(&model, x, xd, xdd, None));
        }),
    ));
    rows.push((
        "inverse dynamics with the breakdown by body group",
        time_per_call(s, |i| {
            let (x, xd, xdd) = &states[pick(i)];
            _ = black_box(inverse_dynamics(&model, &mut ws, x, xd, xdd, None).map(|f| f.tau));
        }),
    ));
    // The paper's matrix form and the Lagrange baseline of its Table 2 exist for 6-PUS.
    let pus = model.kind() == pardyn::LegKind::Pus;
    if pus {
        rows.push((
            "inverse dynamics, the paper's matrix form",
            time_per_call(s, |i| {
                let (x, xd, xdd) = &states[pick(i)];
                _ = black_box(paper::inverse_dynamics(&model, x, xd, xdd, None));
            }),
        ));
        rows.push((
            "inverse dynamics, Lagrange (Koditschek) baseline",
            time_per_call(s, |i| {
                let (x, xd, xdd) = &states[pick(i)];
                _ = black_box(koditschek::inverse_dynamics(&model, x, xd, xdd, None));
            }),
        ));
    }
    rows.push((
        "forward dynamics, fast path",
        time_per_call(s, |i| {
            let (x, xd, _) = &states[pick(i)];
            _ = black_box(forward_dynamics_fast(&model, x, xd, &taus[pick(i)], None));
        }),
    ));
    if pus {
        rows.push((
            "forward dynamics, the paper's matrix form",
            time_per_call(s, |i| {
                let (x, xd, _) = &states[pick(i)];
                _ = black_box(paper::forward_dynamics(&model, x, xd, &taus[pick(i)], None));
            }),
        ));
    }
    rows.push((
        "RK4 step (fast forward dynamics x 4)",
        time_per_call(s, |i| {
            let (x, xd, _) = &states[pick(i)];
            _ = black_box(rk4_step(&model, &State { x: *x, x_dot: *xd }, &taus[pick(i)], None, 1e-3));
        }),
    ));

    let mut out = Vec::<u8>::new();
    writeln!(
        out,
        "pardyn bench ({}): ns per call, median of 5 rounds, {} states of the task workspace",
        model.kind().name(),
        states.len()
    )?;
    writeln!(out, "| call | ns |\n|---|---:|")?;
    for (name, ns) in &rows {
        writeln!(out, "| {name} | {ns:.0} |")?;
    }
    let batch = sample_states(&model, 4096);
    let mut buf = vec![Vector6::zeros(); batch.len()];
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut per_thread = Vec::new();
    for threads in [1, cores] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
        let ns = time_per_call(s, |_| {
            pool.install(|| _ = black_box(inverse_dynamics_batch(&model, &batch, &mut buf)));
        }) / batch.len() as f64;
        per_thread.push((threads, 1e9 / ns));
    }
    writeln!(out, "\nbatch inverse dynamics (fast path, {} states per call):", batch.len())?;
    for (threads, rate) in &per_thread {
        writeln!(out, "  {threads} thread(s): {:.2} million states/s", rate / 1e6)?;
    }
    if let [(_, one), (_, all)] = per_thread[..] {
        writeln!(out, "  speed-up on {cores} cores: {:.2}x", all / one)?;
    }
    args.io.write(|sink| Ok(sink.write_all(&out)?))
}
