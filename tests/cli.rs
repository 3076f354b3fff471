//! End-to-end tests of the real `pardyn` binary, each in its own temporary folder.

use super::common;

use std::collections::HashMap;
use std::path::Path;

use assert_cmd::Command;
use common::*;
use nalgebra::{Rotation3, Vector3, Vector6};
use num_dual::{Derivative, Dual, Dual64, DualSVec64};
use pardyn::legs::Legs;
use pardyn::{Model, PoseKinematics};
use tempfile::TempDir;

/// The Lagrange formulation against the command's τ (J_Eᵀ τ = f): both exact, so rounding only
/// (tests/lagrange_vs_momentum.rs observes ≤ 6e-16 relative); the bar is that suite's 1e-9.
const LAGRANGE_RELATIVE: f64 = 1e-9;
/// The breakdown's six shares add up to τ up to the rounding of six additions, relative to
/// max(|τ|, 1 N).
const BREAKDOWN_SUM: f64 = 1e-12;
/// A leg's closure |b + l d − p| − L at the written l, relative to L: the inverse kinematics'
/// rounding (a square root of a difference of squares of order L²).
const CLOSURE: f64 = 1e-12;
/// A central difference against the derivative column it checks, as a fraction of that
/// column's largest value: off by h² f'''/6 (about 1e-5 of it at the demo's 1 ms step) where
/// the motion is smooth, and by h |Δj|/4 at the tour's waypoints, where each rest-to-rest
/// segment's jerk jumps (1.3 % of the largest acceleration, measured); a column of another
/// quantity (a rate for an acceleration) is off by order one.
const CENTRAL_DIFFERENCE: f64 = 2e-2;
/// The written l̇, l̈ against dual-number derivatives of the inverse kinematics: both exact, so
/// rounding, relative to max(|value|, 1 m/s or m/s²).
const DERIVATIVE: f64 = 1e-11;

/// Forward kinematics through the binary is asked for 1e-12 m in l: the pose is within 1e-10
/// (see tests/kinematics.rs).
const FK_POSE_TOLERANCE: f64 = 1e-10;

/// Forward∘inverse dynamics through text files: the round trip of two 6×6 solves (see
/// tests/dynamics.rs), relative to max(|ẍ|, 1).
const ROUND_TRIP_RELATIVE: f64 = 1e-11;

/// The standard output of `c`, which must succeed.
fn stdout_of(c: &mut Command) -> String {
    String::from_utf8(c.assert().success().get_output().stdout.clone()).unwrap()
}

fn pardyn() -> Command {
    Command::cargo_bin("pardyn").expect("the binary is built")
}

/// Reads a CSV into its header and rows of named fields.
fn read_csv(text: &str) -> (Vec<String>, Vec<HashMap<String, String>>) {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
    let rows = r
        .records()
        .map(|rec| header.iter().cloned().zip(rec.unwrap().iter().map(str::to_owned)).collect())
        .collect();
    (header, rows)
}

fn num(row: &HashMap<String, String>, key: &str) -> f64 {
    row[key].parse().unwrap_or_else(|_| panic!("column {key}: {:?}", row.get(key)))
}

fn six(row: &HashMap<String, String>, keys: &[&str]) -> Vector6<f64> {
    Vector6::from_fn(|k, _| num(row, keys[k]))
}

const POSE: [&str; 6] = ["x", "y", "z", "psi", "theta", "phi"];
const RATE: [&str; 6] = ["dx", "dy", "dz", "dpsi", "dtheta", "dphi"];
const ACCEL: [&str; 6] = ["ddx", "ddy", "ddz", "ddpsi", "ddtheta", "ddphi"];

fn numbered(prefix: &str) -> Vec<String> {
    (1..=6).map(|i| format!("{prefix}{i}")).collect()
}

fn example() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/trajectory.csv"))
}

fn write_other_model(dir: &TempDir) -> std::path::PathBuf {
    let path = dir.path().join("other.toml");
    std::fs::write(&path, other_spec().to_toml()).unwrap();
    path
}

#[test]
fn model_prints_a_template_that_reads_back() {
    let dir = TempDir::new().unwrap();
    let out = pardyn().arg("model").assert().success().get_output().stdout.clone();
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("[geometry]") && text.contains("link_length = 0.09798"));
    assert_eq!(Model::from_toml(&text).unwrap(), Model::rcid());
    // A model file is validated and printed resolved.
    let path = write_other_model(&dir);
    let out = pardyn().args(["model", "--model"]).arg(&path).assert().success().get_output().stdout.clone();
    assert_eq!(Model::from_toml(&String::from_utf8(out).unwrap()).unwrap(), other());
}

