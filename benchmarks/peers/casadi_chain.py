"""The benchmark chain's mass matrix (CRBA) and nonlinear effects (RNEA) over casadi.SX, generated as C.

Usage: python casadi_chain.py N OUTDIR

Spatial algebra in Featherstone's style, in body coordinates: a motion vector is (angular, linear), a force
vector (moment, force). A joint transform is kept as the pair (R, p): R = parent_R_child (the rotation of the
child frame in the parent frame) and p = the child frame's origin in parent coordinates, so that
  X  (parent -> child, motion):  (w, v) -> (R^T w, R^T (v - p x w))
  X^T (child -> parent, force):  (n, f) -> (R n + p x (R f), R f).
A rigid-body (or composite) inertia about a frame's origin is kept as (m, h = m c, I_o), I_o the rotational
inertia about that origin, so that  I (w, v) = (I_o w + h x v, m v - h x w).

Writes OUTDIR/casadi_chainN.c (casadi.CodeGenerator) and OUTDIR/casadi_chainN.json with the timings, the
operation count of the SX algorithm and the values of M and nle = C(q, qd) qd + g(q) at the test state.
"""

import json
import os
import sys
import time

import casadi as ca

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import chain  # noqa: E402
from opcount import casadi_ops  # noqa: E402


# 3-vectors and 3x3 matrices as Python lists of SX scalars (or floats); SX folds the zeros and ones away.
def add(a, b):
    return [x + y for x, y in zip(a, b)]


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def scale(s, a):
    return [s * x for x in a]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def matvec(m, v):
    return [dot(row, v) for row in m]


def tmatvec(m, v):
    return [m[0][j] * v[0] + m[1][j] * v[1] + m[2][j] * v[2] for j in range(3)]


