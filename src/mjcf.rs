//! MJCF export: the model as a MuJoCo scene, for cross-checks and for users who move to MuJoCo.
//!
//! Every type has the same skeleton, named so that a script can set any state: the platform
//! `platform` on a free joint, with the sites `s{i}` at its joint centres; per leg the actuated
//! joint `q{i}` (its `ref` is the home value, so MuJoCo's joint coordinate *is* q_i) driven by the
//! motor `tau{i}` (gear 1: a control value is τ_i in N or N·m); a universal joint (two hinges
//! `u{i}a`, `u{i}b` through its centre: the first about the joint's first axis y0_i, fixed in the
//! body below, the second about z0_i = x0_i × y0_i, fixed in the leg body, `family-model.md`
//! "Leg spin") on the body `link{i}`, or, for a 6-RUS link with ball joints at both ends and an
//! axial moment, a ball joint `u{i}`; and the spherical joint closed by the `connect` equality
//! `sph{i}` between the site `e{i}` at the end of the leg and the platform. Every body carries its
//! true inertia, the legs' axial moments included. The reference configuration (qpos0) is the home pose, assembled. The leg type is
//! in the custom text `pardyn_type`.
//! - 6-PUS: `actuator{i}` slides along d_i (`q{i}`) carrying the slider's point mass; `link{i}`
//!   carries the link.
//! - 6-RUS: `crank{i}` turns about k_i at b_i (`q{i}`, a hinge) with the crank's mass at e_c along
//!   it and the moment of inertia J about the axis; `link{i}` hangs at the crank end.
//! - 6-UPS: `link{i}` is the cylinder, on the universal joint at b_i; `piston{i}` slides in it
//!   along the leg (`q{i}`).
//!
//! The drives' rotors ([`crate::drive`]): each actuated joint's `armature` is its reflected rotor
//! inertia r² J_m.
//!
//! Actuator friction ([`crate::friction`]): the viscous term is the joint's `damping`, the offset
//! an affine bias of the actuator (a `general` actuator, force = control − offset), and the
//! Coulomb term MuJoCo's `frictionloss`, its dry friction, which is a constraint rather than
//! pardyn's tanh: the two agree only where |q̇| is well above the velocity scale. The `[limits]`
//! force rating is the actuator's `ctrlrange` (the control is τ_i); MuJoCo has no actuator speed
//! limit, so the speed rating is not exported.
//!
//! Differences from pardyn's model: MuJoCo's equality constraints are soft (set here as stiff as
//! MuJoCo allows: `solimp` 0.9999 is its largest impedance, `solref` time constant 2 ms), so its
//! accelerations differ from the exact ones by the constraint regularization (about 1e-4 of the
//! constraint forces: at rest under the exact static forces the RCID's platform accelerates at
//! 1.4e-4 g). The universal joints make the links (or legs) spin about their axes as
//! `leg_spin = "exact"` has them; a model with `leg_spin = "none"` (the paper's eq. 64) leaves that
//! spin out, and differs from the export by it.

use nalgebra::{Matrix3, Vector3};

use crate::kinematics::PoseKinematics;
use crate::legs::{LegPose, Legs, Link};
use crate::model::Model;
use crate::number::shortest;

fn v3(v: &Vector3<f64>) -> String {
    format!("{} {} {}", shortest(v.x), shortest(v.y), shortest(v.z))
}

/// `fullinertia` of a symmetric tensor: I_xx I_yy I_zz I_xy I_xz I_yz.
fn full(i: &Matrix3<f64>) -> String {
    [i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]].map(shortest).join(" ")
}

/// The inertia of an axisymmetric body with axis `d`: I_xx d dᵀ + I⊥ (𝟙 − d dᵀ).
fn axisymmetric(d: &Vector3<f64>, axial: f64, perp: f64) -> Matrix3<f64> {
    Matrix3::identity() * perp + d * d.transpose() * (axial - perp)
}

/// A body's inertial element (a tiny isotropic inertia where the body is a point mass).
fn inertial(pos: &Vector3<f64>, mass: f64, inertia: &Matrix3<f64>) -> String {
    format!("<inertial pos=\"{}\" mass=\"{}\" fullinertia=\"{}\"/>", v3(pos), shortest(mass), full(inertia))
}

