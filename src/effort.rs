//! Computational effort: the paper's Table 2 measured on pardyn's own code.
//!
//! Every count comes from running the model functions with the operation-counting scalar
//! [`Counted`]: there is no second, hand-counted copy of the model. The Lagrange column is the
//! Koditschek-form baseline of [`crate::lagrange::koditschek`] on the same scalar.
//!
//! Rows follow Table 2 (mobile platform, six actuators, one translating link, one rotating link,
//! total), with the kinematics every body needs (J_C, J_E and, for the momentum form, their rates;
//! for the Lagrange form, their partial derivatives) counted once in a row of its own, and
//! included in the totals. Further rows give the inertia matrix, gravity and whole calls.

use nalgebra::Vector6;

use crate::dynamics::paper::{
    self, PaperModel, actuators, gravity, links_rotation, links_translation, platform,
};
use crate::dynamics::{self, Workspace, forward_dynamics_fast, inverse_dynamics_fast};
use crate::error::Result;
use crate::kinematics::{PoseKinematics, RateKinematics};
use crate::lagrange::koditschek::{self, Body};
use crate::model::Model;
use crate::scalar::{Counted, Tally, count};

/// Additions, multiplications and divisions as the paper counts them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PaperCounts {
    /// Additions.
    pub add: u64,
    /// Multiplications.
    pub mul: u64,
    /// Divisions.
    pub div: u64,
}

/// One row of the comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// What is counted.
    pub label: &'static str,
    /// The paper's Lagrange count (Table 2), where the paper has one.
    pub paper_lagrange: Option<PaperCounts>,
    /// The paper's generalized-momentum count (Table 2), where the paper has one.
    pub paper_momentum: Option<PaperCounts>,
    /// pardyn's Lagrange (Koditschek) baseline, where it applies.
    pub lagrange: Option<Tally>,
    /// pardyn's generalized-momentum code.
    pub momentum: Tally,
}

/// The whole table.
#[derive(Debug, Clone, PartialEq)]
pub struct OpsTable {
    /// Coriolis and centripetal matrices (Table 2).
    pub coriolis: Vec<Row>,
    /// Inertia matrix, gravity and whole calls.
    pub further: Vec<Row>,
}

const fn paper(add: u64, mul: u64, div: u64) -> Option<PaperCounts> {
    Some(PaperCounts { add, mul, div })
}

/// A state of the RCID workspace at which to count (the counts do not depend on it).
pub fn generic_state(model: &Model) -> (Vector6<f64>, Vector6<f64>, Vector6<f64>) {
    let x = model.home_pose() + Vector6::new(0.0013, -0.0021, 0.0017, 0.11, -0.07, 0.09);
    let xd = Vector6::new(0.031, -0.027, 0.044, 0.63, -0.41, 0.52);
    let xdd = Vector6::new(0.7, -0.9, 1.3, 6.1, -4.3, 5.2);
    (x, xd, xdd)
}

fn counted(v: &Vector6<f64>) -> Vector6<Counted> {
    v.map(Counted::var)
}

