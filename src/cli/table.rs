//! CSV in and out for the row-wise subcommands, streamed.
//!
//! Columns are found by name. Input columns that a command does not overwrite are copied through
//! unchanged (so a `t` column survives); the command's own columns are appended. Numbers are
//! written in the shortest form that reads back to the same `f64`. Every numeric input is checked:
//! a missing column, an empty or non-numeric field, or NaN/infinity is an error naming the line and
//! the column.
//!
//! The input is streamed in blocks of whole records; the records of a batch of blocks are parsed,
//! computed and formatted in parallel, written in their input order while the next batch is read.
//! Memory is bounded by the batch ([`BLOCK_BYTES`] × [`BATCH_BLOCKS`] of input, about as much
//! output), whatever the length of the input.
//!
//! Line numbers are those of the file as an editor shows them: every line feed counts (CRLF is one
//! line ending), blank and whitespace-only lines are skipped but counted.
//!
//! The records are split here rather than by the `csv` crate's reader, which is serial (one core
//! parses every field) and whose line numbers drift after CRLF endings and blank lines. The split
//! honours RFC 4180 quotes (a quoted field may hold commas and line breaks); a record that holds a
//! quote is then parsed by the `csv` crate itself.

use std::collections::HashMap;
use std::io::{Read, Write};
use std::ops::Range;

use anyhow::{Result, anyhow, bail};
use clap::ValueEnum;
use rayon::prelude::*;

use pardyn::number::write_shortest;

/// The six pose columns.
pub const POSE: [&str; 6] = ["x", "y", "z", "psi", "theta", "phi"];
/// The six pose-rate columns.
pub const RATE: [&str; 6] = ["dx", "dy", "dz", "dpsi", "dtheta", "dphi"];
/// The six pose-acceleration columns.
pub const ACCEL: [&str; 6] = ["ddx", "ddy", "ddz", "ddpsi", "ddtheta", "ddphi"];
/// The actuator forces (N, or N·m for 6-RUS).
pub const TAU: [&str; 6] = ["tau1", "tau2", "tau3", "tau4", "tau5", "tau6"];
/// The optional external wrench on the platform (force, moment; in {B}, at P).
pub const WRENCH: [&str; 6] = ["fx", "fy", "fz", "mx", "my", "mz"];

/// Input bytes per parallel task (a block ends at a record end; a longer record makes its block
/// longer).
pub const BLOCK_BYTES: usize = 1 << 16;
/// Blocks computed in parallel while the next batch is read.
pub const BATCH_BLOCKS: usize = 8;

/// `prefix1..prefix6`.
pub fn numbered(prefix: &str) -> Vec<String> {
    (1..=6).map(|i| format!("{prefix}{i}")).collect()
}

/// Fails unless the time `t` on line `line` comes after the previous row's (`last`).
pub fn increasing(line: u64, t: f64, last: Option<&f64>) -> Result<()> {
    match last {
        Some(&last) if t <= last => {
            bail!("line {line}: t = {t} s does not increase (the row before is at {last} s)")
        }
        _ => Ok(()),
    }
}

/// What a row command does with a row it cannot compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum OnError {
    /// Stop at the first bad row: a file output is left as it was; on standard output the rows
    /// before it have been written.
    #[default]
    Stop,
    /// Write every good row, report each bad one on standard error (line, column or leg, reason)
    /// with a count at the end, and exit with status 3 if any row was skipped.
    Skip,
}

/// Rows a `--on-error skip` run could not compute (the run wrote all the others).
#[derive(Debug, thiserror::Error)]
#[error("{skipped} of {rows} rows skipped (each is reported above); the {written} others were written")]
pub struct SkippedRows {
    /// Rows skipped.
    pub skipped: u64,
    /// Data rows in the input.
    pub rows: u64,
    /// Rows written.
    pub written: u64,
}

/// Which columns a command reads.
#[derive(Default)]
pub struct Layout<'a> {
    /// Columns every row must have.
    pub required: Vec<&'a str>,
    /// Groups of columns that are optional, but all-or-none (such as the wrench).
    pub optional: Vec<Vec<&'a str>>,
    /// Columns the command writes: an input column of the same name is replaced where it stands,
    /// the others are appended in this order.
    pub outputs: Vec<String>,
    /// Input columns that the outputs make stale (computed from what the command replaces), left
    /// out of the output rather than copied through: `forward-dynamics` drops the `ddl*` and the
    /// breakdown of the accelerations it replaces.
    pub stale: Option<fn(&str) -> bool>,
}

/// One field of an output row: an input field copied through, or a computed value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Field {
    Kept(usize),
    Output(usize),
}

/// The numeric fields of one input row.
pub struct Row<'r> {
    required: &'r [f64],
    optional: &'r [Option<Vec<f64>>],
}

