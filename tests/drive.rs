//! The drives (`[drive]`): the rotors' reflected inertia against Lagrange's equations with the
//! rotors' energy, the energy balance of a simulated run through the motors, the motor
//! quantities of `inverse-dynamics --motor`, `check`'s and `capability`'s motor limits through the
//! real binary, identification of the rotors, and the checks of the section.

use super::common;

use std::path::Path;

use assert_cmd::Command;
use common::*;
use nalgebra::Vector6;
use pardyn::simulate::{ComputedTorque, Config, FreeSpace, Integrator, State, simulate};
use pardyn::trajectory::Trajectory;
use pardyn::{Error, Model, forward_dynamics_fast, inverse_dynamics_fast, lagrange};

/// Both formulations exact: rounding only (the bar for the rotors against the engines is
/// 1e-9).
const LAGRANGE_RELATIVE: f64 = 1e-9;

/// The preset's text with its `[drive]` section replaced by `drive` (or removed with "").
fn with_drive(preset: &str, drive: &str) -> String {
    let text = Model::preset(preset).unwrap().spec().to_toml();
    let mut out = String::new();
    let mut skip = false;
    for line in text.lines() {
        if line.starts_with('[') {
            skip = line.trim() == "[drive]";
        }
        if !skip {
            out.push_str(line);
            out.push('\n');
        }
    }
    if drive.is_empty() { out } else { format!("{out}\n[drive]\n{drive}\n") }
}

/// `plant` along `trajectory` under computed torque on `controller`'s model (1 kHz, RK4 at
/// `step`), from the trajectory's start; it must run to the end.
fn computed_torque_run(
    plant: &Model,
    controller: &Model,
    trajectory: &dyn Trajectory,
    step: f64,
) -> pardyn::simulate::Outcome {
    let config = Config {
        duration: trajectory.duration(),
        control_period: 1e-3,
        integrator: Integrator::Rk4 { step },
        force_limit: None,
    };
    let mut law =
        ComputedTorque { model: controller.clone(), kp: Vector6::repeat(400.0), kd: Vector6::repeat(40.0) };
    let s0 = trajectory.sample(0.0);
    let run = simulate(
        plant,
        trajectory,
        &mut law,
        &FreeSpace,
        State { x: s0.x, x_dot: s0.x_dot },
        &config,
        &mut |_| {},
    );
    assert!(run.stop.is_none(), "{:?}", run.stop);
    run
}