/// Counts every row at the state (x, ẋ, ẍ).
pub fn operation_table(
    model: &Model,
    x: &Vector6<f64>,
    x_dot: &Vector6<f64>,
    x_ddot: &Vector6<f64>,
) -> Result<OpsTable> {
    let (x, xd, xdd) = (counted(x), counted(x_dot), counted(x_ddot));
    let pm = PaperModel::new(model)?;
    let pm = &pm;

    // Momentum form: shared kinematics, then each body's V_E (eqs. 33, 41, 55, 74).
    let (kin, gm_shared) = count(|| -> Result<_> {
        let pk = PoseKinematics::new(model, &x)?;
        let rk = RateKinematics::new(model, &pk, &xd)?;
        Ok((pk, rk))
    });
    let (pk, rk) = kin?;
    let (_, gm_platform) = count(|| platform::coriolis_matrix(pm, &pk, &rk));
    let (_, gm_actuators) = count(|| actuators::coriolis_matrix(pm, &pk, &rk));
    let (_, gm_link_t) = count(|| links_translation::link_coriolis_matrix(pm, &pk, &rk, 0));
    let (_, gm_link_r) = count(|| links_rotation::link_coriolis_matrix(pm, &pk, &rk, 0));
    let (_, gm_total) = count(|| -> Result<()> {
        let pk = PoseKinematics::new(model, &x)?;
        let rk = RateKinematics::new(model, &pk, &xd)?;
        let _ = platform::coriolis_matrix(pm, &pk, &rk)
            + actuators::coriolis_matrix(pm, &pk, &rk)
            + links_translation::coriolis_matrix(pm, &pk, &rk)
            + links_rotation::coriolis_matrix(pm, &pk, &rk);
        Ok(())
    });

    // Lagrange (Koditschek) form: kinematics with partial derivatives, then each body's V.
    let (pkj, lg_shared) = count(|| koditschek::jet_kinematics(model, &x));
    let pkj = pkj?;
    let lg_body = |body| count(|| koditschek::body_coriolis(pm, &pkj, body, &xd)).1;
    let (lg_platform, lg_actuators) = (lg_body(Body::Platform), lg_body(Body::Actuators));
    let (lg_link_t, lg_link_r) = (lg_body(Body::LinkTranslation(0)), lg_body(Body::LinkRotation(0)));
    let (_, lg_total) = count(|| -> Result<()> {
        let pkj = koditschek::jet_kinematics(model, &x)?;
        let mut partials = [nalgebra::Matrix6::zeros(); 6];
        for body in Body::all() {
            let d = koditschek::inertia_partials(pm, &pkj, body).1;
            for k in 0..6 {
                partials[k] += d[k];
            }
        }
        let _ = koditschek::christoffel_coriolis(&partials, &xd);
        Ok(())
    });

    let coriolis = vec![
        Row {
            label: "mobile platform",
            paper_lagrange: paper(310, 590, 0),
            paper_momentum: paper(94, 226, 0),
            lagrange: Some(lg_platform),
            momentum: gm_platform,
        },
        Row {
            label: "six actuators",
            paper_lagrange: paper(3028, 4403, 30),
            paper_momentum: paper(724, 940, 18),
            lagrange: Some(lg_actuators),
            momentum: gm_actuators,
        },
        Row {
            label: "one translating link",
            paper_lagrange: paper(751, 1579, 6),
            paper_momentum: paper(131, 279, 4),
            lagrange: Some(lg_link_t),
            momentum: gm_link_t,
        },
        Row {
            label: "one rotating link",
            paper_lagrange: paper(2180, 3711, 7),
            paper_momentum: paper(355, 664, 7),
            lagrange: Some(lg_link_r),
            momentum: gm_link_r,
        },
        Row {
            label: "shared kinematics",
            paper_lagrange: None,
            paper_momentum: None,
            lagrange: Some(lg_shared),
            momentum: gm_shared,
        },
        Row {
            label: "total",
            paper_lagrange: paper(20924, 36733, 108),
            paper_momentum: paper(3734, 6824, 84),
            lagrange: Some(lg_total),
            momentum: gm_total,
        },
    ];

    // Further rows.
    let (_, inertia) = count(|| -> Result<()> {
        let pk = PoseKinematics::new(model, &x)?;
        let _ = platform::inertia_matrix(pm, &pk)
            + actuators::inertia_matrix(pm, &pk)
            + links_translation::inertia_matrix(pm, &pk)
            + links_rotation::inertia_matrix(pm, &pk);
        Ok(())
    });
    let (_, gm_gravity) = count(|| -> Result<()> {
        let pk = PoseKinematics::new(model, &x)?;
        let _ = gravity::generalized_gravity(pm, &pk);
        Ok(())
    });
    let (_, lg_gravity) = count(|| -> Result<()> {
        let pkj = koditschek::jet_kinematics(model, &x)?;
        let _ = koditschek::gravity(pm, &pkj);
        Ok(())
    });
    let mut ws = Workspace::<Counted>::new(model);
    let (_, id_matrix) = count(|| paper::inverse_dynamics(model, &x, &xd, &xdd, None).map(|_| ()));
    let (_, id_breakdown) =
        count(|| dynamics::inverse_dynamics(model, &mut ws, &x, &xd, &xdd, None).map(|_| ()));
    let (_, id_fast) = count(|| inverse_dynamics_fast(model, &x, &xd, &xdd, None).map(|_| ()));
    let (_, id_lagrange) = count(|| koditschek::inverse_dynamics(model, &x, &xd, &xdd, None).map(|_| ()));
    let tau = inverse_dynamics_fast(model, &x, &xd, &xdd, None)?;
    let (_, fd_matrix) = count(|| paper::forward_dynamics(model, &x, &xd, &tau, None).map(|_| ()));
    let (_, fd_fast) = count(|| forward_dynamics_fast(model, &x, &xd, &tau, None).map(|_| ()));
    let none = |label, lagrange, momentum| Row {
        label,
        paper_lagrange: None,
        paper_momentum: None,
        lagrange,
        momentum,
    };
    let further = vec![
        none("inertia matrix I_E (with its kinematics; the same code serves both forms)", None, inertia),
        none("gravity G_E (with its kinematics)", Some(lg_gravity), gm_gravity),
        none(
            "inverse dynamics, whole call (momentum: the paper's matrix form)",
            Some(id_lagrange),
            id_matrix,
        ),
        none("inverse dynamics with the breakdown by body group", None, id_breakdown),
        none("inverse dynamics, fast path", None, id_fast),
        none("forward dynamics, matrix form", None, fd_matrix),
        none("forward dynamics, fast path", None, fd_fast),
    ];
    Ok(OpsTable { coriolis, further })
}