impl<'r> Row<'r> {
    /// A row of these values (a columnar reader's).
    #[cfg(feature = "arrow")]
    pub(super) fn new(required: &'r [f64], optional: &'r [Option<Vec<f64>>]) -> Self {
        Row { required, optional }
    }

    /// The required columns, in the order of `Layout::required`.
    pub fn values(&self) -> &[f64] {
        self.required
    }
    /// Optional group `k`, if the input has it.
    pub fn group(&self, k: usize) -> Option<&[f64]> {
        self.optional[k].as_deref()
    }
}

/// The text of a field in a message: at most 40 characters.
fn quote_text(t: &[u8]) -> String {
    let s = String::from_utf8_lossy(t);
    if s.chars().count() > 40 {
        format!("{}…", s.chars().take(40).collect::<String>())
    } else {
        s.into_owned()
    }
}

/// Parses one numeric field; errors name the line and the column.
fn parse_bytes(text: &[u8], line: u64, column: &str) -> Result<f64> {
    let t = text.trim_ascii();
    if t.is_empty() {
        bail!("line {line}, column `{column}`: empty value");
    }
    let v: f64 = fast_float2::parse(t)
        .map_err(|_| anyhow!("line {line}, column `{column}`: `{}` is not a number", quote_text(t)))?;
    if !v.is_finite() {
        bail!("line {line}, column `{column}`: `{}` is not a finite number", quote_text(t));
    }
    Ok(v)
}

/// The end (one past the line feed) of the last complete record of `buf`, which starts at a
/// record start; `None` if `buf` holds no line feed outside quotes.
fn last_record_end(buf: &[u8]) -> Option<usize> {
    if memchr::memchr(b'"', buf).is_none() {
        return memchr::memrchr(b'\n', buf).map(|k| k + 1);
    }
    let (mut quoted, mut end) = (false, None);
    for k in memchr::memchr2_iter(b'"', b'\n', buf) {
        match buf[k] {
            b'"' => quoted = !quoted,
            _ if !quoted => end = Some(k + 1),
            _ => {}
        }
    }
    end
}

/// Calls `f(line, record, end)` for each record of `buf` (which starts at a record start on line
/// `first_line`): the record without its line ending, `end` one past its line feed. Stops when `f`
/// returns false.
fn for_each_record(buf: &[u8], first_line: u64, mut f: impl FnMut(u64, &[u8], usize) -> bool) {
    let strip = |r: &'_ [u8]| -> usize { if r.last() == Some(&b'\r') { r.len() - 1 } else { r.len() } };
    let mut line = first_line;
    let mut start = 0;
    if memchr::memchr(b'"', buf).is_none() {
        for k in memchr::memchr_iter(b'\n', buf) {
            let r = &buf[start..k];
            if !f(line, &r[..strip(r)], k + 1) {
                return;
            }
            line += 1;
            start = k + 1;
        }
    } else {
        let (mut quoted, mut breaks) = (false, 0);
        for k in memchr::memchr2_iter(b'"', b'\n', buf) {
            match buf[k] {
                b'"' => quoted = !quoted,
                _ if quoted => breaks += 1,
                _ => {
                    let r = &buf[start..k];
                    if !f(line, &r[..strip(r)], k + 1) {
                        return;
                    }
                    line += 1 + breaks;
                    breaks = 0;
                    start = k + 1;
                }
            }
        }
    }
    if start < buf.len() {
        f(line, &buf[start..], buf.len());
    }
}

/// The fields of a record: ranges into `source` (the record itself, or its parsed form when it
/// holds quotes, then `quoted` is set).
struct Fields {
    parsed: csv::ByteRecord,
    ranges: Vec<Range<usize>>,
    quoted: bool,
}

impl Fields {
    fn new() -> Fields {
        Fields { parsed: csv::ByteRecord::new(), ranges: Vec::new(), quoted: false }
    }

    /// Splits `record`; an error for a malformed quoted record.
    fn split(&mut self, record: &[u8]) -> Result<()> {
        self.ranges.clear();
        self.quoted = memchr::memchr(b'"', record).is_some();
        if !self.quoted {
            // A plain scan: numeric fields are short, shorter than a vectorized search pays for.
            let mut start = 0;
            for (k, &b) in record.iter().enumerate() {
                if b == b',' {
                    self.ranges.push(start..k);
                    start = k + 1;
                }
            }
            self.ranges.push(start..record.len());
            return Ok(());
        }
        let mut reader = csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(record);
        if !reader.read_byte_record(&mut self.parsed).map_err(|e| anyhow!("malformed CSV: {e}"))? {
            self.parsed.clear();
        }
        self.ranges.extend((0..self.parsed.len()).map(|i| self.parsed.range(i).expect("in range")));
        Ok(())
    }

    fn len(&self) -> usize {
        self.ranges.len()
    }