fn model(text: &str) -> Model {
    Model::from_toml(text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// A 6-PUS with heavy rotors of different sizes on each slider (a ball screw of 10 mm lead).
fn hexaglide_with_rotors() -> Model {
    model(&with_drive(
        "hexaglide",
        "ratio = 628.3185307179587\nrotor_inertia = [1e-4, 2e-4, 3e-4, 1.5e-4, 2.5e-4, 0.5e-4]\nefficiency = 0.9",
    ))
}

#[test]
fn the_rotors_follow_lagrange_with_their_energy() {
    for (name, m) in [
        ("hexaglide, rotors", hexaglide_with_rotors()),
        ("gough-stewart preset", Model::preset("gough-stewart").unwrap()),
        ("servo-hexapod preset", Model::preset("servo-hexapod").unwrap()),
    ] {
        let none = model(&with_drive(
            match m.kind() {
                pardyn::LegKind::Pus => "hexaglide",
                pardyn::LegKind::Ups => "gough-stewart",
                pardyn::LegKind::Rus => "servo-hexapod",
            },
            "",
        ));
        let mut largest_effect = 0.0f64;
        for (x, xd, xdd) in pardyn::effort::sample_states(&m, 8) {
            let tau = inverse_dynamics_fast(&m, &x, &xd, &xdd, None).unwrap();
            let lag = lagrange::dynamics(&m, &x, &xd, &xdd).unwrap();
            let pk = pardyn::kinematics::PoseKinematics::new(&m, &x).unwrap();
            let tau_lag = pk.actuator_forces(&lag.force);
            let d = rel_diff(tau.as_slice(), tau_lag.as_slice(), 0.0);
            assert!(d < LAGRANGE_RELATIVE, "{name}: tau vs Lagrange {d:e}");
            let back = forward_dynamics_fast(&m, &x, &xd, &tau, None).unwrap();
            assert!(rel_diff(back.as_slice(), xdd.as_slice(), 1.0) < 1e-10, "{name}: FD(ID)");
            // The rotors' share is J_r q̈ (the breakdown), and it is what the drive adds.
            let mut ws = pardyn::Workspace::new(&m);
            let f = *pardyn::inverse_dynamics(&m, &mut ws, &x, &xd, &xdd, None).unwrap();
            let j_r = m.drive().unwrap().reflected_inertias();
            for (i, j) in j_r.iter().enumerate() {
                assert!((f.rotors[i] - j * ws.l_ddot[i]).abs() <= 1e-12 * f.rotors[i].abs().max(1e-300));
            }
            let without = inverse_dynamics_fast(&none, &x, &xd, &xdd, None).unwrap();
            let d = rel_diff((tau - f.rotors).as_slice(), without.as_slice(), 0.0);
            assert!(d < LAGRANGE_RELATIVE, "{name}: tau less the rotors is the model without them: {d:e}");
            largest_effect = largest_effect.max(f.rotors.amax() / tau.amax());
        }
        assert!(largest_effect > 1e-3, "{name}: the rotors matter ({largest_effect:e} of tau)");
    }
}

/// A run under computed torque on the Gough–Stewart with its ball-screw servos: the work the
/// actuators do on their joints, Σ τ·Δq over the control ticks (τ is held over each tick, so
/// that sum is exact), is the change of the bodies' and rotors' energy (Lagrange's energies,
/// written from positions); the motors' electrical energy is that work plus the copper and
/// transmission losses, each ≥ 0.
#[test]
fn a_run_keeps_the_energy_balance_through_the_motors() {
    // RK4 at 0.1 ms on a 2 s motion of the cockpit: truncation far below; the bar is set by
    // the rounding of energies of order 10 kJ summed over 2000 ticks.
    const BALANCE_RELATIVE: f64 = 1e-6;
    let m = Model::preset("gough-stewart").unwrap();
    let [radius, _] = pardyn::task_space::task_workspace(&m);
    let trajectory = pardyn::trajectory::Circle {
        centre: m.home_pose(),
        radius: 0.5 * radius,
        frequency: 0.5,
        duration: 2.0,
        ramp: 0.5,
    };
    let run = computed_torque_run(&m, &m, &trajectory, 1e-4);
    let energy = |r: &pardyn::simulate::Record| {
        let e = lagrange::energies(&m, &r.state.x, &r.state.x_dot).unwrap();
        e.kinetic + e.potential
    };
    let drive = m.drive().unwrap();
    let (mut work, mut copper, mut transmission, mut electrical) = (0.0, 0.0, 0.0, 0.0);
    for w in run.records.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        // τ_a is held from a to b: the joints' work is exact; the motors' powers by the
        // trapezoidal rule of their values at the two ends under τ_a.
        work += a.tau.dot(&(b.l - a.l));
        let dt = b.t - a.t;
        for i in 0..6 {
            let (p, q) = (
                drive.motor(i, a.tau[i], a.l_dot[i]).unwrap(),
                drive.motor(i, a.tau[i], b.l_dot[i]).unwrap(),
            );
            for m in [p, q] {
                assert!(m.copper_loss >= 0.0);
                // What the transmission loses: the shaft's power less the joint's, ≥ 0 (to the
                // rounding of the two powers).
                let loss = m.mechanical_power - a.tau[i] * m.speed / drive.ratio[i];
                // ≥ 0 to the rounding of the two powers (the loss vanishes as q̇ → 0).
                assert!(loss >= -1e-12 * m.mechanical_power.abs(), "a transmission that gives power: {loss}");
                // U I = R I² + T ω_m: the motor's own balance.
                assert!(
                    (m.electrical_power - m.copper_loss - m.mechanical_power).abs()
                        <= 1e-9 * m.electrical_power.abs().max(1.0)
                );
            }
            let joint = |v: f64| a.tau[i] * v;
            copper += 0.5 * (p.copper_loss + q.copper_loss) * dt;
            transmission += 0.5
                * ((p.mechanical_power - joint(a.l_dot[i])) + (q.mechanical_power - joint(b.l_dot[i])))
                * dt;
            electrical += 0.5 * (p.electrical_power + q.electrical_power) * dt;
        }
    }
    let delta = energy(run.records.last().unwrap()) - energy(&run.records[0]);
    let scale = run.records.iter().fold(0.0f64, |s, r| s.max(energy(r).abs()));
    assert!(
        (work - delta).abs() < BALANCE_RELATIVE * scale,
        "work {work} J vs the energy's change {delta} J"
    );
    assert!(copper > 0.0 && transmission > 0.0, "losses: copper {copper} J, transmission {transmission} J");
    // The joints' power by the trapezoid against the exact work: the tick's velocity change.
    let joints = electrical - copper - transmission;
    assert!(
        (joints - work).abs() < 1e-3 * work.abs().max(scale * 1e-3),
        "electrical {electrical} J: joints {joints} J vs work {work} J"
    );
}

fn pardyn(dir: &Path) -> Command {
    let mut c = Command::cargo_bin("pardyn").expect("the binary is built");
    c.current_dir(dir);
    c
}

/// Six ratios (rad/m; the first a 5 mm lead) and torque constants (N·m/A), each different on
/// each actuator, so that a value taken from another actuator's shows.
const RATIOS: [f64; 6] = [628.3185307179587, 600.0, 650.0, 700.0, 560.0, 630.0];
const TORQUE_CONSTANTS: [f64; 6] = [0.8, 0.75, 0.85, 0.7, 0.9, 0.78];

/// Six values as a TOML array, each in its shortest round-trip form.
fn toml_list(v: [f64; 6]) -> String {
    format!("[{}]", v.map(|x| format!("{x:?}")).join(", "))
}

/// `inverse-dynamics --motor` against the drive's equations computed here: I = T/k_t with
/// T = τ/(r η) while the motor drives and τ η_b / r while it is driven (q̇ far above the
/// smoothing scale), U = R I + k_t r q̇.
#[test]
fn the_motor_columns_follow_the_drive_equations() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Every constant different on each actuator, so that one taken from another's shows.
    let r = RATIOS;
    let eta = [0.9, 0.88, 0.92, 0.86, 0.9, 0.94];
    let eta_b = [0.85, 0.8, 0.87, 0.82, 0.84, 0.9];
    let k_t = TORQUE_CONSTANTS;
    let res = [0.6, 0.55, 0.65, 0.5, 0.7, 0.62];
    let drive = format!(
        "ratio = {}\nrotor_inertia = 6.0e-4\nefficiency = {}\nback_efficiency = {}\ntorque_constant = {}\n\
         resistance = {}\nvoltage = 560.0\ncurrent_peak = 40.0\ncurrent_continuous = 12.0",
        toml_list(r),
        toml_list(eta),
        toml_list(eta_b),
        toml_list(k_t),
        toml_list(res)
    );
    std::fs::write(d.join("m.toml"), with_drive("gough-stewart", &drive)).unwrap();
    let out = pardyn(d)
        .args(["trajectory", "--builtin", "circle", "--model", "m.toml", "-o", "circle.csv"])
        .assert()
        .success();
    drop(out);
    // The fast path's columns, and the breakdown's (the workspace's path), each from its own
    // actuator motion.
    for flags in [&["--motor"][..], &["--motor", "--breakdown"]] {
        let out = pardyn(d)
            .args(["inverse-dynamics", "--model", "m.toml", "--input", "circle.csv"])
            .args(flags)
            .assert()
            .success();
        let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("{name}"));
        let mut driven = 0;
        for line in lines {
            let v: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
            for i in 1..=6 {
                let (tau, q_dot) = (v[col(&format!("tau{i}"))], v[col(&format!("dl{i}"))]);
                if q_dot.abs() < 0.03 {
                    // The transmission's smoothing (1 mm/s): beyond 30 mm/s tanh is 1 in f64.
                    continue;
                }
                let motoring = tau * q_dot > 0.0;
                driven += usize::from(!motoring);
                let (r, eta, eta_b, k_t, res) = (r[i - 1], eta[i - 1], eta_b[i - 1], k_t[i - 1], res[i - 1]);
                let torque = if motoring { tau / (r * eta) } else { tau * eta_b / r };
                let current = torque / k_t;
                let voltage = res * current + k_t * r * q_dot;
                let close = |name: &str, expected: f64| {
                    let got = v[col(&format!("{name}{i}"))];
                    assert!(
                        (got - expected).abs() <= 1e-9 * expected.abs().max(1e-9),
                        "{name}{i}: {got} vs {expected}"
                    );
                };
                close("motor_torque", torque);
                close("motor_speed", r * q_dot);
                close("current", current);
                close("voltage", voltage);
                close("mechanical_power", torque * r * q_dot);
                close("electrical_power", voltage * current);
                close("copper_loss", res * current * current);
            }
        }
        assert!(driven > 10, "the circle back-drives some motors ({driven} samples, {flags:?})");
    }
}

