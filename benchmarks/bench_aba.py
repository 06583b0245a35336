"""A prototype: Pinocchio's articulated-body algorithm for the truck's tree, in Numba.

Not used by roadlib. It is kept because it is the first step towards a time
loop that runs compiled from end to end (issue 13, point 1). Today each step
calls ``pin.aba`` from Python and then the compiled kernel. This ABA is
Featherstone's three passes (Rigid Body Dynamics Algorithms, 2008, table
7.1), with motion vectors ordered ``[linear; angular]`` as Pinocchio orders
them. It covers the joint types of :mod:`roadlib.truck.model`: revolute and
prismatic about a frame axis, and the spherical ZYX joint with its
``c_J = dS/dt qdot``.

``tests/test_aba_prototype.py`` holds it to ``pin.aba`` within 1e-12.
Run it for the comparison::

    .venv/bin/python benchmarks/bench_aba.py

Measured on the 2-core machine: 13.5 us a call (with the Numba dispatch of its
30 arguments), against 12.7 us for ``pin.aba``. It is no faster in itself.
Running the whole loop compiled would save only the Python and the dispatch
around each step.
"""
import time

import numpy as np
import pinocchio as pin
from numba import njit

from roadlib.truck import TruckParameters
from roadlib.truck.kinematics import Tree, _axis_rotation, _zyx_rotation
from roadlib.truck.simulate import _get_model, _linearised


def spatial_inertias(tree):
    """6x6 spatial inertia of each body at its joint origin, ordered [linear; angular]."""
    nj = len(tree.mass)
    out = np.zeros((nj, 6, 6))
    for i in range(nj):
        m, c, Ic = tree.mass[i], tree.lever[i], tree.inertia[i]
        cx = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
        out[i, :3, :3] = m * np.eye(3)
        out[i, :3, 3:] = -m * cx
        out[i, 3:, :3] = m * cx
        out[i, 3:, 3:] = Ic - m * cx @ cx
    return out



