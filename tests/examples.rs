//! The runnable examples of `examples/` run as part of the tests (cargo builds them for
//! `cargo test`; each asserts its own results and exits non-zero on failure).

use std::path::PathBuf;
use std::process::Command;

fn example(name: &str) -> PathBuf {
    // target/<profile>/deps/examples-… → target/<profile>/examples/<name>
    let exe = std::env::current_exe().expect("test binary path");
    let dir = exe.parent().and_then(|d| d.parent()).expect("target profile folder");
    dir.join("examples").join(format!("{name}{}", std::env::consts::EXE_SUFFIX))
}

#[test]
fn the_examples_run() {
    for name in ["ik_fk", "inverse_dynamics", "simulation"] {
        let path = example(name);
        assert!(path.is_file(), "{} not built", path.display());
        let out = Command::new(&path).output().expect("runs");
        assert!(out.status.success(), "{name} failed:\n{}", String::from_utf8_lossy(&out.stderr));
        assert!(!out.stdout.is_empty(), "{name} printed nothing");
    }
}
