//! Every assembly mode: Dietmaier's 6-6 platform with 40 real solutions, random instances against
//! the 128-path total-degree homotopy and against Newton's method from many random starts, and
//! every preset's modes against its inverse kinematics.

use super::common::ClosedForm;
use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};
use pardyn::Model;
use pardyn::kinematics::assembly::{self, ALPHA_0, Assembly, SixSix};
use rand::{RngExt, SeedableRng, rngs::StdRng};

/// Refined by Newton to the rounding level of unit-size coordinates: 1e-12 of the instance's size.
const RESIDUAL: f64 = 1e-12;

/// Two solvers' copies of one root, after each refined it to the rounding level.
const SAME_POSE: f64 = 1e-8;

/// Distinct roots of these instances lie far further apart than this.
const DISTINCT: f64 = 1e-6;

/// The closed form's q and the input's agree to this (relative, or absolute below 1): the same
/// leg on the same root, up to the rounding of the mode's refined pose.
const SAME_Q: f64 = 1e-8;

/// The legs (0-based) whose closed-form q at a mode, `back`, is the input `q`: those on their
/// elbows there.
fn legs_giving_q_back(back: &Vector6<f64>, q: &Vector6<f64>) -> Vec<usize> {
    (0..6).filter(|&i| (back[i] - q[i]).abs() <= SAME_Q * q[i].abs().max(1.0)).collect()
}

/// max_i | |R p_i + t − u_i| − d_i |, computed here from the instance.
fn residual(six: &SixSix, r: &Matrix3<f64>, t: &Vector3<f64>) -> f64 {
    (0..6)
        .map(|i| ((r * six.platform[i] + t - six.base[i]).norm() - six.lengths[i]).abs())
        .fold(0.0, f64::max)
}

fn distance(a: &Assembly, r: &Matrix3<f64>, t: &Vector3<f64>) -> f64 {
    (a.rotation - r).norm() + (a.position - t).norm()
}

fn assert_certified_and_distinct(name: &str, six: &SixSix, modes: &[Assembly]) {
    let size = six.lengths.iter().fold(1.0f64, |m, l| m.max(*l));
    for (k, a) in modes.iter().enumerate() {
        assert!(a.alpha < ALPHA_0, "{name}: solution {k} has alpha {}", a.alpha);
        let res = residual(six, &a.rotation, &a.position);
        assert!(res <= RESIDUAL * size, "{name}: solution {k} misses a leg length by {res}");
        assert!((a.rotation.transpose() * a.rotation - Matrix3::identity()).norm() < 1e-12, "{name}");
        for b in &modes[..k] {
            assert!(distance(b, &a.rotation, &a.position) > DISTINCT, "{name}: solution {k} found twice");
        }
    }
}

#[test]
fn dietmaier_platform_has_forty_certified_real_modes() {
    assert_eq!(assembly::start_solution_count(), 40, "the generic start instance has 40 solutions");
    let six = SixSix::dietmaier();
    let s = assembly::six_six(&six);
    assert_eq!(
        s.real.len(),
        40,
        "real {} complex {} lost {} uncertified {}",
        s.real.len(),
        s.complex,
        s.lost,
        s.uncertified
    );
    assert_eq!((s.complex, s.lost, s.uncertified), (0, 0, 0));
    assert_certified_and_distinct("Dietmaier", &six, &s.real);
    let td = assembly::total_degree(&six);
    assert_eq!(td.real.len(), 40, "the total-degree homotopy agrees");
    // Its other 88 start points lie over e = 0, the exceptional generator, and are lost there.
    assert_eq!(
        (td.complex, td.lost, td.uncertified),
        (0, 128 - 40, 0),
        "every total-degree path is counted once"
    );
    for a in &td.real {
        assert!(s.real.iter().any(|b| distance(b, &a.rotation, &a.position) < SAME_POSE));
    }
}

