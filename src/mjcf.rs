//! MJCF export: the model as a MuJoCo scene, for cross-checks and for users who move to MuJoCo.
//!
//! Layout (6-PUS): on the base, six bodies `actuator{i}` on slide joints along the rails d_i driven by force
//! actuators (gear 1: a control value is τ_i in N); on each, a body `link{i}` on a universal joint
//! (two hinges through the joint centre u_i) carrying the link's mass, centre of mass (b_cm from
//! the spherical joint) and inertia; the platform `platform` on a free joint; the six spherical
//! joints closed by `connect` equality constraints between the end of each link and the platform
//! site `s{i}`. The reference configuration (qpos0) is the home pose, assembled.
//!
//! Differences from pardyn's model: MuJoCo's equality constraints are soft (set here as stiff as
//! MuJoCo allows: `solimp` 0.9999 is its largest impedance, `solref` time constant 2 ms), so its
//! accelerations differ from the exact ones by the constraint regularization (about 1e-4 of the
//! constraint forces: at rest under the exact static forces the platform accelerates at 1.4e-4 g);
//! and the universal joint lets the link spin
//! slightly about its own axis as the joint angles change, where the paper's link model (eq. 64)
//! gives it no spin at all. The universal joint's first hinge is horizontal and perpendicular to
//! the link at home, the second perpendicular to the first and to the link.

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::kinematics::PoseKinematics;
use crate::legs::Legs;
use crate::model::Model;
use crate::number::shortest;

fn v3(v: &Vector3<f64>) -> String {
    format!("{} {} {}", shortest(v.x), shortest(v.y), shortest(v.z))
}

/// `fullinertia` of a symmetric tensor: I_xx I_yy I_zz I_xy I_xz I_yz.
fn full(i: &Matrix3<f64>) -> String {
    [i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]].map(shortest).join(" ")
}

/// The MJCF document of `model` (6-PUS; the other types are refused with an error naming them).
pub fn to_mjcf(model: &Model) -> Result<String> {
    let Legs::Pus(legs) = &model.mechanism().legs else {
        return Err(Error::Unsupported {
            what: "export-mjcf",
            supported: "6-PUS",
            kind: model.kind().name(),
        });
    };
    let pk = PoseKinematics::new(model, &model.home_pose())
        .expect("the home pose of a validated model is regular");
    let g = model.gravity();
    let home = model.home_pose();
    let mut out = String::new();
    out += "<!-- pardyn export-mjcf: a 6-PUS parallel manipulator (SI units). -->\n";
    out += "<mujoco model=\"pardyn\">\n  <compiler angle=\"radian\" autolimits=\"true\"/>\n";
    out += &format!(
        "  <option gravity=\"{}\" timestep=\"0.0005\" integrator=\"RK4\">\n    <flag contact=\"disable\"/>\n  </option>\n",
        v3(&g)
    );
    out += "  <default>\n    <equality solref=\"0.002 1\" solimp=\"0.9999 0.9999 0.001\"/>\n  </default>\n";
    out += "  <worldbody>\n";
    let r = pk.b_r_p;
    out += &format!(
        "    <body name=\"platform\" pos=\"{}\" xyaxes=\"{} {}\">\n      <freejoint name=\"platform\"/>\n",
        v3(&Vector3::new(home[0], home[1], home[2])),
        v3(&r.column(0).into_owned()),
        v3(&r.column(1).into_owned())
    );
    let p = model.platform();
    out += &format!(
        "      <inertial pos=\"{}\" mass=\"{}\" fullinertia=\"{}\"/>\n",
        v3(&p.com),
        shortest(p.mass),
        full(&p.inertia)
    );
    for i in 0..6 {
        out += &format!(
            "      <site name=\"s{}\" pos=\"{}\" size=\"0.002\"/>\n",
            i + 1,
            v3(&model.platform_point(i))
        );
    }
    let extent = model.mechanism().characteristic_length;
    out += &format!(
        "      <geom type=\"cylinder\" size=\"{} {}\" mass=\"0\" rgba=\"0.3 0.5 0.8 0.6\"/>\n    </body>\n",
        shortest(extent * 1.1),
        shortest(extent * 0.1)
    );
    for (i, leg) in legs.iter().enumerate() {
        let lp = &pk.legs[i];
        let big_l = leg.link.length;
        let d0 = lp.a / big_l;
        // Hinge 1: normal to the link and to the rail at home (horizontal for a vertical rail);
        // hinge 2 = d0 × hinge 1.
        let h1 = leg.rail.cross(&d0);
        let h1 = if h1.norm() > 1e-9 { h1.normalize() } else { d0.cross(&Vector3::x()).normalize() };
        let h2 = d0.cross(&h1);
        let com = d0 * (big_l - leg.link.com_offset);
        // Axisymmetric link: I = I_xx d dᵀ + I⊥ (𝟙 − d dᵀ) about its centre of mass, in the link
        // body's frame (aligned with {B} at home).
        let inertia = Matrix3::identity() * leg.link.inertia_perp
            + d0 * d0.transpose() * (leg.link.inertia_axial - leg.link.inertia_perp);
        let n = i + 1;
        out += &format!("    <body name=\"actuator{n}\" pos=\"{}\">\n", v3(&lp.u));
        let [qmin, qmax] = leg.stroke;
        out += &format!(
            "      <joint name=\"slide{n}\" type=\"slide\" axis=\"{}\" range=\"{} {}\" limited=\"false\"/>\n",
            v3(&leg.rail),
            shortest(qmin - lp.q),
            shortest(qmax - lp.q)
        );
        out += &format!(
            "      <inertial pos=\"0 0 0\" mass=\"{}\" diaginertia=\"1e-9 1e-9 1e-9\"/>\n",
            shortest(leg.slider_mass)
        );
        out += &format!("      <body name=\"link{n}\" pos=\"0 0 0\">\n");
        out += &format!("        <joint name=\"u{n}a\" type=\"hinge\" axis=\"{}\"/>\n", v3(&h1));
        out += &format!("        <joint name=\"u{n}b\" type=\"hinge\" axis=\"{}\"/>\n", v3(&h2));
        out += &format!(
            "        <inertial pos=\"{}\" mass=\"{}\" fullinertia=\"{}\"/>\n",
            v3(&com),
            shortest(leg.link.mass),
            full(&inertia)
        );
        out += &format!(
            "        <geom type=\"capsule\" fromto=\"0 0 0 {}\" size=\"{}\" mass=\"0\"/>\n",
            v3(&lp.a),
            shortest(big_l * 0.03)
        );
        out += &format!("        <site name=\"e{n}\" pos=\"{}\" size=\"0.002\"/>\n", v3(&lp.a));
        out += "      </body>\n    </body>\n";
    }
    out += "  </worldbody>\n  <equality>\n";
    for i in 0..6 {
        out += &format!(
            "    <connect name=\"sph{n}\" body1=\"link{n}\" body2=\"platform\" anchor=\"{}\"/>\n",
            v3(&pk.legs[i].a),
            n = i + 1
        );
    }
    out += "  </equality>\n  <actuator>\n";
    for i in 0..6 {
        out += &format!("    <motor name=\"tau{n}\" joint=\"slide{n}\" gear=\"1\"/>\n", n = i + 1);
    }
    out += "  </actuator>\n</mujoco>\n";
    Ok(out)
}
