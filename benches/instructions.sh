#!/usr/bin/env bash
# Instructions per call of the fast paths (inverse dynamics, forward dynamics, one RK4 step) on
# every preset and the built-in RCID, counted by valgrind's callgrind, which the machine's load
# does not change: the difference between 1 200 and 200 calls of examples/profile_fast_path.rs
# over 64 states of each task workspace (sampled once per model, outside valgrind, and read from a
# file by every counted run), divided by 1 000 (the driver's setup cancels out). And
# the control loop's cycle (computed torque, examples/profile_control_cycle.rs fed by the ideal
# plant at 1 kHz): the instructions inside `ControlLoop::cycle` over 1 600 and 600 cycles.
#
#   benches/instructions.sh            compare with benches/instructions.budget; exit 1 when a
#                                      figure is more than 2 % above its budget
#   benches/instructions.sh --update   write the measured figures as the new budget (when the
#                                      code got faster, or a slower figure is accepted on purpose)
#
# Without valgrind it says so and exits 0 (nothing measured).
set -euo pipefail
cd "$(dirname "$0")/.."
budget_file=benches/instructions.budget
slack_percent=2
if ! command -v valgrind > /dev/null; then
  echo "instruction budget: valgrind is not installed here; nothing measured"
  exit 0
fi
cargo build --release --quiet --example profile_fast_path --example profile_control_cycle
driver=target/release/examples/profile_fast_path
cycle_driver=target/release/examples/profile_control_cycle
count() { # CALL N MODEL STATES: the instructions of the whole run
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$driver" "$1" "$2" "$3" "$4" 2>&1 \
    | awk '/Collected/ { print $4 }'
}
measured=$(mktemp)
states=$(mktemp -d)
for model in rcid-geometry rcid hexaglide gough-stewart servo-hexapod; do
  # The built-in RCID as the shortest model file, its `[geometry]` section with the defaults.
  arg=$model
  if [ "$model" = rcid-geometry ]; then arg="$states/geometry.toml"; echo "[geometry]" > "$arg"; fi
  # The 64 states sampled once, outside valgrind (the sampling is most of a run's instructions),
  # and read by every run: the same calls as from the sampling itself.
  "$driver" states 0 "$arg" > "$states/$model.csv"
  for call in inverse forward rk4; do
    # "0200", not "200": the two runs' arguments have the same length, so their stacks are laid
    # out alike and the setup's copies (whose cost depends on their buffers' alignment) cancel.
    small=$(count "$call" 0200 "$arg" "$states/$model.csv"); large=$(count "$call" 1200 "$arg" "$states/$model.csv")
    echo "$model $call $(( (large - small) / 1000 ))" >> "$measured"
  done
done
cycle_count() { # N PRESET: the instructions inside the loop's cycles
  valgrind --tool=callgrind --toggle-collect='*ControlLoop*cycle*' --callgrind-out-file=/dev/null \
    "$cycle_driver" "$1" "$2" computed-torque 2>&1 | awk '/Collected/ { print $4 }'
}
for model in gough-stewart servo-hexapod; do
  small=$(cycle_count 0600 "$model"); large=$(cycle_count 1600 "$model")
  echo "$model control-cycle $(( (large - small) / 1000 ))" >> "$measured"
done
if [ "${1:-}" = "--update" ]; then
  {
    echo "# Instructions per call (benches/instructions.sh --update): model call instructions."
    echo "# .ci/run fails when a figure rises more than ${slack_percent} % above this; lower it when the code gets faster."
    cat "$measured"
  } > "$budget_file"
  cat "$budget_file"
  rm -f "$measured"; rm -rf "$states"
  exit 0
fi
status=0
printf '%-16s %-13s %10s %10s %8s\n' model call budget measured change
while read -r model call value; do
  limit=$(awk -v m="$model" -v c="$call" '$1 == m && $2 == c { print $3 }' "$budget_file")
  if [ -z "$limit" ]; then
    echo "no budget for $model $call (measured $value): run benches/instructions.sh --update"
    status=1
    continue
  fi
  change=$(awk -v v="$value" -v l="$limit" 'BEGIN { printf "%+.2f %%", 100 * (v - l) / l }')
  printf '%-16s %-13s %10s %10s %8s\n' "$model" "$call" "$limit" "$value" "$change"
  if [ $(( value * 100 )) -gt $(( limit * (100 + slack_percent) )) ]; then
    echo "  over budget: $model $call costs $value instructions, more than ${slack_percent} % above $limit"
    status=1
  fi
done < "$measured"
rm -f "$measured"; rm -rf "$states"
[ "$status" -eq 0 ] && echo "instruction budget: every figure within ${slack_percent} % of benches/instructions.budget"
exit "$status"