/// The solver works in the instance scaled to unit size: Dietmaier's platform in millimetres or
/// in kilometres has the same 40 modes, scaled.
#[test]
fn dietmaiers_platform_in_other_units_has_the_same_modes() {
    let unit = assembly::six_six(&SixSix::dietmaier());
    for k in [1e3, 1e-3] {
        let d = SixSix::dietmaier();
        let six = SixSix {
            base: d.base.map(|b| b * k),
            platform: d.platform.map(|p| p * k),
            lengths: d.lengths.map(|l| l * k),
        };
        let s = assembly::six_six(&six);
        assert_eq!(s.real.len(), 40, "×{k}: real {} complex {} lost {}", s.real.len(), s.complex, s.lost);
        for a in &s.real {
            assert!(
                unit.real.iter().any(|b| distance(b, &a.rotation, &(a.position / k)) < SAME_POSE),
                "×{k}: a mode the unit-size instance does not have"
            );
        }
    }
}

/// A random 6-6 instance: points in a unit box, the lengths of a random pose (so at least that
/// pose is a real solution).
fn random_instance(rng: &mut StdRng) -> (SixSix, Matrix3<f64>, Vector3<f64>) {
    let mut v = || {
        Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-0.3..0.3))
    };
    let base: [Vector3<f64>; 6] = std::array::from_fn(|_| v());
    let platform: [Vector3<f64>; 6] = std::array::from_fn(|_| v() * 0.7);
    let axis = v();
    let r = Rotation3::from_scaled_axis(axis * 0.8).into_inner();
    let t = Vector3::new(0.1, -0.2, 1.0) + v() * 0.2;
    let lengths = std::array::from_fn(|i| (r * platform[i] + t - base[i]).norm());
    (SixSix { base, platform, lengths }, r, t)
}

/// Gauss–Newton on the six leg equations in (t, rotation vector) from many random starts: every
/// real root it converges to, found independently of any homotopy.
fn newton_roots(six: &SixSix, rng: &mut StdRng, starts: usize) -> Vec<(Matrix3<f64>, Vector3<f64>)> {
    let mut roots: Vec<(Matrix3<f64>, Vector3<f64>)> = vec![];
    for _ in 0..starts {
        let mut r = Rotation3::from_scaled_axis(Vector3::new(
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
        ))
        .into_inner();
        let mut t = Vector3::new(
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
        );
        for _ in 0..60 {
            // f_i = |R p_i + t − u_i|² − d_i²; ∂f/∂t = 2 a_i, ∂f/∂ω = 2 (R p_i × a_i).
            let mut j = nalgebra::Matrix6::<f64>::zeros();
            let mut f = Vector6::zeros();
            for i in 0..6 {
                let rp = r * six.platform[i];
                let a = rp + t - six.base[i];
                f[i] = a.norm_squared() - six.lengths[i].powi(2);
                let m = rp.cross(&a);
                j.set_row(
                    i,
                    &nalgebra::RowVector6::new(
                        2.0 * a.x,
                        2.0 * a.y,
                        2.0 * a.z,
                        2.0 * m.x,
                        2.0 * m.y,
                        2.0 * m.z,
                    ),
                );
            }
            let Some(step) = j.lu().solve(&f) else { break };
            let step = if step.norm() > 0.5 { step * (0.5 / step.norm()) } else { step };
            t -= step.fixed_rows::<3>(0);
            r = Rotation3::from_scaled_axis(-step.fixed_rows::<3>(3).into_owned()).into_inner() * r;
            if step.norm() < 1e-14 {
                break;
            }
        }
        if residual(six, &r, &t) < 1e-11
            && !roots.iter().any(|(q, u)| (q - r).norm() + (u - t).norm() < SAME_POSE)
        {
            roots.push((r, t));
        }
    }
    roots
}

