//! The model file: a serde description of a manipulator of the family (the "spec").
//!
//! Two forms (`family-model.md`):
//! - the RCID shorthand, `[geometry]` (a 6-PUS with vertical rails on symmetric joint circles),
//!   where every key is optional and an omitted key takes the RCID default of `rcid-model.md`;
//! - `[mechanism]` with exactly six `[[legs]]`, per-leg measured geometry of any type, where the
//!   body sections of the type are required.
//!
//! Unknown keys are errors (`deny_unknown_fields`), so a typo never passes silently.
//! [`ModelSpec`] is only a description: [`crate::Model::from_spec`] validates it and builds the
//! model the algorithms use.

use serde::{Deserialize, Serialize};

use crate::legs::LegKind;
use crate::number::toml_float as shortest;

/// A whole model file. Sections that a file omits are `None`; [`crate::Model::spec`] returns the
/// resolved spec, with every section of the model's type filled in.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// `[mechanism]`: the type, the home pose and the task workspace.
    pub mechanism: Option<MechanismSpec>,
    /// `[geometry]`: the RCID shorthand (exclusive with `legs`).
    pub geometry: Option<GeometrySpec>,
    /// `[[legs]]`: six legs in leg order.
    pub legs: Option<Vec<LegSpec>>,
    /// `[platform]`.
    pub platform: Option<PlatformSpec>,
    /// `[actuator]` (6-PUS): the slider.
    pub actuator: Option<ActuatorSpec>,
    /// `[link]` (6-PUS, 6-RUS).
    pub link: Option<LinkSpec>,
    /// `[cylinder]` (6-UPS).
    pub cylinder: Option<LegBodySpec>,
    /// `[piston]` (6-UPS).
    pub piston: Option<LegBodySpec>,
    /// `[crank]` (6-RUS).
    pub crank: Option<CrankSpec>,
    /// `[friction]`: actuator friction (omitted: none).
    pub friction: Option<FrictionSpec>,
    /// `[drive]`: the motors and transmissions behind the actuators (omitted: none).
    pub drive: Option<DriveSpec>,
    /// `[environment]`.
    pub environment: Option<EnvironmentSpec>,
    /// `[limits]`: the actuators' ratings (omitted: none; the commands then take them as flags).
    pub limits: Option<LimitsSpec>,
}

/// The leg type as the model file names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum KindSpec {
    /// 6-PUS.
    #[serde(rename = "6-PUS")]
    Pus,
    /// 6-UPS.
    #[serde(rename = "6-UPS")]
    Ups,
    /// 6-RUS.
    #[serde(rename = "6-RUS")]
    Rus,
}

impl KindSpec {
    /// The leg kind.
    pub fn kind(self) -> LegKind {
        match self {
            KindSpec::Pus => LegKind::Pus,
            KindSpec::Ups => LegKind::Ups,
            KindSpec::Rus => LegKind::Rus,
        }
    }
}

/// `[mechanism]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MechanismSpec {
    /// `type`: "6-PUS" (default), "6-UPS" or "6-RUS".
    #[serde(rename = "type")]
    pub kind: Option<KindSpec>,
    /// The home pose x, y, z (m), psi, theta, phi (rad): the workspace centre.
    #[serde(default, deserialize_with = "exact")]
    pub home: Option<[f64; 6]>,
    /// The task workspace: a ball of this radius (m) about home, and any rotation up to this angle
    /// (rad) from the home orientation.
    #[serde(default, deserialize_with = "exact")]
    pub workspace: Option<[f64; 2]>,
    /// How the leg bodies spin about their own axes: "exact" (the default for `[[legs]]` files)
    /// or "none" (the paper's eq. 64; the default for the `[geometry]` RCID).
    pub leg_spin: Option<LegSpin>,
    /// 6-RUS: the joint at the crank end of each link, "ball" (default) or "universal".
    pub rus_lower_joint: Option<RusLowerJoint>,
}