/// `check` judges each motor rating with a case that leaves it (the preset's servo with that one
/// rating lowered below what the circle needs), exits 1 and names the actuator; the preset itself
/// passes.
#[test]
fn check_names_each_motor_limit_the_trajectory_leaves() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let base = "ratio = 628.3185307179587\nrotor_inertia = 6.0e-4\nefficiency = 0.90\nback_efficiency = 0.85\n\
                torque_constant = 0.8\nresistance = 0.6";
    let ratings = |peak: f64, cont: Option<f64>, volts: f64, speed: f64| {
        let cont = cont.map_or(String::new(), |c| format!("\ncurrent_continuous = {c:?}"));
        format!("{base}\ncurrent_peak = {peak:?}{cont}\nvoltage = {volts:?}\nspeed = {speed:?}")
    };
    std::fs::write(d.join("ok.toml"), with_drive("gough-stewart", &ratings(40.0, Some(12.0), 560.0, 471.24)))
        .unwrap();
    pardyn(d)
        .args(["trajectory", "--builtin", "circle", "--model", "ok.toml", "-o", "c.csv"])
        .assert()
        .success();
    let out = pardyn(d).args(["check", "--model", "ok.toml", "--input", "c.csv"]).assert().success();
    let report = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(report.contains("peak current") && report.contains("RMS current"), "{report}");
    assert!(report.contains("verdict: within every limit"), "{report}");
    // What the circle needs, read from the report's line for actuator 1 … and the limit below it.
    for (rating, drive) in [
        ("current_peak", ratings(0.5, None, 560.0, 471.24)),
        ("current_continuous", ratings(40.0, Some(0.3), 560.0, 471.24)),
        ("voltage", ratings(40.0, Some(12.0), 20.0, 471.24)),
        ("speed", ratings(40.0, Some(12.0), 560.0, 20.0)),
    ] {
        std::fs::write(d.join("tight.toml"), with_drive("gough-stewart", &drive)).unwrap();
        // The speed rating also lowers the joint speed rating the drive gives; give [limits] so that
        // only the motor check speaks.
        let text = std::fs::read_to_string(d.join("tight.toml")).unwrap()
            + "\n[limits]\nforce = 1e6\nspeed = 10.0\n";
        std::fs::write(d.join("tight.toml"), text).unwrap();
        let out =
            pardyn(d).args(["check", "--model", "tight.toml", "--input", "c.csv"]).assert().failure().code(1);
        let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
        assert!(err.contains(&format!("drive.{rating}")) && err.contains("actuator "), "{rating}: {err}");
        for other in ["current_peak", "current_continuous", "voltage", "speed"] {
            if other != rating {
                assert!(!err.contains(&format!("drive.{other} =")), "{rating} alone: {err}");
            }
        }
        if rating != "current_continuous" {
            assert!(err.contains("(t = "), "{rating}: the time is named: {err}");
        }
    }
}

