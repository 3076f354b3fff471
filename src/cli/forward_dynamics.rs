//! `pardyn forward-dynamics`: pose, velocity and actuator forces `tau1..tau6` (and optionally an
//! external wrench) → platform acceleration `ddx..ddphi`.

use anyhow::Result;
use clap::Args;

use pardyn::dynamics::fast::forward_dynamics_checked;

use super::table::{ACCEL, Layout, POSE, RATE, WRENCH, numbered};
use super::{RowIo, six};

/// Arguments of `pardyn forward-dynamics`.
#[derive(Debug, Args)]
pub struct ForwardDynamicsArgs {
    #[command(flatten)]
    io: RowIo,
}

/// Runs the subcommand.
pub fn run(args: &ForwardDynamicsArgs) -> Result<()> {
    let model = args.io.model.load()?;
    let max_condition = args.io.condition_bound()?;
    let tau = numbered("tau");
    let mut required = [POSE, RATE].concat();
    required.extend(tau.iter().map(String::as_str));
    let layout = Layout {
        required,
        optional: vec![WRENCH.to_vec()],
        outputs: ACCEL.iter().map(|s| s.to_string()).collect(),
    };
    args.io.run(
        &layout,
        || (),
        |_, row, out| {
            let v = row.values();
            let wrench = row.group(0).map(|w| six(w, 0));
            let x_ddot = forward_dynamics_checked(
                &model,
                &six(v, 0),
                &six(v, 6),
                &six(v, 12),
                wrench.as_ref(),
                max_condition,
            )?;
            out.copy_from_slice(x_ddot.as_slice());
            Ok(())
        },
    )
}
