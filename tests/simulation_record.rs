//! The columns of `pardyn simulate`'s `simulation.csv`, each recomputed from the recorded motion
//! and the definitions alone, through the real binary: an impedance-controlled Gough–Stewart
//! platform pushing up against a stiff compliant ceiling.
//! - `l1..l6` against the leg lengths |p + R p_i − b_i| of the file's geometry (6-UPS);
//! - `dx..dphi` and `dl1..dl6` against the recorded poses and lengths by the trapezoidal rule;
//! - `ref_*` against the hold pose and `err_*` against pose − reference;
//! - `fx..mz` against the wall's law from the recorded height and rate;
//! - `tau1..tau6` and the contact force inside the integrator's steps: the mean acceleration over
//!   each control period, (ẋ_{k+1} − ẋ_k)/h, against forward dynamics at the period's midpoint
//!   under the recorded τ_k (held over the period) and the wall's force at that midpoint. A
//!   simulator that held the contact force of the period's start over its stages, or recorded τ of
//!   another tick, is 80 times and more away.

use std::process::Command;

use nalgebra::{Vector3, Vector6};
use pardyn::{Model, forward_dynamics_fast};

const MODEL: &str = "preset:gough-stewart";
/// The wall: 3 mm above home, 2e5 N/m (stiff, so that its force changes within a period), 20 N·s/m.
const WALL_HEIGHT: f64 = 0.003;
const WALL_STIFFNESS: f64 = 2.0e5;
const WALL_DAMPING: f64 = 20.0;
const HOLD_OFFSET: f64 = 0.005;

/// Shortest round-trip decimal text of O(1) values: rounding only.
const EXACT_ABSOLUTE: f64 = 1e-12;
/// The wall's force recomputed from the recorded height and rate (shortest round-trip text), N:
/// rounding of k δ with k = 2e5 N/m and δ ~ 1e-3 m read to 1e-16 m.
const WRENCH_ABSOLUTE: f64 = 1e-9;
/// The trapezoidal rule over one 1 ms period of a smooth motion, Δx − h(ẋ_k + ẋ_{k+1})/2 =
/// O(h³ x⃛), relative to h max|ẋ|: measured 1e-5 at most (the first periods, when the platform
/// starts 2 mm into the wall); a rate recorded a tick late is 0.1 and more.
const DIFFERENCE_RELATIVE: f64 = 1e-4;
/// The mean acceleration of a period against the acceleration at its midpoint: O(h² ẍ̈) plus the
/// midpoint state's own O(h²) error, measured 9.5e-6 of the accelerations' scale; the wall's force
/// held at the period's start gives 7.4e-4.
const MIDPOINT_RELATIVE: f64 = 5e-5;

struct Table {
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn column(&self, name: &str) -> Vec<f64> {
        let k = self.names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no column {name}"));
        self.rows.iter().map(|r| r[k]).collect()
    }
    fn six(&self, row: usize, names: &[String]) -> Vector6<f64> {
        Vector6::from_fn(|i, _| {
            let k = self.names.iter().position(|n| *n == names[i]).unwrap();
            self.rows[row][k]
        })
    }
}

fn names(prefix: &str, suffixes: &[&str]) -> Vec<String> {
    suffixes.iter().map(|s| format!("{prefix}{s}")).collect()
}

const POSE: [&str; 6] = ["x", "y", "z", "psi", "theta", "phi"];
const NUMBERED: [&str; 6] = ["1", "2", "3", "4", "5", "6"];

/// The run's record and its `summary.txt`.
fn run() -> (Table, String) {
    let hold = ["--hold-offset", &HOLD_OFFSET.to_string(), "--wall-height", &WALL_HEIGHT.to_string()]
        .map(String::from);
    let wall = ["--wall-stiffness", &WALL_STIFFNESS.to_string(), "--wall-damping", &WALL_DAMPING.to_string()]
        .map(String::from);
    let args: Vec<String> = ["--controller", "impedance", "--builtin", "hold", "--duration", "1"]
        .iter()
        .map(|s| s.to_string())
        .chain(hold)
        .chain(wall)
        .collect();
    simulated(&args)
}