def rot(axis, c, s):
    """parent_R_child for a rotation by an angle with cosine c and sine s about the axis."""
    if axis == "z":
        return [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    return [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]


def unit(axis):
    return [0.0, 0.0, 1.0] if axis == "z" else [1.0, 0.0, 0.0]


# Spatial operations.
def x_motion(R, p, mv):
    w, v = mv
    return (tmatvec(R, w), tmatvec(R, sub(v, cross(p, w))))


def xt_force(R, p, fv):
    n, f = fv
    rf = matvec(R, f)
    return (add(matvec(R, n), cross(p, rf)), rf)


def cross_motion(a, b):
    """a x b for motion vectors."""
    w, v = a
    return (cross(w, b[0]), add(cross(w, b[1]), cross(v, b[0])))


def cross_force(a, f):
    """a x* f for a motion vector a and a force vector f."""
    w, v = a
    return (add(cross(w, f[0]), cross(v, f[1])), cross(w, f[1]))


def inertia_apply(inr, mv):
    m, h, Io = inr
    w, v = mv
    return (add(matvec(Io, w), cross(h, v)), sub(scale(m, v), cross(h, w)))


def inertia_add(a, b):
    return (a[0] + b[0], add(a[1], b[1]), [add(ra, rb) for ra, rb in zip(a[2], b[2])])


def inertia_to_parent(R, p, inr):
    """An inertia about the child origin in child coordinates, re-expressed about the parent origin in parent
    coordinates (the spatial X^T I X)."""
    m, h, Io = inr
    hr = matvec(R, h)
    # R Io R^T
    RI = [matvec(Io, row) for row in R]  # rows of R Io (Io is symmetric)
    IR = [[dot(RI[i], R[j]) for j in range(3)] for i in range(3)]
    # Shift of origin by -p: I += (2 h.p + m p.p) 1 - (h p^T + p h^T + m p p^T)
    hp = dot(hr, p)
    pp = dot(p, p)
    out = [[IR[i][j] - (hr[i] * p[j] + p[i] * hr[j] + m * p[i] * p[j]) for j in range(3)] for i in range(3)]
    for i in range(3):
        out[i][i] = out[i][i] + 2 * hp + m * pp
    return (m, add(hr, scale(m, p)), out)


def body_inertia(i):
    m, l, ixx, iyy, izz = chain.params(i)
    c = [0.0, -l, 0.0]
    h = scale(m, c)
    cc = dot(c, c)
    Io = [[m * ((cc if r == k else 0.0) - c[r] * c[k]) for k in range(3)] for r in range(3)]
    Io[0][0] += ixx
    Io[1][1] += iyy
    Io[2][2] += izz
    return (m, h, Io)


def build(n):
    q = ca.SX.sym("q", n)
    qd = ca.SX.sym("qd", n)
    axes = [chain.axis(i) for i in range(1, n + 1)]
    # Joint transforms: joint 1 at the world origin; joint i+1 at (0, -2 l_i, 0) in body i.
    Rs, ps = [], []
    for i in range(1, n + 1):
        Rs.append(rot(axes[i - 1], ca.cos(q[i - 1]), ca.sin(q[i - 1])))
        ps.append([0.0, 0.0, 0.0] if i == 1 else [0.0, -2.0 * chain.params(i - 1)[1], 0.0])
    inertias = [body_inertia(i) for i in range(1, n + 1)]
    S = [(unit(a), [0.0, 0.0, 0.0]) for a in axes]

    # RNEA with qdd = 0: nle = C(q, qd) qd + g(q). The base accelerates at -gravity = (0, +g, 0).
    v_prev = ([0.0] * 3, [0.0] * 3)
    a_prev = ([0.0] * 3, [0.0, chain.G, 0.0])
    fs = []
    for k in range(n):
        vJ = (scale(qd[k], S[k][0]), [0.0] * 3)
        xv = x_motion(Rs[k], ps[k], v_prev)
        v = (add(xv[0], vJ[0]), add(xv[1], vJ[1]))
        xa = x_motion(Rs[k], ps[k], a_prev)
        ca_ = cross_motion(v, vJ)
        a = (add(xa[0], ca_[0]), add(xa[1], ca_[1]))
        Iv = inertia_apply(inertias[k], v)
        Ia = inertia_apply(inertias[k], a)
        vf = cross_force(v, Iv)
        fs.append((add(Ia[0], vf[0]), add(Ia[1], vf[1])))
        v_prev, a_prev = v, a
    nle = [None] * n
    for k in reversed(range(n)):
        nle[k] = dot(S[k][0], fs[k][0])
        if k > 0:
            fp = xt_force(Rs[k], ps[k], fs[k])
            fs[k - 1] = (add(fs[k - 1][0], fp[0]), add(fs[k - 1][1], fp[1]))

    # CRBA: composite inertias from the tip, then the columns of M by propagating F = Ic S up the chain.
    comp = list(inertias)
    for k in reversed(range(1, n)):
        comp[k - 1] = inertia_add(comp[k - 1], inertia_to_parent(Rs[k], ps[k], comp[k]))
    M = [[None] * n for _ in range(n)]
    for k in range(n):
        F = inertia_apply(comp[k], S[k])
        M[k][k] = dot(S[k][0], F[0])
        j = k
        while j > 0:
            F = xt_force(Rs[j], ps[j], F)
            j -= 1
            M[j][k] = M[k][j] = dot(S[j][0], F[0])

    Msx = ca.SX(n, n)
    for r in range(n):
        for c in range(n):
            Msx[r, c] = M[r][c]
    nlesx = ca.SX(n, 1)
    for r in range(n):
        nlesx[r] = nle[r]
    f = ca.Function(f"casadi_chain{n}", [q, qd], [ca.densify(Msx), ca.densify(nlesx)], ["q", "qd"], ["M", "nle"],
                    {"cse": True})
    return f


def main():
    n = int(sys.argv[1])
    out = sys.argv[2]
    t0 = time.perf_counter()
    f = build(n)
    graph_s = time.perf_counter() - t0
    name = f"casadi_chain{n}"
    t0 = time.perf_counter()
    cg = ca.CodeGenerator(name + ".c", {"with_header": False})
    cg.add(f)
    cg.generate(out + os.sep)
    codegen_s = time.perf_counter() - t0
    ops = casadi_ops(f)
    qv, qdv = chain.test_state(n)
    Mv, nlev = f(qv, qdv)
    Mv = Mv.full()
    result = {
        "n": n,
        "casadi_version": ca.__version__,
        "graph_s": graph_s,
        "codegen_s": codegen_s,
        "ops": ops,
        "M": [[float(Mv[r, c]) for c in range(n)] for r in range(n)],
        "nle": [float(x) for x in nlev.full().ravel()],
    }
    with open(os.path.join(out, name + ".json"), "w") as fh:
        json.dump(result, fh, indent=1)
    print(f"{name}: graph {graph_s:.3f} s, codegen {codegen_s:.3f} s, {ops['total']} ops")


main()
