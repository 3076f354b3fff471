//! Arrow IPC and Parquet files through the real binary: a columnar input gives, column for
//! column, the numbers of the same rows given as CSV (the CSV path is the reference: its numbers
//! read back to the same f64), the input's other columns keep their types and values, batches
//! (Parquet row groups) and skipped rows keep each row with its own kept values, and a bad input
//! names the row and the column. Every test runs on both formats, chosen by the extension.
#![cfg(feature = "arrow")]

use std::path::Path;
use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int64Type};
use arrow_array::{ArrayRef, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use assert_cmd::Command;

fn pardyn() -> Command {
    Command::cargo_bin("pardyn").unwrap()
}

/// The example trajectory: its header and rows.
fn trajectory() -> (Vec<String>, Vec<Vec<f64>>) {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let head = lines.next().unwrap().split(',').map(String::from).collect();
    (head, lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect())
}

/// The label of row r (a string column the commands copy through).
fn label(r: usize) -> String {
    format!("frame, \"{r}\"")
}

/// The two columnar formats, by the extension that names them.
const FORMATS: [&str; 2] = ["arrow", "parquet"];

/// A record batch writer of either format, by `path`'s extension.
enum Writer {
    Arrow(Box<arrow_ipc::writer::FileWriter<std::fs::File>>),
    Parquet(Box<parquet::arrow::ArrowWriter<std::fs::File>>),
}

impl Writer {
    /// Parquet with row groups of `group` rows.
    fn new(path: &Path, schema: &Arc<Schema>, group: usize) -> Self {
        let file = std::fs::File::create(path).unwrap();
        if path.extension().unwrap() == "parquet" {
            let props = parquet::file::properties::WriterProperties::builder()
                .set_max_row_group_row_count(Some(group))
                .build();
            Writer::Parquet(Box::new(
                parquet::arrow::ArrowWriter::try_new(file, schema.clone(), Some(props)).unwrap(),
            ))
        } else {
            Writer::Arrow(Box::new(arrow_ipc::writer::FileWriter::try_new(file, schema).unwrap()))
        }
    }
    fn write(&mut self, b: &RecordBatch) {
        match self {
            Writer::Arrow(w) => w.write(b).unwrap(),
            Writer::Parquet(w) => w.write(b).unwrap(),
        }
    }
    fn finish(self) {
        match self {
            Writer::Arrow(mut w) => w.finish().unwrap(),
            Writer::Parquet(w) => {
                w.close().unwrap();
            }
        }
    }
}

/// Writes `rows` with `head` as a columnar file (by the extension) in batches (row groups) of
/// `batch` rows, with a string column `label` first and an integer column `frame` last.
fn write_arrow(path: &Path, head: &[String], rows: &[Vec<f64>], batch: usize) {
    let mut fields = vec![Field::new("label", DataType::Utf8, false)];
    fields.extend(head.iter().map(|h| Field::new(h, DataType::Float64, false)));
    fields.push(Field::new("frame", DataType::Int64, false));
    let schema = Arc::new(Schema::new(fields));
    let mut w = Writer::new(path, &schema, batch);
    for start in (0..rows.len()).step_by(batch) {
        let part = &rows[start..(start + batch).min(rows.len())];
        let mut columns: Vec<ArrayRef> =
            vec![Arc::new(StringArray::from_iter_values((start..start + part.len()).map(label)))];
        for c in 0..head.len() {
            columns.push(Arc::new(Float64Array::from_iter_values(part.iter().map(|r| r[c]))));
        }
        columns.push(Arc::new(Int64Array::from_iter_values((start..start + part.len()).map(|r| r as i64))));
        w.write(&RecordBatch::try_new(schema.clone(), columns).unwrap());
    }
    w.finish();
}

/// Every batch of a columnar file (by the extension): its column names and batches.
fn read_arrow(path: &Path) -> (Vec<String>, Vec<RecordBatch>) {
    let file = std::fs::File::open(path).unwrap();
    let parquet = ["parquet", "pq"].iter().any(|e| path.extension().unwrap() == *e);
    let (schema, batches): (Arc<Schema>, Vec<RecordBatch>) = if parquet {
        let r = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
            .unwrap()
            .build()
            .unwrap();
        (arrow_array::RecordBatchReader::schema(&r), r.map(Result::unwrap).collect())
    } else {
        let r = arrow_ipc::reader::FileReader::try_new(file, None).unwrap();
        (r.schema(), r.map(Result::unwrap).collect())
    };
    (schema.fields().iter().map(|f| f.name().clone()).collect(), batches)
}

fn floats(batches: &[RecordBatch], name: &str) -> Vec<f64> {
    batches
        .iter()
        .flat_map(|b| b.column_by_name(name).unwrap().as_primitive::<Float64Type>().values().to_vec())
        .collect()
}

fn strings(batches: &[RecordBatch], name: &str) -> Vec<String> {
    batches
        .iter()
        .flat_map(|b| {
            b.column_by_name(name).unwrap().as_string::<i32>().iter().map(|s| s.unwrap().to_string())
        })
        .collect()
}

fn integers(batches: &[RecordBatch], name: &str) -> Vec<i64> {
    batches
        .iter()
        .flat_map(|b| b.column_by_name(name).unwrap().as_primitive::<Int64Type>().values().to_vec())
        .collect()
}

/// The CSV path's output: header and rows of numbers.
fn csv_output(args: &[&str], input: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let out = pardyn().args(args).args(["--input", input.to_str().unwrap()]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // A text field (a label, an empty note) reads as NaN; the tests compare the numbers.
    let mut reader = csv::Reader::from_reader(&out.stdout[..]);
    let head = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader
        .records()
        .map(|r| r.unwrap().iter().map(|v| v.parse().unwrap_or(f64::NAN)).collect())
        .collect();
    (head, rows)
}

#[test]
fn an_arrow_input_gives_the_csv_paths_numbers_with_its_own_columns_kept() {
    let dir = tempfile::tempdir().unwrap();
    let (head, rows) = trajectory();
    let csv = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/trajectory.csv");
    // Each format in and out, and each into the other.
    for (from, to, command) in [
        ("arrow", "arrow", &["inverse-dynamics", "--breakdown"][..]),
        ("arrow", "arrow", &["inverse-kinematics"]),
        ("parquet", "parquet", &["inverse-dynamics", "--breakdown"]),
        ("parquet", "parquet", &["inverse-kinematics"]),
        ("arrow", "pq", &["inverse-dynamics"]),
        ("parquet", "arrow", &["inverse-dynamics"]),
    ] {
        let input = dir.path().join(format!("in.{from}"));
        // Batches of 37 rows: row numbers and kept values must follow each row across batches.
        write_arrow(&input, &head, &rows, 37);
        let output = dir.path().join(format!("out.{to}"));
        let run = pardyn()
            .args(command)
            .args(["--input", input.to_str().unwrap(), "--output", output.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let (want_head, want) = csv_output(command, Path::new(csv));
        let (names, batches) = read_arrow(&output);
        // The CSV's columns in the CSV's order, between the label and the frame.
        assert_eq!(names.first().map(String::as_str), Some("label"));
        assert_eq!(&names[1..head.len() + 1], &want_head[..head.len()]);
        assert_eq!(names[head.len() + 1], "frame");
        assert_eq!(&names[head.len() + 2..], &want_head[head.len()..]);
        for (c, name) in want_head.iter().enumerate() {
            let got = floats(&batches, name);
            assert_eq!(got.len(), want.len(), "{name}");
            for (r, (g, w)) in got.iter().zip(&want).enumerate() {
                assert_eq!(
                    g.to_bits(),
                    w[c].to_bits(),
                    "{from} to {to}: {command:?} row {} column {name}",
                    r + 1
                );
            }
        }
        let labels = strings(&batches, "label");
        assert_eq!(labels, (0..rows.len()).map(label).collect::<Vec<_>>());
        let frames = integers(&batches, "frame");
        assert_eq!(frames, (0..rows.len() as i64).collect::<Vec<_>>());
    }
}

#[test]
fn an_arrow_input_to_csv_writes_the_csv_paths_text_with_its_columns_kept() {
    for ext in ["feather", "parquet"] {
        to_csv(ext);
    }
}

fn to_csv(ext: &str) {
    let dir = tempfile::tempdir().unwrap();
    let (head, rows) = trajectory();
    let input = dir.path().join(format!("in.{ext}"));
    write_arrow(&input, &head, &rows, 64);
    let out = pardyn().args(["inverse-dynamics", "--input", input.to_str().unwrap()]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let csv = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/trajectory.csv");
    let reference = pardyn().args(["inverse-dynamics", "--input", csv]).output().unwrap();
    let reference = String::from_utf8(reference.stdout).unwrap();
    let mut lines = text.lines();
    let mut want = reference.lines();
    let header = lines.next().unwrap();
    let want_header = want.next().unwrap();
    let n = head.len();
    let outputs = &want_header[want_header.split(',').take(n).map(|f| f.len() + 1).sum::<usize>()..];
    assert_eq!(header, format!("label,{},frame,{outputs}", head.join(",")));
    let mut count = 0;
    for (r, (line, want)) in lines.zip(want).enumerate() {
        // The label is quoted (it holds a comma and quotes); the rest is the CSV path's text
        // for the numbers, the frame an integer.
        let quoted = format!("\"frame, \"\"{r}\"\"\",");
        assert!(line.starts_with(&quoted), "{ext}: row {}: {line}", r + 1);
        let rest: Vec<&str> = line[quoted.len()..].split(',').collect();
        let want: Vec<&str> = want.split(',').collect();
        for c in 0..n {
            assert_eq!(rest[c].parse::<f64>().unwrap().to_bits(), want[c].parse::<f64>().unwrap().to_bits());
        }
        assert_eq!(rest[n], r.to_string());
        assert_eq!(&rest[n + 1..], &want[n..], "{ext}: row {}", r + 1);
        count += 1;
    }
    assert_eq!(count, rows.len());
}

#[test]
fn skipped_rows_keep_every_other_row_with_its_own_values() {
    for ext in FORMATS {
        skipped_rows(ext);
    }
}

fn skipped_rows(ext: &str) {
    let dir = tempfile::tempdir().unwrap();
    let (head, one) = trajectory();
    // The trajectory 90 times over (18,090 rows: a Parquet input is read in batches of 16,384
    // rows, so the rows are counted across two of them).
    let mut rows: Vec<Vec<f64>> = (0..90).flat_map(|_| one.iter().cloned()).collect();
    // Rows 50, 120 and 17,000 far above the strokes: not reachable.
    let z = head.iter().position(|h| h == "z").unwrap();
    let bad = [49, 119, 16_999];
    for r in bad {
        rows[r][z] = 5.0;
    }
    let input = dir.path().join(format!("in.{ext}"));
    write_arrow(&input, &head, &rows, 50);
    let output = dir.path().join(format!("out.{ext}"));
    let run = pardyn()
        .args(["inverse-kinematics", "--on-error", "skip", "--input", input.to_str().unwrap()])
        .args(["--output", output.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(3), "{err}");
    assert!(
        err.contains("row 50:") && err.contains("row 120:") && err.contains("row 17000:"),
        "{ext}: {err}"
    );
    assert!(err.contains(&format!("3 of {} rows skipped", rows.len())), "{err}");
    let (_, batches) = read_arrow(&output);
    let frames = integers(&batches, "frame");
    let kept: Vec<i64> = (0..rows.len() as i64).filter(|r| !bad.contains(&(*r as usize))).collect();
    assert_eq!(frames, kept, "{ext}");
    // Each kept row's z is its own (the take follows the rows).
    let zs = floats(&batches, "z");
    assert!(
        zs.iter().zip(&kept).all(|(z_out, &r)| z_out.to_bits() == rows[r as usize][z].to_bits()),
        "{ext}"
    );
}

#[test]
fn a_bad_arrow_input_names_the_row_and_the_column() {
    for ext in FORMATS {
        bad_input(ext);
    }
}

fn bad_input(ext: &str) {
    let dir = tempfile::tempdir().unwrap();
    let (head, mut rows) = trajectory();
    let run = |path: &Path, extra: &[&str]| {
        let out = pardyn()
            .args(["inverse-dynamics", "--input", path.to_str().unwrap()])
            .args(extra)
            .output()
            .unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
    };
    // A NaN on row 77.
    let dtheta = head.iter().position(|h| h == "dtheta").unwrap();
    rows[76][dtheta] = f64::NAN;
    let input = dir.path().join(format!("nan.{ext}"));
    write_arrow(&input, &head, &rows, 30);
    let (code, err) = run(&input, &[]);
    assert_eq!(code, Some(1));
    assert!(err.contains("row 77, column `dtheta`: NaN is not a finite number"), "{ext}: {err}");
    // A missing column.
    let short: Vec<String> = head.iter().filter(|h| *h != "ddz").cloned().collect();
    let rows_short: Vec<Vec<f64>> = trajectory()
        .1
        .iter()
        .map(|r| r.iter().zip(&head).filter(|(_, h)| *h != "ddz").map(|(v, _)| *v).collect())
        .collect();
    let input = dir.path().join(format!("short.{ext}"));
    write_arrow(&input, &short, &rows_short, 100);
    let (code, err) = run(&input, &[]);
    assert_eq!(code, Some(1));
    assert!(err.contains("missing column(s) `ddz`"), "{ext}: {err}");
    // Not a columnar file at all.
    let fake = dir.path().join(format!("fake.{ext}"));
    std::fs::write(&fake, "t,x\n0,1\n").unwrap();
    let (code, err) = run(&fake, &[]);
    assert_eq!(code, Some(1));
    let what = if ext == "parquet" { "is not a Parquet file" } else { "is not an Arrow IPC file" };
    assert!(err.contains(what), "{err}");
}

/// The example trajectory's rows `copies` times over (t shifted), as CSV with a quoted label
/// first, a `count` column of integers and an empty `note` column last; `count` of the row
/// numbered `text_at` (from 0) is `n/a`.
fn csv_with_kept_columns(copies: usize, text_at: Option<usize>) -> (String, Vec<String>, Vec<Vec<f64>>) {
    let (head, rows) = trajectory();
    let mut text = format!("label,{},count,note\n", head.join(","));
    let mut all = Vec::new();
    for copy in 0..copies {
        for row in &rows {
            let r = all.len();
            let mut row = row.clone();
            row[0] += 2.0 * copy as f64;
            let values: Vec<String> = row.iter().map(|v| format!("{v:e}")).collect();
            let count = if text_at == Some(r) { "n/a".to_string() } else { r.to_string() };
            text += &format!("\"{}\",{},{count},\n", label(r).replace('"', "\"\""), values.join(","));
            all.push(row);
        }
    }
    (text, head, all)
}

#[test]
fn a_csv_input_to_arrow_gives_the_csv_paths_numbers_and_types_its_kept_columns() {
    for ext in FORMATS {
        from_csv(ext);
    }
}

fn from_csv(ext: &str) {
    let dir = tempfile::tempdir().unwrap();
    // Three thousand rows: more than one batch of the CSV reader (8 blocks of 64 KiB).
    let (text, head, rows) = csv_with_kept_columns(15, None);
    let input = dir.path().join("in.csv");
    std::fs::write(&input, &text).unwrap();
    let output = dir.path().join(format!("out.{ext}"));
    let run = pardyn()
        .args(["inverse-dynamics", "--input", input.to_str().unwrap(), "--output", output.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let (want_head, want) = csv_output(&["inverse-dynamics"], &input);
    let (names, batches) = read_arrow(&output);
    assert_eq!(names, want_head);
    let schema = batches[0].schema();
    assert_eq!(schema.field_with_name("label").unwrap().data_type(), &DataType::Utf8);
    assert_eq!(schema.field_with_name("note").unwrap().data_type(), &DataType::Utf8, "all empty: text");
    assert_eq!(schema.field_with_name("count").unwrap().data_type(), &DataType::Float64);
    let labels = strings(&batches, "label");
    assert_eq!(labels, (0..rows.len()).map(label).collect::<Vec<_>>());
    assert_eq!(floats(&batches, "count"), (0..rows.len()).map(|r| r as f64).collect::<Vec<_>>());
    // Every numeric column, kept or computed, the CSV path's number (which reads back exactly).
    for (c, name) in want_head.iter().enumerate() {
        if ["label", "note"].contains(&name.as_str()) {
            continue;
        }
        let got = floats(&batches, name);
        for (r, (g, w)) in got.iter().zip(&want).enumerate() {
            assert_eq!(g.to_bits(), w[c].to_bits(), "{ext}: row {} column {name}", r + 1);
        }
    }
    assert_eq!(want.len(), rows.len());
    assert!(head.iter().all(|h| names.contains(h)));
    // A kept column of numbers with a word in a later batch: the line and the column.
    let (text, _, _) = csv_with_kept_columns(15, Some(2500));
    std::fs::write(&input, &text).unwrap();
    let out = pardyn()
        .args(["inverse-dynamics", "--input", input.to_str().unwrap(), "--output", output.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("line 2502, column `count`: `n/a` is not a number"), "{err}");
}
