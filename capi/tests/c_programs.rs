//! The C ABI from real C and C++: the examples and the error-path program are compiled by the
//! system's `cc` and `c++` against `libpardyn_c.a` and `include/`, run on trajectories of every
//! leg type, and their output compared with the library's own calls: the same doubles, bit for
//! bit, where the C side only passes values through; within [`RATE_TOLERANCE`] where it
//! computes (J_E ẋ against the legs' own rates). Under valgrind's memcheck too, when valgrind is
//! installed: no invalid access and no leak.

use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::Vector6;
use pardyn::kinematics::{ForwardKinematicsOptions, forward_kinematics_from};
use pardyn::trajectory::{Trajectory, sampled, workspace_tour};
use pardyn::{Model, dynamics, inverse_dynamics_fast, inverse_kinematics};

/// J_E ẋ summed in C++ against the leg's rate of the fast path (eq. 21 leg by leg): the same
/// quantity by two routes, equal to rounding of a six-term sum (relative to the largest rate).
const RATE_TOLERANCE: f64 = 1e-12;

/// The compilers' warnings are errors: the header must compile cleanly in strict C and C++.
const C_FLAGS: &[&str] = &["-std=c11", "-O1", "-Wall", "-Wextra", "-Werror", "-pedantic"];
const CXX_FLAGS: &[&str] = &["-std=c++17", "-O1", "-Wall", "-Wextra", "-Werror", "-pedantic"];

/// target/<profile>.
fn profile_dir() -> PathBuf {
    deps_dir().parent().expect("target/<profile>/deps").to_path_buf()
}

/// target/<profile>/deps, where cargo builds libpardyn_c.a for this test (it copies it up to
/// target/<profile> only for a build of the library itself, so the copy there may be stale).
fn deps_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test's path");
    exe.parent().expect("target/<profile>/deps/<test>").to_path_buf()
}

