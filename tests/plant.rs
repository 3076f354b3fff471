//! `pardyn plant` in its own process, over UDP on 127.0.0.1: it holds its weight, accelerates as
//! the inverse dynamics says it will, drops what is not its controller's, signs with a key, ends
//! on SIGTERM with its summary, and a client written from docs/protocol.md alone drives it.

mod common;

use std::net::{SocketAddr, UdpSocket};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use nalgebra::Vector6;
use pardyn::kinematics::forward_kinematics_from;
use pardyn::protocol::{self, CommandMode, Key, MAX_PACKET, Message, RobotState};
use pardyn::{Model, inverse_dynamics_fast, inverse_kinematics};

use common::{free_port, serial};

/// Step rate of the plant in these tests, Hz.
const RATE: f64 = 1000.0;
/// At rest under the forces of its inverse dynamics at rest, the plant must not move: what
/// remains is the forward dynamics' rounding, integrated over the run (measured ~1e-15 m).
const HOLD_TOLERANCE: f64 = 1e-10;
/// Under the forces that give ẍ = a at home, z − z₀ against a t²/2 over 50 ms (0.6 mm of
/// travel): the force was computed at home and at rest, and the geometry's change over the travel
/// (relative 4e-4) and the velocity terms make the true motion differ (measured 5.9e-8 m).
const ACCELERATION_TOLERANCE: f64 = 3e-7;

fn binary() -> std::path::PathBuf {
    assert_cmd::cargo::cargo_bin("pardyn")
}

/// A controller's socket and a plant process that sends to it.
fn start(model: &str, seconds: f64, extra: &[&str]) -> (UdpSocket, SocketAddr, Child) {
    let me = UdpSocket::bind("127.0.0.1:0").unwrap();
    me.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let plant = free_port();
    let child = Command::new(binary())
        .args(["plant", "--model", model, "--rate", &RATE.to_string(), "--duration", &seconds.to_string()])
        .args(["--listen", &plant.to_string(), "--controller", &me.local_addr().unwrap().to_string()])
        .args(extra)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    (me, plant, child)
}

fn receive(me: &UdpSocket, key: Option<&Key>) -> (u32, RobotState) {
    let mut buf = [0u8; 2048];
    let (n, _) = me.recv_from(&mut buf).expect("a robot state within 5 s");
    match protocol::decode(&buf[..n], key).expect("a valid datagram") {
        (h, Message::RobotState(s)) => (h.sequence, s),
        other => panic!("expected a robot state, got {other:?}"),
    }
}

fn send(me: &UdpSocket, to: SocketAddr, tau: &Vector6<f64>, seq: u32, key: Option<&Key>) {
    let c = protocol::Command {
        mode: CommandMode::Force,
        tau: (*tau).into(),
        q: [0.0; 6],
        q_dot: [0.0; 6],
        state_sequence: None,
    };
    let mut buf = [0u8; MAX_PACKET];
    let n = protocol::encode(&Message::Command(c), seq, 0, key, &mut buf);
    me.send_to(&buf[..n], to).unwrap();
}

fn summary(child: Child) -> String {
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "plant failed: {err}");
    err
}

