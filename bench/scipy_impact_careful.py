#!/usr/bin/python3
"""Careful SciPy baseline for `hs-tool impact` on the seed-000 case (issue 22): hybrid or instant release.

The same physics as bench/scipy_impact.py (the "naive" baseline, which caps the step at 1 ms),
written as a careful SciPy user would. Seed 000 sec. 4.2: a person (point mass m = 50 kg) moving at
v = 0.5 m/s on a straight line along the initial contact normal hits link 3 (uniform rod, M = 5 kg,
L = 1 m, pinned at joint 3: I = M L^2 / 3) at l = 0.5 m from the pin. Kelvin-Voigt cover
k = 800 N/m, c = 100 N s/m:

    delta      = x_h - l sin(theta)        (compression along the normal)
    F          = k delta + c delta'        (while delta > 0, or delta = 0 and closing; >= 0)
    m  x_h''   = -F
    I  theta'' =  F l cos(theta)           (only once the clutch of joint 3 is open)

Hybrid (configs/scenarios/seed000-link3-hybrid.json: detection_delay 0, clutch.release_time
0.045 s): joints 1-3 held until t_r = 0.045 s, so the first segment is the person against an
immovable cover (theta = theta' = 0, 2 states); the second starts at t_r from that segment's end
state with the link at rest. Instant: one free segment from t = 0 (the naive script's case).

Each segment: solve_ivp(method='RK45', dense_output=True) at SciPy's default tolerances
(rtol 1e-3, atol 1e-6), no max_step; the free segment ends at a terminal event, the end of the
loaded phase (F = k delta + c delta' falls to 0; max(0, .) never clips inside a segment) or
delta = 0, whichever comes first. Peak force and maximum compression: the dense output evaluated
with numpy on a grid (the steps plus 256 points per segment, the segment ends included), the
largest grid value refined by a bounded scalar search on the interpolant when it is interior.
The right-hand sides use math.sin/cos on floats (numpy scalar calls cost more per f-evaluation).

Closed forms (seed 000 eq. 4-5): instant, the reduced-mass oscillator mu = m m_e / (m + m_e),
m_e = I / l^2 (linearized in theta): 50.0 N at t = 0, 19.21 mm; hybrid: until t_r the link does
not move, so the peak (at t_r) is exactly the m = 50 kg oscillator's force there, 62.057 N; the
compression after t_r from the piecewise linear closed form (33.29 mm), as
tests/cli/expected/closed_form_seed000.py.

Prints one JSON object (the naive script's keys); with --repeat N also the per-solve time (median
and minimum of N in-process solves, each: both segments, the events and the peak search).
Run with Debian's /usr/bin/python3 (python3-scipy, python3-numpy).
"""
import argparse
import json
import math
import statistics
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

# seed 000 sec. 4.2 (as bench/scipy_impact.py), sec. 4.1 release time
M, L, LHIT = 5.0, 1.0, 0.5
K, C = 800.0, 100.0
MH, V0 = 50.0, 0.5
I = M * L * L / 3.0
T_RELEASE = 0.045
T_END = 0.6
GRID = 256


# ---- the held segment: y = [x_h, x_h'], the cover immovable (delta = x_h)
def rhs_held(t, y):
    x, xd = y
    F = K * x + C * xd if (x > 0.0 or xd > 0.0) else 0.0
    return [xd, -max(F, 0.0) / MH]


# ---- the free segment: y = [x_h, x_h', theta, theta']
def rhs_free(t, y):
    x, xd, th, thd = y
    s, c = math.sin(th), math.cos(th)
    d, dd = x - LHIT * s, xd - LHIT * c * thd
    F = K * d + C * dd if (d > 0.0 or dd > 0.0) else 0.0
    F = max(F, 0.0)
    return [xd, -F / MH, thd, F * LHIT * c / I]


def force_end(t, y):  # the end of the loaded phase: the Kelvin-Voigt force falls to zero
    x, xd, th, thd = y
    return K * (x - LHIT * math.sin(th)) + C * (xd - LHIT * math.cos(th) * thd)


def overlap_end(t, y):  # the surfaces part (delta = 0, decreasing); zero at first touch
    return y[0] - LHIT * math.sin(y[2])


for _ev in (force_end, overlap_end):
    _ev.terminal = True
    _ev.direction = -1


def delta_F(Y):
    """Compression and force on a (n_states, n_points) array, vectorized."""
    if Y.shape[0] == 2:
        d, dd = Y[0], Y[1]
    else:
        d = Y[0] - LHIT * np.sin(Y[2])
        dd = Y[1] - LHIT * np.cos(Y[2]) * Y[3]
    F = K * d + C * dd
    F = np.where((d > 0) | ((d == 0) & (dd > 0)), np.maximum(F, 0.0), 0.0)
    return d, F