#[test]
fn inverse_dynamics_of_the_example_trajectory() {
    let dir = TempDir::new().unwrap();
    let out = dir.path().join("tau.csv");
    pardyn()
        .args(["inverse-dynamics", "--breakdown", "--input"])
        .arg(example())
        .arg("--output")
        .arg(&out)
        .assert()
        .success();
    let (header, rows) = read_csv(&std::fs::read_to_string(&out).unwrap());
    assert_eq!(rows.len(), 201);
    assert_eq!(header[0], "t", "input columns are copied through first");
    let model = Model::rcid();
    let Legs::Pus(legs) = &model.mechanism().legs else { panic!("the RCID is a 6-PUS") };
    for row in &rows {
        let (x, xd, xdd) = (six(row, &POSE), six(row, &RATE), six(row, &ACCEL));
        // τ against the Lagrange formulation: J_Eᵀ τ = d/dt(∂ℒ/∂ẋ) − ∂ℒ/∂x, with J_E = ∂l/∂x by
        // dual numbers through the inverse kinematics.
        let lag = pardyn::lagrange::dynamics(&model, &x, &xd, &xdd).unwrap();
        let seeded =
            Vector6::from_fn(|k, _| DualSVec64::<6>::new(x[k], Derivative::some(Vector6::ith(k, 1.0))));
        let l_x = PoseKinematics::new(&model, &seeded).unwrap().l;
        let j_e = nalgebra::Matrix6::from_fn(|i, k| l_x[i].eps.unwrap_generic(nalgebra::U6, nalgebra::U1)[k]);
        let tau = Vector6::from_fn(|i, _| num(row, &format!("tau{}", i + 1)));
        let generalized = j_e.tr_mul(&tau);
        assert!(
            (generalized - lag.force).amax() <= LAGRANGE_RELATIVE * lag.force.amax(),
            "t = {}: J_Eᵀ τ = {generalized} vs Lagrange's {}",
            row["t"],
            lag.force
        );
        // dl and ddl: the derivatives of l along x(t) = x + ẋ t + ½ ẍ t², by nested dual numbers
        // (t = ε₁ + ε₂) through the inverse kinematics, not the analytic rate equations.
        let curve = Vector6::from_fn(|k, _| Dual::new(Dual64::new(x[k], xd[k]), Dual64::new(xd[k], xdd[k])));
        let l_t = PoseKinematics::new(&model, &curve).unwrap().l;
        // The leg closes at the written l: |b + l d − p| = L, with p from elemental rotations.
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), x[3])
            * Rotation3::from_axis_angle(&Vector3::y_axis(), x[4])
            * Rotation3::from_axis_angle(&Vector3::x_axis(), x[5]);
        for (i, leg) in legs.iter().enumerate() {
            let l = num(row, &format!("l{}", i + 1));
            let p = Vector3::new(x[0], x[1], x[2]) + r * leg.platform;
            let closure = (leg.base + leg.rail * l - p).norm() - leg.link.length;
            assert!(
                closure.abs() <= CLOSURE * leg.link.length,
                "t = {}: leg {} opens by {closure} m",
                row["t"],
                i + 1
            );
            let dl = num(row, &format!("dl{}", i + 1));
            let ddl = num(row, &format!("ddl{}", i + 1));
            let (dl_ad, ddl_ad) = (l_t[i].re.eps, l_t[i].eps.eps);
            assert!((dl - dl_ad).abs() <= DERIVATIVE * dl_ad.abs().max(1.0), "t = {}: dl{}", row["t"], i + 1);
            assert!(
                (ddl - ddl_ad).abs() <= DERIVATIVE * ddl_ad.abs().max(1.0),
                "t = {}: ddl{}",
                row["t"],
                i + 1
            );
        }
        for i in 0..6 {
            let tau = tau[i];
            let parts: f64 = [
                "tau_platform",
                "tau_actuators",
                "tau_links_translation",
                "tau_links_rotation",
                "tau_gravity",
                "tau_wrench",
            ]
            .iter()
            .map(|p| num(row, &format!("{p}{}", i + 1)))
            .sum();
            assert!((parts - tau).abs() <= BREAKDOWN_SUM * tau.abs().max(1.0), "breakdown adds up");
        }
        assert!(row.values().all(|v| !v.contains("NaN") && !v.contains("inf")));
    }
}