#[test]
fn the_plant_holds_its_weight_and_accelerates_as_the_inverse_dynamics_says() {
    let _serial = serial();
    let model = Model::preset("gough-stewart").unwrap();
    let home = model.home_pose();
    let q0 = inverse_kinematics(&model, &home).unwrap();
    let zero = Vector6::zeros();
    let a = 0.5; // m/s², upwards
    let tau =
        inverse_dynamics_fast(&model, &home, &zero, &Vector6::new(0.0, 0.0, a, 0.0, 0.0, 0.0), None).unwrap();
    let (me, plant, child) = start("preset:gough-stewart", 1.0, &[]);
    // Before any command: held at home by the gravity forces.
    let mut first_moving = None;
    let mut seq = 0;
    let mut worst_hold = 0.0_f64;
    let mut worst_motion = 0.0_f64;
    let mut checked = 0;
    let deadline = Instant::now() + Duration::from_secs(3);
    while Instant::now() < deadline {
        let (k, s) = receive(&me, None);
        let q = Vector6::from(s.q);
        let applied = Vector6::from(s.tau);
        if first_moving.is_none() {
            if (applied - tau).norm() == 0.0 {
                first_moving = Some(k);
            } else {
                worst_hold = worst_hold.max((q - q0).amax());
                if k >= 20 {
                    send(&me, plant, &tau, seq, None);
                    seq += 1;
                }
                continue;
            }
        }
        // The command is applied from step k0 on; after step k the plant has run k − k0 + 1 steps.
        let t = (k - first_moving.unwrap() + 1) as f64 / RATE;
        if t > 0.05 {
            break;
        }
        let x = forward_kinematics_from(&model, &q, &home, &Default::default()).unwrap();
        worst_motion = worst_motion.max((x[2] - home[2] - 0.5 * a * t * t).abs());
        checked += 1;
    }
    drop(me);
    let mut c = child;
    let _ = c.kill();
    let _ = c.wait();
    assert!(first_moving.is_some(), "the plant never applied the command");
    assert!(worst_hold <= HOLD_TOLERANCE, "held at home: drifted {worst_hold:e} m");
    assert!(checked >= 45, "{checked} states in the first 50 ms");
    assert!(worst_motion <= ACCELERATION_TOLERANCE, "z − (z₀ + a t²/2) reached {worst_motion:e} m");
}

#[test]
fn only_the_controller_with_the_key_is_heard_and_the_states_are_signed() {
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    let key_file = dir.path().join("key");
    std::fs::write(&key_file, b"a shared key of 32 bytes, random").unwrap();
    let key = Key::new(b"a shared key of 32 bytes, random").unwrap();
    let wrong = Key::new(b"another key, also 32 bytes long!").unwrap();
    let (me, plant, child) = start("preset:rcid", 0.6, &["--key", key_file.to_str().unwrap()]);
    let (_, first) = receive(&me, Some(&key)); // signed: decodes with the key
    assert!(first.tau_valid);
    let stranger = UdpSocket::bind("127.0.0.1:0").unwrap();
    let hold = Vector6::from(first.tau);
    send(&me, plant, &hold, 10, Some(&key)); // used
    send(&me, plant, &hold, 11, Some(&wrong)); // MAC
    send(&me, plant, &hold, 12, None); // no MAC where a key is configured
    send(&stranger, plant, &hold, 13, Some(&key)); // another peer
    send(&me, plant, &hold, 10, Some(&key)); // replayed
    me.send_to(b"not a pardyn datagram at all, but long enough", plant).unwrap(); // magic
    let err = summary(child);
    assert!(err.contains("1 commands used"), "{err}");
    assert!(
        err.contains("5 datagrams dropped (1 wrong peer, 0 checksum, 2 MAC, 1 sequence, 1 other)"),
        "{err}"
    );
    // Without the key, its states fail to decode as signed ones under another key.
    let (me2, _, child2) = start("preset:rcid", 0.2, &["--key", key_file.to_str().unwrap()]);
    let mut buf = [0u8; 2048];
    let (n, _) = me2.recv_from(&mut buf).unwrap();
    assert_eq!(protocol::decode(&buf[..n], Some(&wrong)).unwrap_err(), protocol::PacketError::Mac);
    summary(child2);
}

#[test]
fn sigterm_ends_the_plant_with_its_summary() {
    let _serial = serial();
    let (me, _, child) = start("preset:hexaglide", 60.0, &[]);
    receive(&me, None);
    let status = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let err = summary(child);
    assert!(err.contains("(stopped by a signal)"), "{err}");
}

