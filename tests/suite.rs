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
mod trajectory_table;
mod view;

/// With `autotests = false` a new file in `tests/` runs only where it is named: every `*.rs` there
/// is a module of this file or a `[[test]]` of Cargo.toml, so none is left out unseen.
#[test]
fn every_test_file_is_run() {
    let root = env!("CARGO_MANIFEST_DIR");
    let suite = std::fs::read_to_string(format!("{root}/tests/suite.rs")).unwrap();
    let manifest = std::fs::read_to_string(format!("{root}/Cargo.toml")).unwrap();
    let mut files = 0;
    for entry in std::fs::read_dir(format!("{root}/tests")).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        let Some(stem) = name.strip_suffix(".rs") else { continue };
        if stem == "suite" {
            continue;
        }
        files += 1;
        let module = suite.lines().any(|l| l == format!("mod {stem};"));
        let target = manifest.contains(&format!("path = \"tests/{name}\""));
        assert!(
            module ^ target,
            "tests/{name}: a module of tests/suite.rs or a [[test]] of Cargo.toml (one of the two)"
        );
    }
    assert!(files > 30, "{files} test files found");
}
