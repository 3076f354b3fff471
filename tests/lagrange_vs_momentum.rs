//! The generalized-momentum model against an independent formulation: Lagrange's equations from
//! the energies of all bodies, by automatic differentiation (pardyn::lagrange).

use super::common;

use common::*;
use nalgebra::Vector6;
use pardyn::{Workspace, equation_of_motion, inverse_dynamics, lagrange};
use proptest::prelude::*;

/// The bar: agreement to a relative 1e-9. Both sides are exact (analytic derivatives vs
/// automatic differentiation), so the difference is rounding only (≤ 6e-16 observed on both models): 1e-9 is the
/// contract, and a wrong term in either model shows up orders of magnitude above it.
const LAGRANGE_RELATIVE: f64 = 1e-9;

fn check(
    model: &pardyn::Model,
    x: Vector6<f64>,
    xd: Vector6<f64>,
    xdd: Vector6<f64>,
) -> Result<(), TestCaseError> {
    let lag = lagrange::dynamics(model, &x, &xd, &xdd).unwrap();
    let mut ws = Workspace::new(model);
    let forces = *inverse_dynamics(model, &mut ws, &x, &xd, &xdd, None).unwrap();
    let eom = equation_of_motion(model, &x, &xd).unwrap();
    let d_force = rel_diff(forces.f_e.as_slice(), lag.force.as_slice(), 0.0);
    prop_assert!(
        d_force < LAGRANGE_RELATIVE,
        "generalized force differs by {d_force:e}: GM {} vs Lagrange {}",
        forces.f_e,
        lag.force
    );
    let d_inertia = rel_diff(eom.i_e.as_slice(), lag.inertia.as_slice(), 0.0);
    prop_assert!(d_inertia < LAGRANGE_RELATIVE, "I_E differs by {d_inertia:e}");
    let d_gravity = rel_diff(eom.g_e.as_slice(), lag.gravity.as_slice(), 0.0);
    prop_assert!(d_gravity < LAGRANGE_RELATIVE, "G_E differs by {d_gravity:e}");
    // The actuator forces follow from f through the same J_E; compare them too, as a user would.
    let tau_lag = ws.pose.actuator_forces(&lag.force);
    let d_tau = rel_diff(forces.tau.as_slice(), tau_lag.as_slice(), 0.0);
    prop_assert!(d_tau < LAGRANGE_RELATIVE, "tau differs by {d_tau:e}");
    Ok(())
}

proptest! {
    #![proptest_config(seeded(48))]

    #[test]
    fn rcid_agrees_with_lagrange((x, xd, xdd) in state(rcid().home_pose())) {
        check(&rcid(), x, xd, xdd)?;
    }

    #[test]
    fn other_model_agrees_with_lagrange((x, xd, xdd) in state(other().home_pose())) {
        check(&other(), x, xd, xdd)?;
    }

    #[test]
    fn a_platform_with_its_centre_of_mass_off_p_agrees_with_lagrange((x, xd, xdd) in state(other().home_pose())) {
        check(&other_with_offset_com(), x, xd, xdd)?;
    }
}

#[test]
fn velocity_terms_alone_agree_with_lagrange() {
    // With ẍ = 0 and no gravity contribution the comparison isolates V_E ẋ (the part the paper's
    // operation count is about), which the random states above mix with larger inertial terms.
    let mut all = models();
    // The platform's centre of mass off P adds the blocks m [ρ̇]× of d/dt I_P|B to V_E.
    all.push(("other, centre of mass off P", other_with_offset_com()));
    for (name, model) in all {
        let x = model.home_pose() + Vector6::new(0.004, -0.003, 0.002, 0.1, -0.12, 0.08);
        let xd = Vector6::new(0.15, -0.1, 0.2, 2.0, -3.0, 1.5);
        let zero = Vector6::zeros();
        let lag = lagrange::dynamics(&model, &x, &xd, &zero).unwrap();
        let eom = equation_of_motion(&model, &x, &xd).unwrap();
        let gm = eom.v_e * xd;
        let lag_v = lag.force - lag.gravity;
        let d = rel_diff(gm.as_slice(), lag_v.as_slice(), 0.0);
        assert!(d < LAGRANGE_RELATIVE, "{name}: V_E xdot differs by {d:e}: {gm} vs {lag_v}");
    }
}

/// The Koditschek-form baseline forms V differently (Christoffel symbols of ∂I/∂x by jets) but
/// V ẋ, G and τ must be the same vectors as the generalized-momentum model's: rounding only.
const KODITSCHEK_RELATIVE: f64 = 1e-10;

proptest! {
    #![proptest_config(seeded(24))]

    #[test]
    fn koditschek_baseline_agrees((x, xd, xdd) in state(rcid().home_pose())) {
        use pardyn::lagrange::koditschek::{self, Body};
        for (name, model) in models() {
            let x = x + (model.home_pose() - rcid().home_pose());
            let mut ws = Workspace::new(&model);
            let tau = inverse_dynamics(&model, &mut ws, &x, &xd, &xdd, None).unwrap().tau;
            let tau_k = koditschek::inverse_dynamics(&model, &x, &xd, &xdd, None).unwrap();
            let d = rel_diff(tau_k.as_slice(), tau.as_slice(), 0.0);
            prop_assert!(d < KODITSCHEK_RELATIVE, "{name}: tau {d:e}");
            // Body by body, V ẋ of the Christoffel form equals V_E ẋ of the momentum form.
            let eom = equation_of_motion(&model, &x, &xd).unwrap();
            let pkj = koditschek::jet_kinematics(&model, &x).unwrap();
            let pm = pardyn::dynamics::paper::PaperModel::new(&model).unwrap();
            let pairs = [
                (Body::Platform, eom.platform.v_e),
                (Body::Actuators, eom.actuators.v_e),
            ];
            for (body, v_gm) in pairs {
                let v_k = koditschek::body_coriolis(&pm, &pkj, body, &xd);
                let d = rel_diff((v_k * xd).as_slice(), (v_gm * xd).as_slice(), 1e-9);
                prop_assert!(d < KODITSCHEK_RELATIVE, "{name}: {body:?} {d:e}");
            }
            let mut link_t = Vector6::zeros();
            let mut link_r = Vector6::zeros();
            for i in 0..6 {
                link_t += koditschek::body_coriolis(&pm, &pkj, Body::LinkTranslation(i), &xd) * xd;
                link_r += koditschek::body_coriolis(&pm, &pkj, Body::LinkRotation(i), &xd) * xd;
            }
            prop_assert!(rel_diff(link_t.as_slice(), (eom.links_translation.v_e * xd).as_slice(), 1e-9) < KODITSCHEK_RELATIVE);
            prop_assert!(rel_diff(link_r.as_slice(), (eom.links_rotation.v_e * xd).as_slice(), 1e-9) < KODITSCHEK_RELATIVE);
            let g = koditschek::gravity(&pm, &pkj);
            prop_assert!(rel_diff(g.as_slice(), eom.g_e.as_slice(), 0.0) < KODITSCHEK_RELATIVE);
        }
    }
}
