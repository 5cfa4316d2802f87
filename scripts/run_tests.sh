#!/usr/bin/env bash
# The test command: installs dependencies, then builds and runs every test configuration
# (host, host with ASan+UBSan, aarch64 Linux under qemu-aarch64, Cortex-M7 under
# qemu-system-arm). Exit code is non-zero if any configuration fails.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
JOBS=${JOBS:-$(nproc)}
# host first: it writes the replay packs (build/host/replay) the cross targets replay.
# host-asan: the whole host suite again under ASan+UBSan (any sanitizer report fails its
# test: -fno-sanitize-recover=all + cmake/sanitizer_defaults.cpp); it records and replays
# its own packs (build/host-asan/replay), so its place in the order does not matter.
# LWR_TEST_CONFIGS="host" (etc.) runs a subset.
CONFIGS=${LWR_TEST_CONFIGS:-"host aarch64 cortex-m7 host-asan"}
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
