//! Columnar files in and out for the row commands, beside the CSV of [`super::table`]: Arrow IPC
//! files (`.arrow`, `.feather`, `.ipc`: the Arrow IPC file format, Feather v2) and Parquet files
//! (`.parquet`, `.pq`), read and written through the same record batches.
//!
//! The columns are found by name as in a CSV header, with the same layout, the same errors for
//! missing and half-given column groups, and the same output order (a column the command writes
//! replaces an input column of that name where it stands; the others are appended). The numbers
//! are read as they are stored (no text to parse) and written as `Float64` columns; the input's
//! other columns are copied through with their own types (a string label survives). A CSV output
//! (standard output, or a file named neither way) of a columnar input writes the same table as
//! text. The rows of each record batch are computed in parallel; errors name the row (counted
//! from 1 over the whole file) and the column. Parquet output is snappy-compressed (every reader
//! has snappy); uncompressed, snappy, gzip, lz4, zstd (polars' default) and brotli pages are
//! read, and uncompressed, lz4 and zstd Arrow files.

use std::borrow::Cow;
use std::fs::File;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;

use anyhow::{Context, Result, anyhow, bail};
use arrow_array::cast::AsArray;
use arrow_array::types::{Float32Type, Float64Type, Int32Type, Int64Type, UInt32Type, UInt64Type};
use arrow_array::{Array, ArrayRef, Float64Array, RecordBatch, UInt32Array};
use arrow_schema::{ArrowError, DataType, Field as ArrowField, Schema, SchemaRef};
use rayon::prelude::*;

use pardyn::number::write_shortest;

use super::Columnar;
use super::table::{
    BlockColumns, Columns, Counts, Field, Handling, KeptColumn, Layout, OnError, Row, write_field,
};

/// Rows per record batch read from a Parquet file (its row groups are cut into batches of this
/// size; an Arrow IPC file keeps the batches it was written with).
const PARQUET_BATCH_ROWS: usize = 16_384;

/// Rows per row group of a Parquet output: the writer holds a row group's encoded pages until it
/// is complete, so this bounds the memory (the crate's default, a million rows, held a
/// million-row output whole: 320 MB resident). The pages are written without dictionaries:
/// floating-point columns rarely repeat, and the dictionary tried anew in every row group cost
/// 2.2–2.5 s instead of 0.84–0.88 s on a million rows (`BENCHMARKS.md`).
const PARQUET_ROW_GROUP_ROWS: usize = 65_536;

/// A columnar file being written, record batch by record batch.
enum BatchWriter<W: Write + Send> {
    Arrow(Box<arrow_ipc::writer::FileWriter<W>>),
    Parquet(Box<parquet::arrow::ArrowWriter<W>>),
}

impl<W: Write + Send> BatchWriter<W> {
    fn new(format: Columnar, output: W, schema: &SchemaRef) -> Result<Self> {
        Ok(match format {
            Columnar::Arrow => BatchWriter::Arrow(Box::new(
                arrow_ipc::writer::FileWriter::try_new(output, schema)
                    .map_err(|e| anyhow!("cannot write the Arrow output: {e}"))?,
            )),
            Columnar::Parquet => {
                let properties = parquet::file::properties::WriterProperties::builder()
                    .set_compression(parquet::basic::Compression::SNAPPY)
                    .set_max_row_group_row_count(Some(PARQUET_ROW_GROUP_ROWS))
                    .set_dictionary_enabled(false)
                    .build();
                BatchWriter::Parquet(Box::new(
                    parquet::arrow::ArrowWriter::try_new(output, schema.clone(), Some(properties))
                        .map_err(|e| anyhow!("cannot write the Parquet output: {e}"))?,
                ))
            }
        })
    }

    fn write(&mut self, batch: &RecordBatch) -> Result<()> {
        match self {
            BatchWriter::Arrow(w) => w.write(batch).map_err(|e| anyhow!("writing the Arrow output: {e}")),
            BatchWriter::Parquet(w) => w.write(batch).map_err(|e| anyhow!("writing the Parquet output: {e}")),
        }
    }

