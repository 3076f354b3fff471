//! The model: an immutable, validated description of one manipulator.
//!
//! A [`ModelSpec`] (what a TOML file says) becomes a [`Model`] through [`Model::from_spec`], which
//! checks every parameter and the home pose once. Algorithms never modify the model; their scratch
//! lives in a [`crate::Workspace`].

mod spec;

pub use spec::{ActuatorSpec, EnvironmentSpec, GeometrySpec, LinkSpec, ModelSpec, PlatformSpec};

use nalgebra::{Vector3, Vector6};

use crate::error::{Error, Result};
use crate::kinematics;

/// Relative tolerance of the physical-possibility checks on inertias (triangle inequality,
/// I_Lyy = I_Lzz). Values typed in a file with 12 or more significant digits pass; a real
/// violation is many orders of magnitude larger.
const INERTIA_RELATIVE_TOLERANCE: f64 = 1e-12;

/// A validated manipulator model, in SI units. Build it with [`Model::rcid`] or
/// [`Model::from_spec`]; it cannot be modified afterwards.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The resolved description (with `home_height` filled in).
    spec: ModelSpec,
    /// b_i: base joint points, in {B}, m.
    pub(crate) b_b_i: [Vector3<f64>; 6],
    /// p_i: platform joint points, in {P}, m.
    pub(crate) p_p_i: [Vector3<f64>; 6],
    /// L, m.
    pub(crate) link_length: f64,
    /// 1 / r_P, 1/m (the column scale of J_C in the singularity check).
    pub(crate) inv_platform_radius: f64,
    /// [l_min, l_max], m.
    pub(crate) stroke: [f64; 2],
    /// Home pose [0, 0, z0, 0, 0, 0].
    pub(crate) home: Vector6<f64>,
    /// m_P, kg.
    pub(crate) platform_mass: f64,
    /// diag(I_Pxx, I_Pyy, I_Pzz) in {P}, kg·m².
    pub(crate) platform_inertia: Vector3<f64>,
    /// m_A, kg.
    pub(crate) actuator_mass: f64,
    /// m_L, kg.
    pub(crate) link_mass: f64,
    /// b_cm, m.
    pub(crate) link_com_offset: f64,
    /// diag(I_Lxx, I_Lyy, I_Lzz) in {L_i}, kg·m².
    pub(crate) link_inertia: Vector3<f64>,
    /// g in {B}, m/s².
    pub(crate) gravity: Vector3<f64>,
}

impl Default for Model {
    fn default() -> Self {
        Self::rcid()
    }
}

/// β_i (base) and π_i (platform) of `rcid-model.md`, in rad.
fn joint_angles(phi_b: f64, phi_p: f64) -> ([f64; 6], [f64; 6]) {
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
    (beta, pi)
}

fn invalid(field: &'static str, reason: String) -> Error {
    Error::InvalidModel { field, reason }
}

fn positive(field: &'static str, value: f64) -> Result<()> {
    if value > 0.0 { Ok(()) } else { Err(invalid(field, format!("must be positive, got {value}"))) }
}

fn finite(field: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(invalid(field, format!("must be finite, got {v}"))),
        None => Ok(()),
    }
}

/// Principal moments must be non-negative and satisfy the triangle inequality
/// (each at most the sum of the other two), or no mass distribution has them.
fn principal_moments(field: &'static str, m: [f64; 3], strictly_positive: bool) -> Result<()> {
    for &v in &m {
        if v < 0.0 || (strictly_positive && v == 0.0) {
            let need = if strictly_positive { "positive" } else { "non-negative" };
            return Err(invalid(field, format!("moments of inertia must be {need}, got {m:?}")));
        }
    }
    for k in 0..3 {
        let (a, b, c) = (m[k], m[(k + 1) % 3], m[(k + 2) % 3]);
        if a > (b + c) * (1.0 + INERTIA_RELATIVE_TOLERANCE) {
            return Err(invalid(
                field,
                format!(
                    "{m:?} violates the triangle inequality ({a} > {b} + {c}): no rigid body has these moments"
                ),
            ));
        }
    }
    Ok(())
}

