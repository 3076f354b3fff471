//! Tests for the bugs that once survived the suite (issue 10), each through the public surface
//! where a user would meet it: the leg an error message names, strokes inclusive at both ends,
//! the public RK4 step's order and its agreement with the simulator, and the exported MJCF
//! closing every leg.

mod common;

use assert_cmd::Command;
use common::*;
use nalgebra::{Vector3, Vector6};
use pardyn::kinematics::{ForwardKinematicsOptions, forward_kinematics_from};
use pardyn::simulate::{Config, ForceTable, FreeSpace, Integrator, State, rk4_step, simulate};
use pardyn::trajectory::Waypoints;
use pardyn::{Error, Model, forward_kinematics, inverse_kinematics};

/// One period of RK4 with steps h and h/2: a fourth-order method divides the global error by
/// 2⁴ = 16; a second-order one (the planted weights) by 4. The ratio is read within [12, 20]
/// (the error's next term and rounding move it by a few percent at these steps).
const RK4_RATIO: [f64; 2] = [12.0, 20.0];

/// The exported MJCF writes its numbers in shortest round-trip form: the loop closes to the
/// rounding of the sums, in m.
const MJCF_CLOSURE: f64 = 1e-12;

/// An exported inertia against the model's: the shortest round-trip text of each entry, and the
/// link direction from the end site's text, so rounding only.
const MJCF_INERTIA: f64 = 1e-12;

fn pardyn() -> Command {
    Command::cargo_bin("pardyn").expect("the binary is built")
}

/// The legs of the RCID (vertical rails through b_i) whose platform joint is farther than L from
/// its rail's line at pose x, found from the geometry.
fn legs_out_of_reach(model: &Model, x: &Vector6<f64>, link: f64) -> Vec<usize> {
    let r = nalgebra::Rotation3::from_euler_angles(x[5], x[4], x[3]);
    (0..6)
        .filter(|&i| {
            let s = Vector3::new(x[0], x[1], x[2]) + r * model.platform_point(i);
            let b = model.base_point(i);
            (s.xy() - b.xy()).norm() > link
        })
        .collect()
}

#[test]
fn the_unreachable_message_names_the_leg_that_misses() {
    let model = Model::rcid();
    let link = model.spec().geometry.as_ref().and_then(|g| g.link_length).expect("the RCID's L");
    let mut named = std::collections::BTreeSet::new();
    for k in 0..720 {
        // Sideways by 60 to 100 mm in every direction, with a yaw: where exactly one leg is out
        // of reach, the error must name it.
        let angle = k as f64 * std::f64::consts::TAU / 720.0;
        let d = 0.06 + 0.04 * (k % 5) as f64 / 4.0;
        let mut x = model.home_pose();
        x[0] += d * angle.cos();
        x[1] += d * angle.sin();
        x[3] = 0.3 * ((k % 7) as f64 / 3.0 - 1.0);
        let [leg] = legs_out_of_reach(&model, &x, link)[..] else { continue };
        let err = inverse_kinematics(&model, &x).unwrap_err();
        assert!(matches!(err, Error::Unreachable { leg: l, .. } if l == leg + 1), "{err:?} at {x:?}");
        // The command line says the same leg.
        let csv = format!("x,y,z,psi,theta,phi\n{},{},{},{},0,0\n", x[0], x[1], x[2], x[3]);
        let out = pardyn().arg("inverse-kinematics").write_stdin(csv).assert().failure();
        let stderr = String::from_utf8(out.get_output().stderr.clone()).unwrap();
        assert!(stderr.contains(&format!("pose unreachable: leg {}:", leg + 1)), "{stderr}");
        named.insert(leg + 1);
    }
    assert_eq!(named.len(), 6, "every leg alone out of reach somewhere: {named:?}");
}