    fn get<'a>(&'a self, record: &'a [u8], k: usize) -> &'a [u8] {
        let source = if self.quoted { self.parsed.as_slice() } else { record };
        &source[self.ranges[k].clone()]
    }
}

/// Writes a field as CSV, quoted when it must be.
pub(super) fn write_field(out: &mut Vec<u8>, field: &[u8]) {
    if !field.iter().any(|b| matches!(b, b',' | b'"' | b'\n' | b'\r')) {
        out.extend_from_slice(field);
    } else {
        out.push(b'"');
        for &b in field {
            if b == b'"' {
                out.push(b'"');
            }
            out.push(b);
        }
        out.push(b'"');
    }
}

/// A bad row: what is wrong, beginning with its line.
struct BadRow {
    message: String,
}

/// What one block gave.
struct BlockOut {
    bytes: Vec<u8>,
    rows: u64,
    bad: Vec<BadRow>,
}

/// The columns a run reads and keeps, from the header.
pub(super) struct Columns<'l> {
    pub(super) names: Vec<String>,
    pub(super) required: Vec<usize>,
    pub(super) optional: Vec<Option<Vec<usize>>>,
    /// The output row's fields in order.
    pub(super) order: Vec<Field>,
    /// `Some(m)` when the output row is the first m input fields, then the outputs in order.
    kept_prefix: Option<usize>,
    layout: &'l Layout<'l>,
}

impl<'l> Columns<'l> {
    fn new(header: &[u8], header_line: u64, layout: &'l Layout<'l>) -> Result<Columns<'l>> {
        let mut fields = Fields::new();
        fields.split(header).map_err(|e| anyhow!("line {header_line} (the header): {e}"))?;
        let names: Vec<String> = (0..fields.len())
            .map(|k| String::from_utf8_lossy(fields.get(header, k)).trim().to_string())
            .collect();
        Columns::from_names(names, &format!("the header on line {header_line}"), layout)
    }

    /// The columns of a table whose columns are `names`, described as `origin` in messages.
    pub(super) fn from_names(
        names: Vec<String>,
        origin: &str,
        layout: &'l Layout<'l>,
    ) -> Result<Columns<'l>> {
        let mut index: HashMap<&str, usize> = HashMap::with_capacity(names.len());
        for (k, name) in names.iter().enumerate() {
            if index.insert(name.as_str(), k).is_some() {
                bail!("{origin} names column `{name}` twice");
            }
        }
        let find = |c: &str| index.get(c).copied();
        let missing: Vec<&str> = layout.required.iter().copied().filter(|c| find(c).is_none()).collect();
        if !missing.is_empty() {
            let shown: Vec<&str> = names.iter().map(String::as_str).take(20).collect();
            bail!(
                "missing column(s) {} ({origin} has {}{})",
                missing.iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(", "),
                shown.join(", "),
                if names.len() > shown.len() {
                    format!(", … {} columns in all", names.len())
                } else {
                    String::new()
                }
            );
        }
        let required: Vec<usize> = layout.required.iter().map(|c| find(c).expect("checked above")).collect();
        let mut optional = Vec::new();
        for group in &layout.optional {
            let found: Vec<Option<usize>> = group.iter().map(|c| find(c)).collect();
            if found.iter().all(Option::is_some) {
                optional.push(Some(found.into_iter().flatten().collect()));
            } else if found.iter().any(Option::is_some) {
                let absent: Vec<String> = group
                    .iter()
                    .zip(&found)
                    .filter(|(_, f)| f.is_none())
                    .map(|(c, _)| format!("`{c}`"))
                    .collect();
                bail!(
                    "the optional columns {} go together, but {} missing",
                    group.join(", "),
                    absent.join(", ") + " are"
                );
            } else {
                optional.push(None);
            }
        }
        let output_of = |name: &str| layout.outputs.iter().position(|o| o == name);
        let stale = |name: &str| layout.stale.is_some_and(|f| f(name));
        let mut order = Vec::with_capacity(names.len() + layout.outputs.len());
        let mut placed = vec![false; layout.outputs.len()];
        for (k, name) in names.iter().enumerate() {
            match output_of(name) {
                // A repeated output name in the input: written once, where it first stands.
                Some(j) if !placed[j] => {
                    placed[j] = true;
                    order.push(Field::Output(j));
                }
                Some(_) => {}
                None if stale(name) => {}
                None => order.push(Field::Kept(k)),
            }
        }
        order.extend((0..layout.outputs.len()).filter(|&j| !placed[j]).map(Field::Output));
        let m = order.iter().take_while(|f| matches!(f, Field::Kept(_))).count();
        let prefix = order[..m].iter().enumerate().all(|(i, f)| *f == Field::Kept(i))
            && order[m..].iter().enumerate().all(|(j, f)| *f == Field::Output(j));
        let kept_prefix = prefix.then_some(m);
        Ok(Columns { names, required, optional, order, kept_prefix, layout })
    }

    pub(super) fn header(&self) -> Vec<u8> {
        let mut out = Vec::new();
        let mut first = true;
        for name in self.order.iter().map(|f| match *f {
            Field::Kept(k) => self.names[k].as_str(),
            Field::Output(j) => self.layout.outputs[j].as_str(),
        }) {
            if !first {
                out.push(b',');
            }
            first = false;
            write_field(&mut out, name.as_bytes());
        }
        out.push(b'\n');
        out
    }
}

