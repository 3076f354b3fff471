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

/// The input columns that `inverse-dynamics` computed from the accelerations this command
/// replaces: the actuator accelerations `ddl1..ddl6` and the breakdown's shares `tau_*` (with new
/// accelerations they no longer add up to the input's τ unless that τ is unchanged). Copied
/// through, they would sit beside the new `ddx..ddphi` and contradict them. The motor columns are
/// functions of τ and the rates alone, which the command reads, and stay.
fn from_the_accelerations(name: &str) -> bool {
    let numbered = |prefix: &str| {
        name.strip_prefix(prefix).is_some_and(|k| matches!(k, "1" | "2" | "3" | "4" | "5" | "6"))
    };
    numbered("ddl") || (name.starts_with("tau_") && name.len() > 4)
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
        stale: Some(from_the_accelerations),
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
