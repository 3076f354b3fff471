//! The command line against hostile and careless use, through the real binary: outputs that are
//! special files, symlinks or folders; signals in the middle of long commands; closed output
//! pipes; replaced files' permissions.
#![cfg(unix)]

use std::io::Write;
use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn binary() -> std::path::PathBuf {
    assert_cmd::cargo::cargo_bin("pardyn")
}

fn pardyn(dir: &Path) -> Command {
    let mut c = Command::new(binary());
    c.current_dir(dir);
    c
}

/// The hidden temporaries of outputs left in `dir`.
fn temporaries(dir: &Path) -> Vec<String> {
    let mut out = vec![];
    for entry in walk(dir) {
        let name = entry.file_name().unwrap().to_string_lossy().into_owned();
        if name.contains(".pardyn-") {
            out.push(entry.display().to_string());
        }
    }
    out
}

fn walk(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = vec![];
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        }
        out.push(p);
    }
    out
}

fn mkfifo(path: &Path) {
    assert!(Command::new("mkfifo").arg(path).status().unwrap().success(), "mkfifo");
}

#[test]
fn a_fifo_output_is_written_in_place() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("out.csv");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let status =
        pardyn(dir.path()).args(["trajectory", "--builtin", "hold", "-o", "out.csv"]).status().unwrap();
    assert!(status.success());
    let text = reader.join().unwrap();
    assert!(text.starts_with("t,x,y,z"), "{text}");
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(), "still a FIFO");
    assert!(temporaries(dir.path()).is_empty());
}

#[test]
fn dev_null_as_output_works_and_survives() {
    let dir = tempfile::tempdir().unwrap();
    let status =
        pardyn(dir.path()).args(["trajectory", "--builtin", "hold", "-o", "/dev/null"]).status().unwrap();
    assert!(status.success());
    let m = std::fs::metadata("/dev/null").unwrap();
    assert!(m.file_type().is_char_device(), "/dev/null is still the device");
    // A full device is a write error with a message, exit 1.
    let out =
        pardyn(dir.path()).args(["trajectory", "--builtin", "tour", "-o", "/dev/full"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("No space left"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::metadata("/dev/full").unwrap().file_type().is_char_device());
}

#[test]
fn a_symlinked_output_replaces_its_target() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("data")).unwrap();
    std::fs::write(d.join("data/real.csv"), "old\n").unwrap();
    std::os::unix::fs::symlink("data/real.csv", d.join("link.csv")).unwrap();
    let status = pardyn(d).args(["trajectory", "--builtin", "hold", "-o", "link.csv"]).status().unwrap();
    assert!(status.success());
    assert!(std::fs::symlink_metadata(d.join("link.csv")).unwrap().file_type().is_symlink(), "still a link");
    assert!(std::fs::read_to_string(d.join("data/real.csv")).unwrap().starts_with("t,x,y,z"));
    // A dangling link: its target is created.
    std::os::unix::fs::symlink("data/new.csv", d.join("dangling.csv")).unwrap();
    assert!(
        pardyn(d).args(["trajectory", "--builtin", "hold", "-o", "dangling.csv"]).status().unwrap().success()
    );
    assert!(std::fs::read_to_string(d.join("data/new.csv")).unwrap().starts_with("t,x,y,z"));
    // A relative link names its target from its own folder, not the working directory:
    // `data/link.csv -> real.csv` is `data/real.csv`.
    std::os::unix::fs::symlink("real.csv", d.join("data/link.csv")).unwrap();
    std::fs::write(d.join("data/real.csv"), "old\n").unwrap();
    assert!(
        pardyn(d)
            .args(["trajectory", "--builtin", "hold", "-o", "data/link.csv"])
            .status()
            .unwrap()
            .success()
    );
    assert!(std::fs::read_to_string(d.join("data/real.csv")).unwrap().starts_with("t,x,y,z"));
    assert!(!d.join("real.csv").exists(), "written beside the working directory instead");
    assert!(temporaries(d).is_empty() && temporaries(&d.join("data")).is_empty());
}

#[test]
fn a_folder_as_output_is_an_error_and_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("out")).unwrap();
    let out = pardyn(dir.path()).args(["trajectory", "--builtin", "hold", "-o", "out"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("is a folder"));
    assert!(dir.path().join("out").is_dir());
}