/// The trapezoidal rule over whole periods of sin² is exact to rounding (its error terms are
/// the harmonics the samples alias, none below the sampling rate): what the duty's RMS current
/// and drawn energy may differ by from their closed forms here.
const WHOLE_PERIODS_RELATIVE: f64 = 1e-12;

/// The duty's RMS currents and energies against closed forms: at rest (q̇ = 0, so the smoothed
/// efficiency is 1 and the back-EMF zero), joint forces τ_i = A_i sin(2π t + φ_i) over four whole
/// periods give motor currents I_i = τ_i/(r_i k_t,i) whose RMS is their amplitude over √2, and
/// draw ∑ R_i ∫ I_i² dt from the bus with nothing regenerated.
#[test]
fn the_duty_rms_current_and_energy_follow_their_closed_forms() {
    let model = Model::preset("gough-stewart").unwrap();
    let drive = model.drive().unwrap();
    let (k_t, r) = (drive.torque_constant.unwrap(), drive.resistance.unwrap());
    let mut duty = pardyn::drive::Duty::new(drive).unwrap();
    let amplitude = Vector6::new(300.0, -450.0, 600.0, 150.0, 900.0, -75.0);
    let (per_period, periods) = (100, 4);
    for k in 0..=per_period * periods {
        let t = k as f64 / per_period as f64;
        let tau = Vector6::from_fn(|i, _| amplitude[i] * (std::f64::consts::TAU * t + 0.7 * i as f64).sin());
        duty.add(t, k as u64 + 2, true, &tau, &Vector6::zeros());
    }
    let rms = duty.rms_current();
    let mut drawn = 0.0;
    for i in 0..6 {
        let peak_current = amplitude[i].abs() / (drive.ratio[i] * k_t[i]);
        let expected = peak_current / 2f64.sqrt();
        assert!(
            ((rms[i] - expected) / expected).abs() < WHOLE_PERIODS_RELATIVE,
            "actuator {}: RMS {} A, closed form {expected} A",
            i + 1,
            rms[i]
        );
        drawn += r[i] * expected * expected * periods as f64;
    }
    assert!(
        ((duty.drawn - drawn) / drawn).abs() < WHOLE_PERIODS_RELATIVE,
        "drawn {} J against {drawn} J",
        duty.drawn
    );
    assert_eq!(duty.regenerated, 0.0);
}

/// `capability` gives its worst-direction force from the peak current where the drive gives one
/// and no other rating does: the same as passing k_t I_peak r η.
#[test]
fn capability_takes_its_forces_from_the_peak_current() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let m = Model::preset("gough-stewart").unwrap();
    let x = m.home_pose() + Vector6::new(0.02, -0.01, 0.03, 0.02, 0.01, -0.03);
    let pose = format!(
        "x,y,z,psi,theta,phi\n{}\n",
        x.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(",")
    );
    std::fs::write(d.join("pose.csv"), pose).unwrap();
    let run = |args: &[&str]| -> String {
        let out = pardyn(d).args(["capability", "--input", "pose.csv"]).args(args).assert().success();
        String::from_utf8(out.get_output().stdout.clone()).unwrap()
    };
    std::fs::write(d.join("plain.toml"), with_drive("gough-stewart", "")).unwrap();
    let peak = 0.8 * 40.0 * 628.3185307179587 * 0.9;
    let by_drive = run(&["--model", "preset:gough-stewart"]);
    let given = run(&[
        "--model",
        "plain.toml",
        "--force-limit",
        &format!("{peak:?}"),
        "--speed-limit",
        &format!("{:?}", 471.24 / 628.3185307179587),
    ]);
    let field = |text: &str, name: &str| -> f64 {
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let c = header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("{name} in {header:?}"));
        lines.next().unwrap().split(',').nth(c).unwrap().parse().unwrap()
    };
    for name in ["force", "moment", "speed"] {
        let (a, b) = (field(&by_drive, name), field(&given, name));
        assert!((a - b).abs() <= 1e-12 * b.abs(), "{name}: {a} vs {b}");
    }
}

