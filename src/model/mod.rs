//! The model: an immutable, validated description of one manipulator of the family.
//!
//! A [`ModelSpec`] (what a TOML file says) becomes a [`Model`] through [`Model::from_spec`], which
//! checks every parameter, builds the six legs of the model's type ([`crate::legs`]) and checks the
//! home pose through the kinematics, once. Algorithms never modify the model; their scratch lives
//! in a [`crate::Workspace`]. The layering is one way: legs → kinematics → model → dynamics.

pub mod presets;
mod spec;

pub use presets::{PRESETS, text as preset_text};
pub use spec::{
    ActuatorSpec, CrankSpec, DriveSpec, EnvironmentSpec, FrictionSpec, GeometrySpec, KindSpec, LegBodySpec,
    LegSpec, LegSpin, LimitsSpec, LinkSpec, MechanismSpec, ModelSpec, PerActuator, PlatformSpec,
    RusLowerJoint,
};

use nalgebra::{Matrix3, Vector3, Vector6};

use crate::drive::Drive;
use crate::error::{Error, Result};
use crate::friction::Friction;
use crate::kinematics::PoseKinematics;
use crate::legs::ups::LegBody;
use crate::legs::{LegKind, Legs, Link, Mechanism, PusLeg, RusLeg, UpsLeg};
use crate::platform::Platform;

/// Relative tolerance of the physical-possibility checks on inertias (triangle inequality,
/// I_yy = I_zz of axisymmetric bodies). Values typed in a file with 12 or more significant digits
/// pass; a real violation is many orders of magnitude larger.
const INERTIA_RELATIVE_TOLERANCE: f64 = 1e-12;

/// The RCID's task workspace (section 2 of the paper): a 10 mm ball and 15° about any axis.
pub const RCID_WORKSPACE: [f64; 2] = [0.010, 0.2617993877991494];

/// A validated manipulator model, in SI units. Build it with [`Model::rcid`], [`Model::preset`]
/// or [`Model::from_spec`]; it cannot be modified afterwards.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// What the kinematics and dynamics read: the legs, the platform, gravity, friction and
    /// drives ([`pardyn_core::Model`], whose methods this model has through `Deref`).
    core: pardyn_core::Model,
    /// The resolved description (every key of the model's type filled in).
    spec: ModelSpec,
    /// The task workspace [radius (m), angle (rad)], where the file gives one.
    workspace: Option<[f64; 2]>,
    /// The actuators' ratings of the `[limits]` section.
    ratings: Ratings,
    /// How the leg bodies spin about their axes.
    leg_spin: LegSpin,
}

impl Default for Model {
    fn default() -> Self {
        Self::rcid()
    }
}

impl AsRef<Mechanism> for Model {
    fn as_ref(&self) -> &Mechanism {
        self.core.mechanism()
    }
}

impl AsRef<pardyn_core::Model> for Model {
    fn as_ref(&self) -> &pardyn_core::Model {
        &self.core
    }
}

/// The core's model: what every kinematic and dynamic function takes (`&model` of a
/// [`Model`] is one).
impl std::ops::Deref for Model {
    type Target = pardyn_core::Model;
    fn deref(&self) -> &pardyn_core::Model {
        &self.core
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

fn invalid(field: impl Into<String>, reason: String) -> Error {
    Error::InvalidModel { field: field.into(), reason }
}

fn positive(field: &str, value: f64) -> Result<f64> {
    if value > 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(invalid(field, format!("must be positive and finite, got {value}")))
    }
}

fn non_negative(field: &str, value: f64) -> Result<f64> {
    if value >= 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(invalid(field, format!("must be non-negative and finite, got {value}")))
    }
}

fn finite<const N: usize>(field: &str, values: [f64; N]) -> Result<[f64; N]> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(invalid(field, format!("must be finite, got {v}"))),
        None => Ok(values),
    }
}

fn required<T: Clone>(field: &str, value: &Option<T>, what: &str) -> Result<T> {
    value.clone().ok_or_else(|| invalid(field, format!("missing: {what}")))
}

fn unit(field: &str, v: [f64; 3]) -> Result<Vector3<f64>> {
    let v = Vector3::from(finite(field, v)?);
    let n = v.norm();
    if n > 0.0 { Ok(v / n) } else { Err(invalid(field, "zero vector: it must give a direction".into())) }
}

fn stroke(field: &str, s: [f64; 2]) -> Result<[f64; 2]> {
    let s = finite(field, s)?;
    if s[0] < s[1] {
        Ok(s)
    } else {
        Err(invalid(field, format!("must be [q_min, q_max] with q_min < q_max, got {s:?}")))
    }
}

fn elbow(field: &str, e: Option<f64>) -> Result<f64> {
    match e {
        None => Ok(1.0),
        Some(e) if e == 1.0 || e == -1.0 => Ok(e),
        Some(e) => Err(invalid(field, format!("must be +1 or -1, got {e}"))),
    }
}

