#!/usr/bin/env bash
# ctest example.cover-thickness: examples/cover-thickness.sh runs, and its numbers agree with
# references it does not use. Arguments: HS_TOOL OUT ROOT [PYTHON]
HS_TOOL=$1 OUT=$2 ROOT=$3 PYTHON=${4:-}
source "$(dirname "$0")/common.sh"
run_example cover-thickness
j=$OUT/cover.json s=$OUT/thickness-vs-speed.csv

# 1. Seed 000 sec. 4.1's rule at the top speed (QUICK: 0.5 m/s): 0.045 s x 0.5 m/s = 0.0225 m.
near "$(jq '.links[0].kinematic_thickness_m' "$j")" 0.0225 1e-9 "kinematic bound (seed 000 sec. 4.1)"
# 2. The recommendation: the closed form's largest compression over 0.3/0.5/0.7 m at 0.5 m/s
#    (closed_form_seed000.py: 45.86 mm at 0.3 m) / 0.7 = 0.06551 m (tests/cli/expected/cover-seed000.json,
#    docs/validation.md), within the golden tolerance 0.2 % (the simulation keeps the finite rotation).
near "$(jq '.links[0].recommended_thickness_m' "$j")" 0.06551 2e-3 "recommended thickness (closed form / 0.7)"
# 3. Clearance by hand: link 3 folded back parallel to link 1 at 1 m (rods of radius 0), minus link 1's
#    0.06 m cover and link 3's recommended cover.
rec=$(jq '.links[0].recommended_thickness_m' "$j")
near "$(jq '.links[0].min_clearance_m' "$j")" "$(awk -v r="$rec" 'BEGIN { printf "%.12g", 1 - 0.06 - r }')" 1e-6 "clearance to link 1 (by hand)"
# 4. The curve: a linear cover law from rest gives a compression proportional to the speed (seed 000
#    eq. 5), so thickness / speed is one number on the grid (0.2 %: the finite rotation again).
r0=$(awk -F, 'NR == 2 { printf "%.12g", $2 / $1 }' "$s")
rows=$(awk -F, 'END { print NR - 1 }' "$s")
[ "$rows" -eq 3 ] || fail "thickness-vs-speed.csv has $rows speeds, expected 3 (QUICK: 0.1, 0.3, 0.5)"
for i in 3 4; do
  near "$(awk -F, -v i="$i" 'NR == i { printf "%.12g", $2 / $1 }' "$s")" "$r0" 2e-3 "thickness / speed, row $((i - 1))"
done
well_formed "$OUT/thickness-vs-speed.svg"