fn invalid(text: &str) -> (String, String) {
    match Model::from_toml(text) {
        Err(Error::InvalidModel { field, reason }) => (field, reason),
        Err(Error::ModelFile(m)) => ("file".into(), m),
        other => panic!("expected an invalid model, got {:?}", other.map(|_| ())),
    }
}

#[test]
fn bad_drive_values_name_the_key_and_the_actuator() {
    for (drive, key, says) in [
        ("ratio = [628.0, 628.0, -628.0, 628.0, 628.0, 628.0]", "drive.ratio", "actuator 3"),
        ("ratio = 0.0", "drive.ratio", "> 0"),
        ("efficiency = 0.5", "drive.ratio", "missing"),
        ("ratio = 10.0\nrotor_inertia = -1e-4", "drive.rotor_inertia", "actuator 1"),
        ("ratio = 10.0\nefficiency = 1.2", "drive.efficiency", "(0, 1]"),
        ("ratio = 10.0\nefficiency = 0.0", "drive.efficiency", "(0, 1]"),
        (
            "ratio = 10.0\nback_efficiency = [0.9, 0.9, 0.9, 0.9, 1.5, 0.9]",
            "drive.back_efficiency",
            "actuator 5",
        ),
        (
            "ratio = 10.0\ncurrent_peak = 10.0\ncurrent_continuous = [5.0, 5.0, 5.0, 5.0, 5.0, 12.0]",
            "drive.current_continuous",
            "actuator 6",
        ),
        ("ratio = 10.0\ntorque_constant = -0.1", "drive.torque_constant", "> 0"),
        ("ratio = 10.0\nspeed = nan", "drive.speed", "finite"),
    ] {
        let (field, reason) = invalid(&with_drive("gough-stewart", drive));
        assert_eq!(field, key, "{drive}: {reason}");
        assert!(reason.contains(says), "{drive}: {reason}");
    }
    // Three values where one or six are allowed: the parser's error, with the count and the line.
    let (field, reason) = invalid(&with_drive("gough-stewart", "ratio = [1.0, 2.0, 3.0]"));
    assert_eq!(field, "file");
    assert!(reason.contains("got 3") && reason.contains("line"), "{reason}");
    // An unknown key.
    let (_, reason) = invalid(&with_drive("gough-stewart", "ratio = 1.0\ngear = 3.0"));
    assert!(reason.contains("gear"), "{reason}");
}

#[test]
fn motor_without_the_keys_it_needs_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("m.toml"), with_drive("gough-stewart", "ratio = 628.0\nrotor_inertia = 6e-4"))
        .unwrap();
    pardyn(d)
        .args(["trajectory", "--builtin", "circle", "--model", "m.toml", "-o", "c.csv"])
        .assert()
        .success();
    // A drive without its motor constants, and a model without a drive.
    for (model, named) in [("m.toml", "drive.torque_constant"), ("preset:rcid", "[drive]")] {
        let out = pardyn(d)
            .args(["inverse-dynamics", "--motor", "--model", model, "--input", "c.csv", "-o", "out.csv"])
            .assert()
            .failure();
        let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
        assert!(err.contains(named), "{model}: {err}");
        assert!(!d.join("out.csv").exists(), "{model}: nothing written");
    }
}

/// The drives' rotors as identification parameters: a Gough–Stewart whose rotors are 30 %
/// heavier than the nominal's is recorded noise-free; the identified reflected inertias are the
/// true ones.
#[test]
fn identification_finds_the_rotors() {
    // Noise-free log: the estimates are limited by the filtered derivatives (as in
    // tests/cli_identify.rs, 0.5 %).
    const NOISE_FREE_RELATIVE: f64 = 5e-3;
    let nominal = Model::preset("gough-stewart").unwrap();
    let truth = model(&with_drive(
        "gough-stewart",
        "ratio = 628.3185307179587\nrotor_inertia = 7.8e-4\nefficiency = 0.9\ntorque_constant = 0.8\nresistance = 0.6",
    ));
    let settings = pardyn::identification::ExciteSettings {
        period: 6.0,
        candidates: 8,
        refinements: 0,
        ..Default::default()
    };
    let excitation = pardyn::identification::excite(&nominal, &settings).unwrap().trajectory;
    let run = computed_torque_run(&truth, &nominal, &excitation, 2.5e-4);
    let mut log = pardyn::identification::Log::default();
    for r in &run.records {
        log.t.push(r.t);
        log.q.push(r.l);
        log.tau.push(r.tau);
    }
    let samples = pardyn::identification::prepare(&nominal, &log, &Default::default()).unwrap();
    let id = pardyn::identification::identify(&nominal, samples).unwrap();
    let found = id.model.drive().expect("the identified model has its drive").reflected_inertias();
    let expected = truth.drive().unwrap().reflected_inertias();
    for i in 0..6 {
        assert!(
            (found[i] - expected[i]).abs() < NOISE_FREE_RELATIVE * expected[i],
            "actuator {}: J_r {} vs {}",
            i + 1,
            found[i],
            expected[i]
        );
    }
}

