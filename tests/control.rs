//! `pardyn control` against `pardyn plant`, two processes on 127.0.0.1: it tracks the reference
//! as `simulate` does once the loop's delay is taken out, trips the watchdog when the plant stops,
//! drops and counts bad datagrams while keeping its rate, stops safely on a reference it cannot
//! take, and flushes its telemetry on SIGTERM.

mod common;

use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;

use common::serial;

fn binary() -> PathBuf {
    assert_cmd::cargo::cargo_bin("pardyn")
}

/// Two distinct free ports on loopback (both held until both are known, then released: the
/// processes bind them right after).
fn ports() -> (String, String) {
    let a = UdpSocket::bind("127.0.0.1:0").unwrap();
    let b = UdpSocket::bind("127.0.0.1:0").unwrap();
    (a.local_addr().unwrap().to_string(), b.local_addr().unwrap().to_string())
}

struct Pair {
    plant: Child,
    control: Child,
    control_addr: String,
}

/// A plant of `model` for `plant_seconds` and a loop with `args`, each on its own port.
fn start(model: &str, plant_seconds: f64, args: &[&str]) -> Pair {
    start_with(model, plant_seconds, &[], args)
}

/// [`start`] with options for the plant too.
fn start_with(model: &str, plant_seconds: f64, plant_args: &[&str], args: &[&str]) -> Pair {
    let (control_addr, plant_addr) = ports();
    let plant = Command::new(binary())
        .args(["plant", "--model", model, "--duration", &plant_seconds.to_string()])
        .args(["--listen", &plant_addr, "--controller", &control_addr])
        .args(plant_args)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let control = Command::new(binary())
        .args(["control", "--model", model, "--robot", &plant_addr, "--listen", &control_addr])
        .args(args)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    Pair { plant, control, control_addr }
}

fn finish(c: Child) -> (Output, String) {
    let out = c.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    (out, err)
}

/// The telemetry: header and rows.
fn telemetry(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head = lines.next().unwrap().split(',').map(String::from).collect();
    let value = |v: &str| if v.is_empty() { f64::NAN } else { v.parse().unwrap() };
    (head, lines.map(|l| l.split(',').map(value).collect()).collect())
}

fn col(head: &[String], name: &str) -> usize {
    head.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"))
}

/// The distance of p from the segment a–b.
fn to_segment(p: &[f64; 3], a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let d: Vec<f64> = (0..3).map(|k| b[k] - a[k]).collect();
    let len2: f64 = d.iter().map(|v| v * v).sum();
    let s = if len2 == 0.0 {
        0.0
    } else {
        ((0..3).map(|k| (p[k] - a[k]) * d[k]).sum::<f64>() / len2).clamp(0.0, 1.0)
    };
    (0..3).map(|k| (p[k] - a[k] - s * d[k]).powi(2)).sum::<f64>().sqrt()
}

/// How far the loop's measurement may be from its reference in time, either way: the robot state
/// is up to a period old when it arrives and the plant steps on its own clock, and the
/// computed-torque loop drives the state it measures, already that old, onto the reference of
/// now, so the plant leads the reference by the state's usual age; a state fresher than usual (the
/// two clocks' race at a cycle's wake) shows the plant a period ahead of the reference.
const LAG_WINDOW: f64 = 0.005;
/// A cycle is quiet when it and the [`QUIET_WINDOW`] before it woke within this of their deadline
/// (s) and used a robot state younger than [`QUIET_AGE`]: a machine's hiccup of milliseconds
/// (seen: 7.9 ms with a build on the other core, 2.2 ms on a quiet machine) holds a stale command
/// over several plant steps, which no controller rides out as simulate's does. The plant's own
/// hiccups are seen in the robot states' timestamps: a plant held up catches up its steps back to
/// back under a stale command; in a quiet window it sent each state within this of its step's
/// deadline too.
const QUIET_LATE: f64 = 3e-4;
/// See [`QUIET_LATE`], s.
const QUIET_AGE: f64 = 1.5e-3;
/// Cycles a hiccup's disturbance takes to die out: the computed-torque loop's error decays as
/// (1 + ωt)e^{−ωt} with ω = 20 rad/s, to 9 % after 0.2 s; 0.25 s at 1 kHz.
const QUIET_WINDOW: usize = 250;
/// Quiet cycles needed to judge the run: a tenth of a second of tracking, each of its cycles
/// held to [`DELAY_FREE_ERROR`] (a wrong loop is off in every cycle: the planted pose rate by
/// 1.86 mm). A CI machine loaded from outside, where SCHED_FIFO does not help, left 80–194 quiet
/// cycles in each of four runs, and 1,000 were asked then.
const QUIET_CYCLES: usize = 100;
/// In quiet cycles, the lag taken out, the measured pose against the reference: the computed-
/// torque loop's own error (simulate: 7.3 µm at most on this circle) plus what a command that
/// lands in the plant anywhere within its step adds (the two processes' clocks are not in phase:
/// each command acts 0 to 1 period later than simulate's would). Measured 2.8–14.9 µm over seven
/// runs of 6 s, three with a busy loop on the other core; the pose rate taken 10 % short, a planted bug, gives
/// 1.86 mm. The raw error, without the
/// lag taken out, is the circle's speed (0.16 m/s) times the state's age: 26–750 µm.
const DELAY_FREE_ERROR: f64 = 5e-5;

/// How long the loop runs the circle, s: long enough that a machine busy with other work (CI
/// installs Python packages beside the tests) still leaves enough quiet cycles; 3 s left 551 and
/// 605 of them there.
const CIRCLE_SECONDS: f64 = 6.0;
/// The loop's and the plant's spin before each deadline, µs: with sleep alone this VM's timer
/// wakeups came 31–39 µs late at the median on some days and about 100 µs on others (p99.9
/// 330 µs, past [`QUIET_LATE`]), and a run of 6 s then left 74–318 quiet cycles; spinning, the
/// wakeups are on time but where the host preempts the process.
const CIRCLE_SPIN: f64 = 300.0;
/// Runs made when the machine was too loaded to judge one (too few quiet cycles): each a new pair
/// of processes, both under SCHED_FIFO where the system permits it (`--realtime`: beside two busy
/// processes on this two-core machine a run left 2,206–4,967 quiet cycles, and none at normal
/// priority).
const QUIET_ATTEMPTS: usize = 6;

/// One run of the circle: its quiet cycles, the worst delay-free error among them and the worst
/// raw error (m), and the loop's summary.
fn circle_run() -> (usize, f64, f64, String) {
    let dir = tempfile::tempdir().unwrap();
    let tel = dir.path().join("telemetry.csv");
    let spin = CIRCLE_SPIN.to_string();
    let p = start_with(
        "preset:gough-stewart",
        CIRCLE_SECONDS + 2.0,
        &["--spin", &spin, "--realtime"],
        &[
            "--spin",
            &spin,
            "--realtime",
            "--builtin",
            "circle",
            "--duration",
            &CIRCLE_SECONDS.to_string(),
            "--telemetry",
            tel.to_str().unwrap(),
        ],
    );
    let (out, err) = finish(p.control);
    finish(p.plant);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("ended: stopped"), "{err}");
    let (head, rows) = telemetry(&tel);
    let (t, state, late, age) =
        (col(&head, "t"), col(&head, "state"), col(&head, "late"), col(&head, "state_age"));
    let (x, r) = (col(&head, "x"), col(&head, "ref_x"));
    // How late the plant sent each state: its clock against its step's deadline (one state per
    // step of 1 ms, numbered from 0).
    let (seq, stamp) = (col(&head, "state_sequence"), col(&head, "state_time"));
    let plant_late = |c: &Vec<f64>| c[stamp] - c[seq] * 1e-3;
    let running: Vec<&Vec<f64>> = rows.iter().filter(|row| row[state] == 1.0).collect();
    let planned = (CIRCLE_SECONDS * 1e3) as usize;
    assert!(running.len() >= planned * 9 / 10, "{} running cycles of {planned}: {err}", running.len());
    // Each measured pose of a quiet cycle against the reference's path over the lag window.
    let (mut worst, mut raw, mut quiet) = (0.0_f64, 0.0_f64, 0);
    for k in QUIET_WINDOW..running.len() {
        let row = running[k];
        let p = [row[x], row[x + 1], row[x + 2]];
        let now = [row[r], row[r + 1], row[r + 2]];
        raw = raw.max(to_segment(&p, &now, &now));
        let window = &running[k - QUIET_WINDOW..=k];
        if !window.iter().all(|c| c[late] < QUIET_LATE && plant_late(c) < QUIET_LATE && c[age] < QUIET_AGE) {
            continue;
        }
        quiet += 1;
        let near = |j: usize| (running[j][t] - row[t]).abs() <= LAG_WINDOW;
        let (mut lo, mut hi) = (k, k);
        while lo > 0 && near(lo - 1) {
            lo -= 1;
        }
        while hi + 1 < running.len() && near(hi + 1) {
            hi += 1;
        }
        let best = (lo..hi)
            .map(|j| {
                let (a, b) = (running[j], running[j + 1]);
                to_segment(&p, &[a[r], a[r + 1], a[r + 2]], &[b[r], b[r + 1], b[r + 2]])
            })
            .fold(f64::INFINITY, f64::min);
        worst = worst.max(best);
    }
    (quiet, worst, raw, err)
}

