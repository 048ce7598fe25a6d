#!/usr/bin/env python3
"""Independent closed-form reference for the seed-000 impact golden files (not hs-tool output).

Seed 000 eq. (4)-(5) in the relative coordinate s = x - l*delta (cover compression): while in
contact, mu*s'' + c*s' + k*s = 0 with mu = m*me/(m+me), me = I_joint/l^2 (small-angle, linear).
Strategies: instant release: mu = mu_free from t = 0; rigid: the robot does not move, mu = m;
hybrid: mu = m until the clutch opens at t_r = 0.045 s, then mu_free, with s and s' continuous
(the link starts from rest, and s'' = -F (1/m + 1/me) holds whatever the velocities).
The loaded phase ends when F = k s + c s' reaches 0. Peaks are found by dense evaluation of the
analytic solution and golden-section refinement. Writes seed000-sec42-sweep.csv.
Issue 17: the 0.06 m cover bottoms out (s = tc) in the rigid rows; past it the person meets the
link's hard core through the body: mu s'' + c s' + k s + kb (s - tc) = 0 with kb = 150 N/mm (the
hard default, the largest K of ISO/TS 15066 Table A.2). That phase is again a damped linear
oscillator, about the shifted rest point kb tc / (k + kb); its start (s = tc) is found by bisection
on the analytic solution, s and s' continuous there.
Run: python3 tests/cli/expected/closed_form_seed000.py  (pure Python, no packages)
"""
import math, os

k, c, m, v, tr = 800.0, 100.0, 50.0, 0.5, 0.045
kb, tc = 150000.0, 0.06  # issue 17: the hard body past the bottomed-out cover
M3, L3 = 5.0, 1.0
I3 = M3 * L3 * L3 / 3  # uniform rod about its end


def free_response(mu, s0, sd0, t, k=k):
    """Analytic solution of mu s'' + c s' + k s = 0 from (s0, sd0)."""
    wn, z = math.sqrt(k / mu), c / (2 * math.sqrt(k * mu))
    if z < 1:
        sg, wd = z * wn, wn * math.sqrt(1 - z * z)
        A, B = s0, (sd0 + sg * s0) / wd
        e = math.exp(-sg * t)
        s = e * (A * math.cos(wd * t) + B * math.sin(wd * t))
        sd = e * ((-sg * A + wd * B) * math.cos(wd * t) + (-sg * B - wd * A) * math.sin(wd * t))
    else:
        r1, r2 = -z * wn + wn * math.sqrt(z * z - 1), -z * wn - wn * math.sqrt(z * z - 1)
        C1 = (sd0 - r2 * s0) / (r1 - r2)
        C2 = s0 - C1
        s = C1 * math.exp(r1 * t) + C2 * math.exp(r2 * t)
        sd = C1 * r1 * math.exp(r1 * t) + C2 * r2 * math.exp(r2 * t)
    return s, sd


_t1 = {}


def bottoming_time(mu):
    """When s first reaches tc on the soft law (None: never), by bisection; cached per mu."""
    if mu in _t1:
        return _t1[mu]
    t1 = None
    T, N = 3.0, 30000
    for i in range(1, N + 1):
        if free_response(mu, 0.0, v, T * i / N)[0] >= tc:
            a, b = T * (i - 1) / N, T * i / N
            for _ in range(200):
                mid = 0.5 * (a + b)
                a, b = (mid, b) if free_response(mu, 0.0, v, mid)[0] < tc else (a, mid)
            t1 = 0.5 * (a + b)
            break
        if free_response(mu, 0.0, v, T * i / N)[1] < 0:
            break
    _t1[mu] = t1
    return t1


def bottomed_response(mu, t):
    """From touch (s = 0, s' = v) on the soft law until s = tc, then the stiff one about its rest point."""
    t1 = bottoming_time(mu)
    if t1 is None or t < t1:
        return free_response(mu, 0.0, v, t)
    s1, sd1 = free_response(mu, 0.0, v, t1)
    se = kb * tc / (k + kb)  # rest point of k s + kb (s - tc)
    y, yd = free_response(mu, s1 - se, sd1, t - t1, k + kb)
    if y + se < tc:  # back below tc: the unloading soft phase (after the peak; not needed for the peaks)
        return y + se, yd
    return y + se, yd


def force(s, sd):
    return k * s + c * sd + (kb * (s - tc) if s > tc else 0.0)


