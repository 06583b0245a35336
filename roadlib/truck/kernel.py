"""The truck's time loop, compiled with Numba.

:func:`roadlib.truck.simulate` spends each 1 ms step in two places: the
articulated-body algorithm of the 45-DoF tree and everything around it: the
tyre, drag, spring, damper and end-stop forces, the tread and ring updates,
the leapfrog, the controllers. Written with numpy on 22-element arrays that
second part costs about 100 us a step in call overhead alone. :func:`advance`
does all of it with the same arithmetic, in the same order, as the numpy
reference (``_Forces.evaluate`` and ``ring_forces``, kept for the steady
state, the tyre rig and the tests that hold this kernel to them).

:func:`run_steps` runs a whole block of steps in one call, with the ABA
compiled too (:mod:`roadlib.truck.articulated`, held to ``pin.aba``), and
screens the run's checks every 25 steps (:func:`flagged`); it hands control
back early only where a check has to act, or near the run's end::

    status = forces(...)                          # forces of step 0
    while k < n:
        k, status = run_steps(k, stop, ...)       # per step: a = ABA(q, ve, Q); advance(k, a, ...)
        ...                                       # the checks of step k (Python), which say what happened

The numpy engine keeps calling ``pin.aba`` from Python, one step at a time.

Arrays are updated in place. Scalars travel in ``par`` (float) and ``ipar``
(int), indexed by the constants below; per-tyre work rows in ``tw`` (see
``TW_*``); the controller state in ``ctl`` (``CTL_*``).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .articulated import aba

# par: float scalars
DT, HDT, K_T, C_T, R_OFF, KX, KY, MU, CR, R, DRAG, CAB_SHARE, F_PAR, RATE_X, RATE_Y, V, KI, KP, P_MAX, \
    WB, L_LOOK, MAX_STEER, X0, INV_DX, KSX, CSX, KSZ, CSZ, KST, CST, KRES, CRES, KXS, M_RING, J_RING, \
    GRAVITY, SEAT_STOP_K, STOP_SLOPE, INV_SIGX = range(39)
N_PAR = 39
# ipar: integers
I_N, I_DRAG, I_HUB0, I_IY, I_IYAW, I_RING, I_DRIVE, I_NTAB, I_NHUBS, I_KEEP_RING = range(10)
I_COL0 = 10  # ipar[I_COL0 + m]: first bundle column of matrix m, m = 0 ... N_MAT (one past the last)
N_IPAR = I_COL0 + 9
# sparse: matrices in the column bundle (columns of matrix m are sp_ptr[ipar[I_COL0 + m]:...])
M_G, M_GT, M_GPOS, M_K, M_C, M_BSTOP, M_GWHEEL, M_BSTOP_T = range(8)
N_MAT = 8
# tw: per-tyre work rows
TW_FZ, TW_DELTA, TW_SLOPE, TW_PSI, TW_SLIP, TW_AX, TW_AZ, TW_AOM, TW_VX, TW_VZ, TW_OM, TW_RES, TW_MRR, TW_Z = range(14)
N_TW = 14
# scr: scratch rows for the step's intermediate vectors (N_SCR rows, as long as the longest)
N_SCR = 9
# tyre_h: per recorded step, the rows of tw the result reads (compression, road slope, contact z)
TYRE_ROWS = (TW_DELTA, TW_SLOPE, TW_Z)
# ctl: controller state and step summary
CTL_INTEG, CTL_HUB, CTL_STEER, CTL_DMAX, CTL_DARG = range(5)
N_CTL = 5


def sparse_bundle(matrices):
    """Pack dense matrices into one column-compressed bundle ``(data, indices, indptr)`` and their first columns.

    The nonzeros of each column keep their row order. :func:`_matvec` adds a
    column at a time into the product, so every row receives the same terms
    in the same (column) order as the dense row-by-row loop (the zeros it
    skips add exact zeros), while the rows' sums are independent of each
    other instead of one chain of additions a row (the four large products
    of a step: 5.1 -> 2.8 us).
    """
    data, indices, indptr, first = [], [], [0], [0]
    for A in matrices:
        for col in np.asarray(A, float).T:
            nz = np.flatnonzero(col)
            data.append(col[nz])
            indices.append(nz)
            indptr.append(indptr[-1] + nz.size)
        first.append(len(indptr) - 1)
    return (np.concatenate(data), np.concatenate(indices).astype(np.intp), np.asarray(indptr, np.intp),
            np.asarray(first, np.intp))


@njit(cache=True)
def _matvec(m, sp_data, sp_idx, sp_ptr, ipar, x, out):
    """out = A_m x for matrix m of the sparse bundle (``out`` has exactly A_m's rows)."""
    c0 = ipar[I_COL0 + m]
    for r in range(out.shape[0]):
        out[r] = 0.0
    for c in range(ipar[I_COL0 + m + 1] - c0):
        xc = x[c]
        for p in range(sp_ptr[c0 + c], sp_ptr[c0 + c + 1]):
            out[sp_idx[p]] += sp_data[p] * xc


@njit(cache=True)
def _sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@njit(cache=True)
def forces(q, ve, Q, ux, uy, ring, ctl, F, gv, tw, scr, par, ipar, drive_hubs, track_offset, front,
           sp_data, sp_idx, sp_ptr, p0, q_op, b_eff, d_stop, gap, stop_d, stop_f, stop_c, road3):
    """Generalised forces ``Q`` at (q, ve) and the contact quantities in ``tw``.

    Returns 0, or 1 when a tyre reads outside the road table (nothing is then
    meaningful). ``ring`` rows 0-5 are the ring states (displacements of t_k,
    leapfrog velocities of t_k - dt/2), rows 6-8 the ring accelerations of the
    step before; the ring velocities of t_k go to ``tw[TW_VX:TW_OM + 1]``.
    """
    n = ipar[I_N]
    nv = q.shape[0]
    ring_on = ipar[I_RING] == 1
    dq = scr[0, :nv]  # (scratch rows: no allocation a step)
    for j in range(nv):
        dq[j] = q[j] - q_op[j]
    pos = scr[1, :3 * n]
    _matvec(M_GPOS, sp_data, sp_idx, sp_ptr, ipar, dq, pos)
    for i in range(3 * n):
        pos[i] += p0[i]
    _matvec(M_G, sp_data, sp_idx, sp_ptr, ipar, ve, gv)
    x0 = par[X0]
    inv_dx = par[INV_DX]
    ntab = ipar[I_NTAB]
    steer = ctl[CTL_STEER]
    R_ = par[R]
    for i in range(n):
        psi = pos[2 * n + i] + front[i] * steer
        tw[TW_PSI, i] = psi
        fy_t = par[KY] * uy[i]
        if ring_on:
            hdt = par[HDT]
            r_vx = ring[3, i] + hdt * ring[6, i]
            r_vz = ring[4, i] + hdt * ring[7, i]
            r_om = ring[5, i] + hdt * ring[8, i]
            tw[TW_VX, i] = r_vx
            tw[TW_VZ, i] = r_vz
            tw[TW_OM, i] = r_om
            # quadratic B-spline of the enveloped road (tyre.smooth_lookup)
            fpos = (pos[i] + ring[0, i] - x0) * inv_dx + 0.5
            if not (0.0 <= fpos < ntab - 1):
                return 1
            ii = int(fpos)
            t = fpos - ii
            j = ii + track_offset[i]
            b = road3[1, j]
            c = road3[2, j]
            h = road3[0, j] + t * (b + t * c)
            s = (b + 2.0 * c * t) * inv_dx
            # ring_forces
            wvx = gv[i]
            wvz = gv[3 * n + i]
            wom = gv[4 * n + i]
            fsx = -par[KSX] * ring[0, i] - par[CSX] * (r_vx - wvx)
            fsz = -par[KSZ] * ring[1, i] - par[CSZ] * (r_vz - wvz)
            tsw = -par[KST] * ring[2, i] - par[CST] * (r_om - wom)
            d = h - (pos[n + i] + ring[1, i]) + par[R_OFF]
            rate = s * r_vx - r_vz
            fc = 0.0
            if d > 0.0:
                fc = max(par[KRES] * d + par[CRES] * rate, 0.0)
            fxs = par[KXS] * ux[i]
            m_rr = par[CR] * fc * R_ * _sign(r_om)
            tw[TW_AX, i] = (fsx + fxs - s * fc) / par[M_RING]
            tw[TW_AZ, i] = (fsz + fc) / par[M_RING]
            tw[TW_AOM, i] = (tsw - R_ * fxs - m_rr) / par[J_RING]
            tw[TW_SLIP, i] = r_vx - R_ * r_om
            tw[TW_RES, i] = d
            tw[TW_MRR, i] = m_rr
            tw[TW_FZ, i] = fc
            tw[TW_SLOPE, i] = s
            tw[TW_DELTA, i] = h - pos[n + i] + par[R_OFF]
            tw[TW_Z, i] = pos[n + i]
            F[i] = -fsx - fy_t * psi
            F[n + i] = 0.0
            F[2 * n + i] = fy_t + (fxs - s * fc) * psi
            F[3 * n + i] = -fsz - par[M_RING] * par[GRAVITY]
            F[4 * n + i] = -tsw
        else:
            # linear interpolation of the moving-average road (RoadTable.lookup)
            fpos = (pos[i] - x0) * inv_dx
            if not (0.0 <= fpos < ntab - 1):
                return 1
            ii = int(fpos)
            w = fpos - ii
            j = ii + track_offset[i]
            h = road3[0, j] + w * road3[1, j]
            s = road3[2, j]
            delta = h - pos[n + i] + par[R_OFF]
            fz = 0.0
            if delta > 0.0:
                fz = max(par[K_T] * delta + par[C_T] * (s * gv[i] - gv[3 * n + i]), 0.0)
            tw[TW_FZ, i] = fz
            tw[TW_DELTA, i] = delta
            tw[TW_Z, i] = pos[n + i]
            tw[TW_SLOPE, i] = s
            fxs = par[KX] * ux[i]
            fx_t = -s * fz
            F[i] = fx_t - fy_t * psi
            F[n + i] = fxs
            F[2 * n + i] = fy_t + (fx_t + fxs) * psi
            F[3 * n + i] = fz
            F[4 * n + i] = -par[CR] * R_ * fz * _sign(gv[4 * n + i])
    # drag and parasitic rows; springs, dampers, end stops (_Forces._finish)
    idr = ipar[I_DRAG]
    v0 = ve[0]
    drag = par[DRAG] * v0 * abs(v0)
    F[idr] = -par[CAB_SHARE] * drag
    F[idr + 1] = -(1.0 - par[CAB_SHARE]) * drag
    for i in range(idr + 2, F.shape[0]):
        F[i] = -par[F_PAR] * _sign(gv[i])
    kq = scr[2, :nv]
    cv = scr[3, :nv]
    _matvec(M_GT, sp_data, sp_idx, sp_ptr, ipar, F, Q)
    _matvec(M_K, sp_data, sp_idx, sp_ptr, ipar, q, kq)
    _matvec(M_C, sp_data, sp_idx, sp_ptr, ipar, ve, cv)
    for j in range(nv):
        Q[j] = Q[j] + b_eff[j] - kq[j] - cv[j]
    for h_ in drive_hubs:
        Q[h_] += ctl[CTL_HUB]
    ns = d_stop.shape[0]
    d = scr[4, :ns]
    _matvec(M_BSTOP, sp_data, sp_idx, sp_ptr, ipar, q, d)
    engaged = False
    for r in range(ns):
        d[r] -= d_stop[r]
        if abs(d[r]) - gap[r] > 0.0:
            engaged = True
    if engaged:
        rate = scr[5, :ns]
        _matvec(M_BSTOP, sp_data, sp_idx, sp_ptr, ipar, ve, rate)
        last = stop_d.shape[0] - 1
        for r in range(ns):
            excess = max(abs(d[r]) - gap[r], 0.0)
            if excess > 0.0:
                sg = _sign(d[r])
                if r < 12:
                    elastic = np.interp(excess, stop_d, stop_f) + max(excess - stop_d[last], 0.0) * par[STOP_SLOPE]
                else:
                    elastic = par[SEAT_STOP_K] * excess
                force = max(elastic + stop_c[r] * sg * rate[r], 0.0)
                row = ipar[I_COL0 + M_BSTOP_T] + r  # (row r of B_stop: column r of its transpose)
                for p in range(sp_ptr[row], sp_ptr[row + 1]):
                    Q[sp_idx[p]] -= sp_data[p] * (sg * force)
    return 0


@njit(cache=True)
def ring_terms(a, v, ux, ring, gv, tw, scr, par, ipar, sp_data, sp_idx, sp_ptr, out):
    """The ring tyres' energies and powers at step k, as ``simulate._ring_terms`` books them.

    ``out``: ring kinetic energy (leapfrog velocities), elastic energy of
    sidewalls and residual springs, power of their dampers, of the rolling
    moments and of the tread slip (forces of t_k times mid-step velocities),
    sum of u_z, sum of m v_x (velocities of t_k). Called before the step's
    update: ``v`` and ``ring[3:6]`` are the leapfrog velocities of t_k - dt/2,
    ``a`` and ``tw[TW_AX:TW_AOM + 1]`` the accelerations of t_k.
    """
    n = ipar[I_N]
    hdt = par[HDT]
    nv = v.shape[0]
    v_mid = scr[6, :nv]
    for j in range(nv):
        v_mid[j] = v[j] + hdt * a[j]
    gm = scr[7, :3 * n]
    _matvec(M_GWHEEL, sp_data, sp_idx, sp_ptr, ipar, v_mid, gm)
    m, J = par[M_RING], par[J_RING]
    ke = el = damp = roll = slip = uz = mvx = 0.0
    for i in range(n):
        vx, vz, om = ring[3, i], ring[4, i], ring[5, i]
        mx = vx + hdt * tw[TW_AX, i]
        mz = vz + hdt * tw[TW_AZ, i]
        mom = om + hdt * tw[TW_AOM, i]
        d = tw[TW_RES, i]
        res = max(d, 0.0)
        ke += 0.5 * (m * (vx * vx + vz * vz) + J * om * om)
        el += 0.5 * (par[KSX] * ring[0, i] ** 2 + par[KSZ] * ring[1, i] ** 2 + par[KST] * ring[2, i] ** 2
                     + par[KRES] * res * res)
        p = (par[CSX] * (tw[TW_VX, i] - gv[i]) * (mx - gm[i])
             + par[CSZ] * (tw[TW_VZ, i] - gv[3 * n + i]) * (mz - gm[n + i])
             + par[CST] * (tw[TW_OM, i] - gv[4 * n + i]) * (mom - gm[2 * n + i]))
        if d > 0.0:
            p += (tw[TW_FZ, i] - par[KRES] * d) * (tw[TW_SLOPE, i] * mx - mz)
        damp += p
        roll += tw[TW_MRR, i] * mom
        slip += abs(tw[TW_VX, i]) * par[KX] * par[INV_SIGX] * ux[i] * ux[i]
        uz += ring[1, i]
        mvx += m * tw[TW_VX, i]
    out[0], out[1], out[2], out[3], out[4], out[5], out[6] = ke, el, damp, roll, slip, uz, mvx


@njit(cache=True)
def advance(k, every, a, q, v, ve, a_prev, Q, ux, uy, ring, ctl, air_t, F, gv, tw, scr,
            q_h, v_h, a_h, ap_h, fz_h, ux_h, uy_h, ctrl_h, clip_h, ring_h, ring_terms_h, gv_h, tyre_h,
            par, ipar, drive_hubs, track_offset, front, sp_data, sp_idx, sp_ptr, A_axle,
            p0, q_op, b_eff, d_stop, gap, stop_d, stop_f, stop_c, road3, last):
    """Record step ``k`` (accelerations ``a`` of the tree at step k), advance to k + 1.

    Unless ``last``, ends with the forces of step k + 1 (:func:`forces`, whose
    status it returns). ``ctl[CTL_DMAX]`` keeps step k's largest tyre
    compression (and its tyre, ``CTL_DARG``) for the
    caller's checks. ``gv_h`` gets each recorded step's force-row velocities
    ``G ve``, ``tyre_h`` its ``tw`` rows :data:`TYRE_ROWS`. With the ring tyre, ``ring_terms_h`` gets the ring's
    energy terms of each recorded step (:func:`ring_terms`); ``ring_h`` its
    states, if ``ipar[I_KEEP_RING]``.
    """
    n = ipar[I_N]
    nv = q.shape[0]
    ring_on = ipar[I_RING] == 1
    dt = par[DT]
    kr = k // every
    if k % every == 0:
        for j in range(nv):
            q_h[kr, j] = q[j]
            v_h[kr, j] = ve[j]
            a_h[kr, j] = a[j]
            ap_h[kr, j] = a_prev[j]
        for i in range(n):
            fz_h[kr, i] = tw[TW_FZ, i]
            ux_h[kr, i] = ux[i]
            uy_h[kr, i] = uy[i]
        ctrl_h[kr, 0] = ctl[CTL_HUB] * ipar[I_NHUBS]
        ctrl_h[kr, 1] = ctl[CTL_STEER]
        for r in range(gv.shape[0]):  # the force rows' velocities and the tyres' rows, for the result
            gv_h[kr, r] = gv[r]
        for r in range(3):
            for i in range(n):
                tyre_h[kr, r, i] = tw[TYRE_ROWS[r], i]
        if ring_on:
            if ipar[I_KEEP_RING] == 1:
                for r in range(9):
                    for i in range(n):
                        ring_h[kr, r, i] = ring[r, i]
            ring_terms(a, v, ux, ring, gv, tw, scr, par, ipar, sp_data, sp_idx, sp_ptr, ring_terms_h[kr])
    # tread deflections: slip velocities in the wheel plane, relaxation, friction limit
    kx, ky, mu = par[KX], par[KY], par[MU]
    clip = 0.0
    dmax = -np.inf
    for i in range(n):
        vxabs = abs(gv[i])
        if ring_on:  # the longitudinal tread sits on the ring
            ux[i] = ux[i] + (dt * -tw[TW_SLIP, i] - par[RATE_X] * abs(tw[TW_VX, i]) * ux[i])
        else:
            ux[i] = ux[i] + (dt * -gv[n + i] - par[RATE_X] * vxabs * ux[i])
        uy[i] = uy[i] + (dt * (tw[TW_PSI, i] * gv[i] - gv[2 * n + i]) - par[RATE_Y] * vxabs * uy[i])
        fxs = kx * ux[i]
        fys = ky * uy[i]
        fmag2 = fxs * fxs + fys * fys
        lim = mu * tw[TW_FZ, i]
        if fmag2 > lim * lim:
            scale = lim / np.sqrt(fmag2)
            e_old = 0.5 * (kx * ux[i] * ux[i] + ky * uy[i] * uy[i])
            ux[i] = ux[i] * scale
            uy[i] = uy[i] * scale
            clip += e_old - 0.5 * (kx * ux[i] * ux[i] + ky * uy[i] * uy[i])
        if tw[TW_DELTA, i] > dmax:
            dmax = tw[TW_DELTA, i]
            ctl[CTL_DARG] = i
    clip_h[kr] += clip
    ctl[CTL_DMAX] = dmax
    # leapfrog
    for j in range(nv):
        a_prev[j] = a[j]
        v[j] = v[j] + dt * a[j]
        q[j] = q[j] + dt * v[j]
    if ring_on:  # the rings, on the same half steps
        gw = scr[8, :3 * n]
        _matvec(M_GWHEEL, sp_data, sp_idx, sp_ptr, ipar, v, gw)
        for i in range(n):
            for r in range(3):
                ring[6 + r, i] = tw[TW_AX + r, i]
                ring[3 + r, i] += dt * ring[6 + r, i]
                ring[r, i] += dt * (ring[3 + r, i] - gw[r * n + i])
    # cruise control and steering
    vf = v[0]
    if ipar[I_DRIVE] == 1:
        err = par[V] - vf
        integ = ctl[CTL_INTEG] + par[KI] * err * dt
        f_cmd = integ + par[KP] * err
        f_lim = par[P_MAX] / max(v[ipar[I_HUB0]] * par[R], 1e-3)
        if f_cmd > f_lim:
            f_cmd = f_lim
            integ = min(integ, f_lim)
        elif f_cmd < 0.0:
            f_cmd = 0.0
            integ = max(integ, 0.0)
        ctl[CTL_INTEG] = integ
        ctl[CTL_HUB] = f_cmd * par[R] / ipar[I_NHUBS]
    wb, L = par[WB], par[L_LOOK]
    steer = 2.0 * wb * (-q[ipar[I_IY]] / L - q[ipar[I_IYAW]]) / L
    ctl[CTL_STEER] = min(max(steer, -par[MAX_STEER]), par[MAX_STEER])
    for ax in range(A_axle.shape[0]):
        load = 0.0
        for i in range(n):
            load += A_axle[ax, i] * tw[TW_FZ, i]
        air_t[ax] = (air_t[ax] + dt) if load <= 0.0 else 0.0
    if last:
        return 0
    hdt = par[HDT]
    for j in range(nv):
        ve[j] = v[j] + hdt * a_prev[j]
    return forces(q, ve, Q, ux, uy, ring, ctl, F, gv, tw, scr, par, ipar, drive_hubs, track_offset, front,
                  sp_data, sp_idx, sp_ptr, p0, q_op, b_eff, d_stop, gap, stop_d, stop_f, stop_c, road3)


@njit(cache=True)
def flagged(q, v, ctl, air_t, vib_pos, q_ref, vib, lim):
    """Whether any of the run's checks (:func:`roadlib.truck.simulate`'s, every 25 steps) would act now.

    The same conditions as the checks: a non-finite state; a vibrating
    coordinate more than 0.5 from its steady state or faster than 20; a tyre
    compressed beyond ``lim[0]``; an axle off the ground longer than
    ``lim[1]``; the frame's x outside ``(lim[2], lim[3])`` (``lim[4]`` its
    coordinate); the speed ``v[0]`` below ``lim[5]`` (half the cruise speed,
    or -inf) or ``lim[6]`` (the stop speed, or -inf). Python then runs the
    checks themselves, which say what happened.
    """
    for j in range(q.shape[0]):
        if not (np.isfinite(q[j]) and np.isfinite(v[j])):
            return True
    for m in range(vib_pos.shape[0]):
        if abs(q[vib_pos[m]] - q_ref[m]) > 0.5:
            return True
    for m in range(vib.shape[0]):
        if abs(v[vib[m]]) > 20.0:
            return True
    if ctl[CTL_DMAX] > lim[0]:
        return True
    for a in range(air_t.shape[0]):
        if air_t[a] > lim[1]:
            return True
    x = q[int(lim[4])]
    if not lim[2] < x < lim[3]:
        return True
    return v[0] < lim[5] or v[0] < lim[6]


@njit(cache=True)
def run_steps(k, stop, k0, n_max, hand_back, vib_pos, q_ref, vib, lim,
              joints, placement, inertias, leaf, gravity, frames, vectors, IA, small, work,
              every, a, q, v, ve, a_prev, Q, ux, uy, ring, ctl, air_t, F, gv, tw, scr,
              q_h, v_h, a_h, ap_h, fz_h, ux_h, uy_h, ctrl_h, clip_h, ring_h, ring_terms_h, gv_h, tyre_h,
              par, ipar, drive_hubs, track_offset, front, sp_data, sp_idx, sp_ptr, A_axle,
              p0, q_op, b_eff, d_stop, gap, stop_d, stop_f, stop_c, road3):
    """Steps ``k`` ... ``stop`` of the run (the rows of the block that starts at step ``k0``), compiled whole.

    Each step is the articulated-body algorithm (:func:`roadlib.truck.articulated.aba`,
    in place of ``pin.aba``; the tree's arrays from ``Dynamics.arrays()``) and
    :func:`advance`. Every 25 steps the run's checks are screened
    (:func:`flagged`). Returns the last step taken and :func:`advance`'s
    status, early at a step whose next forces read outside the road table, a
    check step that :func:`flagged` marks, or (from step ``hand_back``
    on) every 125th step, where the caller looks for the end of the run.
    """
    status = 0
    while True:
        aba(q, ve, Q, a, joints, placement, inertias, leaf, gravity, frames, vectors, IA, small, work)
        status = advance(k - k0, every, a, q, v, ve, a_prev, Q, ux, uy, ring, ctl, air_t, F, gv, tw, scr,
                         q_h, v_h, a_h, ap_h, fz_h, ux_h, uy_h, ctrl_h, clip_h, ring_h, ring_terms_h, gv_h, tyre_h,
                         par, ipar, drive_hubs, track_offset, front, sp_data, sp_idx, sp_ptr, A_axle,
                         p0, q_op, b_eff, d_stop, gap, stop_d, stop_f, stop_c, road3, k == n_max - 1)
        if status or k >= stop:
            return k, status
        if k % 25 == 0:
            if (k >= hand_back and k % 125 == 0) or flagged(q, v, ctl, air_t, vib_pos, q_ref, vib, lim):
                return k, status
        k += 1