impl Model {
    /// The RCID of the paper with the default inertial parameters of `rcid-model.md`.
    pub fn rcid() -> Self {
        Self::from_spec(&ModelSpec::default()).expect("the built-in RCID model is valid")
    }

    /// Parses and validates a model file (see [`ModelSpec::from_toml`] and [`Model::from_spec`]).
    pub fn from_toml(text: &str) -> Result<Self> {
        Self::from_spec(&ModelSpec::from_toml(text)?)
    }

    /// Validates a description and builds the model.
    ///
    /// Rejected, with the offending key: non-finite values; non-positive lengths or masses;
    /// `stroke` not increasing; half-angles outside [0, 60°); negative moments of inertia or moments
    /// that violate the triangle inequality; a link with I_Lyy ≠ I_Lzz (the paper's link model,
    /// eq. 64, gives the link no spin about its axis, which is energy-consistent only for an
    /// axisymmetric link); b_cm outside [0, L]; and a home pose that is unreachable, singular or
    /// outside the stroke.
    pub fn from_spec(spec: &ModelSpec) -> Result<Self> {
        let g = &spec.geometry;
        finite("geometry.base_radius", &[g.base_radius])?;
        finite("geometry.platform_radius", &[g.platform_radius])?;
        finite("geometry.base_half_angle", &[g.base_half_angle])?;
        finite("geometry.platform_half_angle", &[g.platform_half_angle])?;
        finite("geometry.link_length", &[g.link_length])?;
        finite("geometry.stroke", &g.stroke)?;
        if let Some(z0) = g.home_height {
            finite("geometry.home_height", &[z0])?;
        }
        finite("platform.mass", &[spec.platform.mass])?;
        finite("platform.inertia", &spec.platform.inertia)?;
        finite("actuator.mass", &[spec.actuator.mass])?;
        finite("link.mass", &[spec.link.mass])?;
        finite("link.com_offset", &[spec.link.com_offset])?;
        finite("link.inertia", &spec.link.inertia)?;
        finite("environment.gravity", &spec.environment.gravity)?;

        positive("geometry.base_radius", g.base_radius)?;
        positive("geometry.platform_radius", g.platform_radius)?;
        positive("geometry.link_length", g.link_length)?;
        for (field, phi) in [
            ("geometry.base_half_angle", g.base_half_angle),
            ("geometry.platform_half_angle", g.platform_half_angle),
        ] {
            if !(0.0..std::f64::consts::FRAC_PI_3).contains(&phi) {
                return Err(invalid(field, format!("must lie in [0, pi/3) rad, got {phi}")));
            }
        }
        if g.stroke[0] >= g.stroke[1] {
            return Err(invalid(
                "geometry.stroke",
                format!("must be [l_min, l_max] with l_min < l_max, got {:?}", g.stroke),
            ));
        }
        positive("platform.mass", spec.platform.mass)?;
        positive("actuator.mass", spec.actuator.mass)?;
        positive("link.mass", spec.link.mass)?;
        principal_moments("platform.inertia", spec.platform.inertia, true)?;
        principal_moments("link.inertia", spec.link.inertia, false)?;
        let [_, i_yy, i_zz] = spec.link.inertia;
        if (i_yy - i_zz).abs() > INERTIA_RELATIVE_TOLERANCE * i_yy.abs().max(i_zz.abs()) {
            return Err(invalid(
                "link.inertia",
                format!(
                    "I_Lyy = {i_yy} and I_Lzz = {i_zz} must be equal: the paper's link model (eq. 64, no spin \
                     about the link axis) is exact only for an axisymmetric link"
                ),
            ));
        }
        if !(0.0..=g.link_length).contains(&spec.link.com_offset) {
            return Err(invalid(
                "link.com_offset",
                format!(
                    "b_cm = {} must lie on the link, in [0, L = {}] m",
                    spec.link.com_offset, g.link_length
                ),
            ));
        }

        let (beta, pi) = joint_angles(g.base_half_angle, g.platform_half_angle);
        let circle = |r: f64, a: f64| Vector3::new(r * a.cos(), r * a.sin(), 0.0);
        let b_b_i = beta.map(|a| circle(g.base_radius, a));
        let p_p_i = pi.map(|a| circle(g.platform_radius, a));

        // At the home pose every leg has the same horizontal span d (the joint pattern is symmetric).
        let d = (b_b_i[0] - p_p_i[0]).xy().norm();
        let home_height = match g.home_height {
            Some(z0) => z0,
            None => {
                if d >= g.link_length {
                    return Err(invalid(
                        "geometry.link_length",
                        format!(
                            "L = {} m does not reach from the base joints to the platform joints (horizontal \
                             distance {d} m at the home pose, from r_B, r_P and the half-angles)",
                            g.link_length
                        ),
                    ));
                }
                0.5 * (g.stroke[0] + g.stroke[1]) + (g.link_length.powi(2) - d * d).sqrt()
            }
        };
        let mut resolved = spec.clone();
        resolved.geometry.home_height = Some(home_height);

        let model = Model {
            spec: resolved,
            b_b_i,
            p_p_i,
            link_length: g.link_length,
            inv_platform_radius: 1.0 / g.platform_radius,
            stroke: g.stroke,
            home: Vector6::new(0.0, 0.0, home_height, 0.0, 0.0, 0.0),
            platform_mass: spec.platform.mass,
            platform_inertia: Vector3::from(spec.platform.inertia),
            actuator_mass: spec.actuator.mass,
            link_mass: spec.link.mass,
            link_com_offset: spec.link.com_offset,
            link_inertia: Vector3::from(spec.link.inertia),
            gravity: Vector3::from(spec.environment.gravity),
        };
        if let Err(e) = kinematics::PoseKinematics::new(&model, &model.home) {
            return Err(invalid(
                "geometry.home_height",
                format!("the home pose [0, 0, {home_height}, 0, 0, 0] is not usable: {e}"),
            ));
        }
        Ok(model)
    }

