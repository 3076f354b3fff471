//! The command line on real logs, through the real binary: no data loss (failed and killed runs,
//! the input as the output), streaming in bounded memory, `--on-error skip`, exact messages with
//! editor line numbers, the stroke limits, and `simulate` doing what it says.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use assert_cmd::Command;
use tempfile::TempDir;

/// The peak resident memory a million-row stream may take (the bound): a buffer of a few
/// blocks, whatever the number of rows. Reading everything first took about 1.2 GB.
const STREAM_MEMORY_BYTES: u64 = 50 << 20;

/// Rows in the bounded-memory test: enough that holding them would pass the bound many times over.
const STREAM_ROWS: usize = 1_000_000;

/// How long a spawned run may take to react (a kill, Ctrl-C), s: generous for a loaded machine.
const REACTION_SECONDS: u64 = 60;

/// The RCID's rails are vertical: at zero orientation every actuator sits at l = z − Z_TO_L.
/// (home_height 0.11326598111308579 m puts l mid-stroke at 0.035 m.)
const Z_TO_L: f64 = 0.11326598111308579 - 0.035;

const POSE_HEADER: &str = "x,y,z,psi,theta,phi";

fn pardyn() -> Command {
    Command::cargo_bin("pardyn").expect("the binary is built")
}

fn binary() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_pardyn"))
}

fn write(path: &Path, text: &str) {
    std::fs::write(path, text).unwrap();
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

/// Files in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn home_row() -> String {
    format!("0,0,{},0,0,0", Z_TO_L + 0.035)
}

fn wait_with_timeout(child: &mut Child) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        assert!(start.elapsed() < Duration::from_secs(REACTION_SECONDS), "the run did not end");
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn the_input_is_never_the_output() {
    let dir = TempDir::new().unwrap();
    let input = dir.path().join("poses.csv");
    let text = format!("{POSE_HEADER}\n{}\n", home_row());
    write(&input, &text);
    std::os::unix::fs::symlink(&input, dir.path().join("link.csv")).unwrap();
    std::fs::hard_link(&input, dir.path().join("hard.csv")).unwrap();
    for output in ["poses.csv", "link.csv", "hard.csv", "./poses.csv"] {
        let out = pardyn()
            .current_dir(dir.path())
            .args(["inverse-kinematics", "--input", "poses.csv", "--output", output])
            .assert()
            .failure()
            .get_output()
            .clone();
        let msg = String::from_utf8(out.stderr).unwrap();
        assert!(msg.contains("is the input") && msg.contains(output), "{output}: {msg}");
        assert_eq!(read(&input), text, "{output}: the input was touched");
    }
    // The model file is an input too.
    let model = dir.path().join("m.toml");
    let model_text =
        String::from_utf8(pardyn().arg("model").assert().success().get_output().stdout.clone()).unwrap();
    write(&model, &model_text);
    pardyn()
        .current_dir(dir.path())
        .args(["export-mjcf", "--model", "m.toml", "--output", "m.toml"])
        .assert()
        .failure();
    assert_eq!(read(&model), model_text);
    assert_eq!(listing(dir.path()), ["hard.csv", "link.csv", "m.toml", "poses.csv"], "no file left behind");
}

#[test]
fn a_failed_run_leaves_the_previous_output_as_it_was() {
    let dir = TempDir::new().unwrap();
    let (input, output) = (dir.path().join("in.csv"), dir.path().join("out.csv"));
    write(&output, "the previous results\n");
    let mut text = format!("{POSE_HEADER}\n");
    for _ in 0..5000 {
        text += &format!("{}\n", home_row());
    }
    text += "0,0,zz,0,0,0\n";
    write(&input, &text);
    let out = pardyn()
        .args(["inverse-kinematics", "-i", input.to_str().unwrap(), "-o", output.to_str().unwrap()])
        .assert()
        .failure()
        .get_output()
        .clone();
    let msg = String::from_utf8(out.stderr).unwrap();
    assert!(msg.contains("line 5002") && msg.contains("`z`"), "{msg}");
    assert_eq!(read(&output), "the previous results\n");
    assert_eq!(listing(dir.path()), ["in.csv", "out.csv"], "the temporary file is removed");
    // And a good run replaces it, readable by others as a new file would be.
    write(&input, &format!("{POSE_HEADER}\n{}\n", home_row()));
    pardyn()
        .args(["inverse-kinematics", "-i", input.to_str().unwrap(), "-o", output.to_str().unwrap()])
        .assert()
        .success();
    assert!(read(&output).starts_with("x,y,z,psi,theta,phi,l1"));
}