#[test]
fn strokes_include_both_ends() {
    for (name, model) in family() {
        let home = model.home_pose();
        let q_home = inverse_kinematics(&model, &home).unwrap();
        for i in 0..6 {
            for end in model.stroke(i) {
                // Actuator i exactly at its end, the others at home: forward kinematics accepts it.
                let mut q = q_home;
                q[i] = end;
                let options = ForwardKinematicsOptions::default();
                match forward_kinematics_from(&model, &q, &home, &options) {
                    Ok(x) => {
                        // And inverse kinematics of that pose (q_i at the end to rounding) too.
                        let back = inverse_kinematics(&model, &x).unwrap();
                        assert!((back[i] - end).abs() < 1e-9, "{name}: leg {}", i + 1);
                    }
                    Err(Error::OutsideStroke { .. }) => {
                        panic!("{name}: leg {} refused at its end {end}", i + 1)
                    }
                    // An end the mechanism cannot reach with the other legs at home is no stroke matter.
                    Err(_) => {}
                }
                // Past the end by more than the tolerance it is refused, naming the leg.
                let span = model.stroke(i)[1] - model.stroke(i)[0];
                let beyond = end + (end - q_home[i]).signum() * 1e-9 * span;
                q[i] = beyond;
                let err = forward_kinematics(&model, &q).unwrap_err();
                assert!(matches!(err, Error::OutsideStroke { leg, .. } if leg == i + 1), "{name}: {err:?}");
            }
        }
    }
}

/// The state after `t` under constant `tau` with `n` public RK4 steps.
fn rk4_run(model: &Model, s0: &State, tau: &Vector6<f64>, t: f64, n: usize) -> State {
    (0..n).fold(*s0, |s, _| rk4_step(model, &s, tau, None, t / n as f64).unwrap())
}

#[test]
fn rk4_step_converges_at_fourth_order_and_is_the_simulators_step() {
    for (name, model) in family() {
        let home = model.home_pose();
        let z = Vector6::zeros();
        // Forces that hold home, plus a push: the platform moves a few percent of ℓ in 0.2 s.
        let hold = pardyn::inverse_dynamics_fast(&model, &home, &z, &z, None).unwrap();
        let tau = hold + Vector6::from_fn(|i, _| 0.05 * hold.amax() * if i % 2 == 0 { 1.0 } else { -0.5 });
        let s0 = State { x: home, x_dot: z };
        let t = 0.2;
        let reference = rk4_run(&model, &s0, &tau, t, 1600);
        let err = |n| (rk4_run(&model, &s0, &tau, t, n).x - reference.x).amax();
        let (e1, e2) = (err(50), err(100));
        let ratio = e1 / e2;
        assert!(ratio > RK4_RATIO[0] && ratio < RK4_RATIO[1], "{name}: error ratio {ratio} ({e1:e}, {e2:e})");
        // The simulator with an RK4 step of h under the same held forces gives the same states.
        let table = ForceTable::new(vec![0.0], vec![tau]).unwrap();
        let hold_ref = Waypoints::new(vec![(0.0, home), (t, home)]).unwrap();
        let config = Config {
            duration: t,
            control_period: t / 10.0,
            integrator: Integrator::Rk4 { step: t / 100.0 },
            force_limit: None,
        };
        let mut controller = table;
        let run = simulate(&model, &hold_ref, &mut controller, &FreeSpace, s0, &config, &mut |_| {});
        assert!(run.stop.is_none(), "{name}: {:?}", run.stop);
        let last = run.records.last().unwrap();
        let own = rk4_run(&model, &s0, &tau, t, 100);
        assert!(
            (last.state.x - own.x).amax() <= 1e-12 * own.x.amax(),
            "{name}: {} vs {}",
            last.state.x,
            own.x
        );
    }
}

fn attribute<'a>(tag: &'a str, name: &str) -> &'a str {
    let key = format!(" {name}=\"");
    let start = tag.find(&key).unwrap_or_else(|| panic!("no {name} in {tag}")) + key.len();
    &tag[start..start + tag[start..].find('"').unwrap()]
}