/// Principal moments must be non-negative and satisfy the triangle inequality
/// (each at most the sum of the other two), or no mass distribution has them.
fn principal_moments(field: &str, m: [f64; 3], strictly_positive: bool) -> Result<()> {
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

/// An axisymmetric body's [I_xx, I_yy, I_zz]: valid moments with I_yy = I_zz; returns I⊥.
fn axisymmetric(field: &str, i: [f64; 3]) -> Result<f64> {
    let i = finite(field, i)?;
    principal_moments(field, i, false)?;
    let [_, i_yy, i_zz] = i;
    if (i_yy - i_zz).abs() > INERTIA_RELATIVE_TOLERANCE * i_yy.abs().max(i_zz.abs()) {
        return Err(invalid(
            field,
            format!(
                "I_yy = {i_yy} and I_zz = {i_zz} must be equal: a leg body turns without spin about its axis \
                 (the paper's eq. 64), which is exact only for an axisymmetric body"
            ),
        ));
    }
    Ok(0.5 * (i_yy + i_zz))
}

/// The platform's inertia tensor from 3 (principal) or 6 values, positive definite and obeying the
/// triangle inequality on its principal moments.
fn inertia_tensor(field: &str, v: &[f64]) -> Result<Matrix3<f64>> {
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(invalid(field, format!("must be finite, got {x}")));
    }
    let m = match *v {
        [xx, yy, zz] => Matrix3::from_diagonal(&Vector3::new(xx, yy, zz)),
        [xx, yy, zz, xy, xz, yz] => Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
        _ => {
            return Err(invalid(
                field,
                format!(
                    "give 3 values [I_xx, I_yy, I_zz] or 6 [I_xx, I_yy, I_zz, I_xy, I_xz, I_yz], got {}",
                    v.len()
                ),
            ));
        }
    };
    let e = m.symmetric_eigenvalues();
    principal_moments(field, [e[0], e[1], e[2]], true).map_err(|_| {
        invalid(field, format!("{v:?} is not a rigid body's inertia: principal moments {:?}", e.as_slice()))
    })?;
    Ok(m)
}

impl Model {
    /// The RCID of the paper with the default inertial parameters of `rcid-model.md`.
    pub fn rcid() -> Self {
        Self::from_spec(&ModelSpec::default()).expect("the built-in RCID model is valid")
    }

    /// A built-in model by name ([`PRESETS`]: `rcid`, `hexaglide`, `gough-stewart`,
    /// `servo-hexapod`).
    pub fn preset(name: &str) -> Result<Self> {
        Self::from_toml(presets::text(name)?)
    }

    /// Parses and validates a model file (see [`ModelSpec::from_toml`] and [`Model::from_spec`]).
    /// A file must describe its mechanism: six `[[legs]]`, or `[geometry]` (the RCID shorthand,
    /// where an empty section is the paper's RCID); an empty file, or one with neither, is refused
    /// rather than read as the RCID.
    pub fn from_toml(text: &str) -> Result<Self> {
        let spec = ModelSpec::from_toml(text)?;
        if spec.geometry.is_none() && spec.legs.is_none() {
            let why = match spec.mechanism.as_ref().and_then(|m| m.kind) {
                Some(k) => format!("a {} needs six [[legs]] (base, platform, stroke, ...)", k.kind().name()),
                None => {
                    "the file describes no mechanism: give six [[legs]] (any type), or [geometry] for the \
                         RCID shorthand (an empty [geometry] section is the paper's RCID)"
                        .into()
                }
            };
            return Err(invalid("legs", why));
        }
        Self::from_spec(&spec)
    }

