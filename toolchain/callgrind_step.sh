#!/usr/bin/env bash
# Host instruction count per controller step (docs/architecture.md §3: repeatable on a noisy
# machine): runs the host build of tests/targets/step_budget_on_target.cpp (the same
# closed-loop and adversarial states as the Cortex-M7 budget test) under callgrind,
# collecting only inside lwr::control::Controller::step, and divides the instructions
# (Ir, inclusive) by the number of steps the program reports.
#
#   toolchain/callgrind_step.sh [BUILD_DIR]     (default build/host; needs target_step_budget)
set -euo pipefail
build=${1:-build/host}
exe=$build/tests/targets/target_step_budget
[ -x "$exe" ] || { echo "callgrind_step.sh: build $exe first" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
valgrind --tool=callgrind --callgrind-out-file="$out/cg.out" --collect-atstart=no \
  --toggle-collect='lwr::control::Controller::step(*' "$exe" > "$out/stdout" 2> "$out/stderr"
steps=$(sed -n 's/^METRIC step_count \([0-9]*\)/\1/p' "$out/stdout")
ir=$(sed -n 's/^summary: \([0-9]*\).*/\1/p' "$out/cg.out")
[ -n "$steps" ] && [ -n "$ir" ] || { cat "$out/stderr" >&2; exit 1; }
echo "METRIC host_step_count $steps"
echo "METRIC host_step_instructions_total $ir"
echo "METRIC host_step_instructions_mean $((ir / steps))"