/// The two hinges of a universal joint at the body origin, for a leg along `d0` (unit) at home
/// whose joint's first axis is `y0` (unit, normal to `d0`, [`crate::legs::Mechanism::joint_axes`]):
/// `u{n}a` about y0, fixed in the parent, then `u{n}b` about z0 = d0 × y0, fixed in the leg body
/// (MuJoCo applies a body's joints in order, each turning the ones after it), so that at the
/// joint angles θ1, θ2 the leg body turns as `family-model.md` ("Leg spin") defines.
fn universal(n: usize, d0: &Vector3<f64>, y0: &Vector3<f64>, indent: &str) -> String {
    let z0 = d0.cross(y0);
    format!(
        "{indent}<joint name=\"u{n}a\" type=\"hinge\" axis=\"{}\"/>\n{indent}<joint name=\"u{n}b\" type=\"hinge\" axis=\"{}\"/>\n",
        v3(y0),
        v3(&z0)
    )
}

/// The joint at a link's lower end: a universal joint about `y0`, or a ball joint `u{n}` (a 6-RUS
/// link with ball joints at both ends, whose spin is free).
#[derive(Debug, Clone, Copy)]
enum LowerEnd {
    Universal(Vector3<f64>),
    Ball,
}

/// The body `link{n}` of a 6-PUS or 6-RUS leg: its lower joint, link inertia, geom, end site.
fn link_body(
    n: usize,
    lp: &LegPose<f64>,
    link: &Link,
    pos: &Vector3<f64>,
    lower: LowerEnd,
    indent: &str,
) -> String {
    let d0 = lp.a / link.length;
    let mut out = format!("{indent}<body name=\"link{n}\" pos=\"{}\">\n", v3(pos));
    let inner = format!("{indent}  ");
    out += &match lower {
        LowerEnd::Universal(y0) => universal(n, &d0, &y0, &inner),
        LowerEnd::Ball => format!("{inner}<joint name=\"u{n}\" type=\"ball\"/>\n"),
    };
    out += &format!(
        "{inner}{}\n",
        inertial(
            &(d0 * (link.length - link.com_offset)),
            link.mass,
            &axisymmetric(&d0, link.inertia_axial, link.inertia_perp)
        )
    );
    out += &format!(
        "{inner}<geom type=\"capsule\" fromto=\"0 0 0 {}\" size=\"{}\" mass=\"0\"/>\n",
        v3(&lp.a),
        shortest(link.length * 0.03)
    );
    out += &format!(
        "{inner}<site name=\"e{n}\" pos=\"{}\" size=\"{}\"/>\n",
        v3(&lp.a),
        shortest(link.length * 0.02)
    );
    out += &format!("{indent}</body>\n");
    out
}