fn vector(text: &str) -> Vector3<f64> {
    let v: Vec<f64> = text.split_whitespace().map(|s| s.parse().unwrap()).collect();
    Vector3::new(v[0], v[1], v[2])
}

/// The `pos` of the element `<kind name="name" …>`.
fn position(xml: &str, kind: &str, name: &str) -> Vector3<f64> {
    let start = xml.find(&format!("<{kind} name=\"{name}\"")).unwrap_or_else(|| panic!("no {kind} {name}"));
    let tag = &xml[start..start + xml[start..].find('>').unwrap()];
    vector(attribute(tag, "pos"))
}

#[test]
fn every_exported_6pus_leg_closes_at_home() {
    for (name, model) in [("rcid", Model::rcid()), ("hexaglide", Model::preset("hexaglide").unwrap())] {
        let out = pardyn().args(["export-mjcf", "--model", &format!("preset:{name}")]).assert().success();
        let xml = String::from_utf8(out.get_output().stdout.clone()).unwrap();
        let platform = position(&xml, "body", "platform");
        let pk = pardyn::PoseKinematics::new(&model, &model.home_pose()).unwrap();
        for i in 1..=6 {
            // Slider body at u_i; the link body at its origin; the link's end site e_i; the
            // platform's site s_i (the platform body at home orientation, here the identity).
            let actuator = position(&xml, "body", &format!("actuator{i}"));
            let end = position(&xml, "site", &format!("e{i}"));
            let site = position(&xml, "site", &format!("s{i}"));
            let closure = (actuator + end - (platform + site)).norm();
            assert!(closure < MJCF_CLOSURE, "{name}: leg {i} open by {closure:e} m");
            let link = pk.legs[i - 1].a.norm();
            assert!(
                (end.norm() - link).abs() < MJCF_CLOSURE,
                "{name}: leg {i}: |anchor| = {} for L = {link}",
                end.norm()
            );
            let tag_start = xml.find(&format!("<connect name=\"sph{i}\"")).unwrap();
            let anchor = vector(attribute(&xml[tag_start..], "anchor"));
            assert!(
                (anchor - end).norm() < MJCF_CLOSURE,
                "{name}: leg {i}: the connect anchor is not the end site"
            );
        }
    }
}

/// The `<inertial …/>` element of the body `<body name="name" …>`.
fn inertial_of<'a>(xml: &'a str, name: &str) -> &'a str {
    let body = xml.find(&format!("<body name=\"{name}\"")).unwrap_or_else(|| panic!("no body {name}"));
    let start = body + xml[body..].find("<inertial").unwrap();
    &xml[start..start + xml[start..].find("/>").unwrap()]
}

/// The 3×3 tensor of an `<inertial … fullinertia="I_xx I_yy I_zz I_xy I_xz I_yz"/>`.
fn full_inertia(tag: &str) -> nalgebra::Matrix3<f64> {
    let v: Vec<f64> = attribute(tag, "fullinertia").split_whitespace().map(|s| s.parse().unwrap()).collect();
    nalgebra::Matrix3::new(v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2])
}

/// Each exported link carries its axisymmetric inertia: I_xx along the link (its end site's
/// direction) and I⊥ across it, so dᵀ I d = I_xx and tr I = I_xx + 2 I⊥.
#[test]
fn every_exported_link_carries_its_axisymmetric_inertia() {
    let model = Model::rcid();
    let out = pardyn().args(["export-mjcf", "--model", "preset:rcid"]).assert().success();
    let xml = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let pardyn::legs::Legs::Pus(legs) = &model.mechanism().legs else { panic!("a 6-PUS") };
    for (i, leg) in legs.iter().enumerate() {
        let tag = inertial_of(&xml, &format!("link{}", i + 1));
        let inertia = full_inertia(tag);
        let d = position(&xml, "site", &format!("e{}", i + 1)).normalize();
        let (axial, perp) = (leg.link.inertia_axial, leg.link.inertia_perp);
        let scale = axial.max(perp);
        assert!(
            (d.dot(&(inertia * d)) - axial).abs() <= MJCF_INERTIA * scale,
            "link {}: along {inertia}",
            i + 1
        );
        assert!(
            (inertia.trace() - axial - 2.0 * perp).abs() <= MJCF_INERTIA * scale,
            "link {}: trace",
            i + 1
        );
    }
}

