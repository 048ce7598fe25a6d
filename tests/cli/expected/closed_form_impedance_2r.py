#!/usr/bin/env python3
"""Reference values for tests/cli/expected/impedance-two-link.json, in pure Python (no hs-tool).

Planar 2R of tests/cli/data/two-link.json (uniform rods m = 2, 1.5 kg, l = 0.8, 0.6 m) at q = (30, 60) deg:
M(q) by Spong's closed form, J by hand, Lambda = (J M^-1 J^T)^-1; seed 002 footnote 2 with K = 500 I,
zeta = 0.7: the generalized eigenproblem K v = k0 Lambda v, Q = V^-1, D = 2 Q^T diag(zeta sqrt(k0)) Q;
then the linear loop Lambda x'' + D x' + K x = 0 from x(0) = -(1 mm, 0) by RK4 for the 63 % time.
"""
import math

m1, l1, m2, l2 = 2.0, 0.8, 1.5, 0.6
c1, c2, I1, I2 = l1 / 2, l2 / 2, m1 * l1 * l1 / 12, m2 * l2 * l2 / 12
q1, q2 = math.radians(30), math.radians(60)
M = [[m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2 * l1 * c2 * math.cos(q2)) + I1 + I2, m2 * (c2 * c2 + l1 * c2 * math.cos(q2)) + I2],
     [0, m2 * c2 * c2 + I2]]
M[1][0] = M[0][1]
J = [[-l1 * math.sin(q1) - l2 * math.sin(q1 + q2), -l2 * math.sin(q1 + q2)], [l1 * math.cos(q1) + l2 * math.cos(q1 + q2), l2 * math.cos(q1 + q2)]]


def mul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(2)) for j in range(2)] for i in range(2)]


def T(A):
    return [[A[j][i] for j in range(2)] for i in range(2)]


def inv(A):
    d = A[0][0] * A[1][1] - A[0][1] * A[1][0]
    return [[A[1][1] / d, -A[0][1] / d], [-A[1][0] / d, A[0][0] / d]]


L = inv(mul(mul(J, inv(M)), T(J)))
k, zeta = 500.0, 0.7
# K = k I: K v = k0 L v  <=>  L^-1 v = (k0 / k) v; with L = C C^T (Cholesky) the Lambda-orthonormal modes
# are V = C^-T U (U the eigenvectors of C^-1 K C^-T = k C^-1 C^-T)
a = math.sqrt(L[0][0]); b = L[1][0] / a; c = math.sqrt(L[1][1] - b * b)
Ci = inv([[a, 0], [b, c]])
S = [[k * x for x in row] for row in mul(Ci, T(Ci))]
tr, det = S[0][0] + S[1][1], S[0][0] * S[1][1] - S[0][1] * S[1][0]
ev = [tr / 2 - math.sqrt(tr * tr / 4 - det), tr / 2 + math.sqrt(tr * tr / 4 - det)]
U = []
for e in ev:
    v = [S[0][1], e - S[0][0]] if abs(S[0][1]) > 1e-14 else ([1, 0] if abs(S[0][0] - e) < 1e-9 else [0, 1])
    n = math.hypot(*v)
    U.append([v[0] / n, v[1] / n])
U = T(U)
V = mul(T(Ci), U)
Q = inv(V)
W = [[2 * zeta * math.sqrt(ev[0]), 0], [0, 2 * zeta * math.sqrt(ev[1])]]
D = mul(mul(T(Q), W), Q)
Li = inv(L)


def f(s):
    x, v = s[:2], s[2:]
    r = [k * x[i] + sum(D[i][j] * v[j] for j in range(2)) for i in range(2)]
    acc = [-sum(Li[i][j] * r[j] for j in range(2)) for i in range(2)]
    return v + acc


s, h, t, prev, t63 = [-0.001, 0.0, 0.0, 0.0], 1e-5, 0.0, 0.0, None
while t < 1.0:
    k1 = f(s); k2 = f([s[i] + h / 2 * k1[i] for i in range(4)]); k3 = f([s[i] + h / 2 * k2[i] for i in range(4)]); k4 = f([s[i] + h * k3[i] for i in range(4)])
    s = [s[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) for i in range(4)]
    t += h
    p = 1 + s[0] / 0.001
    if t63 is None and p >= 1 - math.exp(-1):
        t63 = t - h + (1 - math.exp(-1) - prev) / (p - prev) * h
    prev = p
print("Lambda", L)
print("D", D)
print("omega", [math.sqrt(e) for e in ev])
print("t63", t63)