/// Splits and parses records into the numbers a layout asks for.
struct RowParser {
    fields: Fields,
    required: Vec<f64>,
    optional: Vec<Option<Vec<f64>>>,
}

impl RowParser {
    fn new(columns: &Columns) -> RowParser {
        RowParser {
            fields: Fields::new(),
            required: vec![0.0; columns.required.len()],
            optional: columns.optional.iter().map(|g| g.as_ref().map(|g| vec![0.0; g.len()])).collect(),
        }
    }

    /// The numbers of `record` (on `line`); errors name the line and the column.
    fn parse(&mut self, columns: &Columns, record: &[u8], line: u64) -> Result<Row<'_>> {
        let fields = &mut self.fields;
        fields.split(record).map_err(|e| anyhow!("line {line}: {e}"))?;
        if fields.len() != columns.names.len() {
            let hint = if fields.len() > columns.names.len() {
                " (a decimal comma, or a comma in an unquoted field? numbers take a decimal point)"
            } else {
                ""
            };
            bail!(
                "line {line}: {} fields, but the header has {} columns{hint}",
                fields.len(),
                columns.names.len()
            );
        }
        for (slot, &k) in self.required.iter_mut().zip(&columns.required) {
            *slot = parse_bytes(fields.get(record, k), line, &columns.names[k])?;
        }
        for (slots, group) in self.optional.iter_mut().zip(&columns.optional) {
            if let (Some(slots), Some(group)) = (slots, group) {
                for (slot, &k) in slots.iter_mut().zip(group) {
                    *slot = parse_bytes(fields.get(record, k), line, &columns.names[k])?;
                }
            }
        }
        Ok(Row { required: &self.required, optional: &self.optional })
    }
}