/// The MJCF document of `model`.
pub fn to_mjcf(model: &Model) -> String {
    let pk = PoseKinematics::new(model, &model.home_pose())
        .expect("the home pose of a validated model is regular");
    let g = model.gravity();
    let home = model.home_pose();
    let kind = model.kind().name();
    let ell = model.mechanism().characteristic_length;
    let mut out = String::new();
    out += &format!("<!-- pardyn export-mjcf: a {kind} parallel manipulator (SI units). -->\n");
    out += "<mujoco model=\"pardyn\">\n  <compiler angle=\"radian\" autolimits=\"true\"/>\n";
    out += &format!(
        "  <option gravity=\"{}\" timestep=\"0.0005\" integrator=\"RK4\">\n    <flag contact=\"disable\"/>\n  </option>\n",
        v3(&g)
    );
    out += &format!("  <custom>\n    <text name=\"pardyn_type\" data=\"{kind}\"/>\n  </custom>\n");
    out += "  <default>\n    <equality solref=\"0.002 1\" solimp=\"0.9999 0.9999 0.001\"/>\n  </default>\n";
    // Everything hangs from one static root body, `base`: Pinocchio's importer reads the first
    // body of <worldbody> only. The platform's free motion is three slides along x_B, y_B, z_B
    // (their coordinates are P's position in {B}: `ref` is home's) and a ball joint (its
    // quaternion is the rotation from home's orientation, its rate ω in {P}): the same
    // coordinates as a free joint, which MuJoCo allows only in children of the world body.
    let header = std::mem::take(&mut out);
    let r = pk.b_r_p;
    out += &format!(
        "    <body name=\"platform\" pos=\"{}\" xyaxes=\"{} {}\">\n",
        v3(&Vector3::new(home[0], home[1], home[2])),
        v3(&r.column(0).into_owned()),
        v3(&r.column(1).into_owned())
    );
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        let mut a = Vector3::zeros();
        a[k] = 1.0;
        // The slide axes are in the body's frame; with a rotated home they are turned back to {B}.
        out += &format!(
            "      <joint name=\"platform_{axis}\" type=\"slide\" axis=\"{}\" ref=\"{}\"/>\n",
            v3(&(r.transpose() * a)),
            shortest(home[k])
        );
    }
    out += "      <joint name=\"platform_rotation\" type=\"ball\"/>\n";
    let p = model.platform();
    out += &format!("      {}\n", inertial(&p.com, p.mass, &p.inertia));
    for i in 0..6 {
        out += &format!(
            "      <site name=\"s{}\" pos=\"{}\" size=\"{}\"/>\n",
            i + 1,
            v3(&model.platform_point(i)),
            shortest(ell * 0.04)
        );
    }
    out += &format!(
        "      <geom type=\"cylinder\" size=\"{} {}\" mass=\"0\" rgba=\"0.3 0.5 0.8 0.6\"/>\n    </body>\n",
        shortest(ell * 1.1),
        shortest(ell * 0.1)
    );
    let point = Matrix3::identity() * 1e-9;
    let mut end_body = Vec::with_capacity(6);
    match &model.mechanism().legs {
        Legs::Pus(legs) => {
            for (i, leg) in legs.iter().enumerate() {
                let (n, lp) = (i + 1, &pk.legs[i]);
                out += &format!("    <body name=\"actuator{n}\" pos=\"{}\">\n", v3(&lp.u));
                out += &joint(n, "slide", &leg.rail, lp.q, leg.stroke, model);
                out += &format!("      {}\n", inertial(&Vector3::zeros(), leg.slider_mass, &point));
                let lower = LowerEnd::Universal(model.mechanism().joint_axes[i]);
                out += &link_body(n, lp, &leg.link, &Vector3::zeros(), lower, "      ");
                out += "    </body>\n";
                end_body.push(format!("link{n}"));
            }
        }
        Legs::Rus(legs) => {
            let ball_links = model.spec().mechanism.as_ref().and_then(|m| m.rus_lower_joint)
                != Some(crate::model::RusLowerJoint::Universal);
            for (i, leg) in legs.iter().enumerate() {
                let (n, lp) = (i + 1, &pk.legs[i]);
                let rho = lp.u - leg.base;
                out += &format!("    <body name=\"crank{n}\" pos=\"{}\">\n", v3(&leg.base));
                out += &joint(n, "hinge", &leg.axis, lp.q, leg.stroke, model);
                // J about the axis = I_c + m e_c² with an isotropic I_c about the centre of mass
                // (only the axial moment acts: the crank turns about a fixed axis).
                let e_c = leg.crank_com_offset;
                let i_c = (leg.crank_inertia - leg.crank_mass * e_c * e_c).max(1e-12);
                let com = rho * (e_c / leg.crank_length);
                out += &format!(
                    "      {}\n",
                    inertial(&com, leg.crank_mass.max(1e-9), &(Matrix3::identity() * i_c))
                );
                out += &format!(
                    "      <geom type=\"capsule\" fromto=\"0 0 0 {}\" size=\"{}\" mass=\"0\"/>\n",
                    v3(&rho),
                    shortest(leg.crank_length * 0.1)
                );
                // Ball joints at both ends leave the link's spin free: a ball joint where the link
                // has an axial moment to carry it (a universal joint would drive the spin), two
                // hinges where it has none (the spin then carries nothing, and the joint stays
                // regular).
                let lower = if ball_links && leg.link.inertia_axial > 0.0 {
                    LowerEnd::Ball
                } else {
                    LowerEnd::Universal(model.mechanism().joint_axes[i])
                };
                out += &link_body(n, lp, &leg.link, &rho, lower, "      ");
                out += "    </body>\n";
                end_body.push(format!("link{n}"));
            }
        }
        Legs::Ups(legs) => {
            for (i, leg) in legs.iter().enumerate() {
                let (n, lp) = (i + 1, &pk.legs[i]);
                let d0 = lp.w;
                let (c, pi) = (&leg.cylinder, &leg.piston);
                out += &format!("    <body name=\"link{n}\" pos=\"{}\">\n", v3(&leg.base));
                out += &universal(n, &d0, &model.mechanism().joint_axes[i], "      ");
                out += &format!(
                    "      {}\n",
                    inertial(
                        &(d0 * c.com_offset),
                        c.mass,
                        &axisymmetric(&d0, c.inertia_axial, c.inertia_perp)
                    )
                );
                out += &format!(
                    "      <geom type=\"capsule\" fromto=\"0 0 0 {}\" size=\"{}\" mass=\"0\"/>\n",
                    v3(&(d0 * leg.stroke[0] * 0.6)),
                    shortest(ell * 0.05)
                );
                out += &format!("      <body name=\"piston{n}\" pos=\"0 0 0\">\n");
                out += &joint(n, "slide", &d0, lp.q, leg.stroke, model)
                    .replace("      <joint", "        <joint");
                out += &format!(
                    "        {}\n",
                    inertial(
                        &(d0 * (lp.q - pi.com_offset)),
                        pi.mass,
                        &axisymmetric(&d0, pi.inertia_axial, pi.inertia_perp)
                    )
                );
                out += &format!(
                    "        <geom type=\"capsule\" fromto=\"{} {}\" size=\"{}\" mass=\"0\"/>\n",
                    v3(&(d0 * (lp.q * 0.5))),
                    v3(&lp.a),
                    shortest(ell * 0.03)
                );
                out += &format!(
                    "        <site name=\"e{n}\" pos=\"{}\" size=\"{}\"/>\n",
                    v3(&lp.a),
                    shortest(ell * 0.04)
                );
                out += "      </body>\n    </body>\n";
                end_body.push(format!("piston{n}"));
            }
        }
    }
    let bodies = std::mem::replace(&mut out, header);
    out += "  <worldbody>\n    <body name=\"base\">\n";
    for line in bodies.lines() {
        out += &format!("  {line}\n");
    }
    out += "    </body>\n  </worldbody>\n  <equality>\n";
    for (i, body) in end_body.iter().enumerate() {
        // The anchor is the end site, a_i in the end body's frame (aligned with {B} at home).
        let anchor = pk.legs[i].a;
        out += &format!(
            "    <connect name=\"sph{n}\" body1=\"{body}\" body2=\"platform\" anchor=\"{}\"/>\n",
            v3(&anchor),
            n = i + 1
        );
    }
    out += "  </equality>\n  <actuator>\n";
    for i in 0..6 {
        let n = i + 1;
        // The force rating bounds the control, which is τ_i.
        let range = model.ratings().force.map_or(String::new(), |f| {
            format!(" ctrllimited=\"true\" ctrlrange=\"{} {}\"", shortest(-f[i]), shortest(f[i]))
        });
        match model.friction().map(|f| f.offset[i]).filter(|&o| o != 0.0) {
            // The offset is a constant the actuator spends: the force on the joint is ctrl − offset.
            Some(offset) => {
                out += &format!(
                    "    <general name=\"tau{n}\" joint=\"q{n}\" gear=\"1\" biastype=\"affine\" biasprm=\"{} 0 0\"{range}/>\n",
                    shortest(-offset)
                )
            }
            None => out += &format!("    <motor name=\"tau{n}\" joint=\"q{n}\" gear=\"1\"{range}/>\n"),
        }
    }
    out += "  </actuator>\n</mujoco>\n";
    out
}

