#!/usr/bin/env bash
# Performance benchmarks (docs/performance.md): builds build-bench/ (Release, Google Benchmark
# kernels), runs the kernels, then whole-process comparisons:
#   (a) `hs-tool impact` on one scenario (seed 000 link 3 at 0.5 m, 50 kg at 0.5 m/s, instant release)
#   (b) a 1,000-scenario sweep with --jobs 1 and --jobs 2 (speed-up; outputs must be byte-identical)
#   (c) the SciPy baselines (per-solve time in-process, and the process time): the careful one,
#       bench/scipy_impact_careful.py (issue 22: RK45 at default tolerances, the hybrid case as two
#       segments split at the release, dense-output peak), for the instant and the hybrid case, and the
#       naive one, bench/scipy_impact.py (max_step 1 ms, instant), kept as a reference row; all three
#       cross-checked against hs-tool for the same peak force and compression (0.1 %). Every ratio
#       is against the careful baseline.
#   (d) start-up: `hs-tool info --config configs/robots/ur3e.json` and `hs-tool --version`
#   (f) `hs-tool assess` on a 10,451-sample UR3e trajectory (scripts/gen_pick_place.py --cycles 11)
#   (g) the seed-001 Simbody path (configs/scenarios/seed001-config1-solid.json) against its careful
#       SciPy model, bench/scipy_seed001.py (issue 22; also at rtol 1e-7, nearer hs-tool's accuracy)
# and prints a table with the ratios and the project's targets. Takes about 2-3 minutes on 2 cores.
#
# Environment: HSTOOL_BENCH_DIR (build dir, default build-bench), HSTOOL_BENCH_OUT (result files,
# default $HSTOOL_BENCH_DIR/bench-results), HSTOOL_BENCH_MIN_TIME (seconds per kernel, default 0.5),
# HSTOOL_BENCH_PROFILE=1 (also perf-profile
# BM_ImpactScenario/0 into $OUT/profile.txt; needs /usr/bin/perf, adds ~15 s).
# Needs: cmake, libbenchmark-dev, hyperfine (apt-get install -y hyperfine), /usr/bin/python3 with python3-scipy and python3-numpy.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
B=${HSTOOL_BENCH_DIR:-build-bench}
OUT=${HSTOOL_BENCH_OUT:-$B/bench-results}
MIN_TIME=${HSTOOL_BENCH_MIN_TIME:-0.5}
PY=/usr/bin/python3
start_all=$(date +%s)

need() { command -v "$1" >/dev/null 2>&1 || { echo "bench.sh: '$1' not found ($2)" >&2; exit 1; }; }
need cmake "apt-get install -y cmake"
need hyperfine "apt-get install -y hyperfine"
[ -x "$PY" ] || { echo "bench.sh: $PY not found" >&2; exit 1; }
"$PY" -c 'import scipy, numpy' 2>/dev/null || { echo "bench.sh: apt-get install -y python3-scipy python3-numpy" >&2; exit 1; }

echo "== build ($B, Release, HSTOOL_BUILD_BENCH=ON)" >&2
cmake -S "$ROOT" -B "$B" -DCMAKE_BUILD_TYPE=Release -DHSTOOL_BUILD_BENCH=ON -DHSTOOL_BUILD_TESTS=OFF >/dev/null
cmake --build "$B" -j2 >/dev/null  # 2 cores: never more
HS="$ROOT/$B/apps/hs-tool/hs-tool"
KERNELS="$ROOT/$B/bench/bench_kernels"
mkdir -p "$OUT"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

# Machine and load (other work on the machine skews the numbers, the thread speed-up most).
{
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "nproc: $(nproc)"
  echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
  echo "loadavg_before: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "git: $(git rev-parse --short HEAD 2>/dev/null || echo '?')$(git diff --quiet 2>/dev/null || echo ' (+ uncommitted changes)')"
} > "$OUT/machine.txt"
cat "$OUT/machine.txt" >&2
if awk -v n="$(nproc)" '{ exit !($1 > 0.5 * n) }' /proc/loadavg; then
  echo "bench.sh: WARNING: the machine is busy (load $(cut -d' ' -f1 /proc/loadavg) on $(nproc) cores);" \
       "timings, the thread speed-up most, will be pessimistic" >&2