#[test]
fn forward_dynamics_through_the_binary_inverts_inverse_dynamics() {
    for (name, model_path) in [("rcid", None), ("other", Some(()))] {
        let dir = TempDir::new().unwrap();
        let mut model_args: Vec<std::ffi::OsString> = vec![];
        let mut input = std::fs::read_to_string(example()).unwrap();
        if model_path.is_some() {
            model_args = vec!["--model".into(), write_other_model(&dir).into()];
            // Shift the example to the other model's home height.
            let dz = other().home_pose()[2] - rcid().home_pose()[2];
            let (header, rows) = read_csv(&input);
            let mut w = csv::Writer::from_writer(vec![]);
            w.write_record(&header).unwrap();
            for row in rows {
                let rec: Vec<String> = header
                    .iter()
                    .map(|h| if h == "z" { (num(&row, "z") + dz).to_string() } else { row[h].clone() })
                    .collect();
                w.write_record(&rec).unwrap();
            }
            input = String::from_utf8(w.into_inner().unwrap()).unwrap();
        }
        // A wrench column set, to exercise the optional group.
        let (header, rows) = read_csv(&input);
        let mut w = csv::Writer::from_writer(vec![]);
        let mut h2 = header.clone();
        h2.extend(["fx", "fy", "fz", "mx", "my", "mz"].map(String::from));
        w.write_record(&h2).unwrap();
        for row in &rows {
            let mut rec: Vec<String> = header.iter().map(|h| row[h].clone()).collect();
            rec.extend(["1.5", "-2", "4", "0.05", "0", "-0.03"].map(String::from));
            w.write_record(&rec).unwrap();
        }
        let with_wrench = w.into_inner().unwrap();
        let tau = pardyn()
            .arg("inverse-dynamics")
            .args(&model_args)
            .write_stdin(with_wrench)
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let acc = pardyn()
            .arg("forward-dynamics")
            .args(&model_args)
            .write_stdin(tau.clone())
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let (_, before) = read_csv(&String::from_utf8(tau).unwrap());
        let (header_after, after) = read_csv(&String::from_utf8(acc).unwrap());
        assert_eq!(
            header_after.iter().filter(|h| h.as_str() == "ddx").count(),
            1,
            "{name}: ddx replaced, not duplicated"
        );
        for (b, a) in before.iter().zip(&after) {
            let expected = six(b, &ACCEL);
            let got = six(a, &ACCEL);
            assert!(
                rel_diff(got.as_slice(), expected.as_slice(), 1.0) < ROUND_TRIP_RELATIVE,
                "{name}: {got} vs {expected}"
            );
            assert_eq!(a["t"], b["t"]);
        }
    }
}

#[test]
fn kinematics_round_trip_through_the_binary() {
    let dir = TempDir::new().unwrap();
    for (name, model, args) in [
        ("rcid", rcid(), vec![]),
        ("other", other(), vec!["--model".to_string(), write_other_model(&dir).display().to_string()]),
    ] {
        let home = model.home_pose();
        let mut input = String::from("t,x,y,z,psi,theta,phi\n");
        for k in 0..5 {
            let s = k as f64 * 0.002;
            input += &format!(
                "{k},{},{},{},{},{},{}\n",
                s,
                -s / 2.0,
                home[2] + s,
                0.05 * k as f64,
                -0.03 * k as f64,
                0.02 * k as f64
            );
        }
        let l_text = stdout_of(pardyn().arg("inverse-kinematics").args(&args).write_stdin(input.clone()));
        // Keep only t and l1..l6: forward kinematics must start from the home pose.
        let (_, rows) = read_csv(&l_text);
        let mut only_l = String::from("t,l1,l2,l3,l4,l5,l6\n");
        for row in &rows {
            let ls: Vec<&str> =
                numbered("l").iter().map(|c| row[c].as_str()).collect::<Vec<_>>().into_iter().collect();
            only_l += &format!("{},{}\n", row["t"], ls.join(","));
        }
        let x = pardyn()
            .arg("forward-kinematics")
            .args(&args)
            .write_stdin(only_l)
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        let (_, back) = read_csv(&String::from_utf8(x).unwrap());
        let (_, orig) = read_csv(&input);
        for (b, o) in back.iter().zip(&orig) {
            let d = (six(b, &POSE) - six(o, &POSE)).amax();
            assert!(d < FK_POSE_TOLERANCE, "{name}: pose differs by {d:e}");
        }
    }
}

/// Runs `sub` on `input` expecting a failure; returns the message. On standard output rows stream,
/// so the rows before the bad one may be there, but never the bad row or any after it.
fn failure(sub: &str, input: &str) -> String {
    let out = pardyn().arg(sub).write_stdin(input.to_owned()).assert().failure().get_output().clone();
    let stderr = String::from_utf8(out.stderr).unwrap();
    let written = String::from_utf8(out.stdout).unwrap().lines().count();
    let bad_line = stderr
        .split("line ")
        .nth(1)
        .and_then(|rest| rest.split(|c: char| !c.is_ascii_digit()).next()?.parse::<usize>().ok());
    if let Some(bad) = bad_line {
        assert!(written < bad, "{written} lines written for a failure on line {bad}: {stderr}");
    }
    stderr
}

