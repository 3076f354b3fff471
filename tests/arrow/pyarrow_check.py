"""The Arrow and Parquet files of the row commands against pyarrow (the C++ implementation of
the formats, not the Rust crates pardyn is built on), run by .ci/run:

    python tests/arrow/pyarrow_check.py PARDYN_BINARY OUT_DIR

pyarrow writes the example trajectory as an Arrow file (lz4-compressed, pyarrow's default, in
batches of 37 rows) and as a Parquet file (snappy, pyarrow's default, in row groups of 37 rows),
each with a string and an integer column added; pardyn computes the inverse dynamics from it into
a file of the same format and, from the CSV, into a CSV. pyarrow reads pardyn's file: the columns
are the CSV's, in its order, with the added ones kept with their types and values, and every
number equals the CSV's bit for bit; the same from the CSV input to an Arrow or Parquet output.
Every other codec pyarrow writes (Parquet: none, gzip, lz4, zstd as polars writes by default,
brotli; Arrow: none, zstd) reads to the CSV path's output byte for byte. Exits 1 on any
difference.
"""

import subprocess
import sys
from pathlib import Path

import pyarrow as pa
import pyarrow.csv as pcsv
import pyarrow.feather as feather
import pyarrow.parquet as pq

FORMATS = {
    "arrow": (lambda table, path: feather.write_feather(table, path, chunksize=37), feather.read_table),
    "parquet": (lambda table, path: pq.write_table(table, path, row_group_size=37), pq.read_table),
}


def main():
    binary, out = sys.argv[1], Path(sys.argv[2])
    out.mkdir(parents=True, exist_ok=True)
    for ext in FORMATS:
        check(binary, out, ext)
    # The other codecs: every page read to the CSV path's output, byte for byte.
    csv = Path(__file__).resolve().parents[2] / "examples" / "trajectory.csv"
    want = subprocess.run([binary, "inverse-dynamics", "--input", str(csv)], capture_output=True, check=True).stdout
    table = pcsv.read_csv(csv)
    codecs = [("parquet", c) for c in ("none", "gzip", "lz4", "zstd", "brotli")] + [("arrow", c) for c in ("uncompressed", "zstd")]
    for ext, codec in codecs:
        path = out / f"trajectory-{codec}.{ext}"
        if ext == "parquet":
            pq.write_table(table, path, compression=codec, row_group_size=37)
        else:
            feather.write_feather(table, path, compression=codec, chunksize=37)
        run = subprocess.run([binary, "inverse-dynamics", "--input", str(path)], capture_output=True)
        if run.returncode != 0 or run.stdout != want:
            sys.exit(f"a {codec} {ext} file: exit {run.returncode}, {run.stderr.decode()!r}, or other numbers than the CSV's")
    print(f"pyarrow: {', '.join(f'{c} {e}' for e, c in codecs)} files read as the CSV")


def check(binary, out, ext):
    write, read = FORMATS[ext]
    csv = Path(__file__).resolve().parents[2] / "examples" / "trajectory.csv"
    table = pcsv.read_csv(csv)
    n = table.num_rows
    table = table.add_column(0, "label", pa.array([f"frame, {r}" for r in range(n)]))
    table = table.append_column("frame", pa.array(range(n), pa.int64()))
    source = out / f"trajectory.{ext}"
    write(table, source)
    target = out / f"forces.{ext}"
    for args in (["--input", str(source), "--output", str(target)], ["--input", str(csv), "--output", str(out / "forces.csv")]):
        subprocess.run([binary, "inverse-dynamics", "--breakdown", *args], check=True)
    got = read(target)
    want = pcsv.read_csv(out / "forces.csv")
    inputs = [c for c in table.column_names if c not in ("label", "frame")]
    outputs = [c for c in want.column_names if c not in inputs]
    expected = ["label", *inputs, "frame", *outputs]
    if got.column_names != expected:
        sys.exit(f"{ext}: columns {got.column_names} where {expected} were expected")
    if got.column("label").to_pylist() != table.column("label").to_pylist():
        sys.exit(f"{ext}: the label column was not kept")
    if got.schema.field("frame").type != pa.int64() or got.column("frame").to_pylist() != list(range(n)):
        sys.exit(f"{ext}: the integer column was not kept as it was")
    bad = []
    for name in want.column_names:
        if got.schema.field(name).type != pa.float64():
            bad.append(f"{name} is {got.schema.field(name).type}")
        elif got.column(name).to_pylist() != want.column(name).to_pylist():
            bad.append(name)
    if bad:
        sys.exit(f"{ext}: columns that differ from the CSV path's: {bad}")
    # A CSV input to a columnar output: the CSV's columns, every one Float64, the same numbers.
    from_csv = out / f"forces-from-csv.{ext}"
    subprocess.run([binary, "inverse-dynamics", "--breakdown", "--input", str(csv), "--output", str(from_csv)], check=True)
    got = read(from_csv)
    if got.column_names != want.column_names:
        sys.exit(f"{ext} from CSV: columns {got.column_names} where {want.column_names} were expected")
    bad = [c for c in want.column_names if got.schema.field(c).type != pa.float64() or got.column(c).to_pylist() != want.column(c).to_pylist()]
    if bad:
        sys.exit(f"{ext} from CSV: columns that differ from the CSV path's: {bad}")
    print(f"pyarrow, {ext}: {n} rows, {len(expected)} columns, every number the CSV path's, from {ext} and from CSV")


if __name__ == "__main__":
    main()
