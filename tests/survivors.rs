//! Tests for the bugs that once survived the suite (issue 10), each through the public surface
//! where a user would meet it: the leg an error message names, strokes inclusive at both ends,
//! the public RK4 step's order and its agreement with the simulator, and the exported MJCF
//! closing every leg.

use super::common;

use assert_cmd::Command;
use common::*;
use nalgebra::{Matrix3, Vector3, Vector6};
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
fn full_inertia(tag: &str) -> Matrix3<f64> {
    let v: Vec<f64> = attribute(tag, "fullinertia").split_whitespace().map(|s| s.parse().unwrap()).collect();
    Matrix3::new(v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2])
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
type Body = (String, f64, Vector3<f64>, Matrix3<f64>);

/// A joint of an exported body as the MJCF writes it: its name, kind (`hinge`, `slide` or
/// `ball`), axis in the body's frame and `ref`.
struct Joint {
    name: String,
    kind: String,
    axis: Vector3<f64>,
    reference: f64,
}

/// A body of an exported MJCF as written: its parent (earlier in the list), its `pos` and
/// `xyaxes` in the parent's frame, its joints in order, its inertial (mass, centre and tensor in
/// its own frame) and its sites.
struct Node {
    name: String,
    parent: Option<usize>,
    pos: Vector3<f64>,
    turn: Matrix3<f64>,
    joints: Vec<Joint>,
    inertial: Option<(f64, Vector3<f64>, Matrix3<f64>)>,
    sites: Vec<(String, Vector3<f64>)>,
}

/// The body tree of an exported MJCF, read with MuJoCo's defaults (a joint without `type` is a
/// hinge, without `axis` about z, without `ref` at 0).
fn exported_tree(xml: &str) -> Vec<Node> {
    let mut stack: Vec<usize> = Vec::new();
    let mut nodes: Vec<Node> = Vec::new();
    let mut rest = xml;
    while let Some(start) = rest.find('<') {
        let end = start + rest[start..].find('>').unwrap();
        let tag = &rest[start..=end];
        rest = &rest[end + 1..];
        let has = |key: &str| tag.contains(&format!(" {key}=\""));
        let pos = if has("pos") { vector(attribute(tag, "pos")) } else { Vector3::zeros() };
        if tag.starts_with("<body ") {
            let mut turn = Matrix3::identity();
            if has("xyaxes") {
                let v: Vec<f64> =
                    attribute(tag, "xyaxes").split_whitespace().map(|s| s.parse().unwrap()).collect();
                let (x, y) =
                    (Vector3::new(v[0], v[1], v[2]).normalize(), Vector3::new(v[3], v[4], v[5]).normalize());
                turn = Matrix3::from_columns(&[x, y, x.cross(&y)]);
            }
            let name = attribute(tag, "name").to_string();
            let parent = stack.last().copied();
            nodes.push(Node { name, parent, pos, turn, joints: vec![], inertial: None, sites: vec![] });
            stack.push(nodes.len() - 1);
        } else if tag.starts_with("</body") {
            stack.pop();
        } else if let Some(&b) = stack.last() {
            if tag.starts_with("<joint ") {
                assert!(!has("pos"), "a joint away from its body's origin: {tag}");
                nodes[b].joints.push(Joint {
                    name: attribute(tag, "name").to_string(),
                    kind: if has("type") { attribute(tag, "type") } else { "hinge" }.to_string(),
                    axis: if has("axis") { vector(attribute(tag, "axis")).normalize() } else { Vector3::z() },
                    reference: if has("ref") { attribute(tag, "ref").parse().unwrap() } else { 0.0 },
                });
            } else if tag.starts_with("<inertial ") {
                nodes[b].inertial = Some((attribute(tag, "mass").parse().unwrap(), pos, full_inertia(tag)));
            } else if tag.starts_with("<site ") {
                nodes[b].sites.push((attribute(tag, "name").to_string(), pos));
            }
        }
    }
    nodes
}

/// Joint coordinates of an exported tree: hinge and slide values (MuJoCo's qpos, so `ref` is no
/// motion) and ball joints' rotations; a joint not named is at its `ref`.
#[derive(Clone, Default)]
struct Coordinates {
    scalar: std::collections::HashMap<String, f64>,
    ball: std::collections::HashMap<String, Matrix3<f64>>,
}

