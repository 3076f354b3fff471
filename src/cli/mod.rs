//! The command-line program: a thin layer over the library, one module per subcommand.

#[cfg(feature = "arrow")]
pub mod arrow_table;
pub mod bench;
pub mod capability;
pub mod check;
pub mod control;
pub mod controller;
pub mod demo;
pub mod excite;
pub mod export_mjcf;
pub mod files;
pub mod forward_dynamics;
pub mod forward_kinematics;
pub mod identify;
pub mod inverse_dynamics;
pub mod inverse_kinematics;
pub mod model;
pub mod ops;
pub mod plant;
pub mod plots;
pub mod run;
pub mod simulate;
pub mod sweep;
pub mod table;
pub mod trajectory;
pub mod view;
pub mod workspace;

use std::io::{IsTerminal, Write};
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use nalgebra::Vector6;

use pardyn::Model;

use files::Sink;
use table::{Layout, OnError, Row, SkippedRows};

/// A size in bytes as people read it: `3.2 GB`.
pub fn human_bytes(bytes: f64) -> String {
    let (value, unit) = match bytes {
        b if b >= 1e12 => (b / 1e12, "TB"),
        b if b >= 1e9 => (b / 1e9, "GB"),
        b if b >= 1e6 => (b / 1e6, "MB"),
        b if b >= 1e3 => (b / 1e3, "kB"),
        b => (b, "B"),
    };
    format!("{value:.1} {unit}")
}

/// Writes `text` to standard output, returning the error a closed pipe or a full disk gives
/// (`print!` would panic): `main` ends quietly on a broken pipe and reports any other.
pub fn say(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())?;
    out.flush()?;
    Ok(())
}

/// Input, output and model of the row commands (one output row per input row).
#[derive(Debug, Args)]
pub struct RowIo {
    /// Input CSV file (an Arrow IPC file if named `.arrow`, `.feather` or `.ipc`, a Parquet file
    /// if named `.parquet` or `.pq`); `-` or omitted: standard input, CSV.
    #[arg(long, short, value_name = "FILE")]
    pub input: Option<PathBuf>,
    /// Output CSV file (Arrow IPC or Parquet by the same extensions), replaced only when the
    /// command succeeds (a failed run leaves it as it was); `-` or omitted: standard output, CSV,
    /// where rows stream and a failure ends the stream with a non-zero exit status. The input
    /// itself is refused.
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// What to do with a row that cannot be computed: `stop` (exit status 1) or `skip` it,
    /// writing every good row, reporting each bad one on standard error and exiting with status
    /// 3 if any was skipped.
    #[arg(long, value_enum, default_value = "stop")]
    pub on_error: OnError,
    /// The largest conditioning index κ of a pose (J_C with its angular columns divided by the
    /// characteristic length): a pose above it is refused, naming κ, as the analysis commands
    /// call it unusable (`inf`: no bound). Near a platform singularity forces and accelerations
    /// are amplified by κ.
    #[arg(long, default_value_t = pardyn::analysis::MAX_CONDITION, value_name = "KAPPA")]
    pub max_condition: f64,
    #[command(flatten)]
    pub model: ModelArg,
}

impl RowIo {
    /// The `--max-condition` bound, checked: a number ≥ 1 (κ is never below 1), or inf.
    pub fn condition_bound(&self) -> Result<f64> {
        pardyn::analysis::condition_bound(self.max_condition).context("--max-condition")
    }
}

/// Output and model of the commands that write one file.
#[derive(Debug, Args)]
pub struct OutputArg {
    /// Output file, replaced only when the command succeeds; `-` or omitted: standard output.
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

    /// The model file, when it is one (not a preset).
    pub fn path(&self) -> Option<&std::path::Path> {
        self.model.as_deref().filter(|p| !p.to_str().is_some_and(|p| p.starts_with("preset:")))
    }
}