#[test]
fn an_unreachable_row_fails_naming_the_line_and_the_leg() {
    let msg = failure("inverse-kinematics", "x,y,z,psi,theta,phi\n0,0,0.1132,0,0,0\n0.06,0,0.11,0,0,0\n");
    assert!(msg.contains("line 3") && msg.contains("leg ") && msg.contains("unreachable"), "{msg}");
    let msg = failure("inverse-kinematics", "x,y,z,psi,theta,phi\n0,0,0.16,0,0,0\n");
    assert!(msg.contains("line 2") && msg.contains("leg 1") && msg.contains("stroke"), "{msg}");
    let zeros = "0,0,0,0,0,0";
    let msg = failure(
        "inverse-dynamics",
        &format!(
            "x,y,z,psi,theta,phi,dx,dy,dz,dpsi,dtheta,dphi,ddx,ddy,ddz,ddpsi,ddtheta,ddphi\n0,0,0.11,0,1.5707963,0,{zeros},{zeros}\n"
        ),
    );
    assert!(msg.contains("line 2") && msg.contains("singularity"), "{msg}");
    let msg = failure("forward-kinematics", "l1,l2,l3,l4,l5,l6\n0.035,0.035,0.035,0.035,0.035,0.2\n");
    assert!(msg.contains("line 2") && msg.contains("leg 6"), "{msg}");
}

/// The numbers an error names, against the geometry: an unreachable 6-PUS leg's link length and
/// the platform joint's distance from its rail's line (formed here), and a 6-RUS crank's stroke
/// in radians.
#[test]
fn errors_name_the_geometrys_own_numbers_in_their_units() {
    // The message's numbers are written to six digits.
    const PRINTED: f64 = 1e-5;
    let after = |msg: &str, key: &str| -> f64 {
        let rest = &msg[msg.find(key).unwrap_or_else(|| panic!("{key}: {msg}")) + key.len()..];
        rest.split([' ', ')', ':']).next().unwrap().parse().unwrap()
    };
    let msg = failure("inverse-kinematics", "x,y,z,psi,theta,phi\n0.06,0,0.11,0,0,0\n");
    let leg = after(&msg, "unreachable: leg ") as usize;
    let model = Model::rcid();
    let Legs::Pus(legs) = &model.mechanism().legs else { panic!("the RCID is a 6-PUS") };
    let l = &legs[leg - 1];
    let s = Vector3::new(0.06, 0.0, 0.11) + l.platform;
    let w = s - l.base;
    let distance = (w - l.rail * w.dot(&l.rail)).norm();
    let (printed_l, printed_d) = (after(&msg, "(L = "), after(&msg, "the platform joint is "));
    assert!((printed_l - l.link.length).abs() <= PRINTED * l.link.length, "{msg}");
    assert!((printed_d - distance).abs() <= PRINTED * distance, "{distance}: {msg}");
    assert!(distance > l.link.length + 1e-3, "the pose is out of reach by more than a millimetre");
    // A 6-RUS crank past its stroke, given in radians.
    let dir = TempDir::new().unwrap();
    let text = Model::preset("servo-hexapod")
        .unwrap()
        .spec()
        .to_toml()
        .replace("stroke = [-1.3, 1.3]", "stroke = [-0.5, 0.5]");
    std::fs::write(dir.path().join("m.toml"), text).unwrap();
    let out = pardyn()
        .args(["inverse-kinematics", "--model"])
        .arg(dir.path().join("m.toml"))
        .write_stdin("x,y,z,psi,theta,phi\n0,0,0.14,0,0,0\n")
        .assert()
        .failure();
    let msg = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    assert!(msg.contains("q = 0.897432 rad,") && msg.contains("above the stroke [-0.5, 0.5] rad"), "{msg}");
}

#[test]
fn malformed_csv_gets_the_line_and_the_column() {
    let msg = failure("inverse-kinematics", "x,y,z,psi,theta,phi\n0,0,abc,0,0,0\n");
    assert!(msg.contains("line 2") && msg.contains("`z`") && msg.contains("not a number"), "{msg}");
    let msg = failure("inverse-kinematics", "x,y,z,psi,theta,phi\n0,0,0.11,0,0,0\n0,NaN,0.11,0,0,0\n");
    assert!(msg.contains("line 3") && msg.contains("`y`") && msg.contains("finite"), "{msg}");
    let msg = failure("inverse-kinematics", "x,y,z,psi,theta,phi\n0,0,inf,0,0,0\n");
    assert!(msg.contains("`z`") && msg.contains("finite"), "{msg}");
    let msg = failure("inverse-kinematics", "x,y,z,psi,theta\n0,0,0.11,0,0\n");
    assert!(msg.contains("missing") && msg.contains("`phi`"), "{msg}");
    let msg = failure("inverse-kinematics", "x,y,z,psi,theta,phi\n0,0,0.11,0,0\n");
    assert!(msg.contains("line: 2") || msg.contains("line 2"), "{msg}");
    let msg = failure("inverse-kinematics", "x,y,z,psi,theta,phi\n0,0,,0,0,0\n");
    assert!(msg.contains("`z`") && msg.contains("empty"), "{msg}");
    let msg = failure(
        "forward-dynamics",
        "x,y,z,psi,theta,phi,dx,dy,dz,dpsi,dtheta,dphi,tau1,tau2,tau3,tau4,tau5,tau6,fx\n",
    );
    assert!(msg.contains("`fy`"), "a partial wrench is refused: {msg}");
}