/// The fast-path counts of one model (any leg type): the pose stage, inverse dynamics (fast and
/// with the breakdown) and forward dynamics, at a state of its task workspace.
pub fn fast_path_rows(model: &Model) -> Result<Vec<Row>> {
    let (x, xd, xdd) = sample_states(model, 1)[0];
    let tau = inverse_dynamics_fast(model, &x, &xd, &xdd, None)?;
    let (x, xd, xdd, tau) = (counted(&x), counted(&xd), counted(&xdd), counted(&tau));
    let (pose, pose_counts) = count(|| PoseKinematics::new(model, &x).map(|_| ()));
    pose?;
    let (id, id_fast) = count(|| inverse_dynamics_fast(model, &x, &xd, &xdd, None).map(|_| ()));
    id?;
    let mut ws = Workspace::<Counted>::new(model);
    let (_, id_breakdown) =
        count(|| dynamics::inverse_dynamics(model, &mut ws, &x, &xd, &xdd, None).map(|_| ()));
    let (fd, fd_fast) = count(|| forward_dynamics_fast(model, &x, &xd, &tau, None).map(|_| ()));
    fd?;
    let row =
        |label, momentum| Row { label, paper_lagrange: None, paper_momentum: None, lagrange: None, momentum };
    Ok(vec![
        row("pose kinematics (IK, J_C, J_E, checks)", pose_counts),
        row("inverse dynamics, fast path", id_fast),
        row("inverse dynamics with the breakdown", id_breakdown),
        row("forward dynamics, fast path", fd_fast),
    ])
}

/// `n` states spread over the model's task workspace ([`crate::task_space::task_workspace`]; for
/// the RCID the paper's: platform centre in the 10 mm ball around home, rotation up to 15° about
/// any axis) with velocities up to 20 r/s and 3 rad/s and accelerations up to 400 r/s² and
/// 40 rad/s² (0.2 m/s and 4 m/s² for the RCID): a deterministic low-discrepancy (Weyl) sequence,
/// so that benchmarks and counts always see the same states.
pub fn sample_states(model: &Model, n: usize) -> Vec<(Vector6<f64>, Vector6<f64>, Vector6<f64>)> {
    use nalgebra::{Rotation3, Unit, Vector3};
    // Fractional parts of k·α for 18 irrational α (square roots of primes) give 18 coordinates.
    const PRIMES: [f64; 18] =
        [2., 3., 5., 7., 11., 13., 17., 19., 23., 29., 31., 37., 41., 43., 47., 53., 59., 61.];
    let home = model.home_pose();
    let [radius, angle] = crate::task_space::task_workspace(model);
    let home_r = crate::kinematics::rotation(home[3], home[4], home[5]);
    let (v, a) = (20.0 * radius, 400.0 * radius);
    (1..=n)
        .map(|k| {
            let u: [f64; 18] = std::array::from_fn(|j| 2.0 * (k as f64 * PRIMES[j].sqrt()).fract() - 1.0);
            let d = Vector3::new(u[0], u[1], u[2]);
            let offset = if d.norm() > 1.0 { d / d.norm() } else { d } * radius;
            let axis = Vector3::new(u[3], u[4], u[5] + 1e-3);
            let r = Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle * u[6].abs()).into_inner();
            let e = crate::kinematics::euler_angles(&(r * home_r));
            let x = Vector6::new(home[0] + offset.x, home[1] + offset.y, home[2] + offset.z, e.x, e.y, e.z);
            let xd = Vector6::new(v * u[7], v * u[8], v * u[9], 3.0 * u[10], 3.0 * u[11], 3.0 * u[12]);
            let xdd = Vector6::new(a * u[13], a * u[14], a * u[15], 40.0 * u[16], 40.0 * u[17], 40.0 * u[0]);
            (x, xd, xdd)
        })
        .collect()
}
