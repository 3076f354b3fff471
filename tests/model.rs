//! The model file and its validation: every rejection names the key.

mod common;

use common::*;
use pardyn::{Error, Model, ModelSpec};

fn field_of(result: Result<Model, Error>) -> &'static str {
    match result {
        Err(Error::InvalidModel { field, .. }) => field,
        other => panic!("expected an invalid-model error, got {other:?}"),
    }
}

fn with(edit: impl FnOnce(&mut ModelSpec)) -> Result<Model, Error> {
    let mut spec = ModelSpec::default();
    edit(&mut spec);
    Model::from_spec(&spec)
}

#[test]
fn the_printed_model_file_reads_back_to_the_same_model() {
    for (name, model) in models() {
        let text = model.spec().to_toml();
        let back = Model::from_toml(&text).unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        assert_eq!(back, model, "{name}");
    }
}

#[test]
fn the_default_file_matches_rcid_model_md() {
    // Values of rcid-model.md (Table 1 and the inertial table), typed here independently.
    let s = Model::rcid().spec().clone();
    assert_eq!(s.geometry.base_radius, 0.080);
    assert_eq!(s.geometry.platform_radius, 0.040);
    assert!((s.geometry.base_half_angle - 15f64.to_radians()).abs() < 1e-16);
    assert_eq!(s.geometry.platform_half_angle, 0.0);
    assert_eq!(s.geometry.link_length, 0.09798);
    assert_eq!(s.geometry.stroke, [0.0, 0.070]);
    assert!((s.geometry.home_height.unwrap() - 0.11326598).abs() < 5e-9);
    assert_eq!((s.platform.mass, s.platform.inertia), (0.60, [4.0e-4, 4.0e-4, 7.5e-4]));
    assert_eq!(s.actuator.mass, 0.15);
    assert_eq!((s.link.mass, s.link.com_offset, s.link.inertia), (0.05, 0.04899, [1.0e-6, 4.0e-5, 4.0e-5]));
    assert_eq!(s.environment.gravity, [0.0, 0.0, -9.81]);
    // Joint points (rcid-model.md): B1 at φ_B, P1 at 60° − φ_P, and the 120° pattern.
    let model = Model::rcid();
    let b1 = model.base_point(0);
    assert!((b1.y.atan2(b1.x) - 15f64.to_radians()).abs() < 1e-15);
    let p3 = model.platform_point(2);
    assert!((p3.y.atan2(p3.x) - 180f64.to_radians()).abs() < 1e-15);
}

#[test]
fn a_partial_file_keeps_the_other_defaults() {
    let m = Model::from_toml("[platform]\nmass = 1.5\n").unwrap();
    assert_eq!(m.spec().platform.mass, 1.5);
    assert_eq!(m.spec().geometry, Model::rcid().spec().geometry);
    assert!((m.moving_mass() - (1.5 + 0.9 + 0.3)).abs() < 1e-15);
}

#[test]
fn unknown_keys_and_wrong_types_are_errors_that_name_the_key() {
    for (text, key) in [
        ("[geometry]\nlink_lenght = 0.1\n", "link_lenght"),
        ("[platfrom]\nmass = 1.0\n", "platfrom"),
        ("[platform]\nmass = \"heavy\"\n", "mass"),
        ("[link]\ninertia = [1e-6, 4e-5]\n", "inertia"),
    ] {
        match Model::from_toml(text) {
            Err(Error::ModelFile(msg)) => assert!(msg.contains(key), "{msg}"),
            other => panic!("{text}: expected a model-file error, got {other:?}"),
        }
    }
}

#[test]
fn physically_impossible_parameters_are_rejected_with_their_key() {
    assert_eq!(field_of(with(|s| s.geometry.link_length = -0.1)), "geometry.link_length");
    assert_eq!(field_of(with(|s| s.geometry.base_radius = 0.0)), "geometry.base_radius");
    assert_eq!(field_of(with(|s| s.geometry.stroke = [0.07, 0.0])), "geometry.stroke");
    assert_eq!(field_of(with(|s| s.geometry.base_half_angle = 1.2)), "geometry.base_half_angle");
    assert_eq!(field_of(with(|s| s.platform.mass = 0.0)), "platform.mass");
    assert_eq!(field_of(with(|s| s.actuator.mass = -1.0)), "actuator.mass");
    assert_eq!(field_of(with(|s| s.link.mass = 0.0)), "link.mass");
    assert_eq!(field_of(with(|s| s.platform.inertia = [1e-4, 1e-4, 3e-4])), "platform.inertia");
    assert_eq!(field_of(with(|s| s.platform.inertia = [-1e-4, 4e-4, 4e-4])), "platform.inertia");
    assert_eq!(field_of(with(|s| s.link.inertia = [1e-6, 4e-5, 5e-5])), "link.inertia");
    assert_eq!(field_of(with(|s| s.link.inertia = [1e-3, 4e-5, 4e-5])), "link.inertia");
    assert_eq!(field_of(with(|s| s.link.com_offset = 0.2)), "link.com_offset");
    assert_eq!(field_of(with(|s| s.environment.gravity = [0.0, f64::NAN, -9.81])), "environment.gravity");
    // NaN and infinity are legal TOML floats: they must be caught as invalid values.
    match Model::from_toml("[geometry]\nplatform_radius = nan\n") {
        Err(Error::InvalidModel { field: "geometry.platform_radius", .. }) => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_home_pose_that_cannot_be_reached_is_rejected() {
    // Links shorter than the horizontal span of the legs at home.
    assert_eq!(field_of(with(|s| s.geometry.link_length = 0.05)), "geometry.link_length");
    // A platform so large that the legs cannot reach it.
    assert_eq!(field_of(with(|s| s.geometry.platform_radius = 0.25)), "geometry.link_length");
    // An explicit home height above what the stroke allows.
    let e = with(|s| s.geometry.home_height = Some(0.2));
    match e {
        Err(Error::InvalidModel { field: "geometry.home_height", reason }) => {
            assert!(reason.contains("stroke"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_axisymmetry_requirement_says_why() {
    match with(|s| s.link.inertia = [1e-5, 4e-5, 4.4e-5]) {
        Err(Error::InvalidModel { reason, .. }) => {
            assert!(reason.contains("axisymmetric"), "{reason}")
        }
        other => panic!("{other:?}"),
    }
}
