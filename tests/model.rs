//! The model file and its validation: every rejection names the key.

use super::common;

use common::*;
use pardyn::{Error, LegKind, Model};

fn field_of(result: Result<Model, Error>) -> String {
    match result {
        Err(Error::InvalidModel { field, .. }) => field,
        other => panic!("expected an invalid-model error, got {other:?}"),
    }
}

/// A `[geometry]` (RCID shorthand) file with the sections of `text` (which may name it itself).
fn with(text: &str) -> Result<Model, Error> {
    if text.contains("[geometry]") || text.contains("[[legs]]") {
        Model::from_toml(text)
    } else {
        Model::from_toml(&format!("[geometry]\n{text}"))
    }
}

#[test]
fn the_printed_model_file_reads_back_to_the_same_model() {
    let mut all = models();
    all.extend(family());
    for name in ["rcid", "hexaglide", "gough-stewart", "servo-hexapod"] {
        all.push((name, Model::preset(name).unwrap()));
    }
    for (name, model) in all {
        let text = model.spec().to_toml();
        let back = Model::from_toml(&text).unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        assert_eq!(back, model, "{name}");
    }
}

#[test]
fn the_default_file_matches_rcid_model_md() {
    // Values of rcid-model.md (Table 1 and the inertial table), typed here independently.
    let s = Model::rcid().spec().clone();
    let g = s.geometry.unwrap();
    assert_eq!(g.base_radius, Some(0.080));
    assert_eq!(g.platform_radius, Some(0.040));
    assert!((g.base_half_angle.unwrap() - 15f64.to_radians()).abs() < 1e-16);
    assert_eq!(g.platform_half_angle, Some(0.0));
    assert_eq!(g.link_length, Some(0.09798));
    assert_eq!(g.stroke, Some([0.0, 0.070]));
    assert!((g.home_height.unwrap() - 0.11326598).abs() < 5e-9);
    let p = s.platform.unwrap();
    assert_eq!((p.mass, p.inertia), (Some(0.60), Some(vec![4.0e-4, 4.0e-4, 7.5e-4])));
    assert_eq!(s.actuator.unwrap().mass, Some(0.15));
    let l = s.link.unwrap();
    assert_eq!(
        (l.mass, l.com_offset, l.inertia),
        (Some(0.05), Some(0.04899), Some([1.0e-6, 4.0e-5, 4.0e-5]))
    );
    assert_eq!(s.environment.unwrap().gravity, Some([0.0, 0.0, -9.81]));
    // Joint points (rcid-model.md): B1 at φ_B, P1 at 60° − φ_P, and the 120° pattern.
    let model = Model::rcid();
    let b1 = model.base_point(0);
    assert!((b1.y.atan2(b1.x) - 15f64.to_radians()).abs() < 1e-15);
    let p3 = model.platform_point(2);
    assert!((p3.y.atan2(p3.x) - 180f64.to_radians()).abs() < 1e-15);
}

#[test]
fn a_partial_file_keeps_the_other_defaults() {
    let m = Model::from_toml("[geometry]\n[platform]\nmass = 1.5\n").unwrap();
    assert_eq!(m.spec().platform.as_ref().unwrap().mass, Some(1.5));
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
        ("[mechanism]\ntype = \"6-XYZ\"\n", "type"),
    ] {
        match Model::from_toml(text) {
            Err(Error::ModelFile(msg)) => assert!(msg.contains(key), "{msg}"),
            other => panic!("{text}: expected a model-file error, got {other:?}"),
        }
    }
}