/// Parses `record` (on `line`) and computes its output rows into `values` (a multiple of the
/// outputs), every value finite; errors begin with the line.
fn compute_record<S>(
    parser: &mut RowParser,
    columns: &Columns,
    record: &[u8],
    line: u64,
    scratch: &mut S,
    compute: &(impl Fn(&mut S, &Row, &mut Vec<f64>) -> Result<()> + Sync),
    values: &mut Vec<f64>,
) -> Result<()> {
    let width = columns.layout.outputs.len();
    let row = parser.parse(columns, record, line)?;
    values.clear();
    compute(scratch, &row, values).map_err(|e| anyhow!("line {line}: {e:#}"))?;
    debug_assert!(values.len().is_multiple_of(width.max(1)), "whole output rows");
    if let Some((k, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        bail!(
            "line {line}: column `{}` came out as {v} (an overflow of the inputs of this row); \
             refusing to write a non-finite value",
            columns.layout.outputs[k % width]
        );
    }
    Ok(())
}

/// What one block gave, column by column (a columnar output of a CSV input).
pub(super) struct BlockColumns {
    /// Data rows read.
    rows: u64,
    /// For each kept column (in the output's order), its values.
    pub(super) kept: Vec<KeptColumn>,
    /// The input line of each output row.
    pub(super) lines: Vec<u64>,
    /// For each output column, its values.
    pub(super) values: Vec<Vec<f64>>,
    bad: Vec<BadRow>,
}

/// A kept column of a block: the numbers already parsed (a column the command reads), or the
/// text of its fields, one after the other, and where each ends.
pub(super) enum KeptColumn {
    Numbers(Vec<f64>),
    Text(Vec<u8>, Vec<usize>),
}

/// Where a kept column's values come from.
#[derive(Clone, Copy)]
enum KeptSource {
    Required(usize),
    Optional(usize, usize),
    Text(usize),
}

/// Computes one block as [`compute_block`] does, into columns.
fn compute_block_columns<S>(
    block: &Block,
    columns: &Columns,
    on_error: OnError,
    scratch: &mut S,
    compute: &(impl Fn(&mut S, &Row, &mut Vec<f64>) -> Result<()> + Sync),
) -> BlockColumns {
    let width = columns.layout.outputs.len();
    let kept: Vec<KeptSource> = columns
        .order
        .iter()
        .filter_map(|f| if let Field::Kept(k) = *f { Some(k) } else { None })
        .map(|k| {
            if let Some(p) = columns.required.iter().position(|&r| r == k) {
                return KeptSource::Required(p);
            }
            for (g, group) in columns.optional.iter().enumerate() {
                if let Some(i) = group.as_ref().and_then(|group| group.iter().position(|&o| o == k)) {
                    return KeptSource::Optional(g, i);
                }
            }
            KeptSource::Text(k)
        })
        .collect();
    let mut out = BlockColumns {
        rows: 0,
        kept: kept
            .iter()
            .map(|k| match k {
                KeptSource::Text(_) => KeptColumn::Text(Vec::new(), Vec::new()),
                _ => KeptColumn::Numbers(Vec::new()),
            })
            .collect(),
        lines: Vec::new(),
        values: (0..width).map(|_| Vec::new()).collect(),
        bad: Vec::new(),
    };
    out.rows = each_computed(
        block,
        columns,
        on_error,
        scratch,
        compute,
        &mut out.bad,
        |parser, record, line, values| {
            for row in values.chunks_exact(width.max(1)) {
                for (column, &k) in out.kept.iter_mut().zip(&kept) {
                    match (column, k) {
                        (KeptColumn::Numbers(v), KeptSource::Required(p)) => v.push(parser.required[p]),
                        (KeptColumn::Numbers(v), KeptSource::Optional(g, i)) => {
                            v.push(parser.optional[g].as_ref().expect("a group the input has")[i]);
                        }
                        (KeptColumn::Text(text, ends), KeptSource::Text(k)) => {
                            text.extend_from_slice(parser.fields.get(record, k).trim_ascii());
                            ends.push(text.len());
                        }
                        _ => unreachable!("made together"),
                    }
                }
                out.lines.push(line);
                for (column, &v) in out.values.iter_mut().zip(row) {
                    column.push(v);
                }
            }
        },
    );
    out
}

/// Computes every record of `block` in order ([`compute_record`]) and gives each good one's
/// output rows to `emit(parser, record, line, values)`; a bad one goes to `bad`, and with `Stop`
/// the block ends at it. Returns the data rows read.
fn each_computed<S>(
    block: &Block,
    columns: &Columns,
    on_error: OnError,
    scratch: &mut S,
    compute: &(impl Fn(&mut S, &Row, &mut Vec<f64>) -> Result<()> + Sync),
    bad: &mut Vec<BadRow>,
    mut emit: impl FnMut(&RowParser, &[u8], u64, &[f64]),
) -> u64 {
    let mut parser = RowParser::new(columns);
    let mut values = Vec::with_capacity(columns.layout.outputs.len());
    let mut rows = 0;
    for_each_record(&block.bytes, block.line, |line, record, _| {
        if record.trim_ascii().is_empty() {
            return true;
        }
        rows += 1;
        match compute_record(&mut parser, columns, record, line, scratch, compute, &mut values) {
            Ok(()) => {
                emit(&parser, record, line, &values);
                true
            }
            Err(e) => {
                bad.push(BadRow { message: format!("{e:#}") });
                on_error == OnError::Skip
            }
        }
    });
    rows
}

/// Computes one block: every record, in order, into CSV bytes: `compute` gives the output values
/// of any number of output rows (a multiple of the outputs), each written after the record's
/// kept fields. With `Stop`, the block ends at its first bad row.
fn compute_block<S>(
    block: &Block,
    columns: &Columns,
    on_error: OnError,
    scratch: &mut S,
    compute: &(impl Fn(&mut S, &Row, &mut Vec<f64>) -> Result<()> + Sync),
) -> BlockOut {
    let mut out = BlockOut { bytes: Vec::with_capacity(block.bytes.len() * 2), rows: 0, bad: Vec::new() };
    let width = columns.layout.outputs.len();
    out.rows = each_computed(
        block,
        columns,
        on_error,
        scratch,
        compute,
        &mut out.bad,
        |parser, record, _, values| {
            let rows = values.len().checked_div(width).unwrap_or(1);
            for r in 0..rows {
                let mut first = true;
                let fields = &parser.fields;
                let row = &values[r * width..(r + 1) * width];
                match columns.kept_prefix {
                    // The usual case: the kept columns lead, unquoted: one copy, then the
                    // outputs.
                    Some(m) if !fields.quoted => {
                        if m > 0 {
                            out.bytes.extend_from_slice(&record[..fields.ranges[m - 1].end]);
                            first = false;
                        }
                        for &v in row {
                            if !first {
                                out.bytes.push(b',');
                            }
                            first = false;
                            write_shortest(&mut out.bytes, v);
                        }
                    }
                    _ => {
                        for field in &columns.order {
                            if !first {
                                out.bytes.push(b',');
                            }
                            first = false;
                            match *field {
                                Field::Kept(k) => write_field(&mut out.bytes, fields.get(record, k)),
                                Field::Output(j) => write_shortest(&mut out.bytes, row[j]),
                            }
                        }
                    }
                }
                out.bytes.push(b'\n');
            }
        },
    );
    out
}

/// Whole records of the input, from line `line`.
struct Block {
    line: u64,
    bytes: Vec<u8>,
}

/// Reads the input in blocks of whole records.
struct Blocks<R> {
    input: R,
    carry: Vec<u8>,
    line: u64,
    eof: bool,
    read_bytes: u64,
    /// Whether the input's lines end with a lone CR (old Mac files), found at its first line end
    /// (`None` until then): such an input is read with each CR as a line end.
    cr_only: Option<bool>,
    /// Whether the start of the input was looked at (a UTF-8 byte-order mark is dropped).
    started: bool,
}

impl<R: Read> Blocks<R> {
    fn new(input: R) -> Blocks<R> {
        Blocks { input, carry: Vec::new(), line: 1, eof: false, read_bytes: 0, cr_only: None, started: false }
    }

    /// Normalizes the bytes read from `from` on: a leading byte-order mark dropped, lone CR line
    /// ends made LF.
    fn normalize(&mut self, from: usize) {
        if !self.started && (self.carry.len() >= 3 || self.eof) {
            self.started = true;
            if self.carry.starts_with(b"\xEF\xBB\xBF") {
                self.carry.drain(..3);
            }
        }
        if self.cr_only.is_none()
            && let Some(k) = self.carry.iter().position(|&b| b == b'\n' || b == b'\r')
        {
            match (self.carry[k], self.carry.get(k + 1)) {
                (b'\r', Some(&b'\n')) | (b'\n', _) => self.cr_only = Some(false),
                (b'\r', Some(_)) => self.cr_only = Some(true),
                _ if self.eof => self.cr_only = Some(true),
                _ => {}
            }
        }
        if self.cr_only == Some(true) {
            let from = from.min(self.carry.len());
            for b in &mut self.carry[if from == 0 { 0 } else { from - 1 }..] {
                if *b == b'\r' {
                    *b = b'\n';
                }
            }
        }
    }

    /// The next block, `None` at the end of the input.
    fn next_block(&mut self) -> Result<Option<Block>> {
        loop {
            if !self.eof {
                let have = self.carry.len();
                self.carry.resize(have + BLOCK_BYTES, 0);
                let n = loop {
                    match self.input.read(&mut self.carry[have..]) {
                        Ok(n) => break n,
                        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                        Err(e) => return Err(anyhow!("cannot read the input: {e}")),
                    }
                };
                self.carry.truncate(have + n);
                self.read_bytes += n as u64;
                self.eof = n == 0;
                // Until the first line end is found, the whole carry (a lone CR's kind is known
                // once the byte after it is read).
                let from = if self.cr_only.is_none() { 0 } else { have };
                self.normalize(from);
            }
            let end = if self.eof {
                if self.carry.is_empty() {
                    return Ok(None);
                }
                self.carry.len()
            } else {
                // Wait for a fair amount of input before cutting, so blocks are not tiny.
                if self.carry.len() < BLOCK_BYTES / 2 {
                    continue;
                }
                match last_record_end(&self.carry) {
                    Some(end) => end,
                    None => continue,
                }
            };
            let rest = self.carry.split_off(end);
            let bytes = std::mem::replace(&mut self.carry, rest);
            let line = self.line;
            // A block ends after a line break, but for the input's last one; the count after that
            // is never read.
            self.line += memchr::memchr_iter(b'\n', &bytes).count() as u64;
            return Ok(Some(Block { line, bytes }));
        }
    }

    fn next_batch(&mut self) -> Result<Vec<Block>> {
        let mut batch = Vec::with_capacity(BATCH_BLOCKS);
        while batch.len() < BATCH_BLOCKS {
            match self.next_block()? {
                Some(b) => batch.push(b),
                None => break,
            }
        }
        Ok(batch)
    }
}

/// How a run went.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct Counts {
    /// Data rows read.
    pub rows: u64,
    /// Rows written.
    pub written: u64,
    /// Rows skipped (`--on-error skip`).
    pub skipped: u64,
}