@njit(cache=True)
def _aba(kind, axis, parent, iq, rot, pos, I6, q, v, tau, gz, out, X, vel, cc, IA, pA, U3, Dinv3, uu, acc, Rj, A, B, C, Ia, M, S3, tmp6, XM):
    nj = kind.shape[0]
    for i in range(1, nj):
        p = parent[i]; j = iq[i]; k = kind[i]
        t0, t1, t2 = pos[i, 0], pos[i, 1], pos[i, 2]
        if k == 0:
            _axis_rotation(axis[i], q[j], Rj)
        elif k == 1:
            for r in range(3):
                for c in range(3):
                    Rj[r, c] = 1.0 if r == c else 0.0
            t0 += rot[i, 0, axis[i]] * q[j]; t1 += rot[i, 1, axis[i]] * q[j]; t2 += rot[i, 2, axis[i]] * q[j]
        else:
            _zyx_rotation(q[j], q[j + 1], q[j + 2], Rj, A, B, C)
        # R = rot Rj; X = [[RT, -RT tx], [0, RT]]
        for r in range(3):
            for c in range(3):
                Rrc = rot[i, r, 0] * Rj[0, c] + rot[i, r, 1] * Rj[1, c] + rot[i, r, 2] * Rj[2, c]
                X[i, c, r] = Rrc; X[i, 3 + c, 3 + r] = Rrc; X[i, 3 + c, r] = 0.0
        # -RT tx: row a of RT is column a of R; (RT tx)[a, b] = sum_r R[r, a] tx[r, b]
        for a in range(3):
            r0, r1, r2 = X[i, a, 0], X[i, a, 1], X[i, a, 2]
            X[i, a, 3] = -(r1 * t2 - r2 * t1)
            X[i, a, 4] = -(-r0 * t2 + r2 * t0)
            X[i, a, 5] = -(r0 * t1 - r1 * t0)
        # v = X v_p + vJ
        for r in range(6):
            s = 0.0
            for c in range(6):
                s += X[i, r, c] * vel[p, c]
            vel[i, r] = s
        vJ0 = vJ1 = vJ2 = vJ3 = vJ4 = vJ5 = 0.0
        cj3 = cj4 = cj5 = 0.0
        if k == 0:
            ai = 3 + axis[i]
            vel[i, ai] += v[j]
            if ai == 3: vJ3 = v[j]
            elif ai == 4: vJ4 = v[j]
            else: vJ5 = v[j]
        elif k == 1:
            ai = axis[i]
            vel[i, ai] += v[j]
            if ai == 0: vJ0 = v[j]
            elif ai == 1: vJ1 = v[j]
            else: vJ2 = v[j]
        else:
            s1, c1 = np.sin(q[j + 1]), np.cos(q[j + 1]); s2, c2 = np.sin(q[j + 2]), np.cos(q[j + 2])
            d0, d1, d2 = v[j], v[j + 1], v[j + 2]
            for r in range(6):
                for c in range(3):
                    S3[r, c] = 0.0
            S3[3, 0], S3[4, 0], S3[5, 0] = -s1, c1 * s2, c1 * c2
            S3[4, 1], S3[5, 1] = c2, -s2
            S3[3, 2] = 1.0
            vJ3 = -s1 * d0 + d2; vJ4 = c1 * s2 * d0 + c2 * d1; vJ5 = c1 * c2 * d0 - s2 * d1
            vel[i, 3] += vJ3; vel[i, 4] += vJ4; vel[i, 5] += vJ5
            cj3 = -c1 * d1 * d0
            cj4 = (-s1 * d1 * s2 + c1 * c2 * d2) * d0 - s2 * d2 * d1
            cj5 = (-s1 * d1 * c2 - c1 * s2 * d2) * d0 - c2 * d2 * d1
        l0, l1, l2, w0, w1, w2 = vel[i, 0], vel[i, 1], vel[i, 2], vel[i, 3], vel[i, 4], vel[i, 5]
        cc[i, 0] = w1 * vJ2 - w2 * vJ1 + l1 * vJ5 - l2 * vJ4
        cc[i, 1] = w2 * vJ0 - w0 * vJ2 + l2 * vJ3 - l0 * vJ5
        cc[i, 2] = w0 * vJ1 - w1 * vJ0 + l0 * vJ4 - l1 * vJ3
        cc[i, 3] = cj3 + w1 * vJ5 - w2 * vJ4
        cc[i, 4] = cj4 + w2 * vJ3 - w0 * vJ5
        cc[i, 5] = cj5 + w0 * vJ4 - w1 * vJ3
        for r in range(6):
            s = 0.0
            for c in range(6):
                IA[i, r, c] = I6[i, r, c]
                s += I6[i, r, c] * vel[i, c]
            tmp6[r] = s
        h0, h1, h2, n0, n1, n2 = tmp6[0], tmp6[1], tmp6[2], tmp6[3], tmp6[4], tmp6[5]
        pA[i, 0] = w1 * h2 - w2 * h1; pA[i, 1] = w2 * h0 - w0 * h2; pA[i, 2] = w0 * h1 - w1 * h0
        pA[i, 3] = w1 * n2 - w2 * n1 + l1 * h2 - l2 * h1
        pA[i, 4] = w2 * n0 - w0 * n2 + l2 * h0 - l0 * h2
        pA[i, 5] = w0 * n1 - w1 * n0 + l0 * h1 - l1 * h0
    for i in range(nj - 1, 0, -1):
        p = parent[i]; j = iq[i]; k = kind[i]
        if k != 2:
            ai = 3 + axis[i] if k == 0 else axis[i]
            D = IA[i, ai, ai]; di = 1.0 / D
            u = tau[j] - pA[i, ai]
            uu[i, 0] = u; Dinv3[i, 0, 0] = di
            for r in range(6):
                U3[i, r, 0] = IA[i, r, ai]
            for r in range(6):
                for c in range(6):
                    Ia[r, c] = IA[i, r, c] - IA[i, r, ai] * IA[i, ai, c] * di
            for r in range(6):
                s = pA[i, r] + U3[i, r, 0] * u * di
                for c in range(6):
                    s += Ia[r, c] * cc[i, c]
                tmp6[r] = s
        else:
            for r in range(6):
                for c in range(3):
                    s = 0.0
                    for e in range(6):
                        s += IA[i, r, e] * S3[e, c]
                    U3[i, r, c] = s
            for a in range(3):  # D = S^T U, in the 3x3 scratch M
                for b in range(3):
                    s = 0.0
                    for e in range(6):
                        s += S3[e, a] * U3[i, e, b]
                    M[a, b] = s
            Di = np.linalg.inv(M)  # (the one allocation: the spherical joint's 3x3 inverse)
            for a in range(3):
                s = tau[j + a]
                for e in range(6):
                    s -= S3[e, a] * pA[i, e]
                uu[i, a] = s
            for a in range(3):
                for b in range(3):
                    Dinv3[i, a, b] = Di[a, b]
            for r in range(6):
                for c in range(6):
                    s = 0.0
                    for a in range(3):
                        for b in range(3):
                            s += U3[i, r, a] * Di[a, b] * U3[i, c, b]
                    Ia[r, c] = IA[i, r, c] - s
            for r in range(6):
                s = pA[i, r]
                for c in range(6):
                    s += Ia[r, c] * cc[i, c]
                for a in range(3):
                    for b in range(3):
                        s += U3[i, r, a] * Di[a, b] * uu[i, b]
                tmp6[r] = s
        # parent += X^T Ia X, X^T pa
        for r in range(6):
            for c in range(6):
                s = 0.0
                for e in range(6):
                    s += Ia[r, e] * X[i, e, c]
                XM[r, c] = s
        for r in range(6):
            for c in range(6):
                s = 0.0
                for e in range(6):
                    s += X[i, e, r] * XM[e, c]
                IA[p, r, c] += s
            s = 0.0
            for e in range(6):
                s += X[i, e, r] * tmp6[e]
            pA[p, r] += s
    for r in range(6):
        acc[0, r] = 0.0
    acc[0, 2] = gz
    for i in range(1, nj):
        p = parent[i]; j = iq[i]; k = kind[i]
        for r in range(6):
            s = cc[i, r]
            for c in range(6):
                s += X[i, r, c] * acc[p, c]
            tmp6[r] = s
        if k != 2:
            ai = 3 + axis[i] if k == 0 else axis[i]
            s = uu[i, 0]
            for e in range(6):
                s -= U3[i, e, 0] * tmp6[e]
            qdd = Dinv3[i, 0, 0] * s
            out[j] = qdd
            for r in range(6):
                acc[i, r] = tmp6[r]
            acc[i, ai] += qdd
        else:
            for a in range(3):
                s = uu[i, a]
                for e in range(6):
                    s -= U3[i, e, a] * tmp6[e]
                M[0, a] = s
            for a in range(3):
                out[j + a] = Dinv3[i, a, 0] * M[0, 0] + Dinv3[i, a, 1] * M[0, 1] + Dinv3[i, a, 2] * M[0, 2]
            for r in range(6):
                acc[i, r] = tmp6[r] + S3[r, 0] * out[j] + S3[r, 1] * out[j + 1] + S3[r, 2] * out[j + 2]
    return 0