/// Each exported crank turns about its hinge with the model's moment J (parallel-axis term
/// included): aᵀ I_c a + m |com × a|² = J, from the exported centre of mass, mass and tensor.
#[test]
fn every_exported_crank_has_the_models_moment_about_its_axis() {
    let model = Model::preset("servo-hexapod").unwrap();
    let out = pardyn().args(["export-mjcf", "--model", "preset:servo-hexapod"]).assert().success();
    let xml = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let pardyn::legs::Legs::Rus(legs) = &model.mechanism().legs else { panic!("a 6-RUS") };
    for (i, leg) in legs.iter().enumerate() {
        let tag = inertial_of(&xml, &format!("crank{}", i + 1));
        let (com, mass, inertia) = (vector(attribute(tag, "pos")), attribute(tag, "mass"), full_inertia(tag));
        let mass: f64 = mass.parse().unwrap();
        let a = leg.axis.normalize();
        let moment = a.dot(&(inertia * a)) + mass * com.cross(&a).norm_squared();
        assert!(
            (moment - leg.crank_inertia).abs() <= MJCF_INERTIA * leg.crank_inertia,
            "crank {}: {moment:e} about the axis for J = {:e}",
            i + 1,
            leg.crank_inertia
        );
    }
}

/// The parallel batch gives every query the single call's τ, bit for bit (1 000 queries, more
/// than one chunk of 256 per thread), and a query off the workspace makes it fail with that
/// query's error.
#[test]
fn the_inverse_dynamics_batch_is_the_single_calls() {
    use pardyn::dynamics::batch::{Query, inverse_dynamics_batch};
    let model = rcid();
    let home = model.home_pose();
    let wave = |k: usize, amplitude: [f64; 6]| {
        Vector6::from_fn(|i, _| amplitude[i] * ((k * (i + 1)) as f64 * 0.37 + i as f64).sin())
    };
    let mut queries: Vec<Query> = (0..1000)
        .map(|k| {
            let x = home + wave(k, [4e-3, 4e-3, 3e-3, 0.05, 0.05, 0.05]);
            (
                x,
                wave(k + 7, [0.05, 0.05, 0.05, 0.5, 0.5, 0.5]),
                wave(k + 13, [1.0, 1.0, 1.0, 10.0, 10.0, 10.0]),
            )
        })
        .collect();
    let mut out = vec![Vector6::repeat(f64::NAN); queries.len()];
    inverse_dynamics_batch(&model, &queries, &mut out).unwrap();
    for ((x, xd, xdd), tau) in queries.iter().zip(&out) {
        assert_eq!(*tau, pardyn::inverse_dynamics_fast(&model, x, xd, xdd, None).unwrap());
    }
    queries[600].0[2] += 1.0;
    let e = inverse_dynamics_batch(&model, &queries, &mut out).unwrap_err();
    let single =
        pardyn::inverse_dynamics_fast(&model, &queries[600].0, &queries[600].1, &queries[600].2, None);
    assert_eq!(e.to_string(), single.unwrap_err().to_string());
}

/// A body of an exported MJCF: its name, mass, centre of mass and inertia tensor about it, in {B}.
type Body = (String, f64, Vector3<f64>, nalgebra::Matrix3<f64>);