/// The drawn minus the regenerated energy against its closed form: the trapezoidal rule over
/// whole periods of a trigonometric polynomial is exact, so rounding of 400 sums.
const NET_ENERGY_RELATIVE: f64 = 1e-10;
/// The regenerated energy alone, ∫ max(−P, 0) dt, against Simpson's rule on a grid ten times
/// finer: the kinks where P changes sign leave the duty's trapezoid an error of order h² |P'|
/// per crossing; measured 2.0e-4 of the energy over four periods at 100 samples a period, and
/// 4.7e-8 over 3.6 periods at 1,000. (A rectangle rule instead, ∫ by the left ends, differs by
/// h/2 (f(0) − f(T)): nothing over whole periods, 2.9e-5 of the energy over the 3.6.)
const REGENERATED_RELATIVE: f64 = 1e-3;
const REGENERATED_FINE_RELATIVE: f64 = 1e-6;

/// The peaks' values: the library forms T = τ f / r, then I = T/k_t, the test τ/(r k_t).
const PEAK_ROUNDING: f64 = 1e-14;

/// A moving drive (lossless transmission, so that T = τ/r exactly): τ_i = A_i (sin θ_i − c) and
/// q̇_i = V_i sin(θ_i + β_i) over four periods. The RMS current, A/(r k_t) √(½ + c²); the net
/// electrical energy ∫ (R I² + τ q̇) dt = 4 [R A²(½ + c²)/(r k_t)² + A V cos β / 2] over unit
/// periods; the regenerated energy ∫ max(−U I, 0) dt by Simpson's rule on a finer grid; and each
/// motor's peak current, voltage and speed with its line, from the closed forms at the samples
/// (the offset c makes the negative swing the larger one).
#[test]
fn the_duty_of_a_moving_drive_follows_its_closed_forms() {
    let k_t = [0.8, 0.6, 1.2, 0.9, 0.7, 1.0];
    let resistance = [0.5, 0.8, 0.3, 1.1, 0.6, 0.4];
    let ratio = [600.0, 800.0, 500.0, 700.0, 650.0, 900.0];
    let drive = pardyn::drive::Drive::new(
        ratio,
        [0.0; 6],
        [1.0; 6],
        [1.0; 6],
        [Some(k_t), Some(resistance), None, None, None, None],
        0.01,
    );
    let mut duty = pardyn::drive::Duty::new(&drive).unwrap();
    let amplitude = [300.0, -450.0, 600.0, 150.0, 900.0, -75.0];
    let speed = [0.2, 0.35, -0.1, 0.5, 0.25, 0.4];
    let lag = [0.3, 2.0, 1.0, 2.8, 0.1, 1.7];
    let c = 0.5;
    let at = |t: f64, i: usize| {
        let theta = std::f64::consts::TAU * t + 0.7 * i as f64;
        let (tau, q_dot) = (amplitude[i] * (theta.sin() - c), speed[i] * (theta + lag[i]).sin());
        let current = tau / (ratio[i] * k_t[i]);
        let voltage = resistance[i] * current + k_t[i] * ratio[i] * q_dot;
        (tau, q_dot, current, voltage)
    };
    let (per_period, periods) = (100, 4);
    let mut peaks = [[(0.0, 0u64); 3]; 6];
    for k in 0..=per_period * periods {
        let (t, line) = (k as f64 / per_period as f64, k as u64 + 2);
        let tau = Vector6::from_fn(|i, _| at(t, i).0);
        let q_dot = Vector6::from_fn(|i, _| at(t, i).1);
        duty.add(t, line, true, &tau, &q_dot);
        for (i, p) in peaks.iter_mut().enumerate() {
            let (_, q_dot, current, voltage) = at(t, i);
            for (slot, v) in p.iter_mut().zip([current, voltage, ratio[i] * q_dot]) {
                if v.abs() > slot.0 {
                    *slot = (v.abs(), line);
                }
            }
        }
    }
    let rms = duty.rms_current();
    let mut net = 0.0;
    for i in 0..6 {
        let scale = amplitude[i].abs() / (ratio[i] * k_t[i]);
        let expected = scale * (0.5 + c * c).sqrt();
        assert!(
            ((rms[i] - expected) / expected).abs() < WHOLE_PERIODS_RELATIVE,
            "actuator {}: RMS {}",
            i + 1,
            rms[i]
        );
        net += periods as f64
            * (resistance[i] * scale * scale * (0.5 + c * c) + amplitude[i] * speed[i] * lag[i].cos() / 2.0);
        for (what, got, want) in [
            ("current", duty.current[i], peaks[i][0]),
            ("voltage", duty.voltage[i], peaks[i][1]),
            ("speed", duty.speed[i], peaks[i][2]),
        ] {
            assert!(
                (got.value - want.0).abs() <= PEAK_ROUNDING * want.0,
                "actuator {}: peak {what} {got:?} against {want:?}",
                i + 1
            );
            assert_eq!(got.line, want.1, "actuator {}: the peak {what}'s line", i + 1);
        }
        // The offset makes the negative swing the peak: |A|(1 + c), not |A|(1 − c).
        assert!(duty.current[i].value > scale * (1.0 + c) * 0.99, "actuator {}: the negative swing", i + 1);
    }
    assert!(
        ((duty.drawn - duty.regenerated - net) / net).abs() < NET_ENERGY_RELATIVE,
        "drawn {} J − regenerated {} J against {net} J",
        duty.drawn,
        duty.regenerated
    );
    // The regenerated energy ∫ max(−U I, 0) dt by Simpson's rule on a grid ten times finer, over
    // the four periods and over 3.6 periods at 1,000 samples a period (a span that ends where
    // the drives regenerate, so that a rule other than the trapezoid's shows).
    let regenerated_over = |span: f64, intervals: usize| {
        let h = span / intervals as f64;
        (0..=intervals)
            .map(|k| {
                let t = k as f64 * h;
                let back: f64 = (0..6)
                    .map(|i| {
                        let (_, _, current, voltage) = at(t, i);
                        (-voltage * current).max(0.0)
                    })
                    .sum();
                let w = if k == 0 || k == intervals {
                    1.0
                } else if k % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * back
            })
            .sum::<f64>()
            * h
            / 3.0
    };
    let regenerated = regenerated_over(periods as f64, 1000 * periods);
    assert!(regenerated > 0.05 * duty.drawn, "the drives regenerate: {regenerated} J of {} J", duty.drawn);
    assert!(
        ((duty.regenerated - regenerated) / regenerated).abs() < REGENERATED_RELATIVE,
        "regenerated {} J against {regenerated} J",
        duty.regenerated
    );
    let (span, samples) = (3.6, 3600);
    let mut partial = pardyn::drive::Duty::new(&drive).unwrap();
    for k in 0..=samples {
        let t = span * k as f64 / samples as f64;
        let tau = Vector6::from_fn(|i, _| at(t, i).0);
        let q_dot = Vector6::from_fn(|i, _| at(t, i).1);
        partial.add(t, k as u64 + 2, true, &tau, &q_dot);
    }
    let regenerated = regenerated_over(span, 10 * samples);
    assert!(
        ((partial.regenerated - regenerated) / regenerated).abs() < REGENERATED_FINE_RELATIVE,
        "over {span} periods: regenerated {} J against {regenerated} J",
        partial.regenerated
    );
}

