//! MJCF export: the model as a MuJoCo scene, for cross-checks and for users who move to MuJoCo.
//!
//! Layout: on the base, six bodies `actuator{i}` on slide joints along z_B driven by force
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

use nalgebra::Vector3;

use crate::kinematics::PoseKinematics;
use crate::model::Model;
use crate::number::shortest;

fn v3(v: &Vector3<f64>) -> String {
    format!("{} {} {}", shortest(v.x), shortest(v.y), shortest(v.z))
}

/// The MJCF document of `model`.
pub fn to_mjcf(model: &Model) -> String {
    let pk = PoseKinematics::new(model, &model.home_pose())
        .expect("the home pose of a validated model is regular");
    let spec = model.spec();
    let g = model.gravity();
    let big_l = model.link_length();
    let k = spec.link.com_offset;
    let [i_xx, i_yy, _] = spec.link.inertia;
    let mut out = String::new();
    out += "<!-- pardyn export-mjcf: an RCID-family 6-dof parallel manipulator (SI units). -->\n";
    out += "<mujoco model=\"pardyn\">\n  <compiler angle=\"radian\" autolimits=\"true\"/>\n";
    out += &format!(
        "  <option gravity=\"{}\" timestep=\"0.0005\" integrator=\"RK4\">\n    <flag contact=\"disable\"/>\n  </option>\n",
        v3(&g)
    );
    out += "  <default>\n    <equality solref=\"0.002 1\" solimp=\"0.9999 0.9999 0.001\"/>\n  </default>\n";
    out += "  <worldbody>\n";
    let z0 = model.home_pose()[2];
    out += &format!(
        "    <body name=\"platform\" pos=\"0 0 {}\">\n      <freejoint name=\"platform\"/>\n",
        shortest(z0)
    );
    let ip = spec.platform.inertia;
    out += &format!(
        "      <inertial pos=\"0 0 0\" mass=\"{}\" diaginertia=\"{} {} {}\"/>\n",
        shortest(spec.platform.mass),
        shortest(ip[0]),
        shortest(ip[1]),
        shortest(ip[2])
    );
    for i in 0..6 {
        out += &format!(
            "      <site name=\"s{}\" pos=\"{}\" size=\"0.002\"/>\n",
            i + 1,
            v3(&model.platform_point(i))
        );
    }
    out += "      <geom type=\"cylinder\" size=\"0.045 0.004\" mass=\"0\" rgba=\"0.3 0.5 0.8 0.6\"/>\n    </body>\n";
    for i in 0..6 {
        let b = model.base_point(i);
        let l0 = pk.l[i];
        let d0 = pk.b_a_i[i] / big_l;
        // Hinge 1: horizontal and perpendicular to the link at home; hinge 2 = d0 × hinge 1.
        let h1 = Vector3::new(-d0.y, d0.x, 0.0).normalize();
        let h2 = d0.cross(&h1);
        let com = d0 * (big_l - k);
        // Axisymmetric link: I = I_xx d dᵀ + I_yy (𝟙 − d dᵀ), about its centre of mass, in the
        // link frame (aligned with {B} at home).
        let inertia = nalgebra::Matrix3::identity() * i_yy + d0 * d0.transpose() * (i_xx - i_yy);
        out += &format!(
            "    <body name=\"actuator{n}\" pos=\"{} {} {}\">\n",
            shortest(b.x),
            shortest(b.y),
            shortest(l0),
            n = i + 1
        );
        let [lmin, lmax] = model.stroke();
        out += &format!(
            "      <joint name=\"slide{n}\" type=\"slide\" axis=\"0 0 1\" range=\"{} {}\" limited=\"false\"/>\n",
            shortest(lmin - l0),
            shortest(lmax - l0),
            n = i + 1
        );
        out += &format!(
            "      <inertial pos=\"0 0 0\" mass=\"{}\" diaginertia=\"1e-9 1e-9 1e-9\"/>\n",
            shortest(spec.actuator.mass)
        );
        out += &format!("      <body name=\"link{n}\" pos=\"0 0 0\">\n", n = i + 1);
        out += &format!("        <joint name=\"u{n}a\" type=\"hinge\" axis=\"{}\"/>\n", v3(&h1), n = i + 1);
        out += &format!("        <joint name=\"u{n}b\" type=\"hinge\" axis=\"{}\"/>\n", v3(&h2), n = i + 1);
        out += &format!(
            "        <inertial pos=\"{}\" mass=\"{}\" fullinertia=\"{} {} {} {} {} {}\"/>\n",
            v3(&com),
            shortest(spec.link.mass),
            shortest(inertia[(0, 0)]),
            shortest(inertia[(1, 1)]),
            shortest(inertia[(2, 2)]),
            shortest(inertia[(0, 1)]),
            shortest(inertia[(0, 2)]),
            shortest(inertia[(1, 2)])
        );
        out += &format!(
            "        <geom type=\"capsule\" fromto=\"0 0 0 {}\" size=\"0.003\" mass=\"0\"/>\n",
            v3(&(d0 * big_l))
        );
        out += &format!(
            "        <site name=\"e{n}\" pos=\"{}\" size=\"0.002\"/>\n",
            v3(&(d0 * big_l)),
            n = i + 1
        );
        out += "      </body>\n    </body>\n";
    }
    out += "  </worldbody>\n  <equality>\n";
    for i in 0..6 {
        let d0 = pk.b_a_i[i] / big_l;
        out += &format!(
            "    <connect name=\"sph{n}\" body1=\"link{n}\" body2=\"platform\" anchor=\"{}\"/>\n",
            v3(&(d0 * big_l)),
            n = i + 1
        );
    }
    out += "  </equality>\n  <actuator>\n";
    for i in 0..6 {
        out += &format!("    <motor name=\"tau{n}\" joint=\"slide{n}\" gear=\"1\"/>\n", n = i + 1);
    }
    out += "  </actuator>\n</mujoco>\n";
    out
}
