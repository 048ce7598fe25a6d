#!/usr/bin/env bash
# A Slurm array job for a large impact sweep: each array task runs one deterministic slice
# (--shard K/N) of the same grid; concatenating the slices in order (the first with its header,
# the others written with --no-header) gives exactly the output of one unsharded run.
#
#   sbatch --array=1-64 examples/slurm-sweep.sh              # 64 slices
#   bash examples/slurm-sweep.sh --merge 64                  # after the array finished: sweep.csv
#
# Each task uses the cores Slurm gives it (--jobs), streams its rows to its own file, and needs only a
# few tens of MB of memory whatever the grid size. docs/scaling.md explains the options.
# QUICK=1 shrinks the grid to 90 scenarios (speeds 0.1 ... 1.0 m/s), as the test suite runs it:
#   for k in 1 2 3; do SLURM_ARRAY_TASK_ID=$k SLURM_ARRAY_TASK_COUNT=3 QUICK=1 bash examples/slurm-sweep.sh; done
#SBATCH --job-name=hs-tool-sweep
#SBATCH --cpus-per-task=2
#SBATCH --mem=256M
#SBATCH --time=01:00:00
#SBATCH --output=slurm-%A_%a.log
set -euo pipefail
HS=${HS_TOOL:-hs-tool}
CONFIG=${CONFIG:-configs/scenarios/seed000-link3-hybrid.json}
OUT=${OUT:-sweep-parts}
# The grid: 3 contact points x 3 strategies x 1,000 speeds = 9,000 scenarios (edit to taste).
SWEEP=(--sweep impact.contact.distance=0.3,0.5,0.7
       --sweep impact.strategy=instant,hybrid,rigid
       --sweep impact.human.speed=0.001:1.0:0.001)
[ "${QUICK:-0}" = "1" ] && SWEEP[5]=impact.human.speed=0.1:1.0:0.1

if [ "${1:-}" = "--merge" ]; then
  n=$2
  cat "$OUT"/part-1.csv > sweep.csv
  for k in $(seq 2 "$n"); do cat "$OUT/part-$k.csv" >> sweep.csv; done
  echo "sweep.csv: $(($(wc -l < sweep.csv) - 1)) scenarios"
  exit 0
fi

K=${SLURM_ARRAY_TASK_ID:?run as an array job: sbatch --array=1-N}
N=${SLURM_ARRAY_TASK_COUNT:?}
mkdir -p "$OUT"
header=()
[ "$K" -gt 1 ] && header=(--no-header)
"$HS" impact --config "$CONFIG" "${SWEEP[@]}" --format csv --shard "$K/$N" "${header[@]}" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" -q --output "$OUT/part-$K.csv"