fi

# The scenario: seed 000 sec. 4.2, link 3 hit at 0.5 m by 50 kg at 0.5 m/s, instant release
# (the case of bench/scipy_impact.py and of BM_ImpactScenario/0).
SC="$TMP/seed000-link3-l0.5-instant.json"
cat > "$SC" <<EOF
{
  "format": "hs-tool/scenario/1",
  "name": "bench-seed000-link3-l0.5-instant",
  "robot": "$ROOT/configs/robots/seed000-planar3-fixed.json",
  "impact": {"contact": {"link": "link3", "distance": 0.5}, "human": {"mass": 50, "speed": 0.5}, "strategy": "instant"}
}
EOF

echo "== kernels (Google Benchmark, min_time $MIN_TIME s, 3 repetitions)" >&2
"$KERNELS" --benchmark_min_time="$MIN_TIME" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_out="$OUT/kernels.json" --benchmark_out_format=json >&2

echo "== (a) hs-tool impact, one scenario (whole process)" >&2
"$HS" impact --config "$SC" > "$OUT/impact-one.json"
hyperfine -N --warmup 3 --min-runs 20 --export-json "$OUT/hf-impact-one.json" "$HS impact --config $SC" >&2
SHIPPED=""
for f in configs/scenarios/seed000-link3-hybrid.json configs/scenarios/seed000-link3-l0.5-hybrid.json; do
  if [ -f "$f" ]; then SHIPPED=$f; break; fi
done
if [ -n "$SHIPPED" ] && "$HS" impact --config "$SHIPPED" > "$OUT/impact-shipped.json" 2>/dev/null; then
  hyperfine -N --warmup 2 --min-runs 10 --export-json "$OUT/hf-impact-shipped.json" "$HS impact --config $ROOT/$SHIPPED" >&2
else
  rm -f "$OUT/hf-impact-shipped.json" "$OUT/impact-shipped.json"
fi

echo "== (b) 10,000-scenario sweep (CSV), --jobs 1 and --jobs 2" >&2
SWEEP="impact.human.speed=0.0001:1.0:0.0001"
timed() {  # timed OUTFILE CMD...: runs CMD > OUTFILE, prints "wall_s cpu_s" (cpu = user + sys of CMD)
  local out=$1; shift
  "$PY" - "$out" "$@" <<'PYEOF'
import os, subprocess, sys, time
out, cmd = sys.argv[1], sys.argv[2:]
t0 = time.perf_counter()
with open(out, "wb") as f:
    p = subprocess.Popen(cmd, stdout=f, stdin=subprocess.DEVNULL)
    _, status, ru = os.wait4(p.pid, 0)
wall = time.perf_counter() - t0
if os.waitstatus_to_exitcode(status) != 0:
    sys.exit(f"bench.sh: {' '.join(cmd)} failed")
print(f"{wall:.4f} {ru.ru_utime + ru.ru_stime:.4f}")
PYEOF
}
read -r T1 C1 < <(timed "$OUT/sweep-j1.csv" "$HS" impact --config "$SC" --sweep "$SWEEP" --format csv -q --jobs 1)
read -r T2 C2 < <(timed "$OUT/sweep-j2.csv" "$HS" impact --config "$SC" --sweep "$SWEEP" --format csv -q --jobs 2)
[ -n "${T1:-}" ] && [ -n "${T2:-}" ] || { echo "bench.sh: the sweep failed" >&2; exit 1; }
N1=$(( $(wc -l < "$OUT/sweep-j1.csv") - 1 ))
if cmp -s "$OUT/sweep-j1.csv" "$OUT/sweep-j2.csv"; then IDENT=yes; else IDENT=no; fi
echo "sweep: $N1 scenarios, jobs 1 $T1 s (cpu $C1 s), jobs 2 $T2 s (cpu $C2 s), byte-identical: $IDENT" >&2
printf '{"n": %s, "jobs1_s": %s, "jobs2_s": %s, "jobs1_cpu_s": %s, "jobs2_cpu_s": %s, "identical": "%s", "sweep": "%s"}\n' \
  "$N1" "$T1" "$T2" "$C1" "$C2" "$IDENT" "$SWEEP" > "$OUT/sweep.json"