/// `pardyn simulate --model MODEL` with `args`: its record and its `summary.txt`.
fn simulated(args: &[String]) -> (Table, String) {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(assert_cmd::cargo::cargo_bin("pardyn"))
        .current_dir(dir.path())
        .args(["simulate", "--model", MODEL])
        .args(args)
        .args(["--output-dir", "run"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(dir.path().join("run/simulation.csv")).unwrap();
    let mut lines = text.lines();
    let names = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (Table { names, rows }, std::fs::read_to_string(dir.path().join("run/summary.txt")).unwrap())
}

fn wall_force(z: f64, z_dot: f64, home_z: f64) -> f64 {
    // The ceiling at home + WALL_HEIGHT, normal −z: penetration δ = z − z_wall, F = −max(0, kδ + cδ̇).
    let delta = z - (home_z + WALL_HEIGHT);
    if delta <= 0.0 { 0.0 } else { -(WALL_STIFFNESS * delta + WALL_DAMPING * z_dot).max(0.0) }
}

#[test]
fn every_column_of_the_record_follows_from_the_recorded_motion() {
    let (table, _) = run();
    let model = Model::preset("gough-stewart").unwrap();
    let home = model.home_pose();
    let (t, n) = (table.column("t"), table.rows.len());
    let h = t[1] - t[0];
    assert!(n > 900, "a second at 1 kHz: {n} rows");
    let pose = |k: usize| table.six(k, &names("", &POSE));
    let rate = |k: usize| table.six(k, &names("d", &POSE));
    let lengths = |k: usize| table.six(k, &names("l", &NUMBERED));
    let spec = model.spec().legs.as_ref().unwrap();

    let mut contact_rows = 0;
    let (mut rate_scale, mut rate_worst, mut dl_scale, mut dl_worst) = (0f64, 0f64, 0f64, 0f64);
    for k in 0..n {
        let x = pose(k);
        // Leg lengths from the geometry.
        let r = pardyn::kinematics::rotation(x[3], x[4], x[5]);
        let p = Vector3::new(x[0], x[1], x[2]);
        for (i, leg) in spec.iter().enumerate() {
            let s = p + r * Vector3::from(leg.platform.unwrap());
            let q = (s - Vector3::from(leg.base.unwrap())).norm();
            assert!(
                (lengths(k)[i] - q).abs() < EXACT_ABSOLUTE,
                "row {k}: l{} {} vs |s − b| {q}",
                i + 1,
                lengths(k)[i]
            );
        }
        // Reference and error.
        let reference = table.six(k, &names("ref_", &POSE));
        let hold = home + Vector6::new(0.0, 0.0, HOLD_OFFSET, 0.0, 0.0, 0.0);
        assert!((reference - hold).abs().max() < EXACT_ABSOLUTE, "row {k}: reference {reference} vs hold");
        let err = table.six(k, &names("err_", &POSE));
        assert!((err - (x - reference)).abs().max() < EXACT_ABSOLUTE, "row {k}: err vs pose − reference");
        // The contact wrench.
        let w = table.six(k, &["fx", "fy", "fz", "mx", "my", "mz"].map(String::from));
        let fz = wall_force(x[2], rate(k)[2], home[2]);
        assert!(
            (w - Vector6::new(0.0, 0.0, fz, 0.0, 0.0, 0.0)).abs().max() < WRENCH_ABSOLUTE,
            "row {k}: wrench {w} vs {fz}"
        );
        contact_rows += usize::from(fz != 0.0);
        // Rates by the trapezoidal rule over each control period (within a period the motion is
        // smooth: τ is held; across ticks its acceleration jumps, which central differences
        // spanning two periods would feel).
        if k + 1 < n {
            let dx = pose(k + 1) - pose(k) - (rate(k) + rate(k + 1)) * (h / 2.0);
            rate_worst = rate_worst.max(dx.abs().max());
            rate_scale = rate_scale.max(h * rate(k).abs().max());
            let dl = |k: usize| table.six(k, &names("dl", &NUMBERED));
            let d = lengths(k + 1) - lengths(k) - (dl(k) + dl(k + 1)) * (h / 2.0);
            dl_worst = dl_worst.max(d.abs().max());
            dl_scale = dl_scale.max(h * dl(k).abs().max());
        }
    }
    assert!(contact_rows > n / 2, "the platform is against the wall most of the run: {contact_rows} of {n}");
    assert!(
        rate_worst < DIFFERENCE_RELATIVE * rate_scale,
        "rates vs differences {rate_worst:e} of {rate_scale:e}"
    );
    assert!(dl_worst < DIFFERENCE_RELATIVE * dl_scale, "dl vs differences {dl_worst:e} of {dl_scale:e}");

    // τ and the contact force within the steps: the mean acceleration of each period.
    let (mut worst, mut scale) = (0f64, 0f64);
    for k in 0..n - 1 {
        let mean = (rate(k + 1) - rate(k)) / h;
        let (x, xd) = ((pose(k) + pose(k + 1)) / 2.0, (rate(k) + rate(k + 1)) / 2.0);
        let w = Vector6::new(0.0, 0.0, wall_force(x[2], xd[2], home[2]), 0.0, 0.0, 0.0);
        let tau = table.six(k, &names("tau", &NUMBERED));
        let acc = forward_dynamics_fast(&model, &x, &xd, &tau, Some(&w)).unwrap();
        worst = worst.max((acc - mean).abs().max());
        scale = scale.max(mean.abs().max());
    }
    assert!(
        worst < MIDPOINT_RELATIVE * scale,
        "the recorded forces do not make the recorded motion: {worst:e} of {scale:e}"
    );
}

/// The summary prints six significant digits: half a unit of the sixth.
const SUMMARY_DIGITS: f64 = 5e-6;

/// The number after `key` in `text` (up to the next space or comma).
fn after(text: &str, key: &str) -> f64 {
    let start = text.find(key).unwrap_or_else(|| panic!("no `{key}` in {text}")) + key.len();
    text[start..].split([' ', ',']).next().unwrap().parse().unwrap()
}

/// `summary.txt`'s tracking and effort figures recomputed from the record it summarizes: the RMS
/// and the largest of |p − p_ref| (mm), the RMS of the largest Euler-angle error (deg), each
/// actuator's peak |τ_i|, and the actuators' net work Σ τ·l̇ h and the energy Σ |τ_i l̇_i| h
/// they deliver or absorb over the records (h the record's period), each to the summary's six
/// digits.
#[test]
fn the_summary_is_the_records_figures() {
    // The wall run, and the actuator PD on the circle, whose legs extend and retract at once (the
    // energy's sum of |τ_i l̇_i| then differs from |Σ τ_i l̇_i|).
    let circle = ["--controller", "actuator-pd", "--builtin", "circle", "--duration", "2"].map(String::from);
    for (table, summary) in [run(), simulated(&circle)] {
        summary_matches(&table, &summary);
    }
}

/// The checks of [`the_summary_is_the_records_figures`] on one run.
fn summary_matches(table: &Table, summary: &str) {
    let n = table.rows.len();
    let (x, r) = (names("", &POSE), names("ref_", &POSE));
    let (tau, l_dot) = (names("tau", &NUMBERED), names("dl", &NUMBERED));
    let h = table.column("t")[1] - table.column("t")[0];
    let (mut position2, mut largest, mut orientation2) = (0.0, 0.0f64, 0.0);
    let (mut peak, mut work, mut energy) = (Vector6::<f64>::zeros(), 0.0, 0.0);
    for k in 0..n {
        let e = table.six(k, &x) - table.six(k, &r);
        let p = Vector3::new(e[0], e[1], e[2]).norm();
        let o = e[3].abs().max(e[4].abs()).max(e[5].abs());
        (position2, largest, orientation2) = (position2 + p * p, largest.max(p), orientation2 + o * o);
        let (t, v) = (table.six(k, &tau), table.six(k, &l_dot));
        peak = peak.zip_map(&t, |a, b| a.max(b.abs()));
        work += t.dot(&v) * h;
        energy += t.component_mul(&v).abs().sum() * h;
    }
    let expected = [
        ("RMS position error ", (position2 / n as f64).sqrt() * 1e3),
        ("(max ", largest * 1e3),
        ("RMS orientation error ", (orientation2 / n as f64).sqrt().to_degrees()),
        ("actuator work ", work),
        (" J net, ", energy),
    ];
    for (key, value) in expected {
        let printed = after(summary, key);
        assert!(
            (printed - value).abs() <= SUMMARY_DIGITS * value.abs(),
            "{key}: {printed} printed, {value} from the record\n{summary}"
        );
    }
    let line = summary.lines().find(|l| l.contains("peak |tau| per actuator")).unwrap();
    let printed: Vec<f64> =
        line.split(": ").nth(1).unwrap().split(", ").map(|v| v.parse().unwrap()).collect();
    for i in 0..6 {
        assert!(
            (printed[i] - peak[i]).abs() <= SUMMARY_DIGITS * peak[i],
            "peak |tau{}|: {} printed, {}",
            i + 1,
            printed[i],
            peak[i]
        );
    }
}