#[test]
fn random_instances_agree_with_the_total_degree_homotopy_and_newton() {
    let mut rng = StdRng::seed_from_u64(40);
    for n in 0..4 {
        let (six, r0, t0) = random_instance(&mut rng);
        let name = format!("instance {n}");
        let s = assembly::six_six(&six);
        assert_eq!(
            s.real.len() + s.complex,
            40,
            "{name}: every path ends (real {}, complex {}, lost {}, uncertified {})",
            s.real.len(),
            s.complex,
            s.lost,
            s.uncertified
        );
        assert_certified_and_distinct(&name, &six, &s.real);
        assert!(s.real.iter().any(|a| distance(a, &r0, &t0) < SAME_POSE), "{name}: the generating pose");
        let td = assembly::total_degree(&six);
        assert_eq!(td.real.len(), s.real.len(), "{name}: real solutions by the total-degree homotopy");
        for a in &td.real {
            assert!(s.real.iter().any(|b| distance(b, &a.rotation, &a.position) < SAME_POSE), "{name}");
        }
        let newton = newton_roots(&six, &mut rng, 400);
        assert!(!newton.is_empty(), "{name}");
        for (r, t) in &newton {
            assert!(
                s.real.iter().any(|b| distance(b, r, t) < SAME_POSE),
                "{name}: Newton found a root the homotopy missed"
            );
        }
    }
}

/// At each preset's home actuator coordinates, home is a mode on the model's branch; every mode
/// on the branch gives q back through the inverse kinematics; every mode closes each leg at its
/// distance.
#[test]
fn every_preset_finds_home_among_its_modes() {
    let mut off_branch = 0;
    let mut models: Vec<(&str, Model)> = ["rcid", "hexaglide", "gough-stewart", "servo-hexapod"]
        .map(|n| (n, Model::preset(n).unwrap()))
        .into();
    // Links of unequal lengths, so that the lines of action are not all of one length.
    let text = pardyn::model::preset_text("servo-hexapod").unwrap().replacen(
        "link_length = 0.13",
        "link_length = 0.135",
        1,
    );
    models.push(("servo hexapod, one link longer", Model::from_toml(&text).unwrap()));
    for (name, model) in models {
        let home = model.home_pose();
        let q = pardyn::inverse_kinematics(&model, &home).unwrap();
        let (modes, solutions) = assembly::assembly_modes(&model, &q).unwrap();
        // The presets are symmetric, so some of the 40 paths of a general instance go to infinity
        // or meet; the total-degree homotopy, from another start, must find the same real modes.
        let six = assembly::six_six_of(&model, &q);
        let td = assembly::total_degree(&six);
        assert_eq!(td.real.len(), solutions.real.len(), "{name}: real modes by the total-degree homotopy");
        for a in &td.real {
            assert!(
                solutions.real.iter().any(|b| distance(b, &a.rotation, &a.position) < SAME_POSE),
                "{name}"
            );
        }
        let first = &modes[0];
        assert!((first.x - home).norm() < 1e-9 && first.branch_ok, "{name}: home comes first, on the branch");
        // On the branch is every leg's closed-form inverse kinematics on its own elbow giving the
        // input back (for the [[legs]] files; the RCID's legs have no such section).
        let closed = model.spec().legs.is_some().then(|| ClosedForm::of(&model));
        for m in modes.iter().filter(|_| closed.is_some()) {
            let back = closed.as_ref().unwrap().q(&m.x);
            let matching = legs_giving_q_back(&back, &q).len();
            assert_eq!(
                m.branch_ok,
                matching == 6,
                "{name}: {matching} of the legs on their elbows at {:?}",
                m.x
            );
        }
        for m in &modes {
            let r = pardyn::kinematics::rotation(m.x[3], m.x[4], m.x[5]);
            let t = Vector3::new(m.x[0], m.x[1], m.x[2]);
            let size = model.mechanism().characteristic_length;
            assert!(residual(&six, &r, &t) <= 1e-10 * size.max(1.0), "{name}: a mode misses a leg");
            assert!(m.condition >= 1.0, "{name}");
            if m.branch_ok {
                let Ok(pk) = pardyn::kinematics::PoseKinematics::new_ignoring_stroke(&model, &m.x) else {
                    continue;
                };
                let back = pk.l;
                assert!((back - q).norm() < 1e-8, "{name}: a branch mode gives {back} for {q}");
            } else {
                off_branch += 1;
                let expected = unit_line_condition(&six, &r, &t, size);
                assert!(
                    (m.condition - expected).abs() <= CONDITION_AGREEMENT * expected,
                    "{name}: an off-branch mode's κ {} against {expected} of its unit lines",
                    m.condition
                );
            }
        }
    }
    assert!(off_branch > 0, "some preset has modes off its branch (the RCID's other elbows)");
}

