//! Profiling driver (not part of the docs): runs the fast inverse dynamics many times.
use pardyn::effort::sample_states;
use pardyn::{Model, inverse_dynamics_fast};
fn main() {
    let model = Model::rcid();
    let states = sample_states(&model, 64);
    let mut s = 0.0;
    for k in 0..2_000_000 {
        let (x, xd, xdd) = &states[k % 64];
        s += inverse_dynamics_fast(&model, std::hint::black_box(x), xd, xdd, None).unwrap()[0];
    }
    println!("{s}");
}