#[test]
fn a_client_written_from_the_protocol_document_drives_the_plant() {
    let _serial = serial();
    // python/examples/protocol_client.py uses Python's standard library only.
    let python =
        ["python3", "python"].into_iter().find(|p| Command::new(p).arg("--version").output().is_ok());
    let Some(python) = python else {
        eprintln!("no python3 on this machine: the client is not run");
        return;
    };
    let client = UdpSocket::bind("127.0.0.1:0").unwrap();
    let listen = client.local_addr().unwrap();
    drop(client);
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("states.csv");
    let plant = free_port();
    let child = Command::new(binary())
        .args(["plant", "--model", "preset:gough-stewart", "--duration", "2.5"])
        .args(["--listen", &plant.to_string(), "--controller", &listen.to_string()])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/python/examples/protocol_client.py");
    let out = Command::new(python)
        .args([script, "--plant", &plant.to_string(), "--listen", &listen.to_string()])
        .args(["--seconds", "1.5", "--move", "0.005", "--log", log.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "client: {}", String::from_utf8_lossy(&out.stderr));
    let err = summary(child);
    let text = std::fs::read_to_string(&log).unwrap();
    let rows: Vec<Vec<f64>> =
        text.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert!(rows.len() > 500, "{} states in 1.5 s at 1 kHz", rows.len());
    // Position mode toward q₀ + 5 mm: every actuator gets most of the way (the drives' PD sags
    // under the weight by K_p⁻¹ times the leg's share of it).
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    for i in 0..6 {
        let moved = last[2 + i] - first[2 + i];
        assert!((0.004..=0.0055).contains(&moved), "actuator {} moved {moved} m of 0.005: {err}", i + 1);
    }
    assert!(err.contains("0 datagrams dropped"), "{err}");
    // The client names the state each command answers, so the plant timed the round trips.
    let answered: usize =
        err.split(" states answered").next().unwrap().rsplit('(').next().unwrap().parse().unwrap();
    assert!(answered > 500, "{answered} round trips timed: {err}");
}

/// Standard deviation of a sample.
fn std_dev(v: &[f64]) -> f64 {
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
}

/// 600 states of 6 actuators at rest: the sample's standard deviation is within 10 % of the
/// noise's (its own relative spread is 1/√(2 · 3600) ≈ 1.2 %).
const NOISE_SPREAD: f64 = 0.1;

#[test]
fn the_plant_adds_noise_quantization_and_saturation_as_asked() {
    let _serial = serial();
    let model = Model::preset("rcid").unwrap();
    let q0 = inverse_kinematics(&model, &model.home_pose()).unwrap();
    // Noise of 10 µm on q at rest, held by its weight: q − q0 has that spread and no offset.
    let (me, _, child) = start("preset:rcid", 1.0, &["--noise", "1e-5", "--seed", "7"]);
    // The rates get the noise of a difference of two such readings over a step: 1e-5 √2 RATE.
    let (mut devs, mut rates) = (vec![], vec![]);
    for _ in 0..600 {
        let (_, s) = receive(&me, None);
        devs.extend((0..6).map(|i| s.q[i] - q0[i]));
        rates.extend(s.q_dot);
    }
    summary(child);
    let sd = std_dev(&devs);
    let mean = devs.iter().sum::<f64>() / devs.len() as f64;
    assert!((sd / 1e-5 - 1.0).abs() < NOISE_SPREAD, "spread {sd:e} for 1e-5");
    assert!(mean.abs() < 4.0 * 1e-5 / (devs.len() as f64).sqrt(), "offset {mean:e}");
    let rate_noise = 1e-5 * std::f64::consts::SQRT_2 * RATE;
    let sd = std_dev(&rates);
    assert!((sd / rate_noise - 1.0).abs() < NOISE_SPREAD, "rates' spread {sd:e} for {rate_noise:e}");
    // Quantization: every reading a multiple of 0.1 mm, and within half a step of the truth.
    let (me, plant, child) = start("preset:rcid", 1.0, &["--quantization", "1e-4", "--saturation", "50"]);
    let (_, s) = receive(&me, None);
    for i in 0..6 {
        let steps = s.q[i] / 1e-4;
        assert!((steps - steps.round()).abs() < 1e-6, "q{} = {} is not on the 0.1 mm grid", i + 1, s.q[i]);
        assert!((s.q[i] - q0[i]).abs() <= 0.5e-4 + 1e-12);
    }
    // Saturation: a command of ±100 N is applied as ±50 N (the hold forces at rest, about 1 N,
    // are below it).
    let tau = Vector6::new(100.0, -100.0, 100.0, -100.0, 100.0, -100.0);
    send(&me, plant, &tau, 1, None);
    let applied = loop {
        let (_, s) = receive(&me, None);
        if s.tau[0].abs() >= 50.0 {
            break Vector6::from(s.tau);
        }
    };
    assert_eq!(applied, Vector6::new(50.0, -50.0, 50.0, -50.0, 50.0, -50.0));
    let mut c = child;
    let _ = c.kill();
    let _ = c.wait();
}

#[test]
fn the_plant_delays_and_loses_datagrams_as_asked() {
    let _serial = serial();
    // 20 ms of delay: a command's effect (the applied force it reports) arrives 20 ms after it.
    let (me, plant, child) = start("preset:gough-stewart", 2.0, &["--delay", "20"]);
    let (_, first) = receive(&me, None);
    let hold = Vector6::from(first.tau);
    let new = hold * 1.001;
    std::thread::sleep(Duration::from_millis(100));
    let sent = Instant::now();
    send(&me, plant, &new, 1, None);
    loop {
        let (_, s) = receive(&me, None);
        if Vector6::from(s.tau) == new {
            break;
        }
    }
    let waited = sent.elapsed();
    assert!(waited >= Duration::from_millis(19), "the new force was seen after {waited:?}");
    assert!(waited < Duration::from_millis(200), "the new force was seen after {waited:?}");
    let mut c = child;
    let _ = c.kill();
    let _ = c.wait();
    // 20 % loss over 1 s at 1 kHz: 800 ± 13 (one standard deviation) states arrive, with gaps
    // in their sequence numbers where the others were lost.
    let (me, _, child) = start("preset:rcid", 1.0, &["--loss", "0.2", "--seed", "3"]);
    let mut got = vec![];
    me.set_read_timeout(Some(Duration::from_millis(300))).unwrap();
    let mut buf = [0u8; 2048];
    while let Ok((n, _)) = me.recv_from(&mut buf) {
        got.push(protocol::decode(&buf[..n], None).unwrap().0.sequence);
    }
    let err = summary(child);
    let sent = 1000;
    assert!((740..=860).contains(&got.len()), "{} of {sent} arrived: {err}", got.len());
    assert!(got.windows(2).all(|w| w[1] > w[0]), "in order on loopback");
    assert!(got.windows(2).any(|w| w[1] > w[0] + 1), "gaps where states were lost");
    assert!(err.contains(&format!("{} datagrams lost on purpose", sent - got.len())), "{err}");
}

#[test]
fn a_payload_the_controller_does_not_know_of_makes_the_platform_sink() {
    let _serial = serial();
    let model = Model::preset("gough-stewart").unwrap();
    let home = model.home_pose();
    let zero = Vector6::zeros();
    let hold = inverse_dynamics_fast(&model, &home, &zero, &zero, None).unwrap();
    // The nominal model's hold forces on a robot carrying 50 % more platform: it sinks, at first
    // with the acceleration of the missing share of the weight.
    let (me, plant, child) = start("preset:gough-stewart", 1.0, &["--payload-mismatch", "0.5"]);
    receive(&me, None); // the plant is up: a command sent before it binds its port is lost
    send(&me, plant, &hold, 1, None);
    let mut last = home[2];
    for _ in 0..200 {
        let (_, s) = receive(&me, None);
        if Vector6::from(s.tau) == hold {
            last =
                forward_kinematics_from(&model, &Vector6::from(s.q), &home, &Default::default()).unwrap()[2];
        }
    }
    let mut c = child;
    let _ = c.kill();
    let _ = c.wait();
    assert!(last < home[2] - 1e-4, "z went from {} to {last}", home[2]);
}

#[test]
fn bad_plant_options_are_refused_naming_the_option() {
    for (args, message) in [
        (["--spin", "1000"], "--spin must be a non-negative number of µs shorter than the period"),
        (["--spin", "-5"], "--spin must be a non-negative number of µs shorter than the period"),
        (["--loss", "1"], "--loss must be a probability in [0, 1)"),
        (["--noise", "nan"], "--noise must be a non-negative number"),
    ] {
        let out = Command::new(binary())
            .args(["plant", "--model", "preset:rcid", "--rate", "1000"])
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(message), "{args:?}: {err}");
    }
}