#[test]
fn physically_impossible_parameters_are_rejected_with_their_key() {
    for (text, key) in [
        ("[geometry]\nlink_length = -0.1", "geometry.link_length"),
        ("[geometry]\nbase_radius = 0.0", "geometry.base_radius"),
        ("[geometry]\nstroke = [0.07, 0.0]", "geometry.stroke"),
        ("[geometry]\nbase_half_angle = 1.2", "geometry.base_half_angle"),
        ("[platform]\nmass = 0.0", "platform.mass"),
        ("[actuator]\nmass = -1.0", "actuator.mass"),
        ("[link]\nmass = 0.0", "link.mass"),
        ("[platform]\ninertia = [1e-4, 1e-4, 3e-4]", "platform.inertia"),
        ("[platform]\ninertia = [-1e-4, 4e-4, 4e-4]", "platform.inertia"),
        ("[platform]\ninertia = [4e-4, 4e-4, 7e-4, 5e-4, 0, 0]", "platform.inertia"),
        ("[link]\ninertia = [1e-6, 4e-5, 5e-5]", "link.inertia"),
        ("[link]\ninertia = [1e-3, 4e-5, 4e-5]", "link.inertia"),
        ("[link]\ncom_offset = 0.2", "link.com_offset"),
        ("[environment]\ngravity = [0.0, nan, -9.81]", "environment.gravity"),
        // NaN and infinity are legal TOML floats: they must be caught as invalid values.
        ("[geometry]\nplatform_radius = nan", "geometry.platform_radius"),
        ("[cylinder]\nmass = 1.0", "cylinder"),
        // The task workspace: a radius ≥ 0 and an angle in [0, π/2), each refused alone.
        ("[mechanism]\nworkspace = [-0.01, 0.2]", "mechanism.workspace"),
    ] {
        assert_eq!(field_of(with(text)), key, "{text}");
    }
    // The angle's range is half-open: π/2 itself is refused.
    let right = format!("[mechanism]\nworkspace = [0.01, {}]", std::f64::consts::FRAC_PI_2);
    assert_eq!(field_of(with(&right)), "mechanism.workspace", "{right}");
    // Their edges are accepted.
    for w in [[0.0, 0.0], [0.01, 1.5]] {
        let m = with(&format!("[mechanism]\nworkspace = {w:?}")).unwrap_or_else(|e| panic!("{w:?}: {e}"));
        assert_eq!(m.spec().mechanism.as_ref().and_then(|m| m.workspace), Some(w));
    }
}

/// A [[legs]] file of a preset with one line replaced.
fn preset_with(name: &str, from: &str, to: &str) -> Result<Model, Error> {
    let text = pardyn::model::preset_text(name).unwrap();
    assert!(text.contains(from), "{from}");
    Model::from_toml(&text.replacen(from, to, 1))
}

#[test]
fn leg_errors_name_the_leg_and_the_key() {
    assert_eq!(field_of(preset_with("hexaglide", "rail = [", "rail = [0.0, 0.0, 0.0]  # [")), "legs[1].rail");
    assert_eq!(field_of(preset_with("hexaglide", "elbow = -1", "elbow = 2")), "legs[2].elbow");
    assert_eq!(
        field_of(preset_with("gough-stewart", "stroke = [1.45, 2.15]", "stroke = [1.45, 2.15]\nelbow = 1")),
        "legs[1].elbow"
    );
    assert_eq!(
        field_of(preset_with("servo-hexapod", "crank_length = 0.02", "crank_length = -0.02")),
        "legs[1].crank_length"
    );
    // The link's centre of mass beyond one leg's shorter link names that leg.
    let text = pardyn::model::preset_text("hexaglide").unwrap();
    let third = text.match_indices("link_length = 0.5").nth(2).expect("six links").0;
    let text = format!("{}link_length = 0.2{}", &text[..third], &text[third + "link_length = 0.5".len()..]);
    let e = Model::from_toml(&text).unwrap_err();
    assert_eq!(field_of(Err(e.clone())), "link.com_offset");
    assert!(e.to_string().contains("on the link of leg 3"), "{e}");
    // A crank without mass is accepted (a light horn), a negative one is not.
    assert!(preset_with("servo-hexapod", "mass = 0.006  # kg, the horn", "mass = 0.0").is_ok());
    assert_eq!(
        field_of(preset_with("servo-hexapod", "mass = 0.006  # kg, the horn", "mass = -0.006")),
        "crank.mass"
    );
    // The crank's centre of mass on the crank: at its end is accepted (with the inertia of a
    // horn whose mass is there, J ≥ m h²), beyond it is not.
    let text = pardyn::model::preset_text("servo-hexapod").unwrap();
    let at_end = text.replacen("com_offset = 0.008", "com_offset = 0.02", 1).replacen(
        "inertia = 5.0e-7",
        "inertia = 2.5e-6",
        1,
    );
    assert!(Model::from_toml(&at_end).is_ok());
    let beyond = at_end.replacen("com_offset = 0.02", "com_offset = 0.021", 1).replacen(
        "inertia = 2.5e-6",
        "inertia = 3.0e-6",
        1,
    );
    assert_eq!(field_of(Model::from_toml(&beyond)), "crank.com_offset");
    assert_eq!(
        field_of(preset_with("servo-hexapod", "[crank]", "[actuator]\nmass = 1.0\n\n[crank]")),
        "actuator"
    );
    assert_eq!(
        field_of(preset_with("gough-stewart", "home = [0.0, 0.0, 1.6,", "home = [0.0, 0.0, 2.6,")),
        "mechanism.home"
    );
}