/// A body's frame in {B}: its origin and rotation.
type Frame = (Vector3<f64>, Matrix3<f64>);

/// Every body's frame in {B} (origin, rotation) at the coordinates `at`, as MuJoCo's forward
/// kinematics places them: a body at its parent's frame moved by `pos` and turned by `xyaxes`,
/// then its joints applied in order, each in the frame the ones before it left (a hinge turns it
/// about its axis by q − ref, a slide moves it along its axis by q − ref, a ball turns it).
fn placed(tree: &[Node], at: &Coordinates) -> Vec<Frame> {
    let mut frames: Vec<Frame> = Vec::with_capacity(tree.len());
    for node in tree {
        let (o, r) = node.parent.map_or((Vector3::zeros(), Matrix3::identity()), |p| frames[p]);
        let (mut o, mut r) = (o + r * node.pos, r * node.turn);
        for j in &node.joints {
            let q = at.scalar.get(&j.name).map_or(0.0, |q| q - j.reference);
            match j.kind.as_str() {
                "hinge" => {
                    r *= nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(j.axis), q)
                }
                "slide" => o += r * j.axis * q,
                "ball" => r *= at.ball.get(&j.name).copied().unwrap_or_else(Matrix3::identity),
                kind => panic!("joint {} of kind {kind}", j.name),
            }
        }
        frames.push((o, r));
    }
    frames
}

/// Every `<inertial>` of an exported MJCF in {B} at home (every joint at its `ref`): (mass, centre
/// of mass, inertia tensor about it).
fn exported_bodies(xml: &str) -> Vec<Body> {
    let tree = exported_tree(xml);
    let frames = placed(&tree, &Coordinates::default());
    tree.iter()
        .zip(&frames)
        .filter_map(|(node, (o, r))| {
            let (mass, c, inertia) = node.inertial?;
            Some((node.name.clone(), mass, o + r * c, r * inertia * r.transpose()))
        })
        .collect()
}

/// [`exported_bodies`] of `model`'s MJCF, written by `pardyn export-mjcf` from its file in `dir`.
fn exported_bodies_of(model: &Model, dir: &std::path::Path) -> Vec<Body> {
    exported_bodies(&exported_mjcf(model, dir))
}

/// `pardyn export-mjcf` of `model`, from its file written in `dir`.
fn exported_mjcf(model: &Model, dir: &std::path::Path) -> String {
    let file = dir.join("m.toml");
    std::fs::write(&file, model.spec().to_toml()).unwrap();
    let out = pardyn().args(["export-mjcf", "--model", file.to_str().unwrap()]).assert().success();
    String::from_utf8(out.get_output().stdout.clone()).unwrap()
}

/// ᴮR_P = R_z(ψ) R_y(θ) R_x(φ) of a pose, from nalgebra's axis rotations.
fn rotation(x: &Vector6<f64>) -> Matrix3<f64> {
    (nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), x[3])
        * nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), x[4])
        * nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), x[5]))
    .into_inner()
}

/// The angular velocity of a frame R(t) from its values at −h, 0 and h: vee((R(h) − R(−h))/(2h) R(0)ᵀ).
fn angular_velocity(before: &Matrix3<f64>, now: &Matrix3<f64>, after: &Matrix3<f64>, h: f64) -> Vector3<f64> {
    vee(&((after - before) / (2.0 * h) * now.transpose()))
}

/// The vector ω of a skew-symmetric Ṙ Rᵀ = [ω]×.
fn vee(w: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)])
}