#[test]
fn a_bad_model_file_fails_naming_the_key() {
    let dir = TempDir::new().unwrap();
    for (text, key) in [
        ("[geometry]\n[link]\nmas = 0.1\n", "mas"),
        ("[geometry]\n[link]\nmass = -0.1\n", "link.mass"),
        ("", "no mechanism"),
        ("[link]\nmass = 0.1\n", "no mechanism"),
        ("[mechanism]\ntype = \"6-UPS\"\n", "six [[legs]]"),
    ] {
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, text).unwrap();
        let out = pardyn()
            .args(["inverse-kinematics", "--model"])
            .arg(&path)
            .write_stdin("x,y,z,psi,theta,phi\n")
            .assert()
            .failure()
            .get_output()
            .clone();
        let msg = String::from_utf8(out.stderr).unwrap();
        assert!(msg.contains(key), "{msg}");
    }
    let out = pardyn()
        .args(["model", "--model", "/nonexistent/model.toml"])
        .assert()
        .failure()
        .get_output()
        .clone();
    assert!(String::from_utf8(out.stderr).unwrap().contains("cannot read"));
}

#[test]
fn the_example_trajectory_has_consistent_derivatives() {
    // The shipped data must be what it claims: dx ≈ central difference of x, ddx of dx.
    // Over Δt = 0.01 s on motions of at most 1 Hz the central difference errs by
    // ~ (Δt)² (2π)² / 6 ≈ 7e-4 relative.
    const FD_RELATIVE: f64 = 2e-3;
    let (_, rows) = read_csv(&std::fs::read_to_string(example()).unwrap());
    for k in 1..rows.len() - 1 {
        let dt = num(&rows[k + 1], "t") - num(&rows[k - 1], "t");
        for (a, b) in POSE.iter().zip(RATE.iter()).chain(RATE.iter().zip(ACCEL.iter())) {
            let fd = (num(&rows[k + 1], a) - num(&rows[k - 1], a)) / dt;
            let v = num(&rows[k], b);
            let scale = rows.iter().map(|r| num(r, b).abs()).fold(0.0, f64::max);
            assert!((fd - v).abs() <= FD_RELATIVE * scale, "row {k}: d{a}/dt = {fd} vs {b} = {v}");
        }
    }
}

#[test]
fn ops_prints_table_2_beside_the_measured_counts() {
    let out = pardyn().arg("ops").assert().success().get_output().stdout.clone();
    let text = String::from_utf8(out).unwrap();
    // The paper's Table 2, typed here from the paper: Lagrange add, mult, div, then the
    // generalized momentum's, in the table's first six columns of each row.
    for (row, paper) in [
        ("mobile platform", ["310", "590", "0", "94", "226", "0"]),
        ("six actuators", ["3028", "4403", "30", "724", "940", "18"]),
        ("one translating link", ["751", "1579", "6", "131", "279", "4"]),
        ("one rotating link", ["2180", "3711", "7", "355", "664", "7"]),
        ("total", ["20924", "36733", "108", "3734", "6824", "84"]),
    ] {
        let line =
            text.lines().find(|l| l.starts_with(&format!("| {row} "))).unwrap_or_else(|| panic!("{row}"));
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        assert_eq!(cells[1..7], paper, "{row}: {line}");
    }
    for row in [
        "mobile platform",
        "six actuators",
        "one translating link",
        "one rotating link",
        "total",
        "fast path",
    ] {
        assert!(text.contains(row), "missing row {row}");
    }
    let executed = pardyn().args(["ops", "--executed"]).assert().success().get_output().stdout.clone();
    assert_ne!(executed, text.as_bytes(), "--executed counts differ from the non-trivial ones");
}

