//! The command-line program: a thin layer over the library, one module per subcommand.

pub mod bench;
pub mod demo;
pub mod export_mjcf;
pub mod forward_dynamics;
pub mod forward_kinematics;
pub mod inverse_dynamics;
pub mod inverse_kinematics;
pub mod model;
pub mod ops;
pub mod plots;
pub mod run;
pub mod simulate;
pub mod table;
pub mod trajectory;

use std::fs::File;
use std::io::{self, BufReader, BufWriter, Read, Write};
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use nalgebra::Vector6;

use pardyn::Model;

/// Options shared by every subcommand.
#[derive(Debug, Args)]
pub struct Io {
    /// Input CSV file (default: standard input).
    #[arg(long, short, value_name = "FILE")]
    pub input: Option<PathBuf>,
    /// Output file (default: standard output).
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub model: ModelArg,
}

/// The `--model` option.
#[derive(Debug, Args)]
pub struct ModelArg {
    /// Model file in TOML, or `preset:NAME` for a built-in model (rcid, hexaglide, gough-stewart,
    /// servo-hexapod); default: the built-in RCID. `pardyn model --preset NAME` prints one to edit.
    #[arg(long, short, value_name = "FILE.toml")]
    pub model: Option<PathBuf>,
}

impl Io {
    /// The model named by `--model`, validated, or the built-in RCID.
    pub fn model(&self) -> Result<Model> {
        self.model.load()
    }
}

impl ModelArg {
    /// The model named by `--model`, validated, or the built-in RCID.
    pub fn load(&self) -> Result<Model> {
        match &self.model {
            None => Ok(Model::rcid()),
            Some(path) if path.to_str().is_some_and(|p| p.starts_with("preset:")) => {
                let name = &path.to_str().expect("checked")["preset:".len()..];
                Model::preset(name).with_context(|| format!("preset {name}"))
            }
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("cannot read the model file {}", path.display()))?;
                Model::from_toml(&text).with_context(|| format!("model file {}", path.display()))
            }
        }
    }
}

impl Io {
    /// The input stream.
    pub fn reader(&self) -> Result<Box<dyn Read>> {
        Ok(match &self.input {
            None => Box::new(io::stdin().lock()),
            Some(path) => Box::new(BufReader::new(
                File::open(path).with_context(|| format!("cannot open the input {}", path.display()))?,
            )),
        })
    }

    /// The output stream.
    pub fn writer(&self) -> Result<Box<dyn Write>> {
        Ok(match &self.output {
            None => Box::new(io::stdout().lock()),
            Some(path) => Box::new(BufWriter::new(
                File::create(path).with_context(|| format!("cannot create the output {}", path.display()))?,
            )),
        })
    }
}

/// Six consecutive values of a slice as a vector.
pub fn six(values: &[f64], start: usize) -> Vector6<f64> {
    Vector6::from_column_slice(&values[start..start + 6])
}