    /// Validates a description and builds the model.
    ///
    /// Rejected, with the offending key (`legs[3].rail` is the rail of leg 3, the third
    /// `[[legs]]`): non-finite values; non-positive lengths or masses; a stroke that does not
    /// increase; zero direction vectors; a key or section that does not belong to the type; moments
    /// of inertia that no rigid body has, or leg bodies with I_yy ≠ I_zz (they turn without spin
    /// about their axis, eq. 64, which is exact only for an axisymmetric body); a link centre of
    /// mass off the link; and a home pose that is unreachable, singular or outside the stroke.
    pub fn from_spec(spec: &ModelSpec) -> Result<Self> {
        let mut resolved = spec.clone();
        let (legs, home) = match (&spec.geometry, &spec.legs) {
            (Some(_), Some(_)) => {
                return Err(invalid(
                    "geometry",
                    "[geometry] (the RCID shorthand) and [[legs]] exclude each other: give one".into(),
                ));
            }
            (_, None) => geometry_legs(spec, &mut resolved)?,
            (None, Some(legs)) => listed_legs(spec, legs, &mut resolved)?,
        };
        let platform = platform(spec, &mut resolved)?;
        let gravity = {
            let env = spec.environment.clone().unwrap_or_default();
            let g = finite("environment.gravity", env.gravity.unwrap_or([0.0, 0.0, -9.81]))?;
            resolved.environment = Some(EnvironmentSpec { gravity: Some(g) });
            Vector3::from(g)
        };
        let workspace = match spec.mechanism.as_ref().and_then(|m| m.workspace) {
            Some(w) => {
                let [r, a] = finite("mechanism.workspace", w)?;
                if !(r >= 0.0 && (0.0..std::f64::consts::FRAC_PI_2).contains(&a)) {
                    return Err(invalid(
                        "mechanism.workspace",
                        format!("must be [radius >= 0 m, angle in [0, pi/2) rad], got {w:?}"),
                    ));
                }
                Some(w)
            }
            None if spec.legs.is_none() => {
                let m = resolved.mechanism.get_or_insert_with(MechanismSpec::default);
                m.workspace = Some(RCID_WORKSPACE);
                Some(RCID_WORKSPACE)
            }
            None => None,
        };
        let friction = friction(spec, &mut resolved)?;
        let drive = drive(spec, friction.as_ref())?;
        let mut ratings = ratings(spec)?;
        if let Some(d) = &drive {
            // Where [limits] gives no rating, the drive's: the peak force and the rated speed.
            if ratings.force.is_none() && d.peak_force(0).is_ok() {
                ratings.force = Some(std::array::from_fn(|i| d.peak_force(i).unwrap_or_default()));
            }
            if ratings.speed.is_none() {
                ratings.speed = d.speed.map(|s| std::array::from_fn(|i| s[i] / d.ratio[i]));
            }
        }
        let ell = (0..6).map(|i| crate::with_legs!(&legs, l => l[i].platform.norm())).sum::<f64>() / 6.0;
        if ell <= 0.0 {
            return Err(invalid("legs", "every platform joint is at P: the platform has no extent".into()));
        }
        let mut mechanism =
            Mechanism { legs, characteristic_length: ell, home, joint_axes: [Vector3::zeros(); 6] };
        let home_pose = match PoseKinematics::new(&mechanism, &home) {
            Ok(pk) => pk,
            Err(e) => {
                let field = if spec.legs.is_some() { "mechanism.home" } else { "geometry.home_height" };
                return Err(invalid(
                    field,
                    format!("the home pose {:?} is not usable: {e}", home.as_slice()),
                ));
            }
        };
        let leg_spin = universal_joints(spec, &mut resolved, &mut mechanism, &home_pose)?;
        Ok(Model {
            core: pardyn_core::Model::new(mechanism, platform, gravity, friction, drive),
            spec: resolved,
            workspace,
            ratings,
            leg_spin,
        })
    }

    /// The resolved description (every key filled in); `spec().to_toml()` is a model file.
    pub fn spec(&self) -> &ModelSpec {
        &self.spec
    }
    /// The task workspace [radius (m), angle (rad)] of the model file (the paper's for the
    /// `[geometry]` RCID), or `None` where the file gives none.
    pub fn workspace(&self) -> Option<[f64; 2]> {
        self.workspace
    }
    /// The actuators' ratings: the model file's `[limits]` section, and where it gives none and
    /// the `[drive]` does, the drive's ([`crate::drive`]): the force k_t I_peak r η its peak
    /// current gives, and its rated speed over the ratio (each `None` where neither gives one).
    pub fn ratings(&self) -> &Ratings {
        &self.ratings
    }
    /// How the leg bodies spin about their own axes (`[mechanism] leg_spin`).
    pub fn leg_spin(&self) -> LegSpin {
        self.leg_spin
    }
    /// The same model under another gravity vector (for studies: zero gravity, a tilted base),
    /// validated as the model file's `[environment] gravity` is (every component finite).
    pub fn with_gravity(&self, g: Vector3<f64>) -> Result<Self> {
        let g = finite("environment.gravity", g.into())?;
        let mut m = self.clone();
        m.core = self.core.with_gravity(g.into());
        m.spec.environment = Some(EnvironmentSpec { gravity: Some(g) });
        Ok(m)
    }
    /// The same model with the platform mass scaled by `factor` (a payload study); the centre of
    /// mass and the inertia tensor scale with it.
    pub fn with_platform_scaled(&self, factor: f64) -> Result<Self> {
        let mut spec = self.spec.clone();
        let p = spec.platform.get_or_insert_with(PlatformSpec::default);
        p.mass = p.mass.map(|m| m * factor);
        p.inertia = p.inertia.as_ref().map(|i| i.iter().map(|v| v * factor).collect());
        Self::from_spec(&spec)
    }
}