#[test]
fn bench_prints_a_table_of_timings() {
    let out = pardyn().args(["bench", "--seconds", "0.01"]).assert().success().get_output().stdout.clone();
    let text = String::from_utf8(out).unwrap();
    for row in ["inverse dynamics, fast path", "forward dynamics, fast path", "RK4 step", "million states/s"]
    {
        assert!(text.contains(row), "missing {row}:\n{text}");
    }
    assert!(!text.contains("NaN") && !text.contains("inf"));
    pardyn().args(["bench", "--seconds", "-1"]).assert().failure();
}

#[test]
fn demo_writes_the_results_folder() {
    let dir = TempDir::new().unwrap();
    let out_dir = dir.path().join("results");
    let text = stdout_of(pardyn().args(["demo", "--quiet", "--output-dir"]).arg(&out_dir));
    assert!(
        text.contains("computed torque")
            && text.contains("actuator PD")
            && text.contains("RMS position error")
    );
    for f in
        ["planned_forces.csv", "simulation_computed_torque.csv", "simulation_actuator_pd.csv", "summary.txt"]
    {
        assert!(out_dir.join(f).is_file(), "missing {f}");
    }
    for stem in
        ["pose", "tracking_error", "actuator_forces", "actuator_forces_inertial", "actuator_positions"]
    {
        for ext in ["png", "svg"] {
            let p = out_dir.join(format!("{stem}.{ext}"));
            assert!(
                std::fs::metadata(&p).map(|m| m.len() > 10_000).unwrap_or(false),
                "missing or empty {}",
                p.display()
            );
        }
    }
    // The planned forces at rest at the start: 2.943 N per actuator (rcid-model.md).
    let (_, rows) = read_csv(&std::fs::read_to_string(out_dir.join("planned_forces.csv")).unwrap());
    assert!((num(&rows[0], "tau1") - 2.943).abs() < 1e-9);
    // Its motion columns: the rates and accelerations against central differences of the pose
    // and the rates, the actuators' positions the inverse kinematics of the pose, their rates
    // central differences of the positions.
    let model = Model::rcid();
    let column = |name: &str| rows.iter().map(|r| num(r, name)).collect::<Vec<f64>>();
    let t = column("t");
    let h = t[1] - t[0];
    let differenced = |of: &str, rate: &str| {
        let (v, d) = (column(of), column(rate));
        let scale = d.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        assert!(scale > 0.0, "{rate} moves");
        for k in 1..v.len() - 1 {
            let central = (v[k + 1] - v[k - 1]) / (2.0 * h);
            assert!(
                (central - d[k]).abs() <= CENTRAL_DIFFERENCE * scale,
                "{rate} at t = {}: {} against {central}",
                t[k],
                d[k]
            );
        }
    };
    for (x, dx, ddx) in
        [("x", "dx", "ddx"), ("z", "dz", "ddz"), ("theta", "dtheta", "ddtheta"), ("phi", "dphi", "ddphi")]
    {
        differenced(x, dx);
        differenced(dx, ddx);
    }
    for (i, l, dl) in [(0, "l1", "dl1"), (3, "l4", "dl4"), (5, "l6", "dl6")] {
        differenced(l, dl);
        for r in rows.iter().step_by(97) {
            let q = pardyn::inverse_kinematics(&model, &six(r, &POSE)).unwrap();
            assert!((q[i] - num(r, l)).abs() < CLOSURE, "{l}: {} against {}", num(r, l), q[i]);
        }
    }
    // The computed-torque run tracks the tour to well under the PD baseline's error.
    let rms = |file: &str| {
        let (_, rows) = read_csv(&std::fs::read_to_string(out_dir.join(file)).unwrap());
        let s: f64 = rows
            .iter()
            .map(|r| num(r, "err_x").powi(2) + num(r, "err_y").powi(2) + num(r, "err_z").powi(2))
            .sum();
        (s / rows.len() as f64).sqrt()
    };
    let (ct, pd) = (rms("simulation_computed_torque.csv"), rms("simulation_actuator_pd.csv"));
    assert!(ct < 1e-5 && ct < pd / 3.0, "RMS errors: computed torque {ct:e} m, PD {pd:e} m");
}

#[test]
fn simulate_impedance_against_a_wall_reports_the_contact_force() {
    let dir = TempDir::new().unwrap();
    let text = stdout_of(
        pardyn()
            .args([
                "simulate",
                "--quiet",
                "--builtin",
                "hold",
                "--hold-offset",
                "0.005",
                "--controller",
                "impedance",
            ])
            .args(["--wall-height", "0.003", "--duration", "1.5", "--output-dir"])
            .arg(dir.path()),
    );
    // k_w K_d p / (k_w + K_d) with the defaults: 2e4 · 1500 · 0.002 / 21500 = 2.7907 N.
    assert!(text.contains("final contact force 2.79"), "{text}");
    assert!(dir.path().join("simulation.csv").is_file());
}

