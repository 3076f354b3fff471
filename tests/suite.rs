//! The integration tests, one test binary: each file of `tests/` is a module here (the files keep
//! their names, and `cargo test NAME` filters by module path, `cargo test cli_logs::`). One
//! binary instead of one per file: the shared helpers (`common`) are compiled and the whole
//! library linked once, not thirty times. Kept apart, each its own binary: `control.rs` and
//! `plant.rs` (control loops whose timing the other tests' load would disturb), `no_alloc.rs` (a
//! counting global allocator) and `view_browser.rs` (run by `.ci/run` with `--ignored`).

mod common;

mod analysis;
mod arrow;
mod assembly;
mod branches;
mod cli;
mod cli_analysis;
mod cli_family;
mod cli_forces;
mod cli_identify;
mod cli_logs;
mod core_hostile;
mod drive;
mod dynamics;
mod effort;
mod examples;
mod family;
mod family_checks;
mod friction;
mod hardening;
mod identification;
mod identify_proof;
mod kinematics;
mod lagrange_vs_momentum;
mod leg_spin;
mod model;
mod op_counts;
mod protocol;
mod robustness;
mod simulate;
mod simulation_record;
mod survivors;
mod view;
