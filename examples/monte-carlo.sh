#!/usr/bin/env bash
# A Monte Carlo over the person: how likely is a hit on seed 000's link 3 (0.5 m from its hybrid
# joint, 0.045 s release, configs/scenarios/seed000-link3-hybrid.json) to exceed the 50 N pain limit
# when the person's mass, approach speed and the contact point are random? N independent (mass,
# speed, contact distance) draws, all simulated by one hs-tool impact run (--points); P(exceed) = the
# fraction of draws whose verdict fails, with its binomial standard error sqrt(P (1 - P) / N).
#
#   bash examples/monte-carlo.sh                     # N = 2000 draws, writes examples/out/monte-carlo/
#   N=10000 SEED=7 JOBS=2 bash examples/monte-carlo.sh
#
# The draws: mass ~ Normal(MASS_MEAN = 75, MASS_SD = 15) kg truncated to [MASS_MIN = 40, MASS_MAX =
# 130] and rounded to 1 kg; speed ~ Uniform(SPEED_MIN = 0.1, SPEED_MAX = 0.6) m/s, to 1 mm/s; the
# contact point's distance from joint 3 along link 3 ~ Uniform on DIST_MIN = 0.3, 0.4, ..., DIST_MAX
# = 0.9 m (0.1 m steps). They are assumptions for the example, not data: put your own population here.
# Deterministic: the random numbers come from a Lehmer generator (x <- 16807 x mod 2^31 - 1, exact in
# awk's doubles) written out below rather than awk's rand(), whose sequence for a given srand(seed)
# differs between awk implementations (mawk, gawk, busybox); the same SEED and N give byte-identical
# files for any JOBS, and the generator does not depend on the awk (tested with mawk only). The
# distances come from a second generator of their own, so the masses and speeds of a SEED are the
# same draws as without them.
# How the draws reach hs-tool: a list of scenarios, --points FILE.csv (header: the override keys,
# one row per draw), run in file order in one process (the scenario and robot are read once).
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
DIST_MIN=${DIST_MIN:-0.3} DIST_MAX=${DIST_MAX:-0.9}
mkdir -p "$OUT"

# 1. The draws: sample,mass_kg,speed_m_per_s,distance_m.
awk -v n="$N" -v seed="$SEED" -v mu="$MASS_MEAN" -v sd="$MASS_SD" -v lo="$MASS_MIN" -v hi="$MASS_MAX" \
    -v vlo="$SPEED_MIN" -v vhi="$SPEED_MAX" -v dlo="$DIST_MIN" -v dhi="$DIST_MAX" '
  function uniform() {                   # Lehmer / Park-Miller: every product < 2^53, exact
    x = 16807 * x; x = x - 2147483647 * int(x / 2147483647)
    return x / 2147483647                # in (0, 1)
  }
  function uniform2() {                  # the same generator, its own state: the distances
    y = 16807 * y; y = y - 2147483647 * int(y / 2147483647)
    return y / 2147483647
  }
  function normal(   u1, u2) {           # Box-Muller
    u1 = uniform(); u2 = uniform()
    return sqrt(-2 * log(u1)) * cos(6.283185307179586 * u2)
  }
  BEGIN {
    x = seed % 2147483646 + 1            # a state in [1, 2^31 - 2]
    y = (seed + 1000003) % 2147483646 + 1
    for (i = 0; i < 10; i++) { uniform(); uniform2() }   # leave the small seed behind
    nd = int((dhi - dlo) * 10 + 0.5) + 1 # the distances dlo, dlo + 0.1, ..., dhi
    print "sample,mass_kg,speed_m_per_s,distance_m"
    for (i = 1; i <= n; i++) {
      do m = mu + sd * normal(); while (m < lo || m > hi)
      v = vlo + (vhi - vlo) * uniform()
      printf "%d,%d,%.3f,%.1f\n", i, int(m + 0.5), v, dlo + 0.1 * int(nd * uniform2())
    }
  }' > "$OUT/draws.csv"

# 2. One impact run over the list of draws (--points): rows come back in file order, one per draw.
results=$OUT/results.csv
{ echo "impact.human.mass,impact.human.speed,impact.contact.distance"; tail -n +2 "$OUT/draws.csv" | cut -d, -f2-4; } > "$OUT/points.csv"
echo "sample,mass_kg,speed_m_per_s,peak_force_N,force_limit_N,max_compression_m,bottomed_out,verdict,distance_m" > "$results"
"$HS" impact --config "$SCENARIO" --points "$OUT/points.csv" --format csv --jobs "$JOBS" -q 2> "$OUT/impact.log" |
awk -F, -v n="$N" '
  NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
  { r++; printf "%d,%s,%s,%s,%s,%s,%s,%s,%s\n", r, $col["impact.human.mass"], $col["impact.human.speed"], $col["peak_force_N"],
      $col["force_limit_N"], $col["max_compression_m"], $col["bottomed_out"], $col["verdict"], $col["impact.contact.distance"] }
  END { if (r != n) { print "monte-carlo: " r " rows for " n " draws" > "/dev/stderr"; exit 1 } }' >> "$results"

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
echo "hitting link 3 of the seed-000 arm ($(basename "$SCENARIO")) $DIST_MIN ... $DIST_MAX m from joint 3; limit $limit N"
cat "$OUT/summary.txt"
echo "files: $OUT/draws.csv, $OUT/points.csv, $OUT/results.csv, $OUT/summary.txt"
