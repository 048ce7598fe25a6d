#!/usr/bin/env python3
"""Baseline for issue 7: the UR3e geometric Jacobian from its standard DH table with numpy, and
Yoshikawa |det J|, over the same 100k grid as BM_ManipulabilityCore (joints 1-5 in 10 steps of 0.6
rad from -3). What a Python user would write: a loop per configuration (and, for comparison, the
same work vectorized over the grid with numpy broadcasting). Run with Debian's /usr/bin/python3."""
import time
import numpy as np

a = np.array([0, -0.24355, -0.2132, 0, 0, 0])
d = np.array([0.15185, 0, 0, 0.13105, 0.08535, 0.0921])
al = np.array([np.pi / 2, 0, 0, np.pi / 2, -np.pi / 2, 0])


def jacobian(q):
    T = np.eye(4)
    z = [np.array([0.0, 0, 1])]
    p = [np.zeros(3)]
    for i in range(6):
        c, s, ca, sa = np.cos(q[i]), np.sin(q[i]), np.cos(al[i]), np.sin(al[i])
        A = np.array([[c, -s * ca, s * sa, a[i] * c], [s, c * ca, -c * sa, a[i] * s], [0, sa, ca, d[i]], [0, 0, 0, 1]])
        T = T @ A
        z.append(T[:3, 2].copy())
        p.append(T[:3, 3].copy())
    J = np.zeros((6, 6))
    for i in range(6):
        J[:3, i] = np.cross(z[i], p[6] - p[i])
        J[3:, i] = z[i]
    return J


def grid(n):
    for k in range(n):
        i = k % 100000
        q = np.zeros(6)
        for j in range(5):
            q[j] = -3.0 + 0.6 * (i % 10)
            i //= 10
        yield q


if __name__ == "__main__":
    n = 20000  # a fifth of the grid keeps the run short; the rate is per configuration
    t0 = time.perf_counter()
    acc = 0.0
    for q in grid(n):
        acc += abs(np.linalg.det(jacobian(q)))
    dt = time.perf_counter() - t0
    print(f"numpy loop: {n / dt:.0f} configurations/s ({1e6 * dt / n:.1f} us each), checksum {acc:.6f}")
