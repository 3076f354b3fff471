//! `pardyn inverse-kinematics`: pose `x,y,z,psi,theta,phi` → actuator positions `l1..l6`.

use anyhow::Result;
use clap::Args;

use super::table::{Layout, POSE, numbered, process};
use super::{Io, six};

/// Arguments of `pardyn inverse-kinematics`.
#[derive(Debug, Args)]
pub struct InverseKinematicsArgs {
    #[command(flatten)]
    io: Io,
}

/// Runs the subcommand.
pub fn run(args: &InverseKinematicsArgs) -> Result<()> {
    let model = args.io.model()?;
    let layout = Layout { required: POSE.to_vec(), optional: vec![], outputs: numbered("l") };
    process(args.io.reader()?, args.io.writer()?, &layout, |row| {
        let l = pardyn::inverse_kinematics(&model, &six(row.values(), 0))?;
        Ok(l.as_slice().to_vec())
    })
}
