//! `pardyn export-mjcf`: writes the model as a MuJoCo MJCF file (see `pardyn::mjcf`).

use std::io::Write;

use anyhow::Result;
use clap::Args;

use super::OutputArg;

/// Arguments of `pardyn export-mjcf`.
#[derive(Debug, Args)]
pub struct ExportMjcfArgs {
    #[command(flatten)]
    io: OutputArg,
}

/// Runs the subcommand.
pub fn run(args: &ExportMjcfArgs) -> Result<()> {
    let model = args.io.model()?;
    args.io.write(|out| Ok(out.write_all(pardyn::mjcf::to_mjcf(&model).as_bytes())?))
}