fn crate_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A folder of this test's own, emptied.
fn scratch(name: &str) -> PathBuf {
    let dir = profile_dir().join("capi-tests").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// Compiles `source` with `compiler` against the static library into `out`.
fn compile(compiler: &str, flags: &[&str], source: &Path, out: &Path) {
    let lib = deps_dir().join("libpardyn_c.a");
    assert!(lib.exists(), "{} was not built", lib.display());
    let status = Command::new(compiler)
        .args(flags)
        .arg("-I")
        .arg(crate_dir().join("include"))
        .arg(source)
        .arg(&lib)
        .args(["-lm", "-lpthread", "-ldl", "-o"])
        .arg(out)
        .status()
        .unwrap_or_else(|e| panic!("cannot run {compiler}: {e}"));
    assert!(status.success(), "{compiler} failed on {}", source.display());
}

fn has_valgrind() -> bool {
    Command::new("valgrind").arg("--version").output().is_ok_and(|o| o.status.success())
}

/// Runs the program (under memcheck with `valgrind`), asserting success; its standard output.
fn run(program: &Path, args: &[&str], valgrind: bool) -> String {
    let mut command = if valgrind {
        let mut c = Command::new("valgrind");
        c.args([
            "--quiet",
            "--error-exitcode=99",
            "--leak-check=full",
            "--show-leak-kinds=all",
            "--errors-for-leak-kinds=all",
        ])
        .arg(program);
        c
    } else {
        Command::new(program)
    };
    let out = command.args(args).output().expect("run the program");
    assert!(
        out.status.success(),
        "{} {args:?}{} failed ({}):\n{}",
        program.display(),
        if valgrind { " under valgrind" } else { "" },
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    if valgrind {
        assert!(out.stderr.is_empty(), "valgrind reported:\n{}", String::from_utf8_lossy(&out.stderr));
    }
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// The workspace tour of a model sampled at 50 Hz, in pardyn's trajectory columns.
fn tour_file(model: &Model, path: &Path) -> Vec<(f64, [Vector6<f64>; 3])> {
    let tour = workspace_tour(model, 0.5);
    assert!(tour.duration() > 1.0);
    let rows: Vec<_> = sampled(&tour, 50.0).map(|(t, s)| (t, [s.x, s.x_dot, s.x_ddot])).collect();
    let mut text =
        String::from("t,x,y,z,psi,theta,phi,dx,dy,dz,dpsi,dtheta,dphi,ddx,ddy,ddz,ddpsi,ddtheta,ddphi\n");
    for (t, vs) in &rows {
        text += &t.to_string();
        for v in vs {
            for e in v.iter() {
                text += &format!(",{e}");
            }
        }
        text.push('\n');
    }
    std::fs::write(path, text).expect("write the trajectory");
    rows
}

/// The CSV output: its header and rows of numbers.
fn parse(out: &str) -> (String, Vec<Vec<f64>>) {
    let mut lines = out.lines();
    let header = lines.next().expect("a header").to_string();
    let rows = lines.map(|l| l.split(',').map(|f| f.parse().expect("a number")).collect()).collect();
    (header, rows)
}

fn vector(row: &[f64], from: usize) -> Vector6<f64> {
    Vector6::from_column_slice(&row[from..from + 6])
}

const PRESETS: [&str; 4] = ["rcid", "hexaglide", "gough-stewart", "servo-hexapod"];

#[test]
fn the_c_example_writes_the_librarys_inverse_dynamics() {
    let dir = scratch("inverse_dynamics");
    let program = dir.join("inverse_dynamics");
    compile("cc", C_FLAGS, &crate_dir().join("examples/inverse_dynamics.c"), &program);
    let valgrind = has_valgrind();
    for (k, preset) in PRESETS.into_iter().enumerate() {
        let model = Model::preset(preset).unwrap();
        let path = dir.join(format!("{preset}.csv"));
        let rows = tour_file(&model, &path);
        // memcheck on two of the types, to keep the test's time down.
        let out =
            run(&program, &[&format!("preset:{preset}"), path.to_str().unwrap()], valgrind && k % 2 == 0);
        let (header, written) = parse(&out);
        assert_eq!(header, "t,tau1,tau2,tau3,tau4,tau5,tau6,l1,l2,l3,l4,l5,l6");
        assert_eq!(written.len(), rows.len(), "{preset}: every row");
        for ((t, [x, x_dot, x_ddot]), w) in rows.iter().zip(&written) {
            assert_eq!(w[0], *t);
            let tau = inverse_dynamics_fast(&model, x, x_dot, x_ddot, None).unwrap();
            let q = inverse_kinematics(&model, x).unwrap();
            assert_eq!(vector(w, 1), tau, "{preset} at t = {t}: tau");
            assert_eq!(vector(w, 7), q, "{preset} at t = {t}: q");
        }
    }
}

#[test]
fn the_cpp_example_round_trips_through_the_wrapper() {
    let dir = scratch("round_trip");
    let program = dir.join("round_trip");
    compile("c++", CXX_FLAGS, &crate_dir().join("examples/round_trip.cpp"), &program);
    let valgrind = has_valgrind();
    let options = ForwardKinematicsOptions::default();
    for (k, preset) in PRESETS.into_iter().enumerate() {
        let model = Model::preset(preset).unwrap();
        let path = dir.join(format!("{preset}.csv"));
        let rows = tour_file(&model, &path);
        let out =
            run(&program, &[&format!("preset:{preset}"), path.to_str().unwrap()], valgrind && k % 2 == 1);
        let (header, written) = parse(&out);
        assert!(header.starts_with("t,x,y,z,psi,theta,phi,dl1,"), "{header}");
        assert_eq!(written.len(), rows.len(), "{preset}: every row");
        let mut guess = model.home_pose();
        for ((t, [x, x_dot, x_ddot]), w) in rows.iter().zip(&written) {
            let q = inverse_kinematics(&model, x).unwrap();
            let x_fk = forward_kinematics_from(&model, &q, &guess, &options).unwrap();
            guess = x_fk;
            assert_eq!(vector(w, 1), x_fk, "{preset} at t = {t}: forward kinematics");
            let (tau, motion) =
                dynamics::fast::inverse_dynamics_with_motion(&model, x, x_dot, x_ddot, None, f64::INFINITY)
                    .unwrap();
            let scale = motion.q_dot.amax().max(f64::MIN_POSITIVE);
            let rate_error = (vector(w, 7) - motion.q_dot).amax() / scale;
            assert!(rate_error <= RATE_TOLERANCE, "{preset} at t = {t}: J_E xdot off by {rate_error:e}");
            let acc = pardyn::forward_dynamics_fast(&model, x, x_dot, &tau, None).unwrap();
            assert_eq!(vector(w, 13), acc, "{preset} at t = {t}: forward dynamics");
            // Computed torque with the state on the reference: the inverse dynamics of the
            // reference under the measured (zero) wrench.
            let ct = inverse_dynamics_fast(&model, x, x_dot, x_ddot, Some(&Vector6::zeros())).unwrap();
            assert_eq!(vector(w, 19), ct, "{preset} at t = {t}: the computed-torque step");
        }
    }
}

#[test]
fn errors_reach_c_with_their_status_and_message() {
    let dir = scratch("errors");
    let program = dir.join("errors");
    compile("cc", C_FLAGS, &crate_dir().join("tests/c/errors.c"), &program);
    let broken = dir.join("broken.toml");
    let text = pardyn::model::preset_text("rcid").expect("the RCID preset");
    let first = text.find("link_length = 0.09798").expect("leg 1's link length");
    let text = format!("{}link_length = -0.09798{}", &text[..first], &text[first + 21..]);
    std::fs::write(&broken, text).unwrap();
    let missing = dir.join("no-such-model.toml");
    run(&program, &[broken.to_str().unwrap(), missing.to_str().unwrap()], has_valgrind());
}
