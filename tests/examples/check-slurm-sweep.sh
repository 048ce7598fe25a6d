#!/usr/bin/env bash
# ctest example.slurm-sweep: examples/slurm-sweep.sh run as a 3-task array by hand (QUICK grid, 90
# scenarios), merged; the merged file must equal one unsharded run of the same grid byte for byte.
# Arguments: HS_TOOL OUT ROOT [PYTHON]
HS_TOOL=$1 OUT=$2 ROOT=$3 PYTHON=${4:-}
source "$(dirname "$0")/common.sh"
mkdir -p "$OUT"
cd "$OUT"
export HS_TOOL QUICK=1 CONFIG=$ROOT/configs/scenarios/seed000-link3-hybrid.json OUT=$OUT/sweep-parts
for k in 1 2 3; do
  SLURM_ARRAY_TASK_ID=$k SLURM_ARRAY_TASK_COUNT=3 bash "$ROOT/examples/slurm-sweep.sh" || fail "task $k exited with $?"
done
bash "$ROOT/examples/slurm-sweep.sh" --merge 3 || fail "--merge exited with $?"
"$HS_TOOL" impact --config "$CONFIG" --sweep impact.contact.distance=0.3,0.5,0.7 --sweep impact.strategy=instant,hybrid,rigid \
  --sweep impact.human.speed=0.1:1.0:0.1 --format csv -q --output whole.csv 2> whole.log
rows=$(($(wc -l < sweep.csv) - 1))
[ "$rows" -eq 90 ] || fail "sweep.csv has $rows scenarios, expected 3 x 3 x 10 = 90"
cmp sweep.csv whole.csv || fail "the merged slices differ from one unsharded run"
ok "3 slices merged = one unsharded run (90 scenarios), byte for byte"
