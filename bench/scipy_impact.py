#!/usr/bin/python3
"""SciPy baseline for `hs-tool impact` on the seed-000 case (instant release).

The same physical model as hs-tool's impact analysis for seed 000 sec. 4.2, written the way a
Python user would: a person (point mass m) moving on a straight line along the initial contact
normal hits a uniform rod (mass M, length L, pinned at one end, free to turn: I = M L^2 / 3) at
l from the pin. Kelvin-Voigt cover:

    delta      = x_h - l sin(theta)         (compression: person minus rod point, along the normal)
    F          = max(0, k delta + c delta') while delta > 0 (or delta == 0 and closing), else 0
    m  x_h''   = -F
    I  theta'' =  F l cos(theta)

Start at first touch: x_h = 0, x_h' = v, theta = theta' = 0. Integrated with
solve_ivp(method='RK45', max_step=1e-3, rtol=1e-8, atol=1e-10) until separation (terminal event
delta = 0, decreasing) or, with --fixed-end, to 0.6 s. Reports the peak force and the maximum
compression; closed form (reduced-mass oscillator, mu = 5.882 kg): 50.0 N at t = 0, 19.21 mm.

Prints one JSON object; with --repeat N also the per-solve time (median of N in-process solves).
Run with Debian's /usr/bin/python3 (python3-scipy, python3-numpy).

This is the "naive" baseline (issue 22): max_step=1e-3 makes it take 330 steps where RK45 needs
about 6. The baseline of every ratio is bench/scipy_impact_careful.py; this one is a reference row.
"""
import argparse
import json
import statistics
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

# seed 000 sec. 4.2: link 3 (5 kg uniform rod, 1 m), cover k = 800 N/m, c = 100 N s/m,
# hit at l = 0.5 m by a 50 kg person at 0.5 m/s.
M, L, LHIT = 5.0, 1.0, 0.5
K, C = 800.0, 100.0
MH, V0 = 50.0, 0.5
I = M * L * L / 3.0


def compression(y):
    x, _, th, _ = y
    return x - LHIT * np.sin(th)


def compression_rate(y):
    _, xd, th, thd = y
    return xd - LHIT * np.cos(th) * thd


def force(y):
    d, dd = compression(y), compression_rate(y)
    if d > 0 or (d == 0 and dd > 0):
        return max(0.0, K * d + C * dd)
    return 0.0


def rhs(t, y):
    F = force(y)
    _, xd, th, thd = y
    return [xd, -F / MH, thd, F * LHIT * np.cos(th) / I]


def separation(t, y):
    return compression(y)


separation.terminal = True
separation.direction = -1


def solve(fixed_end=False):
    y0 = [0.0, V0, 0.0, 0.0]
    kw = dict(method="RK45", max_step=1e-3, rtol=1e-8, atol=1e-10)
    if fixed_end:
        sol = solve_ivp(rhs, (0.0, 0.6), y0, **kw)
    else:
        # the event function is exactly 0 at the first touch; the crossing wanted is the later
        # downward one (direction = -1), which solve_ivp finds after t > 0
        sol = solve_ivp(rhs, (0.0, 0.6), y0, events=separation, **kw)
    Y = sol.y
    F = np.array([force(Y[:, i]) for i in range(Y.shape[1])])
    d = compression(Y)
    k = int(np.argmax(F))
    return {
        "peak_force_N": float(F[k]),
        "time_of_peak_s": float(sol.t[k]),
        "max_compression_m": float(max(0.0, d.max())),
        "end_time_s": float(sol.t[-1]),
        "steps": int(len(sol.t) - 1),
        "nfev": int(sol.nfev),
        "status": int(sol.status),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=0, help="time N in-process solves (median, min)")
    ap.add_argument("--fixed-end", action="store_true", help="integrate to 0.6 s instead of stopping at separation")
    a = ap.parse_args()
    r = solve(a.fixed_end)
    r["closed_form"] = {"peak_force_N": 50.0, "max_compression_m": 0.01921}
    r["peak_force_rel_err_vs_closed_form"] = abs(r["peak_force_N"] - 50.0) / 50.0
    r["max_compression_rel_err_vs_closed_form"] = abs(r["max_compression_m"] - 0.01921) / 0.01921
    if a.repeat > 0:
        ts = []
        for _ in range(a.repeat):
            t0 = time.perf_counter()
            solve(a.fixed_end)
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