/// Without `back_efficiency` the transmission loses as much back-driven as driving: η_b = η, so
/// that well past the smoothing's speed scale a back-driven actuator's motor torque is
/// T = τ η / r and a driving one's T = τ / (r η) (the module's f at s = ±1).
#[test]
fn back_efficiency_defaults_to_the_efficiency() {
    // s = tanh(q̇ / v_s) at 1 m/s over v_s = 1 mm/s is 1 to 1e-868, and s tanh(s/δ) is |s| to
    // 1e-17: the two ends of f are reached to rounding.
    const ENDS: f64 = 1e-14;
    let (ratio, eta) = (628.3185307179587, 0.8);
    let m = model(&with_drive("gough-stewart", &format!("ratio = {ratio}\nefficiency = {eta}")));
    let drive = m.drive().unwrap();
    let tau = 100.0;
    let driven = drive.motor_torque(0, tau, -1.0);
    let driving = drive.motor_torque(0, tau, 1.0);
    assert!((driven - tau * eta / ratio).abs() <= ENDS * driven.abs(), "back-driven {driven} N·m");
    assert!((driving - tau / (ratio * eta)).abs() <= ENDS * driving.abs(), "driving {driving} N·m");
}

/// The transmission's switch between driving and back-driven is smoothed on the friction's
/// velocity scale (`[friction] velocity_scale`), as the Coulomb term is: at q̇ = v_s, s = tanh 1,
/// f = 1 + c̄ s + ĉ s tanh(s/δ) (the module's formula, δ = 0.05), not its end value 1/η.
#[test]
fn the_transmission_is_smoothed_on_the_frictions_velocity_scale() {
    // Evaluated from the same formula: rounding alone.
    const FORMULA: f64 = 1e-14;
    let (ratio, eta, eta_b, v_s) = (628.3185307179587, 0.8, 0.7, 0.1);
    let text = with_drive(
        "gough-stewart",
        &format!(
            "ratio = {ratio}\nefficiency = {eta}\nback_efficiency = {eta_b}\n\n[friction]\nvelocity_scale = {v_s}"
        ),
    );
    let m = model(&text);
    let (c_plus, c_minus) = (1.0 / eta - 1.0, 1.0 - eta_b);
    let (mean, half) = (0.5 * (c_plus + c_minus), 0.5 * (c_plus - c_minus));
    let s = 1.0_f64.tanh();
    let f = 1.0 + mean * s + half * s * (s / 0.05).tanh();
    let tau = 100.0;
    let got = m.drive().unwrap().motor_torque(2, tau, v_s);
    assert!((got - tau * f / ratio).abs() <= FORMULA * got.abs(), "{got} N·m against {}", tau * f / ratio);
}