/// The six legs of the `[geometry]` RCID shorthand (a 6-PUS with vertical rails), with every
/// omitted key at its RCID default.
fn geometry_legs(spec: &ModelSpec, resolved: &mut ModelSpec) -> Result<(Legs, Vector6<f64>)> {
    for (name, given) in [
        ("cylinder", spec.cylinder.is_some()),
        ("piston", spec.piston.is_some()),
        ("crank", spec.crank.is_some()),
    ] {
        if given {
            return Err(invalid(
                name,
                format!("[{name}] does not belong to a 6-PUS ([geometry] is the RCID shorthand)"),
            ));
        }
    }
    if let Some(m) = &spec.mechanism {
        if m.kind.is_some_and(|k| k != KindSpec::Pus) {
            return Err(invalid(
                "mechanism.type",
                "[geometry] describes a 6-PUS; give [[legs]] for other types".into(),
            ));
        }
        if m.home.is_some() {
            return Err(invalid(
                "mechanism.home",
                "with [geometry] the home pose is set by geometry.home_height".into(),
            ));
        }
    }
    let g = spec.geometry.clone().unwrap_or_default();
    let base_radius = positive("geometry.base_radius", g.base_radius.unwrap_or(0.080))?;
    let platform_radius = positive("geometry.platform_radius", g.platform_radius.unwrap_or(0.040))?;
    let half = |field: &str, v: f64| -> Result<f64> {
        let [v] = finite(field, [v])?;
        if (0.0..std::f64::consts::FRAC_PI_3).contains(&v) {
            Ok(v)
        } else {
            Err(invalid(field, format!("must lie in [0, pi/3) rad, got {v}")))
        }
    };
    let phi_b = half("geometry.base_half_angle", g.base_half_angle.unwrap_or(15f64.to_radians()))?;
    let phi_p = half("geometry.platform_half_angle", g.platform_half_angle.unwrap_or(0.0))?;
    let link_length = positive("geometry.link_length", g.link_length.unwrap_or(0.09798))?;
    let strk = stroke("geometry.stroke", g.stroke.unwrap_or([0.0, 0.070]))?;
    if let Some(z0) = g.home_height {
        finite("geometry.home_height", [z0])?;
    }
    let slider_mass = positive("actuator.mass", spec.actuator.as_ref().and_then(|a| a.mass).unwrap_or(0.15))?;
    let link_spec = spec.link.clone().unwrap_or_default();
    let link_mass = positive("link.mass", link_spec.mass.unwrap_or(0.05))?;
    let com_offset = link_spec.com_offset.unwrap_or(0.04899);
    let link_inertia = link_spec.inertia.unwrap_or([1.0e-6, 4.0e-5, 4.0e-5]);
    let perp = axisymmetric("link.inertia", link_inertia)?;
    link_com("link.com_offset", com_offset, link_length, None)?;

    let (beta, pi) = joint_angles(phi_b, phi_p);
    let circle = |r: f64, a: f64| Vector3::new(r * a.cos(), r * a.sin(), 0.0);
    // At the home pose every leg has the same horizontal span d (the joint pattern is symmetric).
    let d = (circle(base_radius, beta[0]) - circle(platform_radius, pi[0])).xy().norm();
    let home_height = match g.home_height {
        Some(z0) => z0,
        None => {
            if d >= link_length {
                return Err(invalid(
                    "geometry.link_length",
                    format!(
                        "L = {link_length} m does not reach from the base joints to the platform joints (horizontal \
                         distance {d} m at the home pose, from r_B, r_P and the half-angles)"
                    ),
                ));
            }
            0.5 * (strk[0] + strk[1]) + (link_length.powi(2) - d * d).sqrt()
        }
    };
    let link = Link::new(link_length, link_mass, com_offset, [link_inertia[0], perp]);
    let legs = std::array::from_fn(|i| PusLeg {
        base: circle(base_radius, beta[i]),
        rail: Vector3::z(),
        platform: circle(platform_radius, pi[i]),
        stroke: strk,
        elbow: 1.0,
        slider_mass,
        link: link.clone(),
        joint_axis: None,
    });
    resolved.geometry = Some(GeometrySpec {
        base_radius: Some(base_radius),
        platform_radius: Some(platform_radius),
        base_half_angle: Some(phi_b),
        platform_half_angle: Some(phi_p),
        link_length: Some(link_length),
        stroke: Some(strk),
        home_height: Some(home_height),
    });
    resolved.actuator = Some(ActuatorSpec { mass: Some(slider_mass) });
    resolved.link =
        Some(LinkSpec { mass: Some(link_mass), com_offset: Some(com_offset), inertia: Some(link_inertia) });
    if resolved.platform.is_none() {
        resolved.platform = Some(PlatformSpec::default());
    }
    Ok((Legs::Pus(legs), Vector6::new(0.0, 0.0, home_height, 0.0, 0.0, 0.0)))
}

/// How far from perpendicular to the leg at home a given `u_axis` may be: |cos| up to 10⁻³
/// (0.06°, the rounding of an axis typed with four digits) is taken as perpendicular (the component
/// along the leg is removed); more is an error, since the joint's two axes and the leg are
/// mutually normal at home by definition.
const U_AXIS_COSINE_TOLERANCE: f64 = 1e-3;