#[test]
fn the_loop_tracks_the_reference_as_simulate_does_but_for_its_delay() {
    let _serial = serial();
    let (quiet, worst, raw, err) = first_judged(|| {
        let run = circle_run();
        if run.0 < QUIET_CYCLES { Err(format!("only {} quiet cycles: {}", run.0, run.3)) } else { Ok(run) }
    });
    assert!(worst <= DELAY_FREE_ERROR, "lag taken out, the pose is {worst:e} m off (raw {raw:e} m): {err}");
    eprintln!("{quiet} quiet cycles: delay-free error {worst:e} m, raw {raw:e} m");
}

/// The value of the first of up to [`QUIET_ATTEMPTS`] runs that can be judged (`run` says why
/// one cannot: the machine too loaded); the test fails, with every reason, when none could. A
/// judged run is the only one: a wrong loop is never run again.
fn first_judged<T>(mut run: impl FnMut() -> Result<T, String>) -> T {
    let mut loaded = Vec::new();
    for _ in 0..QUIET_ATTEMPTS {
        match run() {
            Ok(judged) => return judged,
            Err(why) => loaded.push(why),
        }
    }
    panic!("the machine was too loaded to judge in {QUIET_ATTEMPTS} runs:\n{}", loaded.join("\n"));
}

#[test]
fn the_watchdog_trips_when_the_plant_stops() {
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    let tel = dir.path().join("t.csv");
    let p = start(
        "preset:rcid",
        0.5,
        &["--builtin", "hold", "--duration", "3", "--telemetry", tel.to_str().unwrap()],
    );
    let (out, err) = finish(p.control);
    finish(p.plant);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("the loop stopped in its safe action: watchdog"), "{err}");
    let (head, rows) = telemetry(&tel);
    let (t, state, reason) = (col(&head, "t"), col(&head, "state"), col(&head, "reason"));
    let first_safe = rows.iter().find(|r| r[state] == 2.0).expect("a safe row");
    assert_eq!(first_safe[reason], 1.0, "the reason is the watchdog");
    // The plant ran 0.5 s from its start (the loop started a little after it): the watchdog of
    // 50 ms trips within a few periods of it.
    assert!((0.45..0.75).contains(&first_safe[t]), "tripped at {} s", first_safe[t]);
    // Then the safe action until the end, and the loop ended after its 0.2 s ramp.
    assert!(rows.iter().filter(|r| r[t] > first_safe[t]).all(|r| r[state] == 2.0));
    assert!(rows.last().unwrap()[t] - first_safe[t] < 0.3);
}

#[test]
fn bad_datagrams_are_dropped_and_counted_while_the_loop_keeps_its_rate() {
    let _serial = serial();
    // A monitor hears the loop's status.
    let monitor = UdpSocket::bind("127.0.0.1:0").unwrap();
    monitor.set_read_timeout(Some(Duration::from_millis(100))).unwrap();
    let monitor_addr = monitor.local_addr().unwrap().to_string();
    let p = start(
        "preset:hexaglide",
        4.0,
        &["--builtin", "hold", "--duration", "1.5", "--status", &monitor_addr, "--status-rate", "20"],
    );
    let listener = std::thread::spawn(move || {
        let mut statuses = Vec::new();
        let mut buf = [0u8; 2048];
        let begun = std::time::Instant::now();
        while begun.elapsed() < Duration::from_secs(4) {
            if let Ok(n) = monitor.recv(&mut buf) {
                match pardyn::protocol::decode(&buf[..n], None) {
                    Ok((_, pardyn::protocol::Message::Status(s))) => statuses.push(s),
                    other => panic!("the monitor got {other:?}"),
                }
            }
        }
        statuses
    });
    let stranger = UdpSocket::bind("127.0.0.1:0").unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let mut junk = 0;
    let mut seed = 0x9E37_79B9_7F4A_7C15_u64;
    for k in 0..300 {
        // Random lengths and bytes, and some valid-looking headers with a broken body.
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let len = (seed % 250) as usize;
        let mut d: Vec<u8> = (0..len).map(|i| (seed >> (i % 56)) as u8).collect();
        if k % 3 == 0 && len > 8 {
            d[..4].copy_from_slice(b"PDYN");
            d[4] = 1;
        }
        stranger.send_to(&d, &p.control_addr).unwrap();
        junk += 1;
        std::thread::sleep(Duration::from_micros(500));
    }
    let (out, err) = finish(p.control);
    finish(p.plant);
    assert!(out.status.success(), "{err}");
    assert!(err.contains(&format!("{junk} datagrams dropped ({junk} wrong peer")), "{err}");
    // Without --telemetry nothing is queued for a writer, so nothing is lost either.
    assert!(err.contains("telemetry not written;") && !err.contains("rows lost"), "{err}");
    // 1.7 s at 1 kHz (the run and the ramp): every cycle ran.
    let cycles: u64 = err.split(" cycles at").next().unwrap().rsplit(' ').next().unwrap().parse().unwrap();
    assert!((1650..=1750).contains(&cycles), "{cycles} cycles: {err}");
    // The status: 20 a second over the 1.7 s and a last one at the end, stopped, with the
    // summary's counts.
    use pardyn::protocol::LoopState;
    let statuses = listener.join().unwrap();
    assert!((30..=36).contains(&statuses.len()), "{} statuses", statuses.len());
    assert!(statuses.windows(2).all(|w| w[1].cycles > w[0].cycles), "the cycles count up");
    assert!(statuses[statuses.len() / 2].state == LoopState::Running, "{:?}", statuses[statuses.len() / 2]);
    let last = statuses.last().unwrap();
    assert_eq!((last.state, last.reason, last.cycles), (LoopState::Stopped, 9, cycles), "{last:?}");
    assert_eq!(last.dropped.total(), junk, "{last:?}");
    assert!(err.contains(&format!("{} robot states", last.states)), "{last:?}: {err}");
}

#[test]
fn a_reference_the_robot_cannot_take_is_refused_before_anything_is_sent() {
    let _serial = serial();
    // From home straight up by 0.6 m in 1.5 s: the legs reach their strokes' soft limits (2 % of
    // the span from the end, at z ≈ 2.02 m) on the way, at about 1.05 s.
    let dir = tempfile::tempdir().unwrap();
    let traj = dir.path().join("up.csv");
    let home = 1.6; // the Gough–Stewart's home z
    std::fs::write(
        &traj,
        format!("t,x,y,z,psi,theta,phi\n0,0,0,{home},0,0,0\n1.5,0,0,{},0,0,0\n", home + 0.6),
    )
    .unwrap();
    let tel = dir.path().join("t.csv");
    let p = start(
        "preset:gough-stewart",
        1.0,
        &["--trajectory", traj.to_str().unwrap(), "--telemetry", tel.to_str().unwrap()],
    );
    let (out, err) = finish(p.control);
    let (_, plant) = finish(p.plant);
    assert!(!out.status.success(), "{err}");
    assert!(err.contains("the reference cannot be commanded: at t = 1.0"), "{err}");
    assert!(err.contains("in its stroke's soft limit") && err.contains("nothing was sent"), "{err}");
    assert!(plant.contains(" 0 commands used"), "{plant}");
    assert!(!tel.exists(), "no telemetry of a run that did not start");
}