/// The RMS current's integral over a record: the trapezoidal rule on the 1 kHz samples, as
/// the summary's; what is left between the two is the summary's six digits.
const SUMMARY_DIGITS: f64 = 1e-5;

/// `simulate`'s summary of the drives: each motor's peak and RMS current from the record it
/// writes, through a lossless drive (efficiencies 1, so that the current is τ_i / (r_i k_t,i)
/// whichever way the power flows, and the transmission's smoothing does not enter), every
/// constant different on each actuator.
#[test]
fn the_simulate_summary_gives_each_motors_peak_and_rms_current() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let r = RATIOS;
    let k_t = TORQUE_CONSTANTS;
    let drive = format!(
        "ratio = {}\nefficiency = 1.0\nback_efficiency = 1.0\ntorque_constant = {}\nresistance = 0.6",
        toml_list(r),
        toml_list(k_t)
    );
    std::fs::write(d.join("m.toml"), with_drive("gough-stewart", &drive)).unwrap();
    let out = pardyn(d)
        .args(["simulate", "--quiet", "--builtin", "circle", "--duration", "2", "--model", "m.toml"])
        .args(["--output-dir", "sim"])
        .assert()
        .success();
    let summary = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let text = std::fs::read_to_string(d.join("sim/simulation.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let current = |row: &[f64], i: usize| row[col(&format!("tau{}", i + 1))] / (r[i] * k_t[i]);
    let printed = |key: &str| -> Vec<f64> {
        let line = summary.lines().find(|l| l.contains(key)).unwrap_or_else(|| panic!("{key}: {summary}"));
        line.rsplit(": ").next().unwrap().split(", ").map(|v| v.parse().unwrap()).collect()
    };
    let (peak, rms) = (printed("peak current per actuator (A)"), printed("RMS current per actuator (A)"));
    for i in 0..6 {
        let (mut integral, mut highest) = (0.0, 0.0_f64);
        for w in rows.windows(2) {
            let (a, b) = (current(&w[0], i), current(&w[1], i));
            integral += 0.5 * (a * a + b * b) * (w[1][0] - w[0][0]);
            highest = highest.max(a.abs()).max(b.abs());
        }
        let expected = (integral / (rows.last().unwrap()[0] - rows[0][0])).sqrt();
        assert!(
            (rms[i] - expected).abs() <= SUMMARY_DIGITS * expected,
            "RMS {i}: {} against {expected}",
            rms[i]
        );
        assert!(
            (peak[i] - highest).abs() <= SUMMARY_DIGITS * highest,
            "peak {i}: {} against {highest}",
            peak[i]
        );
        assert!(peak[i] > 1.2 * rms[i], "the circle's current varies: {} and {}", peak[i], rms[i]);
    }
}

/// The joint force from a motor torque inverts the motor torque from a joint force: on the
/// Gough–Stewart's drives (efficiencies 0.90 driving, 0.85 back-driven, so that the two branches
/// of the transmission differ), for forces of both signs at rates of both signs and through the
/// smoothed switch near rest.
#[test]
fn the_joint_force_inverts_the_motor_torque() {
    /// The two maps are exact inverses in closed form: rounding only.
    const INVERSE_RELATIVE: f64 = 1e-14;
    let model = Model::preset("gough-stewart").unwrap();
    let drive = model.drive().expect("the preset's drives");
    for tau in [-2500.0, -3.0, 4.0, 1800.0] {
        for q_dot in [-0.4, -1e-4, 0.0, 2e-5, 0.3] {
            for i in [0, 3] {
                let torque = drive.motor_torque(i, tau, q_dot);
                let back = drive.joint_force(i, torque, q_dot);
                assert!((back - tau).abs() <= INVERSE_RELATIVE * tau.abs(), "τ {tau} at {q_dot}: {back}");
            }
        }
    }
}