/// Every `<inertial>` of an exported MJCF in {B} at home: (mass, centre of mass, inertia tensor
/// about it), each body's frame the sum of its ancestors' `pos` (the export's bodies are aligned
/// with {B} at home) but the platform's, turned by its `xyaxes`.
fn exported_bodies(xml: &str) -> Vec<Body> {
    let mut stack: Vec<(String, Vector3<f64>, nalgebra::Matrix3<f64>)> = Vec::new();
    let mut out = Vec::new();
    let mut rest = xml;
    while let Some(start) = rest.find('<') {
        let end = start + rest[start..].find('>').unwrap();
        let tag = &rest[start..=end];
        rest = &rest[end + 1..];
        if tag.starts_with("<body ") {
            let (origin, turn) =
                stack.last().map_or((Vector3::zeros(), nalgebra::Matrix3::identity()), |b| (b.1, b.2));
            let pos = if tag.contains(" pos=\"") { vector(attribute(tag, "pos")) } else { Vector3::zeros() };
            let mut r = turn;
            if tag.contains(" xyaxes=\"") {
                let v: Vec<f64> =
                    attribute(tag, "xyaxes").split_whitespace().map(|s| s.parse().unwrap()).collect();
                let (x, y) =
                    (Vector3::new(v[0], v[1], v[2]).normalize(), Vector3::new(v[3], v[4], v[5]).normalize());
                r = turn * nalgebra::Matrix3::from_columns(&[x, y, x.cross(&y)]);
            }
            stack.push((attribute(tag, "name").to_string(), origin + turn * pos, r));
        } else if tag.starts_with("</body") {
            stack.pop();
        } else if tag.starts_with("<inertial ") {
            let (name, origin, r) = stack.last().cloned().unwrap();
            let mass: f64 = attribute(tag, "mass").parse().unwrap();
            let com = origin + r * vector(attribute(tag, "pos"));
            out.push((name, mass, com, r * full_inertia(tag) * r.transpose()));
        }
    }
    out
}

/// [`exported_bodies`] of `model`'s MJCF, written by `pardyn export-mjcf` from its file in `dir`.
fn exported_bodies_of(model: &Model, dir: &std::path::Path) -> Vec<Body> {
    let file = dir.join("m.toml");
    std::fs::write(&file, model.spec().to_toml()).unwrap();
    let out = pardyn().args(["export-mjcf", "--model", file.to_str().unwrap()]).assert().success();
    exported_bodies(&String::from_utf8(out.get_output().stdout.clone()).unwrap())
}

/// ᴮR_P = R_z(ψ) R_y(θ) R_x(φ) of a pose, from nalgebra's axis rotations.
fn rotation(x: &Vector6<f64>) -> nalgebra::Matrix3<f64> {
    (nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), x[3])
        * nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), x[4])
        * nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), x[5]))
    .into_inner()
}

/// The angular velocity of a frame R(t) from its values at −h, 0 and h: vee((R(h) − R(−h))/(2h) R(0)ᵀ).
fn angular_velocity(
    before: &nalgebra::Matrix3<f64>,
    now: &nalgebra::Matrix3<f64>,
    after: &nalgebra::Matrix3<f64>,
    h: f64,
) -> Vector3<f64> {
    let w = (after - before) / (2.0 * h) * now.transpose();
    Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)])
}