/// The actuated joint `q{n}` with its home value as `ref` (so that MuJoCo's coordinate is q_i),
/// the actuator's friction (`damping` is the viscous term exactly; `frictionloss` is MuJoCo's
/// dry friction, a constraint bounded by the Coulomb force rather than pardyn's tanh) and the
/// drive's reflected rotor inertia r² J_m as `armature`.
fn joint(
    n: usize,
    kind: &str,
    axis: &Vector3<f64>,
    q0: f64,
    [qmin, qmax]: [f64; 2],
    model: &Model,
) -> String {
    let mut attrs = model.friction().map_or(String::new(), |f| {
        let mut attrs = String::new();
        if f.viscous[n - 1] != 0.0 {
            attrs += &format!(" damping=\"{}\"", shortest(f.viscous[n - 1]));
        }
        if f.coulomb[n - 1] != 0.0 {
            attrs += &format!(" frictionloss=\"{}\"", shortest(f.coulomb[n - 1]));
        }
        attrs
    });
    if let Some(j) = model.drive().map(|d| d.reflected_inertia(n - 1)).filter(|&j| j != 0.0) {
        attrs += &format!(" armature=\"{}\"", shortest(j));
    }
    format!(
        "      <joint name=\"q{n}\" type=\"{kind}\" axis=\"{}\" ref=\"{}\" range=\"{} {}\" limited=\"false\"{attrs}/>\n",
        v3(axis),
        shortest(q0),
        shortest(qmin),
        shortest(qmax)
    )
}