def workspace(nj):
    """The scratch arrays of :func:`_aba` for a tree of ``nj`` joints."""
    return (np.zeros((nj, 6, 6)), np.zeros((nj, 6)), np.zeros((nj, 6)), np.zeros((nj, 6, 6)), np.zeros((nj, 6)),
            np.zeros((nj, 6, 3)), np.zeros((nj, 3, 3)), np.zeros((nj, 3)), np.zeros((nj, 6)),
            np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((6, 6)),
            np.zeros((3, 3)), np.zeros((6, 3)), np.zeros(6), np.zeros((6, 6)))


def aba(tree, inertias, q, v, tau, gravity_z, out=None):
    """Joint accelerations of the tree (the arrays of ``pin.aba(model, data, q, v, tau)``).

    ``inertias``: :func:`spatial_inertias`; ``gravity_z``: the model's gravity, m/s^2 (negative: down).
    """
    out = np.zeros(len(q)) if out is None else out
    _aba(tree.kind, tree.axis, tree.parent, tree.iq, tree.rot, tree.pos, inertias, q, v, tau, -gravity_z, out,
         *workspace(len(tree.mass)))
    return out


def main():
    tm = _get_model(TruckParameters(), "point")
    ss, _ = _linearised(tm, 100.0)
    model, data = tm.model, tm.model.createData()
    tree = Tree(model)
    I6 = spatial_inertias(tree)
    work = workspace(len(tree.mass))
    rng = np.random.default_rng(3)
    out = np.zeros(tm.nv)
    g = -model.gravity.linear[2]
    worst = 0.0
    for trial in range(20):
        spread = 0.02 if trial < 10 else 0.5
        q = ss["q"] + spread * rng.standard_normal(tm.nv)
        v = ss["v"] + 5 * spread * rng.standard_normal(tm.nv)
        tau = 1000.0 * rng.standard_normal(tm.nv)
        ref = pin.aba(model, data, q, v, tau).copy()
        _aba(tree.kind, tree.axis, tree.parent, tree.iq, tree.rot, tree.pos, I6, q, v, tau, g, out, *work)
        worst = max(worst, np.abs(out - ref).max() / np.abs(ref).max())
    print(f"largest difference from pin.aba, relative to the largest acceleration: {worst:.2e}")
    q, v, tau = ss["q"].copy(), ss["v"].copy(), np.zeros(tm.nv)
    n = 20000
    args = (tree.kind, tree.axis, tree.parent, tree.iq, tree.rot, tree.pos, I6, q, v, tau, g, out) + work
    t0 = time.perf_counter()
    for _ in range(n):
        pin.aba(model, data, q, v, tau)
    t1 = time.perf_counter()
    for _ in range(n):
        _aba(*args)
    t2 = time.perf_counter()
    print(f"pin.aba {1e6 * (t1 - t0) / n:.1f} us a call; prototype (with its Numba dispatch "
          f"of {len(args)} arguments) {1e6 * (t2 - t1) / n:.1f} us")


if __name__ == "__main__":
    main()
