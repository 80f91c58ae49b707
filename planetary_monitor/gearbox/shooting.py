"""Shooting for periodic orbits of :class:`~planetary_monitor.gearbox.model.SpringSystem`
models: the Poincare map over k excitation periods and its Jacobian, the monodromy matrix.

The map is the one the brute-force sweep iterates: the fast TR-BDF2 kernel of
:mod:`planetary_monitor.gearbox.solvers` with ``n_per`` steps per excitation period, from
the state y = (q, v) at excitation phase s0 (an integer, the Poincare section) to the state
k P excitation periods later (P = ``model.excitation_period_cycles``),

    y_{k} = phi(y_0, lambda),        y = (q, q'),  lambda the speed (rpm, or Omega).

A periodic orbit of period k is a zero of r(y_0) = phi(y_0) - y_0. Its Jacobian needs the
monodromy matrix Phi = d phi / d y_0, integrated alongside the state by the *variational
equations of the discrete scheme* (:func:`_variational_run`): every TR-BDF2 stage solves

    M (q_n - r_q - d r_v) / d^2
        = F(s) - sum_j [k_j(s) f_b(g_j.q_n - e_j) + c_j (g_j.v_n - e_j')] g_j,
    v_n = (q_n - r_q) / d,

and its derivative with respect to y_0 is the linear solve

    J dq_n = (M / d^2 + C / d) dr_q + (M / d) dr_v,
    J = M / d^2 + C / d + sum_j k_j H_j g_j g_j',

with H_j = 1 when spring j is outside its dead zone at the stage solution (|x_j| > b_j),
else 0: the exact derivative of the discrete map, so Newton converges quadratically on the
very map the sweep iterates and the converged orbit is the sweep's steady state to the
Newton tolerance.

Saltation. The dead zone f_b is continuous, only its slope jumps at |x| = b; the vector
field is therefore continuous across the switching surfaces and the saltation matrix
S = I + (f^+ - f^-) n' / (n' f^-) is the identity. No correction term is needed; what
remains is the kink itself. With ``events=False`` the scheme places it at step
resolution (the stage Jacobian switches with the contact state of the stage solution);
with ``events=True`` (the default of :func:`poincare_map` and :func:`shoot`) the step is
split at the located crossing and the crossing time's dependence on y_0 is carried
through (:func:`_variational_run`). docs/continuation.md discusses what this means near
grazing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from planetary_monitor.errors import ShootingError
from planetary_monitor.gearbox.model import SpringSystem
from planetary_monitor.gearbox.solvers import (
    DEFAULT_STEPS,
    accelerations,
    reset_extrema,
    split_kernel_args,
    time_functions,
    track_step,
    trbdf2_stage,
)
from planetary_monitor.units import TWO_PI

__all__ = [
    'ShootingError',
    'MapRun',
    'PeriodicOrbit',
    'poincare_map',
    'shoot',
    'state_scales',
    'orbit_period_cycles',
    'neutral_basis',
    'reduced_multipliers',
    'newton_step',
    'make_orbit',
    'system_at',
    'center_neutral',
]


# --------------------------------------------------------------------------- kernels
@njit(cache=True, nogil=True, error_model='numpy')
def _chol_factor(J, n):
    """In-place dense Cholesky of SPD J (lower triangle). False if not positive definite."""
    for j in range(n):
        d = J[j, j]
        for k in range(j):
            d -= J[j, k] * J[j, k]
        if d <= 0.0:
            return False
        d = math.sqrt(d)
        J[j, j] = d
        for i in range(j + 1, n):
            t = J[i, j]
            for k in range(j):
                t -= J[i, k] * J[j, k]
            J[i, j] = t / d
    return True


@njit(cache=True, nogil=True, error_model='numpy')
def _chol_solve_cols(L, B, n, m):
    """Solve (L L') X = B in place for the m columns of B (n x m)."""
    for c in range(m):
        for i in range(n):
            t = B[i, c]
            for k in range(i):
                t -= L[i, k] * B[k, c]
            B[i, c] = t / L[i, i]
        for i in range(n - 1, -1, -1):
            t = B[i, c]
            for k in range(i + 1, n):
                t -= L[k, i] * B[k, c]
            B[i, c] = t / L[i, i]


@njit(cache=True, nogil=True, error_model='numpy')
def _var_stage(RQ, RV, Qn, Vn, An, d, Ad, Jw, x1, ovr, gptr, gidx, gval, minv, clr, kt):
    """Derivative of one implicit stage: Qn = J^-1 [(M/d^2 + C/d) RQ + (M/d) RV],
    Vn = (Qn - RQ)/d, An = (Qn - RQ - d RV)/d^2, J built on the contact state of the
    stage solution (x1), or by ``ovr[j]`` (1 engaged, 0 free) where ovr[j] >= 0: a stage
    solution that sits on the edge of a dead zone (a sub-step ending at a located crossing)
    is differentiated on the side it comes from. Ad = M/d^2 + C/d (dense). Returns False if
    J is not SPD."""
    nd = RQ.shape[0]
    m = RQ.shape[1]
    for i in range(nd):
        for j in range(nd):
            Jw[i, j] = Ad[i, j]
    ns = kt.shape[0]
    for j in range(ns):
        b = clr[j]
        xa = x1[j]
        if ovr[j] >= 0:
            if ovr[j] == 0:
                continue
        elif b > 0.0 and not (xa > b or xa < -b):
            continue
        kj = kt[j]
        for p in range(gptr[j], gptr[j + 1]):
            for r in range(gptr[j], gptr[j + 1]):
                Jw[gidx[p], gidx[r]] += kj * gval[p] * gval[r]
    for i in range(nd):
        mi = 1.0 / (minv[i] * d)
        for c in range(m):
            t = mi * RV[i, c]
            for k in range(nd):
                t += Ad[i, k] * RQ[k, c]
            Qn[i, c] = t
    if not _chol_factor(Jw, nd):
        return False
    _chol_solve_cols(Jw, Qn, nd, m)
    for i in range(nd):
        for c in range(m):
            Vn[i, c] = (Qn[i, c] - RQ[i, c]) / d
            An[i, c] = (Qn[i, c] - RQ[i, c] - d * RV[i, c]) / (d * d)
    return True


@njit(cache=True, nogil=True, error_model='numpy')
def _build_stage_matrices(A0, Ad, cdense, minv, pinv, d):
    """A0 (permuted lower envelope, for solvers.trbdf2_stage) and Ad (natural order, dense) =
    M / d^2 + C / d."""
    nd = minv.shape[0]
    for i in range(nd):
        for j in range(nd):
            A0[i, j] = 0.0
    for i in range(nd):
        for j in range(nd):
            if pinv[j] <= pinv[i]:
                A0[pinv[i], pinv[j]] = cdense[i, j] / d
            Ad[i, j] = cdense[i, j] / d
        A0[pinv[i], pinv[i]] += 1.0 / (minv[i] * d * d)
        Ad[i, i] += 1.0 / (minv[i] * d * d)


@njit(cache=True, nogil=True, error_model='numpy')
def _side(x, b):
    if b <= 0.0:
        return 0
    if x > b:
        return 1
    if x < -b:
        return -1
    return 0


@njit(cache=True, nogil=True, error_model='numpy')
def _one_step(
    q, v, acc0, Q, V, A, s, hh, omega, with_var, A0, Ad, J, Jw, work, iwork, bwork, ovr,
    qn, vn, acc1, Qn, Vn, An, x1, stats, pinv, gidxp, env, sa,
):  # fmt: skip
    """One TR-BDF2 step of size hh from (q, v, acc0) at phase s (exactly the stages of
    solvers._trbdf2_run) into (qn, vn, acc1), x1 the springs' x at the end; with_var: the
    sensitivities (Q, V, A) -> (Qn, Vn, An). A0, Ad must match d = gamma hh / 2; ``ovr``
    overrides the contact state of the derivative (:func:`_var_stage`)."""
    gptr, gidx, gval, minv, damp, clr, tf = split_kernel_args(sa)
    nd = q.shape[0]
    m = Q.shape[1]
    gm = 2.0 - math.sqrt(2.0)
    d = 0.5 * gm * hh
    c1 = 1.0 / (gm * (2.0 - gm))
    c0 = (1.0 - gm) * (1.0 - gm) / (gm * (2.0 - gm))
    ds = omega * hh / TWO_PI
    ns = clr.shape[0]
    nL = max(tf[1].shape[1], 1)
    cl = work[0, :nL]
    sl = work[1, :nL]
    kt = work[2, :ns]
    et = work[3, :ns]
    edt = work[4, :ns]
    ft = work[5, :nd]
    xw = work[6, :ns]
    qg = work[7, :nd]
    vg = work[8, :nd]
    rq = work[9, :nd]
    rv = work[10, :nd]
    rr = work[11, :nd]
    rp = work[12, :nd]
    accg = work[13, :nd]
    act = bwork[0]
    act_used = bwork[1]
    Qg = iwork[0]
    Vg = iwork[1]
    Ag = iwork[2]
    RQ = iwork[3]
    RV = iwork[4]
    # --- trapezoidal stage to t + gamma hh
    time_functions(s + gm * ds, omega, tf, cl, sl, kt, et, edt, ft)
    for i in range(nd):
        rq[i] = q[i] + d * v[i]
        rv[i] = v[i] + d * acc0[i]
        qg[i] = q[i] + gm * hh * v[i] + 0.5 * (gm * hh) ** 2 * acc0[i]
    trbdf2_stage(
        qg, vg, rq, rv, d, A0, J, rr, rp, pinv, gidxp, env, accg, xw, act, act_used,
        stats, gptr, gidx, gval, minv, damp, clr, kt, et, edt, ft,
    )  # fmt: skip
    if with_var:
        for i in range(nd):
            for c in range(m):
                RQ[i, c] = Q[i, c] + d * V[i, c]
                RV[i, c] = V[i, c] + d * A[i, c]
        if not _var_stage(RQ, RV, Qg, Vg, Ag, d, Ad, Jw, xw, ovr, gptr, gidx, gval, minv, clr, kt):
            stats[2] += 1
    # --- BDF2 stage to t + hh
    time_functions(s + ds, omega, tf, cl, sl, kt, et, edt, ft)
    for i in range(nd):
        rq[i] = c1 * qg[i] - c0 * q[i]
        rv[i] = c1 * vg[i] - c0 * v[i]
        qn[i] = q[i] + hh * v[i] + 0.5 * hh * hh * accg[i]
    trbdf2_stage(
        qn, vn, rq, rv, d, A0, J, rr, rp, pinv, gidxp, env, acc1, x1, act, act_used,
        stats, gptr, gidx, gval, minv, damp, clr, kt, et, edt, ft,
    )  # fmt: skip
    if with_var:
        for i in range(nd):
            for c in range(m):
                RQ[i, c] = c1 * Qg[i, c] - c0 * Q[i, c]
                RV[i, c] = c1 * Vg[i, c] - c0 * V[i, c]
        if not _var_stage(RQ, RV, Qn, Vn, An, d, Ad, Jw, x1, ovr, gptr, gidx, gval, minv, clr, kt):
            stats[2] += 1


@njit(cache=True, nogil=True, error_model='numpy')
def _acc_sens(Q, V, A, kt, x1, ovr, cdense, gptr, gidx, gval, minv, clr):
    """A = dq''/dy0 = -M^-1 (sum_j k_j H_j g_j (g_j . Q) + C V) at one instant (kt the
    stiffness then, H_j from x1 or the override ovr): the acceleration sensitivity from the
    state sensitivities, without the 1 / d^2 of the stage formula (which a short sub-step
    turns into round-off)."""
    nd = Q.shape[0]
    m = Q.shape[1]
    ns = kt.shape[0]
    for i in range(nd):
        for c in range(m):
            t = 0.0
            for k in range(nd):
                t += cdense[i, k] * V[k, c]
            A[i, c] = -t
    for j in range(ns):
        b = clr[j]
        if ovr[j] >= 0:
            if ovr[j] == 0:
                continue
        elif b > 0.0 and not (x1[j] > b or x1[j] < -b):
            continue
        kj = kt[j]
        for c in range(m):
            dx = 0.0
            for p in range(gptr[j], gptr[j + 1]):
                dx += gval[p] * Q[gidx[p], c]
            for p in range(gptr[j], gptr[j + 1]):
                A[gidx[p], c] -= kj * dx * gval[p]
    for i in range(nd):
        for c in range(m):
            A[i, c] *= minv[i]


@njit(cache=True, nogil=True, error_model='numpy')
def _variational_run(
    q, v, s0, omega, h, n_per, n_steps, with_var, events, track, xmax, xmin, poinc, Phi,
    stats, cdense, pinv, gidxp, env, sa,
):  # fmt: skip
    """The TR-BDF2 kernel of solvers._trbdf2_run (same stages, same arithmetic), every step
    tracked (extrema of x = g.q - e of the ``track`` springs, the state every n_per steps
    into ``poinc``), and with ``with_var`` the sensitivities (dq, dv, dq'') / dy0 carried
    through every stage (:func:`_var_stage`); Phi (2 nd x 2 nd) receives d y(end) / d y0.

    ``events``: a step in which a spring crosses an edge of its dead zone is redone as two
    sub-steps split at the crossing (the first ends on the edge to 1e-13 b, by an Illinois
    iteration; springs reaching their edge at the same instant switch with it; one located
    crossing per step, a second one in the same step stays inside its sub-step), so that
    the kink of the force sits on a step boundary. The map is then smooth in y0 and lambda
    instead of having a kink whenever a switching instant passes a grid point. Its exact
    Jacobian needs the dependence of the crossing instant on y0, d th / d y0 = -(g . dq) /
    (dx / d th), carried through both sub-steps (the discrete counterpart of the saltation
    matrix, which is the identity for the continuous dead zone; d/d th by a difference
    quotient). Without ``events`` the kernel is step for step the sweep's. stats: [0] Newton
    solves, [1] capped stages, [2] non-SPD stage Jacobians, [3] contact switches, [4] split
    steps, [5] steps left whole because several springs cross at the same instant."""
    gptr, gidx, gval, minv, damp, clr, tf = split_kernel_args(sa)
    nd = q.shape[0]
    ns = clr.shape[0]
    L = tf[1].shape[1]
    nt = track.shape[0]
    m = 2 * nd
    gm = 2.0 - math.sqrt(2.0)
    ds = omega * h / TWO_PI
    work = np.zeros((14, max(nd, ns, L, 1)))
    cl = work[0, : max(L, 1)]
    sl = work[1, : max(L, 1)]
    kt = work[2, :ns]
    et = work[3, :ns]
    edt = work[4, :ns]
    ft = work[5, :nd]
    bwork = np.zeros((2, ns), dtype=np.bool_)
    mv = m if with_var else 1
    iwork = np.zeros((5, nd, mv))
    x1 = np.zeros(ns)
    xs = np.zeros(ns)
    side = np.zeros(ns, dtype=np.int64)
    acc0 = np.zeros(nd)
    acc1 = np.zeros(nd)
    qn = np.zeros(nd)
    vn = np.zeros(nd)
    J = np.zeros((nd, nd))
    A0 = np.zeros((nd, nd))
    Ad = np.zeros((nd, nd))
    A0h = np.zeros((nd, nd))
    Adh = np.zeros((nd, nd))
    Jw = np.zeros((nd, nd))
    xm1 = np.zeros(nt)
    xm2 = np.zeros(nt)
    Q = np.zeros((nd, mv))
    V = np.zeros((nd, mv))
    A = np.zeros((nd, mv))
    Qn = np.zeros((nd, mv))
    Vn = np.zeros((nd, mv))
    An = np.zeros((nd, mv))
    _build_stage_matrices(A0h, Adh, cdense, minv, pinv, 0.5 * gm * h)
    ovr_none = np.full(ns, -1, dtype=np.int64)
    reset_extrema(xmax, xmin)
    ip = 0
    time_functions(s0, omega, tf, cl, sl, kt, et, edt, ft)
    accelerations(q, v, acc0, x1, gptr, gidx, gval, minv, damp, clr, kt, et, edt, ft)
    for j in range(ns):
        side[j] = _side(x1[j], clr[j])
    if with_var:
        for i in range(nd):
            Q[i, i] = 1.0
            V[i, nd + i] = 1.0
        # dq''/dy0 = -M^-1 (K_act dq + C dv) at the start
        _acc_sens(Q, V, A, kt, x1, ovr_none, cdense, gptr, gidx, gval, minv, clr)
    q1 = np.zeros(nd)
    v1 = np.zeros(nd)
    a1 = np.zeros(nd)
    qb = np.zeros(nd)
    vb = np.zeros(nd)
    ab = np.zeros(nd)
    xb = np.zeros(ns)
    x1s = np.zeros(ns)
    Q1 = np.zeros((nd, mv))
    V1 = np.zeros((nd, mv))
    A1 = np.zeros((nd, mv))
    thy = np.zeros(mv)
    dth = 1e-6
    ovr = np.full(ns, -1, dtype=np.int64)
    cross_th = np.full(ns, -1.0)
    for k in range(n_steps + 1):
        ip = track_step(k, track, x1, xm1, xm2, xmax, xmin, n_per, poinc, ip, q, v)
        if k == n_steps:
            break
        s = s0 + k * ds
        for j in range(ns):
            xs[j] = x1[j]
        _one_step(
            q, v, acc0, Q, V, A, s, h, omega, with_var, A0h, Adh, J, Jw, work, iwork, bwork,
            ovr_none, qn, vn, acc1, Qn, Vn, An, x1, stats, pinv, gidxp, env, sa,
        )  # fmt: skip
        # earliest crossing of a dead-zone edge inside the step
        theta = 2.0
        jx = -1
        ex = 0.0
        if events:
            for j in range(ns):
                b = clr[j]
                if b <= 0.0:
                    continue
                s1 = _side(x1[j], b)
                if s1 == side[j]:
                    continue
                if side[j] == 1 or (side[j] == 0 and s1 == 1):
                    edge = b
                else:
                    edge = -b
                den = xs[j] - x1[j]
                if den != 0.0:
                    th = (xs[j] - edge) / den
                    cross_th[j] = th
                    if 0.0 < th < theta:
                        theta = th
                        jx = j
                        ex = edge
            if jx >= 0:
                # springs crossing at the same instant (identical planets without phasing):
                # one split cannot carry each one's own crossing-time derivative, so such a
                # step is left whole (the fixed-step scheme's exact Jacobian, kink inside)
                same = 0
                for j in range(ns):
                    if cross_th[j] >= 0.0 and abs(cross_th[j] - theta) <= 1e-6:
                        same += 1
                    cross_th[j] = -1.0
                if same > 1:
                    jx = -1
                    stats[5] += 1
        if jx >= 0 and 1e-9 < theta < 1.0 - 1e-9:
            stats[4] += 1
            # sub-step 1 ends on the edge: Illinois iteration on g(th) = x_jx - edge
            ta, ga = 0.0, xs[jx] - ex
            tb, gb = 1.0, x1[jx] - ex
            th = theta
            sgn = 0
            tol_x = 1e-13 * clr[jx]
            for _it in range(12):
                _build_stage_matrices(A0, Ad, cdense, minv, pinv, 0.5 * gm * th * h)
                _one_step(
                    q, v, acc0, Q, V, A, s, th * h, omega, False, A0, Ad, J, Jw, work, iwork,
                    bwork, ovr_none, q1, v1, a1, Q1, V1, A1, x1s, stats, pinv, gidxp, env, sa,
                )  # fmt: skip
                g = x1s[jx] - ex
                if abs(g) <= tol_x or _it == 11:
                    break
                if g * ga > 0.0:
                    ta, ga = th, g
                    if sgn == -1:
                        gb *= 0.5
                    sgn = -1
                else:
                    tb, gb = th, g
                    if sgn == 1:
                        ga *= 0.5
                    sgn = 1
                th = ta - ga * (tb - ta) / (gb - ga)
            if with_var:
                # sensitivities of sub-step 1 at fixed th, every spring that ends on its edge
                # differentiated on the side it comes from
                for j in range(ns):
                    ovr[j] = -1
                    b = clr[j]
                    if b > 0.0 and abs(abs(x1s[j]) - b) <= 1e-8 * b:
                        ovr[j] = 1 if side[j] != 0 else 0
                _one_step(
                    q, v, acc0, Q, V, A, s, th * h, omega, True, A0, Ad, J, Jw, work, iwork, bwork,
                    ovr, q1, v1, a1, Q1, V1, A1, x1s, stats, pinv, gidxp, env, sa,
                )  # fmt: skip
                # the crossing time depends on y0: d th / d y0 = -(g_jx . dq1) / (dx / dth),
                # and every later state through it (the discrete saltation terms); d / d th
                # by a backward difference, on the same side as the sensitivities
                _build_stage_matrices(A0, Ad, cdense, minv, pinv, 0.5 * gm * (th - dth) * h)
                _one_step(
                    q, v, acc0, Q, V, A, s, (th - dth) * h, omega, False, A0, Ad, J, Jw, work,
                    iwork, bwork, ovr_none, qb, vb, ab, Q1, V1, A1, xb, stats, pinv, gidxp, env,
                    sa,
                )  # fmt: skip
                dxdth = (x1s[jx] - xb[jx]) / dth
                for c in range(m):
                    t = 0.0
                    for p in range(gptr[jx], gptr[jx + 1]):
                        t += gval[p] * Q1[gidx[p], c]
                    thy[c] = -t / dxdth if dxdth != 0.0 else 0.0
                for i in range(nd):
                    wq = (q1[i] - qb[i]) / dth
                    wv = (v1[i] - vb[i]) / dth
                    for c in range(m):
                        Q1[i, c] += wq * thy[c]
                        V1[i, c] += wv * thy[c]
                time_functions(s + th * ds, omega, tf, cl, sl, kt, et, edt, ft)
                _acc_sens(Q1, V1, A1, kt, x1s, ovr, cdense, gptr, gidx, gval, minv, clr)
                # ... plus the explicit time dependence of q'' at the crossing instant
                accelerations(q1, v1, ab, xb, gptr, gidx, gval, minv, damp, clr, kt, et, edt, ft)
                time_functions(s + (th - dth) * ds, omega, tf, cl, sl, kt, et, edt, ft)
                accelerations(q1, v1, vb, xb, gptr, gidx, gval, minv, damp, clr, kt, et, edt, ft)
                for i in range(nd):
                    dadt = (ab[i] - vb[i]) / dth
                    for c in range(m):
                        A1[i, c] += dadt * thy[c]
            # springs reaching their edge together with jx switch side now
            for j in range(ns):
                b = clr[j]
                if b <= 0.0:
                    continue
                s1 = _side(x1[j], b)
                if s1 != side[j] and abs(abs(x1s[j]) - b) <= 1e-9 * b:
                    side[j] = s1
                    stats[3] += 1
            for i in range(nt):
                xv = x1s[track[i]]
                if xv > xmax[i]:
                    xmax[i] = xv
                if xv < xmin[i]:
                    xmin[i] = xv
            # sub-step 2: the rest of the step, from the crossing
            rest = (1.0 - th) * h
            _build_stage_matrices(A0, Ad, cdense, minv, pinv, 0.5 * gm * rest)
            _one_step(
                q1, v1, a1, Q1, V1, A1, s + th * ds, rest, omega, with_var, A0, Ad, J, Jw, work,
                iwork, bwork, ovr_none, qn, vn, acc1, Qn, Vn, An, x1, stats, pinv, gidxp, env,
                sa,
            )  # fmt: skip
            if with_var:
                rest_b = (1.0 - th - dth) * h
                _build_stage_matrices(A0, Ad, cdense, minv, pinv, 0.5 * gm * rest_b)
                _one_step(
                    q1, v1, a1, Q1, V1, A1, s + (th + dth) * ds, rest_b, omega, False, A0, Ad, J,
                    Jw, work, iwork, bwork, ovr_none, qb, vb, ab, Q1, V1, A1, xb, stats, pinv,
                    gidxp, env, sa,
                )  # fmt: skip
                for i in range(nd):
                    wq = (qb[i] - qn[i]) / dth
                    wv = (vb[i] - vn[i]) / dth
                    for c in range(m):
                        Qn[i, c] += wq * thy[c]
                        Vn[i, c] += wv * thy[c]
                time_functions(s + ds, omega, tf, cl, sl, kt, et, edt, ft)
                _acc_sens(Qn, Vn, An, kt, x1, ovr_none, cdense, gptr, gidx, gval, minv, clr)
        # accept the step
        for j in range(ns):
            sd = _side(x1[j], clr[j])
            if sd != side[j]:
                stats[3] += 1
                side[j] = sd
        for i in range(nd):
            q[i] = qn[i]
            v[i] = vn[i]
            acc0[i] = acc1[i]
        if with_var:
            for i in range(nd):
                for c in range(m):
                    Q[i, c] = Qn[i, c]
                    V[i, c] = Vn[i, c]
                    A[i, c] = An[i, c]
    if with_var:
        for i in range(nd):
            for c in range(m):
                Phi[i, c] = Q[i, c]
                Phi[nd + i, c] = V[i, c]


# --------------------------------------------------------------------------- map
@dataclass
class MapRun:
    """One evaluation of the Poincare map phi over ``n_periods`` excitation periods.

    Attributes
    ----------
    y : ndarray, shape (2 ndof,)
        End state (q [m], q' [m/s]).
    Phi : ndarray, shape (2 ndof, 2 ndof) or None
        Its Jacobian d y / d y0 (the monodromy matrix over ``n_periods``); None unless
        asked for.
    x_max, x_min : ndarray, shape (n_track,)
        Extremes of x = g.q - e of the tracked springs over the run [m].
    poincare : ndarray, shape (n_periods + 1, 2 ndof)
        The state at every period boundary (integer excitation phase).
    stats : dict
        Kernel counters: ``newton_solves``, ``capped_stages``, ``non_spd``,
        ``contact_switches``, ``split_steps``, ``simultaneous_crossings``.
    """

    y: np.ndarray
    Phi: np.ndarray | None
    x_max: np.ndarray
    x_min: np.ndarray
    poincare: np.ndarray
    stats: dict


def poincare_map(
    system: SpringSystem,
    omega: float,
    y0,
    s0: float,
    n_periods: int,
    n_per: int = DEFAULT_STEPS,
    track=None,
    jacobian: bool = True,
    events: bool = True,
) -> MapRun:
    """The Poincare map y0 -> phi(y0) and its Jacobian, with the sweep's TR-BDF2 kernel.

    Integrates ``n_periods`` excitation periods T = 2 pi / omega (``n_per`` steps each) of
    M q'' = F(s) - sum_j [k_j(s) f_b(g_j.q - e_j) + c_j (g_j.q' - e_j')] g_j from y0 at
    phase s0. With ``jacobian`` the monodromy matrix Phi = d phi / d y0 comes from the
    variational equations of the discrete scheme: each implicit stage is differentiated,
    one more solve with J = M/d^2 + C/d + sum_j k_j H_j g_j g_j' (module docstring;
    docs/continuation.md). With ``events`` every step in which a spring crosses an edge of
    its dead zone is split at the crossing (Illinois iteration to 1e-13 b) and the crossing
    time's dependence on y0 is carried through both sub-steps.

    Parameters
    ----------
    system : SpringSystem
        The flattened model (at the speed: :func:`system_at`).
    omega : float
        Excitation frequency w_m [rad/s].
    y0 : array_like, shape (2 ndof,)
        Start state (q [m], q' [m/s]) at the Poincare section.
    s0 : float
        Excitation phase of the section [mesh cycles] (an integer for the usual section).
    n_periods : int
        Excitation periods of the map (k P for a period-k orbit).
    n_per : int, optional
        Steps per excitation period (default 64, the sweep's).
    track : array_like of int, optional
        Springs whose extremes are recorded (default all).
    jacobian : bool, optional
        Also compute Phi (default True).
    events : bool, optional
        Locate dead-zone crossings inside the steps (default True); False is step for step
        the sweep's map.

    Returns
    -------
    MapRun
        End state, Phi, extremes, Poincare states and the kernel's counters.

    Raises
    ------
    ValueError
        If ``y0`` does not have 2 ndof entries.
    """
    nd = system.ndof
    y0 = np.asarray(y0, dtype=float)
    if y0.shape != (2 * nd,):
        raise ValueError(f'y0 must have shape ({2 * nd},), got {y0.shape}')
    q = y0[:nd].copy()
    v = y0[nd:].copy()
    track = np.arange(system.n_springs) if track is None else np.asarray(track)
    track = track.astype(np.int64)
    n_periods = int(n_periods)
    n_per = int(n_per)
    xmax = np.zeros(len(track))
    xmin = np.zeros(len(track))
    poinc = np.zeros((n_periods + 1, 2 * nd))
    Phi = np.zeros((2 * nd, 2 * nd))
    stats = np.zeros(6, dtype=np.int64)
    h = TWO_PI / float(omega) / n_per
    pinv, gidxp, env = system.solve_ordering
    _variational_run(
        q,
        v,
        float(s0),
        float(omega),
        h,
        n_per,
        n_periods * n_per,
        bool(jacobian),
        bool(events),
        track,
        xmax,
        xmin,
        poinc,
        Phi,
        stats,
        system.damping_matrix,
        pinv,
        gidxp,
        env,
        system.kernel_args(),
    )
    return MapRun(
        y=np.concatenate((q, v)),
        Phi=Phi if jacobian else None,
        x_max=xmax,
        x_min=xmin,
        poincare=poinc,
        stats={
            'newton_solves': int(stats[0]),
            'capped_stages': int(stats[1]),
            'non_spd': int(stats[2]),
            'contact_switches': int(stats[3]),
            'split_steps': int(stats[4]),
            'simultaneous_crossings': int(stats[5]),
        },
    )


def system_at(model, speed: float) -> SpringSystem:
    """The model's spring system at one speed.

    Parameters
    ----------
    model : DynamicModel
        The model.
    speed : float
        Input speed [rpm] (Omega for an oscillator).

    Returns
    -------
    SpringSystem
        ``model.system_for(speed)`` when the system depends on the speed (the centrifugal
        planet preload m_p r_c Omega_c^2), else ``model.system``.
    """
    fn = getattr(model, 'system_for', None)
    return fn(speed) if fn is not None else model.system


def orbit_period_cycles(model, period_k: int) -> int:
    """Excitation periods (mesh cycles) spanned by a period-k orbit: k P.

    Parameters
    ----------
    model : DynamicModel
        The model; P = ``model.excitation_period_cycles`` (1 without local faults, the lcm
        of the fault periods with them).
    period_k : int
        Period in units of the excitation period P.

    Returns
    -------
    int
        k P.
    """
    return int(period_k) * max(1, int(getattr(model, 'excitation_period_cycles', 1)))


def state_scales(model, omega_ref: float) -> np.ndarray:
    """Scales of the state y = (q, v) for norms, tolerances and the arclength.

    Parameters
    ----------
    model : DynamicModel
        The model; b_c = ``model.length_scale_m``.
    omega_ref : float
        Reference frequency [rad/s] for the velocity scale (the excitation frequency).

    Returns
    -------
    ndarray, shape (2 ndof,)
        b_c [m] for every coordinate, b_c omega_ref [m/s] for every velocity.
    """
    nd = model.system.ndof
    b = float(model.length_scale_m)
    return np.concatenate((np.full(nd, b), np.full(nd, b * float(omega_ref))))


# --------------------------------------------------------------------------- neutral directions
def neutral_basis(system: SpringSystem, x_max, x_min) -> np.ndarray:
    """Orthonormal basis of the neutral directions of an orbit.

    The coordinate shifts w (velocity part 0) in the null space of the rows g_j of every
    spring that is ever outside its dead zone over the orbit (|x| > b at an extreme, or b =
    0): moving the orbit along w changes no force, so it is a periodic orbit again; the
    orbits form a family, Phi w = w exactly and these multipliers sit at +1 for a structural
    reason. In the planetary model this happens when a planet floats inside its radial
    bearing clearance with equal sun and ring pressure angles (both lines of action see
    only u - zeta sin alpha). Rank decision: singular values above 1e-10 of the largest.

    Parameters
    ----------
    system : SpringSystem
        The flattened model.
    x_max, x_min : array_like, shape (n_springs,)
        Extremes of every spring's x = g.q - e over the orbit [m].

    Returns
    -------
    ndarray, shape (2 ndof, r)
        The basis W (r = 0 when there is no neutral direction).
    """
    b = system.clearance
    active = (b <= 0.0) | (np.asarray(x_max) > b) | (np.asarray(x_min) < -b)
    nd = system.ndof
    G = system.G[active]
    if G.shape[0] == 0:
        N = np.eye(nd)
    else:
        _, sv, Vt = np.linalg.svd(G)
        rank = int(np.sum(sv > 1e-10 * max(sv[0], 1e-300)))
        N = Vt[rank:].T
    return np.vstack((N, np.zeros((nd, N.shape[1]))))


def reduced_multipliers(Phi: np.ndarray, W: np.ndarray) -> np.ndarray:
    """Floquet multipliers without the structural +1 of the neutral directions.

    span(W) is invariant (Phi W = W), so Phi is block triangular in the basis [W U], U an
    orthonormal basis of the orthogonal complement of W; the remaining multipliers are the
    eigenvalues of U' Phi U.

    Parameters
    ----------
    Phi : ndarray, shape (n, n)
        Monodromy matrix.
    W : ndarray, shape (n, r)
        Orthonormal neutral directions (:func:`neutral_basis`).

    Returns
    -------
    ndarray of complex, shape (n - r,)
        The multipliers (every eigenvalue of Phi when r = 0).
    """
    if W.shape[1] == 0:
        return np.linalg.eigvals(Phi)
    n = Phi.shape[0]
    Qf, _ = np.linalg.qr(np.hstack((W, np.eye(n))))
    U = Qf[:, W.shape[1] :]
    return np.linalg.eigvals(U.T @ Phi @ U)


# --------------------------------------------------------------------------- Newton
@dataclass
class PeriodicOrbit:
    """A converged periodic orbit (:func:`shoot`, :func:`make_orbit`).

    Attributes
    ----------
    speed : float
        Input speed [rpm] (Omega for an oscillator).
    omega : float
        Excitation frequency w_m [rad/s].
    period_k : int
        Period in units of the model's excitation period P.
    n_periods : int
        Excitation periods (mesh cycles) of the orbit, k P.
    y0 : ndarray, shape (2 ndof,)
        State (q [m], q' [m/s]) at the Poincare section (phase s0).
    monodromy : ndarray, shape (2 ndof, 2 ndof)
        Phi = d phi / d y0 over the orbit.
    multipliers : ndarray of complex
        Floquet multipliers without the structural +1 of ``neutral``
        (:func:`reduced_multipliers`); stability is judged on these.
    all_multipliers : ndarray of complex
        Every eigenvalue of Phi.
    neutral : ndarray, shape (2 ndof, r)
        Neutral directions (:func:`neutral_basis`).
    x_max, x_min : ndarray, shape (n_springs,)
        Extremes of every spring's relative deflection x = g.q - e over the orbit [m].
    poincare : ndarray, shape (n_periods + 1, 2 ndof)
        The state at every integer excitation phase of the orbit.
    iterations : int
        Newton iterations taken.
    residual : float
        Final scaled residual max |r_i / scale_i| (:func:`state_scales`).
    stats : dict, optional
        Kernel counters of the last map evaluation (:class:`MapRun`).
    """

    speed: float
    omega: float
    period_k: int
    n_periods: int
    y0: np.ndarray
    monodromy: np.ndarray
    multipliers: np.ndarray
    all_multipliers: np.ndarray
    neutral: np.ndarray
    x_max: np.ndarray
    x_min: np.ndarray
    poincare: np.ndarray
    iterations: int
    residual: float
    stats: dict = field(default_factory=dict)

    @property
    def floquet_max_abs(self) -> float:
        return float(np.max(np.abs(self.multipliers))) if self.multipliers.size else 0.0

    @property
    def stable(self) -> bool:
        return self.floquet_max_abs < 1.0


def center_neutral(system: SpringSystem, y0, x_max, x_min, W):
    """The centred member of a family of orbits along the neutral directions W.

    Finds the shift y0 + W c that puts the floating springs (dead zone never left over the
    orbit) mid-clearance, c minimising

        sum_j ((x_max,j + x_min,j) / 2 + g_j . N c)^2,    N the coordinate part of W,

    by least squares. A shift along W changes no force, so the result is a periodic orbit
    again; the floating springs' extremes move by g_j . N c. Without it the member drifts
    along a continuation until a planet reaches its bearing edge, a spurious non-smooth
    point.

    Parameters
    ----------
    system : SpringSystem
        The flattened model.
    y0 : array_like, shape (2 ndof,)
        A member of the family (q [m], q' [m/s]).
    x_max, x_min : array_like, shape (n_springs,)
        Its extremes of x = g.q - e [m].
    W : ndarray, shape (2 ndof, r)
        Neutral directions (:func:`neutral_basis`).

    Returns
    -------
    y0 : ndarray
        The centred state.
    x_max, x_min : ndarray
        Its extremes [m].
    """
    x_max = np.array(x_max, dtype=float)
    x_min = np.array(x_min, dtype=float)
    if W.shape[1] == 0:
        return np.array(y0, dtype=float), x_max, x_min
    nd = system.ndof
    b = system.clearance
    floating = (b > 0.0) & (x_max <= b) & (x_min >= -b)
    if not floating.any():
        return np.array(y0, dtype=float), x_max, x_min
    N = W[:nd]
    A = system.G[floating] @ N
    mid = 0.5 * (x_max[floating] + x_min[floating])
    c = np.linalg.lstsq(A, -mid, rcond=None)[0]
    shift = system.G @ (N @ c)
    y = np.array(y0, dtype=float)
    y[:nd] += N @ c
    return y, x_max + shift, x_min + shift


def make_orbit(model, speed, omega, period_k, y0, run: MapRun, iterations, residual):
    """A :class:`PeriodicOrbit` from a converged map evaluation at y0.

    The neutral directions are found from the run's extremes and the orbit replaced by the
    family's centred member (:func:`center_neutral`; the Poincare states move with it);
    the multipliers are the reduced ones.

    Parameters
    ----------
    model : DynamicModel
        The model.
    speed : float
        Input speed [rpm] (Omega for an oscillator).
    omega : float
        Excitation frequency w_m [rad/s].
    period_k : int
        Period in units of the excitation period P.
    y0 : array_like, shape (2 ndof,)
        The converged start state.
    run : MapRun
        The map evaluation at ``y0``, with ``Phi``.
    iterations : int
        Newton iterations taken.
    residual : float
        Final scaled residual.

    Returns
    -------
    PeriodicOrbit
        The orbit.
    """
    W = neutral_basis(model.system, run.x_max, run.x_min)
    y_old = np.array(y0, dtype=float)
    y0, x_max, x_min = center_neutral(model.system, y_old, run.x_max, run.x_min, W)
    poinc = run.poincare + (y0 - y_old)[None, :]  # the whole orbit moves by the shift
    return PeriodicOrbit(
        speed=float(speed),
        omega=float(omega),
        period_k=int(period_k),
        n_periods=run.poincare.shape[0] - 1,
        y0=np.array(y0, dtype=float),
        monodromy=run.Phi,
        multipliers=reduced_multipliers(run.Phi, W),
        all_multipliers=np.linalg.eigvals(run.Phi),
        neutral=W,
        x_max=x_max,
        x_min=x_min,
        poincare=poinc,
        iterations=int(iterations),
        residual=float(residual),
        stats=dict(run.stats),
    )


def _scaled_norm(r, scale):
    return float(np.max(np.abs(r / scale)))


def newton_step(Phi, r, W, scale, extra_rows=None, extra_rhs=None):
    """One Newton correction of the periodic-orbit equation r(y) = phi(y) - y = 0.

    Solves (Phi - I) dy = -r in the scaled unknowns z = y / scale, bordered by W' dy = 0
    (the neutral family is pinned) and optional extra rows (the arclength condition), as
    one least-squares system.

    Parameters
    ----------
    Phi : ndarray, shape (n, n)
        Monodromy matrix at y.
    r : ndarray, shape (n,)
        Residual phi(y) - y (q [m], q' [m/s]).
    W : ndarray, shape (n, r)
        Neutral directions (:func:`neutral_basis`; r may be 0).
    scale : ndarray, shape (n,)
        State scales (:func:`state_scales`).
    extra_rows : ndarray, shape (m, n), optional
        Further equations in the scaled unknowns.
    extra_rhs : ndarray, shape (m,), optional
        Their right-hand sides.

    Returns
    -------
    ndarray, shape (n,)
        The correction dy, unscaled.
    """
    n = Phi.shape[0]
    S = np.diag(scale)
    Si = np.diag(1.0 / scale)
    A = Si @ (Phi - np.eye(n)) @ S
    rhs = -r / scale
    rows = [A]
    vals = [rhs]
    if W.shape[1]:
        Ws = W * scale[:, None]  # W' y = 0 in the scaled unknowns, rows normalised
        rows.append((Ws / np.linalg.norm(Ws, axis=0)[None, :]).T)
        vals.append(np.zeros(W.shape[1]))
    if extra_rows is not None:
        rows.append(extra_rows)
        vals.append(extra_rhs)
    M = np.vstack(rows)
    b = np.concatenate(vals)
    dz = np.linalg.lstsq(M, b, rcond=None)[0]
    return dz * scale


def shoot(
    model,
    speed: float,
    y0=None,
    period_k: int = 1,
    n_per: int = DEFAULT_STEPS,
    tol: float = 1e-9,
    max_iter: int = 30,
    s0: float = 0.0,
    transient_periods: int = 0,
    events: bool = True,
) -> PeriodicOrbit:
    """Periodic orbit at a fixed speed by Newton on the Poincare map.

    Newton on r(y0) = phi(y0) - y0 with (Phi - I) dy = -r (:func:`newton_step`) and a
    backtracking line search on the scaled residual (the step halved until the residual
    decreases, at most 6 times, down to 1/64). Converged when max |r_i / scale_i| <= tol
    + 1e-12 max |y_i / scale_i| (the relative part covers the round-off of large
    coordinates, e.g. the soft carrier anchor).

    Parameters
    ----------
    model : DynamicModel
        The model.
    speed : float
        Input speed [rpm] (Omega for ``kind: oscillator``).
    y0 : array_like, shape (2 ndof,), optional
        Start (default: the static equilibrium after ``transient_periods`` periods).
    period_k : int, optional
        Period in units of the excitation period P (default 1).
    n_per : int, optional
        Steps per excitation period (default 64).
    tol : float, optional
        Absolute part of the convergence test, in the scaled variables (default 1e-9).
    max_iter : int, optional
        Newton iterations (default 30).
    s0 : float, optional
        Excitation phase of the Poincare section [mesh cycles] (default 0).
    transient_periods : int, optional
        Excitation periods integrated from the static state before Newton when ``y0`` is
        not given (default 0).
    events : bool, optional
        Locate dead-zone crossings inside the steps (:func:`poincare_map`; default True).

    Returns
    -------
    PeriodicOrbit
        The converged orbit with its multipliers.

    Raises
    ------
    ShootingError
        If Newton does not converge in ``max_iter`` iterations (with the last residuals).
    """
    sysm = system_at(model, speed)
    omega = float(model.excitation_omega(speed))
    P = orbit_period_cycles(model, period_k)
    if y0 is None:
        q0, v0 = model.static_state()
        y0 = np.concatenate((q0, v0))
        if transient_periods:
            y0 = poincare_map(sysm, omega, y0, s0, int(transient_periods), n_per, jacobian=False).y
    y = np.array(y0, dtype=float)
    scale = state_scales(model, omega)
    history = []
    for it in range(max_iter + 1):
        run = poincare_map(sysm, omega, y, s0, P, n_per, events=events)
        r = run.y - y
        res = _scaled_norm(r, scale)
        history.append(res)
        if res <= tol + 1e-12 * float(np.max(np.abs(y / scale))):
            return make_orbit(model, speed, omega, period_k, y, run, it, res)
        if it == max_iter:
            break
        W = neutral_basis(sysm, run.x_max, run.x_min)
        dy = newton_step(run.Phi, r, W, scale)
        lam = 1.0
        for _ in range(8):
            yt = y + lam * dy
            rt = poincare_map(sysm, omega, yt, s0, P, n_per, jacobian=False, events=events).y
            rt = rt - yt
            if _scaled_norm(rt, scale) < res or lam < 0.02:
                break
            lam *= 0.5
        y = yt
    hist = ', '.join(f'{h:.2e}' for h in history[-5:])
    raise ShootingError(
        f'shooting at speed {speed:g} (period {period_k}) did not converge in {max_iter} '
        f'Newton iterations: scaled residuals ... {hist} (tolerance {tol:g})'
    )
