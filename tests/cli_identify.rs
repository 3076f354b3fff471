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
/// The report's tables write six significant digits: half a unit of the sixth.
const TABLE_DIGITS: f64 = 5e-6;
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

/// `excite` on `nominal.toml` in `dir`: one period of 6 s from 8 candidates, with `seed`, into
/// `out`.
fn excite_nominal(dir: &Path, seed: &str, out: &str) {
    pardyn(dir)
        .args(["excite", "--model", "nominal.toml", "--period", "6", "--periods", "1", "--candidates", "8"])
        .args(["--seed", seed, "-o", out])
        .assert()
        .success();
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
    excite_nominal(d, "1", "excitation.csv");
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
    // The report's parameter table against the model files it describes: each platform, leg body
    // and viscous friction parameter of the `nominal` and `identified` columns recomputed from
    // the files ([`parameters_of`]).
    let nominal_model = pardyn::Model::from_toml(&nominal).unwrap();
    let expected = [parameters_of(&nominal_model), parameters_of(&identified)];
    parameter_table(&d.join("report/parameters.csv"), &expected, false);
    base_parameters_table(
        &d.join("report/base_parameters.csv"),
        &nominal_model,
        &expected[0],
        &truth_model(d),
    );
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
    excite_nominal(d, "2", "validation.csv");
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

/// The parameters that `identify --report`'s `parameters.csv` lists, from the model file: the
/// platform's mass, first moments m c and tensor about P (Steiner's theorem,
/// I_c + m (|c|² 𝟙 − c cᵀ)); the legs' bodies as `docs/model/family-model.md` defines them: each
/// body's mass, first moment m e and moment I⊥ + m e² about its joint (a 6-UPS cylinder's the base
/// joint, its piston's and every link's the platform joint) and the axial moments (a 6-UPS
/// cylinder's and piston's together: they spin together), a 6-PUS slider's mass, a 6-RUS crank's
/// moment about the motor axis and first moment m_c e_c; the
/// viscous and Coulomb friction and the offset per actuator (0 without a `[friction]`); each
/// drive's reflected rotor inertia r² J_m from the `[drive]` section's keys.
fn parameters_of(model: &pardyn::Model) -> std::collections::HashMap<String, f64> {
    let p = model.platform();
    let about_p = p.inertia
        + (nalgebra::Matrix3::identity() * p.com.norm_squared() - p.com * p.com.transpose()) * p.mass;
    let spec = model.spec();
    let body = |b: &Option<pardyn::model::LegBodySpec>| {
        let b = b.as_ref().unwrap();
        (b.mass.unwrap(), b.com_offset.unwrap(), b.inertia.unwrap())
    };
    let legs: Vec<(&str, f64)> = match model.kind() {
        pardyn::LegKind::Ups => {
            let (cylinder, piston) = (body(&spec.cylinder), body(&spec.piston));
            vec![
                ("piston.mass", piston.0),
                ("cylinder.first_moment", cylinder.0 * cylinder.1),
                ("piston.first_moment", piston.0 * piston.1),
                ("cylinder.inertia_about_joint", cylinder.2[1] + cylinder.0 * cylinder.1 * cylinder.1),
                ("piston.inertia_about_joint", piston.2[1] + piston.0 * piston.1 * piston.1),
                ("leg.axial_inertia", cylinder.2[0] + piston.2[0]),
            ]
        }
        kind => {
            let l = spec.link.as_ref().unwrap();
            let (m, b, i) = (l.mass.unwrap(), l.com_offset.unwrap(), l.inertia.unwrap());
            let link = [
                ("link.mass", m),
                ("link.first_moment", m * b),
                ("link.inertia_about_joint", i[1] + m * b * b),
                ("link.axial_inertia", i[0]),
            ];
            let mut out = match kind {
                pardyn::LegKind::Pus => {
                    vec![("actuator.mass", spec.actuator.as_ref().unwrap().mass.unwrap())]
                }
                _ => {
                    let c = spec.crank.as_ref().unwrap();
                    vec![
                        ("crank.inertia", c.inertia.unwrap()),
                        ("crank.first_moment", c.mass.unwrap() * c.com_offset.unwrap()),
                    ]
                }
            };
            out.extend(link);
            out
        }
    };
    let mut out: std::collections::HashMap<String, f64> = [
        ("platform.mass", p.mass),
        ("platform.first_moment_x", p.mass * p.com.x),
        ("platform.first_moment_y", p.mass * p.com.y),
        ("platform.first_moment_z", p.mass * p.com.z),
        ("platform.inertia_xx", about_p[(0, 0)]),
        ("platform.inertia_yy", about_p[(1, 1)]),
        ("platform.inertia_zz", about_p[(2, 2)]),
        ("platform.inertia_xy", about_p[(0, 1)]),
        ("platform.inertia_xz", about_p[(0, 2)]),
        ("platform.inertia_yz", about_p[(1, 2)]),
    ]
    .into_iter()
    .chain(legs)
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    let friction = spec.friction.as_ref();
    let per = |v: Option<pardyn::model::PerActuator>| v.map_or([0.0; 6], |v| v.values());
    let drive = spec.drive.as_ref().unwrap();
    let (ratio, rotor) = (per(drive.ratio), per(drive.rotor_inertia));
    for i in 0..6 {
        for (key, v) in [
            ("viscous", friction.map_or([0.0; 6], |f| per(f.viscous))),
            ("coulomb", friction.map_or([0.0; 6], |f| per(f.coulomb))),
            ("offset", friction.map_or([0.0; 6], |f| per(f.offset))),
        ] {
            out.insert(format!("friction.{key}{}", i + 1), v[i]);
        }
        out.insert(format!("drive.reflected_inertia{}", i + 1), ratio[i] * ratio[i] * rotor[i]);
    }
    out
}

/// The true robot of the identification test, as its file says.
fn truth_model(dir: &Path) -> pardyn::Model {
    pardyn::Model::from_toml(&std::fs::read_to_string(dir.join("true.toml")).unwrap()).unwrap()
}

/// The true values of the determined base parameters against their estimates from a noise-free
/// log: within this many of the reported standard deviations (measured up to 2.5: the residual
/// is the filtered derivatives' error, not white noise).
const TRUE_WITHIN_STDS: f64 = 5.0;

/// A base parameter's expression as `identify` prints it, `lead ± [c] name …`, as (coefficient,
/// name) terms, the lead's coefficient 1.
fn terms(expression: &str) -> Vec<(f64, String)> {
    let mut words = expression.split(' ');
    let mut out = vec![(1.0, words.next().unwrap().to_string())];
    while let Some(sign) = words.next() {
        let sign = match sign {
            "+" => 1.0,
            "-" => -1.0,
            other => panic!("{expression}: a sign expected, not {other}"),
        };
        let word = words.next().unwrap();
        match word.parse::<f64>() {
            Ok(c) => out.push((sign * c, words.next().unwrap().to_string())),
            Err(_) => out.push((sign, word.to_string())),
        }
    }
    out
}

/// Each base parameter's terms beside its leading one, (coefficient, dependent parameter), by
/// the leading parameter's name.
type Groupings = std::collections::HashMap<String, Vec<(f64, &'static str)>>;

/// The base parameters' groupings of `nominal` in closed form from its file, keyed by each
/// expression's leading parameter: the (coefficient, dependent parameter) terms beside it, in
/// the order of π. The platform joints p_i, Σ p_i and T = Σ (|p_i|² 𝟙 − p_i p_iᵀ) carry what the
/// legs put at the platform joints as point masses, and:
/// - 6-UPS: the piston's mass μ = m_p at each joint (6 μ on the platform's mass, μ Σ p_i on its
///   first moments, μ T on its tensor about P), and its moment about its joint beside the
///   cylinder's with coefficient 1 (both turn with the leg);
/// - 6-PUS (rails square to gravity) and 6-RUS: the link from its lower joint A to the platform
///   joint S, with first moment h and moment J about S (`family-model.md`: its centre of mass
///   b_cm from the spherical joint), has the kinetic energy ½ (m − 2h/L + J/L²)|v_S|² +
///   (h/L − J/L²) v_A·v_S + ½ (J/L²)|v_A|² and the potential (m − h/L) g·S + (h/L) g·A: with
///   h = L (h/L − J/L²) + J/L its mass and J are dependent, μ = m − J/L² at the joints, the
///   link's first moment h − J/L, and J/L²|v_A|² beside the actuator: the slider's mass + J/L²
///   (|v_A| = q̇), or the crank's moment about its axis + (r/L)² J and its first moment
///   + (r/L²) J (|v_A| = r q̇, g·A = g·b + r g·ĉ, r the crank's length);
/// - with a drive, the six reflected rotor inertias J_r,i q̇_i² beside the slider's mass or the
///   crank's moment (Σ q̇_i²): J_r,6 dependent, J_r,i − J_r,6 for i < 6; on a 6-UPS nothing else
///   moves as q̇_i alone, and the six stand alone.
///
/// Also the number of base parameters.
fn base_groupings(nominal: &pardyn::Model) -> (Groupings, usize) {
    let spec = nominal.spec();
    let legs = spec.legs.as_ref().unwrap();
    let platform: Vec<nalgebra::Vector3<f64>> =
        legs.iter().map(|l| nalgebra::Vector3::from(l.platform.unwrap())).collect();
    let first: nalgebra::Vector3<f64> = platform.iter().sum();
    let tensor: nalgebra::Matrix3<f64> =
        platform.iter().map(|p| nalgebra::Matrix3::identity() * p.norm_squared() - p * p.transpose()).sum();
    let axes = ["x", "y", "z"];
    let mut dependent = Groupings::default();
    // Point masses μ at the platform joints, as (coefficient of μ's terms, parameter) pairs.
    let mut at_joints = |terms: &[(f64, &'static str)]| {
        let scaled = |k: f64| terms.iter().map(|&(c, n)| (k * c, n)).collect::<Vec<_>>();
        dependent.insert("platform.mass".into(), scaled(6.0));
        for (i, x) in axes.iter().enumerate() {
            dependent.insert(format!("platform.first_moment_{x}"), scaled(first[i]));
            for (j, y) in axes.iter().enumerate().skip(i) {
                dependent.insert(format!("platform.inertia_{x}{y}"), scaled(tensor[(i, j)]));
            }
        }
    };
    let drive = nominal.drive().is_some();
    let rotor6: &[(f64, &'static str)] = if drive { &[(1.0, "drive.reflected_inertia6")] } else { &[] };
    // The platform's ten and the friction's eighteen.
    let mut rows = 10 + 18;
    match nominal.kind() {
        pardyn::LegKind::Ups => {
            at_joints(&[(1.0, "piston.mass")]);
            dependent
                .insert("cylinder.inertia_about_joint".into(), vec![(1.0, "piston.inertia_about_joint")]);
            // The cylinder's first moment and moment, the piston's first moment, the legs' axial
            // moment; the six rotors, nothing else moving as q̇_i alone.
            rows += 4 + if drive { 6 } else { 0 };
        }
        kind => {
            let l = legs[0].link_length.unwrap();
            assert!(legs.iter().all(|leg| leg.link_length == Some(l)), "one link length");
            let j = 1.0 / (l * l);
            at_joints(&[(1.0, "link.mass"), (-j, "link.inertia_about_joint")]);
            dependent.insert("link.first_moment".into(), vec![(-1.0 / l, "link.inertia_about_joint")]);
            let mut lead = |name: &str, c: f64| {
                let mut terms = vec![(c, "link.inertia_about_joint")];
                terms.extend_from_slice(rotor6);
                dependent.insert(name.into(), terms);
            };
            if kind == pardyn::LegKind::Pus {
                let g = nominal.gravity();
                for leg in legs {
                    let d = nalgebra::Vector3::from(leg.rail.unwrap()).normalize();
                    assert!(d.dot(&g).abs() < 1e-12 * g.norm(), "the rails are square to gravity");
                }
                // Beside the slider's mass and the link's first moment, the link's axial moment (a
                // universal joint at the slider spins it).
                lead("actuator.mass", j);
                rows += 1;
            } else {
                let r = legs[0].crank_length.unwrap();
                assert!(legs.iter().all(|leg| leg.crank_length == Some(r)), "one crank length");
                lead("crank.inertia", r * r * j);
                dependent.insert("crank.first_moment".into(), vec![(r * j, "link.inertia_about_joint")]);
                // Beside the crank's moment and the link's first moment, the crank's first
                // moment (the link's spin is free between ball joints: no axial moment).
                rows += 1;
            }
            // The two above, and the five differences of the rotors.
            rows += 2 + if drive { 5 } else { 0 };
        }
    }
    if drive && nominal.kind() != pardyn::LegKind::Ups {
        for i in 1..6 {
            dependent.insert(format!("drive.reflected_inertia{i}"), vec![(-1.0, "drive.reflected_inertia6")]);
        }
    }
    (dependent, rows)
}

/// `report/base_parameters.csv` checked from the model files: each expression's coefficients
/// are the closed forms of [`base_groupings`], no other term; the `nominal` column is the
/// expression evaluated on the nominal model's parameters (`parameters_of`); each determined base
/// parameter's estimate is the expression evaluated on the true robot's, within
/// [`TRUE_WITHIN_STDS`] of its reported standard deviation; an undetermined one has a standard
/// deviation above 10 % of its estimate; each unit that of the leading parameter ([`unit_of`]).
fn base_parameters_table(
    path: &Path,
    nominal: &pardyn::Model,
    nominal_parameters: &std::collections::HashMap<String, f64>,
    truth: &pardyn::Model,
) {
    let (dependent, expected_rows) = base_groupings(nominal);
    let rotary = nominal.kind() == pardyn::LegKind::Rus;
    let true_parameters = parameters_of(truth);
    let table = std::fs::read_to_string(path).unwrap();
    let mut rows = 0;
    for line in table.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let number = |c: usize| -> f64 { f[c].parse().unwrap() };
        let (nominal_value, estimate, std, determined) = (number(2), number(3), number(4), f[5] == "1");
        let terms = terms(f[0]);
        let lead = &terms[0].1;
        assert_eq!(f[1], unit_of(lead, rotary), "{}: the unit of its leading parameter", f[0]);
        let mut expected: Vec<(f64, &str)> = dependent.get(lead).cloned().unwrap_or_default();
        // A coefficient printed as zero is no term; the expected ones below rounding are left out too.
        expected.retain(|(c, _)| c.abs() > 1e-12);
        assert_eq!(terms.len() - 1, expected.len(), "{}: terms {:?}, expected {expected:?}", f[0], terms);
        for ((c, name), (c_expected, name_expected)) in terms[1..].iter().zip(&expected) {
            assert_eq!(name, name_expected, "{}", f[0]);
            assert!(
                (c - c_expected).abs() <= TABLE_DIGITS * c_expected.abs(),
                "{}: coefficient {c} of {name}, expected {c_expected}",
                f[0]
            );
        }
        let value = |p: &std::collections::HashMap<String, f64>| -> (f64, f64) {
            terms.iter().fold((0.0, 0.0), |(v, size), (c, name)| {
                let x =
                    p.get(name).unwrap_or_else(|| panic!("{name} of {} not in the model's parameters", f[0]));
                (v + c * x, size + (c * x).abs())
            })
        };
        let (v, size) = value(nominal_parameters);
        assert!(
            (nominal_value - v).abs() <= TABLE_DIGITS * size + 1e-12,
            "{}: nominal {nominal_value}, the expression on the nominal model {v}",
            f[0]
        );
        let (t, _) = value(&true_parameters);
        if determined {
            assert!(
                (estimate - t).abs() <= TRUE_WITHIN_STDS * std,
                "{}: estimate {estimate} ± {std}, the true robot's {t}",
                f[0]
            );
        } else {
            assert!(std > 0.1 * estimate.abs(), "{}: undetermined with std {std} of {estimate}", f[0]);
        }
        rows += 1;
    }
    assert_eq!(rows, expected_rows, "{}: the number of base parameters", path.display());
}

/// The SI unit of parameter `name` as `docs/model/family-model.md` gives the quantities: masses
/// in kg, first moments in kg·m, moments of inertia in kg·m²; a 6-RUS actuator's friction and
/// reflected rotor inertia in the units of its rotation (N·m, N·m·s/rad, kg·m²), a sliding one's
/// in N, N·s/m and kg.
fn unit_of(name: &str, rotary: bool) -> &'static str {
    let (force, damping, inertia) =
        if rotary { ("N·m", "N·m·s/rad", "kg·m²") } else { ("N", "N·s/m", "kg") };
    if name.starts_with("friction.viscous") {
        damping
    } else if name.starts_with("friction.") {
        force
    } else if name.starts_with("drive.") {
        inertia
    } else if name.ends_with(".mass") {
        "kg"
    } else if name.contains("first_moment") {
        "kg·m"
    } else {
        "kg·m²"
    }
}

/// `report/parameters.csv` against the model files: each row's unit ([`unit_of`]) and its
/// `nominal` and `identified` columns against `expected` (`parameters_of` the nominal and the
/// identified model file), every parameter of the model listed once.
fn parameter_table(path: &Path, expected: &[std::collections::HashMap<String, f64>; 2], rotary: bool) {
    let table = std::fs::read_to_string(path).unwrap();
    let mut rows = std::collections::HashSet::new();
    for line in table.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        assert!(rows.insert(f[0].to_string()), "{}: listed twice", f[0]);
        assert_eq!(f[1], unit_of(f[0], rotary), "{}: the unit of {}", path.display(), f[0]);
        for (column, expected) in [(2, &expected[0]), (3, &expected[1])] {
            let expected =
                *expected.get(f[0]).unwrap_or_else(|| panic!("{}: not a parameter of the model", f[0]));
            let value: f64 = f[column].parse().unwrap();
            assert!(
                (value - expected).abs() <= TABLE_DIGITS * expected.abs() + 1e-12,
                "{}: {} column {column}: {value} for {expected}",
                path.display(),
                f[0]
            );
        }
    }
    assert_eq!(rows.len(), expected[0].len(), "every parameter of the model listed");
}

/// `identify --report`'s `parameters.csv` on the other types, the Hexaglide (6-PUS) and the servo
/// hexapod (6-RUS), each identified from a simulated run of itself with a platform 30 % heavier:
/// every row of both columns against the nominal and the identified model files
/// ([`parameter_table`]).
#[test]
fn the_report_lists_each_types_parameters_as_its_model_files_give_them() {
    for preset in ["hexaglide", "servo-hexapod"] {
        let dir = TempDir::new().unwrap();
        let d = dir.path();
        let nominal = pardyn::Model::preset(preset).unwrap();
        std::fs::write(d.join("nominal.toml"), nominal.spec().to_toml()).unwrap();
        let mut spec = nominal.spec().clone();
        let platform = spec.platform.as_mut().unwrap();
        platform.mass = Some(platform.mass.unwrap() * 1.3);
        std::fs::write(d.join("true.toml"), spec.to_toml()).unwrap();
        excite_nominal(d, "1", "excitation.csv");
        pardyn(d)
            .args(["simulate", "--model", "true.toml", "--trajectory", "excitation.csv", "-q"])
            .args(["--output-dir", "run"])
            .assert()
            .success();
        pardyn(d)
            .args(["identify", "--model", "nominal.toml", "--input", "run/simulation.csv"])
            .args(["--output", "identified.toml", "--report", "report"])
            .assert()
            .success();
        let identified =
            pardyn::Model::from_toml(&std::fs::read_to_string(d.join("identified.toml")).unwrap()).unwrap();
        assert_ne!(identified.platform().mass, nominal.platform().mass, "{preset}: the payload identified");
        let rotary = nominal.kind() == pardyn::LegKind::Rus;
        let expected = [parameters_of(&nominal), parameters_of(&identified)];
        parameter_table(&d.join("report/parameters.csv"), &expected, rotary);
        base_parameters_table(&d.join("report/base_parameters.csv"), &nominal, &expected[0], &truth_model(d));
    }
}

/// Lagrange's forces through J_E by central differences of the inverse kinematics: the step's
/// truncation (1e-12 of J_E) and rounding (1e-16/1e-6), so 1e-8 of the force.
const LAGRANGE_THROUGH_DIFFERENCES: f64 = 1e-8;

/// The limits `excite` is given, against the peaks an unconstrained search reached on the same
/// seed: low enough that the search presses against them (the force peaks measured 4e-4 to 2e-3
/// under their limits), high enough that it finds a candidate within them.
const LIMIT_FRACTION: f64 = 0.95;

/// The printed peaks (six digits, from the search's dense check at 1,600 points a period) against
/// the largest over the 500 rows written: each sampling misses the peak between its points by up
/// to about (π n / N)²/2 of it (4.9e-4 for the rows; measured 1.0e-4 at most), so 1e-3.
const PRINTED_PEAK: f64 = 1e-3;

/// The printed peak speed and force of an `excite` run's message.
fn printed_peaks(message: &str) -> (f64, f64) {
    let after = |key: &str| -> f64 {
        let start = message.find(key).unwrap_or_else(|| panic!("no `{key}` in {message}")) + key.len();
        message[start..].split_whitespace().next().unwrap().parse().unwrap()
    };
    (after("peak actuator speed "), after("peak force "))
}

/// `excite` keeps the limits it is given at every row it writes, not only at the points where
/// its search checks a candidate: on every type, with speed and force limits at 95 % of the
/// peaks an unconstrained search reached, at each of the 500 rows of the trajectory the
/// actuator positions inside the strokes (the inverse kinematics), the speeds J_E ẋ and the
/// forces from Lagrange's equations (`pardyn::lagrange`, not the fast path the search uses)
/// through J_E, both with J_E by central differences of the inverse kinematics; the peaks it
/// prints are those of the rows.
#[test]
fn excite_keeps_its_limits_at_every_row_it_writes() {
    use nalgebra::{Matrix6, Vector6};
    let dir = TempDir::new().unwrap();
    let d = dir.path();
    let out = d.join("excitation.csv");
    for preset in ["hexaglide", "gough-stewart", "servo-hexapod"] {
        let model = pardyn::Model::preset(preset).unwrap();
        let strokes: Vec<[f64; 2]> =
            model.spec().legs.clone().unwrap().iter().map(|l| l.stroke.unwrap()).collect();
        let excite = |limits: &[&str]| -> (f64, f64) {
            let run = pardyn(d)
                .args(["excite", "--model", &format!("preset:{preset}"), "--period", "4", "--periods", "1"])
                .args(["--candidates", "30", "--seed", "3", "--rate", "125", "-o", out.to_str().unwrap()])
                .args(limits)
                .assert()
                .success();
            printed_peaks(&String::from_utf8_lossy(&run.get_output().stderr))
        };
        let (speed, force) = excite(&[]);
        let (speed_limit, force_limit) = (LIMIT_FRACTION * speed, LIMIT_FRACTION * force);
        let printed =
            excite(&["--speed-limit", &speed_limit.to_string(), "--force-limit", &force_limit.to_string()]);
        let col = |names: [&str; 6]| -> Vec<Vector6<f64>> {
            let c: Vec<Vec<f64>> = names.iter().map(|n| column(&out, n)).collect();
            (0..c[0].len()).map(|k| Vector6::from_fn(|i, _| c[i][k])).collect()
        };
        let x = col(["x", "y", "z", "psi", "theta", "phi"]);
        let x_dot = col(["dx", "dy", "dz", "dpsi", "dtheta", "dphi"]);
        let x_ddot = col(["ddx", "ddy", "ddz", "ddpsi", "ddtheta", "ddphi"]);
        let q = |x: &Vector6<f64>| {
            pardyn::inverse_kinematics(&model, x).unwrap_or_else(|e| panic!("{preset}: {x}: {e}"))
        };
        let (mut speed, mut force) = (0.0f64, 0.0f64);
        for k in 0..x.len() {
            let at = q(&x[k]);
            for (i, [lo, hi]) in strokes.iter().enumerate() {
                assert!(
                    lo <= &at[i] && &at[i] <= hi,
                    "{preset}: row {k}: actuator {} at {} outside {lo}..{hi}",
                    i + 1,
                    at[i]
                );
            }
            let h = 1e-6;
            let j_e = Matrix6::from_fn(|i, c| {
                let e = Vector6::from_fn(|r, _| if r == c { h } else { 0.0 });
                (q(&(x[k] + e))[i] - q(&(x[k] - e))[i]) / (2.0 * h)
            });
            speed = speed.max((j_e * x_dot[k]).amax());
            let generalized = pardyn::lagrange::dynamics(&model, &x[k], &x_dot[k], &x_ddot[k]).unwrap().force;
            force = force.max(j_e.transpose().lu().solve(&generalized).unwrap().amax());
        }
        assert!(
            speed <= speed_limit * (1.0 + LAGRANGE_THROUGH_DIFFERENCES),
            "{preset}: speed {speed} above the limit {speed_limit}"
        );
        assert!(
            force <= force_limit * (1.0 + LAGRANGE_THROUGH_DIFFERENCES),
            "{preset}: force {force} above the limit {force_limit}"
        );
        for (what, printed, rows) in [("speed", printed.0, speed), ("force", printed.1, force)] {
            assert!(
                (printed - rows).abs() <= PRINTED_PEAK * rows,
                "{preset}: peak {what} {printed} printed, {rows} over the rows"
            );
        }
        // The printed condition number, from the rows at the search's own check points (the
        // same search at 50 Hz writes them: 200 rows per 4 s period).
        let run = pardyn(d)
            .args(["excite", "--model", &format!("preset:{preset}"), "--period", "4", "--periods", "1"])
            .args(["--candidates", "30", "--seed", "3", "--rate", "50", "-o", out.to_str().unwrap()])
            .args(["--speed-limit", &speed_limit.to_string(), "--force-limit", &force_limit.to_string()])
            .assert()
            .success();
        let printed = printed_condition(&String::from_utf8_lossy(&run.get_output().stderr));
        let x = col(["x", "y", "z", "psi", "theta", "phi"]);
        let x_dot = col(["dx", "dy", "dz", "dpsi", "dtheta", "dphi"]);
        let x_ddot = col(["ddx", "ddy", "ddz", "ddpsi", "ddtheta", "ddphi"]);
        let computed = base_regressor_condition(&model, &x[..200], &x_dot[..200], &x_ddot[..200]);
        assert!(
            (printed - computed).abs() <= PRINTED_CONDITION * computed,
            "{preset}: condition number {printed} printed, {computed} from the rows"
        );
    }
}

/// `excite`'s printed condition number: six significant digits.
const PRINTED_CONDITION: f64 = 1e-5;

/// The number after `condition number of the base regressor ` in `excite`'s message.
fn printed_condition(message: &str) -> f64 {
    let key = "condition number of the base regressor ";
    let start = message.find(key).unwrap_or_else(|| panic!("no `{key}` in {message}")) + key.len();
    message[start..].split_whitespace().next().unwrap().parse().unwrap()
}

/// The condition number of the base regressor stacked at the given states, as `excite` defines
/// it (`identification::excite`: the base columns W₁ of the stacked regressor, each scaled to unit norm,
/// σ_max/σ_min), formed here from the regressor (checked against the inverse dynamics and
/// Lagrange's equations in `identification.rs`) and the base parameters' leading columns.
fn base_regressor_condition(
    model: &pardyn::Model,
    x: &[nalgebra::Vector6<f64>],
    x_dot: &[nalgebra::Vector6<f64>],
    x_ddot: &[nalgebra::Vector6<f64>],
) -> f64 {
    let base =
        pardyn::identification::base_parameters(model, &pardyn::effort::sample_states(model, 60)).unwrap();
    let mut w = nalgebra::DMatrix::zeros(6 * x.len(), base.len());
    for k in 0..x.len() {
        let y = pardyn::identification::regressor(model, &x[k], &x_dot[k], &x_ddot[k], None).unwrap().y;
        w.view_mut((6 * k, 0), (6, base.len())).copy_from(&base.columns(&y));
    }
    for mut c in w.column_iter_mut() {
        let norm = c.norm();
        c /= norm;
    }
    let sv = w.singular_values();
    sv.max() / sv.min()
}

/// `--periods` periods of `--period` s are written: the last row at their end, and each row of
/// a later period the row one period earlier (a Fourier series of that period, sampled at a
/// rate that divides it); every coordinate within `--amplitude` of the task workspace's
/// excursion about home (radius or angle over √3, the bound the search keeps).
#[test]
fn excite_writes_the_periods_and_the_amplitude_it_is_asked_for() {
    let dir = TempDir::new().unwrap();
    let out = dir.path().join("excitation.csv");
    pardyn(dir.path())
        .args(["excite", "--model", "preset:gough-stewart", "--period", "2", "--periods", "3"])
        .args(["--amplitude", "0.3"])
        .args(["--harmonics", "2", "--candidates", "4", "--rate", "50", "-o", out.to_str().unwrap()])
        .assert()
        .success();
    let t = column(&out, "t");
    assert_eq!((t.len(), t[0], *t.last().unwrap()), (301, 0.0, 6.0), "50 Hz over 3 periods of 2 s");
    for name in ["x", "z", "theta", "dphi", "ddy"] {
        let v = column(&out, name);
        let scale = v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        for k in 0..200 {
            // sin and cos of arguments a period apart: within a few roundings of the largest.
            assert!(
                (v[k + 100] - v[k]).abs() <= 1e-12 * scale,
                "{name} at row {k}: {} against {}",
                v[k + 100],
                v[k]
            );
        }
    }
    let model = pardyn::Model::preset("gough-stewart").unwrap();
    let [radius, angle] = pardyn::task_space::task_workspace(&model);
    let home = model.home_pose();
    let mut used = 0.0_f64;
    for (j, name) in ["x", "y", "z", "psi", "theta", "phi"].into_iter().enumerate() {
        let bound = 0.3 * if j < 3 { radius } else { angle } / 3f64.sqrt();
        for v in column(&out, name) {
            assert!(
                (v - home[j]).abs() <= bound * (1.0 + 1e-12),
                "{name} = {v}, {} from home, bound {bound}",
                v - home[j]
            );
            used = used.max((v - home[j]).abs() / bound);
        }
    }
    assert!(used > 0.3, "the motion uses its bound ({used:.2} of it at most)");
}