/// The universal joints: each leg's first axis at home (`[[legs]] u_axis` or
/// normalize(z_B × x0)), kept in the mechanism for the MJCF export, and, with
/// `leg_spin = "exact"`, given to the legs whose bodies it makes spin. Returns the spin mode.
fn universal_joints(
    spec: &ModelSpec,
    resolved: &mut ModelSpec,
    mechanism: &mut Mechanism,
    home: &PoseKinematics<f64>,
) -> Result<LegSpin> {
    let mech = spec.mechanism.clone().unwrap_or_default();
    let kind = mechanism.kind();
    let spin = mech.leg_spin.unwrap_or(if spec.legs.is_some() { LegSpin::Exact } else { LegSpin::Neglected });
    if mech.rus_lower_joint.is_some() && kind != LegKind::Rus {
        return Err(invalid(
            "mechanism.rus_lower_joint",
            format!("is the joint between a 6-RUS crank and its link; this model is a {}", kind.name()),
        ));
    }
    let lower = mech.rus_lower_joint.unwrap_or(RusLowerJoint::Ball);
    let ball_links = kind == LegKind::Rus && lower == RusLowerJoint::Ball;
    let given = |i: usize| spec.legs.as_ref().and_then(|l| l[i].u_axis);
    for i in 0..6 {
        let field = format!("legs[{}].u_axis", i + 1);
        let x0 = home.legs[i].a.normalize();
        let axis = match given(i) {
            Some(_) if ball_links => {
                return Err(invalid(
                    field,
                    "a 6-RUS link with ball joints at both ends has no universal joint (give [mechanism] \
                     rus_lower_joint = \"universal\" for one at the crank end)"
                        .into(),
                ));
            }
            Some(u) => {
                let u = unit(&field, u)?;
                let cos = u.dot(&x0);
                if cos.abs() > U_AXIS_COSINE_TOLERANCE {
                    return Err(invalid(
                        field,
                        format!(
                            "must be normal to the leg at home (direction {:?}): |cos| = {:.3e} > {U_AXIS_COSINE_TOLERANCE:e}",
                            x0.as_slice(),
                            cos.abs()
                        ),
                    ));
                }
                (u - x0 * cos).normalize()
            }
            None => match crate::legs::spin::default_axis(&x0) {
                Some(y) => y,
                None if spin == LegSpin::Exact && !ball_links => {
                    return Err(invalid(
                        field,
                        "missing: the leg is along z_B at home, so the default first axis z_B x x0 is \
                         undefined; give the universal joint's first axis"
                            .into(),
                    ));
                }
                // Any axis normal to the leg (only the MJCF export uses it).
                None => x0.cross(&Vector3::x()).normalize(),
            },
        };
        mechanism.joint_axes[i] = axis;
    }
    if spin == LegSpin::Exact {
        let axes = mechanism.joint_axes;
        match &mut mechanism.legs {
            Legs::Pus(legs) => legs.iter_mut().zip(axes).for_each(|(l, y)| l.joint_axis = Some(y)),
            Legs::Ups(legs) => legs.iter_mut().zip(axes).for_each(|(l, y)| l.joint_axis = Some(y)),
            Legs::Rus(legs) if !ball_links => {
                for (i, (l, y)) in legs.iter_mut().zip(axes).enumerate() {
                    l.joint_axis = Some(l.joint_axis_coefficients(&home.legs[i], &y));
                }
            }
            Legs::Rus(_) => {}
        }
    }
    let m = resolved.mechanism.get_or_insert_with(MechanismSpec::default);
    m.leg_spin = Some(spin);
    if kind == LegKind::Rus {
        m.rus_lower_joint = Some(lower);
    }
    Ok(spin)
}

/// b_cm must lie on the link: in [0, L_i] for every leg.
fn link_com(field: &str, b_cm: f64, length: f64, leg: Option<usize>) -> Result<()> {
    let [b_cm] = finite(field, [b_cm])?;
    if (0.0..=length).contains(&b_cm) {
        return Ok(());
    }
    let which = leg.map_or(String::new(), |i| format!(" of leg {i}"));
    Err(invalid(field, format!("b_cm = {b_cm} m must lie on the link{which}, in [0, L = {length}] m")))
}

/// The platform section, with the RCID defaults where the `[geometry]` shorthand omits keys.
fn platform(spec: &ModelSpec, resolved: &mut ModelSpec) -> Result<Platform> {
    let shorthand = spec.legs.is_none();
    let p = match (&spec.platform, shorthand) {
        (Some(p), _) => p.clone(),
        (None, true) => PlatformSpec::default(),
        (None, false) => {
            return Err(invalid("platform", "missing section [platform] (mass, inertia)".into()));
        }
    };
    let mass =
        if shorthand { p.mass.unwrap_or(0.60) } else { required("platform.mass", &p.mass, "m_P, kg")? };
    let mass = positive("platform.mass", mass)?;
    let com = finite("platform.com", p.com.unwrap_or([0.0; 3]))?;
    let inertia = if shorthand {
        p.inertia.clone().unwrap_or(vec![4.0e-4, 4.0e-4, 7.5e-4])
    } else {
        required("platform.inertia", &p.inertia, "I_xx, I_yy, I_zz[, I_xy, I_xz, I_yz], kg m^2")?
    };
    let tensor = inertia_tensor("platform.inertia", &inertia)?;
    resolved.platform =
        Some(PlatformSpec { mass: Some(mass), com: p.com.map(|_| com), inertia: Some(inertia) });
    Ok(Platform { mass, com: Vector3::from(com), inertia: tensor })
}

