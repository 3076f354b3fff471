//! Timing of the kinematics and dynamics (criterion). `cargo bench --bench dynamics`; the figures
//! and the machine are recorded in BENCHMARKS.md.
//!
//! The fixture (model, workspace, 64 states of the workspace) is built outside the timed loops;
//! each iteration evaluates the next state of the set, so branch predictors and caches see a
//! realistic mix rather than one repeated input.

use std::hint::black_box;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector6;
use pardyn::dynamics::batch::inverse_dynamics_batch;
use pardyn::dynamics::paper;
use pardyn::effort::sample_states;
use pardyn::kinematics::{PoseKinematics, forward_kinematics};
use pardyn::lagrange::koditschek;
use pardyn::simulate::{State, rk4_step};
use pardyn::{
    Model, Workspace, forward_dynamics_fast, inverse_dynamics, inverse_dynamics_fast, inverse_kinematics,
};

const N: usize = 64;

fn single_calls(c: &mut Criterion) {
    let model = Model::rcid();
    let states = sample_states(&model, N);
    let taus: Vec<Vector6<f64>> =
        states.iter().map(|(x, xd, xdd)| inverse_dynamics_fast(&model, x, xd, xdd, None).unwrap()).collect();
    let ls: Vec<Vector6<f64>> =
        states.iter().map(|(x, _, _)| inverse_kinematics(&model, x).unwrap()).collect();
    let mut g = c.benchmark_group("rcid");
    let mut k = 0usize;
    let mut next = move || {
        k = (k + 1) % N;
        k
    };
    g.bench_function("inverse_kinematics", |b| {
        b.iter(|| inverse_kinematics(&model, black_box(&states[next()].0)).unwrap())
    });
    g.bench_function("forward_kinematics", |b| {
        b.iter(|| forward_kinematics(&model, black_box(&ls[next()])).unwrap())
    });
    g.bench_function("jacobian_j_e (pose kinematics)", |b| {
        b.iter(|| PoseKinematics::new(&model, black_box(&states[next()].0)).unwrap().j_e())
    });
    let mut ws = Workspace::new(&model);
    g.bench_function("inverse_dynamics_breakdown", |b| {
        b.iter(|| {
            let (x, xd, xdd) = &states[next()];
            inverse_dynamics(&model, &mut ws, black_box(x), black_box(xd), black_box(xdd), None).unwrap().tau
        })
    });
    g.bench_function("inverse_dynamics_matrix_form", |b| {
        b.iter(|| {
            let (x, xd, xdd) = &states[next()];
            paper::inverse_dynamics(&model, black_box(x), black_box(xd), black_box(xdd), None).unwrap()
        })
    });
    g.bench_function("inverse_dynamics_lagrange_koditschek", |b| {
        b.iter(|| {
            let (x, xd, xdd) = &states[next()];
            koditschek::inverse_dynamics(&model, black_box(x), black_box(xd), black_box(xdd), None).unwrap()
        })
    });
    g.bench_function("forward_dynamics_matrix_form", |b| {
        b.iter(|| {
            let i = next();
            let (x, xd, _) = &states[i];
            paper::forward_dynamics(&model, black_box(x), black_box(xd), black_box(&taus[i]), None).unwrap()
        })
    });
    g.finish();
}

/// The fast calls on the `[geometry]` RCID and every preset of the family (issue 8's targets:
/// inverse dynamics ≤ 0.6 µs, forward dynamics ≤ 1.2 µs, an RK4 step ≤ 5 µs).
fn family(c: &mut Criterion) {
    let mut models = vec![("rcid [geometry]".to_string(), Model::rcid())];
    for (name, _) in pardyn::model::PRESETS {
        models.push((name.to_string(), Model::preset(name).unwrap()));
    }
    for (name, model) in models {
        let states = sample_states(&model, N);
        let taus: Vec<Vector6<f64>> = states
            .iter()
            .map(|(x, xd, xdd)| inverse_dynamics_fast(&model, x, xd, xdd, None).unwrap())
            .collect();
        let mut g = c.benchmark_group(format!("{name} ({})", model.kind().name()));
        let mut k = 0usize;
        let mut next = move || {
            k = (k + 1) % N;
            k
        };
        g.bench_function("inverse_dynamics_fast", |b| {
            b.iter(|| {
                let (x, xd, xdd) = &states[next()];
                inverse_dynamics_fast(&model, black_box(x), black_box(xd), black_box(xdd), None).unwrap()
            })
        });
        g.bench_function("forward_dynamics_fast", |b| {
            b.iter(|| {
                let i = next();
                let (x, xd, _) = &states[i];
                forward_dynamics_fast(&model, black_box(x), black_box(xd), black_box(&taus[i]), None).unwrap()
            })
        });
        g.bench_function("rk4_step_1ms", |b| {
            b.iter(|| {
                let i = next();
                let (x, xd, _) = &states[i];
                let s = State { x: *x, x_dot: *xd };
                rk4_step(&model, black_box(&s), black_box(&taus[i]), None, 1e-3).unwrap()
            })
        });
        g.finish();
    }
}

fn batch(c: &mut Criterion) {
    let model = Model::rcid();
    let states = sample_states(&model, 4096);
    let mut g = c.benchmark_group("batch_inverse_dynamics_fast");
    g.throughput(Throughput::Elements(states.len() as u64));
    for threads in [1, std::thread::available_parallelism().map_or(1, |n| n.get())] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        g.bench_function(format!("{threads}_threads"), |b| {
            b.iter_batched_ref(
                || vec![Vector6::zeros(); states.len()],
                |out| pool.install(|| inverse_dynamics_batch(&model, &states, out).unwrap()),
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

/// All assembly modes of Dietmaier's 6-6 platform (40 real) and of a preset at home, and one
/// constant-orientation workspace map.
fn analysis(c: &mut Criterion) {
    use pardyn::analysis::{Criteria, workspace};
    use pardyn::kinematics::assembly::{self, SixSix};
    let dietmaier = SixSix::dietmaier();
    assembly::start_solution_count();
    let mut g = c.benchmark_group("analysis");
    g.sample_size(10);
    g.bench_function("assembly_modes_dietmaier", |b| b.iter(|| assembly::six_six(black_box(&dietmaier))));
    let gs = Model::preset("gough-stewart").unwrap();
    let q = pardyn::inverse_kinematics(&gs, &gs.home_pose()).unwrap();
    g.bench_function("assembly_modes_gough_stewart_home", |b| {
        b.iter(|| assembly::assembly_modes(&gs, black_box(&q)).unwrap())
    });
    let home = gs.home_pose();
    let o = [nalgebra::Vector3::new(home[3], home[4], home[5])];
    let grid = workspace::auto_grid(&gs, &o, &Criteria::default(), 0.05, workspace::MAX_GRID_CELLS).unwrap();
    g.bench_function(format!("workspace_map_gough_stewart_{}_cells", grid.len()), |b| {
        b.iter(|| workspace::map(&gs, black_box(&grid), &o, &Criteria::default()).unwrap())
    });
    g.finish();
}

criterion_group!(benches, single_calls, family, batch, analysis);
criterion_main!(benches);