/// `[mechanism] leg_spin`: how a leg body turns about its own axis (`family-model.md`, "Leg spin").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LegSpin {
    /// The spin that each leg's universal joint imposes: the bodies' axial moments I_xx enter.
    #[serde(rename = "exact")]
    Exact,
    /// No spin about the leg axis (the paper's eq. 64): I_xx never enters; exact only where the
    /// axial moments vanish.
    #[serde(rename = "none")]
    Neglected,
}

impl LegSpin {
    /// The name used in model files.
    pub fn name(self) -> &'static str {
        match self {
            LegSpin::Exact => "exact",
            LegSpin::Neglected => "none",
        }
    }
}

/// `[mechanism] rus_lower_joint`: the joint between a 6-RUS crank and its link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RusLowerJoint {
    /// A ball joint (servo hexapods): the link's spin is free and undriven.
    #[serde(rename = "ball")]
    Ball,
    /// A universal joint, first axis fixed in the crank: it makes the link spin.
    #[serde(rename = "universal")]
    Universal,
}

impl RusLowerJoint {
    /// The name used in model files.
    pub fn name(self) -> &'static str {
        match self {
            RusLowerJoint::Ball => "ball",
            RusLowerJoint::Universal => "universal",
        }
    }
}

/// `[geometry]`: r_B, r_P, φ_B, φ_P, L, stroke, home height (Table 1 of the paper).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometrySpec {
    /// r_B, m.
    pub base_radius: Option<f64>,
    /// r_P, m.
    pub platform_radius: Option<f64>,
    /// φ_B, rad.
    pub base_half_angle: Option<f64>,
    /// φ_P, rad.
    pub platform_half_angle: Option<f64>,
    /// L, m.
    pub link_length: Option<f64>,
    /// [l_min, l_max], m.
    #[serde(default, deserialize_with = "exact")]
    pub stroke: Option<[f64; 2]>,
    /// z0, m; omitted: the height that puts every l_i mid-stroke.
    pub home_height: Option<f64>,
}

/// One `[[legs]]` entry.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegSpec {
    /// b_i in {B}, m: the rail point at q = 0 (6-PUS), the U-joint centre (6-UPS), the crank
    /// pivot (6-RUS).
    #[serde(default, deserialize_with = "exact")]
    pub base: Option<[f64; 3]>,
    /// p_i in {P}, m: the spherical-joint centre.
    #[serde(default, deserialize_with = "exact")]
    pub platform: Option<[f64; 3]>,
    /// [q_min, q_max] (m, or rad for 6-RUS).
    #[serde(default, deserialize_with = "exact")]
    pub stroke: Option<[f64; 2]>,
    /// d_i (6-PUS): the rail direction in {B} (normalized by pardyn).
    #[serde(default, deserialize_with = "exact")]
    pub rail: Option<[f64; 3]>,
    /// L_i (6-PUS, 6-RUS), m.
    pub link_length: Option<f64>,
    /// +1 (default) or −1 (6-PUS, 6-RUS): the inverse-kinematics branch.
    pub elbow: Option<f64>,
    /// k_i (6-RUS): the motor axis in {B} (normalized by pardyn).
    #[serde(default, deserialize_with = "exact")]
    pub axis: Option<[f64; 3]>,
    /// e_i (6-RUS): the crank direction at q = 0 (made normal to k_i and normalized by pardyn).
    #[serde(default, deserialize_with = "exact")]
    pub crank_zero: Option<[f64; 3]>,
    /// h_i (6-RUS), m.
    pub crank_length: Option<f64>,
    /// The first axis of the leg's universal joint in {B}, normal to the leg at home (default
    /// normalize(z_B × x0), x0 the leg's direction at home); fixed in the body the joint stands on.
    #[serde(default, deserialize_with = "exact")]
    pub u_axis: Option<[f64; 3]>,
}

/// `[platform]`: mass, centre of mass and inertia tensor.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformSpec {
    /// m_P, kg.
    pub mass: Option<f64>,
    /// The centre of mass in {P}, m (default [0, 0, 0]).
    #[serde(default, deserialize_with = "exact")]
    pub com: Option<[f64; 3]>,
    /// About the centre of mass in the axes of {P}: [I_xx, I_yy, I_zz], or
    /// [I_xx, I_yy, I_zz, I_xy, I_xz, I_yz] (I_xy = −∫xy dm), kg·m².
    pub inertia: Option<Vec<f64>>,
}

