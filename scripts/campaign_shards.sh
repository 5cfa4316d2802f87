#!/usr/bin/env bash
# Runs the fault campaign as N shards in parallel on this machine with GNU parallel
# (installed by scripts/install_deps.sh), then merges them into OUT/campaign.{csv,md}: the
# same table as one process would write (docs/reliability.md §3).
#   bash scripts/campaign_shards.sh N OUT [lwr_fault_campaign options...]
# e.g. bash scripts/campaign_shards.sh 2 campaign_out --duration 2
# Progress: every finished run prints a line, tagged with its shard. A shard that is
# stopped keeps its journal: run the same command again with --resume to continue it.
# LWR_FAULT_CAMPAIGN names the program (default build/host/tools/fault_campaign/lwr_fault_campaign).
# Exit status: that of the merge (0 every row passes, 1 a row fails, 2 a shard is missing
# or cut).
set -uo pipefail
if [ $# -lt 2 ] || ! [[ "$1" =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: $0 N OUT [lwr_fault_campaign options...]  (N >= 1 shards)" >&2
  exit 2
fi
shards=$1
out=$2
shift 2
root="$(cd "$(dirname "$0")/.." && pwd)"
bin=${LWR_FAULT_CAMPAIGN:-$root/build/host/tools/fault_campaign/lwr_fault_campaign}
[ -x "$bin" ] || { echo "$0: $bin not built (cmake --build --preset host)" >&2; exit 2; }
command -v parallel > /dev/null || { echo "$0: GNU parallel missing (scripts/install_deps.sh)" >&2; exit 2; }
mkdir -p "$out"
# A shard whose rows fail still writes its table: the merge decides the exit status.
parallel --will-cite --line-buffer --tagstring 'shard {}' -j "$shards" \
  "$bin" --shard "{}/$shards" --out "$out/shard{}" "$@" ::: $(seq 0 $((shards - 1)))
csvs=()
for ((i = 0; i < shards; i++)); do csvs+=("$out/shard$i/campaign.csv"); done
"$bin" --merge "${csvs[@]}" --out "$out"