echo "== (b') 1,000-scenario sweep on the Simbody path (impact.integrator=simbody), --jobs 1 and --jobs 2" >&2
SWEEP_S="impact.human.speed=0.001:1.0:0.001"
read -r S1 SC1 < <(timed "$OUT/sweep-simbody-j1.csv" "$HS" impact --config "$SC" --set impact.integrator=simbody --sweep "$SWEEP_S" --format csv -q --jobs 1)
read -r S2 SC2 < <(timed "$OUT/sweep-simbody-j2.csv" "$HS" impact --config "$SC" --set impact.integrator=simbody --sweep "$SWEEP_S" --format csv -q --jobs 2)
if cmp -s "$OUT/sweep-simbody-j1.csv" "$OUT/sweep-simbody-j2.csv"; then SIDENT=yes; else SIDENT=no; fi
printf '{"n": 1000, "jobs1_s": %s, "jobs2_s": %s, "identical": "%s"}\n' "$S1" "$S2" "$SIDENT" > "$OUT/sweep-simbody.json"

echo "== (e) peak memory of streamed sweeps: 1,000 and 100,000 scenarios (--jobs 2, CSV to /dev/null)" >&2
rss() {  # rss N: peak RSS (kB) of a sweep of N scenarios
  local step; step=$("$PY" -c "print(1.0 / $1)")
  /usr/bin/time -f "%M %e" -o "$TMP/rss" "$HS" impact --config "$SC" --sweep "impact.human.speed=$step:1.0:$step" --format csv -q --jobs 2 >/dev/null 2>&1
  cat "$TMP/rss"
}
read -r R3 W3 < <(rss 1000)
read -r R5 W5 < <(rss 100000)
printf '{"rss_1e3_kB": %s, "wall_1e3_s": %s, "rss_1e5_kB": %s, "wall_1e5_s": %s}\n' "$R3" "$W3" "$R5" "$W5" > "$OUT/rss.json"
echo "peak RSS: 1e3 scenarios $R3 kB ($W3 s), 1e5 scenarios $R5 kB ($W5 s)" >&2

echo "== (c) SciPy baselines: careful (instant, hybrid) and naive (instant)" >&2
"$PY" bench/scipy_impact_careful.py --strategy instant --repeat 200 > "$OUT/scipy-careful-instant.json"
"$PY" bench/scipy_impact_careful.py --strategy hybrid --repeat 200 > "$OUT/scipy-careful-hybrid.json"
"$PY" bench/scipy_impact.py --repeat 50 > "$OUT/scipy.json"
hyperfine -N --warmup 1 --min-runs 5 --export-json "$OUT/hf-scipy-careful-process.json" \
  "$PY $ROOT/bench/scipy_impact_careful.py --strategy instant" "$PY $ROOT/bench/scipy_impact_careful.py --strategy hybrid" >&2
hyperfine -N --warmup 1 --min-runs 5 --export-json "$OUT/hf-scipy-process.json" "$PY $ROOT/bench/scipy_impact.py" >&2

echo "== (d) start-up" >&2
hyperfine -N --warmup 5 --min-runs 30 --export-json "$OUT/hf-startup.json" \
  "$HS --version" "$HS info --config $ROOT/configs/robots/ur3e.json" >&2

