#!/usr/bin/env bash
# Instruction counts of the hot benches (valgrind --tool=callgrind), which repeat exactly for
# the same binary and input: one line per figure, `<bench id> <instructions per call>`.
#
#   benches/instructions.sh            # every figure
#   benches/instructions.sh step/      # the figures whose id starts with step/
#
# The bench cases are those of the criterion benches (benches/common), built with the bench
# profile; the `rrr3 run` figure is the release binary's whole process, (0.3 s run − 0.1 s
# run) / 2000 steps, so that start-up and set-up cancel. Needs valgrind (not needed by CI).
set -euo pipefail
cd "$(dirname "$0")/.."
filter="${1:-}"
command -v valgrind >/dev/null || { echo "instructions.sh: valgrind is not installed" >&2; exit 2; }

bin=$(cargo bench --bench instructions --no-run --message-format=json 2>/dev/null \
  | sed -n 's/.*"executable":"\([^"]*\)".*/\1/p' | tail -1)
[ -x "$bin" ] || { echo "instructions.sh: could not build the instructions bench" >&2; exit 2; }

# Collected instructions of a command under callgrind.
collected() {
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 >/dev/null \
    | sed -n 's/.*Collected : \([0-9]*\).*/\1/p' | tail -1
}

case_count() { # id, calls
  local total
  total=$(collected --toggle-collect='*measured*' "$bin" --case "$1" "$2")
  echo "$1 $(( (total + $2 / 2) / $2 ))"
}

for spec in \
  "geometry/fk_branch_follow 2000" \
  "geometry/fk_all_modes 200" \
  "velocity/velocity_all 2000" \
  "step/step_fk_dynamics 2000" \
  "step/step_fk_dynamics_from 2000" \
  "sim/closed_loop_step_rk4 500" \
  "sim/paper_scenario 1" \
  "analysis/corridor_paper 5" \
  "analysis/corridor_paper_checked 2" \
  "analysis/corridor_margin_paper 5"; do
  set -- $spec
  [[ "$1" == "$filter"* ]] && case_count "$1" "$2"
done

# The sweep runs on worker threads, which never enter `measured`: count the whole process
# (all threads) for 2 sweeps and for 1, and take the difference.
if [[ "sim/sweep_100" == "$filter"* ]]; then
  one=$(collected "$bin" --case sim/sweep_100 1)
  two=$(collected "$bin" --case sim/sweep_100 2)
  echo "sim/sweep_100 $(( two - one ))"
fi

if [[ "cli/run_per_step" == "$filter"* ]]; then
  cargo build --release -p rrr3-cli --quiet
  rrr3="${CARGO_TARGET_DIR:-target}/release/rrr3"
  out=$(mktemp -d)
  short=$(collected "$rrr3" run --no-plots --quiet --duration 0.1 --out "$out/a")
  long=$(collected "$rrr3" run --no-plots --quiet --duration 0.3 --out "$out/b")
  rm -rf "$out"
  echo "cli/run_per_step $(( (long - short + 1000) / 2000 ))"
fi

# The whole `rrr3 corridor --json` of the paper's scenario (ρ = 30 rad/m), start-up included.
if [[ "cli/corridor_json" == "$filter"* ]]; then
  cargo build --release -p rrr3-cli --quiet
  rrr3="${CARGO_TARGET_DIR:-target}/release/rrr3"
  echo "cli/corridor_json $(collected "$rrr3" corridor --json)"
fi

# `rrr3 design` of the paper's circle over the symmetric (b, a, l, r) within ±30 %, 100
# designs on one thread (the 2,000-design study of docs/design.md is 20 times the per-design
# part of this), start-up and the baseline included.
if [[ "cli/design_100" == "$filter"* ]]; then
  cargo build --release -p rrr3-cli --quiet
  rrr3="${CARGO_TARGET_DIR:-target}/release/rrr3"
  echo "cli/design_100 $(collected "$rrr3" design --budget 100 --seed 1 --threads 1 \
    --vary manipulator.base_side_m=0.378:0.702 --vary manipulator.platform_side_m=0.0945:0.1755 \
    --vary manipulator.active_length_m=0.175:0.325 \
    --vary manipulator.passive_length_m=0.11666666666666667:0.21666666666666667)"
fi
