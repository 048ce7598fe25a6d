#!/usr/bin/env python3
"""A joint-space pick-and-place trajectory for the UR3e (configs/scenarios/ur3e-pick-place.csv).

Rest-to-rest quintic segments between four waypoints (degrees, joint order shoulder_pan, shoulder_lift,
elbow, wrist_1, wrist_2, wrist_3; all within the UR3e's +-360 deg limits):

    above-pick  A = [-60, -100, -100, -70, 90, 0]
    pick        P = [-60, -110, -115, -45, 90, 0]
    above-place B = [ 60, -100, -100, -70, 90, 0]
    place       Q = [ 60, -110, -115, -45, 90, 0]

cycle: A -> P (1.0 s, "descend-pick"), P -> A (1.0 s, "lift"), A -> B (2.5 s, "transfer"),
B -> Q (1.0 s, "descend-place"), Q -> B (1.0 s, "retreat"), B -> A (3.0 s, "return"): 9.5 s.
Each segment q(t) = q0 + (q1 - q0) s(tau), s = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = (t - t0) / T, so
q' = (q1 - q0) s'(tau) / T with s' = 30 tau^2 - 60 tau^3 + 30 tau^4 (zero velocity and acceleration at
both ends; peak q' = 1.875 (q1 - q0) / T). Sampled every 10 ms (t = k * 0.01 s exactly as printed);
a sample on a boundary belongs to the segment that starts there (the last sample to the last segment).
Columns: t_s, q_<joint> (rad), qdot_<joint> (rad/s, the analytic derivative), segment.

usage: gen_pick_place.py [--cycles N] [--no-qdot] [--robot ur3e|ur5] > file.csv   (N = 11 gives 10,451 samples: the bench)
--robot ur5 names the columns after the UR5 URDF's joints (shoulder_pan_joint, ...; the same waypoints,
within its +-180 deg elbow limit): configs/scenarios/ur5-pick-place.csv.
"""
import math
import sys

JOINTS = ["shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"]
A = [-60, -100, -100, -70, 90, 0]
P = [-60, -110, -115, -45, 90, 0]
B = [60, -100, -100, -70, 90, 0]
Q = [60, -110, -115, -45, 90, 0]
SEGMENTS = [("descend-pick", A, P, 1.0), ("lift", P, A, 1.0), ("transfer", A, B, 2.5),
            ("descend-place", B, Q, 1.0), ("retreat", Q, B, 1.0), ("return", B, A, 3.0)]
DT = 0.01


def main(argv):
    cycles = 1
    qdot = True
    args = list(argv)
    while args:
        a = args.pop(0)
        if a == "--cycles":
            cycles = int(args.pop(0))
        elif a == "--no-qdot":
            qdot = False
        elif a == "--robot":
            robot = args.pop(0)
            if robot not in ("ur3e", "ur5"):
                sys.exit(__doc__)
            if robot == "ur5":
                global JOINTS
                JOINTS = [j + "_joint" for j in JOINTS]
        else:
            sys.exit(__doc__)
    period = sum(s[3] for s in SEGMENTS)
    steps_per_cycle = round(period / DT)
    cols = ["t_s"] + ["q_" + j for j in JOINTS] + (["qdot_" + j for j in JOINTS] if qdot else []) + ["segment"]
    out = [",".join(cols)]
    for k in range(cycles * steps_per_cycle + 1):
        t = k * DT
        tc = k % steps_per_cycle * DT if k < cycles * steps_per_cycle else period
        t0 = 0.0
        for i, (name, q0, q1, T) in enumerate(SEGMENTS):
            if tc < t0 + T - 1e-9 or i == len(SEGMENTS) - 1:
                break
            t0 += T
        tau = min(1.0, max(0.0, (tc - t0) / T))
        s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / T
        q = [math.radians(a + (b - a) * s) for a, b in zip(q0, q1)]
        qd = [math.radians((b - a) * ds) for a, b in zip(q0, q1)]
        row = ["%.2f" % t] + ["%.12g" % x for x in q] + (["%.12g" % (x + 0.0) for x in qd] if qdot else []) + [name]
        out.append(",".join(row))
    sys.stdout.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main(sys.argv[1:])
