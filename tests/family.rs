//! Every leg type against an independent formulation, on deliberately non-symmetric models
//! (perturbed joints, inclined rails and axes, offset payload with products of inertia, tilted
//! gravity): Lagrange's equations from the energies (positions only, derivatives by automatic
//! differentiation), forward∘inverse dynamics, and the breakdown against the fast path.

use super::common;

use common::*;
use pardyn::{Workspace, forward_dynamics_fast, inverse_dynamics, inverse_dynamics_fast, lagrange};
use proptest::prelude::*;

/// The bar of the family issue for the momentum model against Lagrange: both are exact, so only
/// rounding separates them (the RCID agrees to 6e-16).
const LAGRANGE_RELATIVE: f64 = 1e-9;
/// Forward∘inverse dynamics: a Cholesky and an LU solve of well-conditioned 6×6 systems.
const ROUND_TRIP_RELATIVE: f64 = 1e-10;

proptest! {
    #![proptest_config(seeded(16))]

    #[test]
    fn momentum_model_equals_lagrange_on_every_type(i in 0usize..3, (x, xd, xdd) in scaled_state(&skewed("hexaglide"), 1.0, 1.0)) {
        let (name, model) = &family()[i];
        // The strategy is drawn on one model; map the state onto this model's scale and home.
        let [x, xd, xdd] = mapped(&skewed("hexaglide"), model, (x, xd, xdd));
        let tau = inverse_dynamics_fast(model, &x, &xd, &xdd, None).unwrap_or_else(|e| panic!("{name}: {e}"));
        let lag = lagrange::dynamics(model, &x, &xd, &xdd).unwrap();
        let pk = pardyn::kinematics::PoseKinematics::new(model, &x).unwrap();
        let f_e = pk.j_e().tr_mul(&tau);
        let d = rel_diff(f_e.as_slice(), lag.force.as_slice(), 0.0);
        prop_assert!(d < LAGRANGE_RELATIVE, "{name}: J_E^T tau vs Lagrange {d:e}: {f_e} vs {}", lag.force);
        // Forward dynamics gives ẍ back.
        let back = forward_dynamics_fast(model, &x, &xd, &tau, None).unwrap();
        prop_assert!(rel_diff(back.as_slice(), xdd.as_slice(), 1.0) < ROUND_TRIP_RELATIVE, "{name}: FD(ID) {back} vs {xdd}");
        // The breakdown adds up to the fast path's τ.
        let mut ws = Workspace::new(model);
        let f = *inverse_dynamics(model, &mut ws, &x, &xd, &xdd, None).unwrap();
        let sum = f.platform + f.legs[0] + f.legs[1] + f.legs[2] + f.gravity + f.wrench + f.friction + f.rotors;
        prop_assert!(rel_diff(sum.as_slice(), tau.as_slice(), 1e-9) < ROUND_TRIP_RELATIVE, "{name}: breakdown");
    }
}
