//! Input that cannot break it: arbitrary bytes and arbitrary values through the model loader,
//! random valid models through the kinematics and dynamics identities, and no NaN out of finite
//! input. Every case ends in a value or a typed error, never a panic.

use super::common;

use common::*;
use nalgebra::Vector6;
use pardyn::{
    Model, Workspace, forward_dynamics_fast, forward_kinematics, inverse_dynamics, inverse_kinematics,
};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng, rngs::StdRng};

/// FK∘IK on random valid models: as in tests/kinematics.rs (1e-12 m in l, well-conditioned J_E).
const FK_POSE_TOLERANCE: f64 = 1e-9;
/// Forward∘inverse dynamics on random valid models: two 6×6 solves (see tests/dynamics.rs).
const ROUND_TRIP_RELATIVE: f64 = 1e-9;

/// Cases of the loader tests below.
const LOADER_CASES: usize = 512;

proptest! {
    #![proptest_config(seeded(512))]

    #[test]
    fn arbitrary_bytes_never_panic_the_model_loader(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        // Bytes that happen to be a valid model file would have to be usable; the rest must be
        // a named error.
        match Model::from_toml(&text) {
            Ok(model) => prop_assert!(inverse_kinematics(&model, &model.home_pose()).is_ok()),
            Err(pardyn::Error::ModelFile(msg)) => prop_assert!(!msg.is_empty()),
            Err(pardyn::Error::InvalidModel { field, reason }) => prop_assert!(!field.is_empty() && !reason.is_empty()),
            Err(other) => prop_assert!(false, "unexpected error {other:?}"),
        }
    }
}

/// One RCID-style value: mostly within ±10 % of the RCID's own (so that most files are models),
/// else a hostile one (NaN, ∞, negative, zero, huge, tiny).
fn plausible_or_hostile(rng: &mut StdRng, typical: f64) -> f64 {
    const HOSTILE: [f64; 6] = [f64::NAN, f64::INFINITY, -1.0, 0.0, 1e300, -1e-300];
    if rng.random_range(0.0..1.0) < 0.98 {
        typical * rng.random_range(0.9..1.1)
    } else {
        HOSTILE[rng.random_range(0..HOSTILE.len())]
    }
}

#[test]
fn arbitrary_values_in_a_well_formed_file_are_a_model_or_a_named_error() {
    // The RCID's values, in the order of the file below.
    const TYPICAL: [f64; 17] = [
        0.08, 0.04, 0.2618, 0.0, 0.098, 0.0, 0.07, 0.113, 0.6, 4e-4, 4e-4, 7.5e-4, 0.15, 0.05, 0.049, 1e-6,
        4e-5,
    ];
    let mut rng = StdRng::seed_from_u64(10);
    let (mut valid, mut invalid) = (0, 0);
    let f = |v: f64| {
        if v.is_nan() {
            "nan".to_string()
        } else if v.is_infinite() {
            "inf".to_string()
        } else {
            format!("{v:e}")
        }
    };
    for _ in 0..LOADER_CASES {
        let v: Vec<f64> = TYPICAL.iter().map(|&t| plausible_or_hostile(&mut rng, t)).collect();
        let text = format!(
            "[geometry]\nbase_radius = {}\nplatform_radius = {}\nbase_half_angle = {}\nplatform_half_angle = {}\n\
             link_length = {}\nstroke = [{}, {}]\nhome_height = {}\n[platform]\nmass = {}\ninertia = [{}, {}, {}]\n\
             [actuator]\nmass = {}\n[link]\nmass = {}\ncom_offset = {}\ninertia = [{}, {}, {}]\n",
            f(v[0]),
            f(v[1]),
            f(v[2]),
            f(v[3]),
            f(v[4]),
            f(v[5]),
            f(v[6]),
            f(v[7]),
            f(v[8]),
            f(v[9]),
            f(v[10]),
            f(v[11]),
            f(v[12]),
            f(v[13]),
            f(v[14]),
            f(v[15]),
            f(v[16]),
            f(v[16]),
        );
        match Model::from_toml(&text) {
            Ok(model) => {
                // A model that validates is usable: at rest at home its actuators carry the moving
                // weight (Σ τ_i = m g for vertical rails), finite.
                let zero = Vector6::zeros();
                let tau =
                    pardyn::inverse_dynamics_fast(&model, &model.home_pose(), &zero, &zero, None).unwrap();
                let weight = model.moving_mass() * 9.81;
                assert!(
                    (tau.sum() - weight).abs() <= 1e-9 * weight,
                    "Σ τ = {} for m g = {weight}\n{text}",
                    tau.sum()
                );
                valid += 1;
            }
            Err(pardyn::Error::InvalidModel { field, reason }) => {
                assert!(!field.is_empty() && !reason.is_empty(), "an invalid model must name its field");
                invalid += 1;
            }
            Err(pardyn::Error::ModelFile(msg)) => {
                assert!(!msg.is_empty());
                invalid += 1;
            }
            Err(other) => panic!("unexpected error {other:?}"),
        }
    }
    // Both branches are exercised, the physics check on most cases (seed 10: 299 of 512 valid).
    assert!(valid >= LOADER_CASES / 2 && invalid >= LOADER_CASES / 8, "{valid} valid, {invalid} invalid");
}