/// d/dt at 0 of a quantity from its values at −2h, −h, h and 2h, by the five-point stencil.
fn five_point<const R: usize, const C: usize>(
    [far_before, before, after, far_after]: [nalgebra::SMatrix<f64, R, C>; 4],
    h: f64,
) -> nalgebra::SMatrix<f64, R, C> {
    (far_before - before * 8.0 + after * 8.0 - far_after) / (12.0 * h)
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

/// The coordinates that put the exported tree at the platform pose `x`, each leg closed by
/// Gauss–Newton on its own joints from `start`: the platform's slides at P's coordinates and its
/// ball at R(home)ᵀ R(x) (the platform body is turned to home's orientation); each leg's hinges and
/// slides, from the base to the body of its end site `e{i}`, moved until that site is at the
/// platform's site `s{i}`, a ball joint of that body aimed at it by the least rotation (the spin
/// it leaves free carries nothing in the model). Returns the coordinates and the worst gap (m).
fn closing(tree: &[Node], x: &Vector6<f64>, home: &Vector6<f64>, start: &Coordinates) -> (Coordinates, f64) {
    let mut at = start.clone();
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        at.scalar.insert(format!("platform_{axis}"), x[k]);
    }
    at.ball.insert("platform_rotation".into(), rotation(home).transpose() * rotation(x));
    let index = |name: &str| tree.iter().position(|n| n.name == name).unwrap_or_else(|| panic!("no {name}"));
    let site = |node: usize, name: &str| tree[node].sites.iter().find(|s| s.0 == name).map(|s| s.1);
    let platform = index("platform");
    let mut worst: f64 = 0.0;
    for i in 1..=6 {
        let end = (0..tree.len()).find(|&b| site(b, &format!("e{i}")).is_some()).expect("an end site");
        let e = site(end, &format!("e{i}")).unwrap();
        let mut chain = vec![end];
        while let Some(p) = tree[*chain.last().unwrap()].parent {
            chain.push(p);
        }
        let joints: Vec<&Joint> = chain.iter().rev().flat_map(|&b| &tree[b].joints).collect();
        let scalars: Vec<String> =
            joints.iter().filter(|j| j.kind != "ball").map(|j| j.name.clone()).collect();
        let ball = joints.iter().find(|j| j.kind == "ball").map(|j| j.name.clone());
        let gap = |at: &mut Coordinates| {
            let frames = placed(tree, at);
            let target = frames[platform].0 + frames[platform].1 * site(platform, &format!("s{i}")).unwrap();
            if let Some(ball) = &ball {
                // The ball is the end body's only joint: its frame before the ball is the body's
                // frame at the identity.
                assert_eq!(tree[end].joints.len(), 1, "leg {i}: a ball among other joints");
                at.ball.insert(ball.clone(), Matrix3::identity());
                let (o, r) = placed(tree, at)[end];
                let aim = nalgebra::Rotation3::rotation_between(&e, &(r.transpose() * (target - o))).unwrap();
                at.ball.insert(ball.clone(), aim.into_inner());
            }
            let (o, r) = placed(tree, at)[end];
            target - (o + r * e)
        };
        for _ in 0..60 {
            let r = gap(&mut at);
            let jacobian = nalgebra::DMatrix::from_fn(3, scalars.len(), |row, col| {
                let (mut plus, mut minus) = (at.clone(), at.clone());
                *plus.scalar.entry(scalars[col].clone()).or_insert(reference(&joints, &scalars[col])) += 1e-7;
                *minus.scalar.entry(scalars[col].clone()).or_insert(reference(&joints, &scalars[col])) -=
                    1e-7;
                (gap(&mut minus) - gap(&mut plus))[row] / 2e-7
            });
            let step =
                jacobian.svd(true, true).solve(&nalgebra::DVector::from_column_slice(r.as_slice()), 1e-12);
            for (name, s) in scalars.iter().zip(step.unwrap().iter()) {
                *at.scalar.entry(name.clone()).or_insert(reference(&joints, name)) += s;
            }
        }
        worst = worst.max(gap(&mut at).norm());
    }
    (at, worst)
}

/// The `ref` of the joint `name` among `joints`.
fn reference(joints: &[&Joint], name: &str) -> f64 {
    joints.iter().find(|j| j.name == name).unwrap().reference
}

/// The five-point stencil over the closed coordinates with this step: truncation O(h⁴) and the
/// solutions' rounding (1e-16 m) over 12h; the energies measured to 7.7e-11 of their size at
/// worst (central differences, O(h²), left 2e-8 on the small servo hexapod's cranks and links).
const CLOSING_STEP: f64 = 1e-5;
const DIFFERENCED_CLOSING: f64 = 1e-9;

/// An exported actuated joint's coordinate, once its leg is closed at a pose, against the model's
/// inverse kinematics: the leg closed to 1e-13 m through joints of lever about 1, and the joints'
/// `ref` written in shortest round-trip form.
const MJCF_JOINT: f64 = 1e-10;

