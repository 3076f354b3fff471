#!/usr/bin/env bash
# pardyn against MuJoCo and Pinocchio, instructions per call on the same states
# (benches/engines/compare.py): builds pardyn and its profiling driver, installs MuJoCo and
# Pinocchio from their wheels into a venv, compiles the MuJoCo driver (C) and the Pinocchio driver
# (C++, about 90 s) against the wheels' libraries and headers with the system's compilers, counts.
#
#   benches/engines/compare.sh                   print the table
#   benches/engines/compare.sh --write           and write it into BENCHMARKS.md
#   benches/engines/compare.sh --no-pinocchio    MuJoCo alone (as .ci/run counts it)
set -euo pipefail
cd "$(dirname "$0")/../.."
command -v valgrind > /dev/null || { echo "valgrind is not installed: nothing counted"; exit 1; }
write=() pinocchio=1
for a in "$@"; do
  case "$a" in
    --write) write=(--write BENCHMARKS.md) ;;
    --no-pinocchio) pinocchio=0 ;;
    *) echo "unknown option $a"; exit 2 ;;
  esac
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo build --release --quiet --bin pardyn --example profile_fast_path
python3 -m venv "$work/venv"
packages=(mujoco numpy)
# Pinocchio's wheel carries its libraries and headers but not those of Eigen and urdfdom, which
# its headers include: their cmeel wheels.
[ "$pinocchio" = 1 ] && packages+=(pin cmeel-eigen cmeel-urdfdom-headers)
"$work/venv/bin/pip" install --quiet --disable-pip-version-check "${packages[@]}"
mj=$("$work/venv/bin/python" -c 'import mujoco, os; print(os.path.dirname(mujoco.__file__))')
lib=$(ls "$mj"/libmujoco.so.* | head -1)
cc -O2 -Wall -Wextra -Werror -I"$mj/include" benches/engines/mujoco_count.c "$lib" -Wl,-rpath,"$mj" -o "$work/mujoco_count"
extra=()
if [ "$pinocchio" = 1 ]; then
  prefix="$(dirname "$mj")/cmeel.prefix" # the wheels' common install prefix in site-packages
  # The definitions Pinocchio's CMake targets give their users (lib/cmake/pinocchio).
  c++ -std=c++17 -O2 -DNDEBUG -Wno-deprecated-declarations -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION -DBOOST_MPL_LIMIT_LIST_SIZE=30 \
    -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS \
    -I"$prefix/include" -I"$prefix/include/eigen3" -I"$prefix/include/urdfdom_headers" \
    benches/engines/pinocchio_count.cpp -L"$prefix/lib" -lpinocchio_default -lpinocchio_parsers \
    -Wl,-rpath,"$prefix/lib" -o "$work/pinocchio_count"
  extra=(--pinocchio "$work/pinocchio_count")
fi
"$work/venv/bin/python" benches/engines/compare.py target/release/pardyn target/release/examples/profile_fast_path \
  "$work/mujoco_count" "$work/out" "${write[@]}" "${extra[@]}"