#[test]
fn sigterm_flushes_the_telemetry_and_ends_with_the_summary() {
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    let tel = dir.path().join("t.csv");
    let p = start(
        "preset:rcid",
        10.0,
        &["--builtin", "hold", "--duration", "30", "--telemetry", tel.to_str().unwrap()],
    );
    std::thread::sleep(Duration::from_millis(700));
    let status = Command::new("kill").args(["-TERM", &p.control.id().to_string()]).status().unwrap();
    assert!(status.success());
    let (out, err) = finish(p.control);
    let mut plant = p.plant;
    let _ = plant.kill();
    let _ = plant.wait();
    assert!(out.status.success(), "{err}");
    assert!(err.contains("ended: stopped by a signal"), "{err}");
    let cycles: usize = err.split(" cycles at").next().unwrap().rsplit(' ').next().unwrap().parse().unwrap();
    let (head, rows) = telemetry(&tel);
    assert_eq!(rows.len(), cycles, "every cycle's row written");
    // No temporary left beside it.
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left.len(), 1, "{left:?}");
    view_plays_the_telemetry(&tel, &head, &rows);
}

/// `pardyn view --simulation` plays a telemetry file: its frames are the rows' times, poses and
/// forces as the CSV holds them (every row while there are fewer than the page's frame limit).
fn view_plays_the_telemetry(tel: &Path, head: &[String], rows: &[Vec<f64>]) {
    let out = Command::new(binary()).args(["view", "--simulation"]).arg(tel).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let html = String::from_utf8(out.stdout).unwrap();
    let start = html.find("id=\"scene-data\">").unwrap() + "id=\"scene-data\">".len();
    let end = start + html[start..].find("</script>").unwrap();
    let scene: serde_json::Value = serde_json::from_str(&html[start..end]).unwrap();
    let frames = scene["frames"].as_array().unwrap();
    assert_eq!(frames.len(), rows.len(), "one frame per telemetry row");
    let pose = ["x", "y", "z", "psi", "theta", "phi"].map(|n| col(head, n));
    let tau: Vec<usize> = (1..=6).map(|i| col(head, &format!("tau{i}"))).collect();
    for (frame, row) in frames.iter().zip(rows) {
        let of = |key: &str| -> Vec<f64> {
            frame[key].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()
        };
        assert_eq!(frame["t"].as_f64().unwrap(), row[col(head, "t")]);
        assert_eq!(of("x"), pose.map(|c| row[c]).to_vec());
        assert_eq!(of("tau"), tau.iter().map(|&c| row[c]).collect::<Vec<_>>());
    }
}

#[test]
fn with_a_key_only_the_robot_that_has_it_is_heard() {
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    std::fs::write(&a, b"a shared key of 32 bytes, random").unwrap();
    std::fs::write(&b, b"another key, also 32 bytes long!").unwrap();
    let (control_addr, plant_addr) = ports();
    let spawn = |cmd: &[&str]| Command::new(binary()).args(cmd).stderr(Stdio::piped()).spawn().unwrap();
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    // A plant with key `a` and a loop with `key`, each with its summary.
    let pair = |key: &str| {
        let plant_args = ["plant", "--listen", &plant_addr, "--controller", &control_addr, "--duration", "2"];
        let plant = spawn(&[&plant_args[..], &["--key", a]].concat());
        let control_args =
            ["control", "--robot", &plant_addr, "--listen", &control_addr, "--duration", "0.5"];
        let control = spawn(&[&control_args[..], &["--key", key]].concat());
        let (out, err) = finish(control);
        let (_, plant_err) = finish(plant);
        (out, err, plant_err)
    };
    // The same key: the loop runs.
    let (out, err, _) = pair(a);
    assert!(out.status.success(), "{err}");
    assert!(err.contains(" 0 datagrams dropped"), "{err}");
    // Another key: every robot state fails the MAC, and the loop says it never heard the robot.
    let (out, err, plant_err) = pair(b);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("no robot state came from"), "{err}");
    let macs: u64 = err.split(" MAC,").next().unwrap().rsplit(' ').next().unwrap().parse().unwrap();
    assert!(macs >= 400, "{macs} MAC drops in 0.7 s at 1 kHz: {err}");
    // Nothing reached the plant either: the loop commands nothing before it hears the robot.
    assert!(plant_err.contains(" 0 commands used"), "{plant_err}");
}

/// The smoothing limits given to the loop in the setpoint test (m/s, m/s², m/s³): each binds on
/// a 0.1 m jump (a²/j = 0.05 < v, and the jump is long enough to cruise: 0.1 m takes 0.75 s).
const SMOOTH: [f64; 3] = [0.2, 1.0, 20.0];
/// The finite differences of the logged reference against those limits: the reference's pose
/// is written shortest-round-trip, so the third difference over 1 ms periods carries ~1e-15 m /
/// 1e-9 s³ of rounding, 1e-6 m/s³; the slack covers it.
const SMOOTH_SLACK: f64 = 1e-3;

#[test]
fn setpoint_jumps_are_smoothed_within_the_limits_and_a_silent_source_trips_its_watchdog() {
    use pardyn::protocol::{MAX_PACKET, Message, Setpoint, encode};
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    let tel = dir.path().join("t.csv");
    let (source_addr, listen_addr) = ports();
    let smooth = format!("{},{},{}", SMOOTH[0], SMOOTH[1], SMOOTH[2]);
    let p = start(
        "preset:gough-stewart",
        4.0,
        &[
            "--setpoints",
            &source_addr,
            "--setpoint-listen",
            &listen_addr,
            "--smooth-linear",
            &smooth,
            "--duration",
            "3",
            "--telemetry",
            tel.to_str().unwrap(),
        ],
    );
    // A 50 Hz source that jumps 0.1 m up at 0.3 s, sends one pose far beyond the strokes at
    // 1.0 s, jumps 0.05 m sideways at 1.2 s and goes silent at 2.0 s.
    let source = UdpSocket::bind(&source_addr).unwrap();
    let home = 1.6; // the Gough–Stewart's home z
    let mut out = [0u8; MAX_PACKET];
    let begun = std::time::Instant::now();
    let mut sequence = 0;
    while begun.elapsed().as_secs_f64() < 2.0 {
        let t = begun.elapsed().as_secs_f64();
        let mut x = [0.0, 0.0, home, 0.0, 0.0, 0.0];
        if t >= 0.3 {
            x[2] = home + 0.1;
        }
        if t >= 1.2 {
            x[1] = 0.05;
        }
        if (1.0..1.02).contains(&t) {
            x[2] = home + 1.0;
        }
        let sp =
            Setpoint { x, x_dot: [0.0; 6], x_ddot: [0.0; 6], rates_valid: false, accelerations_valid: false };
        let n = encode(&Message::Setpoint(sp), sequence, (t * 1e9) as u64, None, &mut out);
        sequence += 1;
        source.send_to(&out[..n], &listen_addr).unwrap();
        std::thread::sleep(Duration::from_millis(20));
    }
    let (out, err) = finish(p.control);
    finish(p.plant);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("the loop stopped in its safe action: setpoint watchdog"), "{err}");
    assert!(err.contains(", 1 refused"), "the pose beyond the strokes is refused: {err}");
    let (head, rows) = telemetry(&tel);
    let (t, state, reason) = (col(&head, "t"), col(&head, "state"), col(&head, "reason"));
    let (x, r) = (col(&head, "x"), col(&head, "ref_x"));
    let running: Vec<&Vec<f64>> = rows.iter().filter(|row| row[state] == 1.0).collect();
    // The reference's own differences, one period apart, within the limits on y and z.
    let period = 1e-3;
    let (mut v, mut a, mut j) = ([0.0_f64; 3], [0.0_f64; 3], [0.0_f64; 3]);
    for w in running.windows(4) {
        for k in 0..3 {
            let p: Vec<f64> = w.iter().map(|c| c[r + k]).collect();
            v[k] = v[k].max(((p[3] - p[2]) / period).abs());
            a[k] = a[k].max(((p[3] - 2.0 * p[2] + p[1]) / period.powi(2)).abs());
            j[k] = j[k].max(((p[3] - 3.0 * p[2] + 3.0 * p[1] - p[0]) / period.powi(3)).abs());
        }
    }
    for k in 1..3 {
        assert!(v[k] <= SMOOTH[0] * (1.0 + SMOOTH_SLACK), "axis {k}: speed {} m/s", v[k]);
        assert!(a[k] <= SMOOTH[1] * (1.0 + SMOOTH_SLACK), "axis {k}: acceleration {} m/s²", a[k]);
        assert!(j[k] <= SMOOTH[2] * (1.0 + SMOOTH_SLACK), "axis {k}: jerk {} m/s³", j[k]);
    }
    // The limits were reached: the jumps were smoothed, not passed on slowly by chance.
    assert!(v[2] > 0.95 * SMOOTH[0] && a[2] > 0.95 * SMOOTH[1], "z: {} m/s, {} m/s²", v[2], a[2]);
    assert!(j[2] > 0.95 * SMOOTH[2], "z: {} m/s³", j[2]);
    // Never beyond the targets (the far pose refused), both reached, and the platform there.
    let highest = running.iter().map(|c| c[r + 2]).fold(f64::MIN, f64::max);
    assert!(highest <= home + 0.1 + 1e-9, "the reference rose to {highest}");
    let before_silence: Vec<&&Vec<f64>> = running.iter().filter(|c| (1.9..2.0).contains(&c[t])).collect();
    assert!(!before_silence.is_empty());
    for c in before_silence {
        assert!(
            (c[r + 1] - 0.05).abs() < 1e-9 && (c[r + 2] - home - 0.1).abs() < 1e-9,
            "ref {:?}",
            &c[r..r + 3]
        );
        assert!(
            (c[x + 1] - 0.05).abs() < 1e-3 && (c[x + 2] - home - 0.1).abs() < 1e-3,
            "pose {:?}",
            &c[x..x + 3]
        );
    }
    // The source went silent at about 2.0 s (the loop started a little after this test's clock):
    // the setpoint watchdog of 250 ms trips within a few periods of 2.25 s.
    let first_safe = rows.iter().find(|c| c[state] == 2.0).expect("a safe row");
    assert_eq!(first_safe[reason], 10.0, "the reason is the setpoint watchdog");
    assert!((2.1..2.45).contains(&first_safe[t]), "tripped at {} s", first_safe[t]);
}

