//! CSV in and out for the row-wise subcommands.
//!
//! Columns are found by name. Input columns that a command does not overwrite are copied through
//! unchanged (so a `t` column survives); the command's own columns are appended. Numbers are
//! written in the shortest form that reads back to the same `f64`. Every numeric input is checked:
//! a missing column, an empty or non-numeric field, or NaN/infinity is an error naming the line and
//! the column. Results are written only once every row has succeeded, so a failed run leaves no
//! partial output.

use std::io::{Read, Write};

use anyhow::{Context, Result, anyhow, bail};
use csv::{ReaderBuilder, StringRecord, WriterBuilder};

use pardyn::number::shortest;

/// The six pose columns.
pub const POSE: [&str; 6] = ["x", "y", "z", "psi", "theta", "phi"];
/// The six pose-rate columns.
pub const RATE: [&str; 6] = ["dx", "dy", "dz", "dpsi", "dtheta", "dphi"];
/// The six pose-acceleration columns.
pub const ACCEL: [&str; 6] = ["ddx", "ddy", "ddz", "ddpsi", "ddtheta", "ddphi"];
/// The optional external wrench on the platform (force, moment; in {B}, at P).
pub const WRENCH: [&str; 6] = ["fx", "fy", "fz", "mx", "my", "mz"];

/// `prefix1..prefix6`.
pub fn numbered(prefix: &str) -> Vec<String> {
    (1..=6).map(|i| format!("{prefix}{i}")).collect()
}

/// Which columns a command reads.
pub struct Layout<'a> {
    /// Columns every row must have.
    pub required: Vec<&'a str>,
    /// Groups of columns that are optional, but all-or-none (such as the wrench).
    pub optional: Vec<Vec<&'a str>>,
    /// Columns the command writes (appended; an input column of the same name is replaced).
    pub outputs: Vec<String>,
}

/// The numeric fields of one input row.
pub struct Row<'r> {
    required: &'r [f64],
    optional: &'r [Option<Vec<f64>>],
}

impl Row<'_> {
    /// The required columns, in the order of `Layout::required`.
    pub fn values(&self) -> &[f64] {
        self.required
    }
    /// Optional group `k`, if the input has it.
    pub fn group(&self, k: usize) -> Option<&[f64]> {
        self.optional[k].as_deref()
    }
}

pub fn parse_field(text: &str, line: u64, column: &str) -> Result<f64> {
    let t = text.trim();
    if t.is_empty() {
        bail!("line {line}, column `{column}`: empty value");
    }
    let v: f64 = t.parse().map_err(|_| anyhow!("line {line}, column `{column}`: `{t}` is not a number"))?;
    if !v.is_finite() {
        bail!("line {line}, column `{column}`: `{t}` is not a finite number");
    }
    Ok(v)
}

/// Reads all rows from `input`, computes each with `compute`, and writes the table to `output`.
/// `compute` returns the output values of a row, in the order of `layout.outputs`.
pub fn process(
    input: impl Read,
    output: impl Write,
    layout: &Layout,
    mut compute: impl FnMut(&Row) -> Result<Vec<f64>>,
) -> Result<()> {
    let mut reader = ReaderBuilder::new().has_headers(true).from_reader(input);
    let headers = reader.headers().context("cannot read the CSV header")?.clone();
    let names: Vec<&str> = headers.iter().map(str::trim).collect();
    for (k, name) in names.iter().enumerate() {
        if names[..k].contains(name) {
            bail!("the CSV header names column `{name}` twice");
        }
    }
    let find = |c: &str| names.iter().position(|n| *n == c);
    let missing: Vec<&str> = layout.required.iter().copied().filter(|c| find(c).is_none()).collect();
    if !missing.is_empty() {
        bail!(
            "missing column(s) {} (found: {})",
            missing.iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(", "),
            names.join(", ")
        );
    }
    let required: Vec<usize> = layout.required.iter().map(|c| find(c).expect("checked above")).collect();
    let mut optional: Vec<Option<Vec<usize>>> = Vec::new();
    for group in &layout.optional {
        let found: Vec<Option<usize>> = group.iter().map(|c| find(c)).collect();
        if found.iter().all(Option::is_some) {
            optional.push(Some(found.into_iter().flatten().collect()));
        } else if found.iter().any(Option::is_some) {
            let absent: Vec<&str> =
                group.iter().zip(&found).filter(|(_, f)| f.is_none()).map(|(c, _)| *c).collect();
            bail!(
                "the optional columns {} go together, but {} missing",
                group.join(", "),
                absent.iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(", ") + " are"
            );
        } else {
            optional.push(None);
        }
    }
    // Input columns copied through: all but those the command writes.
    let kept: Vec<usize> =
        (0..names.len()).filter(|&k| !layout.outputs.iter().any(|o| o == names[k])).collect();

    let mut out_rows: Vec<(StringRecord, Vec<f64>)> = Vec::new();
    let mut record = StringRecord::new();
    let mut required_values = vec![0.0; required.len()];
    loop {
        let more = reader.read_record(&mut record).map_err(|e| anyhow!("malformed CSV: {e}"))?;
        if !more {
            break;
        }
        let line = record.position().map_or(0, |p| p.line());
        for (slot, &k) in required_values.iter_mut().zip(&required) {
            *slot = parse_field(&record[k], line, names[k])?;
        }
        let mut optional_values = Vec::with_capacity(optional.len());
        for group in &optional {
            optional_values.push(match group {
                Some(cols) => Some(
                    cols.iter()
                        .map(|&k| parse_field(&record[k], line, names[k]))
                        .collect::<Result<Vec<f64>>>()?,
                ),
                None => None,
            });
        }
        let row = Row { required: &required_values, optional: &optional_values };
        let values = compute(&row).with_context(|| format!("line {line}"))?;
        if let Some((k, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            bail!(
                "line {line}: column `{}` came out as {v}; refusing to write a non-finite value",
                layout.outputs[k]
            );
        }
        out_rows.push((kept.iter().map(|&k| &record[k]).collect(), values));
    }

    let mut writer = WriterBuilder::new().from_writer(output);
    let mut header: Vec<&str> = kept.iter().map(|&k| &headers[k]).collect();
    header.extend(layout.outputs.iter().map(String::as_str));
    writer.write_record(&header)?;
    let mut fields: Vec<String> = Vec::new();
    for (passthrough, values) in &out_rows {
        fields.clear();
        fields.extend(passthrough.iter().map(str::to_owned));
        fields.extend(values.iter().map(|&v| shortest(v)));
        writer.write_record(&fields)?;
    }
    writer.flush()?;
    Ok(())
}
