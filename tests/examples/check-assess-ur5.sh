#!/usr/bin/env bash
# ctest example.assess-ur5: examples/assess-ur5.sh runs; the worst row agrees with ISO/TS 15066 Annex A.3
# computed here from its own m_R and the standard's body table (not the program's formula), and the
# trajectory slowed by the speed-scaling factor has a largest ratio of 1. Arguments: HS_TOOL OUT ROOT [PYTHON]
HS_TOOL=$1 OUT=$2 ROOT=$3 PYTHON=${4:-}
source "$(dirname "$0")/common.sh"
run_example assess-ur5
J=$OUT/assess.json
[ -s "$OUT/report.html" ] || fail "no report.html"
grep -q '<svg' "$OUT/report.html" || fail "report.html has no plot"

# 1. The worst row by hand (ISO/TS 15066 Annex A.3, eq. A.6/A.8): mu = (1/m_H + 1/m_R)^-1 with the
#    region's m_H from hs-tool limits (the standard's Table A.3); bare v_max = F_transient / sqrt(mu k).
#    (The JSON prints 10 significant digits: tolerance 1e-9.)
region=$(jq -r '.summary.worst.region' "$J")
"$HS_TOOL" limits --region "$region" > "$OUT/limits.json"
mH=$(jq '.regions[0].m_H_kg' "$OUT/limits.json")
k=$(jq '.regions[0].k_N_per_mm * 1000' "$OUT/limits.json")
F=$(jq '.regions[0].f_transient_N' "$OUT/limits.json")
[ "$(jq '.summary.worst.k_covered_N_per_m' "$J")" = null ] || fail "the worst row is on a covered link: this check assumes a bare one"
mR=$(jq '.summary.worst.m_R_kg' "$J")
mu=$(awk -v a="$mH" -v b="$mR" 'BEGIN { printf "%.17g", 1 / (1 / a + 1 / b) }')
near "$(jq '.summary.worst.mu_kg' "$J")" "$mu" 1e-9 "mu of the worst row, (1/m_H + 1/m_R)^-1 with m_H $mH kg"
near "$(jq '.summary.worst.v_max_bare_m_per_s' "$J")" "$(awk -v F="$F" -v m="$mu" -v k="$k" 'BEGIN { printf "%.17g", F / sqrt(m * k) }')" 1e-9 \
  "bare v_max of the worst row, F / sqrt(mu k)"
near "$(jq '.summary.worst.ratio' "$J")" "$(jq '.summary.worst.speed_m_per_s / .summary.worst.v_max_m_per_s' "$J")" 1e-9 "ratio = speed / v_max"

# 2. The slowed trajectory (t / s, qdot s): ratio is linear in the speed and m_R does not depend on
#    it, so its largest ratio is 1 (issue 19's acceptance, here through the whole process and awk's CSV).
near "$(jq '.summary.max_ratio' "$OUT/slowed.json")" 1 1e-6 "largest ratio of the slowed trajectory"