echo "== (f) hs-tool assess, a 10,451-sample UR3e trajectory (whole process; issue 19 target <= 10 s)" >&2
"$PY" scripts/gen_pick_place.py --cycles 11 > "$TMP/assess-long.csv"
hyperfine -N --warmup 1 --min-runs 3 --export-json "$OUT/hf-assess.json" \
  "$HS assess --config $ROOT/configs/scenarios/ur3e-assess.json --trajectory $TMP/assess-long.csv -o /dev/null" >&2

echo "== (g) seed-001 Simbody path (base driven into a barrier) vs its careful SciPy model (issue 22)" >&2
S001="$ROOT/configs/scenarios/seed001-config1-solid.json"
"$HS" impact --config "$S001" > "$OUT/impact-seed001.json" 2>/dev/null
"$PY" bench/scipy_seed001.py --repeat 20 --hstool "$OUT/impact-seed001.json" > "$OUT/scipy-seed001.json"
"$PY" bench/scipy_seed001.py --rtol 1e-7 --repeat 5 --hstool "$OUT/impact-seed001.json" > "$OUT/scipy-seed001-rtol1e-7.json"
hyperfine -N --warmup 1 --min-runs 5 --export-json "$OUT/hf-seed001.json" \
  "$HS impact --config $S001 -o /dev/null" "$PY $ROOT/bench/scipy_seed001.py" >&2

if [ "${HSTOOL_BENCH_PROFILE:-0}" = "1" ]; then
  echo "== profile of BM_ImpactScenario/0 (perf record --call-graph dwarf)" >&2
  PERF=${PERF:-/usr/bin/perf}
  rm -f "$OUT/perf-impact.data" "$OUT/perf-impact.data.old"
  "$PERF" record -q -o "$OUT/perf-impact.data" -F 500 --call-graph dwarf,16384 "$KERNELS" \
    --benchmark_filter='BM_ImpactScenario/0$' --benchmark_min_time=1 >/dev/null 2>&1
  {
    "$PERF" script -i "$OUT/perf-impact.data" -F ip,sym 2>/dev/null | "$PY" bench/perf_breakdown.py
    echo
    echo "top self time:"
    "$PERF" report -i "$OUT/perf-impact.data" --no-children --sort symbol --stdio -g none 2>/dev/null | awk '/%/ && n++ < 15' 
  } > "$OUT/profile.txt"
  cat "$OUT/profile.txt" >&2
fi

echo "loadavg_after: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$OUT/machine.txt"
echo "script_wall_s: $(( $(date +%s) - start_all ))" >> "$OUT/machine.txt"

# ---- the table
"$PY" - "$OUT" <<'EOF'
import json, os, sys
out = sys.argv[1]
J = lambda f: json.load(open(os.path.join(out, f)))
machine = dict(l.split(": ", 1) for l in open(os.path.join(out, "machine.txt")).read().splitlines())

kern = {}
for b in J("kernels.json")["benchmarks"]:
    if b.get("aggregate_name") == "median":
        kern[b["run_name"]] = (b["real_time"], b["time_unit"], b.get("label", ""))