def segment_max(sol, which):
    """(value, time) of the maximum of which (0: compression, 1: force) over one segment's dense output."""
    t0, t1 = sol.t[0], sol.t[-1]
    g = np.union1d(sol.t, np.linspace(t0, t1, GRID))
    vals = delta_F(sol.sol(g))[which]
    k = int(np.argmax(vals))
    if 0 < k < len(g) - 1:
        f = lambda t: -float(delta_F(sol.sol(np.array([t])))[which][0])
        r = minimize_scalar(f, bounds=(g[k - 1], g[k + 1]), method="bounded", options={"xatol": 1e-12})
        if -r.fun > vals[k]:
            return -r.fun, float(r.x)
    return float(vals[k]), float(g[k])


def solve(strategy="hybrid"):
    sols = []
    if strategy == "hybrid":
        held = solve_ivp(rhs_held, (0.0, T_RELEASE), [0.0, V0], method="RK45", dense_output=True)
        sols.append(held)
        y0, t0 = [held.y[0, -1], held.y[1, -1], 0.0, 0.0], T_RELEASE
    else:
        y0, t0 = [0.0, V0, 0.0, 0.0], 0.0
    # overlap_end is exactly 0 at first touch (instant); the wanted crossing is the later downward one
    free = solve_ivp(rhs_free, (t0, T_END), y0, method="RK45", dense_output=True, events=(force_end, overlap_end))
    sols.append(free)
    peaks = [segment_max(s, 1) for s in sols]
    comps = [segment_max(s, 0) for s in sols]
    pk = max(peaks, key=lambda p: p[0])
    return {
        "peak_force_N": pk[0],
        "time_of_peak_s": pk[1],
        "max_compression_m": max(0.0, max(c[0] for c in comps)),
        "end_time_s": float(free.t[-1]),
        "steps": int(sum(len(s.t) - 1 for s in sols)),
        "nfev": int(sum(s.nfev for s in sols)),
        "status": int(free.status),
        "segments": len(sols),
    }


# ---- closed forms (linear oscillator mu s'' + c s' + k s = 0; seed 000 eq. 4-5), not timed
def oscillator(mu, s0, sd0, t):
    """s, s' at t (scalar or array) of mu s'' + c s' + k s = 0 from (s0, sd0); underdamped here."""
    wn, z = math.sqrt(K / mu), C / (2.0 * math.sqrt(K * mu))
    assert z < 1.0
    sg, wd = z * wn, wn * math.sqrt(1.0 - z * z)
    A, B = s0, (sd0 + sg * s0) / wd
    e = np.exp(-sg * t)
    s = e * (A * np.cos(wd * t) + B * np.sin(wd * t))
    sd = e * ((-sg * A + wd * B) * np.cos(wd * t) + (-sg * B - wd * A) * np.sin(wd * t))
    return s, sd


def closed_form(strategy):
    me = I / LHIT**2
    mu = MH * me / (MH + me)
    t = np.linspace(0.0, 0.3, 300001)
    if strategy == "hybrid":
        s1, sd1 = oscillator(MH, 0.0, V0, T_RELEASE)
        peak = K * s1 + C * sd1  # the held phase is exact (theta = 0); F falls after t_r
        s, _ = oscillator(mu, s1, sd1, t)
        comp = max(float(s1), float(s.max()))
    else:
        peak = C * V0
        s, _ = oscillator(mu, 0.0, V0, t)
        comp = float(s.max())
    return {"peak_force_N": float(peak), "max_compression_m": comp}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--strategy", choices=["hybrid", "instant"], default="hybrid",
                    help="hybrid: held until 0.045 s, then free (the shipped scenario); instant: free from t = 0")
    ap.add_argument("--repeat", type=int, default=0, help="time N in-process solves (median, min)")
    a = ap.parse_args()
    r = {"strategy": a.strategy}
    r.update(solve(a.strategy))
    cf = closed_form(a.strategy)
    r["closed_form"] = cf
    r["peak_force_rel_err_vs_closed_form"] = abs(r["peak_force_N"] - cf["peak_force_N"]) / cf["peak_force_N"]
    r["max_compression_rel_err_vs_closed_form"] = abs(r["max_compression_m"] - cf["max_compression_m"]) / cf["max_compression_m"]
    if a.repeat > 0:
        ts = []
        for _ in range(a.repeat):
            t0 = time.perf_counter()
            solve(a.strategy)
            ts.append(time.perf_counter() - t0)
        r["repeat"] = a.repeat
        r["solve_time_median_s"] = statistics.median(ts)
        r["solve_time_min_s"] = min(ts)
    r["python"] = sys.version.split()[0]
    import scipy
    r["scipy"] = scipy.__version__
    r["numpy"] = np.__version__
    print(json.dumps(r, indent=2))


if __name__ == "__main__":
    main()