/// A random valid model of the family: geometry, masses, inertias and gravity drawn from
/// plausible ranges, kept only when it validates.
fn random_model() -> impl Strategy<Value = Model> {
    (
        (0.06f64..0.12, 0.03f64..0.06, 0.0f64..0.5, 0.0f64..0.4, 0.09f64..0.14),
        (0.2f64..2.0, 1e-4f64..2e-3, 0.05f64..0.4, 0.01f64..0.1, 0.1f64..0.9, 1e-6f64..1e-4),
        (prop::array::uniform3(-3.0f64..3.0), -12.0f64..-6.0),
    )
        .prop_map(|((rb, rp, pb, pp, l), (mp, ip, ma, ml, cm, il), (gxy, gz))| {
            let text = format!(
                "[geometry]\nbase_radius = {rb:e}\nplatform_radius = {rp:e}\nbase_half_angle = {pb:e}\n\
                 platform_half_angle = {pp:e}\nlink_length = {l:e}\nstroke = [0.0, 0.08]\n\
                 [platform]\nmass = {mp:e}\ninertia = [{ip:e}, {:e}, {:e}]\n[actuator]\nmass = {ma:e}\n\
                 [link]\nmass = {ml:e}\ncom_offset = {:e}\ninertia = [{:e}, {il:e}, {il:e}]\n\
                 [environment]\ngravity = [{:e}, {:e}, {gz:e}]\n",
                ip * 1.1,
                ip * 1.7,
                cm * l,
                il * 0.05,
                gxy[0],
                gxy[1]
            );
            Model::from_toml(&text)
        })
        .prop_filter_map("the drawn model must validate", Result::ok)
}

proptest! {
    #![proptest_config(seeded(96))]

    #[test]
    fn identities_hold_on_random_valid_models(
        model in random_model(),
        dx in prop::array::uniform3(-0.004f64..0.004),
        de in prop::array::uniform3(-0.1f64..0.1),
        xd in velocity(),
        xdd in acceleration(),
    ) {
        let x = model.home_pose() + Vector6::new(dx[0], dx[1], dx[2], de[0], de[1], de[2]);
        // Poses near home of a random model may still be out of reach: then a typed error.
        let Ok(l) = inverse_kinematics(&model, &x) else { return Ok(()) };
        prop_assert!(l.iter().all(|v| v.is_finite()));
        if let Ok(found) = forward_kinematics(&model, &l) {
            prop_assert!((found - x).amax() < FK_POSE_TOLERANCE, "{found} vs {x}");
        }
        let mut ws = Workspace::new(&model);
        match inverse_dynamics(&model, &mut ws, &x, &xd, &xdd, None) {
            Ok(f) => {
                let tau = f.tau;
                prop_assert!(tau.iter().all(|t| t.is_finite()));
                let back = forward_dynamics_fast(&model, &x, &xd, &tau, None).unwrap();
                prop_assert!(rel_diff(back.as_slice(), xdd.as_slice(), 1.0) < ROUND_TRIP_RELATIVE);
            }
            Err(e) => {
                let singular = matches!(e, pardyn::Error::PlatformSingular { .. } | pardyn::Error::LegSingular { .. });
                prop_assert!(singular, "unexpected error {}", e);
            }
        }
    }

    #[test]
    fn finite_input_in_the_reachable_set_gives_finite_output((x, xd, xdd) in state(rcid().home_pose())) {
        let model = rcid();
        let tau = pardyn::inverse_dynamics_fast(&model, &x, &xd, &xdd, None).unwrap();
        let acc = forward_dynamics_fast(&model, &x, &xd, &tau, None).unwrap();
        prop_assert!(tau.iter().chain(acc.iter()).all(|v| v.is_finite()));
    }
}

