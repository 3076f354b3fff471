//! The identification workflow through the real binary: `excite` → `simulate` the "true" robot
//! → `identify` from the nominal model → the identified model file, loaded by the other
//! commands, predicts the true robot's forces on another trajectory.

use std::path::Path;

use assert_cmd::Command;
use tempfile::TempDir;

/// The true robot's platform mass (the nominal's 600 kg plus 30 %), kg.
const TRUE_PLATFORM_MASS: f64 = 780.0;
/// Its pistons' mass (the nominal's), kg.
const TRUE_PISTON_MASS: f64 = 9.0;
/// Its viscous friction, N·s/m (the nominal model has none).
const TRUE_VISCOUS: f64 = 300.0;
/// From a noise-free log (the simulation's exact encoders and forces) the estimates are limited
/// by the filtered derivatives alone: within 0.5 % of the truth.
const NOISE_FREE_RELATIVE: f64 = 5e-3;
/// The identified model predicts another trajectory's forces to this fraction of their peak
/// (RMS); the nominal model, without payload or friction, is off by about 20 %.
const PREDICTION_RELATIVE: f64 = 1e-3;

fn pardyn(dir: &Path) -> Command {
    let mut c = Command::cargo_bin("pardyn").expect("the binary is built");
    c.current_dir(dir);
    c
}

fn stdout(c: &mut Command) -> String {
    String::from_utf8(c.assert().success().get_output().stdout.clone()).unwrap()
}

/// Column `name` of a CSV file.
fn column(path: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let c = lines.next().unwrap().split(',').position(|h| h == name).unwrap();
    lines.map(|l| l.split(',').nth(c).unwrap().parse().unwrap()).collect()
}

#[test]
fn excite_simulate_identify_and_validate_a_gough_stewart_platform() {
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let nominal = stdout(pardyn(d).args(["model", "--model", "preset:gough-stewart"]));
    std::fs::write(d.join("nominal.toml"), &nominal).unwrap();
    let truth = nominal.replace("mass = 600.0", &format!("mass = {TRUE_PLATFORM_MASS:?}"))
        + &format!("\n[friction]\nviscous = {TRUE_VISCOUS:?}\ncoulomb = 40.0\noffset = 5.0\n");
    assert_ne!(truth, nominal);
    std::fs::write(d.join("true.toml"), truth).unwrap();
    let excite = |seed: &str, out: &str| {
        pardyn(d)
            .args([
                "excite",
                "--model",
                "nominal.toml",
                "--period",
                "6",
                "--periods",
                "1",
                "--candidates",
                "8",
            ])
            .args(["--seed", seed, "-o", out])
            .assert()
            .success();
    };
    excite("1", "excitation.csv");
    pardyn(d)
        .args([
            "simulate",
            "--model",
            "true.toml",
            "--trajectory",
            "excitation.csv",
            "-q",
            "--output-dir",
            "run",
        ])
        .assert()
        .success();
    // The log may not be overwritten by the identified model.
    pardyn(d)
        .args(["identify", "--model", "nominal.toml", "--input", "run/simulation.csv"])
        .args(["--output", "run/simulation.csv"])
        .assert()
        .failure();
    assert!(column(&d.join("run/simulation.csv"), "tau1").len() > 1000, "the log is intact");
    let summary = stdout(
        pardyn(d).args(["identify", "--model", "nominal.toml", "--input", "run/simulation.csv"]).args([
            "--output",
            "identified.toml",
            "--report",
            "report",
        ]),
    );
    assert!(summary.contains("platform.mass + 6 piston.mass"), "{summary}");
    for f in ["parameters.csv", "base_parameters.csv", "forces.png", "residuals.svg", "summary.txt"] {
        assert!(d.join("report").join(f).exists(), "report/{f}");
    }
    // The identified model file is complete: every command loads it.
    let identified =
        pardyn::Model::from_toml(&std::fs::read_to_string(d.join("identified.toml")).unwrap()).unwrap();
    // The platform's mass is determined with the pistons' (point masses at its joints).
    let piston = identified.spec().piston.as_ref().and_then(|p| p.mass).unwrap();
    let mass = identified.platform().mass + 6.0 * piston;
    let truth = TRUE_PLATFORM_MASS + 6.0 * TRUE_PISTON_MASS;
    assert!((mass - truth).abs() < NOISE_FREE_RELATIVE * truth, "platform.mass + 6 piston.mass = {mass}");
    let f = identified.friction().expect("friction identified");
    for v in f.viscous {
        assert!((v - TRUE_VISCOUS).abs() < NOISE_FREE_RELATIVE * TRUE_VISCOUS, "viscous {v}");
    }
    // Validation on another trajectory.
    excite("2", "validation.csv");
    pardyn(d)
        .args([
            "simulate",
            "--model",
            "true.toml",
            "--trajectory",
            "validation.csv",
            "-q",
            "--output-dir",
            "check",
        ])
        .assert()
        .success();
    for (model, bound) in [("identified.toml", PREDICTION_RELATIVE), ("nominal.toml", f64::INFINITY)] {
        let out = format!("pred-{model}.csv");
        pardyn(d)
            .args(["inverse-dynamics", "--model", model, "--input", "validation.csv", "-o", &out])
            .assert()
            .success();
        for i in 1..=6 {
            let measured = column(&d.join("check/simulation.csv"), &format!("tau{i}"));
            let predicted = column(&d.join(&out), &format!("tau{i}"));
            let peak = measured.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let rms = (measured.iter().zip(&predicted).map(|(a, b)| (a - b).powi(2)).sum::<f64>()
                / measured.len() as f64)
                .sqrt();
            if bound.is_finite() {
                assert!(rms < bound * peak, "{model}: actuator {i} off by {rms} N RMS (peak {peak} N)");
            } else {
                assert!(
                    rms > 100.0 * PREDICTION_RELATIVE * peak,
                    "the nominal model is clearly off: {rms} N"
                );
            }
        }
    }
}