/// How a streamed run treats bad rows and tells its progress.
pub struct Handling<'a> {
    /// Stop at the first bad row, or skip bad rows.
    pub on_error: OnError,
    /// Told each skipped row's message.
    pub report: &'a mut (dyn FnMut(&str) + Send),
    /// Told how many bytes of input have been read.
    pub progress: &'a (dyn Fn(u64) + Sync),
}

/// Streams `input` through `compute` into `output`. Each worker has its own scratch from
/// `scratch()`; `compute(scratch, row, values)` pushes the output values of the row's output rows
/// (a multiple of `layout.outputs`, in their order: one row for most commands, none or several
/// for `forward-kinematics --all`). Bad rows stop the run or are reported and skipped
/// (`handling`).
pub fn process_rows<S>(
    input: impl Read + Send,
    output: &mut (impl Write + Send),
    layout: &Layout,
    handling: Handling,
    scratch: impl Fn() -> S + Sync,
    compute: impl Fn(&mut S, &Row, &mut Vec<f64>) -> Result<()> + Sync,
) -> Result<Counts> {
    let mut header_written = false;
    let block =
        |b: &Block, columns: &Columns, on_error, s: &mut S| compute_block(b, columns, on_error, s, &compute);
    let counts = pipeline(input, layout, handling, scratch, block, |columns, outs| {
        if !header_written {
            output.write_all(&columns.header())?;
            header_written = true;
        }
        for out in &outs {
            output.write_all(&out.bytes)?;
        }
        Ok(outs.into_iter().map(|o| (o.rows, o.bad)).collect())
    });
    let flushed = output.flush();
    let counts = counts?;
    flushed?;
    Ok(counts)
}