#[test]
fn a_replaced_file_keeps_its_permissions() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("private.csv");
    std::fs::write(&path, "old\n").unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)).unwrap();
    assert!(
        pardyn(dir.path())
            .args(["trajectory", "--builtin", "hold", "-o", "private.csv"])
            .status()
            .unwrap()
            .success()
    );
    let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o600, "a 0600 result stays private: {mode:o}");
    assert!(std::fs::read_to_string(&path).unwrap().starts_with("t,x,y,z"));
}

/// Sends `signal` to the child once `ready` holds (or after `wait`), then waits for its end.
fn signal_when(
    child: &mut Child,
    signal: &str,
    ready: impl Fn() -> bool,
    wait: Duration,
) -> std::process::ExitStatus {
    let start = Instant::now();
    while !ready() && start.elapsed() < wait {
        std::thread::sleep(Duration::from_millis(20));
    }
    let pid = child.id().to_string();
    assert!(Command::new("kill").args([&format!("-{signal}"), &pid]).status().unwrap().success());
    let start = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        assert!(start.elapsed() < Duration::from_secs(20), "the command ignored SIG{signal}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Each long command, stopped by SIGTERM and by SIGINT mid-way: no temporary is left, the status
/// is 130, and a simulation's summary is written, marked interrupted.
#[test]
fn signals_leave_no_temporaries() {
    for signal in ["TERM", "INT"] {
        // A row command reading a FIFO that stays open: blocked mid-input, its output half written.
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path().to_path_buf();
        mkfifo(&d.join("in.csv"));
        let mut child = pardyn(&d)
            .args(["inverse-dynamics", "--input", "in.csv", "-o", "out.csv"])
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut writer = std::fs::OpenOptions::new().write(true).open(d.join("in.csv")).unwrap();
        writeln!(writer, "x,y,z,psi,theta,phi,dx,dy,dz,dpsi,dtheta,dphi,ddx,ddy,ddz,ddpsi,ddtheta,ddphi")
            .unwrap();
        for _ in 0..2000 {
            writeln!(writer, "0,0,0.1132,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0").unwrap();
        }
        let status = signal_when(&mut child, signal, || !temporaries(&d).is_empty(), Duration::from_secs(5));
        drop(writer);
        assert_eq!(status.code(), Some(130), "inverse-dynamics, SIG{signal}");
        assert!(temporaries(&d).is_empty(), "inverse-dynamics, SIG{signal}: {:?}", temporaries(&d));
        assert!(!d.join("out.csv").exists(), "inverse-dynamics, SIG{signal}: no partial output");

        // The long commands writing result folders.
        for args in [
            vec!["workspace", "--model", "preset:gough-stewart", "--step", "0.012", "--output-dir", "ws"],
            vec![
                "sweep",
                "--model",
                "preset:gough-stewart",
                "--vary",
                "base_radius=0.9:1.1:400",
                "--output-dir",
                "sw",
            ],
            vec!["simulate", "--builtin", "circle", "--duration", "1000", "--output-dir", "sim"],
            vec!["demo", "--output-dir", "demo"],
        ] {
            let dir = tempfile::tempdir().unwrap();
            let d = dir.path().to_path_buf();
            let mut child =
                pardyn(&d).args(&args).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
            // Mid-computation: the simulation and the demo (under a second in a release build)
            // once their first output streams into a temporary, the others (each runs for
            // seconds) after 0.7 s.
            let streaming = matches!(args[0], "simulate" | "demo");
            let status = signal_when(
                &mut child,
                signal,
                || streaming && !temporaries(&d).is_empty(),
                Duration::from_millis(if streaming { 5000 } else { 700 }),
            );
            assert_eq!(status.code(), Some(130), "{args:?}, SIG{signal}");
            assert!(temporaries(&d).is_empty(), "{args:?}, SIG{signal}: {:?}", temporaries(&d));
            if args[0] == "simulate" {
                let summary =
                    std::fs::read_to_string(d.join("sim/summary.txt")).expect("the summary is written");
                assert!(summary.contains("INTERRUPTED"), "{summary}");
            }
        }
    }
}

/// A closed standard output (`| head`) ends every command quietly with status 0: no panic.
#[test]
fn a_closed_pipe_ends_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(
        pardyn(d).args(["trajectory", "--builtin", "tour", "-o", "tour.csv"]).status().unwrap().success()
    );
    for args in [
        vec!["check", "--input", "tour.csv"],
        vec!["inverse-dynamics", "--input", "tour.csv"],
        vec!["trajectory", "--builtin", "tour"],
        vec!["workspace", "--step", "0.004", "--output-dir", "ws"],
        vec!["simulate", "--builtin", "circle", "--duration", "0.5", "-q", "--output-dir", "sim"],
        vec!["model"],
    ] {
        let mut child = pardyn(d).args(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
        drop(child.stdout.take()); // the reader is gone
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    }
}

/// Problems too large to run are refused at once with their size and the option that allows
/// them; nothing is written.
#[test]
fn oversized_problems_are_refused_with_their_estimate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (args, says) in [
        (vec!["trajectory", "--rate", "1e9", "-o", "x.csv"], "9.6e9 samples"),
        (vec!["excite", "--harmonics", "1000000", "-o", "x.csv"], "harmonics"),
        (vec!["sweep", "--vary", "base_radius=0.9:1.1:4", "--cells=inf", "--output-dir", "sw"], "--cells"),
        (
            vec!["sweep", "--vary", "base_radius=0.9:1.1:4000", "--cells", "1e5", "--output-dir", "sw"],
            "cells in all",
        ),
        (
            vec!["workspace", "--model", "preset:gough-stewart", "--step", "0.002", "--output-dir", "ws"],
            "cells",
        ),
    ] {
        let start = Instant::now();
        let out = pardyn(d).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(err.contains("--allow-large") || args[0] == "sweep" && says == "--cells", "{args:?}: {err}");
        assert!(start.elapsed() < Duration::from_secs(10), "{args:?}: refused at once");
        assert!(!d.join("x.csv").exists(), "{args:?}: nothing written");
    }
}

/// Negative option values need no `=`.
#[test]
fn negative_numbers_are_option_values() {
    let dir = tempfile::tempdir().unwrap();
    let out = pardyn(dir.path())
        .args(["trajectory", "--builtin", "hold", "--hold-offset", "-0.001"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let z: f64 = text.lines().nth(1).unwrap().split(',').nth(3).unwrap().parse().unwrap();
    let home = pardyn::Model::rcid().home_pose()[2];
    assert!((z - (home - 0.001)).abs() < 1e-12, "{z}");
    let out = pardyn(dir.path())
        .args(["workspace", "--orientation", "-0.05,0,0", "--output-dir", "ws"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// The actuator PD's default gains are sized for each model (the RCID's scaled by the
/// actuator-space inertia): on the 600 kg Gough–Stewart it tracks the circle to a fraction of a
/// millimetre (the RCID's own gains left it 113 mm off on the tour).
#[test]
fn the_pd_defaults_fit_the_model() {
    // The circle's radius is 60 mm; 1 % of it is a loop that follows.
    const TRACKING_BOUND_M: f64 = 6e-4;
    let dir = tempfile::tempdir().unwrap();
    let out = pardyn(dir.path())
        .args([
            "simulate",
            "--model",
            "preset:gough-stewart",
            "--builtin",
            "circle",
            "--controller",
            "actuator-pd",
            "-q",
        ])
        .args(["--output-dir", "pd"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary = std::fs::read_to_string(dir.path().join("pd/summary.txt")).unwrap();
    let rms: f64 =
        summary.split("RMS position error ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert!(rms * 1e-3 < TRACKING_BOUND_M, "{summary}");
}

fn run_with(dir: &Path, args: &[&str], stdin: &[u8]) -> std::process::Output {
    let mut child = pardyn(dir)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(stdin).unwrap();
    child.wait_with_output().unwrap()
}

/// Inputs as editors and other programs write them: a UTF-8 byte-order mark, old Mac line ends
/// (a lone CR), Windows ones (CRLF); model files with a byte-order mark.
#[test]
fn tables_read_with_a_bom_and_any_line_end() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let lf =
        run_with(d, &["inverse-kinematics"], b"x,y,z,psi,theta,phi\n0,0,0.1132,0,0,0\n0,0,0.1133,0,0,0\n");
    assert!(lf.status.success());
    for input in [
        &b"\xEF\xBB\xBFx,y,z,psi,theta,phi\n0,0,0.1132,0,0,0\n0,0,0.1133,0,0,0\n"[..],
        b"x,y,z,psi,theta,phi\r0,0,0.1132,0,0,0\r0,0,0.1133,0,0,0\r",
        b"x,y,z,psi,theta,phi\r\n0,0,0.1132,0,0,0\r\n0,0,0.1133,0,0,0\r\n",
    ] {
        let out = run_with(d, &["inverse-kinematics"], input);
        assert!(
            out.status.success(),
            "{:?}: {}",
            String::from_utf8_lossy(input),
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(out.stdout, lf.stdout, "{:?}", String::from_utf8_lossy(input));
    }
    std::fs::write(d.join("bom.toml"), "\u{feff}[geometry]\nlink_length = 0.1\n").unwrap();
    let out = run_with(d, &["model", "--model", "bom.toml"], b"");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// Messages that say what is wrong: a three-value stroke, a pose far beyond the strokes, a
/// gain of 1e300 in the summary.
#[test]
fn messages_say_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let text = pardyn::model::preset_text("gough-stewart").unwrap().replacen(
        "stroke = [1.45, 2.15]",
        "stroke = [1.45, 2.15, 3.0]",
        1,
    );
    std::fs::write(d.join("s3.toml"), text).unwrap();
    let out = run_with(d, &["model", "--model", "s3.toml"], b"");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert!(err.contains("give 2 values, got 3") && err.contains("line"), "{err}");
    // A pose 1e20 m away is out of the strokes (its nearly parallel legs are not the point).
    let out = run_with(
        d,
        &["inverse-kinematics", "--model", "preset:gough-stewart"],
        b"x,y,z,psi,theta,phi\n1e20,0,1.6,0,0,0\n",
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("outside the stroke") && !err.contains("singularity"), "{err}");
    // A runaway gain: the summary's numbers stay short.
    let out = pardyn(d)
        .args([
            "simulate",
            "--builtin",
            "circle",
            "--controller",
            "actuator-pd",
            "--kp",
            "1e300",
            "--duration",
            "0.1",
            "-q",
        ])
        .args(["--output-dir", "kp"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let summary = std::fs::read_to_string(d.join("kp/summary.txt")).unwrap();
    assert!(summary.lines().all(|l| l.len() < 200), "{summary}");
    assert!(!summary.contains("inf%") && !summary.contains("NaN %"), "{summary}");
}

/// A pose of the RCID near its platform singularity (θ ≈ −1.08 rad): the first along a scan
/// whose conditioning index lies in [1e4, 1e6].
fn near_singular_rcid() -> (nalgebra::Vector6<f64>, f64) {
    let model = pardyn::Model::rcid();
    let mut x = model.home_pose();
    for k in 0..4000 {
        x[4] = -1.06 - 1e-5 * k as f64;
        if let Ok(pk) = pardyn::PoseKinematics::new(&model, &x) {
            let kappa = pk.condition_number();
            if (1e4..1e6).contains(&kappa) {
                return (x, kappa);
            }
        }
    }
    panic!("no pose near the singularity");
}

/// The row commands' conditioning policy: the analysis's κ ≤ 1000 by default, a pose above it
/// refused naming κ, `--max-condition inf` accepting it; FK also marks a solution in another
/// assembly mode than its guess, and `--strict` refuses it; a platform below the base is refused.
#[test]
fn the_row_commands_keep_one_conditioning_policy() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (x, kappa) = near_singular_rcid();
    let row = |v: &[f64]| v.iter().map(|c| format!("{c:?}")).collect::<Vec<_>>().join(",");
    let zero = [0.0; 6];
    let state = format!(
        "x,y,z,psi,theta,phi,dx,dy,dz,dpsi,dtheta,dphi,ddx,ddy,ddz,ddpsi,ddtheta,ddphi\n{},{},{}\n",
        row(x.as_slice()),
        row(&zero),
        row(&[0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    );
    for cmd in ["inverse-kinematics", "inverse-dynamics"] {
        let out = run_with(d, &[cmd], state.as_bytes());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{cmd}: {err}");
        assert!(err.contains("ill-conditioned") && err.contains("> 1000"), "{cmd}: {err}");
        let shown: f64 =
            err.split("conditioning index is ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
        assert!((shown - kappa).abs() < 1e-4 * kappa, "{cmd}: κ {shown} vs {kappa}");
        let out = run_with(d, &[cmd, "--max-condition", "inf"], state.as_bytes());
        assert!(out.status.success(), "{cmd} --max-condition inf: {}", String::from_utf8_lossy(&out.stderr));
    }
    // Forward dynamics of the forces there, and forward kinematics of its lengths, likewise.
    let out = run_with(d, &["inverse-dynamics", "--max-condition", "inf"], state.as_bytes());
    let tau = String::from_utf8(out.stdout).unwrap();
    let out = run_with(d, &["forward-dynamics"], tau.as_bytes());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("ill-conditioned"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(run_with(d, &["forward-dynamics", "--max-condition", "inf"], tau.as_bytes()).status.success());
    // A platform below the base (the mirror image of home through it).
    let out = run_with(
        d,
        &["inverse-kinematics", "--model", "preset:gough-stewart"],
        b"x,y,z,psi,theta,phi\n0,0,-1.6,0,0,0\n",
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("wrong side of the base"), "{err}");
}

/// Forward kinematics keeps the guess's assembly mode: from home, the RCID's lengths of a pose
/// beyond its platform singularity (θ = −1.2 rad, another mode) give home's mode's pose for them
/// (θ ≈ −0.99) with `same_mode` 1; on the Hexaglide, lengths whose path from home's meets a
/// singularity give Newton's pose with `same_mode` 0, and `--strict` refuses the row.
#[test]
fn forward_kinematics_keeps_the_guess_assembly_mode() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let model = pardyn::Model::rcid();
    let mut beyond = model.home_pose();
    beyond[4] = -1.2;
    let l = pardyn::PoseKinematics::new(&model, &beyond).unwrap().l;
    let lengths = |l: &[f64]| {
        format!("l1,l2,l3,l4,l5,l6\n{}\n", l.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(","))
    };
    let out =
        run_with(d, &["forward-kinematics", "--max-condition", "inf"], lengths(l.as_slice()).as_bytes());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.lines().next().unwrap().ends_with(",same_mode"), "{text}");
    let v: Vec<f64> = text.lines().nth(1).unwrap().split(',').map(|s| s.parse().unwrap()).collect();
    assert_eq!(v[12], 1.0, "{text}");
    let x = nalgebra::Vector6::from_column_slice(&v[6..12]);
    assert!((x[4] - beyond[4]).abs() > 0.1, "not the other mode's pose: {x}");
    let pk = pardyn::PoseKinematics::new(&model, &x).unwrap();
    let home = pardyn::PoseKinematics::new(&model, &model.home_pose()).unwrap();
    assert!((pk.l - l).amax() < 1e-11, "the same lengths");
    assert_eq!(pk.orientation_sign(), home.orientation_sign(), "home's side of the singularity");
    // Lengths of the Hexaglide whose straight path from home's meets a platform singularity.
    let hexaglide = [
        -0.3152574675549581,
        0.569640207785684,
        -0.5218626369587206,
        0.5729733282800968,
        -0.2582193802949032,
        0.538108535690061,
    ];
    let args = ["forward-kinematics", "--model", "preset:hexaglide", "--max-condition", "inf"];
    let out = run_with(d, &args, lengths(&hexaglide).as_bytes());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8(out.stdout).unwrap().lines().nth(1).unwrap().ends_with(",0"));
    let out = run_with(d, &[&args[..], &["--strict"]].concat(), lengths(&hexaglide).as_bytes());
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("assembly mode") && err.contains("line 2"), "{err}");
}

/// `forward-dynamics` on `inverse-dynamics --breakdown` output, with τ edited: the new
/// accelerations stand where the old ones stood, the columns computed from the old ones (`ddl*`,
/// the breakdown) are gone, the rest is copied through; and the accelerations are those under the
/// edited τ (inverse dynamics of the output gives that τ back). Once more with a quoted text column,
/// which takes the field-by-field path of the table engine.
#[test]
fn forward_dynamics_replaces_the_accelerations_in_place_and_drops_what_they_made() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| {
        let out = pardyn(dir.path()).args(args).output().unwrap();
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    };
    run(&[
        "trajectory",
        "--model",
        "preset:gough-stewart",
        "--builtin",
        "circle",
        "--rate",
        "20",
        "-o",
        "traj.csv",
    ]);
    run(&[
        "inverse-dynamics",
        "--model",
        "preset:gough-stewart",
        "--breakdown",
        "--input",
        "traj.csv",
        "-o",
        "id.csv",
    ]);
    // Edit τ: every tau1 + 100 N; a copy with a quoted note column before the pose.
    let id = std::fs::read_to_string(dir.path().join("id.csv")).unwrap();
    let header: Vec<&str> = id.lines().next().unwrap().split(',').collect();
    let tau1 = header.iter().position(|c| *c == "tau1").unwrap();
    let (mut edited, mut noted) = (format!("{}\n", header.join(",")), format!("note,{}\n", header.join(",")));
    let mut edited_tau = vec![];
    for line in id.lines().skip(1) {
        let mut f: Vec<String> = line.split(',').map(str::to_string).collect();
        let tau = f[tau1].parse::<f64>().unwrap() + 100.0;
        edited_tau.push(tau);
        f[tau1] = tau.to_string();
        edited += &format!("{}\n", f.join(","));
        noted += &format!("\"a, b\",{}\n", f.join(","));
    }
    std::fs::write(dir.path().join("edited.csv"), edited).unwrap();
    std::fs::write(dir.path().join("noted.csv"), noted).unwrap();
    for (input, first) in [("edited.csv", "t"), ("noted.csv", "note")] {
        run(&["forward-dynamics", "--model", "preset:gough-stewart", "--input", input, "-o", "fd.csv"]);
        let fd = std::fs::read_to_string(dir.path().join("fd.csv")).unwrap();
        let out_header: Vec<&str> = fd.lines().next().unwrap().split(',').collect();
        let position = |c: &str| out_header.iter().position(|h| *h == c);
        let at = position("t").unwrap();
        assert_eq!(out_header[0], first);
        assert_eq!(
            &out_header[at..at + 19],
            &[
                "t", "x", "y", "z", "psi", "theta", "phi", "dx", "dy", "dz", "dpsi", "dtheta", "dphi", "ddx",
                "ddy", "ddz", "ddpsi", "ddtheta", "ddphi"
            ],
            "{input}: the accelerations where they stood"
        );
        assert!(position("tau1").is_some() && position("dl6").is_some() && position("l3").is_some());
        for gone in ["ddl1", "ddl6", "tau_platform1", "tau_cylinders3", "tau_gravity6", "tau_wrench2"] {
            assert!(position(gone).is_none(), "{input}: {gone} is stale and was copied: {out_header:?}");
        }
        if first == "note" {
            assert!(
                fd.lines().nth(1).unwrap().starts_with("\"a, b\","),
                "the quoted field is kept as it was"
            );
            continue;
        }
        // Inverse dynamics of the new accelerations gives the edited τ back.
        run(&["inverse-dynamics", "--model", "preset:gough-stewart", "--input", "fd.csv", "-o", "back.csv"]);
        let back = std::fs::read_to_string(dir.path().join("back.csv")).unwrap();
        let h: Vec<&str> = back.lines().next().unwrap().split(',').collect();
        let k = h.iter().position(|c| *c == "tau1").unwrap();
        for (line, given) in back.lines().skip(1).zip(&edited_tau) {
            let a: f64 = line.split(',').nth(k).unwrap().parse().unwrap();
            // Forward∘inverse dynamics of a well-conditioned 6×6 system, forces of ~1e3 N.
            assert!(
                (a - given).abs() < ROUND_TRIP_FORCE_RELATIVE * given.abs().max(1.0),
                "tau1 {a} back, {given} given"
            );
        }
    }
}

/// Forward∘inverse dynamics through the CLI's shortest round-trip decimal text: rounding only.
const ROUND_TRIP_FORCE_RELATIVE: f64 = 1e-9;

/// A row with more fields than the header (a decimal comma: `0,3` for 0.3) is an error naming its
/// line and the counts, and the output file it would have replaced is kept as it was.
#[test]
fn a_decimal_comma_is_an_error_naming_the_line_and_keeps_the_output() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("poses.csv"), "x,y,z,psi,theta,phi\n0,0,0.3,0,0,0\n0,0,0,3,0,0,0\n")
        .unwrap();
    std::fs::write(dir.path().join("q.csv"), "kept\n").unwrap();
    let out = pardyn(dir.path())
        .args(["inverse-kinematics", "--model", "preset:hexaglide", "--input", "poses.csv", "-o", "q.csv"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("line 3: 7 fields, but the header has 6 columns"), "{err}");
    assert!(err.contains("decimal comma"), "{err}");
    assert_eq!(std::fs::read_to_string(dir.path().join("q.csv")).unwrap(), "kept\n");
    assert!(temporaries(dir.path()).is_empty(), "{:?}", temporaries(dir.path()));
}

/// `-o` is `--output` (a file) everywhere; the two commands where it was the results folder still
/// take it, with a warning that names `--output-dir`.
#[test]
fn the_old_folder_spelling_works_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = pardyn(d)
        .args(["workspace", "--model", "preset:rcid", "--step", "0.004", "-o", "ws"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("`workspace -o` is an old spelling of `--output-dir`"), "{err}");
    assert!(d.join("ws/workspace.csv").exists());
    let out = pardyn(d)
        .args(["workspace", "--model", "preset:rcid", "--step", "0.004", "--output-dir", "ws2"])
        .output()
        .unwrap();
    assert!(out.status.success() && !String::from_utf8_lossy(&out.stderr).contains("warning"));
    let out = pardyn(d).args(["trajectory", "--builtin", "hold", "-o", "t.csv"]).output().unwrap();
    assert!(out.status.success() && !String::from_utf8_lossy(&out.stderr).contains("warning"));
    assert!(d.join("t.csv").is_file());
}

/// A replaced file keeps its owner and group. Only root may give a file away, so the test makes
/// the file another user's where it runs as root (CI does); elsewhere the chown fails and the
/// file stays the user's own, which the replaced file must keep too.
#[test]
fn a_replaced_file_keeps_its_owner_and_group() {
    use std::os::unix::fs::MetadataExt;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("owned.csv");
    std::fs::write(&path, "old\n").unwrap();
    let _ = std::os::unix::fs::chown(&path, Some(4321), Some(1234));
    let before = std::fs::metadata(&path).unwrap();
    let status =
        pardyn(dir.path()).args(["trajectory", "--builtin", "hold", "-o", "owned.csv"]).status().unwrap();
    assert!(status.success());
    let after = std::fs::metadata(&path).unwrap();
    assert_eq!(
        (after.uid(), after.gid()),
        (before.uid(), before.gid()),
        "owner and group of the replaced file"
    );
    assert_ne!(after.ino(), before.ino(), "the file was replaced, not written in place");
}

/// A hexapod hanging from its base (a ceiling-mounted machine: home below the base plane, z < 0)
/// works on its own side and refuses the other: the Gough–Stewart preset with its home mirrored
/// through the base plane gives, at a pose below the base, the leg lengths |x + R p_i − b_i| of
/// the closed form built from its file, and refuses the standing machine's pose above it.
#[test]
fn a_hanging_hexapod_works_below_its_base_and_refuses_above_it() {
    /// The same lengths from the same joint positions, by the library and by the test's closed
    /// form: rounding of metre-sized numbers.
    const SAME_LENGTHS: f64 = 1e-12;
    let text = pardyn::model::preset_text("gough-stewart").unwrap();
    let standing = pardyn::Model::from_toml(text).unwrap();
    let hung = text.replacen("home = [0.0, 0.0, 1.6,", "home = [0.0, 0.0, -1.6,", 1);
    assert_ne!(hung, text, "the preset's home line");
    let hanging = pardyn::Model::from_toml(&hung).unwrap_or_else(|e| panic!("a hanging hexapod: {e}"));
    // The pose mirrored through z = 0: the position's z negated, the orientation S R S with the
    // reflection S = diag(1, 1, −1) (a rotation again: det S² = 1).
    let x = nalgebra::Vector6::new(0.05, -0.03, 1.55, 0.04, -0.06, 0.08);
    let s = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, -1.0));
    let e = pardyn::kinematics::euler_angles(&(s * pardyn::kinematics::rotation(x[3], x[4], x[5]) * s));
    let mirrored = nalgebra::Vector6::new(x[0], x[1], -x[2], e.x, e.y, e.z);
    pardyn::inverse_kinematics(&standing, &x).unwrap();
    let q_hung = pardyn::inverse_kinematics(&hanging, &mirrored).unwrap();
    let closed = super::common::ClosedForm::of(&hanging).q(&mirrored);
    assert!((closed - q_hung).amax() < SAME_LENGTHS, "{q_hung} against the closed form's {closed}");
    match pardyn::inverse_kinematics(&hanging, &x) {
        Err(pardyn::Error::BelowBase { z, home }) => assert!(z > 0.0 && home < 0.0, "{z} {home}"),
        other => panic!("the standing pose on the hanging machine: {other:?}"),
    }
}
