#!/usr/bin/env bash
# Is a UR5 pick-and-place within ISO/TS 15066's transient-contact limits, and if not, how much must it
# slow down? hs-tool assess checks every candidate point on the links' contact shapes against every
# body region with a transient limit at every sample of the trajectory (configs/scenarios/ur5-assess.json
# on the URDF overlay configs/robots/ur5.json; trajectory configs/scenarios/ur5-pick-place.csv), writes
# the HTML report, then time-stretches the trajectory by its speed-scaling factor and assesses it again:
# the slowed trajectory's largest ratio is 1.
#
#   bash examples/assess-ur5.sh                        # examples/out/assess-ur5/report.html
#   TRAJECTORY=my-q.csv bash examples/assess-ur5.sh    # columns t_s, q_<joint>[, qdot_<joint>][, segment]
#
# Environment: HS_TOOL, OUT, TRAJECTORY, QUICK (accepted; the 951-sample trajectory is already fast).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
HS=${HS_TOOL:-$(command -v hs-tool || echo "$ROOT/build/apps/hs-tool/hs-tool")}
OUT=${OUT:-$ROOT/examples/out/assess-ur5}
SCENARIO=$ROOT/configs/scenarios/ur5-assess.json
TRAJ=${TRAJECTORY:-$ROOT/configs/scenarios/ur5-pick-place.csv}
mkdir -p "$OUT"

"$HS" assess --config "$SCENARIO" --trajectory "$TRAJ" --report "$OUT/report.html" --output "$OUT/assess.json" \
  2> "$OUT/assess.log"
J=$OUT/assess.json
echo "UR5 pick-and-place, $(jq '.summary.samples' "$J") samples, $(jq '.summary.contact_points' "$J") candidate points, $(jq '.regions | length' "$J") body regions"
jq -r '.summary | "largest speed / v_max: \(.max_ratio)  (compliant: \(.compliant))",
       "uniform speed-scaling factor: \(.speed_scale_factor)",
       (if .worst then "worst: \(.worst.point) on \(.worst.link) against \(.worst.region) at t = \(.worst.t_s) s: \(.worst.speed_m_per_s) m/s, v_max \(.worst.v_max_m_per_s) m/s, m_R \(.worst.m_R_kg) kg" else empty end)' "$J"
jq -r '.violations[]? | "  in violation from t = \(.t_start_s) to \(.t_end_s) s (\(.worst.link), \(.worst.region), ratio \(.worst.ratio))"' "$J"
jq -r '.segments[]? | "  segment \(.segment): largest ratio \(.max_ratio), factor \(.speed_scale_factor)"' "$J"
[ -s "$OUT/assess.log" ] && sed 's/^/  /' "$OUT/assess.log"

# Slow the whole trajectory down by the factor s: t' = t / s, qdot' = s qdot (q unchanged).
s=$(jq -r '.summary.speed_scale_factor // empty' "$J")
if [ -n "$s" ]; then
  awk -F, -v s="$s" 'BEGIN { OFS = "," }
    NR == 1 { for (i = 1; i <= NF; i++) { if ($i == "t_s") tc = i; if ($i ~ /^qdot_/) qd[i] = 1 } print; next }
    { $tc = sprintf("%.17g", $tc / s); for (i in qd) $i = sprintf("%.17g", $i * s); print }' "$TRAJ" > "$OUT/slowed.csv"
  "$HS" assess --config "$SCENARIO" --trajectory "$OUT/slowed.csv" --output "$OUT/slowed.json" 2> "$OUT/slowed.log"
  echo "slowed by $s (the cycle takes $(tail -1 "$OUT/slowed.csv" | cut -d, -f1) s instead of $(tail -1 "$TRAJ" | cut -d, -f1) s):" \
    "largest ratio $(jq '.summary.max_ratio' "$OUT/slowed.json")"
fi
echo "report: $OUT/report.html"