/// A settled hold against a plant heavier than the controller's model: what the plant's joints
/// carry beyond the nominal model's static forces at the settled pose is the extra weight.
/// After 3 s the computed-torque loop's transient (ω_n ≈ 20 rad/s) has decayed to about
/// e^{-60}; what is left is rounding on forces of about a thousand newtons (measured below
/// 1e-12 of them).
const SETTLED_RELATIVE: f64 = 1e-10;

/// `--payload-mismatch` scales the plant's platform mass and inertia (not the controller's
/// model), and `--initial-offset` starts the platform that far above the reference along z_B,
/// at an RK4 step of a quarter of the control period unless `--step` says otherwise.
#[test]
fn simulate_loads_the_plant_with_the_mismatch_and_starts_at_the_offset() {
    let dir = TempDir::new().unwrap();
    let run = |name: &str, args: &[&str]| {
        let out_dir = dir.path().join(name);
        let summary = stdout_of(
            pardyn()
                .args(["simulate", "--quiet", "--builtin", "hold", "--model", "preset:gough-stewart"])
                .args(args)
                .arg("--output-dir")
                .arg(&out_dir),
        );
        let text = std::fs::read_to_string(out_dir.join("simulation.csv")).unwrap();
        (summary, read_csv(&text).1)
    };
    // The start: the reference's pose, 2 mm higher.
    let (text, rows) = run("offset", &["--initial-offset", "0.002", "--duration", "0.01", "--rate", "500"]);
    assert!(text.contains("RK4 step 0.500 ms"), "a quarter of the 2 ms period: {text}");
    let refs = POSE.map(|k| format!("ref_{k}"));
    let refs: Vec<&str> = refs.iter().map(String::as_str).collect();
    let start = six(&rows[0], &POSE) - six(&rows[0], &refs);
    // (z_ref + 0.002) − z_ref in f64: within a rounding of the 1 m height.
    assert!((start - Vector6::new(0.0, 0.0, 0.002, 0.0, 0.0, 0.0)).amax() < 1e-15, "{start}");

    // Settled with 20 % more platform: the forces are the nominal model's at that pose (at rest)
    // plus the extra 120 kg's weight at the platform's centre of mass (0.45 m above P).
    let (_, rows) = run("heavier", &["--payload-mismatch", "0.2", "--duration", "3"]);
    let last = rows.last().unwrap();
    let (x, tau) = (six(last, &POSE), six(last, &["tau1", "tau2", "tau3", "tau4", "tau5", "tau6"]));
    assert!(six(last, &RATE).norm() < 1e-9, "settled: {}", six(last, &RATE));
    let model = Model::preset("gough-stewart").unwrap();
    let (m, com) = (model.platform().mass, model.platform().com);
    assert_eq!((m, com), (600.0, Vector3::new(0.0, 0.0, 0.45)), "the preset as the comment says");
    let weight = Vector3::new(0.0, 0.0, -9.81 * 0.2 * m);
    let lever = PoseKinematics::new(&model, &x).unwrap().b_r_p * com;
    let wrench = Vector6::from_iterator(weight.iter().copied().chain(lever.cross(&weight).iter().copied()));
    let zero = Vector6::zeros();
    let nominal = pardyn::inverse_dynamics_fast(&model, &x, &zero, &zero, None).unwrap();
    let expected = pardyn::inverse_dynamics_fast(&model, &x, &zero, &zero, Some(&wrench)).unwrap();
    assert!((tau - expected).amax() <= SETTLED_RELATIVE * expected.amax(), "{tau} against {expected}");
    assert!((tau - nominal).amax() > 100.0, "the extra weight shows: {tau} against {nominal}");
}

/// The summary's forces in the actuators' unit: N for sliders and legs, N·m for 6-RUS cranks.
#[test]
fn the_simulate_summary_gives_the_actuator_forces_in_their_unit() {
    let dir = TempDir::new().unwrap();
    for (preset, unit) in [("gough-stewart", "(N)"), ("servo-hexapod", "(N·m)")] {
        let text = stdout_of(
            pardyn()
                .args(["simulate", "--quiet", "--builtin", "hold", "--duration", "0.02"])
                .args(["--model", &format!("preset:{preset}"), "--output-dir"])
                .arg(dir.path().join(preset)),
        );
        assert!(text.contains(&format!("peak |tau| per actuator {unit}: ")), "{preset}: {text}");
    }
}

