//! What a 3D view of the mechanism draws, as data: the fixed parts (base joints, rails, motors,
//! cylinders), and for each frame the moving points (each leg's actuated-joint point u_i and
//! platform joint s_i, the platform's pose), with the actuator coordinates and forces. The
//! `pardyn view` page renders it with three.js; nothing here depends on the renderer.
//!
//! Every length is in metres in {B}. The camera is a pinhole looking at the mechanism from
//! above and in front; the page uses it as given, so a test can project a point with it and find
//! it on a screenshot.

use nalgebra::{Vector3, Vector6};
use serde::Serialize;

use crate::error::Result;
use crate::kinematics::PoseKinematics;
use crate::legs::Legs;
use crate::model::Model;

/// The camera's field of view (vertical), degrees.
pub const CAMERA_FOV_DEG: f64 = 35.0;

/// The direction the camera looks from, towards the mechanism (front right, above).
const CAMERA_FROM: [f64; 3] = [1.0, -1.7, 1.4];

/// How far beyond the mechanism's bounding sphere the camera stands, as a factor of the distance
/// that just fits it in the field of view.
const CAMERA_MARGIN: f64 = 1.15;

/// A pinhole camera: at `position`, looking at `target`, z of {B} up.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Camera {
    /// Where the camera is, m.
    pub position: [f64; 3],
    /// The point it looks at, m.
    pub target: [f64; 3],
    /// The up direction.
    pub up: [f64; 3],
    /// Vertical field of view, degrees.
    pub fov_deg: f64,
}

/// The fixed part of one leg.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum Guide {
    /// 6-PUS: the rail the slider runs on, from q_min to q_max.
    Rail {
        /// The rail at q_min, m.
        start: [f64; 3],
        /// The rail at q_max, m.
        end: [f64; 3],
    },
    /// 6-UPS: the cylinder, hinged at its universal joint.
    Cylinder {
        /// The universal joint u_i, m.
        base: [f64; 3],
        /// The length of the cylinder body drawn from u_i along the leg, m.
        length: f64,
    },
    /// 6-RUS: the motor, its axis and the crank's length.
    Motor {
        /// The crank's centre on the motor axis, m.
        centre: [f64; 3],
        /// The unit motor axis.
        axis: [f64; 3],
        /// The crank length h, m.
        crank_length: f64,
    },
}

/// One instant: the platform pose and the legs' moving points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Frame {
    /// Time, s.
    pub t: f64,
    /// The pose x, y, z (m), ψ, θ, φ (rad).
    pub x: [f64; 6],
    /// ᴮR_P, row by row.
    pub r: [f64; 9],
    /// Each leg's actuated-joint point u_i (slider, universal joint, crank end), m.
    pub u: [[f64; 3]; 6],
    /// Each leg's platform joint s_i, m.
    pub s: [[f64; 3]; 6],
    /// The actuator coordinates q_i (m, or rad for 6-RUS).
    pub q: [f64; 6],
    /// The actuator forces τ_i, when known (N, or N·m for 6-RUS).
    pub tau: Option<[f64; 6]>,
}

/// Points of a workspace map, each with a value (a capability measure) or a label (the limiting
/// constraint), or both.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorkspaceMap {
    /// Positions of P, m.
    pub points: Vec<[f64; 3]>,
    /// What `values` are (a column name), if any.
    pub value_name: Option<String>,
    /// One value per point.
    pub values: Option<Vec<f64>>,
    /// One label per point.
    pub labels: Option<Vec<String>>,
}

