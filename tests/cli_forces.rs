//! `pardyn simulate --forces`: a force table replayed open loop, through the real binary.

use std::path::Path;

use assert_cmd::Command;
use tempfile::TempDir;

/// The table replays the inverse dynamics of the trajectory at the control ticks, which is what
/// the feedforward controller computes there; the two runs differ only by the rounding of the
/// reference's times (1e-16 s), so their records agree to rounding.
const REPLAY_RELATIVE: f64 = 1e-9;

fn pardyn(dir: &Path) -> Command {
    let mut c = Command::cargo_bin("pardyn").expect("the binary is built");
    c.current_dir(dir);
    c
}

fn table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

#[test]
fn a_replayed_force_table_moves_the_robot_as_the_feedforward_controller_does() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    pardyn(d)
        .args(["trajectory", "--builtin", "circle", "--rate", "1000", "-o", "traj.csv"])
        .assert()
        .success();
    pardyn(d).args(["inverse-dynamics", "--input", "traj.csv", "-o", "tau.csv"]).assert().success();
    let out = pardyn(d)
        .args(["simulate", "--forces", "tau.csv", "--trajectory", "traj.csv", "--duration", "0.5", "-q"])
        .args(["--output-dir", "replay"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    assert!(String::from_utf8(out).unwrap().contains("force-table"));
    pardyn(d)
        .args([
            "simulate",
            "--controller",
            "feedforward",
            "--trajectory",
            "traj.csv",
            "--duration",
            "0.5",
            "-q",
        ])
        .args(["--output-dir", "feedforward"])
        .assert()
        .success();
    let (h1, a) = table(&d.join("replay/simulation.csv"));
    let (h2, b) = table(&d.join("feedforward/simulation.csv"));
    assert_eq!(h1, h2);
    assert_eq!(a.len(), 501, "0.5 s at 1 kHz");
    assert_eq!(a.len(), b.len());
    let tau1 = h1.iter().position(|c| c == "tau1").unwrap();
    let z = h1.iter().position(|c| c == "z").unwrap();
    for (ra, rb) in a.iter().zip(&b) {
        for c in [z, tau1, tau1 + 5] {
            let scale = ra[c].abs().max(1.0);
            assert!(
                (ra[c] - rb[c]).abs() <= REPLAY_RELATIVE * scale,
                "t = {}: {} vs {}",
                ra[0],
                ra[c],
                rb[c]
            );
        }
    }
    // The table was followed: the forces recorded are the table's at the ticks.
    let (th, t) = table(&d.join("tau.csv"));
    let ttau1 = th.iter().position(|c| c == "tau1").unwrap();
    for (k, row) in a.iter().enumerate().step_by(50) {
        assert_eq!(row[tau1], t[k][ttau1], "tick {k}");
    }
}

#[test]
fn a_force_table_that_does_not_increase_or_a_gain_with_it_is_refused() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("bad.csv"),
        "t,tau1,tau2,tau3,tau4,tau5,tau6\n0,1,1,1,1,1,1\n\n0.001,1,1,1,1,1,1\n0.001,1,1,1,1,1,1\n",
    )
    .unwrap();
    let stderr = |args: &[&str]| {
        String::from_utf8(pardyn(d).args(args).assert().failure().get_output().stderr.clone()).unwrap()
    };
    let e = stderr(&["simulate", "--forces", "bad.csv", "-q"]);
    assert!(e.contains("line 5: t = 0.001 s does not increase"), "{e}");
    let e = stderr(&["simulate", "--forces", "bad.csv", "--kp", "3"]);
    assert!(e.contains("cannot be used with"), "{e}");
    assert!(!d.join("pardyn-simulation").exists(), "nothing written for a refused run");
}

/// The last record's time against the table's end: the shortest round trip of a sum of steps.
const END_TIME: f64 = 1e-12;

/// Without `--duration` a replay runs to the table's last sample, from rest at home: the
/// static forces at home hold the platform there for the whole table.
#[test]
fn a_replay_without_a_duration_runs_to_the_tables_end() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let model = pardyn::Model::rcid();
    let hold = pardyn::inverse_dynamics_fast(
        &model,
        &model.home_pose(),
        &nalgebra::Vector6::zeros(),
        &nalgebra::Vector6::zeros(),
        None,
    )
    .unwrap();
    let row =
        |t: f64| format!("{t},{}\n", hold.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(","));
    std::fs::write(d.join("hold.csv"), format!("t,tau1,tau2,tau3,tau4,tau5,tau6\n{}{}", row(0.0), row(0.25)))
        .unwrap();
    pardyn(d).args(["simulate", "--forces", "hold.csv", "-q", "--output-dir", "run"]).assert().success();
    let (header, rows) = table(&d.join("run/simulation.csv"));
    assert_eq!(header[0], "t");
    let last = rows.last().unwrap()[0];
    assert!((last - 0.25).abs() <= END_TIME, "the replay ends at {last} s, the table at 0.25 s");
    assert!(rows.len() > 10, "{} rows", rows.len());
}