/// The exported bodies, weighed and moved as the model's: the first moment Σ m c of every body
/// at home against the model's potential energy under gravity along each axis of {B} in turn
/// (U = −Σ m g·c, `pardyn::lagrange`), and the platform's kinetic energy at home under a twist
/// (½ m |v_c|² + ½ ωᵀ I ω from the exported mass, centre and tensor, ω from central differences
/// of the rotation) against the model's platform energy. On every preset, skewed (a centre of
/// mass off P, products of inertia) and turned at home, and the 6-RUS with universal lower
/// joints: a mass, a centre of mass or a tensor entry exported wrong, or the platform's frame,
/// moves one of them.
#[test]
fn the_exported_bodies_weigh_and_move_as_the_model() {
    let dir = tempfile::TempDir::new().unwrap();
    let mut cases: Vec<(String, Model)> = Vec::new();
    for preset in ["rcid", "hexaglide", "gough-stewart", "servo-hexapod"] {
        cases.push((preset.to_string(), Model::preset(preset).unwrap()));
        if preset != "rcid" {
            let mut spec = skewed(preset).spec().clone();
            let m = spec.mechanism.as_mut().unwrap();
            let h = m.home.unwrap();
            m.home = Some([h[0], h[1], h[2], 0.04, -0.03, 0.02]);
            if preset == "servo-hexapod" {
                m.rus_lower_joint = Some(pardyn::model::RusLowerJoint::Universal);
            }
            cases.push((format!("{preset} skewed"), Model::from_spec(&spec).unwrap()));
        }
    }
    for (name, model) in cases {
        let bodies = exported_bodies_of(&model, dir.path());
        let home = model.home_pose();
        let moment: Vector3<f64> = bodies.iter().map(|(_, m, c, _)| c * *m).sum();
        let size: f64 = bodies.iter().map(|(_, m, c, _)| m * c.norm()).sum();
        for k in 0..3 {
            let g = Vector3::from_fn(|r, _| if r == k { -9.81 } else { 0.0 });
            let u = pardyn::lagrange::energies(&model.with_gravity(g).unwrap(), &home, &Vector6::zeros())
                .unwrap()
                .potential;
            // U = −Σ m g·c = 9.81 Σ m c_k
            assert!(
                (u / 9.81 - moment[k]).abs() <= MJCF_INERTIA * size,
                "{name}: first moment along axis {k}: {} exported, {} from the model's potential",
                moment[k],
                u / 9.81
            );
        }
        let (_, mass, com, inertia) = bodies.iter().find(|b| b.0 == "platform").cloned().unwrap();
        let x_dot = Vector6::new(0.11, -0.07, 0.05, 0.9, -0.6, 1.3);
        let h = 1e-6;
        let omega = angular_velocity(
            &rotation(&(home - x_dot * h)),
            &rotation(&home),
            &rotation(&(home + x_dot * h)),
            h,
        );
        let v_c = Vector3::new(x_dot[0], x_dot[1], x_dot[2]) + omega.cross(&(com - home.fixed_rows::<3>(0)));
        let exported = 0.5 * mass * v_c.norm_squared() + 0.5 * omega.dot(&(inertia * omega));
        let ours = pardyn::lagrange::energies_of(&model, &home, &x_dot, pardyn::lagrange::Part::Platform)
            .unwrap()
            .kinetic;
        assert!(
            (exported - ours).abs() <= DIFFERENCED_ROTATION * ours,
            "{name}: the platform's kinetic energy {exported} exported, {ours} in the model"
        );
    }
}

/// The spin's energy must be this many times the energies' tolerance, so that an axial moment
/// exported wrong is seen.
const SPIN_SHARE: f64 = 1e3;

/// ω from central differences of R with a step of 1e-6: a truncation error of order h² (1e-12)
/// and rounding of 1e-16/1e-6, so the platform's kinetic energy to 1e-9.
const DIFFERENCED_ROTATION: f64 = 1e-9;