#[test]
fn simulate_refuses_bad_input() {
    let dir = TempDir::new().unwrap();
    let o = |args: &[&str]| {
        let out = pardyn()
            .arg("simulate")
            .arg("--quiet")
            .arg("--output-dir")
            .arg(dir.path())
            .args(args)
            .assert()
            .failure();
        String::from_utf8(out.get_output().stderr.clone()).unwrap()
    };
    assert!(o(&["--controller", "magic"]).contains("magic"));
    assert!(o(&["--kp=-5"]).contains("--kp must be"));
    assert!(o(&["--rate", "0"]).contains("--rate"));
    // A trajectory outside the workspace: rejected before anything runs, with its time and leg.
    let far = dir.path().join("far.csv");
    std::fs::write(&far, "t,x,y,z,psi,theta,phi\n0,0,0,0.1132,0,0,0\n1,0,0,0.18,0,0,0\n").unwrap();
    let msg = o(&["--trajectory", far.to_str().unwrap()]);
    assert!(msg.contains("t = ") && msg.contains("leg "), "{msg}");
    let nan = dir.path().join("nan.csv");
    std::fs::write(&nan, "t,x,y,z,psi,theta,phi\n0,0,0,0.1132,0,0,0\n1,0,NaN,0.1132,0,0,0\n").unwrap();
    let msg = o(&["--trajectory", nan.to_str().unwrap()]);
    assert!(msg.contains("line 3") && msg.contains("`y`"), "{msg}");
    // A run that hits a limit stops with a message, keeps its records, and fails.
    let msg = o(&["--builtin", "hold", "--force-limit", "1"]);
    assert!(msg.contains("saturated") && dir.path().join("simulation.csv").is_file(), "{msg}");
}

/// The `[limits]` force rating bounds each actuator's control (τ_i) in the export, with or
/// without friction's affine bias; a model without it leaves the controls free.
#[test]
fn export_mjcf_bounds_each_control_by_the_force_rating() {
    let dir = tempfile::tempdir().unwrap();
    let forces = [300.0, 310.0, 320.0, 330.0, 340.0, 350.0];
    let preset = pardyn::model::preset_text("gough-stewart").unwrap();
    for (name, extra, tag) in
        [("plain", "", "<motor "), ("biased", "\n[friction]\noffset = 2.0\n", "<general ")]
    {
        let path = dir.path().join(format!("{name}.toml"));
        let limits = format!("\n[limits]\nforce = {forces:?}\n");
        std::fs::write(&path, format!("{preset}{extra}{limits}")).unwrap();
        let out = pardyn().args(["export-mjcf", "--model", path.to_str().unwrap()]).assert().success();
        let xml = String::from_utf8(out.get_output().stdout.clone()).unwrap();
        let actuators: Vec<&str> = xml.lines().filter(|l| l.trim_start().starts_with(tag)).collect();
        assert_eq!(actuators.len(), 6, "{name}: {xml}");
        for (i, line) in actuators.iter().enumerate() {
            let range = format!("ctrllimited=\"true\" ctrlrange=\"-{} {}\"", forces[i], forces[i]);
            assert!(
                line.contains(&format!("name=\"tau{}\"", i + 1)) && line.contains(&range),
                "{name}: {line}"
            );
        }
    }
    // Without [limits], the drive's peak force bounds it: k_t I_peak r η = 0.8 N m/A · 40 A ·
    // 628.3 rad/m · 0.9 (the preset's drive).
    let out = pardyn().args(["export-mjcf", "--model", "preset:gough-stewart"]).assert().success();
    let xml = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let peak = 0.8 * 40.0 * (2.0 * std::f64::consts::PI / 0.010) * 0.9;
    let range = xml.lines().find(|l| l.contains("name=\"tau1\"")).unwrap();
    let value: f64 = range.split("ctrlrange=\"-").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert!((value - peak).abs() < 1e-9 * peak, "{value} vs {peak}");
    // A model with no rating at all has none.
    let out = pardyn().args(["export-mjcf", "--model", "preset:rcid"]).assert().success();
    assert!(!String::from_utf8(out.get_output().stdout.clone()).unwrap().contains("ctrlrange"));
}

#[test]
fn export_mjcf_writes_the_closed_chain() {
    let out = pardyn().arg("export-mjcf").assert().success().get_output().stdout.clone();
    let xml = String::from_utf8(out).unwrap();
    assert!(xml.starts_with("<!--") && xml.trim_end().ends_with("</mujoco>"));
    for (tag, n) in [
        ("<connect ", 6),
        ("<motor ", 6),
        ("type=\"slide\"", 9),
        ("type=\"hinge\"", 12),
        ("type=\"ball\"", 1),
    ] {
        assert_eq!(xml.matches(tag).count(), n, "{tag}");
    }
    // The model's masses and gravity are in the file (the MuJoCo cross-check in .ci/run loads it).
    assert!(xml.contains("mass=\"0.6\"") && xml.contains("gravity=\"0 0 -9.81\""), "{xml}");
}