/// Streams `input` through `compute` as [`process_rows`] does, giving each batch's rows to
/// `emit` column by column (the kept fields as text) instead of writing CSV; `emit` is first
/// called with the columns and no blocks.
pub(super) fn process_rows_columns<S>(
    input: impl Read + Send,
    layout: &Layout,
    handling: Handling,
    scratch: impl Fn() -> S + Sync,
    compute: impl Fn(&mut S, &Row, &mut Vec<f64>) -> Result<()> + Sync,
    mut emit: impl FnMut(&Columns, &[BlockColumns]) -> Result<()> + Send,
) -> Result<Counts> {
    let block = |b: &Block, columns: &Columns, on_error, s: &mut S| {
        compute_block_columns(b, columns, on_error, s, &compute)
    };
    pipeline(input, layout, handling, scratch, block, |columns, outs| {
        emit(columns, &outs)?;
        Ok(outs.into_iter().map(|o| (o.rows, o.bad)).collect())
    })
}

/// The CSV reader's pipeline: three stages overlap, batch k + 1 read while batch k is computed
/// (`block` over its blocks in parallel) and batch k − 1 written (`write`, which returns each
/// block's rows and bad rows: with `Stop`, the first bad row ends the run after the rows before
/// it were written). `write` is first called with no blocks, before anything is computed.
fn pipeline<S, B: Send>(
    input: impl Read + Send,
    layout: &Layout,
    handling: Handling,
    scratch: impl Fn() -> S + Sync,
    block: impl Fn(&Block, &Columns, OnError, &mut S) -> B + Sync,
    mut write: impl FnMut(&Columns, Vec<B>) -> Result<Vec<(u64, Vec<BadRow>)>> + Send,
) -> Result<Counts> {
    let Handling { on_error, report, progress } = handling;
    let mut blocks = Blocks::new(input);
    let (columns, rest) = read_header(&mut blocks, layout)?;
    write(&columns, Vec::new())?;
    let mut counts = Counts::default();
    let mut batch = vec![rest];
    let mut computed: Vec<B> = Vec::new();
    loop {
        let finished = batch.is_empty();
        let (next, (outs, written)) = rayon::join(
            || if finished { Ok(Vec::new()) } else { blocks.next_batch() },
            || {
                rayon::join(
                    || -> Vec<B> {
                        batch.par_iter().map_init(&scratch, |s, b| block(b, &columns, on_error, s)).collect()
                    },
                    || {
                        let tallies = write(&columns, std::mem::take(&mut computed))?;
                        Ok::<_, anyhow::Error>(tally(tallies, on_error, &mut counts, report))
                    },
                )
            },
        );
        if let Some(e) = written? {
            return Err(e);
        }
        if finished {
            break;
        }
        if super::files::interrupted() {
            bail!("interrupted by a signal: the output was not put in place");
        }
        progress(blocks.read_bytes);
        computed = outs;
        batch = next?;
    }
    Ok(counts)
}

/// The header (the first record that is not blank) and the rest of its block.
fn read_header<'l, R: Read>(blocks: &mut Blocks<R>, layout: &'l Layout<'l>) -> Result<(Columns<'l>, Block)> {
    Ok(loop {
        let Some(mut block) = blocks.next_block()? else {
            bail!("the input is empty: expected a CSV header naming the columns, then one row per line");
        };
        let mut header = None;
        for_each_record(&block.bytes, block.line, |line, record, end| {
            if record.trim_ascii().is_empty() {
                return true;
            }
            header = Some((line, record.to_vec(), end));
            false
        });
        if let Some((line, record, end)) = header {
            let columns = Columns::new(&record, line, layout)?;
            let next_line = line + 1 + memchr::memchr_iter(b'\n', &record).count() as u64;
            break (columns, Block { line: next_line, bytes: block.bytes.split_off(end) });
        }
    })
}