    /// Writes the file's footer.
    fn finish(self) -> Result<()> {
        match self {
            BatchWriter::Arrow(mut w) => w.finish().map_err(|e| anyhow!("writing the Arrow output: {e}")),
            BatchWriter::Parquet(w) => {
                w.close().map(|_| ()).map_err(|e| anyhow!("writing the Parquet output: {e}"))
            }
        }
    }
}

/// A columnar input: its schema, its record batches and how many there are (for the progress).
struct BatchReader {
    schema: SchemaRef,
    batches: Box<dyn Iterator<Item = std::result::Result<RecordBatch, ArrowError>>>,
    count: u64,
}

impl BatchReader {
    fn open(input: &Path, format: Columnar) -> Result<Self> {
        let file = File::open(input).with_context(|| format!("cannot open {}", input.display()))?;
        match format {
            Columnar::Arrow => {
                let reader = arrow_ipc::reader::FileReader::try_new(file, None)
                    .map_err(|e| anyhow!("{} is not an Arrow IPC file: {e}", input.display()))?;
                let count = reader.num_batches().max(1) as u64;
                Ok(BatchReader { schema: reader.schema(), batches: Box::new(reader), count })
            }
            Columnar::Parquet => {
                let builder = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
                    .map_err(|e| anyhow!("{} is not a Parquet file: {e}", input.display()))?;
                let rows = builder.metadata().file_metadata().num_rows().max(0) as u64;
                let reader = builder
                    .with_batch_size(PARQUET_BATCH_ROWS)
                    .build()
                    .map_err(|e| anyhow!("{}: {e}", input.display()))?;
                let count = rows.div_ceil(PARQUET_BATCH_ROWS as u64).max(1);
                Ok(BatchReader {
                    schema: arrow_array::RecordBatchReader::schema(&reader),
                    batches: Box::new(reader),
                    count,
                })
            }
        }
    }
}

/// The most rows per parallel task within a record batch; a smaller batch (pyarrow writes
/// batches of about 1,700 rows) is still split into a few tasks per thread.
const CHUNK_ROWS: usize = 4096;
/// The fewest rows per parallel task.
const MIN_CHUNK_ROWS: usize = 64;

/// The numbers of one input column in a batch: borrowed when stored as `Float64`.
type Numbers<'a> = Cow<'a, [f64]>;

/// Whether a column of this type holds numbers this reader takes.
fn numeric(t: &DataType) -> bool {
    matches!(
        t,
        DataType::Float64
            | DataType::Float32
            | DataType::Int64
            | DataType::Int32
            | DataType::UInt64
            | DataType::UInt32
    )
}

/// Column `name`'s numbers, checked: no null, every value finite; `first_row` numbers the
/// batch's first row in messages.
fn numbers<'a>(array: &'a ArrayRef, name: &str, first_row: u64) -> Result<Numbers<'a>> {
    if array.null_count() > 0 {
        let r = (0..array.len()).find(|&r| array.is_null(r)).expect("a null");
        bail!("row {}, column `{name}`: no value (null)", first_row + r as u64);
    }
    let v = match array.data_type() {
        DataType::Float64 => Cow::Borrowed(&array.as_primitive::<Float64Type>().values()[..]),
        DataType::Float32 => {
            Cow::Owned(array.as_primitive::<Float32Type>().values().iter().map(|&v| f64::from(v)).collect())
        }
        DataType::Int64 => {
            Cow::Owned(array.as_primitive::<Int64Type>().values().iter().map(|&v| v as f64).collect())
        }
        DataType::Int32 => {
            Cow::Owned(array.as_primitive::<Int32Type>().values().iter().map(|&v| f64::from(v)).collect())
        }
        DataType::UInt64 => {
            Cow::Owned(array.as_primitive::<UInt64Type>().values().iter().map(|&v| v as f64).collect())
        }
        DataType::UInt32 => {
            Cow::Owned(array.as_primitive::<UInt32Type>().values().iter().map(|&v| f64::from(v)).collect())
        }
        t => bail!("column `{name}` holds {t}, not numbers"),
    };
    if let Some(r) = (0..array.len()).find(|&r| !v[r].is_finite()) {
        bail!("row {}, column `{name}`: {} is not a finite number", first_row + r as u64, v[r]);
    }
    Ok(v)
}