/// Default of `[friction] velocity_scale`, m/s (rad/s): the Coulomb term reaches 76 % of its
/// value at 1 mm/s, far below the speeds a trajectory moves at.
pub const FRICTION_VELOCITY_SCALE: f64 = 1e-3;

/// The `[friction]` section, validated: every coefficient finite, viscous and Coulomb ≥ 0, the
/// velocity scale > 0.
fn friction(spec: &ModelSpec, resolved: &mut ModelSpec) -> Result<Option<Friction>> {
    let Some(f) = &spec.friction else { return Ok(None) };
    let values = |key: &str, v: Option<PerActuator>, signed: bool| -> Result<[f64; 6]> {
        let field = format!("friction.{key}");
        let values = finite(&field, v.map_or([0.0; 6], PerActuator::values))?;
        if let Some(i) = values.iter().position(|&x| !signed && x < 0.0) {
            return Err(invalid(
                field,
                format!("must be >= 0 (friction takes power), got {} for actuator {}", values[i], i + 1),
            ));
        }
        Ok(values)
    };
    let friction = Friction {
        viscous: values("viscous", f.viscous, false)?,
        coulomb: values("coulomb", f.coulomb, false)?,
        offset: values("offset", f.offset, true)?,
        velocity_scale: positive(
            "friction.velocity_scale",
            f.velocity_scale.unwrap_or(FRICTION_VELOCITY_SCALE),
        )?,
    };
    resolved.friction = Some(FrictionSpec { velocity_scale: Some(friction.velocity_scale), ..f.clone() });
    Ok(Some(friction))
}

/// The `[drive]` section, validated: `ratio` given and > 0; `rotor_inertia` ≥ 0 (0 where
/// omitted: a direct drive); `efficiency` and `back_efficiency` in (0, 1]; the electrical values > 0 and
/// the continuous current at most the peak. The transmission's smoothing takes the friction's
/// velocity scale.
fn drive(spec: &ModelSpec, friction: Option<&Friction>) -> Result<Option<Drive>> {
    let Some(d) = &spec.drive else { return Ok(None) };
    let values = |key: &str,
                  v: Option<PerActuator>,
                  check: &dyn Fn(f64) -> bool,
                  need: &str|
     -> Result<Option<[f64; 6]>> {
        let Some(v) = v else { return Ok(None) };
        let field = format!("drive.{key}");
        let values = finite(&field, v.values())?;
        if let Some(i) = values.iter().position(|&x| !check(x)) {
            return Err(invalid(field, format!("must be {need}, got {} for actuator {}", values[i], i + 1)));
        }
        Ok(Some(values))
    };
    let positive = |key: &str, v: Option<PerActuator>| values(key, v, &|x| x > 0.0, "> 0");
    let fraction = |key: &str, v: Option<PerActuator>| values(key, v, &|x| x > 0.0 && x <= 1.0, "in (0, 1]");
    let ratio = positive("ratio", d.ratio)?.ok_or_else(|| {
        invalid("drive.ratio", "missing: motor radians per unit of the actuator coordinate".into())
    })?;
    let rotor =
        values("rotor_inertia", d.rotor_inertia, &|x| x >= 0.0, ">= 0 (0: no rotor)")?.unwrap_or([0.0; 6]);
    let efficiency = fraction("efficiency", d.efficiency)?.unwrap_or([1.0; 6]);
    let back = fraction("back_efficiency", d.back_efficiency)?.unwrap_or(efficiency);
    let electrics = [
        positive("torque_constant", d.torque_constant)?,
        positive("resistance", d.resistance)?,
        positive("voltage", d.voltage)?,
        positive("current_peak", d.current_peak)?,
        positive("current_continuous", d.current_continuous)?,
        positive("speed", d.speed)?,
    ];
    if let (Some(peak), Some(cont)) = (electrics[3], electrics[4])
        && let Some(i) = (0..6).find(|&i| cont[i] > peak[i])
    {
        return Err(invalid(
            "drive.current_continuous",
            format!(
                "{} A for actuator {} is above its peak current drive.current_peak = {} A",
                cont[i],
                i + 1,
                peak[i]
            ),
        ));
    }
    let scale = friction.map_or(FRICTION_VELOCITY_SCALE, |f| f.velocity_scale);
    Ok(Some(Drive::new(ratio, rotor, efficiency, back, electrics, scale)))
}

/// The actuators' ratings of a model file's `[limits]` section: N, m/s and m (N·m, rad/s and
/// rad for 6-RUS), each per actuator.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ratings {
    /// τ_max,i: |τ_i| ≤ τ_max,i.
    pub force: Option<[f64; 6]>,
    /// q̇_max,i: |q̇_i| ≤ q̇_max,i.
    pub speed: Option<[f64; 6]>,
    /// r_i: |δq_i| ≤ r_i.
    pub resolution: Option<[f64; 6]>,
}