/// One cycle of `lp` at time `t` (s) against the library's plant, without processes: the plant's
/// robot state in, the cycle, its command to the plant, and the plant 1 ms on (two RK4 steps).
fn cycle_against(
    lp: &mut pardyn::control_loop::ControlLoop,
    plant: &mut pardyn::plant::Plant,
    t: f64,
) -> pardyn::control_loop::Cycle {
    lp.receive(plant.robot_state().unwrap(), t);
    let c = lp.cycle(t);
    plant.command(c.command.unwrap());
    plant.advance(1e-3, 2).unwrap();
    c
}

/// The loop's own stroke check, behind the check of the whole reference (which refuses such a
/// reference before the command line runs it): driven here without processes, the cycle against
/// the library's plant, on the reference that rises into the soft limit.
#[test]
fn the_stroke_soft_limit_stops_the_loop_and_the_safe_hold_brakes() {
    use nalgebra::Vector6;
    use pardyn::control_loop::{ControlLoop, LoopSettings, Reason, ReferenceFault, check_reference};
    use pardyn::plant::Plant;
    use pardyn::protocol::LoopState;
    use pardyn::simulate::{ControllerKind, Gains, build_controller};
    use pardyn::trajectory::Table;

    let model = pardyn::Model::preset("gough-stewart").unwrap();
    let home = model.home_pose();
    let up = home + Vector6::new(0.0, 0.0, 0.6, 0.0, 0.0, 0.0);
    let reference = Table::new(vec![0.0, 1.5], vec![home, up], None).unwrap();
    let settings = LoopSettings::for_model(&model);
    let ReferenceFault::Pose { t: t_fault, .. } =
        check_reference(&model, &settings, &reference, 1e-3).unwrap_err()
    else {
        panic!("a pose fault")
    };
    let controller = build_controller(&model, ControllerKind::ComputedTorque, &Gains::default()).unwrap();
    let mut lp = ControlLoop::new(model.clone(), controller, Box::new(reference), settings);
    let mut plant = Plant::new(model);
    let (mut tripped, mut q_at_trip) = (None, 0.0);
    let mut q1 = 0.0;
    for k in 0..2500 {
        let t = f64::from(k) * 1e-3;
        let c = cycle_against(&mut lp, &mut plant, t);
        q1 = c.q[0];
        if c.state == LoopState::Safe && tripped.is_none() {
            (tripped, q_at_trip) = (Some(t), q1);
        }
    }
    assert_eq!(lp.reason(), Reason::Stroke);
    // The loop trips where the check of the whole reference said, but for the loop's lag.
    let t = tripped.unwrap();
    assert!((t - t_fault).abs() < 0.05, "tripped at {t} s, the reference leaves at {t_fault} s");
    // The safe hold brakes the platform: the actuators stop moving up within a centimetre.
    assert!(q1 - q_at_trip < 0.01, "leg 1 went on {} m in the safe action", q1 - q_at_trip);
}

/// The loop's force clamp and speed fault, per actuator, driven without processes like the test
/// above: on the circle, actuator 2's limit below the force that holds the platform (every
/// command clamped to it, the cycle saying so) and the others' far above (never clamped); then a
/// speed limit on actuator 3 alone, half its top speed on the circle, which trips the loop at the
/// first cycle whose measured rate passes it, and not before.
#[test]
fn the_force_limit_clamps_and_the_speed_limit_stops_each_actuator() {
    use nalgebra::Vector6;
    use pardyn::control_loop::{ControlLoop, LoopSettings, Reason};
    use pardyn::plant::Plant;
    use pardyn::protocol::LoopState;
    use pardyn::simulate::{ControllerKind, Gains, build_controller};
    use pardyn::trajectory::Circle;

    let model = pardyn::Model::preset("gough-stewart").unwrap();
    let home = model.home_pose();
    let [radius, _] = pardyn::task_space::task_workspace(&model);
    let circle = || Circle { centre: home, radius: 0.5 * radius, frequency: 0.5, duration: 2.0, ramp: 0.2 };
    let controller = || build_controller(&model, ControllerKind::ComputedTorque, &Gains::default()).unwrap();
    let zero = Vector6::zeros();
    let hold = pardyn::inverse_dynamics_fast(&model, &home, &zero, &zero, None).unwrap();

    let mut settings = LoopSettings::for_model(&model);
    let limit: [f64; 6] =
        std::array::from_fn(|i| if i == 1 { 0.5 * hold[1].abs() } else { 10.0 * hold[i].abs() });
    settings.force_limit = Some(limit);
    settings.speed_limit = None;
    let mut lp = ControlLoop::new(model.clone(), controller(), Box::new(circle()), settings);
    let mut plant = Plant::new(model.clone());
    for k in 0..60 {
        let c = cycle_against(&mut lp, &mut plant, f64::from(k) * 1e-3);
        if c.state != LoopState::Running {
            continue;
        }
        assert_eq!(c.tau[1].abs(), limit[1], "cycle {k}: actuator 2 at {} N", c.tau[1]);
        assert!(c.saturated, "cycle {k}");
        for i in [0, 2, 3, 4, 5] {
            assert!(
                c.tau[i].abs() < limit[i],
                "cycle {k}: actuator {} at {} N of {}",
                i + 1,
                c.tau[i],
                limit[i]
            );
        }
    }
    assert_eq!(lp.state(), LoopState::Running, "{:?}", lp.reason());

    // The top speed of actuator 3 on the circle, unlimited, under force limits that never bind.
    let mut free = LoopSettings::for_model(&model);
    let loose: [f64; 6] = std::array::from_fn(|i| 10.0 * hold[i].abs());
    (free.speed_limit, free.force_limit) = (None, Some(loose));
    let mut lp = ControlLoop::new(model.clone(), controller(), Box::new(circle()), free);
    let mut plant = Plant::new(model.clone());
    let top = (0..2200)
        .map(|k| {
            let c = cycle_against(&mut lp, &mut plant, f64::from(k) * 1e-3);
            assert!(!c.saturated, "cycle {k}: nothing to clamp, τ = {:?}", c.tau);
            assert!((0..6).all(|i| c.tau[i].abs() < loose[i]), "cycle {k}: τ = {:?}", c.tau);
            c.q_dot[2].abs()
        })
        .fold(0.0, f64::max);
    let mut limited = LoopSettings::for_model(&model);
    let speed: [f64; 6] = std::array::from_fn(|i| if i == 2 { 0.5 * top } else { 100.0 * top });
    limited.speed_limit = Some(speed);
    let mut lp = ControlLoop::new(model.clone(), controller(), Box::new(circle()), limited);
    let mut plant = Plant::new(model);
    let mut tripped = None;
    for k in 0..2200 {
        let c = cycle_against(&mut lp, &mut plant, f64::from(k) * 1e-3);
        let over = (0..6).any(|i| c.q_dot[i].abs() > speed[i]);
        if tripped.is_none() {
            if c.state == LoopState::Safe {
                assert!(over && c.q_dot[2].abs() > speed[2], "cycle {k} tripped at q̇ = {:?}", c.q_dot);
                tripped = Some(k);
            } else {
                assert!(!over, "cycle {k} ran at q̇ = {:?} past {speed:?}", c.q_dot);
            }
        }
    }
    assert!(tripped.is_some(), "actuator 3 reached {top} m/s, the limit {} m/s", speed[2]);
    assert_eq!(lp.reason(), Reason::Speed);
}

