//! The task workspace: a ball of radius r about the home position and any rotation up to an angle
//! α from the home orientation (`[mechanism] workspace = [r, α]`). The demo, the built-in
//! trajectories, the benchmarks' sample states and the checks use it. When the model file gives
//! none, [`find`] searches for the largest one that stays usable.
//!
//! "Usable" is checked on a fixed set of probe poses: the 26 directions of a cube's faces, edges
//! and corners at the full radius (home orientation); rotations by the full angle about the same
//! 26 axes (home position); and 14 × 14 combinations of a face-or-corner direction and a rotation,
//! at full and at half size. A probe passes when its pose is reachable, inside every stroke, away
//! from leg, Euler and platform singularities, and the scaled J_C's condition number stays within
//! [`CONDITION_GROWTH`] times its value at home. The search bisects the radius alone, then the
//! angle alone, then a common factor on both; the result is [`MARGIN`] of what the probes allow,
//! since directions between the probes are not checked.

use nalgebra::{Rotation3, Unit, Vector3, Vector6};

use crate::kinematics::{PoseKinematics, euler_angles, orientation::rotation};
use crate::model::Model;

/// The largest growth of the scaled J_C's condition number over its value at home that a usable
/// pose may have (10: about one decimal digit of force resolution lost against home).
pub const CONDITION_GROWTH: f64 = 10.0;

/// The fraction of the probed limits that [`find`] reports (directions between the probes may
/// limit slightly earlier).
pub const MARGIN: f64 = 0.9;

/// Bisection steps of each search (2⁻²⁴ of the bracket).
const BISECTIONS: usize = 24;

/// The largest rotation angle searched, rad (well inside the Euler singularity at 90°).
const MAX_ANGLE: f64 = 1.2;

/// What the search found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Found {
    /// Radius of the position ball, m.
    pub radius: f64,
    /// Rotation angle, rad.
    pub angle: f64,
    /// The radius alone could reach (orientation at home), before the common factor, m.
    pub radius_alone: f64,
    /// The angle alone could reach (position at home), before the common factor, rad.
    pub angle_alone: f64,
}

/// The model's task workspace [r (m), α (rad)]: the file's, or the one [`find`] finds.
pub fn task_workspace(model: &Model) -> [f64; 2] {
    model.workspace().unwrap_or_else(|| {
        let f = find(model);
        [f.radius, f.angle]
    })
}

/// The 26 unit directions of a cube's face centres, edges and corners.
fn directions() -> Vec<Vector3<f64>> {
    let mut out = Vec::with_capacity(26);
    for i in -1..=1 {
        for j in -1..=1 {
            for k in -1..=1 {
                if (i, j, k) != (0, 0, 0) {
                    out.push(Vector3::new(i as f64, j as f64, k as f64).normalize());
                }
            }
        }
    }
    out
}

/// The pose at offset `d` (m) from home, rotated by `angle` about `axis` from the home orientation.
pub fn pose_at(model: &Model, d: &Vector3<f64>, axis: &Vector3<f64>, angle: f64) -> Vector6<f64> {
    let home = model.home_pose();
    let r0 = rotation(home[3], home[4], home[5]);
    let r = Rotation3::from_axis_angle(&Unit::new_normalize(*axis), angle).into_inner() * r0;
    let e = euler_angles(&r);
    Vector6::new(home[0] + d.x, home[1] + d.y, home[2] + d.z, e.x, e.y, e.z)
}

/// Whether the probe poses of a workspace [r, α] are all usable.
pub fn usable(model: &Model, radius: f64, angle: f64) -> bool {
    let limit = CONDITION_GROWTH * home_condition(model);
    let ok = |x: Vector6<f64>| PoseKinematics::new(model, &x).is_ok_and(|pk| pk.condition_number() <= limit);
    let dirs = directions();
    let z = Vector3::z();
    if !dirs.iter().all(|d| ok(pose_at(model, &(d * radius), &z, 0.0))) {
        return false;
    }
    if !dirs.iter().all(|a| ok(pose_at(model, &Vector3::zeros(), a, angle))) {
        return false;
    }
    // Face centres and corners: the 6 + 8 extreme directions.
    let extreme: Vec<&Vector3<f64>> =
        dirs.iter().filter(|d| d.iter().filter(|c| c.abs() > 1e-12).count() != 2).collect();
    [1.0, 0.5].iter().all(|s| {
        extreme.iter().all(|d| extreme.iter().all(|a| ok(pose_at(model, &(*d * (radius * s)), a, angle * s))))
    })
}

fn home_condition(model: &Model) -> f64 {
    PoseKinematics::new(model, &model.home_pose())
        .expect("a validated model's home is regular")
        .condition_number()
}

/// The largest `v` in [0, hi] (hi grown ×2 while usable, up to `cap`) with `pass(v)`.
fn bisect(mut hi: f64, cap: f64, pass: impl Fn(f64) -> bool) -> f64 {
    let mut lo = 0.0;
    while hi < cap && pass(hi) {
        lo = hi;
        hi = (hi * 2.0).min(cap);
    }
    if pass(hi) {
        return hi;
    }
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if pass(mid) { lo = mid } else { hi = mid }
    }
    lo
}

/// The largest task workspace about home whose probes are usable (see the module docs).
pub fn find(model: &Model) -> Found {
    let ell = model.mechanism().characteristic_length;
    let radius_alone = bisect(0.1 * ell, 10.0 * ell, |r| usable(model, r, 0.0));
    let angle_alone = bisect(0.1, MAX_ANGLE, |a| usable(model, 0.0, a));
    let factor = bisect(1.0, 1.0, |f| usable(model, f * radius_alone, f * angle_alone));
    Found {
        radius: MARGIN * factor * radius_alone,
        angle: MARGIN * factor * angle_alone,
        radius_alone,
        angle_alone,
    }
}
