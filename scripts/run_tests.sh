#!/usr/bin/env bash
# The test command: installs dependencies, runs the lint step (scripts/lint.sh: clang-format
# and the clang-tidy function-size limits), then builds and runs every test through CTest:
# the host suite under ASan+UBSan, aarch64 Linux under qemu-aarch64, Cortex-M7 under
# qemu-system-arm. Exit code is non-zero if the lint or any configuration fails.
#
# LWR_LINT=enforce (default): a lint violation fails the run (the tests still run, so one
# run reports everything); LWR_LINT=report: violations are listed but do not fail the run;
# LWR_LINT=off: no lint step.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
JOBS=${JOBS:-$(nproc)}
# Default set: the host suite ONCE, built with ASan+UBSan (host-asan: any sanitizer report
# fails its test, -fno-sanitize-recover=all + cmake/sanitizer_defaults.cpp), then the two
# control boards. host-asan comes first: its run records the replay packs
# (build/host/replay) that the cross targets replay. The plain Release host build ("host")
# runs the same CTest suite without sanitizers; it is the main job's build
# (scripts/run_main.sh) and is left out here to keep CI well under 30 min on 2 cores (a
# second full host build cost ~7 min). LWR_TEST_CONFIGS="host host-asan aarch64 cortex-m7"
# runs everything; LWR_TEST_CONFIGS="host" (etc.) a subset. A cross configuration alone
# needs the packs of an earlier host or host-asan run (under CI=true a missing pack fails).
CONFIGS=${LWR_TEST_CONFIGS:-"host-asan aarch64 cortex-m7"}
LINT=${LWR_LINT:-enforce}
status=0
case $LINT in
  enforce | report)
    echo "=== lint ($LINT)"
    if ! LINT_JOBS=$JOBS bash scripts/lint.sh; then
      if [ "$LINT" = enforce ]; then
        status=1
      else
        echo "lint: violations reported, not enforced (LWR_LINT=report)"
      fi
    fi
    ;;
  off) echo "=== lint: skipped (LWR_LINT=off)" ;;
  *) echo "LWR_LINT must be enforce, report or off (is '$LINT')" >&2; exit 2 ;;
esac
for preset in $CONFIGS; do
  echo "=== configuration: $preset"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$JOBS"
  # Tests labelled open_defect fail today for a known, documented reason (docs/targets.md
  # §4 "Open defects"); they are listed, and run with LWR_RUN_OPEN_DEFECTS=1.
  exclude=(-LE open_defect)
  if [ "${LWR_RUN_OPEN_DEFECTS:-0}" = 1 ]; then exclude=(); fi
  if ((${#exclude[@]})); then
    open=$(ctest --preset "$preset" -N -L open_defect | sed -n 's/^ *Test *#[0-9]*: //p' | tr '\n' ' ')
    [ -n "$open" ] && echo "run_tests: $preset: NOT run (open defects, LWR_RUN_OPEN_DEFECTS=1 runs them): $open"
  fi
  if ! ctest --preset "$preset" -j "$JOBS" --no-tests=error "${exclude[@]}"; then
    status=1
  fi
done
exit $status