/// The exported tree moves as the model, on every type at a pose away from home, each leg closed
/// through its own exported joints (hinges, slides, balls and their axes, in MuJoCo's order of
/// application) by [`closing`], with no formula of the model's: every actuated joint `q{i}` at the
/// model's inverse kinematics q_i(x) (the rail's, the crank's axis and their `ref`), and the bodies'
/// kinetic energies — from the exported masses, centres and tensors moved by the exported frames,
/// velocities and ω by central differences of the closed coordinates along a twist — against the
/// model's body groups (`pardyn::lagrange::Part`): sliders and cranks, links (or cylinders) and
/// pistons, the platform. On the thick models (axial moments near their bound, so the legs' spin
/// carries much of the energy: its share asserted), the 6-UPS with its joints' axes turned 35°,
/// both elbows of the 6-RUS (ball links and universal lower joints) and of the 6-PUS on inclined
/// rails: an axis, a joint's order, a hinge's `ref`, a leg body's centre or tensor exported wrong
/// moves one of them.
#[test]
fn the_exported_tree_moves_as_the_model() {
    let dir = tempfile::TempDir::new().unwrap();
    let mut models = spinning();
    models.push(("skewed servo hexapod, ball links", skewed("servo-hexapod")));
    models.extend(branched());
    for (name, model) in models {
        let tree = exported_tree(&exported_mjcf(&model, dir.path()));
        let home = model.home_pose();
        let size = model.mechanism().characteristic_length;
        let x = home + Vector6::new(0.1 * size, -0.08 * size, 0.05 * size, 0.12, -0.1, 0.15);
        let x_dot = Vector6::new(0.11 * size, -0.07 * size, 0.05 * size, 0.9, -0.6, 1.3);
        let q = inverse_kinematics(&model, &x).unwrap_or_else(|e| panic!("{name}: {e}"));
        let (at, gap) = closing(&tree, &x, &home, &Coordinates::default());
        assert!(gap <= MJCF_CLOSURE, "{name}: a leg is open by {gap:e} m at {x}");
        for i in 0..6 {
            let exported = at.scalar[&format!("q{}", i + 1)];
            assert!(
                (exported - q[i]).abs() <= MJCF_JOINT,
                "{name}: leg {}'s actuated joint at {exported}, the model's q = {}",
                i + 1,
                q[i]
            );
        }
        let frames = |t: f64| placed(&tree, &closing(&tree, &(x + x_dot * t), &home, &at).0);
        let h = CLOSING_STEP;
        let (far_before, before, now, after, far_after) =
            (frames(-2.0 * h), frames(-h), frames(0.0), frames(h), frames(2.0 * h));
        let around = |b: usize| [far_before[b], before[b], after[b], far_after[b]];
        // Kinetic energies by the model's groups (the type's group of each body name) and the
        // spin's share: what the ω along the leg body's own axis carries.
        let groups = |body: &str| -> Vec<pardyn::lagrange::Part> {
            use pardyn::lagrange::Part::*;
            let ups = tree.iter().any(|n| n.name.starts_with("piston"));
            match body.trim_end_matches(char::is_numeric) {
                "platform" => vec![Platform],
                "actuator" | "crank" => vec![Group(0)],
                "link" if ups => vec![Group(0)],
                "link" => vec![Group(1), Group(2)],
                "piston" => vec![Group(1)],
                other => panic!("{name}: a body {other}"),
            }
        };
        let mut energies: Vec<(Vec<pardyn::lagrange::Part>, f64)> = Vec::new();
        let (mut spin, mut legs) = (0.0, 0.0);
        let platform = tree.iter().position(|n| n.name == "platform").unwrap();
        for (b, node) in tree.iter().enumerate() {
            let Some((mass, c, inertia)) = node.inertial else { continue };
            let v = five_point(around(b).map(|(o, r)| o + r * c), h);
            let omega = vee(&(five_point(around(b).map(|(_, r)| r), h) * now[b].1.transpose()));
            let r = now[b].1;
            let energy = |w: Vector3<f64>| {
                0.5 * mass * v.norm_squared() + 0.5 * w.dot(&(r * inertia * r.transpose() * w))
            };
            let mut kinetic = energy(omega);
            if node.name != "platform"
                && !node.name.starts_with("crank")
                && !node.name.starts_with("actuator")
            {
                // The leg body's axis: from its universal (or ball) joint's centre to the
                // platform's joint.
                let leg = node.name.trim_start_matches(char::is_alphabetic);
                let link = tree.iter().position(|n| n.name == format!("link{leg}")).unwrap();
                let s = tree[platform].sites.iter().find(|s| s.0 == format!("s{leg}")).unwrap().1;
                let n = (now[platform].0 + now[platform].1 * s - now[link].0).normalize();
                let spinless = energy(omega - n * omega.dot(&n));
                if node.joints.iter().any(|j| j.kind == "ball") {
                    // A ball-jointed link's spin is free: the aim gives it one, the model none.
                    kinetic = spinless;
                }
                spin += kinetic - spinless;
                legs += kinetic;
            }
            let parts = groups(&node.name);
            match energies.iter_mut().find(|(p, _)| *p == parts) {
                Some(e) => e.1 += kinetic,
                None => energies.push((parts, kinetic)),
            }
        }
        // Where the leg bodies hang on universal joints (hinges `u{i}a`, `u{i}b`), the spin they
        // give must be seen.
        if tree.iter().any(|n| n.joints.iter().any(|j| j.name == "u1a")) {
            assert!(
                spin > SPIN_SHARE * DIFFERENCED_CLOSING * legs,
                "{name}: the legs' spin carries {spin} J of {legs} at this pose"
            );
        }
        for (parts, exported) in energies {
            let ours: f64 = parts
                .iter()
                .map(|&p| pardyn::lagrange::energies_of(&model, &x, &x_dot, p).unwrap().kinetic)
                .sum();
            assert!(
                (exported - ours).abs() <= DIFFERENCED_CLOSING * ours,
                "{name}: {parts:?}'s kinetic energy {exported} exported, {ours} in the model"
            );
        }
    }
}