#[test]
fn a_killed_run_leaves_the_previous_output_as_it_was() {
    let dir = TempDir::new().unwrap();
    let output = dir.path().join("out.csv");
    write(&output, "the previous results\n");
    let mut child = binary()
        .args(["inverse-kinematics", "--output", output.to_str().unwrap()])
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    writeln!(stdin, "{POSE_HEADER}").unwrap();
    for _ in 0..100_000 {
        writeln!(stdin, "{}", home_row()).unwrap();
    }
    stdin.flush().unwrap();
    // The run is under way (its temporary file exists) and waits for more input: kill it.
    let start = Instant::now();
    while !listing(dir.path()).iter().any(|n| n.starts_with(".out.csv.pardyn-")) {
        assert!(start.elapsed() < Duration::from_secs(REACTION_SECONDS), "no temporary output appeared");
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap();
    wait_with_timeout(&mut child);
    drop(stdin);
    assert_eq!(read(&output), "the previous results\n");
}

#[test]
fn standard_streams_are_dash_and_stream_until_a_failure() {
    let good = format!("{POSE_HEADER}\n{}\n{}\n", home_row(), home_row());
    let out =
        pardyn().args(["inverse-kinematics", "-i", "-", "-o", "-"]).write_stdin(good).assert().success();
    assert_eq!(String::from_utf8(out.get_output().stdout.clone()).unwrap().lines().count(), 3);
    // The two good rows before the bad one are written, then the stream ends with an error.
    let bad = format!("{POSE_HEADER}\n{}\n{}\n0,0,1,0,0,0\n{}\n", home_row(), home_row(), home_row());
    let out = pardyn().arg("inverse-kinematics").write_stdin(bad).assert().code(1).get_output().clone();
    assert_eq!(String::from_utf8(out.stdout).unwrap().lines().count(), 3);
    assert!(String::from_utf8(out.stderr).unwrap().contains("line 4"));
}

/// Peak resident memory of a running process, bytes (Linux).
fn peak_memory(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    let line = status.lines().find(|l| l.starts_with("VmHWM:")).expect("VmHWM in /proc/PID/status");
    line.split_whitespace().nth(1).unwrap().parse::<u64>().unwrap() * 1024
}

#[test]
fn a_million_rows_stream_in_bounded_memory() {
    let mut child = binary()
        .arg("inverse-kinematics")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let counter = std::thread::spawn(move || BufReader::with_capacity(1 << 16, stdout).lines().count());
    let mut stdin = std::io::BufWriter::new(child.stdin.take().unwrap());
    writeln!(stdin, "t,{POSE_HEADER}").unwrap();
    for k in 0..STREAM_ROWS {
        let z = Z_TO_L + 0.035 + 1e-3 * ((k % 1000) as f64 / 1000.0);
        writeln!(stdin, "{k},0.001,-0.002,{z},0.01,0.02,-0.01").unwrap();
    }
    stdin.flush().unwrap();
    // Every row has been taken in (a pipe holds only a few kilobytes): the peak so far is the
    // peak of the run.
    let peak = peak_memory(child.id());
    drop(stdin);
    assert!(wait_with_timeout(&mut child).success());
    assert_eq!(counter.join().unwrap(), STREAM_ROWS + 1, "every row and the header are written");
    assert!(peak < STREAM_MEMORY_BYTES, "peak resident memory {} MB", peak >> 20);
}

#[test]
fn skip_writes_every_good_row_and_reports_each_bad_one() {
    let input =
        format!("t,{POSE_HEADER}\n1,{h}\n2,0,0,zz,0,0,0\n3,{h}\n4,0,0,0.2,0,0,0\n5,{h}\n", h = home_row());
    let out = pardyn()
        .args(["inverse-kinematics", "--on-error", "skip"])
        .write_stdin(input)
        .assert()
        .code(3)
        .get_output()
        .clone();
    let stdout = String::from_utf8(out.stdout).unwrap();
    let ts: Vec<&str> = stdout.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(ts, ["1", "3", "5"]);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(stderr.contains("line 3, column `z`"), "{stderr}");
    assert!(stderr.contains("line 5") && stderr.contains("leg 1") && stderr.contains("stroke"), "{stderr}");
    assert!(stderr.contains("2 of 5 rows skipped"), "{stderr}");
}

#[test]
fn line_numbers_are_the_editors_with_crlf_blank_and_whitespace_lines() {
    let input = format!("{POSE_HEADER}\r\n{h}\r\n\r\n   \r\n{h}\r\n0,0,zz,0,0,0\r\n", h = home_row());
    let out = pardyn().arg("inverse-kinematics").write_stdin(input).assert().failure().get_output().clone();
    let msg = String::from_utf8(out.stderr).unwrap();
    assert!(msg.contains("line 6, column `z`"), "{msg}");
    // A quoted field spanning two lines counts both.
    let input = format!("note,{POSE_HEADER}\n\"two\nlines\",{h}\nx,0,0,zz,0,0,0\n", h = home_row());
    let out = pardyn().arg("inverse-kinematics").write_stdin(input).assert().failure().get_output().clone();
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(stdout.contains("\"two\nlines\""), "a quoted field is written back quoted: {stdout}");
    let msg = String::from_utf8(out.stderr).unwrap();
    assert!(msg.contains("line 4, column `z`"), "{msg}");
    // So does a quoted header name spanning two lines.
    let input = format!("\"a\nnote\",{POSE_HEADER}\nq,{h}\nq,0,0,zz,0,0,0\n", h = home_row());
    let out = pardyn().arg("inverse-kinematics").write_stdin(input).assert().failure().get_output().clone();
    let msg = String::from_utf8(out.stderr).unwrap();
    assert!(msg.contains("line 4, column `z`"), "{msg}");
}

#[test]
fn messages_give_the_value_the_excess_and_readable_numbers() {
    let fail = |sub: &str, input: String| -> String {
        let out = pardyn().arg(sub).write_stdin(input).assert().failure().get_output().clone();
        String::from_utf8(out.stderr).unwrap()
    };
    let z = Z_TO_L + 0.0700052;
    let msg = fail("inverse-kinematics", format!("{POSE_HEADER}\n0,0,{z},0,0,0\n"));
    assert!(msg.contains("q = 0.0700052 m, 5.2 µm above the stroke [0, 0.07] m"), "{msg}");
    let msg = fail("inverse-kinematics", format!("{POSE_HEADER}\n0,0,{},0,0,0\n", Z_TO_L - 0.0013));
    assert!(msg.contains("1.3 mm below the stroke [0, 0.07] m"), "{msg}");
    let msg = fail("inverse-kinematics", format!("{POSE_HEADER}\n0,0,1e308,0,0,0\n"));
    assert!(msg.contains("overflow") && msg.contains("leg 1") && msg.len() < 300, "{msg}");
    let msg = fail("inverse-kinematics", format!("{POSE_HEADER}\n1e308,0,0.1,0,0,0\n"));
    assert!(msg.contains("overflow") && msg.len() < 300, "{msg}");
    let msg = fail("inverse-kinematics", format!("{POSE_HEADER}\n0.5,0,0.1,0,0,0\n"));
    assert!(msg.contains("unreachable") && !msg.contains("0.000000"), "{msg}");
    let msg = fail("inverse-kinematics", String::new());
    assert!(msg.contains("the input is empty") && !msg.contains("found: )"), "{msg}");
    let msg = fail("inverse-kinematics", "\n\n  \n".to_string());
    assert!(msg.contains("the input is empty"), "{msg}");
    // A 6-RUS stroke is in radians.
    let out = pardyn()
        .args(["inverse-kinematics", "--model", "preset:servo-hexapod"])
        .write_stdin(format!("{POSE_HEADER}\n0,0,0.5,0,0,0\n"))
        .assert()
        .failure()
        .get_output()
        .clone();
    let msg = String::from_utf8(out.stderr).unwrap();
    assert!(msg.contains("leg "), "{msg}");
}

/// The stroke's tolerance is a fraction of its span, 1e-12, on strokes of any size: just inside
/// it is accepted and just outside refused, at both ends, for a span of a micrometre as of a
/// kilometre (an absolute tolerance would accept or refuse the wrong ones at one end of the scale).
#[test]
fn the_strokes_tolerance_is_a_fraction_of_its_span() {
    use pardyn::kinematics::in_stroke;
    for (min, max) in [(-3e-7, 7e-7), (0.1, 0.3), (-1.3, 1.3), (200.0, 1200.0)] {
        let span = max - min;
        for (q, inside) in [
            (max + 0.5e-12 * span, true),
            (max + 2e-12 * span, false),
            (min - 0.5e-12 * span, true),
            (min - 2e-12 * span, false),
            (0.5 * (min + max), true),
        ] {
            assert_eq!(in_stroke(q, [min, max]), inside, "q = {q:e} on [{min}, {max}]");
        }
    }
    assert!(!in_stroke(f64::NAN, [0.0, 1.0]));
}

#[test]
fn the_stroke_limits_themselves_are_accepted_in_ik_and_fk() {
    // Forward kinematics at exactly l_min and l_max, and within rounding of them.
    for l in ["0", "0.07", "-1e-16", "0.07000000000000001"] {
        let input = format!("l1,l2,l3,l4,l5,l6\n{l},{l},{l},{l},{l},{l}\n");
        let out =
            pardyn().arg("forward-kinematics").write_stdin(input).assert().success().get_output().clone();
        let text = String::from_utf8(out.stdout).unwrap();
        let z: f64 = text.lines().nth(1).unwrap().split(',').nth(8).unwrap().parse().unwrap();
        let expected = l.parse::<f64>().unwrap() + Z_TO_L;
        assert!((z - expected).abs() < 1e-12, "l = {l}: z = {z}, expected {expected}");
    }
    // Inverse kinematics of those poses: the computed l lands on the limit within rounding.
    for l in [0.0, 0.07] {
        let input = format!("{POSE_HEADER}\n0,0,{},0,0,0\n", l + Z_TO_L);
        pardyn().arg("inverse-kinematics").write_stdin(input).assert().success();
    }
    // Beyond the tolerance, refused.
    let input = "l1,l2,l3,l4,l5,l6\n0.0700001,0.07,0.07,0.07,0.07,0.07\n";
    let out = pardyn().arg("forward-kinematics").write_stdin(input).assert().failure().get_output().clone();
    assert!(String::from_utf8(out.stderr).unwrap().contains("100 nm above the stroke"));
}

#[test]
fn trajectory_file_errors_name_the_file_and_the_line() {
    let dir = TempDir::new().unwrap();
    let path = dir.path().join("moves.csv");
    write(&path, &format!("t,{POSE_HEADER}\r\n0,{h}\r\n\r\n0.5,0,0,oops,0,0,0\r\n", h = home_row()));
    let out = pardyn()
        .args(["simulate", "-q", "--trajectory", path.to_str().unwrap(), "--output-dir"])
        .arg(dir.path().join("out"))
        .assert()
        .failure()
        .get_output()
        .clone();
    let msg = String::from_utf8(out.stderr).unwrap();
    assert!(msg.contains("moves.csv") && msg.contains("line 4, column `z`"), "{msg}");
}

#[test]
fn simulate_offers_and_accepts_only_what_it_uses() {
    let dir = TempDir::new().unwrap();
    let out_dir = dir.path().join("out");
    let cases: [(&[&str], &str); 6] = [
        (&["--controller", "impedance", "--kp", "100"], "--kp does not apply"),
        (&["--controller", "computed-torque", "--stiffness", "100"], "--stiffness does not apply"),
        (&["--controller", "feedforward", "--kd", "1"], "--kd does not apply"),
        (&["--integrator", "dopri5", "--step", "1e-4"], "--step does not apply"),
        (&["--rtol", "1e-6"], "--rtol does not apply"),
        (&["--hold-offset", "0.01"], "--hold-offset does not apply"),
    ];
    for (args, expected) in cases {
        let out =
            pardyn().args(["simulate", "-q"]).args(args).arg("--output-dir").arg(&out_dir).assert().failure();
        let msg = String::from_utf8(out.get_output().stderr.clone()).unwrap();
        assert!(msg.contains(expected), "{args:?}: {msg}");
    }
    // Input and output options are not offered (a usage error, status 2).
    pardyn().args(["simulate", "--input", "x.csv"]).assert().code(2);
    pardyn().args(["simulate", "--wall-stiffness", "10"]).assert().code(2);
    assert!(!out_dir.exists(), "a refused command writes nothing");
}

/// The largest |error| of the records' `err_` columns from row `from` on.
fn largest_error(records: &str, from: usize, columns: &[&str]) -> f64 {
    let mut reader = csv::Reader::from_reader(records.as_bytes());
    let header = reader.headers().unwrap().clone();
    let idx: Vec<usize> = columns.iter().map(|c| header.iter().position(|h| h == *c).unwrap()).collect();
    reader
        .records()
        .skip(from)
        .map(|r| {
            let r = r.unwrap();
            idx.iter().map(|&k| r[k].parse::<f64>().unwrap().abs()).fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

#[test]
fn past_the_end_of_a_trajectory_the_reference_holds_its_final_pose_at_rest() {
    // The oscillation lasts 4 s and ends moving; run 10 s.
    let dir = TempDir::new().unwrap();
    let out = pardyn()
        .args(["simulate", "-q", "--builtin", "oscillation", "--duration", "10", "--output-dir"])
        .arg(dir.path())
        .assert()
        .success()
        .get_output()
        .clone();
    let summary = String::from_utf8(out.stdout).unwrap();
    assert!(summary.contains("holds its final pose at rest"), "{summary}");
    let records = read(&dir.path().join("simulation.csv"));
    assert_eq!(records.lines().count(), 10_002, "a record per tick of 10 s at 1 kHz, and the header");
    // The platform settles on the held pose: after 6 s (2 s past the end) it is there to 1e-9.
    let settled =
        largest_error(&records, 6000, &["err_x", "err_y", "err_z", "err_psi", "err_theta", "err_phi"]);
    assert!(settled < 1e-9, "error {settled:e} after settling");
    // And the reference rests there: its pose no longer changes.
    let mut reader = csv::Reader::from_reader(records.as_bytes());
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    let k = reader.headers().unwrap().iter().position(|h| h == "ref_psi").unwrap();
    assert_eq!(rows[4500][k], rows[9999][k]);
}

#[test]
fn the_reference_is_checked_as_the_run_goes_without_a_pre_pass() {
    // A trajectory that leaves the workspace at t = 5 s: a 10 ms run never reaches it and succeeds.
    let dir = TempDir::new().unwrap();
    let path = dir.path().join("away.csv");
    // With zero rates and accelerations given, the reference rests exactly until t = 4 s.
    let rest = "0,0,0,0,0,0,0,0,0,0,0,0";
    write(
        &path,
        &format!(
            "t,{POSE_HEADER},dx,dy,dz,dpsi,dtheta,dphi,ddx,ddy,ddz,ddpsi,ddtheta,ddphi\n0,{h},{rest}\n4,{h},{rest}\n4.05,0,0,0.5,0,0,0,{rest}\n",
            h = home_row()
        ),
    );
    pardyn()
        .args([
            "simulate",
            "-q",
            "--duration",
            "0.01",
            "--trajectory",
            path.to_str().unwrap(),
            "--output-dir",
        ])
        .arg(dir.path().join("short"))
        .assert()
        .success();
    // The full run stops when the reference leaves the stroke (before the lagging platform does),
    // keeping its records.
    let out = pardyn()
        .args(["simulate", "-q", "--trajectory", path.to_str().unwrap(), "--output-dir"])
        .arg(dir.path().join("full"))
        .assert()
        .failure()
        .get_output()
        .clone();
    let msg = String::from_utf8(out.stderr).unwrap();
    assert!(msg.contains("reference is out of reach at t = 4."), "{msg}");
    assert!(read(&dir.path().join("full/simulation.csv")).lines().count() > 4000);
}

#[test]
fn ctrl_c_stops_a_run_and_keeps_what_was_computed() {
    let dir = TempDir::new().unwrap();
    let out_dir = dir.path().join("run");
    std::fs::create_dir(&out_dir).unwrap();
    // Stale results of an earlier run, which must not survive beside the new ones.
    write(&out_dir.join("pose.png"), "stale");
    write(&out_dir.join("tracking_error.svg"), "stale");
    let mut child = binary()
        .args(["simulate", "-q", "--builtin", "hold", "--duration", "1e9", "--output-dir"])
        .arg(&out_dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until records are being written, then press Ctrl-C.
    let start = Instant::now();
    let written = loop {
        let temp = listing(&out_dir).into_iter().find(|n| n.starts_with(".simulation.csv.pardyn-"));
        let size = temp.map_or(0, |t| std::fs::metadata(out_dir.join(t)).map_or(0, |m| m.len()));
        if size > 200_000 {
            break size;
        }
        assert!(start.elapsed() < Duration::from_secs(REACTION_SECONDS), "no records appeared");
        std::thread::sleep(Duration::from_millis(20));
    };
    let status = std::process::Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let status = wait_with_timeout(&mut child);
    assert_eq!(status.code(), Some(130));
    let mut stdout = String::new();
    child.stdout.take().unwrap().read_to_string(&mut stdout).unwrap();
    assert!(stdout.contains("INTERRUPTED"), "{stdout}");
    assert!(read(&out_dir.join("summary.txt")).contains("INTERRUPTED"));
    let records = read(&out_dir.join("simulation.csv"));
    assert!(
        records.len() as u64 >= written,
        "the records computed are kept: {} of {written} bytes",
        records.len()
    );
    assert!(records.ends_with('\n'), "the last record is whole");
    assert_ne!(std::fs::read(out_dir.join("pose.png")).unwrap(), b"stale", "the plots are the new run's");
    assert_ne!(std::fs::read(out_dir.join("tracking_error.svg")).unwrap(), b"stale");
}

#[test]
fn a_failed_simulation_leaves_no_stale_plots() {
    let dir = TempDir::new().unwrap();
    for name in ["pose.png", "actuator_forces.png", "simulation.csv"] {
        write(&dir.path().join(name), "stale");
    }
    // A force limit below the weight stops the run at its first tick.
    pardyn()
        .args(["simulate", "-q", "--force-limit", "0.1", "--output-dir"])
        .arg(dir.path())
        .assert()
        .failure();
    for name in ["pose.png", "actuator_forces.png", "simulation.csv"] {
        let path = dir.path().join(name);
        assert!(!path.exists() || std::fs::read(&path).unwrap() != b"stale", "{name} is stale");
    }
    assert!(read(&dir.path().join("simulation.csv")).lines().count() >= 2, "the stopped run's records");
}

#[test]
fn ops_rows_add_up_to_the_totals() {
    let out = pardyn().arg("ops").assert().success().get_output().stdout.clone();
    let text = String::from_utf8(out).unwrap();
    let rows: Vec<Vec<String>> = text
        .lines()
        .skip_while(|l| !l.starts_with("|  "))
        .take_while(|l| l.starts_with('|'))
        .filter(|l| !l.starts_with("|-"))
        .map(|l| l.trim_matches('|').split('|').map(|c| c.trim().to_string()).collect())
        .collect();
    let (header, body) = rows.split_first().unwrap();
    let total = body.iter().find(|r| r[0] == "total").expect("a total row");
    for col in 1..header.len() {
        let mut sum = 0i64;
        for r in body.iter().filter(|r| r[0] != "total") {
            let times = if r[0].starts_with("one ") { 6 } else { 1 };
            sum += times * r[col].parse::<i64>().unwrap_or(0);
        }
        let expected: i64 = total[col].parse().unwrap();
        assert_eq!(
            sum, expected,
            "column {col} ({}): the rows give {sum}, the total says {expected}",
            header[col]
        );
    }
}

#[test]
fn the_summary_names_the_controller_that_ran() {
    let dir = TempDir::new().unwrap();
    for controller in ["computed-torque", "actuator-pd", "impedance", "feedforward"] {
        let out_dir = dir.path().join(controller);
        pardyn()
            .args(["simulate", "-q", "--builtin", "hold", "--duration", "0.02", "--controller", controller])
            .arg("--output-dir")
            .arg(&out_dir)
            .assert()
            .success();
        let summary = std::fs::read_to_string(out_dir.join("summary.txt")).unwrap();
        let first = summary.lines().next().unwrap_or_default();
        assert!(first.starts_with(&format!("pardyn simulate: {controller}, ")), "{controller}: {first}");
    }
}

#[test]
fn a_bad_field_is_quoted_in_the_message_and_a_long_one_cut_at_forty_characters() {
    let stderr_of = |row: &str| {
        let text = format!("{POSE_HEADER}\n{}\n{row}\n", home_row());
        let out = pardyn().arg("inverse-kinematics").write_stdin(text).assert().code(1).get_output().clone();
        String::from_utf8(out.stderr).unwrap()
    };
    let msg = stderr_of("0,0,0.1x,0,0,0");
    assert!(msg.contains("line 3, column `z`: `0.1x` is not a number"), "{msg}");
    let long = "abcdefghij".repeat(6);
    let msg = stderr_of(&format!("0,{long},0.11,0,0,0"));
    assert!(msg.contains(&format!("column `y`: `{}…` is not a number", &long[..40])), "{msg}");
    let msg = stderr_of("0,0,inf,0,0,0");
    assert!(msg.contains("column `z`: `inf` is not a finite number"), "{msg}");
}
