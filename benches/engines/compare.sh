#!/usr/bin/env bash
# pardyn against MuJoCo, instructions per call on the same states (benches/engines/compare.py):
# builds pardyn and its profiling driver, installs MuJoCo from its wheel into a venv, compiles
# the MuJoCo driver against the wheel's library and headers with the system's compiler, counts.
#
#   benches/engines/compare.sh            print the table
#   benches/engines/compare.sh --write    and write it into BENCHMARKS.md
set -euo pipefail
cd "$(dirname "$0")/../.."
command -v valgrind > /dev/null || { echo "valgrind is not installed: nothing counted"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo build --release --quiet --bin pardyn --example profile_fast_path
python3 -m venv "$work/venv"
"$work/venv/bin/pip" install --quiet --disable-pip-version-check mujoco numpy
mj=$("$work/venv/bin/python" -c 'import mujoco, os; print(os.path.dirname(mujoco.__file__))')
lib=$(ls "$mj"/libmujoco.so.* | head -1)
cc -O2 -Wall -Wextra -Werror -I"$mj/include" benches/engines/mujoco_count.c "$lib" -Wl,-rpath,"$mj" -o "$work/mujoco_count"
write=()
[ "${1:-}" = "--write" ] && write=(--write BENCHMARKS.md)
"$work/venv/bin/python" benches/engines/compare.py target/release/pardyn target/release/examples/profile_fast_path \
  "$work/mujoco_count" "$work/out" "${write[@]}"
