#!/usr/bin/python3
"""Where analyseImpact's time goes: inclusive shares of a few frames in `perf script` stacks.

Usage: perf record --call-graph dwarf,16384 -o P build-bench/bench/bench_kernels \
           --benchmark_filter='BM_ImpactScenario/0' --benchmark_min_time=1
       perf script -i P -F ip,sym | bench/perf_breakdown.py
(scripts/bench.sh does this with HSTOOL_BENCH_PROFILE=1.) A sample counts for a line when its
stack contains the frame(s) named; lines are indented under the frame they belong to.
"""
import sys

stacks, cur = [], []
for line in sys.stdin:
    line = line.strip()
    if not line:
        if cur:
            stacks.append(cur)
        cur = []
        continue
    parts = line.split(None, 1)
    cur.append(parts[1] if len(parts) > 1 else parts[0])
if cur:
    stacks.append(cur)
if not stacks:
    sys.exit("perf_breakdown.py: no stacks on stdin")


def has(s, pat):
    return any(pat in f for f in s)


SAMPLE = "lambda(SimTK::State const&)"  # analyseImpact's per-sample lambda
ALLOC = ("malloc", "_int_malloc", "_int_free", "cfree", "unlink_chunk", "malloc_consolidate", "operator new", "operator delete")
rows = [
    ("hstool::analyseImpact", lambda s: has(s, "hstool::analyseImpact")),
    ("  Integrator::stepTo (one call per sample interval)", lambda s: has(s, "IntegratorRep::stepTo")),
    ("    createInterpolatedState", lambda s: has(s, "createInterpolatedState")),
    ("      of which StateImpl::copyFrom (copy of the whole State)", lambda s: has(s, "createInterpolatedState") and has(s, "StateImpl::copyFrom")),
    ("    takeOneStep (the Runge-Kutta-Merson steps themselves)", lambda s: has(s, "takeOneStep")),
    ("  sample lambda (per sample)", lambda s: has(s, SAMPLE)),
    ("    SimTK::State copy constructor", lambda s: has(s, SAMPLE) and has(s, "SimTK::State::State")),
    ("    System::realize(Acceleration) of the copy", lambda s: has(s, SAMPLE) and has(s, "System::Guts::realize")),
    ("    SimTK::State destructor", lambda s: has(s, SAMPLE) and has(s, "State::~State")),
    ("    findMotionForces", lambda s: has(s, SAMPLE) and has(s, "findMotionForces")),
    ("  hstool::Multibody::Multibody (probe + simulation system)", lambda s: has(s, "hstool::Multibody::Multibody")),
    ("self time in malloc/free/new/delete (anywhere)", lambda s: any(s[0].startswith(a) for a in ALLOC) or "libc_malloc" in s[0] or "libc_free" in s[0]),
    ("self time in __dynamic_cast (anywhere)", lambda s: "dynamic_cast" in s[0] or "__do_dyncast" in s[0]),
]
n = len(stacks)
print(f"{n} samples")
for name, cond in rows:
    print(f"{100.0 * sum(1 for s in stacks if cond(s)) / n:6.1f} %  {name}")
