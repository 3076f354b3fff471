//! Input that cannot break it: arbitrary bytes and arbitrary values through the model loader,
//! random valid models through the kinematics and dynamics identities, and no NaN out of finite
//! input. Every case ends in a value or a typed error, never a panic.

mod common;

use common::*;
use nalgebra::Vector6;
use pardyn::{
    Model, Workspace, forward_dynamics_fast, forward_kinematics, inverse_dynamics, inverse_kinematics,
};
use proptest::prelude::*;

/// FK∘IK on random valid models: as in tests/kinematics.rs (1e-12 m in l, well-conditioned J_E).
const FK_POSE_TOLERANCE: f64 = 1e-9;
/// Forward∘inverse dynamics on random valid models: two 6×6 solves (see tests/dynamics.rs).
const ROUND_TRIP_RELATIVE: f64 = 1e-9;

proptest! {
    #![proptest_config(seeded(512))]

    #[test]
    fn arbitrary_bytes_never_panic_the_model_loader(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = Model::from_toml(&text);
    }

    #[test]
    fn arbitrary_values_in_a_well_formed_file_are_a_model_or_a_named_error(
        values in prop::collection::vec(
            prop_oneof![
                Just(f64::NAN), Just(f64::INFINITY), Just(-1.0), Just(0.0), Just(1e300), Just(-1e-300),
                -1.0f64..1.0, 0.0f64..0.2,
            ],
            17,
        ),
    ) {
        let f = |v: f64| if v.is_nan() { "nan".to_string() } else if v.is_infinite() { "inf".to_string() } else { format!("{v:e}") };
        let text = format!(
            "[geometry]\nbase_radius = {}\nplatform_radius = {}\nbase_half_angle = {}\nplatform_half_angle = {}\n\
             link_length = {}\nstroke = [{}, {}]\nhome_height = {}\n[platform]\nmass = {}\ninertia = [{}, {}, {}]\n\
             [actuator]\nmass = {}\n[link]\nmass = {}\ncom_offset = {}\ninertia = [{}, {}, {}]\n",
            f(values[0]), f(values[1]), f(values[2]), f(values[3]), f(values[4]), f(values[5]), f(values[6]),
            f(values[7]), f(values[8]), f(values[9]), f(values[10]), f(values[11]), f(values[12]), f(values[13]),
            f(values[14]), f(values[15]), f(values[16]), f(values[16]),
        );
        match Model::from_toml(&text) {
            Ok(model) => {
                // A model that validates is usable: its home pose has finite forces.
                let zero = Vector6::zeros();
                let tau = pardyn::inverse_dynamics_fast(&model, &model.home_pose(), &zero, &zero, None).unwrap();
                prop_assert!(tau.iter().all(|t| t.is_finite()));
            }
            Err(pardyn::Error::InvalidModel { field, reason }) => {
                let named = !field.is_empty() && !reason.is_empty();
                prop_assert!(named, "an invalid model must name its field");
            }
            Err(pardyn::Error::ModelFile(msg)) => prop_assert!(!msg.is_empty()),
            Err(other) => prop_assert!(false, "unexpected error {other:?}"),
        }
    }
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

proptest! {
    #![proptest_config(seeded(48))]

    /// Arbitrary bytes on the standard input of the CSV commands: the binary ends with a table or
    /// a message and exit code 1, never a panic (101) and never a NaN in its output.
    #[test]
    fn arbitrary_csv_input_never_panics_the_binary(
        bytes in prop_oneof![
            prop::collection::vec(any::<u8>(), 0..300),
            // Mostly well-formed tables with hostile cells.
            prop::collection::vec(
                prop_oneof![Just("0".to_string()), Just("nan".to_string()), Just("1e309".to_string()),
                            Just("".to_string()), Just("0.1132".to_string()), Just("-0.2".to_string()),
                            Just("\"x\"".to_string()), Just(",".to_string())],
                0..40,
            ).prop_map(|cells| {
                let mut s = String::from("x,y,z,psi,theta,phi\n");
                for (k, c) in cells.iter().enumerate() {
                    s += c;
                    s += if k % 6 == 5 { "\n" } else { "," };
                }
                s.into_bytes()
            }),
        ],
        sub in prop_oneof![Just("inverse-kinematics"), Just("forward-kinematics"), Just("inverse-dynamics"), Just("forward-dynamics")],
    ) {
        let out = assert_cmd::Command::cargo_bin("pardyn").unwrap().arg(sub).write_stdin(bytes).output().unwrap();
        let code = out.status.code();
        prop_assert!(code == Some(0) || code == Some(1), "exit {code:?}: {}", String::from_utf8_lossy(&out.stderr));
        let stdout = String::from_utf8_lossy(&out.stdout);
        prop_assert!(!stdout.contains("NaN") && !stdout.contains("inf"), "{stdout}");
    }
}
