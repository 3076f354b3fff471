//! `pardyn model`: prints a model in the model-file format (the built-in RCID by default), so the
//! output serves as a template; with `--preset NAME` a complete, explicit model file of a preset
//! (with the comments that say where its numbers come from); with `--model FILE` it validates
//! that file and prints it resolved.

use std::io::Write;

use anyhow::Result;
use clap::Args;

use super::OutputArg;

/// Arguments of `pardyn model`.
#[derive(Debug, Args)]
pub struct ModelArgs {
    #[command(flatten)]
    io: OutputArg,
    /// A built-in model: rcid, hexaglide, gough-stewart (6-UPS motion simulator), servo-hexapod
    /// (6-RUS).
    #[arg(long, value_name = "NAME", conflicts_with = "model")]
    preset: Option<String>,
}

/// Runs the subcommand.
pub fn run(args: &ModelArgs) -> Result<()> {
    let text = match &args.preset {
        Some(name) => pardyn::model::preset_text(name)?.to_string(),
        None => args.io.model()?.spec().to_toml(),
    };
    args.io.write(|out| Ok(out.write_all(text.as_bytes())?))
}