/// Two SVDs of the same 6 × 6 matrix, built in different orders: rounding of κ (≤ 1e4 here).
const CONDITION_AGREEMENT: f64 = 1e-9;

/// κ of the unit lines of action [â_i, (R p_i × â_i)/ℓ], â_i from u_i to the platform joint.
fn unit_line_condition(six: &SixSix, r: &Matrix3<f64>, t: &Vector3<f64>, ell: f64) -> f64 {
    let rows: Vec<[f64; 6]> = (0..6)
        .map(|i| {
            let rp = r * six.platform[i];
            let a = (rp + t - six.base[i]).normalize();
            let m = rp.cross(&a) / ell;
            [a.x, a.y, a.z, m.x, m.y, m.z]
        })
        .collect();
    let s = nalgebra::Matrix6::from_fn(|i, k| rows[i][k]).singular_values();
    s.max() / s.min()
}

/// A mode whose legs are not all on their elbows is off the model's branch, however many are:
/// the lengths of a hexaglide (and a servo hexapod) with some legs on the other elbow, given to
/// the same machine with every leg on its first elbow, reach the same pose through the same
/// 6-6 instance (the lower joints stand where q puts them, whatever the elbow), where the legs
/// kept on their elbow give q back and the others do not. The presets' modes have their legs all
/// on their elbows or all off, so these are the instances where "every leg" and "some leg" differ.
#[test]
fn a_mode_with_some_legs_off_their_elbows_is_off_the_branch() {
    use std::f64::consts::PI;
    for (preset, flip) in [("hexaglide", [1usize, 4].as_slice()), ("servo-hexapod", &[2, 4, 6])] {
        let mixed = super::common::other_elbows(preset, flip, false);
        let mut spec = mixed.spec().clone();
        for i in flip {
            let leg = &mut spec.legs.as_mut().unwrap()[i - 1];
            leg.elbow = Some(-leg.elbow.unwrap_or(1.0));
            // Wide enough for the first elbow's root: a slider's stroke tripled, a crank's whole turn.
            let slider = leg.rail.is_some();
            leg.stroke = leg.stroke.map(|[lo, hi]| {
                if slider { [lo - (hi - lo), hi + (hi - lo)] } else { [1e-4 - PI, PI - 1e-4] }
            });
        }
        // Validated at its own home, which is the mixed model's (the same [mechanism]).
        let first = Model::from_spec(&spec).unwrap_or_else(|e| panic!("{preset}: {e}"));
        let x = mixed.home_pose();
        let q = pardyn::inverse_kinematics(&mixed, &x).unwrap();
        let at_x = |model: &Model| {
            let (modes, _) = assembly::assembly_modes(model, &q).unwrap();
            modes
                .into_iter()
                .find(|m| (m.x - x).norm() < SAME_POSE)
                .unwrap_or_else(|| panic!("{preset}: no mode at x"))
        };
        assert!(at_x(&mixed).branch_ok, "{preset}: on the mixed model's own branch");
        let back = ClosedForm::of(&first).q(&x);
        let matching = legs_giving_q_back(&back, &q);
        assert_eq!(matching.len(), 6 - flip.len(), "{preset}: legs {matching:?} give q back");
        assert!(!at_x(&first).branch_ok, "{preset}: legs {flip:?} off their elbows, the rest on");
    }
}