def state(strategy, mu_free, t):
    if strategy == "rigid":
        return bottomed_response(m, t)
    if strategy == "instant":
        return free_response(mu_free, 0.0, v, t)
    if t < tr:
        return free_response(m, 0.0, v, t)
    s1, sd1 = free_response(m, 0.0, v, tr)
    return free_response(mu_free, s1, sd1, t - tr)


def peaks(strategy, l):
    me = I3 / (l * l)
    mu = m * me / (m + me)
    F = lambda t: force(*state(strategy, mu, t))
    S = lambda t: state(strategy, mu, t)[0]
    T, N = 3.0, 300000
    def maximize(f):
        best, tb = -1e300, 0.0
        for i in range(N + 1):
            t = T * i / N
            if t > 0 and F(t) < 0:
                break
            y = f(t)
            if y > best:
                best, tb = y, t
        a, b = max(0.0, tb - T / N), tb + T / N
        for _ in range(200):
            m1, m2 = b - (b - a) / 1.618034, a + (b - a) / 1.618034
            if f(m1) < f(m2):
                a = m1
            else:
                b = m2
        tm = 0.5 * (a + b)
        return (tm, f(tm)) if f(tm) > best else (tb, best)
    (tF, Fm), (_, Sm) = maximize(F), maximize(S)
    return Fm, tF, Sm, me, mu


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    rows = []
    header = ("impact.contact.distance,impact.strategy,link,contact_distance_m,strategy,released_joint,release_time_s,"
              "first_peak_N,time_of_first_peak_s,peak_force_N,time_of_peak_s,peak_at_end_of_window,force_rising_at_end,"
              "first_peak_at_touch,in_contact_at_end,driven_into_contact,mean_force_N,impulse_Ns,contact_duration_s,max_compression_m,cover_thickness_m,bottomed_out,"
              "force_limit_N,contact_type,quasi_static_force_N,quasi_static_limit_N,time_above_limit_s,verdict,approach_speed_m_per_s,"
              "effective_mass_at_touch_kg,reduced_mass_at_touch_kg,energy_at_touch_J,"
              "effective_mass_after_release_kg,reduced_mass_after_release_kg,energy_after_release_J,"
              "peak_torque_j1_Nm,peak_torque_j2_Nm,peak_torque_j3_Nm")
    HELD = "held: the arm does not yield"  # the effective mass of an arm that does not move along the normal
    for l in (0.3, 0.5, 0.7):
        for st in ("instant", "hybrid", "rigid"):
            Fm, tF, Sm, me, mu = peaks(st, l)
            rel = "j3" if st != "rigid" else ""
            trs = {"instant": "0", "hybrid": "0.045", "rigid": ""}[st]
            g = lambda x: "%.10g" % x
            # masses of the approach: at touch the clutch is closed unless the release is instant (the arm
            # held: m_e unbounded, mu = m); after the release the released link swings (rigid: no release)
            def masses(free):
                return [g(me), g(mu), g(0.5 * mu * v * v)] if free else [HELD, g(m), g(0.5 * m * v * v)]
            # the force has one hump (a loaded phase that ends in separation): its first local maximum is
            # its maximum, and the run ends by separation, not at the end of the window
            # the mass the person meets at touch: mu (instant release) or m (the arm held); F(0) = c v and
            # dF/dt(0) = v (k - c^2 / mu_touch): the first maximum is the damping jump at touch iff c^2 > k mu_touch.
            # Not in contact at the end (separation), and nothing drives the fixed arm into the person.
            at_touch = "true" if c * c > k * (mu if st == "instant" else m) else "false"
            rows.append(",".join([g(l), st, "link3", g(l), st, rel, trs, g(Fm), g(tF), g(Fm), g(tF), "false", "false",
                                  at_touch, "false", "false", "*", "*", "*", g(Sm), "0.06",
                                  "true" if Sm >= 0.06 else "false", "50", "transient", "", "", "*",
                                  "pass" if Fm <= 50 else "fail", "0.5"] +
                                 masses(st == "instant") + masses(st != "rigid") +
                                 # statics: while the arm is locked (rigid: always; hybrid: until the clutch opens at the
                                 # force peak) the held joints carry F times their lever arm to the contact point
                                 (["*", "*", "0"] if st == "instant" else [g(Fm * (2.5 + l)), g(Fm * (1.0 + l)), g(Fm * l)])))
    with open(os.path.join(here, "seed000-sec42-sweep.csv"), "w") as f:
        f.write(header + "\n" + "\n".join(rows) + "\n")
    print(header)
    print("\n".join(rows))


if __name__ == "__main__":
    main()