/// Writes value `r` of a kept column as a CSV field (empty for a null).
fn write_value(out: &mut Vec<u8>, array: &dyn Array, r: usize) {
    if array.is_null(r) {
        return;
    }
    match array.data_type() {
        DataType::Float64 => write_shortest(out, array.as_primitive::<Float64Type>().value(r)),
        DataType::Float32 => write_shortest(out, f64::from(array.as_primitive::<Float32Type>().value(r))),
        DataType::Int64 => write!(out, "{}", array.as_primitive::<Int64Type>().value(r)).expect("to memory"),
        DataType::Int32 => write!(out, "{}", array.as_primitive::<Int32Type>().value(r)).expect("to memory"),
        DataType::UInt64 => {
            write!(out, "{}", array.as_primitive::<UInt64Type>().value(r)).expect("to memory")
        }
        DataType::UInt32 => {
            write!(out, "{}", array.as_primitive::<UInt32Type>().value(r)).expect("to memory")
        }
        DataType::Utf8 => write_field(out, array.as_string::<i32>().value(r).as_bytes()),
        DataType::LargeUtf8 => write_field(out, array.as_string::<i64>().value(r).as_bytes()),
        DataType::Boolean => {
            out.extend_from_slice(if array.as_boolean().value(r) { b"true" } else { b"false" })
        }
        _ => unreachable!("refused when the schema was read"),
    }
}

/// Whether a kept column of this type can be written as CSV text.
fn writable_as_text(t: &DataType) -> bool {
    numeric(t) || matches!(t, DataType::Utf8 | DataType::LargeUtf8 | DataType::Boolean)
}

/// What one chunk of rows gave.
#[derive(Default)]
struct ChunkOut {
    /// The output values of its good rows, column by column (an Arrow output).
    columns: Vec<Vec<f64>>,
    /// For each output row, the batch row it came from.
    source: Vec<u32>,
    /// The CSV text of its output rows (a CSV output).
    text: Vec<u8>,
    /// Its bad rows' messages.
    bad: Vec<String>,
}

