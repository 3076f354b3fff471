//! Many states at once, in parallel with rayon (one thread per core; each call is independent
//! and needs no shared scratch).

use nalgebra::Vector6;
use rayon::prelude::*;

use super::inverse_dynamics_fast;
use crate::error::Result;
use crate::model::Model;

/// One inverse-dynamics query: pose, rate, acceleration.
pub type Query = (Vector6<f64>, Vector6<f64>, Vector6<f64>);

/// τ for every query, on rayon's current thread pool, writing into `out` (same length as
/// `queries`). Stops at an error and returns the first one met (by index order of the failing
/// chunk; which error is reported when several rows fail is not specified).
pub fn inverse_dynamics_batch(model: &Model, queries: &[Query], out: &mut [Vector6<f64>]) -> Result<()> {
    assert_eq!(queries.len(), out.len(), "one output per query");
    out.par_iter_mut().zip(queries.par_iter()).with_min_len(256).try_for_each(|(o, (x, xd, xdd))| {
        *o = inverse_dynamics_fast(model, x, xd, xdd, None)?;
        Ok(())
    })
}