/// `[actuator]` (6-PUS): m_A of each slider (a point mass, eq. 34).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// m_A, kg.
    pub mass: Option<f64>,
}

/// `[link]`: m_L, b_cm and the moments of inertia in {L_i} (eq. 62).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// m_L, kg.
    pub mass: Option<f64>,
    /// b_cm: distance of the centre of mass from the spherical joint, m (eq. 42).
    pub com_offset: Option<f64>,
    /// [I_Lxx, I_Lyy, I_Lzz] in {L_i}, kg·m² (I_Lyy = I_Lzz).
    #[serde(default, deserialize_with = "exact")]
    pub inertia: Option<[f64; 3]>,
}

/// `[cylinder]` or `[piston]` (6-UPS).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegBodySpec {
    /// Mass, kg.
    pub mass: Option<f64>,
    /// Distance of the centre of mass from the base joint (cylinder) or the platform joint
    /// (piston), m.
    pub com_offset: Option<f64>,
    /// [I_xx, I_yy, I_zz] about the centre of mass, x along the leg, kg·m² (I_yy = I_zz).
    #[serde(default, deserialize_with = "exact")]
    pub inertia: Option<[f64; 3]>,
}

/// `[crank]` (6-RUS).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrankSpec {
    /// Mass, kg (enters through its weight).
    pub mass: Option<f64>,
    /// Distance of its centre of mass from the motor axis, along the crank, m.
    pub com_offset: Option<f64>,
    /// Moment of inertia about the motor axis of the crank and all that turns with it (rotor
    /// through the gear), parallel-axis term included, kg·m².
    pub inertia: Option<f64>,
}

/// A fixed-length array of the model file, `None` where the key is absent: any other length is
/// refused with its count (serde would otherwise drop the extra values without a word).
fn exact<'de, D: serde::Deserializer<'de>, const N: usize>(d: D) -> Result<Option<[f64; N]>, D::Error> {
    let Some(values) = Option::<Vec<f64>>::deserialize(d)? else { return Ok(None) };
    <[f64; N]>::try_from(values.as_slice())
        .map(Some)
        .map_err(|_| serde::de::Error::custom(format!("give {N} values, got {}", values.len())))
}

/// A per-actuator value: one for all six actuators, or six in leg order. Any other count is
/// refused with its length (the parser then names the key and the line).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum PerActuator {
    /// The same value for every actuator.
    All(f64),
    /// One value per actuator, legs 1..6.
    Each([f64; 6]),
}

