#!/usr/bin/env bash
# The fault campaign as a Slurm array job: one shard per array task, each writing
# OUT/shard<I>/campaign.csv; merge them when the array has finished (docs/reliability.md §3).
#   sbatch --array=0-7 scripts/campaign_slurm.sh OUT [lwr_fault_campaign options...]
#   build/host/tools/fault_campaign/lwr_fault_campaign --merge OUT/shard*/campaign.csv --out OUT
# The shard count is the array's size (SLURM_ARRAY_TASK_COUNT). A task that is preempted or
# killed keeps its journal: resubmit the same array with --resume among the options.
# Not tested here (no Slurm on the build machine); scripts/campaign_shards.sh runs the same
# shards with GNU parallel and is tested (CTest campaign_shards_resume_merge).
#SBATCH --job-name=lwr_fault_campaign
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
set -euo pipefail
out=${1:?usage: sbatch --array=0-N scripts/campaign_slurm.sh OUT [options...]}
shift
root=${SLURM_SUBMIT_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
bin=${LWR_FAULT_CAMPAIGN:-$root/build/host/tools/fault_campaign/lwr_fault_campaign}
i=${SLURM_ARRAY_TASK_ID:?not an array task}
n=${SLURM_ARRAY_TASK_COUNT:?not an array task}
exec "$bin" --shard "$i/$n" --out "$out/shard$i" "$@"