/// The robot watchdog, from the loop's side: a robot not yet heard makes the starting loop say
/// why (reason 1) without commanding anything; once it is heard the loop runs and the reason
/// is none again (a run that began before its plant was up said "watchdog" all through,
/// `tests/mujoco/loop.py`); a robot that falls silent while the loop runs latches the safe
/// action with that reason, first in the cycle after the watchdog time.
#[test]
fn the_watchdog_waits_for_the_robot_then_trips_when_it_falls_silent() {
    use pardyn::control_loop::{ControlLoop, LoopSettings, Reason};
    use pardyn::plant::Plant;
    use pardyn::protocol::LoopState;
    use pardyn::simulate::{ControllerKind, Gains, build_controller};
    use pardyn::trajectory::Circle;

    let model = pardyn::Model::preset("gough-stewart").unwrap();
    let home = model.home_pose();
    let [radius, _] = pardyn::task_space::task_workspace(&model);
    let circle = Circle { centre: home, radius: 0.5 * radius, frequency: 0.5, duration: 2.0, ramp: 0.2 };
    let controller = build_controller(&model, ControllerKind::ComputedTorque, &Gains::default()).unwrap();
    let settings = LoopSettings::for_model(&model);
    let watchdog = settings.watchdog;
    let mut lp = ControlLoop::new(model.clone(), controller, Box::new(circle), settings);
    let mut plant = Plant::new(model);
    let period = 1e-3;
    let silent = (2.0 * watchdog / period).round() as u32;
    for k in 0..silent {
        let t = f64::from(k) * period;
        let c = lp.cycle(t);
        assert_eq!(c.state, LoopState::Starting, "cycle {k}");
        assert!(c.command.is_none(), "cycle {k}: a command to a robot never heard");
        let want = if t > watchdog { Reason::Watchdog } else { Reason::None };
        assert_eq!(lp.reason(), want, "cycle {k} at {t} s, the watchdog at {watchdog} s");
    }
    let heard = silent + 20;
    for k in silent..heard {
        let c = cycle_against(&mut lp, &mut plant, f64::from(k) * period);
        assert_eq!((c.state, lp.reason()), (LoopState::Running, Reason::None), "cycle {k}, the robot heard");
    }
    // The robot falls silent: its last state was taken at the last cycle above.
    let last = f64::from(heard - 1) * period;
    for k in heard..heard + silent {
        let t = f64::from(k) * period;
        let c = lp.cycle(t);
        let want = if t - last > watchdog {
            (LoopState::Safe, Reason::Watchdog)
        } else {
            (LoopState::Running, Reason::None)
        };
        assert_eq!((c.state, lp.reason()), want, "cycle {k}, {} s after the last state", t - last);
    }
}

/// A cycle that has no newer robot state than the last cycle's (a state and a deadline
/// straddling each other, a lost datagram) holds the command computed from that state while the
/// reference moves on. Acting on the older pose against the reference of now would command a
/// correction of the reference's speed times a period (160 µm on this circle at 1 kHz), a kick
/// to the robot each time: MuJoCo's plant was tracked 119 µm RMS instead of 7.5 µm when one
/// cycle in ten of the loop's went so (`tests/mujoco/loop.py`). Every third cycle here gets no
/// new state.
#[test]
fn a_cycle_without_a_new_state_holds_the_command_of_the_last() {
    use pardyn::control_loop::{ControlLoop, LoopSettings};
    use pardyn::plant::Plant;
    use pardyn::protocol::LoopState;
    use pardyn::simulate::{ControllerKind, Gains, build_controller};
    use pardyn::trajectory::Circle;
    // The tracking error with a third of the states missing, against that with every state:
    // measured 1.7 times (9.0 against 5.3 µm RMS); 12.5 times (66 µm) when the controller acts
    // on the older pose, and 3.8 times (20 µm) when that pose is first advanced by its age at
    // its measured rates (the rates a period old).
    const TRACKING_RATIO: f64 = 2.5;

    let model = pardyn::Model::preset("gough-stewart").unwrap();
    let [radius, _] = pardyn::task_space::task_workspace(&model);
    let circle =
        Circle { centre: model.home_pose(), radius: 0.5 * radius, frequency: 0.5, duration: 2.0, ramp: 0.2 };
    let run = |skip: bool| {
        let controller = build_controller(&model, ControllerKind::ComputedTorque, &Gains::default()).unwrap();
        let settings = LoopSettings::for_model(&model);
        let mut lp = ControlLoop::new(model.clone(), controller, Box::new(circle.clone()), settings);
        let mut plant = Plant::new(model.clone());
        let (mut sum, mut n, mut held) = (0.0, 0, 0);
        let mut last: Option<pardyn::control_loop::Cycle> = None;
        for k in 0..2000 {
            let t = f64::from(k) * 1e-3;
            let missing = skip && k % 3 == 1;
            if !missing {
                lp.receive(plant.robot_state().unwrap(), t);
            }
            let c = lp.cycle(t);
            assert_ne!(c.state, LoopState::Safe, "cycle {k}: {:?}", lp.reason());
            if let Some(before) = last.as_ref().filter(|b| missing && b.state == LoopState::Running) {
                assert_eq!(c.tau, before.tau, "cycle {k}: the command of the cycle before, held");
                assert_eq!(c.x, before.x, "cycle {k}: the pose of the last state");
                assert!(c.x_ref != before.x_ref, "cycle {k}: the reference moves on");
                held += 1;
            } else if k > 0 && c.state == LoopState::Running {
                let before = last.as_ref().unwrap();
                assert!(c.tau != before.tau, "cycle {k}: a new state, a new command");
            }
            if t > 0.3 {
                let truth = plant.state().x;
                sum += (truth.fixed_rows::<3>(0) - c.x_ref.fixed_rows::<3>(0)).norm_squared();
                n += 1;
            }
            plant.command(c.command.unwrap());
            plant.advance(1e-3, 2).unwrap();
            last = Some(c);
        }
        assert_eq!(lp.state(), LoopState::Running, "{:?}", lp.reason());
        ((sum / f64::from(n)).sqrt(), held)
    };
    let (every, _) = run(false);
    let (gaps, held) = run(true);
    assert!(held > 600, "{held} cycles held");
    assert!(gaps <= TRACKING_RATIO * every, "tracking {gaps:.2e} m RMS with gaps, {every:.2e} m without");
}

