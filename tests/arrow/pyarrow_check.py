"""The Arrow files of the row commands against pyarrow (the C++ implementation of the format,
not the Rust crates pardyn is built on), run by .ci/run:

    python tests/arrow/pyarrow_check.py PARDYN_BINARY OUT_DIR

pyarrow writes the example trajectory as an Arrow file (lz4-compressed, pyarrow's default, in
batches of 37 rows, with a string and an integer column added); pardyn computes the inverse
dynamics from it into an Arrow file and, from the CSV, into a CSV. pyarrow reads pardyn's file:
the columns are the CSV's, in its order, with the added ones kept with their types and values,
and every number equals the CSV's bit for bit; the same from the CSV input to an Arrow output.
Exits 1 on any difference.
"""

import subprocess
import sys
from pathlib import Path

import pyarrow as pa
import pyarrow.csv as pcsv
import pyarrow.feather as feather


def main():
    binary, out = sys.argv[1], Path(sys.argv[2])
    out.mkdir(parents=True, exist_ok=True)
    csv = Path(__file__).resolve().parents[2] / "examples" / "trajectory.csv"
    table = pcsv.read_csv(csv)
    n = table.num_rows
    table = table.add_column(0, "label", pa.array([f"frame, {r}" for r in range(n)]))
    table = table.append_column("frame", pa.array(range(n), pa.int64()))
    source = out / "trajectory.arrow"
    feather.write_feather(table, source, chunksize=37)
    target = out / "forces.arrow"
    for args in (["--input", str(source), "--output", str(target)], ["--input", str(csv), "--output", str(out / "forces.csv")]):
        subprocess.run([binary, "inverse-dynamics", "--breakdown", *args], check=True)
    got = feather.read_table(target)
    want = pcsv.read_csv(out / "forces.csv")
    inputs = [c for c in table.column_names if c not in ("label", "frame")]
    outputs = [c for c in want.column_names if c not in inputs]
    expected = ["label", *inputs, "frame", *outputs]
    if got.column_names != expected:
        sys.exit(f"columns {got.column_names} where {expected} were expected")
    if got.column("label").to_pylist() != table.column("label").to_pylist():
        sys.exit("the label column was not kept")
    if got.schema.field("frame").type != pa.int64() or got.column("frame").to_pylist() != list(range(n)):
        sys.exit("the integer column was not kept as it was")
    bad = []
    for name in want.column_names:
        if got.schema.field(name).type != pa.float64():
            bad.append(f"{name} is {got.schema.field(name).type}")
        elif got.column(name).to_pylist() != want.column(name).to_pylist():
            bad.append(name)
    if bad:
        sys.exit(f"columns that differ from the CSV path's: {bad}")
    # A CSV input to an Arrow output: the CSV's columns, every one Float64, the same numbers.
    from_csv = out / "forces-from-csv.arrow"
    subprocess.run([binary, "inverse-dynamics", "--breakdown", "--input", str(csv), "--output", str(from_csv)], check=True)
    got = feather.read_table(from_csv)
    if got.column_names != want.column_names:
        sys.exit(f"from CSV: columns {got.column_names} where {want.column_names} were expected")
    bad = [c for c in want.column_names if got.schema.field(c).type != pa.float64() or got.column(c).to_pylist() != want.column(c).to_pylist()]
    if bad:
        sys.exit(f"from CSV: columns that differ from the CSV path's: {bad}")
    print(f"pyarrow: {n} rows, {len(expected)} columns, every number the CSV path's, from Arrow and from CSV")


if __name__ == "__main__":
    main()
