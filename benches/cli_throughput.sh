#!/usr/bin/env bash
# End-to-end throughput and peak memory of the row commands on a generated million-row file:
# parse, compute and write, in parallel blocks, through the real release binary.
#   benches/cli_throughput.sh [ROWS_DIR]     (figures in BENCHMARKS.md)
# With PYTHON naming a Python that has pyarrow, the same rows as Arrow IPC and Parquet files too.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin="$PWD/target/release/pardyn"
dir="${1:-$(mktemp -d)}"
mkdir -p "$dir"
# The workspace tour (9.6 s) sampled at 104 167 Hz: 1 000 003 rows of t, pose, rates, accelerations.
"$bin" trajectory --rate 104167 --output "$dir/trajectory.csv"
"$bin" inverse-dynamics --input "$dir/trajectory.csv" --output "$dir/forces.csv"
rows=$(($(wc -l < "$dir/trajectory.csv") - 1))
echo "rows: $rows; cores: $(nproc)"
printf '| command | input | wall s | CPU s | rows/s (wall) | peak RSS MB |\n|---|---|---:|---:|---:|---:|\n'
run() {
  local name="$1" input="$2" output="$3"; shift 3
  local t
  t=$( { /usr/bin/time -f "%e %U %S %M" "$bin" "$name" "$@" --input "$dir/$input" --output "$output" > /dev/null; } 2>&1 | tail -1)
  read -r wall user sys rss <<< "$t"
  awk -v n="$name $*" -v i="$input" -v o="$output" -v w="$wall" -v u="$user" -v s="$sys" -v m="$rss" -v r="$rows" \
    'BEGIN { printf "| %s → %s | %s | %.2f | %.2f | %.0f | %.1f |\n", n, (o == "/dev/null" ? "null" : "file"), i, w, u + s, r / w, m / 1024 }'
}
# Every row command from the inputs of extension $1 into each output given after it.
suite() {
  local ext="$1" out; shift
  for out in "$@"; do
    run inverse-dynamics "trajectory.$ext" "$out"
    run inverse-dynamics "trajectory.$ext" "$out" --breakdown
    run inverse-kinematics "trajectory.$ext" "$out"
    run forward-kinematics "forces.$ext" "$out"
    run forward-dynamics "forces.$ext" "$out"
  done
}
suite csv /dev/null "$dir/out.csv"
# Arrow IPC in and out: the same rows, converted by pyarrow (pardyn reads Arrow and writes either).
if [ -n "${PYTHON:-}" ] && "$PYTHON" -c "import pyarrow" 2>/dev/null; then
  for f in trajectory forces; do
    "$PYTHON" -c "import pyarrow.csv as c, pyarrow.feather as f, sys; f.write_feather(c.read_csv(sys.argv[1]), sys.argv[2], compression='uncompressed', chunksize=65536)" \
      "$dir/$f.csv" "$dir/$f.arrow"
  done
  suite arrow /dev/null "$dir/out.arrow"
  # Parquet in and out: the same rows, snappy-compressed in row groups of 65 536 rows.
  for f in trajectory forces; do
    "$PYTHON" -c "import pyarrow.csv as c, pyarrow.parquet as p, sys; p.write_table(c.read_csv(sys.argv[1]), sys.argv[2], row_group_size=65536)" \
      "$dir/$f.csv" "$dir/$f.parquet"
  done
  suite parquet /dev/null "$dir/out.parquet"
fi
