//! `pardyn forward-kinematics`: actuator positions `l1..l6` → pose `x,y,z,psi,theta,phi`, by
//! Newton–Raphson from the home pose, or from the guess columns `x..phi` when the input has them.

use anyhow::Result;
use clap::Args;

use pardyn::kinematics::{ForwardKinematicsOptions, forward_kinematics_from};

use super::table::{Layout, POSE, numbered};
use super::{RowIo, six};

/// Arguments of `pardyn forward-kinematics`.
#[derive(Debug, Args)]
pub struct ForwardKinematicsArgs {
    #[command(flatten)]
    io: RowIo,
    /// Convergence tolerance on max |l_i(x) − l_i|, m.
    #[arg(long, default_value_t = 1e-12)]
    tolerance: f64,
}

/// Runs the subcommand.
pub fn run(args: &ForwardKinematicsArgs) -> Result<()> {
    if !(args.tolerance.is_finite() && args.tolerance > 0.0) {
        anyhow::bail!("--tolerance must be a positive number of metres, got {}", args.tolerance);
    }
    let model = args.io.model.load()?;
    let names = numbered("l");
    let layout = Layout {
        required: names.iter().map(String::as_str).collect(),
        optional: vec![POSE.to_vec()],
        outputs: POSE.iter().map(|s| s.to_string()).collect(),
    };
    let options = ForwardKinematicsOptions { tolerance: args.tolerance, ..Default::default() };
    args.io.run(
        &layout,
        || (),
        |_, row, out| {
            let guess = row.group(0).map_or(model.home_pose(), |g| six(g, 0));
            let x = forward_kinematics_from(&model, &six(row.values(), 0), &guess, &options)?;
            out.copy_from_slice(x.as_slice());
            Ok(())
        },
    )
}