/// Position mode (`--command position`, for drives that close their own position loop): every
/// command carries the reference's actuator positions (the legs' lengths |x + R p_i − b_i| of
/// the Gough–Stewart's reference pose, formed here), their rates (central differences of those
/// lengths along the reference) and the reference's inverse dynamics as the feedforward force;
/// the library's plant, whose drives close the loop on them, follows the circle.
#[test]
fn position_mode_commands_the_references_actuator_positions_with_the_feedforward() {
    use nalgebra::Vector3;
    use pardyn::control_loop::{ControlLoop, LoopSettings};
    use pardyn::plant::Plant;
    use pardyn::protocol::{CommandMode, LoopState};
    use pardyn::simulate::{ControllerKind, Gains, build_controller};
    use pardyn::trajectory::{Circle, Trajectory};
    // The legs' lengths: the loop's inverse kinematics against the test's, both exact (rounding
    // of lengths near 1 m).
    const LENGTH: f64 = 1e-12;
    // Their rates against central differences over ±1 µs: the truncation h² l‴/6 and rounding
    // 1e-16/h (about 1e-10 m/s).
    const RATE: f64 = 1e-8;
    // The feedforward against the fast inverse dynamics of the same state (rounding in kN).
    const FORCE: f64 = 1e-9;
    // The drives' own PD on the reference with the feedforward: measured 47 µm at worst on this
    // circle (the plant's default drive gains); bound 0.2 mm.
    const TRACKING: f64 = 2e-4;

    let model = pardyn::Model::preset("gough-stewart").unwrap();
    let [radius, _] = pardyn::task_space::task_workspace(&model);
    let circle =
        Circle { centre: model.home_pose(), radius: 0.5 * radius, frequency: 0.5, duration: 2.0, ramp: 0.2 };
    let lengths = |x: &nalgebra::Vector6<f64>| {
        let (p, r) = (Vector3::new(x[0], x[1], x[2]), pardyn::kinematics::rotation(x[3], x[4], x[5]));
        let m = model.mechanism();
        nalgebra::Vector6::from_fn(|i, _| (p + r * m.platform_point(i) - m.base_point(i)).norm())
    };
    let controller = build_controller(&model, ControllerKind::Feedforward, &Gains::default()).unwrap();
    let mut settings = LoopSettings::for_model(&model);
    settings.position_mode = true;
    let mut lp = ControlLoop::new(model.clone(), controller, Box::new(circle.clone()), settings);
    let mut plant = Plant::new(model.clone());
    let (mut worst, mut commands) = (0.0f64, 0);
    for k in 0..2000 {
        let t = f64::from(k) * 1e-3;
        if k % 3 != 1 {
            lp.receive(plant.robot_state().unwrap(), t);
        }
        let c = lp.cycle(t);
        assert_eq!(c.state, LoopState::Running, "cycle {k}: {:?}", lp.reason());
        let command = c.command.unwrap();
        assert_eq!(command.mode, CommandMode::Position, "cycle {k}");
        let r = circle.sample(t);
        let (q, q_dot) = (nalgebra::Vector6::from(command.q), nalgebra::Vector6::from(command.q_dot));
        assert!((q - lengths(&r.x)).amax() <= LENGTH, "cycle {k}: q {q:?}");
        let h = 1e-6;
        let fd = (lengths(&circle.sample(t + h).x) - lengths(&circle.sample(t - h).x)) / (2.0 * h);
        assert!((q_dot - fd).amax() <= RATE, "cycle {k}: q̇ {q_dot:?} against {fd:?}");
        let ff = pardyn::inverse_dynamics_fast(&model, &r.x, &r.x_dot, &r.x_ddot, None).unwrap();
        let tau = nalgebra::Vector6::from(command.tau);
        assert!((tau - ff).amax() <= FORCE * ff.amax(), "cycle {k}: τ {tau:?} against {ff:?}");
        worst = worst.max((plant.state().x.fixed_rows::<3>(0) - r.x.fixed_rows::<3>(0)).norm());
        plant.command(command);
        plant.advance(1e-3, 2).unwrap();
        commands += 1;
    }
    assert_eq!(commands, 2000);
    assert!(worst <= TRACKING, "the plant {worst:.2e} m from the reference at worst");
}