impl OutputArg {
    /// The model named by `--model`.
    pub fn model(&self) -> Result<Model> {
        self.model.load()
    }

    /// Writes the whole output with `write`, atomically when it is a file (never over the model file).
    pub fn write(&self, write: impl FnOnce(&mut Sink) -> Result<()>) -> Result<()> {
        let inputs: Vec<&std::path::Path> = self.model.path().into_iter().collect();
        let mut sink = Sink::open(self.output.as_deref(), &inputs)?;
        write(&mut sink)?;
        sink.commit()
    }
}

impl RowIo {
    /// Streams the input through `compute` (see [`table::process_rows`]) into the output, which is put
    /// in place only if the run succeeds (or, with `--on-error skip`, when it ends).
    pub fn run<S>(
        &self,
        layout: &Layout,
        scratch: impl Fn() -> S + Sync,
        compute: impl Fn(&mut S, &Row, &mut [f64]) -> Result<()> + Sync,
    ) -> Result<()> {
        let width = layout.outputs.len();
        self.run_rows(layout, scratch, |s, row, values| {
            values.resize(width, 0.0);
            compute(s, row, values)
        })
    }

    /// As [`RowIo::run`], with any number of output rows per input row ([`table::process_rows`]).
    pub fn run_rows<S>(
        &self,
        layout: &Layout,
        scratch: impl Fn() -> S + Sync,
        compute: impl Fn(&mut S, &Row, &mut Vec<f64>) -> Result<()> + Sync,
    ) -> Result<()> {
        let mut inputs: Vec<&std::path::Path> = self.input.as_deref().into_iter().collect();
        inputs.extend(self.model.path());
        let columnar_in = columnar(self.input.as_deref());
        let columnar_out = columnar(self.output.as_deref());
        #[cfg(not(feature = "arrow"))]
        if columnar_in.is_some() || columnar_out.is_some() {
            anyhow::bail!(
                "this pardyn was built without its `arrow` feature: Arrow and Parquet files cannot be read or \
                 written"
            );
        }
        // Refused before the input is opened and before anything is created.
        let mut sink = Sink::open(self.output.as_deref(), &inputs)?;
        let bar = match files::source_len(self.input.as_deref()) {
            Some(len) if len > (32 << 20) && std::io::stderr().is_terminal() => {
                let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
                bar.set_style(
                    ProgressStyle::with_template("[{bar:40}] {bytes}/{total_bytes} ({eta} left)")
                        .expect("valid template")
                        .progress_chars("=> "),
                );
                bar
            }
            _ => ProgressBar::hidden(),
        };
        let mut report = |message: &str| {
            bar.suspend(|| {
                let mut err = std::io::stderr().lock();
                writeln!(err, "pardyn: skipped: {message}").ok();
            })
        };
        let progress = |bytes: u64| bar.set_position(bytes);
        let handling = table::Handling { on_error: self.on_error, report: &mut report, progress: &progress };
        let counts = match (self.input.as_deref(), columnar_in, columnar_out) {
            #[cfg(feature = "arrow")]
            (Some(path), Some(format), out) => {
                arrow_table::process_batches(path, format, &mut sink, out, layout, handling, scratch, compute)
            }
            #[cfg(feature = "arrow")]
            (_, _, Some(format)) => files::source(self.input.as_deref()).and_then(|source| {
                arrow_table::csv_to_arrow(source, &mut sink, format, layout, handling, scratch, compute)
            }),
            _ => files::source(self.input.as_deref()).and_then(|source| {
                table::process_rows(source, &mut sink, layout, handling, scratch, compute)
            }),
        };
        bar.finish_and_clear();
        let counts = counts?;
        sink.commit()?;
        if counts.skipped > 0 {
            return Err(
                SkippedRows { skipped: counts.skipped, rows: counts.rows, written: counts.written }.into()
            );
        }
        Ok(())
    }
}

