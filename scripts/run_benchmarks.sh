#!/usr/bin/env bash
# Builds the host preset and runs every Google Benchmark binary (timings are reported,
# never pass/fail). Results go to build/host/benchmarks/*.json and the console.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake --preset host >/dev/null
cmake --build --preset host -j "${JOBS:-$(nproc)}"
mkdir -p build/host/benchmarks
for b in $(find build/host/tests -maxdepth 2 -type f -name 'bench_*' -perm -u+x | sort); do
  name=$(basename "$b")
  echo "=== $name"
  "$b" --benchmark_repetitions="${REPS:-5}" --benchmark_report_aggregates_only=true \
       --benchmark_out="build/host/benchmarks/$name.json" --benchmark_out_format=json
done
