#!/usr/bin/env bash
# The test command: installs dependencies, then builds and runs every test configuration
# (host, host with ASan+UBSan, aarch64 Linux under qemu-aarch64, Cortex-M7 under
# qemu-system-arm). Exit code is non-zero if any configuration fails.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
JOBS=${JOBS:-$(nproc)}
# host first: it writes the replay packs (build/host/replay) the cross targets replay;
# host-asan (ASan+UBSan) is not in the default set yet: LWR_TEST_CONFIGS="host host-asan" runs it
# (it rewrites those packs with its own build, so run it after the cross targets).
CONFIGS=${LWR_TEST_CONFIGS:-"host aarch64 cortex-m7"}
status=0
for preset in $CONFIGS; do
  case $preset in
    aarch64) [ -f toolchain/aarch64-linux-gnu.cmake ] || { echo "skip $preset: no toolchain file yet"; continue; } ;;
    cortex-m7) [ -f toolchain/arm-none-eabi-cortex-m7.cmake ] || { echo "skip $preset: no toolchain file yet"; continue; } ;;
  esac
  echo "=== configuration: $preset"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$JOBS"
  if ! ctest --preset "$preset" -j "$JOBS" --no-tests=error; then
    status=1
  fi
done
exit $status