/// Reads a whole table serially: `each(line, row, text)` for every data row, `text` the field of
/// the column named `text_column` when one is asked for (for small inputs such as a trajectory
/// file; the row commands stream with [`process`]).
pub fn read_table(
    input: impl Read,
    layout: &Layout,
    text_column: Option<&str>,
    mut each: impl FnMut(u64, &Row, Option<&str>) -> Result<()>,
) -> Result<()> {
    let mut blocks = Blocks::new(input);
    let (columns, rest) = read_header(&mut blocks, layout)?;
    let text = match text_column {
        Some(name) => Some(
            columns.names.iter().position(|n| n == name).ok_or_else(|| anyhow!("missing column `{name}`"))?,
        ),
        None => None,
    };
    let mut parser = RowParser::new(&columns);
    let mut text_fields = Fields::new();
    let mut block = Some(rest);
    while let Some(b) = block {
        let mut result = Ok(());
        for_each_record(&b.bytes, b.line, |line, record, _| {
            if record.trim_ascii().is_empty() {
                return true;
            }
            result = parser.parse(&columns, record, line).and_then(|row| {
                let label = match text {
                    Some(k) => {
                        text_fields.split(record)?;
                        Some(String::from_utf8_lossy(text_fields.get(record, k).trim_ascii()).into_owned())
                    }
                    None => None,
                };
                each(line, &row, label.as_deref())
            });
            result.is_ok()
        });
        result?;
        block = blocks.next_block()?;
    }
    Ok(())
}

/// Counts written blocks' rows in order and reports their bad rows; with `Stop`, returns the
/// first bad row's error (its block was written up to it).
fn tally(
    blocks: Vec<(u64, Vec<BadRow>)>,
    on_error: OnError,
    counts: &mut Counts,
    report: &mut (dyn FnMut(&str) + Send),
) -> Option<anyhow::Error> {
    for (rows, bad) in blocks {
        counts.rows += rows;
        counts.written += rows - bad.len() as u64;
        for b in &bad {
            if on_error == OnError::Stop {
                return Some(anyhow!("{}", b.message));
            }
            counts.skipped += 1;
            report(&b.message);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(text: &[u8]) -> Vec<(u64, String)> {
        let mut out = vec![];
        for_each_record(text, 1, |l, r, _| {
            out.push((l, String::from_utf8_lossy(r).into_owned()));
            true
        });
        out
    }

    /// A reader that is interrupted (EINTR) before every read, then gives at most 7 bytes; or
    /// fails outright.
    struct Flaky<'a> {
        text: &'a [u8],
        interrupted: bool,
        broken: bool,
    }

    impl Read for Flaky<'_> {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            if self.broken {
                return Err(std::io::Error::other("the pipe broke"));
            }
            self.interrupted = !self.interrupted;
            if self.interrupted {
                return Err(std::io::ErrorKind::Interrupted.into());
            }
            let n = buf.len().min(7).min(self.text.len());
            buf[..n].copy_from_slice(&self.text[..n]);
            self.text = &self.text[n..];
            Ok(n)
        }
    }

    #[test]
    fn an_interrupted_read_is_retried_and_a_failed_one_reported() {
        let text = b"t,x\n1,2\n3,4\n";
        let mut blocks = Blocks::new(Flaky { text, interrupted: false, broken: false });
        let mut read = vec![];
        while let Some(b) = blocks.next_block().unwrap() {
            assert_eq!(b.line, 1 + memchr::memchr_iter(b'\n', &read).count() as u64);
            read.extend(b.bytes);
        }
        assert_eq!(read, text);
        let mut blocks = Blocks::new(Flaky { text, interrupted: false, broken: true });
        let e = blocks.next_block().err().expect("a failed read is an error");
        assert!(e.to_string().contains("cannot read the input: the pipe broke"), "{e}");
    }

    #[test]
    fn records_keep_the_editor_line_numbers() {
        assert_eq!(lines(b"a\r\n\r\nb\r\n"), vec![(1, "a".into()), (2, "".into()), (3, "b".into())]);
        assert_eq!(
            lines(b"a\n\"x\ny\",1\nc"),
            vec![(1, "a".into()), (2, "\"x\ny\",1".into()), (4, "c".into())]
        );
        assert_eq!(last_record_end(b"a\n\"x\ny"), Some(2));
        assert_eq!(last_record_end(b"a\nb"), Some(2));
        assert_eq!(last_record_end(b"ab"), None);
    }

    #[test]
    fn quoted_fields_are_written_back_quoted() {
        let mut out = vec![];
        write_field(&mut out, b"a,\"b\"");
        assert_eq!(out, b"\"a,\"\"b\"\"\"");
    }
}