def us(name):
    t, unit, _ = kern[name]
    return t * {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[unit]

def hf(f, i=0):
    r = J(f)["results"][i]
    return r["median"], r["stddev"] or 0.0

hs_one = J("impact-one.json")
sc = J("scipy.json")                      # naive (max_step 1 ms), instant: a reference row only
ci = J("scipy-careful-instant.json")      # careful (issue 22), instant: the baseline of every ratio
ch = J("scipy-careful-hybrid.json")       # careful, hybrid (0.045 s): against the shipped scenario
hs_sh = J("impact-shipped.json") if os.path.exists(os.path.join(out, "impact-shipped.json")) else None
sw = J("sweep.json")
hs_in_us = us("BM_ImpactScenario/0")
hs_in_h_us = us("BM_ImpactScenario/1")
sc_in_us = sc["solve_time_median_s"] * 1e6
ci_in_us = ci["solve_time_median_s"] * 1e6
ch_in_us = ch["solve_time_median_s"] * 1e6
ratio = ci_in_us / hs_in_us
ratio_h = ch_in_us / hs_in_h_us
ratio_naive = sc_in_us / hs_in_us
rel = lambda a, b: abs(a - b) / abs(b) * 100
# the cross-check: every baseline and hs-tool on the same peak force and compression (0.1 %)
checks = [("hs-tool / careful, instant", hs_one, ci), ("naive / careful, instant", sc, ci)]
if hs_sh is not None:
    checks.append(("hs-tool (shipped) / careful, hybrid", hs_sh, ch))
agree = max(max(rel(a["peak_force_N"], b["peak_force_N"]), rel(a["max_compression_m"], b["max_compression_m"])) for _, a, b in checks)
speedup = sw["jobs1_s"] / sw["jobs2_s"]
v_med, v_sd = hf("hf-startup.json", 0)
i_med, i_sd = hf("hf-startup.json", 1)
a_med, a_sd = hf("hf-impact-one.json")
p_med, p_sd = hf("hf-scipy-process.json")
pci_med, pci_sd = hf("hf-scipy-careful-process.json", 0)
pch_med, pch_sd = hf("hf-scipy-careful-process.json", 1)

rows = []
def row(what, value, note=""):
    rows.append((what, value, note))
for name in ["BM_BuildMultibody/0", "BM_BuildMultibody/1", "BM_ImpactScenario/0", "BM_ImpactScenario/1",
             "BM_ImpactScenario/2", "BM_ImpactScenario/3", "BM_ImpactScenario/4", "BM_ImpactScenario/5",
             "BM_EffectiveMassJacobian", "BM_ManipulabilityCore/0", "BM_ManipulabilityCore/1", "BM_ManipulabilityCoreKdl",
             "BM_ManipulabilityFull", "BM_OptimizerIterations",
             "BM_InfoUr3e", "BM_LoadConfigUr3e", "BM_AssessTrajectory/iterations:1"]:
    if name in kern:
        row(f"kernel {name}", f"{us(name):,.1f} us", kern[name][2])
if os.path.exists(os.path.join(out, "hf-assess.json")):
    as_med, as_sd = hf("hf-assess.json")
    row("(f) hs-tool assess, 10,451 samples, whole process", f"{as_med:.2f} s +- {as_sd:.2f}", "UR3e, 186 points x 10 regions; target <= 10 s")
row("(a) hs-tool impact, one scenario, whole process", f"{a_med*1e3:.1f} ms +- {a_sd*1e3:.1f}", "seed000 link3 l=0.5 m, instant")
if os.path.exists(os.path.join(out, "hf-impact-shipped.json")):
    s_med, s_sd = hf("hf-impact-shipped.json")
    row("(a') hs-tool impact, shipped scenario", f"{s_med*1e3:.1f} ms +- {s_sd*1e3:.1f}", J("hf-impact-shipped.json")["results"][0]["command"].split()[-1])
row(f"(b) sweep {sw['n']} scenarios, --jobs 1", f"{sw['jobs1_s']:.2f} s", f"{sw['jobs1_s']/sw['n']*1e3:.2f} ms/scenario")
row(f"(b) sweep {sw['n']} scenarios, --jobs 2", f"{sw['jobs2_s']:.2f} s", f"{sw['jobs2_s']/sw['n']*1e3:.2f} ms/scenario")
row("(b) speed-up 1 -> 2 threads (wall)", f"{speedup:.2f}x", f"outputs byte-identical: {sw['identical']}")
row("(b) CPU time (user+sys) jobs 1 / jobs 2", f"{sw['jobs1_cpu_s']:.2f} / {sw['jobs2_cpu_s']:.2f} s",
    f"parallel efficiency: jobs-2 CPU/wall = {sw['jobs2_cpu_s']/sw['jobs2_s']:.2f} cores busy")
ss = J("sweep-simbody.json")
row("(b') sweep 1,000 scenarios, Simbody path, --jobs 1 / 2", f"{ss['jobs1_s']:.2f} / {ss['jobs2_s']:.2f} s",
    f"speed-up {ss['jobs1_s']/ss['jobs2_s']:.2f}x, outputs byte-identical: {ss['identical']}")
rs = J("rss.json")
row("(e) peak RSS, 1,000-scenario sweep (streamed)", f"{rs['rss_1e3_kB']/1024:.1f} MB", f"{rs['wall_1e3_s']} s")
row("(e) peak RSS, 100,000-scenario sweep (streamed)", f"{rs['rss_1e5_kB']/1024:.1f} MB", f"{rs['wall_1e5_s']} s")
row("(c) careful scipy, instant, per solve (in-process)", f"{ci_in_us/1e3:.3f} ms", f"median of {ci['repeat']}; {ci['steps']} steps, {ci['nfev']} f-evals (RK45 default tolerances, dense-output peak)")
row("(c) careful scipy, hybrid, per solve (in-process)", f"{ch_in_us/1e3:.3f} ms", f"median of {ch['repeat']}; {ch['steps']} steps, {ch['nfev']} f-evals (2 segments split at 0.045 s)")
row("(c) naive scipy (max_step 1 ms), instant, per solve (in-process)", f"{sc_in_us/1e3:.2f} ms", f"reference only; median of {sc['repeat']}; {sc['steps']} steps, {sc['nfev']} f-evals")
row("(c) careful scipy script, whole process, instant / hybrid", f"{pci_med*1e3:.0f} / {pch_med*1e3:.0f} ms", "python3 start-up + imports + 1 solve")
row("(c) naive scipy script, whole process", f"{p_med*1e3:.0f} ms +- {p_sd*1e3:.0f}", "reference only")
row("(c) hs-tool impact in-process (BM_ImpactScenario/0, /1)", f"{hs_in_us/1e3:.3f} / {hs_in_h_us/1e3:.3f} ms", f"instant / hybrid; {hs_one['integrator']['steps']} steps, {hs_one['integrator']['method']}")
row("ratio careful scipy / hs-tool, in-process, instant (/0)", f"{ratio:.2f}x", "issue 10 target >= 20x")
row("ratio careful scipy / hs-tool, in-process, hybrid (/1)", f"{ratio_h:.2f}x", "")
row("ratio careful scipy / hs-tool Simbody path, in-process (/3, /4)", f"{ci_in_us / us('BM_ImpactScenario/3'):.2f}x / {ch_in_us / us('BM_ImpactScenario/4'):.2f}x", "instant / hybrid")
row("ratio careful scipy / hs-tool, whole process, instant (a)", f"{pci_med/a_med:.2f}x", "")
if os.path.exists(os.path.join(out, "hf-impact-shipped.json")):
    row("ratio careful scipy / hs-tool, whole process, hybrid (a')", f"{pch_med/hf('hf-impact-shipped.json')[0]:.2f}x", "")
row("ratio careful scipy / sweep, per scenario (--jobs 2)", f"{ci_in_us / (sw['jobs2_s']/sw['n']*1e6):.2f}x", f"issue 22 target >= 100x; (b) amortized over {sw['n']}")
row("ratio naive scipy / hs-tool, in-process, instant (/0)", f"{ratio_naive:.2f}x", "reference only: the naive baseline caps the step at 1 ms")
row("peak force hs-tool / careful / naive, instant", f"{hs_one['peak_force_N']:.6f} / {ci['peak_force_N']:.6f} / {sc['peak_force_N']:.6f} N", "")
row("max compression hs-tool / careful / naive, instant", f"{hs_one['max_compression_m']*1e3:.5f} / {ci['max_compression_m']*1e3:.5f} / {sc['max_compression_m']*1e3:.5f} mm", "")
if hs_sh is not None:
    row("peak force, compression hs-tool / careful, hybrid", f"{hs_sh['peak_force_N']:.6f} / {ch['peak_force_N']:.6f} N, {hs_sh['max_compression_m']*1e3:.5f} / {ch['max_compression_m']*1e3:.5f} mm", "shipped seed000-link3-hybrid.json")
for name, a, b in checks:
    row(f"agreement {name}", f"{rel(a['peak_force_N'], b['peak_force_N']):.5f} % / {rel(a['max_compression_m'], b['max_compression_m']):.5f} %", "peak force / max compression (target <= 0.1 %)")
if os.path.exists(os.path.join(out, "scipy-seed001.json")):
    s1, s7, hs1 = J("scipy-seed001.json"), J("scipy-seed001-rtol1e-7.json"), J("impact-seed001.json")
    k1 = us("BM_ImpactSeed001Simbody")
    g_hs, _ = hf("hf-seed001.json", 0)
    g_py, _ = hf("hf-seed001.json", 1)
    row("(g) seed001 careful scipy, per solve (in-process)", f"{s1['solve_time_median_s']*1e3:.2f} ms",
        f"median of {s1['repeat']}; {s1['steps']} steps, {s1['nfev']} f-evals, {s1['segments']} segments (RK45 default tolerances)")
    row("(g) seed001 scipy at rtol 1e-7, per solve (in-process)", f"{s7['solve_time_median_s']*1e3:.2f} ms", f"{s7['steps']} steps, {s7['nfev']} f-evals")
    row("(g) seed001 hs-tool Simbody path in-process (BM_ImpactSeed001Simbody)", f"{k1/1e3:.2f} ms",
        f"{hs1['integrator']['steps']} steps, {hs1['integrator']['method']}, accuracy {hs1['integrator']['accuracy']}")
    row("(g) ratio careful scipy / hs-tool Simbody path, seed001, in-process", f"{s1['solve_time_median_s']*1e6/k1:.2f}x", "issue 22 target >= 5x")
    row("(g) ratio scipy rtol 1e-7 / hs-tool Simbody path, seed001, in-process", f"{s7['solve_time_median_s']*1e6/k1:.2f}x", "")
    row("(g) seed001 whole process hs-tool / scipy script", f"{g_hs*1e3:.0f} / {g_py*1e3:.0f} ms", f"ratio {g_py/g_hs:.2f}x")
    row("(g) seed001 agreement scipy / hs-tool, peak force / compression",
        f"{s1['rel_diff_vs_hstool']['peak_force_N']*100:.4f} % / {s1['rel_diff_vs_hstool']['max_compression_m']*100:.4f} %",
        f"first peak {s1['rel_diff_vs_hstool']['first_peak_N']*100:.4f} % (target <= 0.1 %)")
row("(d) hs-tool --version", f"{v_med*1e3:.1f} ms +- {v_sd*1e3:.1f}", "target <= 30 ms")
row("(d) hs-tool info --config ur3e.json", f"{i_med*1e3:.1f} ms +- {i_sd*1e3:.1f}", "target <= 30 ms")

w0 = max(len(r[0]) for r in rows); w1 = max(len(r[1]) for r in rows)
lines = [f"| {'measurement'.ljust(w0)} | {'value'.ljust(w1)} | note |", f"|{'-'*(w0+2)}|{'-'*(w1+2)}|------|"]
lines += [f"| {a.ljust(w0)} | {b.ljust(w1)} | {c} |" for a, b, c in rows]

targets = [
    ("impact >= 20x faster than the careful scipy baseline (in-process, instant) at <= 0.1 % agreement",
     ratio >= 20 and agree <= 0.1, f"{ratio:.2f}x (hybrid {ratio_h:.2f}x; naive baseline {ratio_naive:.0f}x), {agree:.4f} %"),
    ("issue 22: the baselines and hs-tool agree on peak force and compression (0.1 %)", agree <= 0.1, f"largest difference {agree:.5f} %"),
    ("issue 22: sweep >= 100x the careful scipy baseline per scenario (whole process, amortized)",
     ci_in_us / (sw["jobs2_s"] / sw["n"] * 1e6) >= 100, f"{ci_in_us / (sw['jobs2_s']/sw['n']*1e6):.2f}x"),
    ("issue 22: seed-001 Simbody path >= 5x its careful scipy model (in-process), <= 0.1 % agreement",
     os.path.exists(os.path.join(out, "scipy-seed001.json")) and J("scipy-seed001.json")["solve_time_median_s"] * 1e6 / us("BM_ImpactSeed001Simbody") >= 5
     and max(J("scipy-seed001.json")["rel_diff_vs_hstool"][k] for k in ("peak_force_N", "max_compression_m")) <= 1e-3,
     f"{J('scipy-seed001.json')['solve_time_median_s'] * 1e6 / us('BM_ImpactSeed001Simbody'):.2f}x" if os.path.exists(os.path.join(out, "scipy-seed001.json")) else "not run"),
    ("10,000-scenario impact sweep <= 20 s on 2 cores", sw["jobs2_s"] <= 20 and sw["n"] == 10000, f"{sw['jobs2_s']:.2f} s (n = {sw['n']})"),
    ("sweep speed-up 1 -> 2 threads >= 1.8x, reduced path (identical output)",
     speedup >= 1.8 and sw["identical"] == "yes", f"{speedup:.2f}x, identical {sw['identical']}, n = {sw['n']}"),
    ("sweep speed-up 1 -> 2 threads >= 1.8x, Simbody path (identical output)",
     ss["jobs1_s"] / ss["jobs2_s"] >= 1.8 and ss["identical"] == "yes", f"{ss['jobs1_s']/ss['jobs2_s']:.2f}x, identical {ss['identical']}, n = 1000"),
    ("manipulability >= 100k configurations/s per core (BM_ManipulabilityCore/0, the Eigen kinematics)",
     1e6 / us("BM_ManipulabilityCore/0") >= 1e5, f"{1e6 / us('BM_ManipulabilityCore/0'):,.0f} /s"),
    ("issue 22: manipulability core at least as fast as KDL (BM_ManipulabilityCore/0 vs BM_ManipulabilityCoreKdl)",
     us("BM_ManipulabilityCore/0") <= us("BM_ManipulabilityCoreKdl"),
     f"{us('BM_ManipulabilityCoreKdl') / us('BM_ManipulabilityCore/0'):.2f}x KDL's speed"),
    ("sweep memory does not grow with the number of scenarios (1e3 vs 1e5)",
     rs["rss_1e5_kB"] <= 1.2 * rs["rss_1e3_kB"] + 2048, f"{rs['rss_1e3_kB']/1024:.1f} MB vs {rs['rss_1e5_kB']/1024:.1f} MB"),
    ("start-up <= 30 ms (hs-tool --version and info ur3e)", max(v_med, i_med) <= 0.030,
     f"{v_med*1e3:.1f} ms, {i_med*1e3:.1f} ms"),
]
lines += ["", "| target | met | measured |", "|---|---|---|"]
lines += [f"| {t} | {'MET' if ok else 'MISSED'} | {m} |" for t, ok, m in targets]
lines += ["", f"machine: {machine['nproc']} x {machine['cpu']}; load average before {machine['loadavg_before']}, "
          f"after {machine['loadavg_after']}; {machine['git']}; script wall {machine['script_wall_s']} s"]
text = "\n".join(lines) + "\n"
open(os.path.join(out, "results.md"), "w").write(text)
print(text)
EOF
echo "results in $OUT (results.md, kernels.json, hf-*.json, sweep-j*.json)" >&2