#[test]
fn a_home_pose_that_cannot_be_reached_is_rejected() {
    // Links shorter than the horizontal span of the legs at home.
    assert_eq!(field_of(with("[geometry]\nlink_length = 0.05")), "geometry.link_length");
    // A platform so large that the legs cannot reach it.
    assert_eq!(field_of(with("[geometry]\nplatform_radius = 0.25")), "geometry.link_length");
    // An explicit home height above what the stroke allows.
    match with("[geometry]\nhome_height = 0.2") {
        Err(Error::InvalidModel { field, reason }) if field == "geometry.home_height" => {
            assert!(reason.contains("stroke"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_axisymmetry_requirement_says_why() {
    match with("[link]\ninertia = [1e-5, 4e-5, 4.4e-5]") {
        Err(Error::InvalidModel { reason, .. }) => {
            assert!(reason.contains("axisymmetric"), "{reason}")
        }
        other => panic!("{other:?}"),
    }
}

/// The RCID written with [[legs]] and the [geometry] RCID: the joint positions are typed to
/// shortest round-trip digits, so the two agree to rounding.
const LEGS_VS_GEOMETRY: f64 = 1e-14;

#[test]
fn the_rcid_written_with_legs_equals_the_geometry_rcid() {
    let (a, b) = (Model::rcid(), Model::preset("rcid").unwrap());
    for (x, xd, xdd) in pardyn::effort::sample_states(&a, 32) {
        let ta = pardyn::inverse_dynamics_fast(&a, &x, &xd, &xdd, None).unwrap();
        let tb = pardyn::inverse_dynamics_fast(&b, &x, &xd, &xdd, None).unwrap();
        let d = rel_diff(tb.as_slice(), ta.as_slice(), 0.0);
        assert!(d < LEGS_VS_GEOMETRY, "{d:e}");
    }
}

/// Joint points of the `[geometry]` shorthand against rcid-model.md's table, exact up to the
/// rounding of a sine or cosine times a radius.
const JOINT_POINT: f64 = 1e-15;

/// b_i = r_B [cos β_i, sin β_i, 0] with β = [φ_B, 120°−φ_B, 120°+φ_B, 240°−φ_B, 240°+φ_B, −φ_B],
/// p_i = r_P [cos π_i, sin π_i, 0] with π = [60°−φ_P, 60°+φ_P, 180°−φ_P, 180°+φ_P, 300°−φ_P,
/// 300°+φ_P], leg by leg, for the RCID and for half-angles of its own (where two swapped angles
/// or a sign would show): a model with two legs' angles exchanged is not this robot.
#[test]
fn the_geometry_shorthand_puts_every_joint_where_the_paper_does() {
    let custom = Model::from_toml(
        "[geometry]\nbase_radius = 0.09\nplatform_radius = 0.05\nbase_half_angle = 0.2\nplatform_half_angle = 0.12\n",
    )
    .unwrap();
    for (model, r_b, r_p, phi_b, phi_p) in
        [(Model::rcid(), 0.08, 0.04, 15f64.to_radians(), 0.0), (custom, 0.09, 0.05, 0.2, 0.12)]
    {
        let d = |deg: f64| deg.to_radians();
        let beta = [phi_b, d(120.0) - phi_b, d(120.0) + phi_b, d(240.0) - phi_b, d(240.0) + phi_b, -phi_b];
        let pi = [
            d(60.0) - phi_p,
            d(60.0) + phi_p,
            d(180.0) - phi_p,
            d(180.0) + phi_p,
            d(300.0) - phi_p,
            d(300.0) + phi_p,
        ];
        let pardyn::legs::Legs::Pus(legs) = &model.mechanism().legs else { panic!("a 6-PUS") };
        for (i, leg) in legs.iter().enumerate() {
            let b = nalgebra::Vector3::new(r_b * beta[i].cos(), r_b * beta[i].sin(), 0.0);
            let p = nalgebra::Vector3::new(r_p * pi[i].cos(), r_p * pi[i].sin(), 0.0);
            assert!((leg.base - b).amax() <= JOINT_POINT, "leg {}: b = {} vs {b}", i + 1, leg.base);
            assert!((leg.platform - p).amax() <= JOINT_POINT, "leg {}: p = {} vs {p}", i + 1, leg.platform);
            assert_eq!(leg.rail, nalgebra::Vector3::z(), "leg {}: a vertical rail", i + 1);
        }
    }
}

/// A crank's inertia J about its motor axis is at least the parallel-axis term m_c e_c²: below
/// it the model is refused naming `crank.inertia`, and exactly at it (a point-mass horn with no
/// rotor) it is accepted.
#[test]
fn a_crank_inertia_below_its_parallel_axis_term_is_refused() {
    let from = "inertia = 5.0e-7";
    let at = 0.006_f64 * 0.008 * 0.008;
    assert_eq!(
        field_of(preset_with("servo-hexapod", from, &format!("inertia = {:?}", 0.9 * at))),
        "crank.inertia"
    );
    let model =
        preset_with("servo-hexapod", from, &format!("inertia = {at:?}")).expect("J = m e² is a crank");
    assert_eq!(model.spec().crank.as_ref().and_then(|c| c.inertia), Some(at));
}

#[test]
fn the_geometry_shorthand_takes_its_own_type_and_refuses_another() {
    let plain = with("[geometry]\nlink_length = 0.1\n").unwrap();
    let typed = with("[mechanism]\ntype = \"6-PUS\"\n\n[geometry]\nlink_length = 0.1\n").unwrap();
    assert_eq!(typed.mechanism(), plain.mechanism(), "6-PUS is the shorthand's own type");
    assert_eq!(typed.kind(), LegKind::Pus);
    for other in ["6-UPS", "6-RUS"] {
        let text = format!("[mechanism]\ntype = \"{other}\"\n\n[geometry]\nlink_length = 0.1\n");
        assert_eq!(field_of(with(&text)), "mechanism.type", "{other}");
    }
}

#[test]
fn a_link_may_have_no_axial_moment_but_never_a_negative_one() {
    // A slender rod: I_xx = 0 is a limit some mass distribution reaches.
    assert!(with("[link]\ninertia = [0.0, 4e-5, 4e-5]\n").is_ok());
    // A negative moment too small for the triangle inequality's rounding allowance to notice.
    match with("[link]\ninertia = [-1e-20, 4e-5, 4e-5]\n") {
        Err(Error::InvalidModel { field, reason }) => {
            assert_eq!(field, "link.inertia");
            assert!(reason.contains("non-negative"), "{reason}");
        }
        other => panic!("expected an invalid-model error, got {other:?}"),
    }
}

#[test]
fn the_limits_section_reads_one_value_or_six_and_writes_back() {
    let rcid = pardyn::model::preset_text("rcid").unwrap();
    assert_eq!(*Model::from_toml(rcid).unwrap().ratings(), pardyn::model::Ratings::default(), "none");
    // Without [limits] the drive's ratings: the hexaglide's linear motors, k_t I_peak r η =
    // 190 N/A · 24 A · 1 · 1 and 2 m/s.
    let preset = pardyn::model::preset_text("hexaglide").unwrap();
    let drive = *Model::from_toml(preset).unwrap().ratings();
    assert_eq!((drive.force, drive.speed), (Some([4560.0; 6]), Some([2.0; 6])));
    let text = format!("{preset}\n[limits]\nforce = 1500.0\nspeed = [0.3, 0.3, 0.3, 0.3, 0.3, 0.25]\n");
    let model = Model::from_toml(&text).unwrap();
    let r = model.ratings();
    assert_eq!(r.force, Some([1500.0; 6]));
    assert_eq!(r.speed, Some([0.3, 0.3, 0.3, 0.3, 0.3, 0.25]));
    assert_eq!(r.resolution, None);
    let back = Model::from_toml(&model.spec().to_toml()).unwrap();
    assert_eq!(back.ratings(), model.ratings());
    assert_eq!(back, model);
}

#[test]
fn limits_that_are_not_positive_are_refused_with_their_key_and_actuator() {
    let preset = pardyn::model::preset_text("rcid").unwrap();
    let cases = [
        ("force = [1, 1, 0, 1, 1, 1]", "limits.force", "actuator 3"),
        ("speed = -0.1", "limits.speed", "actuator 1"),
        ("resolution = nan", "limits.resolution", "finite"),
    ];
    for (line, key, says) in cases {
        match Model::from_toml(&format!("{preset}\n[limits]\n{line}\n")) {
            Err(Error::InvalidModel { field, reason }) => {
                assert_eq!(field, key, "{line}");
                assert!(reason.contains(says), "{line}: {reason}");
            }
            other => panic!("{line}: expected an invalid model, got {other:?}"),
        }
    }
    let err = Model::from_toml(&format!("{preset}\n[limits]\ntorque = 1.0\n")).unwrap_err().to_string();
    assert!(err.contains("torque"), "{err}");
}

/// The payload mismatch's plant (`simulate` and `plant --payload-mismatch`): the platform's
/// mass and its inertia about the centre of mass scaled alike (a payload spread as the platform
/// is), its centre of mass where it was, the legs and everything else unchanged; on the
/// `[geometry]` RCID, whose platform is all defaults, too.
#[test]
fn a_scaled_platform_scales_its_mass_and_inertia_and_nothing_else() {
    for model in [Model::preset("gough-stewart").unwrap(), with("[geometry]").unwrap()] {
        let scaled = model.with_platform_scaled(1.3).unwrap();
        let (p, s) = (model.platform(), scaled.platform());
        assert!((s.mass - 1.3 * p.mass).abs() <= 1e-15 * s.mass, "{} against {}", s.mass, p.mass);
        assert!((s.inertia - p.inertia * 1.3).amax() <= 1e-15 * s.inertia.amax(), "{}", s.inertia);
        assert!(p.inertia.amax() > 0.0);
        assert_eq!(s.com, p.com);
        assert_eq!(scaled.mechanism(), model.mechanism());
        assert_eq!(
            (scaled.gravity(), scaled.friction(), scaled.drive()),
            (model.gravity(), model.friction(), model.drive())
        );
    }
}

/// The platform's six inertia values are read in the documented order and sign convention,
/// [I_xx, I_yy, I_zz, I_xy, I_xz, I_yz] with I_xy = −Σ m x y: a platform made of four point
/// masses, its tensor Σ m (|r|² 𝟙 − r rᵀ) formed here, written as the six values, reads back as
/// that tensor (a swap of two products, or the opposite sign convention, does not).
#[test]
fn the_platform_inertias_products_follow_the_documented_convention() {
    /// The six values pass through the file in their shortest round-trip form, and the products
    /// are summed here as in the tensor: the same numbers but for the last bit.
    const SAME_TENSOR: f64 = 1e-15;
    use nalgebra::{Matrix3, Vector3};
    let points = [
        (0.2, Vector3::new(0.05, 0.02, -0.01)),
        (0.15, Vector3::new(-0.03, 0.04, 0.02)),
        (0.15, Vector3::new(-0.01, -0.05, -0.035)),
        (0.1, Vector3::new(0.02, -0.01, -0.04)),
    ];
    // About the points' centre of mass, so that the tensor is the one about the centre.
    let mass: f64 = points.iter().map(|p| p.0).sum();
    let com = points.iter().map(|(m, r)| r * *m).sum::<Vector3<f64>>() / mass;
    let tensor: Matrix3<f64> = points
        .iter()
        .map(|(m, r)| {
            let r = r - com;
            (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * *m
        })
        .sum();
    let products =
        |a: usize, b: usize| -points.iter().map(|(m, r)| m * (r[a] - com[a]) * (r[b] - com[b])).sum::<f64>();
    let values =
        [tensor[(0, 0)], tensor[(1, 1)], tensor[(2, 2)], products(0, 1), products(0, 2), products(1, 2)];
    assert!(values[3..].iter().all(|p| p.abs() > 1e-5), "products large enough to be seen: {values:?}");
    let line = format!("mass = {mass}\ninertia = [{}]", values.map(|v| format!("{v:e}")).join(", "));
    let model = with(&format!("[platform]\n{line}")).unwrap();
    let read = model.platform().inertia;
    assert!((read - tensor).amax() <= SAME_TENSOR, "{read} against {tensor}");
}
