#!/usr/bin/env bash
# The main job (README): installs dependencies, builds the host preset, runs the paper's
# scenarios A, A', B, C, D, E in the ODE simulator and writes the report.
#   bash scripts/run_main.sh [REPORT_DIR]      (default ./report)
# REPORT_DIR/<case>/{log.csv,summary.json} per scenario, REPORT_DIR/summary.md (table,
# expectations, figures) and REPORT_DIR/*.png. Exit code non-zero if a step fails.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-./report}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
cd "$root"
bash scripts/install_deps.sh
JOBS=${JOBS:-$(nproc)}
cmake --preset host
cmake --build --preset host -j"$JOBS"
./build/host/host_sim/lwr_sim run \
  scenarios/A.toml scenarios/A_prime.toml scenarios/B.toml scenarios/C.toml \
  scenarios/D.toml scenarios/E.toml --out "$out"
/usr/bin/python3 tools/report/make_report.py "$out" --out "$out"
echo "run_main: report in $out/summary.md"
