#!/usr/bin/env bash
# Issue 22: a 1,000,000-scenario Monte Carlo (person mass x speed x contact point on
# configs/scenarios/seed000-link3-hybrid.json) in one hs-tool process, timed whole-process, and a
# 10,000-point sweep with the scenario parsed once against the full per-point parse (the path of
# every sweep before issue 22, still forced by HSTOOL_SWEEP_FULL_PARSE=1), per scenario.
#
#   bash bench/monte_carlo_1e6.sh                 # N = 1000000, JOBS = 2
#   N=100000 bash bench/monte_carlo_1e6.sh        # a shorter run
#   HS_TOOL_BEFORE=/path/to/old/hs-tool bash bench/monte_carlo_1e6.sh   # also time an older build
#
# The draws: mass ~ Normal(75, 15) kg truncated to [40, 130] and rounded to 1 kg, speed ~ U(0.1, 0.6)
# m/s to 1 mm/s, distance ~ U{0.3, 0.4, ..., 0.9} m along link 3 (examples/monte-carlo.sh's
# population, its Lehmer generator). Prints the load, the wall time, the time per scenario and the
# largest resident set (memory stays flat: the results stream to the file); SKIP_1E6=1 runs only
# the 10,000-point comparison. Run it on an otherwise idle machine if you can: it takes minutes.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
HS=${HS_TOOL:-$ROOT/build/apps/hs-tool/hs-tool}
OUT=${OUT:-${TMPDIR:-/tmp}/hs-tool-monte-carlo-1e6}
N=${N:-1000000}
JOBS=${JOBS:-2}
SEED=${SEED:-19}
SC=$ROOT/configs/scenarios/seed000-link3-hybrid.json
mkdir -p "$OUT"
load() { cut -d' ' -f1-3 /proc/loadavg; }
# timed LABEL CMD...: wall seconds and max RSS of CMD (stdout to $OUT/LABEL.csv), into $OUT/LABEL.time
timed() {
  local label=$1 rc=0
  shift
  /usr/bin/time -f "%e %M" -o "$OUT/$label.time" "$@" > "$OUT/$label.csv" 2> "$OUT/$label.log" || rc=$?
  read -r wall rss < <(tail -1 "$OUT/$label.time")
  echo "$label: ${wall} s, max RSS $((rss / 1024)) MiB, exit $rc, load $(load)"
}
per() { awk -v w="$1" -v n="$2" 'BEGIN { printf "%.1f", 1e6 * w / n }'; }

# 1. 10,000-point sweep (impact.human.speed = 0.0001 ... 1 m/s): parse once against the full parse.
SW=(impact --config "$SC" --sweep impact.human.speed=0.0001:1:0.0001 --format csv --jobs "$JOBS" -q)
for round in 1 2; do
  timed sweep10k-full env HSTOOL_SWEEP_FULL_PARSE=1 "$HS" "${SW[@]}"
  full=$wall
  timed sweep10k-once env HSTOOL_SWEEP_FULL_PARSE=0 "$HS" "${SW[@]}"
  once=$wall
  cmp -s "$OUT/sweep10k-full.csv" "$OUT/sweep10k-once.csv" || { echo "the two paths' rows differ" >&2; exit 1; }
  echo "round $round: 10,000 scenarios, full parse $(per "$full" 10000) us, parse once $(per "$once" 10000) us per scenario" \
    "(x$(awk -v a="$full" -v b="$once" 'BEGIN { printf "%.2f", a / b }'), rows byte-identical)"
done
# the input checks alone: a second mass of -1 fails validation after all 10,000 first points
timed validate10k-once "$HS" impact --config "$SC" --sweep impact.human.mass=50,-1 --sweep impact.human.speed=0.0001:1:0.0001 --format csv -q
echo "validation pass alone (parse once, --jobs 1): $(per "$wall" 10000) us per point"
timed validate10k-full env HSTOOL_SWEEP_FULL_PARSE=1 "$HS" impact --config "$SC" --sweep impact.human.mass=50,-1 \
  --sweep impact.human.speed=0.0001:1:0.0001 --format csv -q
echo "validation pass alone (full parse, --jobs 1): $(per "$wall" 10000) us per point"
if [ -n "${HS_TOOL_BEFORE:-}" ]; then
  timed sweep10k-before "$HS_TOOL_BEFORE" "${SW[@]}"
  cmp -s "$OUT/sweep10k-before.csv" "$OUT/sweep10k-once.csv" || { echo "the older build's rows differ" >&2; exit 1; }
  echo "older build: $(per "$wall" 10000) us per scenario (rows byte-identical)"
fi
[ "${SKIP_1E6:-0}" = "1" ] && exit 0

# 2. The draws, then one --points run over all of them.
awk -v n="$N" -v seed="$SEED" '
  function u() { x = 16807 * x; x = x - 2147483647 * int(x / 2147483647); return x / 2147483647 }
  function u2() { y = 16807 * y; y = y - 2147483647 * int(y / 2147483647); return y / 2147483647 }
  BEGIN {
    x = seed % 2147483646 + 1; y = (seed + 1000003) % 2147483646 + 1
    for (i = 0; i < 10; i++) { u(); u2() }
    print "impact.human.mass,impact.human.speed,impact.contact.distance"
    for (i = 1; i <= n; i++) {
      do m = 75 + 15 * sqrt(-2 * log(u())) * cos(6.283185307179586 * u()); while (m < 40 || m > 130)
      printf "%d,%.3f,%.1f\n", int(m + 0.5), 0.1 + 0.5 * u(), 0.3 + 0.1 * int(7 * u2())
    }
  }' > "$OUT/points.csv"
timed mc "$HS" impact --config "$SC" --points "$OUT/points.csv" --format csv --jobs "$JOBS" -q
rows=$(($(wc -l < "$OUT/mc.csv") - 1))
[ "$rows" -eq "$N" ] || { echo "$rows rows for $N scenarios" >&2; exit 1; }
fails=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "verdict") c = i; next } $c == "fail" { f++ } END { print f + 0 }' "$OUT/mc.csv")
echo "Monte Carlo: $N scenarios in $wall s whole-process (--jobs $JOBS), $(per "$wall" "$N") us per scenario; P(exceed) = $(awk -v f="$fails" -v n="$N" 'BEGIN { printf "%.4f", f / n }')"