/// A columnar file's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Columnar {
    /// The Arrow IPC file format (Feather v2).
    Arrow,
    /// Apache Parquet.
    Parquet,
}

impl Columnar {
    /// The format's name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Columnar::Arrow => "Arrow",
            Columnar::Parquet => "Parquet",
        }
    }
}

/// The columnar format `path` names by its extension (any case): `.arrow`, `.feather`, `.ipc`
/// an Arrow IPC file, `.parquet`, `.pq` a Parquet file; without the `arrow` feature such a file
/// is refused by [`RowIo::run_rows`] rather than read as CSV.
fn columnar(path: Option<&std::path::Path>) -> Option<Columnar> {
    let e = path.and_then(std::path::Path::extension)?;
    let is = |names: &[&str]| names.iter().any(|x| e.eq_ignore_ascii_case(x));
    if is(&["arrow", "feather", "ipc"]) {
        Some(Columnar::Arrow)
    } else if is(&["parquet", "pq"]) {
        Some(Columnar::Parquet)
    } else {
        None
    }
}

/// Six consecutive values of a slice as a vector.
pub fn six(values: &[f64], start: usize) -> Vector6<f64> {
    Vector6::from_column_slice(&values[start..start + 6])
}

/// The comma-separated numbers of option `option`, one per name of `names` (for messages: which
/// value is wrong).
pub fn parse_numbers(option: &str, text: &str, names: &[&str]) -> Result<Vec<f64>> {
    let values: Vec<&str> = text.split(',').map(str::trim).collect();
    if values.len() != names.len() {
        const COUNTS: [&str; 7] = ["no", "one", "two", "three", "four", "five", "six"];
        anyhow::bail!(
            "{option} takes {} value{} {}; got {}: `{text}`",
            COUNTS.get(names.len()).copied().unwrap_or("several"),
            if names.len() == 1 { "" } else { "s" },
            names.join(","),
            values.len()
        );
    }
    values
        .iter()
        .zip(names)
        .map(|(v, name)| {
            v.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| anyhow::anyhow!("{option}: {name} = `{v}` is not a finite number"))
        })
        .collect()
}

/// The actuator ratings of a command: each flag given (`--force-limit`, `--speed-limit`,
/// `--resolution`), else the model file's `[limits]` value; and `--hold-weight`.
pub fn ratings(
    model: &pardyn::Model,
    force: Option<&str>,
    speed: Option<&str>,
    resolution: Option<&str>,
    hold_weight: bool,
) -> Result<pardyn::analysis::ActuatorLimits> {
    let file = model.ratings();
    let parse = |option: &str, v: Option<&str>, file: Option<[f64; 6]>| {
        v.map(|t| parse_per_actuator(option, t)).transpose().map(|flag| flag.or(file))
    };
    let limits = pardyn::analysis::ActuatorLimits {
        force: parse("--force-limit", force, file.force)?,
        speed: parse("--speed-limit", speed, file.speed)?,
        resolution: parse("--resolution", resolution, file.resolution)?,
        hold_weight,
    };
    if hold_weight && limits.force.is_none() {
        anyhow::bail!(
            "--hold-weight takes off the weight from the force ratings: give --force-limit, or `force` in \
             the model file's [limits]"
        );
    }
    Ok(limits)
}

/// An actuator rating: one positive value for all six actuators, or six comma-separated ones.
pub fn parse_per_actuator(option: &str, text: &str) -> Result<[f64; 6]> {
    let names = table::numbered("actuator ");
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let values = if text.contains(',') {
        parse_numbers(option, text, &names)?
    } else {
        parse_numbers(option, text, &names[..1])?
    };
    if let Some((k, v)) = values.iter().enumerate().find(|(_, v)| !(**v > 0.0)) {
        anyhow::bail!("{option}: {} = {v} must be positive", names[k]);
    }
    Ok(match values.len() {
        1 => [values[0]; 6],
        _ => std::array::from_fn(|k| values[k]),
    })
}