/// Where the rows go.
enum Out<'w, W: Write + Send> {
    Columnar(Option<BatchWriter<&'w mut W>>),
    Csv(&'w mut W),
}

/// Streams the columnar file `input` (of `format`) through `compute` into `output`: a columnar
/// file of `columnar_out` where given, else CSV (see [`super::table::process_rows`] for
/// `compute` and `handling`).
#[allow(clippy::too_many_arguments)]
pub fn process_batches<S, W: Write + Send>(
    input: &Path,
    format: Columnar,
    output: &mut W,
    columnar_out: Option<Columnar>,
    layout: &Layout,
    handling: Handling,
    scratch: impl Fn() -> S + Sync,
    compute: impl Fn(&mut S, &Row, &mut Vec<f64>) -> Result<()> + Sync,
) -> Result<Counts> {
    let Handling { on_error, report, progress } = handling;
    let len = std::fs::metadata(input).map(|m| m.len()).unwrap_or(0);
    let BatchReader { schema, batches: reader, count: batches } = BatchReader::open(input, format)?;
    let names: Vec<String> = schema.fields().iter().map(|f| f.name().clone()).collect();
    let columns =
        Columns::from_names(names, &format!("the {} file {}", format.name(), input.display()), layout)?;
    let wanted = columns.required.iter().chain(columns.optional.iter().flatten().flatten());
    for &k in wanted {
        let f = schema.field(k);
        if !numeric(f.data_type()) {
            bail!("column `{}` of {} holds {}, not numbers", f.name(), input.display(), f.data_type());
        }
    }
    let out_fields: Vec<ArrowField> = columns
        .order
        .iter()
        .map(|f| match *f {
            Field::Kept(k) => schema.field(k).clone(),
            Field::Output(j) => ArrowField::new(layout.outputs[j].as_str(), DataType::Float64, false),
        })
        .collect();
    let out_schema = Arc::new(Schema::new(out_fields));
    let mut out = if let Some(f) = columnar_out {
        Out::Columnar(Some(BatchWriter::new(f, &mut *output, &out_schema)?))
    } else {
        for f in &columns.order {
            if let Field::Kept(k) = *f {
                let field = schema.field(k);
                if !writable_as_text(field.data_type()) {
                    bail!(
                        "column `{}` holds {}, which a CSV output cannot hold: write an Arrow or \
                         Parquet file (`--output FILE.arrow`, `FILE.parquet`)",
                        field.name(),
                        field.data_type()
                    );
                }
            }
        }
        output.write_all(&columns.header())?;
        Out::Csv(&mut *output)
    };
    let mut counts = Counts::default();
    let job =
        Job { columns: &columns, layout, on_error, text: columnar_out.is_none(), out_schema: &out_schema };
    // Two stages overlap: batch k is computed while batch k − 1 is written.
    let mut pending: Option<BatchOut> = None;
    let mut reader = reader.enumerate();
    let mut first_row = 1u64;
    let mut done_batches = 0u64;
    loop {
        let next = reader.next();
        let (written, computed) = rayon::join(
            || pending.take().map_or(Ok(()), |p| emit(&mut out, p)),
            || -> Result<Option<BatchOut>> {
                let Some((b, batch)) = next else { return Ok(None) };
                let batch = batch.map_err(|e| anyhow!("{}: record batch {}: {e}", input.display(), b + 1))?;
                job.batch(&batch, first_row, &scratch, &compute).map(Some)
            },
        );
        written?;
        let Some(done) = computed? else { break };
        first_row += done.rows;
        counts.rows += done.rows;
        if let Some(message) = &done.stop {
            let stop = message.clone();
            emit(&mut out, done)?;
            if let Out::Csv(w) = &mut out {
                w.flush().ok();
            }
            bail!("{stop}");
        }
        counts.written += done.rows - done.bad.len() as u64;
        for message in &done.bad {
            counts.skipped += 1;
            report(message);
        }
        pending = Some(done);
        if super::files::interrupted() {
            bail!("interrupted by a signal: the output was not put in place");
        }
        done_batches += 1;
        progress(len * done_batches.min(batches) / batches);
    }
    match &mut out {
        Out::Columnar(writer) => writer.take().expect("written once").finish()?,
        Out::Csv(w) => w.flush()?,
    }
    drop(out);
    output.flush()?;
    Ok(counts)
}

/// What a run computes each batch with.
struct Job<'a> {
    columns: &'a Columns<'a>,
    layout: &'a Layout<'a>,
    on_error: OnError,
    /// A CSV output (else Arrow).
    text: bool,
    out_schema: &'a Arc<Schema>,
}

/// A worker's scratch, its row's required and optional numbers and its output values.
type Scratch<S> = (S, Vec<f64>, Vec<Option<Vec<f64>>>, Vec<f64>);

/// What one record batch gave.
struct BatchOut {
    /// Input rows.
    rows: u64,
    /// The CSV text of its output rows (a CSV output).
    text: Vec<u8>,
    /// Its output (an Arrow output; `None` after a stop).
    batch: Option<RecordBatch>,
    /// Its bad rows' messages (skipped).
    bad: Vec<String>,
    /// With `Stop`, the first bad row's message: the text holds the rows before it.
    stop: Option<String>,
}

/// Writes a batch's output.
fn emit<W: Write + Send>(out: &mut Out<'_, W>, done: BatchOut) -> Result<()> {
    match out {
        Out::Csv(w) => w.write_all(&done.text)?,
        Out::Columnar(Some(writer)) => {
            if let Some(b) = &done.batch {
                writer.write(b)?;
            }
        }
        Out::Columnar(None) => unreachable!("finished only at the end"),
    }
    Ok(())
}

