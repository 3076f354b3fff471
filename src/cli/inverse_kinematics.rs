//! `pardyn inverse-kinematics`: pose `x,y,z,psi,theta,phi` → actuator positions `l1..l6`.

use anyhow::Result;
use clap::Args;

use super::table::{Layout, POSE, numbered};
use super::{RowIo, six};

/// Arguments of `pardyn inverse-kinematics`.
#[derive(Debug, Args)]
pub struct InverseKinematicsArgs {
    #[command(flatten)]
    io: RowIo,
}

/// Runs the subcommand.
pub fn run(args: &InverseKinematicsArgs) -> Result<()> {
    let model = args.io.model.load()?;
    let max_condition = args.io.condition_bound()?;
    let layout =
        Layout { required: POSE.to_vec(), optional: vec![], outputs: numbered("l"), ..Default::default() };
    args.io.run(
        &layout,
        || (),
        |_, row, out| {
            let pk = pardyn::PoseKinematics::new(&model, &six(row.values(), 0))?;
            pk.check_condition(max_condition)?;
            out.copy_from_slice(pk.l.as_slice());
            Ok(())
        },
    )
}