/// The kinematics a caller hands a controller serve only at the pose they were formed at: every
/// controller, given the measured pose's kinematics, the reference's, or another pose's, commands
/// exactly what it commands with none (a law that used them at any pose took the feedforward at
/// the measured pose and the feedback at the reference's).
#[test]
fn a_controller_uses_the_kinematics_it_is_given_only_at_their_pose() {
    /// The same law on the same pose's kinematics, formed by the caller or by the law: equal up to
    /// the order of rounding.
    const SAME_FORCES: f64 = 1e-12;
    use pardyn::kinematics::PoseKinematics;
    use pardyn::simulate::{ControllerKind, Gains, Measurement, build_controller};
    use pardyn::trajectory::Sample;
    for name in ["rcid", "gough-stewart", "servo-hexapod"] {
        let model = Model::preset(name).unwrap();
        let states = pardyn::effort::sample_states(&model, 3);
        let (x, x_dot, _) = states[0];
        let (x_ref, x_dot_ref, x_ddot_ref) = states[1];
        let other = states[2].0;
        let state = State { x, x_dot };
        let reference = Sample { x: x_ref, x_dot: x_dot_ref, x_ddot: x_ddot_ref };
        let wrench = Vector6::new(3.0, -2.0, 5.0, 0.1, -0.2, 0.05) * 0.01;
        let kinematics: Vec<PoseKinematics<f64>> =
            [x, x_ref, other].iter().map(|p| PoseKinematics::new(&model, p).unwrap()).collect();
        for kind in ControllerKind::ALL {
            let mut c = build_controller(&model, kind, &Gains::default()).unwrap();
            let m = |k| Measurement {
                t: 0.1,
                state: &state,
                reference: &reference,
                wrench: &wrench,
                kinematics: k,
            };
            let plain = c.control(&m(None)).unwrap();
            for (which, pk) in ["measured", "reference", "another"].iter().zip(&kinematics) {
                let with = c.control(&m(Some(pk))).unwrap();
                assert!(
                    (with - plain).amax() <= SAME_FORCES * plain.amax(),
                    "{name}, {}, the {which} pose's kinematics: {with} against {plain}",
                    kind.name()
                );
            }
        }
    }
}
