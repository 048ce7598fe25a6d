#!/usr/bin/env bash
# A Monte Carlo over the person: how likely is a hit on seed 000's link 3 (0.5 m from its hybrid
# joint, 0.045 s release, configs/scenarios/seed000-link3-hybrid.json) to exceed the 50 N pain limit
# when the person's mass and approach speed are random? N independent (mass, speed) draws, each
# simulated by hs-tool impact; P(exceed) = the fraction of draws whose verdict fails, with its
# binomial standard error sqrt(P (1 - P) / N).
#
#   bash examples/monte-carlo.sh                     # N = 2000 draws, writes examples/out/monte-carlo/
#   N=10000 SEED=7 JOBS=2 bash examples/monte-carlo.sh
#
# The draws: mass ~ Normal(MASS_MEAN = 75, MASS_SD = 15) kg truncated to [MASS_MIN = 40, MASS_MAX =
# 130] and rounded to 1 kg; speed ~ Uniform(SPEED_MIN = 0.1, SPEED_MAX = 0.6) m/s, to 1 mm/s. They
# are assumptions for the example, not data: put your own population here.
# Deterministic: the random numbers come from a Lehmer generator (x <- 16807 x mod 2^31 - 1, exact in
# awk's doubles) written out below rather than awk's rand(), whose sequence for a given srand(seed)
# differs between awk implementations (mawk, gawk, busybox); the same SEED and N give byte-identical
# files for any JOBS, and the generator does not depend on the awk (tested with mawk only).
# How the draws reach hs-tool: a sweep is a grid, not a list of pairs, so the draws are grouped by
# mass (1 kg steps) and each mass is one run, --set impact.human.mass=M with
# --sweep impact.human.speed=v1,v2,... listing that mass's speeds (every draw is simulated once).
#
# Environment: HS_TOOL, OUT, N, SEED, JOBS (threads per run, default 1), QUICK=1 (N = 40), the
# distribution parameters above, SCENARIO (another impact scenario with a person).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
HS=${HS_TOOL:-$(command -v hs-tool || echo "$ROOT/build/apps/hs-tool/hs-tool")}
OUT=${OUT:-$ROOT/examples/out/monte-carlo}
SCENARIO=${SCENARIO:-$ROOT/configs/scenarios/seed000-link3-hybrid.json}
if [ "${QUICK:-0}" = "1" ]; then N=${N:-40}; else N=${N:-2000}; fi
SEED=${SEED:-19}
JOBS=${JOBS:-1}
MASS_MEAN=${MASS_MEAN:-75} MASS_SD=${MASS_SD:-15} MASS_MIN=${MASS_MIN:-40} MASS_MAX=${MASS_MAX:-130}
SPEED_MIN=${SPEED_MIN:-0.1} SPEED_MAX=${SPEED_MAX:-0.6}
mkdir -p "$OUT"

# 1. The draws: sample,mass_kg,speed_m_per_s.
awk -v n="$N" -v seed="$SEED" -v mu="$MASS_MEAN" -v sd="$MASS_SD" -v lo="$MASS_MIN" -v hi="$MASS_MAX" \
    -v vlo="$SPEED_MIN" -v vhi="$SPEED_MAX" '
  function uniform() {                   # Lehmer / Park-Miller: every product < 2^53, exact
    x = 16807 * x; x = x - 2147483647 * int(x / 2147483647)
    return x / 2147483647                # in (0, 1)
  }
  function normal(   u1, u2) {           # Box-Muller
    u1 = uniform(); u2 = uniform()
    return sqrt(-2 * log(u1)) * cos(6.283185307179586 * u2)
  }
  BEGIN {
    x = seed % 2147483646 + 1            # a state in [1, 2^31 - 2]
    for (i = 0; i < 10; i++) uniform()   # leave the small seed behind
    print "sample,mass_kg,speed_m_per_s"
    for (i = 1; i <= n; i++) {
      do m = mu + sd * normal(); while (m < lo || m > hi)
      printf "%d,%d,%.3f\n", i, int(m + 0.5), vlo + (vhi - vlo) * uniform()
    }
  }' > "$OUT/draws.csv"

# 2. One impact run per distinct mass, its draws' speeds as a list sweep; rows come back in list order.
results=$OUT/results.csv
echo "sample,mass_kg,speed_m_per_s,peak_force_N,force_limit_N,max_compression_m,bottomed_out,verdict" > "$results"
: > "$OUT/impact.log"
for m in $(tail -n +2 "$OUT/draws.csv" | cut -d, -f2 | sort -n -u); do
  speeds=$(awk -F, -v m="$m" 'NR > 1 && $2 == m { printf "%s%s", sep, $3; sep = "," }' "$OUT/draws.csv")
  "$HS" impact --config "$SCENARIO" --set impact.human.mass="$m" --sweep impact.human.speed="$speeds" \
    --format csv --jobs "$JOBS" -q 2>> "$OUT/impact.log" |
  awk -F, -v m="$m" -v draws="$OUT/draws.csv" '
    BEGIN { while ((getline line < draws) > 0) { split(line, d, ","); if (d[2] == m) id[++k] = d[1] } }
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    { r++; printf "%d,%s,%s,%s,%s,%s,%s,%s\n", id[r], m, $col["impact.human.speed"], $col["peak_force_N"],
        $col["force_limit_N"], $col["max_compression_m"], $col["bottomed_out"], $col["verdict"] }
    END { if (r != k) { print "monte-carlo: " r " rows for " k " draws at " m " kg" > "/dev/stderr"; exit 1 } }'
done >> "$results"

# 3. P(exceed), its binomial standard error and a normal-approximation 95 % interval.
awk -F, -v n="$N" -v seed="$SEED" '
  NR == 1 { next }
  { rows++; if ($8 == "fail") fail++; if ($7 == "true") bottom++
    if ($4 > fmax) fmax = $4 }
  END {
    if (rows != n) { print "monte-carlo: " rows " results for " n " draws" > "/dev/stderr"; exit 1 }
    p = fail / n; se = sqrt(p * (1 - p) / n)
    lo = p - 1.96 * se; hi = p + 1.96 * se; if (lo < 0) lo = 0; if (hi > 1) hi = 1
    printf "draws: %d (seed %d)\n", n, seed
    printf "exceeding the limit: %d\n", fail
    printf "P(exceed): %.4f\n", p
    printf "standard error: %.4f\n", se
    printf "95%% interval (normal approximation): [%.4f, %.4f]\n", lo, hi
    printf "cover bottomed out: %d\n", bottom
    printf "largest peak force: %.3f N\n", fmax
  }' "$results" > "$OUT/summary.txt"

limit=$(awk -F, 'NR == 2 { print $5 }' "$results")
echo "Monte Carlo: person mass ~ N($MASS_MEAN, $MASS_SD) kg in [$MASS_MIN, $MASS_MAX], speed ~ U($SPEED_MIN, $SPEED_MAX) m/s,"
echo "hitting link 3 of the seed-000 arm ($(basename "$SCENARIO")); limit $limit N"
cat "$OUT/summary.txt"
echo "files: $OUT/draws.csv, $OUT/results.csv, $OUT/summary.txt"
