//! Design sweeps: a model's geometry varied over a grid of parameters, with the workspace and
//! conditioning (and, for actuator ratings, force capability) of every design.
//!
//! A design is the model file with some geometric parameters changed ([`Parameter`], applied by
//! [`apply`]); radii and the link length are factors on the model's own values (1 = as built),
//! angles are offsets in rad. Legs are taken in pairs (1, 2), (3, 4), (5, 6), as the presets and
//! the RCID shorthand number them: a half-angle offset turns the odd leg of each pair by −δ about
//! z_B and the even one by +δ, widening each pair's gap by 2δ.

use nalgebra::{Rotation3, Vector3};
use rayon::prelude::*;

use super::workspace::{self, Map};
use super::{ActuatorLimits, Assessment, Criteria, assess};
use crate::error::{Error, Result};
use crate::model::{Model, ModelSpec};

/// A geometric parameter of a design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Parameter {
    /// Factor on the horizontal distance of every base-side point (rail origin, U-joint, motor)
    /// from z_B.
    BaseRadius,
    /// Factor on the horizontal distance of every platform joint from P's z axis.
    PlatformRadius,
    /// Offset of the base joints' half-angle, rad: leg 2k−1 turns by −δ, leg 2k by +δ about z_B,
    /// with its rail, motor axis and crank.
    BaseHalfAngle,
    /// Offset of the platform joints' half-angle, rad.
    PlatformHalfAngle,
    /// Factor on every link length (6-PUS, 6-RUS).
    LinkLength,
    /// Tilt of every rail (6-PUS, `[[legs]]` models), rad: a positive angle raises the rail's
    /// elevation towards z_B (about d_i × z_B); a rail along z_B tilts outwards instead, in the
    /// plane of z_B and its base point.
    RailInclination,
}

impl Parameter {
    /// Every parameter, in the order of [`Parameter::name`]s in messages.
    pub const ALL: [Parameter; 6] = [
        Parameter::BaseRadius,
        Parameter::PlatformRadius,
        Parameter::BaseHalfAngle,
        Parameter::PlatformHalfAngle,
        Parameter::LinkLength,
        Parameter::RailInclination,
    ];

    /// The name on the command line and in the CSV.
    pub fn name(self) -> &'static str {
        match self {
            Parameter::BaseRadius => "base_radius",
            Parameter::PlatformRadius => "platform_radius",
            Parameter::BaseHalfAngle => "base_half_angle",
            Parameter::PlatformHalfAngle => "platform_half_angle",
            Parameter::LinkLength => "link_length",
            Parameter::RailInclination => "rail_inclination",
        }
    }

    /// The parameter of a name.
    pub fn from_name(name: &str) -> Option<Parameter> {
        Parameter::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The value that leaves the design as built (1 for factors, 0 for angles).
    pub fn neutral(self) -> f64 {
        match self {
            Parameter::BaseRadius | Parameter::PlatformRadius | Parameter::LinkLength => 1.0,
            _ => 0.0,
        }
    }
}

fn radial(v: &mut [f64; 3], factor: f64) {
    v[0] *= factor;
    v[1] *= factor;
}

fn turn(v: &mut [f64; 3], angle: f64) {
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), angle) * Vector3::from(*v);
    *v = [r.x, r.y, r.z];
}

fn unsupported(p: Parameter, why: &str) -> Error {
    Error::InvalidModel { field: p.name().into(), reason: why.into() }
}