#[test]
fn poses_at_the_edges_get_clear_errors() {
    let model = rcid();
    let zero = Vector6::zeros();
    let mut x = model.home_pose();
    // θ → 90°: the Euler singularity, with the angle reported.
    x[4] = std::f64::consts::FRAC_PI_2 - 1e-6;
    let e = pardyn::inverse_dynamics_fast(&model, &x, &zero, &zero, None).unwrap_err();
    assert!(matches!(e, pardyn::Error::EulerSingular { .. }), "{e}");
    // Exactly at the stroke ends: accepted; a hair beyond: refused with the leg.
    let [lmin, lmax] = model.stroke(0);
    for (l_target, ok) in
        [(lmax - 1e-12, true), (lmax + 1e-9, false), (lmin + 1e-12, true), (lmin - 1e-9, false)]
    {
        let mut x = model.home_pose();
        x[2] += l_target - 0.035;
        let r = inverse_kinematics(&model, &x);
        if ok {
            let l = r.unwrap_or_else(|e| panic!("l = {l_target}: {e}"));
            assert!((l[0] - l_target).abs() < 1e-12);
        } else {
            assert!(matches!(r, Err(pardyn::Error::OutsideStroke { leg: 1, .. })), "l = {l_target}: {r:?}");
        }
    }
}

/// Cases of the fuzzed-CSV test.
const CSV_CASES: usize = 48;

/// A fuzzed table for a CSV command: its header and rows that are each, at random, a row the
/// RCID can compute, or hostile cells (NaN, overflow, empty, quoted text, stray commas, a
/// pose out of reach). Returns the text and whether every row is a good one.
fn fuzzed_table(rng: &mut StdRng, sub: &str) -> (String, bool) {
    const HOSTILE: [&str; 7] = ["nan", "1e309", "", "\"x\"", ",", "-0.2", "5"];
    let (header, good): (&str, &str) = match sub {
        "inverse-kinematics" => ("x,y,z,psi,theta,phi", "0.001,0.002,0.1132,0.01,0,0"),
        "forward-kinematics" => ("l1,l2,l3,l4,l5,l6", "0.035,0.036,0.035,0.034,0.035,0.035"),
        "inverse-dynamics" => (
            "x,y,z,psi,theta,phi,dx,dy,dz,dpsi,dtheta,dphi,ddx,ddy,ddz,ddpsi,ddtheta,ddphi",
            "0.001,0.002,0.1132,0.01,0,0,0.01,0,0,0.1,0,0,0.5,0,0,1,0,0",
        ),
        _ => (
            "x,y,z,psi,theta,phi,dx,dy,dz,dpsi,dtheta,dphi,tau1,tau2,tau3,tau4,tau5,tau6",
            "0.001,0.002,0.1132,0.01,0,0,0.01,0,0,0.1,0,0,2.9,3,2.95,2.9,3,2.9",
        ),
    };
    let columns = header.split(',').count();
    let mut text = format!("{header}\n");
    let mut all_good = true;
    for _ in 0..rng.random_range(1..6) {
        if rng.random_range(0.0..1.0) < 0.8 {
            text += good;
        } else {
            all_good = false;
            let cells: Vec<&str> =
                (0..columns).map(|_| HOSTILE[rng.random_range(0..HOSTILE.len())]).collect();
            text += &cells.join(",");
        }
        text += "\n";
    }
    (text, all_good)
}

/// Arbitrary bytes and fuzzed tables on the standard input of the CSV commands: the binary ends
/// with a table (exit 0) or a message (exit 1), never a panic (101), never a NaN in its output;
/// a table of good rows is computed whole.
#[test]
fn arbitrary_csv_input_never_panics_the_binary() {
    let mut rng = StdRng::seed_from_u64(48);
    let subs = ["inverse-kinematics", "forward-kinematics", "inverse-dynamics", "forward-dynamics"];
    let mut computed = 0;
    for case in 0..CSV_CASES {
        let sub = subs[case % subs.len()];
        let (bytes, all_good) = if case % 4 == 3 {
            ((0..rng.random_range(0..300)).map(|_| rng.random_range(0..=255u8)).collect::<Vec<u8>>(), false)
        } else {
            let (text, good) = fuzzed_table(&mut rng, sub);
            (text.into_bytes(), good)
        };
        let out = assert_cmd::Command::cargo_bin("pardyn")
            .unwrap()
            .arg(sub)
            .write_stdin(bytes.clone())
            .output()
            .unwrap();
        let code = out.status.code();
        let input = String::from_utf8_lossy(&bytes);
        assert!(
            code == Some(0) || code == Some(1),
            "exit {code:?}: {}\n{input}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(!stdout.contains("NaN") && !stdout.contains("inf"), "{stdout}");
        if all_good {
            assert_eq!(
                code,
                Some(0),
                "{sub} refused good rows: {}\n{input}",
                String::from_utf8_lossy(&out.stderr)
            );
            assert_eq!(stdout.lines().count(), input.lines().count(), "a row per row\n{stdout}");
            computed += 1;
        }
    }
    // The output check sees tables, not only messages (seed 48: 17 of 48).
    assert!(computed >= CSV_CASES / 4, "{computed} tables computed");
}