    /// The resolved description (every key filled in); `spec().to_toml()` is a model file.
    pub fn spec(&self) -> &ModelSpec {
        &self.spec
    }
    /// b_i, base joint point i (0-based index, leg i + 1) in {B}, m.
    pub fn base_point(&self, i: usize) -> Vector3<f64> {
        self.b_b_i[i]
    }
    /// p_i, platform joint point i (0-based index, leg i + 1) in {P}, m.
    pub fn platform_point(&self, i: usize) -> Vector3<f64> {
        self.p_p_i[i]
    }
    /// L, m.
    pub fn link_length(&self) -> f64 {
        self.link_length
    }
    /// [l_min, l_max], m.
    pub fn stroke(&self) -> [f64; 2] {
        self.stroke
    }
    /// The home pose [0, 0, z0, 0, 0, 0] (m, rad).
    pub fn home_pose(&self) -> Vector6<f64> {
        self.home
    }
    /// g in {B}, m/s².
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }
    /// I_L⊥ = (I_Lyy + I_Lzz)/2, the link's moment of inertia about any axis normal to it
    /// through its centre of mass (the two are equal in a validated model), kg·m².
    pub(crate) fn link_inertia_perp(&self) -> f64 {
        0.5 * (self.link_inertia.y + self.link_inertia.z)
    }
    /// m_P + 6 m_A + 6 m_L: the mass carried by the actuators, kg.
    pub fn moving_mass(&self) -> f64 {
        self.platform_mass + 6.0 * (self.actuator_mass + self.link_mass)
    }
}
