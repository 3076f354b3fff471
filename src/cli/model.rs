//! `pardyn model`: prints a model in the model-file format (the built-in RCID by default), so the
//! output serves as a template; with `--model FILE` it validates that file and prints it resolved.

use std::io::Write;

use anyhow::Result;
use clap::Args;

use super::Io;

/// Arguments of `pardyn model`.
#[derive(Debug, Args)]
pub struct ModelArgs {
    #[command(flatten)]
    io: Io,
}

/// Runs the subcommand.
pub fn run(args: &ModelArgs) -> Result<()> {
    let model = args.io.model()?;
    let mut out = args.io.writer()?;
    out.write_all(model.spec().to_toml().as_bytes())?;
    out.flush()?;
    Ok(())
}
