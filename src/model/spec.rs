//! The model file: a serde description of a manipulator of the RCID family (the "spec").
//!
//! Every key is optional; an omitted key takes the RCID default of `rcid-model.md`. Unknown keys
//! are errors (`deny_unknown_fields`), so a typo never passes silently. [`ModelSpec`] is only a
//! description: [`crate::Model::from_spec`] validates it and builds the model the algorithms use.

use serde::{Deserialize, Serialize};

use crate::number::toml_float as shortest;

/// A whole model file.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelSpec {
    /// Kinematic parameters (Table 1).
    pub geometry: GeometrySpec,
    /// The mobile platform (section 3.1).
    pub platform: PlatformSpec,
    /// Each actuator's moving part (section 3.2).
    pub actuator: ActuatorSpec,
    /// Each fixed-length link (section 3.3).
    pub link: LinkSpec,
    /// Gravity.
    pub environment: EnvironmentSpec,
}

/// `[geometry]`: r_B, r_P, φ_B, φ_P, L, stroke, home height.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GeometrySpec {
    /// r_B, m.
    pub base_radius: f64,
    /// r_P, m.
    pub platform_radius: f64,
    /// φ_B, rad.
    pub base_half_angle: f64,
    /// φ_P, rad.
    pub platform_half_angle: f64,
    /// L, m.
    pub link_length: f64,
    /// [l_min, l_max], m.
    pub stroke: [f64; 2],
    /// z0, m; `None`: the height that puts every l_i mid-stroke.
    pub home_height: Option<f64>,
}

impl Default for GeometrySpec {
    fn default() -> Self {
        Self {
            base_radius: 0.080,
            platform_radius: 0.040,
            base_half_angle: 15f64.to_radians(),
            platform_half_angle: 0.0,
            link_length: 0.09798,
            stroke: [0.0, 0.070],
            home_height: None,
        }
    }
}

/// `[platform]`: m_P and the principal moments of inertia in {P} (eq. 16).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlatformSpec {
    /// m_P, kg.
    pub mass: f64,
    /// [I_Pxx, I_Pyy, I_Pzz] in {P}, kg·m².
    pub inertia: [f64; 3],
}

impl Default for PlatformSpec {
    fn default() -> Self {
        Self { mass: 0.60, inertia: [4.0e-4, 4.0e-4, 7.5e-4] }
    }
}

/// `[actuator]`: m_A of each actuator's moving part (a point mass, eq. 34).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorSpec {
    /// m_A, kg.
    pub mass: f64,
}

impl Default for ActuatorSpec {
    fn default() -> Self {
        Self { mass: 0.15 }
    }
}

/// `[link]`: m_L, b_cm and the moments of inertia in {L_i} (eq. 62).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LinkSpec {
    /// m_L, kg.
    pub mass: f64,
    /// b_cm: distance of the centre of mass from the spherical joint, m (eq. 42).
    pub com_offset: f64,
    /// [I_Lxx, I_Lyy, I_Lzz] in {L_i}, kg·m².
    pub inertia: [f64; 3],
}

impl Default for LinkSpec {
    fn default() -> Self {
        Self { mass: 0.05, com_offset: 0.04899, inertia: [1.0e-6, 4.0e-5, 4.0e-5] }
    }
}

/// `[environment]`: the gravity vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvironmentSpec {
    /// g in {B}, m/s².
    pub gravity: [f64; 3],
}

impl Default for EnvironmentSpec {
    fn default() -> Self {
        Self { gravity: [0.0, 0.0, -9.81] }
    }
}

impl ModelSpec {
    /// Parses a model file. Syntax errors, wrong types and unknown keys are reported with the key
    /// and the line (from the `toml` parser). Values are not validated here: see
    /// [`crate::Model::from_spec`].
    pub fn from_toml(text: &str) -> crate::Result<Self> {
        toml::from_str(text).map_err(|e| crate::Error::ModelFile(e.to_string().trim_end().to_owned()))
    }

    /// Writes the spec in the model-file format, with units in comments. Numbers are written in
    /// the shortest form that reads back to the same `f64`, so `from_toml(to_toml())` is exact.
    pub fn to_toml(&self) -> String {
        let g = &self.geometry;
        let arr = |v: &[f64]| v.iter().map(|&x| shortest(x)).collect::<Vec<_>>().join(", ");
        let mut out = String::new();
        out.push_str("# pardyn model file: a 6-dof parallel manipulator of the RCID family (SI units)\n");
        out.push_str("[geometry]\n");
        out.push_str(&format!("base_radius = {}  # r_B, m\n", shortest(g.base_radius)));
        out.push_str(&format!("platform_radius = {}  # r_P, m\n", shortest(g.platform_radius)));
        out.push_str(&format!("base_half_angle = {}  # phi_B, rad\n", shortest(g.base_half_angle)));
        out.push_str(&format!("platform_half_angle = {}  # phi_P, rad\n", shortest(g.platform_half_angle)));
        out.push_str(&format!("link_length = {}  # L, m\n", shortest(g.link_length)));
        out.push_str(&format!("stroke = [{}]  # [l_min, l_max], m\n", arr(&g.stroke)));
        match g.home_height {
            Some(z0) => out.push_str(&format!(
                "home_height = {}  # z0, m (omitted: the height that puts l_i mid-stroke)\n",
                shortest(z0)
            )),
            None => out.push_str("# home_height omitted: the height that puts l_i mid-stroke\n"),
        }
        out.push_str("\n[platform]\n");
        out.push_str(&format!("mass = {}  # m_P, kg\n", shortest(self.platform.mass)));
        out.push_str(&format!(
            "inertia = [{}]  # I_Pxx, I_Pyy, I_Pzz in {{P}}, kg m^2\n",
            arr(&self.platform.inertia)
        ));
        out.push_str("\n[actuator]\n");
        out.push_str(&format!("mass = {}  # m_A, kg\n", shortest(self.actuator.mass)));
        out.push_str("\n[link]\n");
        out.push_str(&format!("mass = {}  # m_L, kg\n", shortest(self.link.mass)));
        out.push_str(&format!(
            "com_offset = {}  # b_cm from the spherical joint, m\n",
            shortest(self.link.com_offset)
        ));
        out.push_str(&format!(
            "inertia = [{}]  # I_Lxx, I_Lyy, I_Lzz in {{L_i}}, kg m^2 (I_Lyy = I_Lzz required)\n",
            arr(&self.link.inertia)
        ));
        out.push_str("\n[environment]\n");
        out.push_str(&format!("gravity = [{}]  # m/s^2, in {{B}}\n", arr(&self.environment.gravity)));
        out
    }
}
