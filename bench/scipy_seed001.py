#!/usr/bin/python3
"""Careful SciPy model of `hs-tool impact` on the seed-001 case (issue 22): base driven into a barrier.

configs/scenarios/seed001-config1-solid.json (the paper's main case, sec. III: "impulse force up to
160 N"; it runs on hs-tool's Simbody path) on configs/robots/seed001-arm3-solid.json: a platform
translating along world X at V = 0.2 m/s (driven: its velocity is prescribed), carrying a 3-joint
arm; the tool point (the tip of link 3) hits a fixed barrier along n0 = +X. Four coordinates: the
platform's x_b (prescribed, x_b' = V) and the joint angles q1, q2, q3 (the 3 dynamic DOFs).

Geometry (the robot file's notes, seed 001 eq. 19): mount at H = 0.6 m on the platform; joint 1
about the vertical z; link 1 a vertical column l1 = 0.4; joints 2, 3 horizontal about
n(q1) = (sin q1, -cos q1, 0), q2 and q23 = q2 + q3 elevation angles; the links are solid cylinders
(l = 0.4, 0.4, 0.2 m, d = 0.08 m, r = 0.04 m; m = 5.429, 5.429, 1.853 kg), centroid at mid-length,
inertia about their axis Ia = m r^2/2 and transverse It = m (3 r^2 + l^2)/12. With
e(phi) = (c1 cos phi, s1 cos phi, sin phi) (c1 = cos q1, s1 = sin q1) and a = l2/2, b = l3/2:

    tool   p = (x_b, 0, H) + (0, 0, l1) + l2 e(q2) + l3 e(q23)
    rho2 = a c2,  rho3 = l2 c2 + b c23   (horizontal distances of the centroids of links 2, 3)

Kinetic energy (the platform's constant velocity only adds m V . v_c = d/dt(m V . p_c), a total
derivative: a Galilean shift, no term in Lagrange's equations), T = 1/2 qd^T M(q) qd with

    M11 = Ia1 + m2 rho2^2 + m3 rho3^2 + Ia2 s2^2 + It2 c2^2 + Ia3 s23^2 + It3 c23^2
    M22 = It2 + m2 a^2 + It3 + m3 (l2^2 + b^2 + 2 l2 b c3)
    M23 = It3 + m3 (b^2 + l2 b c3),   M33 = It3 + m3 b^2,   M12 = M13 = 0
    (q1's rate is normal to the arm's plane, q2's and q3's lie in it; links axisymmetric)

Lagrange: M qdd + h(q, qd) = tau,  h_i = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) qd_j qd_k (dM by hand
below). Gravity: the compliant joints' servos cancel gravity's generalized force exactly
(gravity_compensation), and the platform is velocity-driven, so gravity does not appear.
Joint torques: tau = -k (q - q0) - b qd (k = 500 N m/rad, b = 1 N m s/rad, q0 = (0, 90, 0) deg)
- J^T F n0 with J = d p_x / dq = (-rho_t s1, -(l2 s2 + l3 s23) c1, -l3 s23 c1), rho_t = l2 c2 + l3 c23.

Barrier (the scenario's cover: penalty k_c = 1e5 N/m, no damping, 0.01 m layer): the compression
delta = (p - p0) . n0 = V t + rho_t(q) c1 - rho_t(q0) c1_0 (0 at touch, t = 0), F = k_c delta
while delta > 0 (F is continuous at delta = 0, its slope is not: the switch is an event). The
cover's bottoming (delta > 0.01 m) is not reached here (the script checks).

Segments: in contact (delta > 0) and free (delta < 0), split at delta = 0 by terminal events
(direction -1 in contact, +1 when free; a part event with delta already rising again, a grazing
touch that a loose step dipped through, stays in contact), each solve_ivp(method='RK45', dense_output=True) at SciPy's
default tolerances (rtol 1e-3, atol 1e-6), no max_step, until t = 0.5 s (the scenario's duration).
Peak force and maximum compression: the dense output on a grid (the steps plus 256 points per
segment, ends included), the largest grid value refined by a bounded scalar search when interior
(as bench/scipy_impact_careful.py). The first peak (seed 001's "impulse force", hs-tool's
first_peak_N): the first local maximum of F on the grid of the first contact segment, refined.
--rtol sets a tighter tolerance (the accuracy check: at rtol 1e-10 the model is converged).

Prints one JSON object; with --hstool FILE (hs-tool impact's JSON for the same scenario) also the
relative differences; with --repeat N the per-solve time (median and minimum of N in-process solves,
and the median CPU time, which a loaded machine inflates less than the wall time; each solve: all
segments, events, the peak searches). Run with Debian's /usr/bin/python3.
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

# seed 001 sec. III, configs/robots/seed001-arm3-solid.json, configs/scenarios/seed001-config1-solid.json
L1, L2, L3, R = 0.4, 0.4, 0.2, 0.04
M1, M2, M3 = 5.429, 5.429, 1.853
KJ, BJ = 500.0, 1.0
V = 0.2
KC, BOTTOM = 1e5, 0.01
T_END = 0.5
GRID = 256
Q0 = (0.0, math.pi / 2, 0.0)

IA1 = M1 * R * R / 2.0
IA2, IT2 = M2 * R * R / 2.0, M2 * (3 * R * R + L2 * L2) / 12.0
IA3, IT3 = M3 * R * R / 2.0, M3 * (3 * R * R + L3 * L3) / 12.0
A, B = L2 / 2.0, L3 / 2.0


def tip_x(q):
    """x of the tool relative to the platform (rho_t c1)."""
    return (L2 * math.cos(q[1]) + L3 * math.cos(q[1] + q[2])) * math.cos(q[0])


X0 = tip_x(Q0)


def mass_matrix_and_h(q1, q2, q3, u1, u2, u3):
    c2, s2 = math.cos(q2), math.sin(q2)
    c3, s3 = math.cos(q3), math.sin(q3)
    c23, s23 = math.cos(q2 + q3), math.sin(q2 + q3)
    rho2, rho3 = A * c2, L2 * c2 + B * c23
    m11 = IA1 + M2 * rho2 * rho2 + M3 * rho3 * rho3 + IA2 * s2 * s2 + IT2 * c2 * c2 + IA3 * s23 * s23 + IT3 * c23 * c23
    m22 = IT2 + M2 * A * A + IT3 + M3 * (L2 * L2 + B * B + 2 * L2 * B * c3)
    m23 = IT3 + M3 * (B * B + L2 * B * c3)
    m33 = IT3 + M3 * B * B
    # dM11/dq2, dM11/dq3, dM22/dq3 = 2 dM23/dq3 (the only nonzero partials)
    d11_2 = 2 * M2 * rho2 * (-A * s2) + 2 * M3 * rho3 * (-L2 * s2 - B * s23) + 2 * (IA2 - IT2) * s2 * c2 + 2 * (IA3 - IT3) * s23 * c23
    d11_3 = 2 * M3 * rho3 * (-B * s23) + 2 * (IA3 - IT3) * s23 * c23
    d23_3 = -M3 * L2 * B * s3
    d22_3 = 2 * d23_3
    h1 = (d11_2 * u2 + d11_3 * u3) * u1
    h2 = d22_3 * u3 * u2 + d23_3 * u3 * u3 - 0.5 * d11_2 * u1 * u1
    h3 = d23_3 * u2 * u3 - 0.5 * (d11_3 * u1 * u1 + d22_3 * u2 * u2 + 2 * d23_3 * u2 * u3)
    # h3: sum_jk dM3j/dqk uj uk = dM32/dq3 u2 u3; minus 1/2 qd^T dM/dq3 qd
    return m11, m22, m23, m33, h1, h2, h3


def compression(t, y):
    return V * t + tip_x(y) - X0


def compression_rate(y):
    """d delta / dt = V + J u (J = d p_x / dq)."""
    q1, q2, q3, u1, u2, u3 = y
    c1, s1 = math.cos(q1), math.sin(q1)
    c2, s2, c23, s23 = math.cos(q2), math.sin(q2), math.cos(q2 + q3), math.sin(q2 + q3)
    return V - (L2 * c2 + L3 * c23) * s1 * u1 - (L2 * s2 + L3 * s23) * c1 * u2 - L3 * s23 * c1 * u3


def rhs(t, y, contact):
    q1, q2, q3, u1, u2, u3 = y
    m11, m22, m23, m33, h1, h2, h3 = mass_matrix_and_h(q1, q2, q3, u1, u2, u3)
    t1 = -KJ * (q1 - Q0[0]) - BJ * u1 - h1
    t2 = -KJ * (q2 - Q0[1]) - BJ * u2 - h2
    t3 = -KJ * (q3 - Q0[2]) - BJ * u3 - h3
    if contact:
        c1, s1 = math.cos(q1), math.sin(q1)
        c2, s2, c23, s23 = math.cos(q2), math.sin(q2), math.cos(q2 + q3), math.sin(q2 + q3)
        F = KC * compression(t, y)  # > 0 inside a contact segment (events end it at 0)
        t1 += F * (L2 * c2 + L3 * c23) * s1  # -J^T F
        t2 += F * (L2 * s2 + L3 * s23) * c1
        t3 += F * L3 * s23 * c1
    det = m22 * m33 - m23 * m23
    return [u1, u2, u3, t1 / m11, (m33 * t2 - m23 * t3) / det, (m22 * t3 - m23 * t2) / det]


def rhs_contact(t, y):
    return rhs(t, y, True)


def rhs_free(t, y):
    return rhs(t, y, False)


def ev_part(t, y):  # contact -> free
    return compression(t, y)


def ev_touch(t, y):  # free -> contact
    return compression(t, y)


ev_part.terminal, ev_part.direction = True, -1
ev_touch.terminal, ev_touch.direction = True, 1


def force_on(sol, tt):
    Y = sol.sol(tt)
    x = (L2 * np.cos(Y[1]) + L3 * np.cos(Y[1] + Y[2])) * np.cos(Y[0])
    d = V * tt + x - X0
    return d, np.where(d > 0, KC * d, 0.0)


def refine(sol, g, vals, k, which):
    if 0 < k < len(g) - 1:
        f = lambda t: -float(force_on(sol, np.array([t]))[which][0])
        r = minimize_scalar(f, bounds=(g[k - 1], g[k + 1]), method="bounded", options={"xatol": 1e-12})
        if -r.fun > vals[k]:
            return -r.fun, float(r.x)
    return float(vals[k]), float(g[k])


def segment_max(sol, which):
    g = np.union1d(sol.t, np.linspace(sol.t[0], sol.t[-1], GRID))
    vals = force_on(sol, g)[which]
    return refine(sol, g, vals, int(np.argmax(vals)), which)


def first_local_max(sol):
    g = np.union1d(sol.t, np.linspace(sol.t[0], sol.t[-1], GRID))
    F = force_on(sol, g)[1]
    for k in range(1, len(g) - 1):
        if F[k] > F[k - 1] and F[k] >= F[k + 1]:
            return refine(sol, g, F, k, 1)
    return float(F[-1]), float(g[-1])


def solve(rtol=1e-3, atol=1e-6):
    t, y, contact = 0.0, [Q0[0], Q0[1], Q0[2], 0.0, 0.0, 0.0], True  # touch at t = 0, closing at V
    contacts, steps, nfev, nseg = [], 0, 0, 0
    while t < T_END - 1e-15:
        # a free segment starts at delta = +0 (the part event's root): its first step is short, so that
        # its end is already below 0 and a re-touch inside the next steps is a sign change at step ends
        # (config 2 at default tolerances re-touches within the first adaptive step: 3.3 ms)
        first = None if contact else 1e-7
        sol = solve_ivp(rhs_contact if contact else rhs_free, (t, T_END), y, method="RK45", dense_output=True,
                        events=ev_part if contact else ev_touch, rtol=rtol, atol=atol, first_step=first)
        steps += len(sol.t) - 1
        nfev += sol.nfev
        nseg += 1
        if contact:
            contacts.append(sol)
        t, y = float(sol.t[-1]), sol.y[:, -1]
        if sol.status != 1:
            break
        # a grazing touch: at the part event delta = 0 but already rising again (delta's rate
        # V + J u >= 0; a loose step can dip through 0 and back): stay in contact, else the free
        # segment starts at delta = +0 and its rising event never sees a sign change
        contact = (not contact) or compression_rate(y) >= 0.0
    peaks = [segment_max(s, 1) for s in contacts]
    comps = [segment_max(s, 0) for s in contacts]
    pk = max(peaks, key=lambda p: p[0])
    fp = first_local_max(contacts[0])
    return {
        "peak_force_N": pk[0],
        "time_of_peak_s": pk[1],
        "max_compression_m": max(c[0] for c in comps),
        "first_peak_N": fp[0],
        "time_of_first_peak_s": fp[1],
        "end_time_s": t,
        "contact_segments": len(contacts),
        "segments": nseg,
        "steps": steps,
        "nfev": nfev,
    }


def effective_mass_at_touch():
    """1 / (J M^-1 J^T) at q0 (hs-tool's effective_mass_at_touch_kg), from the same M and J."""
    m11, m22, m23, m33, *_ = mass_matrix_and_h(*Q0, 0.0, 0.0, 0.0)
    M = np.array([[m11, 0, 0], [0, m22, m23], [0, m23, m33]])
    c1, s1 = math.cos(Q0[0]), math.sin(Q0[0])
    c2, s2, c23, s23 = math.cos(Q0[1]), math.sin(Q0[1]), math.cos(Q0[1] + Q0[2]), math.sin(Q0[1] + Q0[2])
    J = np.array([-(L2 * c2 + L3 * c23) * s1, -(L2 * s2 + L3 * s23) * c1, -L3 * s23 * c1])
    return float(1.0 / (J @ np.linalg.solve(M, J)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=0, help="time N in-process solves (median, min)")
    ap.add_argument("--rtol", type=float, default=1e-3, help="RK45 rtol (default: SciPy's, 1e-3); atol = rtol / 1000")
    ap.add_argument("--hstool", help="hs-tool impact JSON of the same scenario: print the relative differences")
    ap.add_argument("--q-deg", type=float, nargs=3, default=None,
                    help="initial joint angles in deg (default 0 90 0, configuration 1; 90 90 90 is seed001-config2-solid)")
    a = ap.parse_args()
    global Q0, X0
    if a.q_deg:
        Q0 = tuple(math.radians(v) for v in a.q_deg)
        X0 = tip_x(Q0)
    rtol, atol = a.rtol, a.rtol * 1e-3
    r = {"scenario": "seed001-config1-solid" if not a.q_deg else f"q = {a.q_deg} deg", "rtol": rtol, "atol": atol}
    r.update(solve(rtol, atol))
    assert r["max_compression_m"] < BOTTOM, "the cover bottoms out: the model lacks the hard core"
    r["effective_mass_at_touch_kg"] = effective_mass_at_touch()
    if a.hstool:
        h = json.load(open(a.hstool))
        r["hstool"] = {k: h[k] for k in ("peak_force_N", "max_compression_m", "first_peak_N", "time_of_first_peak_s",
                                         "effective_mass_at_touch_kg")}
        r["rel_diff_vs_hstool"] = {k: abs(r[k] - v) / abs(v) for k, v in r["hstool"].items()}
    if a.repeat > 0:
        ts, cs = [], []
        for _ in range(a.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            solve(rtol, atol)
            ts.append(time.perf_counter() - t0)
            cs.append(time.process_time() - c0)
        r["repeat"] = a.repeat
        r["solve_time_median_s"] = statistics.median(ts)
        r["solve_time_min_s"] = min(ts)
        r["solve_cpu_median_s"] = statistics.median(cs)  # CPU time: comparable on a loaded machine
    r["python"] = sys.version.split()[0]
    import scipy
    r["scipy"] = scipy.__version__
    r["numpy"] = np.__version__
    print(json.dumps(r, indent=2))


if __name__ == "__main__":
    main()