impl Job<'_> {
    /// Computes one batch's rows in parallel, in order.
    fn batch<S>(
        &self,
        batch: &RecordBatch,
        first_row: u64,
        scratch: &(impl Fn() -> S + Sync),
        compute: &(impl Fn(&mut S, &Row, &mut Vec<f64>) -> Result<()> + Sync),
    ) -> Result<BatchOut> {
        let Job { columns, layout, on_error, text, out_schema } = *self;
        let n = batch.num_rows();
        let width = layout.outputs.len();
        let column = |k: usize| numbers(batch.column(k), &columns.names[k], first_row);
        let required: Vec<Numbers> = columns.required.iter().map(|&k| column(k)).collect::<Result<_>>()?;
        let optional: Vec<Option<Vec<Numbers>>> = columns
            .optional
            .iter()
            .map(|g| g.as_ref().map(|g| g.iter().map(|&k| column(k)).collect::<Result<Vec<_>>>()).transpose())
            .collect::<Result<_>>()?;
        let size = n.div_ceil(4 * rayon::current_num_threads()).clamp(MIN_CHUNK_ROWS, CHUNK_ROWS);
        let chunks: Vec<ChunkOut> = (0..n.div_ceil(size))
            .into_par_iter()
            .map_init(
                || (scratch(), Vec::new(), Vec::new(), Vec::new()),
                |(s, req, opt, values): &mut Scratch<S>, c| {
                    let mut chunk = ChunkOut::default();
                    if !text {
                        chunk.columns = (0..width).map(|_| Vec::with_capacity(size)).collect();
                    }
                    for r in c * size..((c + 1) * size).min(n) {
                        let row_number = first_row + r as u64;
                        req.clear();
                        req.extend(required.iter().map(|v| v[r]));
                        opt.clear();
                        opt.extend(optional.iter().map(|g| g.as_ref().map(|g| g.iter().map(|v| v[r]).collect())));
                        values.clear();
                        let result = compute(s, &Row::new(req, opt), values)
                            .map_err(|e| anyhow!("row {row_number}: {e:#}"))
                            .and_then(|()| match values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                                Some((k, v)) => Err(anyhow!(
                                    "row {row_number}: column `{}` came out as {v} (an overflow of the inputs \
                                     of this row); refusing to write a non-finite value",
                                    layout.outputs[k % width]
                                )),
                                None => Ok(()),
                            });
                        if let Err(e) = result {
                            chunk.bad.push(format!("{e:#}"));
                            if on_error == OnError::Stop {
                                break;
                            }
                            continue;
                        }
                        let rows = values.len().checked_div(width).unwrap_or(1);
                        for k in 0..rows {
                            chunk.source.push(r as u32);
                            let row = &values[k * width..(k + 1) * width];
                            if text {
                                for (i, f) in columns.order.iter().enumerate() {
                                    if i > 0 {
                                        chunk.text.push(b',');
                                    }
                                    match *f {
                                        Field::Kept(c) => write_value(&mut chunk.text, batch.column(c).as_ref(), r),
                                        Field::Output(j) => write_shortest(&mut chunk.text, row[j]),
                                    }
                                }
                                chunk.text.push(b'\n');
                            } else {
                                for (column, &v) in chunk.columns.iter_mut().zip(row) {
                                    column.push(v);
                                }
                            }
                        }
                    }
                    chunk
                },
            )
            .collect();
        // In order: with `Stop`, the rows before the first bad one, then its error.
        let mut done =
            BatchOut { rows: n as u64, text: Vec::new(), batch: None, bad: Vec::new(), stop: None };
        let mut kept = Vec::with_capacity(chunks.len());
        for mut chunk in chunks {
            done.text.append(&mut chunk.text);
            if on_error == OnError::Stop && !chunk.bad.is_empty() {
                done.stop = Some(chunk.bad.swap_remove(0));
                return Ok(done);
            }
            done.bad.append(&mut chunk.bad);
            kept.push(chunk);
        }
        if text {
            return Ok(done);
        }
        let source: Vec<u32> = kept.iter().flat_map(|c| c.source.iter().copied()).collect();
        let whole = source.len() == n && source.iter().enumerate().all(|(i, &r)| i == r as usize);
        let indices = UInt32Array::from(source);
        let mut arrays: Vec<ArrayRef> = Vec::with_capacity(columns.order.len());
        for f in &columns.order {
            arrays.push(match *f {
                Field::Kept(k) if whole => batch.column(k).clone(),
                Field::Kept(k) => arrow_select::take::take(batch.column(k), &indices, None)
                    .map_err(|e| anyhow!("copying column `{}`: {e}", columns.names[k]))?,
                Field::Output(j) => {
                    let mut column = Vec::with_capacity(indices.len());
                    for c in &kept {
                        column.extend_from_slice(&c.columns[j]);
                    }
                    Arc::new(Float64Array::from(column))
                }
            });
        }
        done.batch = Some(
            RecordBatch::try_new(out_schema.clone(), arrays)
                .map_err(|e| anyhow!("assembling the output: {e}"))?,
        );
        Ok(done)
    }
}