/// The `[limits]` section, validated: every rating finite and > 0 (the resolved spec keeps it as
/// written).
fn ratings(spec: &ModelSpec) -> Result<Ratings> {
    let Some(l) = &spec.limits else { return Ok(Ratings::default()) };
    let values = |key: &str, v: Option<PerActuator>| -> Result<Option<[f64; 6]>> {
        let Some(v) = v else { return Ok(None) };
        let field = format!("limits.{key}");
        let values = finite(&field, v.values())?;
        if let Some(i) = values.iter().position(|&x| !(x > 0.0)) {
            return Err(invalid(field, format!("must be > 0, got {} for actuator {}", values[i], i + 1)));
        }
        Ok(Some(values))
    };
    Ok(Ratings {
        force: values("force", l.force)?,
        speed: values("speed", l.speed)?,
        resolution: values("resolution", l.resolution)?,
    })
}

/// Fails when a section that does not belong to the type is present.
fn forbid_sections(spec: &ModelSpec, kind: LegKind) -> Result<()> {
    let present = [
        ("actuator", spec.actuator.is_some(), kind == LegKind::Pus),
        ("link", spec.link.is_some(), kind != LegKind::Ups),
        ("cylinder", spec.cylinder.is_some(), kind == LegKind::Ups),
        ("piston", spec.piston.is_some(), kind == LegKind::Ups),
        ("crank", spec.crank.is_some(), kind == LegKind::Rus),
    ];
    match present.iter().find(|(_, given, belongs)| *given && !belongs) {
        Some((name, ..)) => Err(invalid(*name, format!("[{name}] does not belong to a {}", kind.name()))),
        None => Ok(()),
    }
}