/// The exported 6-UPS cylinders and pistons move as the model's, at a pose away from home: each
/// leg's bodies turn with the frame its universal joint gives it, F = (n, z_b × n, z_b) with
/// z_b = (n × y)/|n × y| (y the joint's first axis, fixed in the base), so the exported bodies
/// (at home) are carried to the pose by Q = F(x) F(home)ᵀ, the piston also slid along n by the
/// change of length; their angular velocity is taken from central differences of F along the
/// motion (the spin included, with no spin formula: at home it is zero, the joint's axis normal to
/// the leg), the cylinder turning about b_i, the piston with it and sliding at q̇. Their kinetic
/// energies from the exported masses, centres and tensors against the model's groups
/// (`pardyn::lagrange::Part::Group`): the leg bodies' tensors, axial moments included, and their
/// centres, which only the engines of `.ci/run` checked before.
#[test]
fn the_exported_cylinders_and_pistons_move_as_the_model() {
    let dir = tempfile::TempDir::new().unwrap();
    let models =
        [("gough-stewart", Model::preset("gough-stewart").unwrap()), ("skewed", skewed("gough-stewart"))];
    for (name, model) in models {
        let bodies = exported_bodies_of(&model, dir.path());
        let body =
            |n: &str| bodies.iter().find(|b| b.0 == n).cloned().unwrap_or_else(|| panic!("{name}: no {n}"));
        let legs = model.spec().legs.clone().unwrap();
        let home = model.home_pose();
        let x = home + Vector6::new(0.08, -0.06, 0.03, 0.25, -0.2, 0.3);
        let x_dot = Vector6::new(0.11, -0.07, 0.05, 0.9, -0.6, 1.3);
        // a_i at the pose x0 + t ẋ, and b_i.
        let leg = |i: usize, x0: &Vector6<f64>, t: f64| {
            let x = x0 + x_dot * t;
            let (b, p) = (Vector3::from(legs[i].base.unwrap()), Vector3::from(legs[i].platform.unwrap()));
            (Vector3::new(x[0], x[1], x[2]) + rotation(&x) * p - b, b)
        };
        let frame = |i: usize, x0: &Vector6<f64>, t: f64| {
            let n = leg(i, x0, t).0.normalize();
            let y = model.mechanism().joint_axes[i];
            let z = n.cross(&y).normalize();
            nalgebra::Matrix3::from_columns(&[n, z.cross(&n), z])
        };
        let h = 1e-6;
        // The spin's own share of the energies, ½ σ² n·I n per body.
        let (mut cylinders, mut pistons, mut spin) = (0.0, 0.0, 0.0);
        for i in 0..6 {
            let r = frame(i, &x, 0.0);
            let turn = r * frame(i, &home, 0.0).transpose();
            let omega = angular_velocity(&frame(i, &x, -h), &r, &frame(i, &x, h), h);
            let ((a, b), a_home) = (leg(i, &x, 0.0), leg(i, &home, 0.0).0);
            let (n, n_home) = (a.normalize(), a_home.normalize());
            let sigma = omega.dot(&n);
            let q_dot = (leg(i, &x, h).0.norm() - leg(i, &x, -h).0.norm()) / (2.0 * h);
            let slide = a.norm() - a_home.norm();
            let energy = |(_, m, c, inertia): Body, moves: bool| {
                let (shift, rate) = if moves { (slide, q_dot) } else { (0.0, 0.0) };
                let c = b + turn * (c - b) + n * shift;
                let v = omega.cross(&(c - b)) + n * rate;
                0.5 * m * v.norm_squared() + 0.5 * omega.dot(&(turn * inertia * turn.transpose() * omega))
            };
            for (body, moves) in
                [(body(&format!("link{}", i + 1)), false), (body(&format!("piston{}", i + 1)), true)]
            {
                spin += 0.5 * sigma * sigma * n_home.dot(&(body.3 * n_home));
                *(if moves { &mut pistons } else { &mut cylinders }) += energy(body, moves);
            }
        }
        assert!(
            spin > SPIN_SHARE * DIFFERENCED_ROTATION * (cylinders + pistons),
            "{name}: the legs' spin carries {spin} J of {} at this pose",
            cylinders + pistons
        );
        for (group, exported) in [(0, cylinders), (1, pistons)] {
            let ours =
                pardyn::lagrange::energies_of(&model, &x, &x_dot, pardyn::lagrange::Part::Group(group))
                    .unwrap()
                    .kinetic;
            assert!(
                (exported - ours).abs() <= DIFFERENCED_ROTATION * ours,
                "{name}: group {group}'s kinetic energy {exported} exported, {ours} in the model"
            );
        }
    }
}