/// `--command position` through the binary: refused with another controller than the
/// feedforward (nothing sent), and against `pardyn plant`, whose drives close the loop on the
/// positions, the platform follows the circle.
#[test]
fn the_command_line_runs_position_mode_against_the_plant() {
    // The loop's pose against the reference of its own cycle: the drives' lag (47 µm in process)
    // plus the circle's speed times the state's age and the command's delay (measured 0.45 mm at
    // worst); bound 2 mm, a loaded machine's older states included (the `builtin circle` the
    // plant follows is centimetres across: a loop that lost it is far past that).
    const RAW_TRACKING: f64 = 2e-3;
    // A run is judged when neither process stalled for longer than this, s (0.8 mm of the
    // circle at 0.16 m/s): past it the error is the machine's, not the loop's.
    const POSITION_STALL: f64 = 5e-3;
    let refused = Command::new(binary())
        .args(["control", "--model", "preset:gough-stewart", "--command", "position", "--duration", "0.1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success() && err.contains("--controller feedforward"), "{err}");

    let _serial = serial();
    let (out, err, running, worst) = first_judged(|| {
        let dir = tempfile::tempdir().unwrap();
        let tel = dir.path().join("position.csv");
        let args = ["--command", "position", "--controller", "feedforward", "--builtin", "circle"];
        let tel_args = ["--duration", "1.5", "--realtime", "--telemetry", tel.to_str().unwrap()];
        let p = start_with("preset:gough-stewart", 3.5, &["--realtime"], &[&args[..], &tel_args].concat());
        let (out, err) = finish(p.control);
        finish(p.plant);
        let (head, rows) = telemetry(&tel);
        let (t, state, x, r) = (col(&head, "t"), col(&head, "state"), col(&head, "x"), col(&head, "ref_x"));
        let (late, age) = (col(&head, "late"), col(&head, "state_age"));
        let running = rows.iter().filter(|c| c[state] == 1.0).count();
        let judged: Vec<&Vec<f64>> = rows.iter().filter(|c| c[state] == 1.0 && c[t] > 0.3).collect();
        // A stall of either process (a cycle late, a state old) by more than POSITION_STALL: the
        // raw error grows by the circle's speed times it, and a long one trips the watchdog.
        let stall = judged.iter().map(|c| c[late].max(c[age])).fold(0.0, f64::max);
        if stall > POSITION_STALL || err.contains("ended: watchdog") {
            return Err(format!("a stall of {stall:.1e} s: {err}"));
        }
        let worst = judged
            .iter()
            .map(|c| {
                ((c[x] - c[r]).powi(2) + (c[x + 1] - c[r + 1]).powi(2) + (c[x + 2] - c[r + 2]).powi(2)).sqrt()
            })
            .fold(0.0, f64::max);
        Ok((out, err, running, worst))
    });
    assert!(out.status.success() && err.contains("ended: stopped"), "{err}");
    assert!(running > 1200, "{running} running cycles: {err}");
    assert!(worst <= RAW_TRACKING, "the pose {worst:.2e} m from the reference at worst: {err}");
}

#[test]
fn a_reference_too_long_to_check_is_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let traj = dir.path().join("long.csv");
    std::fs::write(&traj, "t,x,y,z,psi,theta,phi\n0,0,0,1.6,0,0,0\n1e9,0,0,1.6,0,0,0\n").unwrap();
    let out = Command::new(binary())
        .args(["control", "--model", "preset:gough-stewart", "--trajectory", traj.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("the reference lasts 1e9 s: at one pose every 0.001 s that is more than 1e7 poses"),
        "{err}"
    );
}

/// The streaming options mean nothing without a source: given without `--setpoints`, each is
/// refused before anything is bound or sent, rather than ignored (a smoothing limit a user
/// believes in would not be applied).
#[test]
fn the_setpoint_options_without_setpoints_are_refused() {
    for (option, value) in [
        ("--smooth-linear", "1,2"),
        ("--smooth-angular", "1,10,100"),
        ("--setpoint-watchdog", "100"),
        ("--setpoint-listen", "127.0.0.1:47999"),
    ] {
        let out =
            Command::new(binary()).args(["control", option, value, "--duration", "0.05"]).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{option}: {err}");
        assert!(err.contains("--setpoints <ADDR>"), "{option}: {err}");
    }
}

/// A robot state that jumps (an encoder glitch, a pose forward kinematics takes to another
/// assembly mode or far from the last) stops the loop in the safe hold with reason 3, and a pose
/// beyond the conditioning bound with reason 4; both latch, and the safe hold's forces are the
/// static ones at the last good pose. Driven without processes, against the library's plant.
#[test]
fn a_branch_jump_and_a_singular_pose_stop_the_loop_safely() {
    use nalgebra::Vector6;
    use pardyn::control_loop::{ControlLoop, LoopSettings, Reason};
    use pardyn::dynamics::inverse_dynamics_fast;
    use pardyn::kinematics::PoseKinematics;
    use pardyn::plant::Plant;
    use pardyn::protocol::{CommandMode, LoopState, RobotState};
    use pardyn::simulate::{ControllerKind, Gains, build_controller};
    use pardyn::trajectory::Table;

    let model = pardyn::Model::preset("gough-stewart").unwrap();
    let home = model.home_pose();
    let hold = || Box::new(Table::new(vec![0.0, 10.0], vec![home, home], None).unwrap());
    let controller = || build_controller(&model, ControllerKind::ComputedTorque, &Gains::default()).unwrap();
    let ell = model.mechanism().characteristic_length;

    // The jump: 100 good cycles, then the actuators of a pose 0.3 ell higher in one period
    // (three times the loop's bound of 0.1 ell per cycle).
    let settings = LoopSettings::for_model(&model);
    let mut lp = ControlLoop::new(model.clone(), controller(), hold(), settings);
    let mut plant = Plant::new(model.clone());
    let mut last_good = home;
    for k in 0..100 {
        let c = cycle_against(&mut lp, &mut plant, f64::from(k) * 1e-3);
        assert_eq!(c.state, LoopState::Running, "cycle {k}: {:?}", lp.reason());
        last_good = c.x;
    }
    let far = home + Vector6::new(0.0, 0.0, 0.3 * ell, 0.0, 0.0, 0.0);
    let q_far = PoseKinematics::new(&model, &far).unwrap().l;
    let jumped = RobotState { q: q_far.into(), q_dot: [0.0; 6], tau: [0.0; 6], tau_valid: false };
    for k in 0..20 {
        let t = 0.1 + f64::from(k) * 1e-3;
        lp.receive(jumped, t);
        let c = lp.cycle(t);
        assert_eq!((c.state, lp.reason()), (LoopState::Safe, Reason::BranchJump), "cycle {k} after the jump");
        let command = c.command.unwrap();
        assert_eq!(command.mode, CommandMode::SafeHold);
        // The hold's forces: the statics of the last good pose (its damping acts on the state's
        // zero rates here, and adds nothing), never the far pose's.
        let zero = Vector6::zeros();
        let statics = inverse_dynamics_fast(&model, &last_good, &zero, &zero, None).unwrap();
        assert_eq!(Vector6::from(command.tau), statics);
    }

    // Angles count as their arc at the characteristic length, on the servo hexapod (ell about a
    // tenth of a metre): a turn about z of half the bound (an arc of 0.05 ell) in one period is no
    // jump, one of 0.3 rad is. (Weighted the other way, by 1/ell, the half-bound turn would be
    // 0.05/ell > 0.1 ell: ell is below 0.7 m.)
    let small = pardyn::Model::preset("servo-hexapod").unwrap();
    let (small_home, small_ell) = (small.home_pose(), small.mechanism().characteristic_length);
    assert!(small_ell < 0.7, "ell = {small_ell} m");
    for (turn, jump) in [(0.05, false), (0.3, true)] {
        let reference = Box::new(Table::new(vec![0.0, 10.0], vec![small_home, small_home], None).unwrap());
        let controller = build_controller(&small, ControllerKind::ComputedTorque, &Gains::default()).unwrap();
        let mut lp = ControlLoop::new(small.clone(), controller, reference, LoopSettings::for_model(&small));
        let mut plant = Plant::new(small.clone());
        for k in 0..100 {
            cycle_against(&mut lp, &mut plant, f64::from(k) * 1e-3);
        }
        let turned = small_home + Vector6::new(0.0, 0.0, 0.0, turn, 0.0, 0.0);
        let q = PoseKinematics::new(&small, &turned).unwrap().l;
        lp.receive(RobotState { q: q.into(), q_dot: [0.0; 6], tau: [0.0; 6], tau_valid: false }, 0.1);
        let c = lp.cycle(0.1);
        let want =
            if jump { (LoopState::Safe, Reason::BranchJump) } else { (LoopState::Running, lp.reason()) };
        assert_eq!((c.state, lp.reason()), want, "a turn of {turn} rad in one period");
    }

    // The conditioning bound set below the home pose's own: the first running cycle is a fault.
    let kappa = PoseKinematics::new(&model, &home).unwrap().condition_number();
    let strict = LoopSettings { max_condition: 0.5 * kappa, ..settings };
    let mut lp = ControlLoop::new(model.clone(), controller(), hold(), strict);
    let mut plant = Plant::new(model.clone());
    for k in 0..10 {
        let c = cycle_against(&mut lp, &mut plant, f64::from(k) * 1e-3);
        assert_eq!((c.state, lp.reason()), (LoopState::Safe, Reason::Singular), "cycle {k}");
        assert_eq!(c.command.unwrap().mode, CommandMode::SafeHold);
    }
}

/// A reference that passes next to a singularity is refused before anything is commanded, at the
/// first sample beyond the conditioning bound, naming κ: the hexaglide turned about z, whose
/// conditioning grows past 1,000 within its strokes (κ 1,200 at 0.77 rad), the crossing checked
/// against κ of the samples on either side of it (the library's SVD of J_C).
#[test]
fn a_reference_past_the_conditioning_bound_is_refused_where_it_crosses_it() {
    use nalgebra::Vector6;
    use pardyn::control_loop::{LoopSettings, PoseFault, ReferenceFault, check_reference};
    use pardyn::kinematics::PoseKinematics;
    use pardyn::trajectory::{Table, Trajectory};

    // rad about z: past the bound of 1,000 and within the strokes.
    const TURN: f64 = 0.9;
    let model = pardyn::Model::preset("hexaglide").unwrap();
    let home = model.home_pose();
    let turned = home + Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, TURN);
    let reference = Table::new(vec![0.0, 1.0], vec![home, turned], None).unwrap();
    let settings = LoopSettings::for_model(&model);
    let period = 1e-3;
    let fault = check_reference(&model, &settings, &reference, period).expect_err("refused");
    let ReferenceFault::Pose {
        t,
        fault: PoseFault::Kinematics(pardyn::Error::IllConditioned { condition, limit }),
    } = fault
    else {
        panic!("a conditioning fault, not {fault}")
    };
    assert_eq!(limit, settings.max_condition);
    assert!(condition > limit);
    // The sample before is within the bound, this one is not (κ from the SVD).
    let kappa = |t: f64| PoseKinematics::new(&model, &reference.sample(t).x).unwrap().condition_number();
    assert!(
        kappa(t) > limit && kappa(t - period) <= limit,
        "κ({t}) = {}, κ before = {}",
        kappa(t),
        kappa(t - period)
    );
}

/// The soft limits are a fraction of each stroke's span (`stroke_margin`), on a model in metres
/// and one in radians: at home, the actuator nearest an end of its stroke, at the fraction f of
/// its span from it, passes with a margin of f (1 − 1e-6) and is named with f (1 + 1e-6). And a
/// reference is checked to its very end: one that stays at home for 1 s and leaves the strokes in
/// the last 0.5 ms, sampled every 10 ms, is refused at its end.
#[test]
fn the_soft_limits_are_a_fraction_of_each_stroke_and_the_reference_is_checked_to_its_end() {
    use nalgebra::Vector6;
    use pardyn::control_loop::{LoopSettings, PoseFault, ReferenceFault, check_pose, check_reference};
    use pardyn::trajectory::Table;

    for preset in ["rcid", "servo-hexapod"] {
        let model = pardyn::Model::preset(preset).unwrap();
        let home = model.home_pose();
        let q = pardyn::inverse_kinematics(&model, &home).unwrap();
        let fractions: Vec<f64> = (0..6)
            .map(|i| {
                let [lo, hi] = model.mechanism().stroke(i);
                (q[i] - lo).min(hi - q[i]) / (hi - lo)
            })
            .collect();
        let fraction = fractions.iter().copied().fold(f64::INFINITY, f64::min);
        let mut settings = LoopSettings::for_model(&model);
        settings.stroke_margin = fraction * (1.0 - 1e-6);
        check_pose(&model, &settings, &home).unwrap_or_else(|e| panic!("{preset}: {e}"));
        settings.stroke_margin = fraction * (1.0 + 1e-6);
        // The first actuator inside the margin (at a symmetric home several tie to rounding).
        let nearest = fractions.iter().position(|&f| f < settings.stroke_margin).unwrap();
        match check_pose(&model, &settings, &home) {
            Err(PoseFault::Stroke { actuator, .. }) => assert_eq!(actuator, nearest + 1, "{preset}"),
            other => panic!("{preset}: actuator {} in its soft limit, not {other:?}", nearest + 1),
        }
        // Out of the strokes in the last half millisecond only.
        let away =
            home + Vector6::new(0.0, 0.0, 3.0 * model.mechanism().characteristic_length, 0.0, 0.0, 0.0);
        let settings = LoopSettings::for_model(&model);
        assert!(check_pose(&model, &settings, &away).is_err(), "{preset}: the end pose may not be commanded");
        let times = vec![0.0, 1.0, 1.0005];
        let zero = vec![Vector6::zeros(); 3];
        let reference = Table::new(times, vec![home, home, away], Some((zero.clone(), zero))).unwrap();
        match check_reference(&model, &settings, &reference, 1e-2) {
            Err(ReferenceFault::Pose { t, .. }) => assert_eq!(t, 1.0005, "{preset}: refused at its end"),
            other => panic!("{preset}: the reference's end pose refused, not {other:?}"),
        }
    }
}

/// The robot states the test sends in `commands_name_the_robot_state_they_answer`: numbered in
/// steps of this, so that a command naming a neighbour of a state (off by one) names none.
const SEQUENCE_STRIDE: u32 = 10;

/// Every command names a robot state that was sent (the newest the loop had), in order, and
/// nearly every state sent is answered. The test is the robot: it numbers its states itself.
#[test]
fn commands_name_the_robot_state_they_answer() {
    use pardyn::protocol::{MAX_PACKET, Message, decode, encode};
    let _serial = serial();
    let (control_addr, plant_addr) = ports();
    let robot = UdpSocket::bind(&plant_addr).unwrap();
    robot.set_nonblocking(true).unwrap();
    let control = Command::new(binary())
        .args(["control", "--model", "preset:rcid", "--robot", &plant_addr, "--listen", &control_addr])
        .args(["--builtin", "hold", "--duration", "0.6", "--ramp", "0"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let state = pardyn::plant::Plant::new(pardyn::model::Model::rcid()).robot_state().unwrap();
    let (mut sent, mut named) = (Vec::new(), Vec::new());
    let mut buf = [0u8; MAX_PACKET];
    let mut inbox = [0u8; 2048];
    let begun = std::time::Instant::now();
    let mut k = 1u32;
    while begun.elapsed() < Duration::from_millis(900) {
        let n = encode(&Message::RobotState(state), k * SEQUENCE_STRIDE, 0, None, &mut buf);
        robot.send_to(&buf[..n], &control_addr).ok();
        sent.push(k * SEQUENCE_STRIDE);
        k += 1;
        std::thread::sleep(Duration::from_millis(2));
        while let Ok(n) = robot.recv(&mut inbox) {
            if let Ok((_, Message::Command(c))) = decode(&inbox[..n], None) {
                let s = c.state_sequence.expect("every command names its state");
                assert!(sent.contains(&s), "a command names state {s}, never sent (sent {:?}…)", &sent[..3]);
                named.push(s);
            }
        }
    }
    let (out, err) = finish(control);
    assert!(out.status.success(), "{err}");
    assert!(named.windows(2).all(|w| w[0] <= w[1]), "named out of order: {named:?}");
    named.dedup();
    // The loop ran 0.6 s of the 0.9 s the states came for: the states of those 0.6 s answered.
    assert!(
        named.len() as f64 >= 0.5 * sent.len() as f64,
        "{} of {} states answered",
        named.len(),
        sent.len()
    );
}

/// The plant's summary's round trip against its `--delay`: from a state's measurement, the
/// delay, the loop's wait for its next cycle (under its period of 0.25 ms), its compute and the
/// sockets (tens of µs): the median within 0.7 ms of the delay, which leaves 0.45 ms for the
/// scheduling of two processes on two cores and still tells a plant that times the wrong state
/// (a plant period of 1 ms off) from a right one.
const ROUND_TRIP_SLACK_MS: f64 = 0.7;

#[test]
fn the_plant_times_the_round_trip_from_its_measurement_through_its_delay() {
    let _serial = serial();
    let delay_ms = 3.0;
    let p = start_with(
        "preset:rcid",
        1.2,
        &["--delay", &delay_ms.to_string()],
        &["--builtin", "hold", "--duration", "0.8", "--rate", "4000"],
    );
    let (out, err) = finish(p.control);
    let (_, plant_err) = finish(p.plant);
    assert!(out.status.success(), "{err}");
    let trip = plant_err.split("answers it p50 ").nth(1).unwrap_or_else(|| panic!("{plant_err}"));
    let p50_ms = trip.split(' ').next().unwrap().parse::<f64>().unwrap() * 1e-3;
    // A state is sent after the delay counted in the plant's steps: late steps can shorten it
    // by a fraction of a step, never by half of one at the median.
    assert!(
        (delay_ms - 0.5..delay_ms + ROUND_TRIP_SLACK_MS).contains(&p50_ms),
        "round trip p50 {p50_ms} ms with a {delay_ms} ms delay: {plant_err}"
    );
}

/// The robot here is the test itself, on a socket of its own: the loop (`pardyn control`, another
/// process) hears robot states numbered from just below the 32-bit wrap, among them replays of
/// an older state and duplicates of the last one, as a stale network or a replaying attacker
/// sends them. Each replay and duplicate is dropped and counted as a sequence drop, the states
/// after the wrap are taken as newer, and no command names a state the loop dropped.
#[test]
fn replayed_and_duplicated_robot_states_are_dropped_and_the_wrap_is_crossed() {
    use pardyn::protocol::{self, MAX_PACKET, Message, RobotState};
    // The robot sends every millisecond; the loop's watchdog is set to a second, so that a
    // stall of this test's thread on a loaded machine does not end the run (not judged here).
    const PERIOD: Duration = Duration::from_millis(1);
    // The first sequence: 100 states before the wrap, the run's 2,000 or so after it.
    const FIRST: u32 = u32::MAX - 99;
    // Every 5th state once the loop answers is followed by a duplicate of itself and a replay
    // of the state 7 before, 40 times: over the first 200 states or so (0.2 s, a second if this
    // thread is slowed five times), across the wrap, within the loop's 2 s.
    const EVERY: u32 = 5;
    const INJECTED: u64 = 80;
    let _serial = serial();
    let model = pardyn::Model::preset("gough-stewart").unwrap();
    let q = pardyn::kinematics::inverse_kinematics(&model, &model.home_pose()).unwrap();
    let robot = UdpSocket::bind("127.0.0.1:0").unwrap();
    robot.set_nonblocking(true).unwrap();
    let control_addr = UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
    let mut control = Command::new(binary())
        .args(["control", "--model", "preset:gough-stewart", "--builtin", "hold", "--duration", "2.0"])
        .args(["--watchdog", "1000"])
        .args(["--robot", &robot.local_addr().unwrap().to_string(), "--listen", &control_addr.to_string()])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let state =
        Message::RobotState(RobotState { q: q.into(), q_dot: [0.0; 6], tau: [0.0; 6], tau_valid: false });
    let mut out = [0u8; MAX_PACKET];
    let mut send = |sequence: u32| {
        let n = protocol::encode(&state, sequence, 0, None, &mut out);
        robot.send_to(&out[..n], control_addr).unwrap();
    };
    // States until the loop answers (it binds its socket a moment after it starts), then the
    // schedule; every command's named state is kept.
    let (mut sequence, mut injected, mut heard_loop) = (FIRST, 0u64, false);
    let mut named: Vec<u32> = Vec::new();
    let mut sent: Vec<u32> = Vec::new();
    let begun = std::time::Instant::now();
    let mut buf = [0u8; MAX_PACKET];
    while begun.elapsed() < Duration::from_secs(5) {
        send(sequence);
        sent.push(sequence);
        if heard_loop && sequence.wrapping_sub(FIRST) % EVERY == 0 && injected < INJECTED {
            send(sequence);
            send(sequence.wrapping_sub(7));
            injected += 2;
        }
        sequence = sequence.wrapping_add(1);
        std::thread::sleep(PERIOD);
        // Until nothing more is waiting, or an earlier state was refused (the loop not up yet,
        // or ended).
        while let Ok((n, _)) = robot.recv_from(&mut buf) {
            heard_loop = true;
            if let Ok((_, Message::Command(c))) = protocol::decode(&buf[..n], None) {
                named.extend(c.state_sequence);
            }
        }
        // Once the injections are done, only until the loop has ended.
        if injected == INJECTED && control.try_wait().unwrap().is_some() {
            break;
        }
    }
    let (out, err) = finish(control);
    assert!(out.status.success(), "{} states sent, {} commands named one: {err}", sent.len(), named.len());
    assert_eq!(injected, INJECTED, "the schedule ran: {err}");
    let drops = format!(
        "{injected} datagrams dropped (0 wrong peer, 0 checksum, 0 MAC, {injected} sequence, 0 other)"
    );
    assert!(err.contains(&drops), "{err}");
    // The commands name states the loop took: each one sent once as new, none of the replays'
    // older numbers out of turn, and the run went on past the wrap.
    assert!(named.windows(2).all(|w| w[1].wrapping_sub(w[0]) < 1 << 31), "the named states never go back");
    assert!(named.iter().any(|&s| s < 1_000) && named.iter().any(|&s| s > FIRST), "the run crossed the wrap");
    assert!(named.iter().all(|s| sent.contains(s)));
}