/// The legs of a `[[legs]]` file.
#[allow(clippy::needless_range_loop)] // leg i's spec, key and error share the index
fn listed_legs(spec: &ModelSpec, legs: &[LegSpec], resolved: &mut ModelSpec) -> Result<(Legs, Vector6<f64>)> {
    let mech = required("mechanism", &spec.mechanism, "[mechanism] with home = [x, y, z, psi, theta, phi]")?;
    let kind = mech.kind.unwrap_or(KindSpec::Pus).kind();
    let home =
        Vector6::from(finite("mechanism.home", required("mechanism.home", &mech.home, "the home pose")?)?);
    if legs.len() != 6 {
        return Err(invalid("legs", format!("give exactly six [[legs]], got {}", legs.len())));
    }
    forbid_sections(spec, kind)?;
    let key = |i: usize, k: &str| format!("legs[{}].{k}", i + 1);
    // Keys every leg has, and keys of other types that must be absent.
    for (i, l) in legs.iter().enumerate() {
        let foreign: &[(&str, bool)] = match kind {
            LegKind::Pus => &[
                ("axis", l.axis.is_some()),
                ("crank_zero", l.crank_zero.is_some()),
                ("crank_length", l.crank_length.is_some()),
            ],
            LegKind::Ups => &[
                ("rail", l.rail.is_some()),
                ("link_length", l.link_length.is_some()),
                ("elbow", l.elbow.is_some()),
                ("axis", l.axis.is_some()),
                ("crank_zero", l.crank_zero.is_some()),
                ("crank_length", l.crank_length.is_some()),
            ],
            LegKind::Rus => &[("rail", l.rail.is_some())],
        };
        if let Some((k, _)) = foreign.iter().find(|(_, given)| *given) {
            let why = if *k == "elbow" { " (a 6-UPS leg has no branch)" } else { "" };
            return Err(invalid(key(i, k), format!("does not belong to a {} leg{why}", kind.name())));
        }
    }
    let common = |i: usize| -> Result<(Vector3<f64>, Vector3<f64>, [f64; 2])> {
        let l = &legs[i];
        let base =
            Vector3::from(finite(&key(i, "base"), required(&key(i, "base"), &l.base, "b_i in {B}, m")?)?);
        let platform = Vector3::from(finite(
            &key(i, "platform"),
            required(&key(i, "platform"), &l.platform, "p_i in {P}, m")?,
        )?);
        let s = stroke(&key(i, "stroke"), required(&key(i, "stroke"), &l.stroke, "[q_min, q_max]")?)?;
        Ok((base, platform, s))
    };
    let link = |i: usize| -> Result<Link> {
        let ls = spec.link.clone().ok_or_else(|| invalid("link", "missing section [link]".into()))?;
        let length = positive(
            &key(i, "link_length"),
            required(&key(i, "link_length"), &legs[i].link_length, "L_i, m")?,
        )?;
        let mass = positive("link.mass", required("link.mass", &ls.mass, "m_L, kg")?)?;
        let b_cm = required("link.com_offset", &ls.com_offset, "b_cm, m")?;
        link_com("link.com_offset", b_cm, length, Some(i + 1))?;
        let inertia = required("link.inertia", &ls.inertia, "[I_xx, I_yy, I_zz]")?;
        let perp = axisymmetric("link.inertia", inertia)?;
        Ok(Link::new(length, mass, b_cm, [inertia[0], perp]))
    };
    let built = match kind {
        LegKind::Pus => {
            let slider = positive(
                "actuator.mass",
                required("actuator.mass", &spec.actuator.as_ref().and_then(|a| a.mass), "m_A, kg")?,
            )?;
            let mut out = Vec::with_capacity(6);
            for i in 0..6 {
                let (base, platform, stroke) = common(i)?;
                let rail = unit(&key(i, "rail"), required(&key(i, "rail"), &legs[i].rail, "d_i in {B}")?)?;
                out.push(PusLeg {
                    base,
                    rail,
                    platform,
                    stroke,
                    elbow: elbow(&key(i, "elbow"), legs[i].elbow)?,
                    slider_mass: slider,
                    link: link(i)?,
                    joint_axis: None,
                });
            }
            Legs::Pus(out.try_into().expect("six legs"))
        }
        LegKind::Ups => {
            let body = |name: &str, b: &Option<LegBodySpec>| -> Result<LegBody> {
                let b = b.clone().ok_or_else(|| invalid(name, format!("missing section [{name}]")))?;
                let f = |k: &str| format!("{name}.{k}");
                let inertia = required(&f("inertia"), &b.inertia, "[I_xx, I_yy, I_zz]")?;
                Ok(LegBody {
                    mass: positive(&f("mass"), required(&f("mass"), &b.mass, "kg")?)?,
                    com_offset: non_negative(
                        &f("com_offset"),
                        required(&f("com_offset"), &b.com_offset, "m")?,
                    )?,
                    inertia_perp: axisymmetric(&f("inertia"), inertia)?,
                    inertia_axial: inertia[0],
                })
            };
            let (cylinder, piston) = (body("cylinder", &spec.cylinder)?, body("piston", &spec.piston)?);
            let mut out = Vec::with_capacity(6);
            for i in 0..6 {
                let (base, platform, stroke) = common(i)?;
                if stroke[0] <= 0.0 {
                    return Err(invalid(
                        key(i, "stroke"),
                        format!("the leg length range must be positive, got {stroke:?}"),
                    ));
                }
                out.push(UpsLeg {
                    base,
                    platform,
                    stroke,
                    cylinder: cylinder.clone(),
                    piston: piston.clone(),
                    joint_axis: None,
                });
            }
            Legs::Ups(out.try_into().expect("six legs"))
        }
        LegKind::Rus => {
            let c = spec.crank.clone().ok_or_else(|| invalid("crank", "missing section [crank]".into()))?;
            let crank = [
                positive(
                    "crank.inertia",
                    required("crank.inertia", &c.inertia, "kg m^2 about the motor axis")?,
                )?,
                non_negative("crank.mass", required("crank.mass", &c.mass, "kg")?)?,
                non_negative("crank.com_offset", required("crank.com_offset", &c.com_offset, "m")?)?,
            ];
            let parallel_axis = crank[1] * crank[2] * crank[2];
            if crank[0] < parallel_axis {
                return Err(invalid(
                    "crank.inertia",
                    format!(
                        "J = {} kg m^2 is below the parallel-axis term m e_c^2 = {parallel_axis} kg m^2: J is about \
                         the motor axis",
                        crank[0]
                    ),
                ));
            }
            let mut out = Vec::with_capacity(6);
            for i in 0..6 {
                let (base, platform, stroke) = common(i)?;
                let pi = std::f64::consts::PI;
                if stroke[0] <= -pi || stroke[1] > pi {
                    return Err(invalid(
                        key(i, "stroke"),
                        format!("must lie within (-pi, pi] rad, got {stroke:?}"),
                    ));
                }
                let l = &legs[i];
                let axis = unit(&key(i, "axis"), required(&key(i, "axis"), &l.axis, "k_i in {B}")?)?;
                let zero = Vector3::from(finite(
                    &key(i, "crank_zero"),
                    required(&key(i, "crank_zero"), &l.crank_zero, "e_i in {B}")?,
                )?);
                let normal = zero - axis * axis.dot(&zero);
                if normal.norm() <= 1e-9 * zero.norm().max(f64::MIN_POSITIVE) || zero.norm() == 0.0 {
                    return Err(invalid(key(i, "crank_zero"), "zero or parallel to the motor axis".into()));
                }
                let h = positive(
                    &key(i, "crank_length"),
                    required(&key(i, "crank_length"), &l.crank_length, "h_i, m")?,
                )?;
                let link = link(i)?;
                if crank[2] > h {
                    return Err(invalid(
                        "crank.com_offset",
                        format!("e_c = {} m lies beyond the crank of leg {} (h = {h} m)", crank[2], i + 1),
                    ));
                }
                out.push(RusLeg::new(
                    base,
                    axis,
                    normal.normalize(),
                    h,
                    platform,
                    stroke,
                    elbow(&key(i, "elbow"), l.elbow)?,
                    crank,
                    link,
                ));
            }
            Legs::Rus(out.try_into().expect("six legs"))
        }
    };
    let m = resolved.mechanism.get_or_insert_with(MechanismSpec::default);
    m.kind = Some(mech.kind.unwrap_or(KindSpec::Pus));
    Ok((built, home))
}