impl<'de> Deserialize<'de> for PerActuator {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = PerActuator;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("one number for all six actuators, or an array of six (one per actuator)")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<PerActuator, E> {
                Ok(PerActuator::All(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<PerActuator, E> {
                Ok(PerActuator::All(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<PerActuator, E> {
                Ok(PerActuator::All(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<PerActuator, A::Error> {
                let mut values = Vec::with_capacity(6);
                while let Some(v) = seq.next_element::<f64>()? {
                    values.push(v);
                }
                <[f64; 6]>::try_from(values.as_slice()).map(PerActuator::Each).map_err(|_| {
                    serde::de::Error::custom(format!(
                        "give one value for all six actuators or six (one per actuator), got {}",
                        values.len()
                    ))
                })
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl PerActuator {
    /// The six values.
    pub fn values(self) -> [f64; 6] {
        match self {
            PerActuator::All(v) => [v; 6],
            PerActuator::Each(v) => v,
        }
    }
    /// One value where all six are equal, else six.
    pub fn compact(values: [f64; 6]) -> Self {
        if values.iter().all(|&v| v == values[0]) {
            PerActuator::All(values[0])
        } else {
            PerActuator::Each(values)
        }
    }
}

/// `[friction]`: τ_f,i = viscous_i q̇_i + coulomb_i tanh(q̇_i / velocity_scale) + offset_i
/// ([`crate::friction`]).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// N·s/m (N·m·s/rad for 6-RUS), ≥ 0; default 0.
    pub viscous: Option<PerActuator>,
    /// N (N·m), ≥ 0; default 0.
    pub coulomb: Option<PerActuator>,
    /// N (N·m), a constant bias; default 0.
    pub offset: Option<PerActuator>,
    /// m/s (rad/s), > 0: the Coulomb term's smoothing; default 1e-3.
    pub velocity_scale: Option<f64>,
}

/// `[drive]`: the motor, gear or screw and rotor behind each actuator ([`crate::drive`]); each
/// key one value for all six actuators or six in leg order.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveSpec {
    /// Motor radians per unit of q_i: rad/m (2π·gear/lead for a ball screw), or the gear ratio of
    /// a 6-RUS servo; > 0, required.
    pub ratio: Option<PerActuator>,
    /// The rotor's moment of inertia about the motor axis, with coupling and screw, kg·m², ≥ 0
    /// (omitted: 0, a drive without a rotor).
    pub rotor_inertia: Option<PerActuator>,
    /// The transmission's efficiency while the motor drives, in (0, 1] (default 1).
    pub efficiency: Option<PerActuator>,
    /// While the load drives the motor, in (0, 1] (default: `efficiency`).
    pub back_efficiency: Option<PerActuator>,
    /// k_t, N·m/A (= the back-EMF constant, V·s/rad), > 0.
    pub torque_constant: Option<PerActuator>,
    /// The winding resistance, Ω (in the k_t's convention), > 0.
    pub resistance: Option<PerActuator>,
    /// The bus voltage, V, > 0.
    pub voltage: Option<PerActuator>,
    /// The peak current, A, > 0.
    pub current_peak: Option<PerActuator>,
    /// The continuous current, A, > 0 and at most the peak.
    pub current_continuous: Option<PerActuator>,
    /// The motor's rated speed, rad/s, > 0.
    pub speed: Option<PerActuator>,
}

/// `[limits]`: the actuators' ratings, each one value for all six actuators or six in leg order,
/// each > 0. The analysis commands (`capability`, `workspace`, `sweep`, `check`) use them where
/// no flag gives the rating.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// τ_max, |τ_i| ≤ τ_max,i: N (N·m for 6-RUS).
    pub force: Option<PerActuator>,
    /// q̇_max, |q̇_i| ≤ q̇_max,i: m/s (rad/s for 6-RUS).
    pub speed: Option<PerActuator>,
    /// The resolution of each actuator's position: m (rad for 6-RUS).
    pub resolution: Option<PerActuator>,
}

/// `[environment]`: the gravity vector.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSpec {
    /// g in {B}, m/s².
    #[serde(default, deserialize_with = "exact")]
    pub gravity: Option<[f64; 3]>,
}

impl ModelSpec {
    /// Parses a model file. Syntax errors, wrong types and unknown keys are reported with the key
    /// and the line (from the `toml` parser). Values are not validated here: see
    /// [`crate::Model::from_spec`].
    pub fn from_toml(text: &str) -> crate::Result<Self> {
        // A UTF-8 byte-order mark (some editors write one) is not part of the TOML.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        toml::from_str(text).map_err(|e| crate::Error::ModelFile(e.to_string().trim_end().to_owned()))
    }

    /// Writes the spec in the model-file format, with units in comments. Numbers are written in
    /// the shortest form that reads back to the same `f64`, so `from_toml(to_toml())` is exact.
    pub fn to_toml(&self) -> String {
        let mut out = String::new();
        out.push_str("# pardyn model file: a 6-dof parallel manipulator (SI units: m, rad, kg, s)\n");
        if let Some(m) = &self.mechanism {
            out.push_str("[mechanism]\n");
            if let Some(k) = m.kind {
                out.push_str(&format!("type = \"{}\"\n", k.kind().name()));
            }
            opt_arr(&mut out, "home", m.home.as_ref().map(|v| &v[..]), "x, y, z (m), psi, theta, phi (rad)");
            opt_arr(
                &mut out,
                "workspace",
                m.workspace.as_ref().map(|v| &v[..]),
                "ball radius about home (m), rotation angle from home (rad)",
            );
            if let Some(spin) = m.leg_spin {
                out.push_str(&format!(
                    "leg_spin = \"{}\"  # \"exact\": the spin the universal joints impose; \"none\": eq. 64\n",
                    spin.name()
                ));
            }
            if let Some(j) = m.rus_lower_joint {
                out.push_str(&format!("rus_lower_joint = \"{}\"  # \"ball\" or \"universal\"\n", j.name()));
            }
            out.push('\n');
        }
        if let Some(g) = &self.geometry {
            out.push_str("[geometry]\n");
            opt_num(&mut out, "base_radius", g.base_radius, "r_B, m");
            opt_num(&mut out, "platform_radius", g.platform_radius, "r_P, m");
            opt_num(&mut out, "base_half_angle", g.base_half_angle, "phi_B, rad");
            opt_num(&mut out, "platform_half_angle", g.platform_half_angle, "phi_P, rad");
            opt_num(&mut out, "link_length", g.link_length, "L, m");
            opt_arr(&mut out, "stroke", g.stroke.as_ref().map(|v| &v[..]), "[l_min, l_max], m");
            opt_num(
                &mut out,
                "home_height",
                g.home_height,
                "z0, m (omitted: the height that puts l_i mid-stroke)",
            );
            out.push('\n');
        }
        for leg in self.legs.iter().flatten() {
            out.push_str("[[legs]]\n");
            opt_arr(&mut out, "base", leg.base.as_ref().map(|v| &v[..]), "b_i in {B}, m");
            opt_arr(&mut out, "platform", leg.platform.as_ref().map(|v| &v[..]), "p_i in {P}, m");
            opt_arr(&mut out, "stroke", leg.stroke.as_ref().map(|v| &v[..]), "[q_min, q_max]");
            opt_arr(&mut out, "rail", leg.rail.as_ref().map(|v| &v[..]), "d_i in {B}");
            opt_arr(&mut out, "axis", leg.axis.as_ref().map(|v| &v[..]), "k_i, the motor axis in {B}");
            opt_arr(
                &mut out,
                "crank_zero",
                leg.crank_zero.as_ref().map(|v| &v[..]),
                "e_i, the crank at q = 0",
            );
            opt_num(&mut out, "crank_length", leg.crank_length, "h_i, m");
            opt_num(&mut out, "link_length", leg.link_length, "L_i, m");
            opt_num(&mut out, "elbow", leg.elbow, "+1 or -1");
            opt_arr(
                &mut out,
                "u_axis",
                leg.u_axis.as_ref().map(|v| &v[..]),
                "first axis of the universal joint, in {B}",
            );
            out.push('\n');
        }
        if let Some(p) = &self.platform {
            out.push_str("[platform]\n");
            opt_num(&mut out, "mass", p.mass, "m_P, kg");
            opt_arr(&mut out, "com", p.com.as_ref().map(|v| &v[..]), "centre of mass in {P}, m");
            opt_arr(
                &mut out,
                "inertia",
                p.inertia.as_deref(),
                "about the centre of mass in {P}: I_xx, I_yy, I_zz[, I_xy, I_xz, I_yz], kg m^2",
            );
            out.push('\n');
        }
        if let Some(a) = &self.actuator {
            out.push_str("[actuator]\n");
            opt_num(&mut out, "mass", a.mass, "m_A, kg (the slider, a point mass)");
            out.push('\n');
        }
        if let Some(c) = &self.crank {
            out.push_str("[crank]\n");
            opt_num(&mut out, "mass", c.mass, "kg");
            opt_num(&mut out, "com_offset", c.com_offset, "centre of mass from the motor axis, m");
            opt_num(&mut out, "inertia", c.inertia, "about the motor axis, rotor included, kg m^2");
            out.push('\n');
        }
        if let Some(l) = &self.link {
            out.push_str("[link]\n");
            opt_num(&mut out, "mass", l.mass, "m_L, kg");
            opt_num(&mut out, "com_offset", l.com_offset, "b_cm from the spherical joint, m");
            opt_arr(
                &mut out,
                "inertia",
                l.inertia.as_ref().map(|v| &v[..]),
                "I_Lxx, I_Lyy, I_Lzz in {L_i}, kg m^2 (I_Lyy = I_Lzz required)",
            );
            out.push('\n');
        }
        for (name, body, from) in
            [("cylinder", &self.cylinder, "the base joint"), ("piston", &self.piston, "the platform joint")]
        {
            if let Some(b) = body {
                out.push_str(&format!("[{name}]\n"));
                opt_num(&mut out, "mass", b.mass, "kg");
                opt_num(&mut out, "com_offset", b.com_offset, &format!("centre of mass from {from}, m"));
                opt_arr(
                    &mut out,
                    "inertia",
                    b.inertia.as_ref().map(|v| &v[..]),
                    "I_xx (along the leg), I_yy, I_zz, kg m^2 (I_yy = I_zz required)",
                );
                out.push('\n');
            }
        }
        let per = |out: &mut String, key: &str, v: Option<PerActuator>, comment: &str| match v {
            Some(PerActuator::All(x)) => opt_num(out, key, Some(x), comment),
            Some(PerActuator::Each(x)) => opt_arr(out, key, Some(&x[..]), comment),
            None => {}
        };
        if let Some(f) = &self.friction {
            out.push_str("[friction]\n");
            per(&mut out, "viscous", f.viscous, "N s/m (N m s/rad for 6-RUS), per actuator or one for all");
            per(&mut out, "coulomb", f.coulomb, "N (N m): coulomb * tanh(q_dot / velocity_scale)");
            per(&mut out, "offset", f.offset, "N (N m), a constant bias");
            opt_num(&mut out, "velocity_scale", f.velocity_scale, "m/s (rad/s for 6-RUS)");
            out.push('\n');
        }
        if let Some(d) = &self.drive {
            out.push_str("[drive]\n");
            per(
                &mut out,
                "ratio",
                d.ratio,
                "motor rad per unit of q (rad/m: 2 pi gear / lead; gear ratio for 6-RUS)",
            );
            per(
                &mut out,
                "rotor_inertia",
                d.rotor_inertia,
                "kg m^2 about the motor axis, coupling and screw included",
            );
            per(&mut out, "efficiency", d.efficiency, "while the motor drives, (0, 1]");
            per(&mut out, "back_efficiency", d.back_efficiency, "while the load drives the motor, (0, 1]");
            per(&mut out, "torque_constant", d.torque_constant, "N m/A (= V s/rad)");
            per(&mut out, "resistance", d.resistance, "ohm");
            per(&mut out, "voltage", d.voltage, "V, the bus");
            per(&mut out, "current_peak", d.current_peak, "A");
            per(&mut out, "current_continuous", d.current_continuous, "A");
            per(&mut out, "speed", d.speed, "motor rad/s, rated");
            out.push('\n');
        }
        if let Some(e) = &self.environment {
            out.push_str("[environment]\n");
            opt_arr(&mut out, "gravity", e.gravity.as_ref().map(|v| &v[..]), "m/s^2, in {B}");
        }
        if let Some(l) = &self.limits {
            out.push_str("\n[limits]\n");
            per(&mut out, "force", l.force, "N (N m for 6-RUS), per actuator or one for all");
            per(&mut out, "speed", l.speed, "m/s (rad/s for 6-RUS)");
            per(&mut out, "resolution", l.resolution, "m (rad for 6-RUS), of each actuator's position");
        }
        out
    }
}

fn opt_num(out: &mut String, key: &str, v: Option<f64>, comment: &str) {
    if let Some(v) = v {
        out.push_str(&format!("{key} = {}  # {comment}\n", shortest(v)));
    }
}

fn opt_arr(out: &mut String, key: &str, v: Option<&[f64]>, comment: &str) {
    if let Some(v) = v {
        let s = v.iter().map(|&x| shortest(x)).collect::<Vec<_>>().join(", ");
        out.push_str(&format!("{key} = [{s}]  # {comment}\n"));
    }
}