/// Everything a view draws.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scene {
    /// "6-PUS", "6-UPS" or "6-RUS".
    pub kind: &'static str,
    /// Unit of q_i.
    pub coordinate_unit: &'static str,
    /// Unit of τ_i.
    pub force_unit: &'static str,
    /// The radius of the mechanism's bounding sphere about the camera target, m (for sizes).
    pub size: f64,
    /// ℓ, the characteristic length (mean distance of the platform joints from P), m.
    pub characteristic_length: f64,
    /// The legs' base points b_i in {B} (rail origin, universal joint, crank centre), m.
    pub base: [[f64; 3]; 6],
    /// The platform joints p_i in {P}, m.
    pub platform: [[f64; 3]; 6],
    /// The fixed part of each leg.
    pub guides: Vec<Guide>,
    /// The camera.
    pub camera: Camera,
    /// The frames, in time order (one for a single pose).
    pub frames: Vec<Frame>,
    /// A workspace map, if any.
    pub workspace: Option<WorkspaceMap>,
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl Scene {
    /// The scene of `model`, with no frame yet; the camera frames the mechanism at home and over
    /// its whole stroke.
    pub fn new(model: &Model) -> Result<Scene> {
        let m = model.mechanism();
        let home = PoseKinematics::new(model, &model.home_pose())?;
        let [q_min, _] = m.stroke(0);
        let guides: Vec<Guide> = match &m.legs {
            Legs::Pus(l) => l
                .iter()
                .map(|g| Guide::Rail {
                    start: arr(&(g.base + g.rail * g.stroke[0])),
                    end: arr(&(g.base + g.rail * g.stroke[1])),
                })
                .collect(),
            // The cylinder body: most of the shortest leg, so that the piston always shows.
            Legs::Ups(l) => {
                l.iter().map(|g| Guide::Cylinder { base: arr(&g.base), length: 0.6 * q_min }).collect()
            }
            Legs::Rus(l) => l
                .iter()
                .map(|g| Guide::Motor {
                    centre: arr(&g.base),
                    axis: arr(&g.axis),
                    crank_length: g.crank_length,
                })
                .collect(),
        };
        let mut points: Vec<Vector3<f64>> = (0..6).map(|i| m.base_point(i)).collect();
        points.extend((0..6).map(|i| home.b_p_i[i] + home.x.fixed_rows::<3>(0)));
        for g in &guides {
            if let Guide::Rail { start, end } = g {
                points.extend([Vector3::from(*start), Vector3::from(*end)]);
            }
        }
        let target = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
        let size = points.iter().map(|p| (p - target).norm()).fold(0.0, f64::max);
        let half_fov = (CAMERA_FOV_DEG / 2.0).to_radians();
        let distance = CAMERA_MARGIN * size / half_fov.sin();
        let position = target + Vector3::from(CAMERA_FROM).normalize() * distance;
        let kind = m.kind();
        Ok(Scene {
            kind: kind.name(),
            coordinate_unit: kind.coordinate_unit(),
            force_unit: kind.force_unit(),
            size,
            characteristic_length: m.characteristic_length,
            base: std::array::from_fn(|i| arr(&m.base_point(i))),
            platform: std::array::from_fn(|i| arr(&m.platform_point(i))),
            guides,
            camera: Camera {
                position: arr(&position),
                target: arr(&target),
                up: [0.0, 0.0, 1.0],
                fov_deg: CAMERA_FOV_DEG,
            },
            frames: Vec::new(),
            workspace: None,
        })
    }

    /// Adds the frame of pose `x` at time `t` (the pose must be reachable: the error names the
    /// leg), with the actuator forces if known.
    pub fn push(
        &mut self,
        model: &Model,
        t: f64,
        x: &Vector6<f64>,
        tau: Option<&Vector6<f64>>,
    ) -> Result<()> {
        let pk = PoseKinematics::new(model, x)?;
        let p = Vector3::new(x[0], x[1], x[2]);
        let r = pk.b_r_p;
        self.frames.push(Frame {
            t,
            x: std::array::from_fn(|i| x[i]),
            r: std::array::from_fn(|k| r[(k / 3, k % 3)]),
            u: std::array::from_fn(|i| arr(&pk.legs[i].u)),
            s: std::array::from_fn(|i| arr(&(p + pk.b_p_i[i]))),
            q: std::array::from_fn(|i| pk.l[i]),
            tau: tau.map(|f| std::array::from_fn(|i| f[i])),
        });
        Ok(())
    }
}