/// The spec of the design: `spec` with each parameter set to its value.
pub fn apply(spec: &ModelSpec, values: &[(Parameter, f64)]) -> Result<ModelSpec> {
    let mut out = spec.clone();
    for &(p, v) in values {
        if !v.is_finite() {
            return Err(Error::NonFinite { field: "design parameter", value: v });
        }
        if let Some(g) = out.geometry.as_mut() {
            // The RCID shorthand has these as keys (the resolved spec has every key).
            let field = |x: &mut Option<f64>, f: &dyn Fn(f64) -> f64| -> Result<()> {
                let Some(value) = x.as_mut() else {
                    return Err(unsupported(p, "the model file lacks the key"));
                };
                *value = f(*value);
                Ok(())
            };
            match p {
                Parameter::BaseRadius => field(&mut g.base_radius, &|r| r * v)?,
                Parameter::PlatformRadius => field(&mut g.platform_radius, &|r| r * v)?,
                Parameter::BaseHalfAngle => field(&mut g.base_half_angle, &|a| a + v)?,
                Parameter::PlatformHalfAngle => field(&mut g.platform_half_angle, &|a| a + v)?,
                Parameter::LinkLength => field(&mut g.link_length, &|l| l * v)?,
                Parameter::RailInclination => {
                    return Err(unsupported(
                        p,
                        "the [geometry] shorthand has vertical rails; write the model with [[legs]]",
                    ));
                }
            }
            continue;
        }
        let legs = out.legs.as_mut().ok_or_else(|| unsupported(p, "the model has no legs to vary"))?;
        for (i, leg) in legs.iter_mut().enumerate() {
            let sign = if i % 2 == 0 { -1.0 } else { 1.0 };
            match p {
                Parameter::BaseRadius => leg.base.iter_mut().for_each(|b| radial(b, v)),
                Parameter::PlatformRadius => leg.platform.iter_mut().for_each(|q| radial(q, v)),
                Parameter::BaseHalfAngle => {
                    for w in [&mut leg.base, &mut leg.rail, &mut leg.axis, &mut leg.crank_zero]
                        .into_iter()
                        .flatten()
                    {
                        turn(w, sign * v);
                    }
                }
                Parameter::PlatformHalfAngle => leg.platform.iter_mut().for_each(|q| turn(q, sign * v)),
                Parameter::LinkLength => match leg.link_length.as_mut() {
                    Some(l) => *l *= v,
                    None => return Err(unsupported(p, "the legs have no link (a 6-UPS)")),
                },
                Parameter::RailInclination => {
                    let (Some(rail), Some(base)) = (leg.rail.as_mut(), leg.base.as_ref()) else {
                        return Err(unsupported(p, "only 6-PUS legs have rails"));
                    };
                    let d = Vector3::from(*rail);
                    let elevation = d.cross(&Vector3::z());
                    let r = if elevation.norm() > 1e-9 * d.norm() {
                        // About d × z_B: a positive angle raises the rail towards z_B.
                        Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(elevation), v) * d
                    } else {
                        // A rail along z_B tilts outwards, in the plane of z_B and its base point.
                        let radial = Vector3::new(base[0], base[1], 0.0);
                        if radial.norm() == 0.0 {
                            return Err(unsupported(p, "a vertical rail on z_B has no outward direction"));
                        }
                        Rotation3::from_axis_angle(
                            &nalgebra::Unit::new_normalize(radial.cross(&Vector3::z())),
                            -v,
                        ) * d
                    };
                    *rail = [r.x, r.y, r.z];
                }
            }
        }
    }
    Ok(out)
}

/// What a design achieves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// The constant-orientation workspace at the home orientation, connected to home, m³.
    pub volume: f64,
    /// Its boundary volume (the bound of the volume's error), m³.
    pub volume_bound: f64,
    /// κ at home.
    pub condition_home: f64,
    /// The worst κ over the workspace's cells.
    pub condition_worst: f64,
    /// The smallest worst-direction force over the workspace's cells, N (N·m), with a force
    /// rating.
    pub force_min: Option<f64>,
}

/// A design's verdict: its metrics, or why it is not a usable model.
pub type Outcome = std::result::Result<Metrics, String>;

/// The metrics of `model` on a grid of about `cells` cells, with the criteria and ratings given.
pub fn metrics(model: &Model, cells: f64, criteria: &Criteria, limits: &ActuatorLimits) -> Result<Metrics> {
    let home = model.home_pose();
    let o = [Vector3::new(home[3], home[4], home[5])];
    let grid = workspace::grid_of_about(model, &o, criteria, cells)?;
    let p = Vector3::new(home[0], home[1], home[2]);
    let (map, _): (Map, bool) = workspace::map(model, &grid, &o, criteria)?.connected_to(&p);
    let condition_home = match assess(model, &home, &Criteria { max_condition: f64::INFINITY, ..*criteria })?
    {
        Assessment::Usable { conditioning, .. } => conditioning.condition,
        Assessment::Limited(l) => {
            return Err(Error::InvalidModel {
                field: "mechanism.home".into(),
                reason: format!("home is limited: {l}"),
            });
        }
    };
    let condition_worst = map.condition_range().map_or(condition_home, |(_, hi)| hi);
    let force_min = limits.force.map(|_| {
        workspace::capabilities(model, &map, &o[0], criteria, limits)
            .iter()
            .filter_map(|c| c.and_then(|c| c.force).map(|e| e.value))
            .fold(f64::INFINITY, f64::min)
    });
    Ok(Metrics {
        volume: map.volume(),
        volume_bound: map.boundary_volume(),
        condition_home,
        condition_worst,
        force_min,
    })
}

/// Every design of the grid `axes` (each parameter with its values; the product of them), in
/// order (the last axis varies fastest), evaluated in parallel.
pub fn sweep(
    spec: &ModelSpec,
    axes: &[(Parameter, Vec<f64>)],
    cells: f64,
    criteria: &Criteria,
    limits: &ActuatorLimits,
) -> Vec<(Vec<(Parameter, f64)>, Outcome)> {
    let mut designs: Vec<Vec<(Parameter, f64)>> = vec![vec![]];
    for (p, values) in axes {
        designs = designs
            .into_iter()
            .flat_map(|d| values.iter().map(move |&v| d.iter().copied().chain([(*p, v)]).collect()))
            .collect();
    }
    designs
        .into_par_iter()
        .map(|d| {
            let outcome = apply(spec, &d)
                .and_then(|s| Model::from_spec(&s))
                .and_then(|m| metrics(&m, cells, criteria, limits))
                .map_err(|e| e.to_string());
            (d, outcome)
        })
        .collect()
}