/// Streams the CSV `input` through `compute` into a columnar file of `format` (see
/// [`super::table::process_rows`] for `compute` and `handling`). The outputs are `Float64`
/// columns; each kept column is `Float64` when every non-empty field of it in the first batch
/// of rows is a number (an empty field is then a null), else a string column. A later field that
/// is not a number in a column taken as numbers is an error naming the line and the column.
pub fn csv_to_arrow<S, W: Write + Send>(
    input: impl std::io::Read + Send,
    output: &mut W,
    format: Columnar,
    layout: &Layout,
    handling: Handling,
    scratch: impl Fn() -> S + Sync,
    compute: impl Fn(&mut S, &Row, &mut Vec<f64>) -> Result<()> + Sync,
) -> Result<Counts> {
    let mut target = Some(output);
    let mut writer: Option<BatchWriter<&mut W>> = None;
    // The output's columns: the kept columns' names, and the schema once the types are known.
    let mut kept_names: Vec<String> = Vec::new();
    let mut names: Vec<(String, bool)> = Vec::new();
    let mut schema: Option<Arc<Schema>> = None;
    let counts = super::table::process_rows_columns(
        input,
        layout,
        handling,
        scratch,
        compute,
        |columns, blocks| {
            if names.is_empty() {
                for f in &columns.order {
                    names.push(match *f {
                        Field::Kept(k) => {
                            kept_names.push(columns.names[k].clone());
                            (columns.names[k].clone(), false)
                        }
                        Field::Output(j) => (layout.outputs[j].clone(), true),
                    });
                }
            }
            if blocks.iter().all(|b| b.lines.is_empty()) {
                return Ok(());
            }
            let schema = match &schema {
                Some(s) => s.clone(),
                None => {
                    // A column the command reads is numbers; another, numbers when its first rows are.
                    let numeric: Vec<bool> = (0..kept_names.len())
                        .map(|c| {
                            let mut any = false;
                            let all = blocks.iter().all(|b| match &b.kept[c] {
                                KeptColumn::Numbers(_) => {
                                    any = true;
                                    true
                                }
                                KeptColumn::Text(text, ends) => fields(text, ends).all(|t| {
                                    any |= !t.is_empty();
                                    t.is_empty() || parse_number(t).is_some()
                                }),
                            });
                            all && any
                        })
                        .collect();
                    let mut numeric = numeric.into_iter();
                    let fields: Vec<ArrowField> = names
                        .iter()
                        .map(|(name, output)| {
                            if *output {
                                ArrowField::new(name.as_str(), DataType::Float64, false)
                            } else if numeric.next().expect("one per kept column") {
                                ArrowField::new(name.as_str(), DataType::Float64, true)
                            } else {
                                ArrowField::new(name.as_str(), DataType::Utf8, true)
                            }
                        })
                        .collect();
                    let s = Arc::new(Schema::new(fields));
                    writer = Some(BatchWriter::new(format, target.take().expect("once"), &s)?);
                    schema = Some(s.clone());
                    s
                }
            };
            let mut arrays: Vec<ArrayRef> = Vec::with_capacity(names.len());
            let (mut kept, mut output) = (0, 0);
            for field in schema.fields() {
                let is_output = names[arrays.len()].1;
                arrays.push(if is_output {
                let mut column = Vec::with_capacity(blocks.iter().map(|b| b.lines.len()).sum());
                for b in blocks {
                    column.extend_from_slice(&b.values[output]);
                }
                output += 1;
                Arc::new(Float64Array::from(column))
            } else {
                let c = kept;
                kept += 1;
                let name = field.name();
                if let Some(numbers) = numbers_only(blocks, c) {
                    Arc::new(Float64Array::from(numbers))
                } else if field.data_type() == &DataType::Float64 {
                    let mut column = Vec::new();
                    for b in blocks {
                        let KeptColumn::Text(text, ends) = &b.kept[c] else { unreachable!("numbers_only") };
                        for (t, &line) in fields(text, ends).zip(&b.lines) {
                            column.push(if t.is_empty() {
                                None
                            } else {
                                Some(parse_number(t).ok_or_else(|| {
                                    anyhow!(
                                        "line {line}, column `{name}`: `{}` is not a number (the column's first \
                                         rows were numbers, so the Arrow output holds it as numbers)",
                                        String::from_utf8_lossy(t)
                                    )
                                })?)
                            });
                        }
                    }
                    Arc::new(Float64Array::from(column))
                } else {
                    let mut column = Vec::new();
                    for b in blocks {
                        let KeptColumn::Text(text, ends) = &b.kept[c] else {
                            unreachable!("a column the command reads is numbers")
                        };
                        for (t, &line) in fields(text, ends).zip(&b.lines) {
                            column.push(std::str::from_utf8(t).map_err(|_| {
                                anyhow!("line {line}, column `{name}`: the text is not UTF-8")
                            })?);
                        }
                    }
                    Arc::new(arrow_array::StringArray::from(column))
                }
            });
            }
            let batch = RecordBatch::try_new(schema.clone(), arrays)
                .map_err(|e| anyhow!("assembling the output: {e}"))?;
            writer.as_mut().expect("made with the schema").write(&batch)?;
            Ok(())
        },
    );
    let counts = counts?;
    let w = match writer {
        Some(w) => w,
        None => {
            // No row: the columns, the kept ones as strings.
            let fields: Vec<ArrowField> = names
                .iter()
                .map(|(n, output)| {
                    ArrowField::new(
                        n.as_str(),
                        if *output { DataType::Float64 } else { DataType::Utf8 },
                        !output,
                    )
                })
                .collect();
            BatchWriter::new(format, target.take().expect("not used"), &Arc::new(Schema::new(fields)))?
        }
    };
    w.finish()?;
    Ok(counts)
}

/// Kept column `c` of every block, when it holds parsed numbers (a column the command reads).
fn numbers_only(blocks: &[BlockColumns], c: usize) -> Option<Vec<f64>> {
    let mut out = Vec::new();
    for b in blocks {
        let KeptColumn::Numbers(v) = &b.kept[c] else { return None };
        out.extend_from_slice(v);
    }
    Some(out)
}

/// The fields of a kept column's text, split back at their ends.
fn fields<'a>(text: &'a [u8], ends: &'a [usize]) -> impl Iterator<Item = &'a [u8]> {
    let starts = std::iter::once(0).chain(ends.iter().copied());
    starts.zip(ends.iter().copied()).map(move |(a, b)| &text[a..b])
}

/// A kept field as a finite number, if it is one.
fn parse_number(t: &[u8]) -> Option<f64> {
    fast_float2::parse::<f64, _>(t).ok().filter(|v: &f64| v.is_finite())
}
