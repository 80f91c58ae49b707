"""Time integrators for :class:`planetary_monitor.gearbox.model.SpringSystem` models.

Two integrators of the same equations of motion (model module docstring):

- the FAST fixed-step integrator (``method='trbdf2'``, default): compiled (numba,
  ``cache=True``, ``nogil=True``) TR-BDF2, L-stable and second order, with a fixed number
  of steps per excitation (mesh) period (``DEFAULT_STEPS`` = 64), so its cost per mesh
  period does not depend on the speed or the excitation convention. Each implicit stage
  is solved by semismooth Newton with the exact piecewise Jacobian of the dead zones
  (:func:`trbdf2_stage`). ``method='rk4'``: a compiled classical RK4 kernel whose step is at
  most ``safety`` x the RK4 stability limit of the linearised system
  (:func:`stable_step`, ~4.3 us for the paper's data), kept as an independent check.
  Batches of trajectories (speeds, parameter sets, the up and down branches of a sweep)
  run in parallel threads: the kernels release the GIL (:func:`run_batch`).
- the adaptive high-accuracy REFERENCE: scipy ``solve_ivp`` (DOP853 by default, tight
  tolerances) on :func:`planetary_monitor.gearbox.model.reference_rhs`, the plain-numpy
  right-hand side of the same arrays (:func:`integrate_reference`).

docs/model.md ("Numerical method") gives the measurements behind the choice: the system
is stiff (a real eigenvalue near -6e5 1/s from the mesh damping on light translational
coordinates), explicit RK4 is accurate but pays ~1.5 ms per mesh period at 1000 rpm,
the trapezoidal / generalised-alpha family gains energy at contact release, TR-BDF2
does neither.

:func:`simulate` integrates arbitrary time histories block by block with continuity
of state and excitation phase (:class:`SimState`).
"""

from __future__ import annotations

import math
import os
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp

from planetary_monitor.docstrings import fill_doc
from planetary_monitor.gearbox.model import (
    BacklashOscillator,
    SpringSystem,
    reference_rhs,
    spring_state,
)
from planetary_monitor.units import TWO_PI

__all__ = [
    'SimState',
    'SimResult',
    'stable_step',
    'steps_per_period',
    'integrate_periods',
    'run_batch',
    'integrate_reference',
    'simulate',
    'rk4_stability_radius',
    'default_workers',
    'warm_up',
    # the compiled kernels that gearbox.shooting shares
    'time_functions',
    'split_kernel_args',
    'accelerations',
    'track_step',
    'reset_extrema',
    'trbdf2_stage',
]


#: numpydoc entries of the compiled kernels (see
#: :func:`~planetary_monitor.docstrings.fill_doc`): the spring arrays of
#: :func:`split_kernel_args` and the time functions of :func:`time_functions`.
_DOC = {
    'spring_system': """\
gptr, gidx, gval : ndarray
    The spring geometry g_j in compressed rows: spring j's entries are
    ``gval[gptr[j]:gptr[j + 1]]`` at DOFs ``gidx[gptr[j]:gptr[j + 1]]``.
minv : ndarray, shape (nd,)
    Inverse masses (inertias) of the DOFs.
damp : ndarray, shape (ns,)
    Damping of each spring.
clr : ndarray, shape (ns,)
    Half-clearance b_j of each spring (0: no dead zone).
kt, et, edt : ndarray, shape (ns,)
    Stiffness, transmission error and its rate of each spring at the time
    (:func:`time_functions`).
ft : ndarray, shape (nd,)
    External force on each DOF at the time.""",
}


# --------------------------------------------------------------------------- kernel
@njit(cache=True, nogil=True, error_model='numpy')
def time_functions(s, omega, tf, cl, sl, kt, et, edt, ft):
    """Time functions at excitation phase ``s``: stiffness ``kt``, transmission error ``et``
    and its rate ``edt`` per spring, external force ``ft`` per DOF (compiled kernel, shared
    with :mod:`planetary_monitor.gearbox.shooting`). Same maths as
    :func:`planetary_monitor.gearbox.model.reference_rhs`.

    Parameters
    ----------
    s : float
        Excitation (mesh) phase [periods].
    omega : float
        Excitation angular frequency [rad/s] (``edt = e0 omega de/dphi``).
    tf : tuple of ndarray
        The time-function arrays of ``SpringSystem.kernel_args`` (kmean, kc ... fwid), as
        :func:`split_kernel_args` returns them.
    cl, sl : ndarray
        Work arrays (at least max(L, 1)): cos and sin of ``l 2 pi s``.
    kt, et, edt : ndarray, shape (ns,)
        Out: stiffness, transmission error and its rate of each spring.
    ft : ndarray, shape (nd,)
        Out: external force on each DOF.
    """
    kmean, kc, ks, e0, ec, es, f0, fc, fs, nh, fsp, fsev, fper, fcen, fwid = tf
    L = kc.shape[1]
    ns = kmean.shape[0]
    nd = f0.shape[0]
    if L > 0:
        ph = TWO_PI * s
        c1 = math.cos(ph)
        s1 = math.sin(ph)
        cl[0] = c1
        sl[0] = s1
        for ell in range(1, L):
            cl[ell] = cl[ell - 1] * c1 - sl[ell - 1] * s1
            sl[ell] = sl[ell - 1] * c1 + cl[ell - 1] * s1
    for j in range(ns):
        if nh[j] == 0:
            kt[j] = kmean[j]
            et[j] = e0[j]
            edt[j] = 0.0
            continue
        a = 1.0
        e = 1.0
        ed = 0.0
        for ell in range(nh[j]):
            a += kc[j, ell] * cl[ell] - ks[j, ell] * sl[ell]
            e += ec[j, ell] * sl[ell] + es[j, ell] * cl[ell]
            ed += (ell + 1) * (ec[j, ell] * cl[ell] - es[j, ell] * sl[ell])
        kt[j] = kmean[j] * a
        et[j] = e0[j] * e
        edt[j] = e0[j] * omega * ed
    for f in range(fsp.shape[0]):
        per = fper[f]
        x = (s - fcen[f] + 0.5 * per) % per - 0.5 * per
        w = fwid[f]
        u = (abs(x) - 0.25 * w) / (0.5 * w)
        if u <= 0.0:
            win = 1.0
        elif u >= 1.0:
            win = 0.0
        else:
            win = 0.5 * (1.0 + math.cos(math.pi * u))
        kt[fsp[f]] *= 1.0 - fsev[f] * win
    for i in range(nd):
        ft[i] = f0[i]
    for ell in range(L):
        for i in range(nd):
            if fc[ell, i] != 0.0 or fs[ell, i] != 0.0:
                ft[i] += fc[ell, i] * cl[ell] - fs[ell, i] * sl[ell]


@njit(cache=True, nogil=True, error_model='numpy')
def split_kernel_args(sa):
    """The arrays of ``SpringSystem.kernel_args()`` as the compiled kernels take them
    (shared with :mod:`planetary_monitor.gearbox.shooting`).

    Parameters
    ----------
    sa : tuple of ndarray
        ``SpringSystem.kernel_args()``.

    Returns
    -------
    tuple
        ``(gptr, gidx, gval, minv, damp, clr, tf)``: the spring arrays of
        :func:`accelerations` / :func:`trbdf2_stage` and the time-function tuple ``tf`` of
        :func:`time_functions`.
    """
    tf = (sa[4], sa[7], sa[8], sa[9], sa[10], sa[11], sa[12], sa[13], sa[14], sa[15], sa[16])
    tf = tf + (sa[17], sa[18], sa[19], sa[20])
    return sa[0], sa[1], sa[2], sa[3], sa[5], sa[6], tf


@njit(cache=True, nogil=True, error_model='numpy')
def _time_work(L, ns, nd):
    """Zeroed work arrays of :func:`time_functions`: cl, sl (max(L, 1)), kt, et, edt (ns),
    ft (nd)."""
    return (
        np.zeros(max(L, 1)),
        np.zeros(max(L, 1)),
        np.zeros(ns),
        np.zeros(ns),
        np.zeros(ns),
        np.zeros(nd),
    )


@njit(cache=True, nogil=True, error_model='numpy')
@fill_doc(_DOC)
def accelerations(q, v, acc, xout, gptr, gidx, gval, minv, damp, clr, kt, et, edt, ft):
    """``acc = q''`` of the equations of motion for given time functions, and the spring
    deflections ``xout = g_j . q - e_j`` (compiled kernel, shared with
    :mod:`planetary_monitor.gearbox.shooting`).

    ``q'' = M^-1 (f - sum_j g_j (k_j dz(x_j) + c_j (g_j . v - e'_j)))`` with the dead zone
    ``dz(x) = x - b`` above ``b``, ``x + b`` below ``-b``, 0 between.

    Parameters
    ----------
    q, v : ndarray, shape (nd,)
        DOF displacements and velocities.
    acc : ndarray, shape (nd,)
        Out: the accelerations.
    xout : ndarray, shape (ns,)
        Out: the spring deflections.
    {spring_system}
    """
    ns = kt.shape[0]
    nd = q.shape[0]
    for i in range(nd):
        acc[i] = ft[i]
    for j in range(ns):
        d = 0.0
        dv = 0.0
        for p in range(gptr[j], gptr[j + 1]):
            d += gval[p] * q[gidx[p]]
            dv += gval[p] * v[gidx[p]]
        x = d - et[j]
        b = clr[j]
        if x > b:
            fd = x - b
        elif x < -b:
            fd = x + b
        else:
            fd = 0.0
        F = kt[j] * fd + damp[j] * (dv - edt[j])
        xout[j] = x
        for p in range(gptr[j], gptr[j + 1]):
            acc[gidx[p]] -= F * gval[p]
    for i in range(nd):
        acc[i] *= minv[i]


@njit(cache=True, nogil=True, error_model='numpy')
def track_step(kk, track, x1, xm1, xm2, xmax, xmin, n_per, poinc, ip, q, v):
    """The per-step bookkeeping of the integration kernels at step ``kk`` (compiled kernel,
    shared with :mod:`planetary_monitor.gearbox.shooting`): running extrema of the tracked
    deflections, refined by the parabola through the last three samples, and a Poincaré
    sample every ``n_per`` steps.

    Parameters
    ----------
    kk : int
        The step index since the extrema were reset.
    track : ndarray of int
        The springs whose deflections are tracked.
    x1 : ndarray, shape (ns,)
        The spring deflections at the step.
    xm1, xm2 : ndarray, shape (n_track,)
        In/out: the tracked deflections one and two steps before.
    xmax, xmin : ndarray, shape (n_track,)
        In/out: their running maximum and minimum.
    n_per : int
        Steps per excitation period.
    poinc : ndarray, shape (n_periods, 2 nd)
        Out: the Poincaré samples ``(q, v)``, one row per period.
    ip : int
        The next row of ``poinc``.
    q, v : ndarray, shape (nd,)
        The state at the step.

    Returns
    -------
    int
        The next row of ``poinc``.
    """
    nd = q.shape[0]
    for i in range(track.shape[0]):
        x = x1[track[i]]
        if kk >= 2:
            y0 = xm2[i]
            y1 = xm1[i]
            den = y0 - 2.0 * y1 + x
            if y1 >= y0 and y1 >= x:
                ext = y1 + (0.125 * (y0 - x) * (y0 - x) / den if den < 0.0 else 0.0)
                if ext > xmax[i]:
                    xmax[i] = ext
            if y1 <= y0 and y1 <= x:
                ext = y1 + (0.125 * (y0 - x) * (y0 - x) / den if den > 0.0 else 0.0)
                if ext < xmin[i]:
                    xmin[i] = ext
        if x > xmax[i]:
            xmax[i] = x
        if x < xmin[i]:
            xmin[i] = x
        xm2[i] = xm1[i]
        xm1[i] = x
    if kk % n_per == 0 and ip < poinc.shape[0]:
        for i in range(nd):
            poinc[ip, i] = q[i]
            poinc[ip, nd + i] = v[i]
        ip += 1
    return ip


@njit(cache=True, nogil=True, error_model='numpy')
def reset_extrema(xmax, xmin):
    """Reset running extrema (``xmax`` to -1e300, ``xmin`` to +1e300; compiled kernel,
    shared with :mod:`planetary_monitor.gearbox.shooting`).

    Parameters
    ----------
    xmax, xmin : ndarray
        The extrema, overwritten.
    """
    for i in range(xmax.shape[0]):
        xmax[i] = -1e300
        xmin[i] = 1e300


@njit(cache=True, nogil=True, error_model='numpy')
def _hermite_samples(k, tau, it, samples, h, q, v, a, qn, vn, an):
    """Samples at the requested step times ``tau`` inside [k, k+1): cubic Hermite on
    (q, v) and (v, a) between the states of steps k and k+1. Returns the next sample index."""
    nd = q.shape[0]
    while it < tau.shape[0] and tau[it] < k + 1 - 1e-9:
        th = tau[it] - k
        if th < 0.0:
            th = 0.0
        h00 = (1.0 + 2.0 * th) * (1.0 - th) * (1.0 - th)
        h10 = th * (1.0 - th) * (1.0 - th)
        h01 = th * th * (3.0 - 2.0 * th)
        h11 = th * th * (th - 1.0)
        for i in range(nd):
            samples[it, i] = h00 * q[i] + h10 * h * v[i] + h01 * qn[i] + h11 * h * vn[i]
            samples[it, nd + i] = h00 * v[i] + h10 * h * a[i] + h01 * vn[i] + h11 * h * an[i]
        it += 1
    return it


@njit(cache=True, nogil=True, error_model='numpy')
def _end_samples(k, tau, it, samples, q, v):
    """Samples requested at the last step time k: the state itself. Returns the next index."""
    nd = q.shape[0]
    while it < tau.shape[0] and tau[it] <= k + 1e-9:
        for i in range(nd):
            samples[it, i] = q[i]
            samples[it, nd + i] = v[i]
        it += 1
    return it


@njit(cache=True, nogil=True, error_model='numpy')
def _rk4_run(
    q,
    v,
    s0,
    omega,
    h,
    n_per,
    n_steps,
    k_track,
    track,
    tau,
    xmax,
    xmin,
    poinc,
    samples,
    sa,
):
    """n_steps classical RK4 steps of size h from phase s0 (in place on q, v); the phase
    advances by omega h / 2 pi per step, and n_per steps make one 'period' (bookkeeping).

    Tracking (steps >= k_track): parabola-refined max/min of x = g.q - e of the springs in
    ``track`` (xmax, xmin) and the state (q, v) every n_per steps (poinc rows).
    ``tau``: sorted sample positions in units of steps from the start; states there (cubic
    Hermite inside a step) go to ``samples``. Returns the number of samples written.
    """
    gptr, gidx, gval, minv, damp, clr, tf = split_kernel_args(sa)
    nd = q.shape[0]
    ns = clr.shape[0]
    L = tf[1].shape[1]
    nt = track.shape[0]
    ds = omega * h / (TWO_PI)
    cl, sl, kt, et, edt, ft = _time_work(L, ns, nd)
    x1 = np.zeros(ns)
    xw = np.zeros(ns)
    a1 = np.zeros(nd)
    a2 = np.zeros(nd)
    a3 = np.zeros(nd)
    a4 = np.zeros(nd)
    qt = np.zeros(nd)
    vt = np.zeros(nd)
    v2 = np.zeros(nd)
    v3 = np.zeros(nd)
    qn = np.zeros(nd)
    vn = np.zeros(nd)
    an = np.zeros(nd)
    xm1 = np.zeros(nt)
    xm2 = np.zeros(nt)
    reset_extrema(xmax, xmin)
    it = 0
    ip = 0
    time_functions(s0, omega, tf, cl, sl, kt, et, edt, ft)
    accelerations(q, v, a1, x1, gptr, gidx, gval, minv, damp, clr, kt, et, edt, ft)
    for k in range(n_steps + 1):
        # --- bookkeeping at the state of step k (a1, x1 are q'' and x there)
        if k >= k_track:
            ip = track_step(k - k_track, track, x1, xm1, xm2, xmax, xmin, n_per, poinc, ip, q, v)
        if k == n_steps:
            it = _end_samples(k, tau, it, samples, q, v)
            break
        s = s0 + k * ds
        # --- one RK4 step
        for i in range(nd):
            qt[i] = q[i] + 0.5 * h * v[i]
            v2[i] = v[i] + 0.5 * h * a1[i]
        time_functions(s + 0.5 * ds, omega, tf, cl, sl, kt, et, edt, ft)
        accelerations(qt, v2, a2, xw, gptr, gidx, gval, minv, damp, clr, kt, et, edt, ft)
        for i in range(nd):
            qt[i] = q[i] + 0.5 * h * v2[i]
            v3[i] = v[i] + 0.5 * h * a2[i]
        accelerations(qt, v3, a3, xw, gptr, gidx, gval, minv, damp, clr, kt, et, edt, ft)
        for i in range(nd):
            qt[i] = q[i] + h * v3[i]
            vt[i] = v[i] + h * a3[i]
        s_next = s0 + (k + 1) * ds
        time_functions(s_next, omega, tf, cl, sl, kt, et, edt, ft)
        accelerations(qt, vt, a4, xw, gptr, gidx, gval, minv, damp, clr, kt, et, edt, ft)
        for i in range(nd):
            qn[i] = q[i] + h / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + vt[i])
            vn[i] = v[i] + h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i])
        accelerations(qn, vn, an, x1, gptr, gidx, gval, minv, damp, clr, kt, et, edt, ft)
        it = _hermite_samples(k, tau, it, samples, h, q, v, a1, qn, vn, an)
        for i in range(nd):
            q[i] = qn[i]
            v[i] = vn[i]
            a1[i] = an[i]
    return it


@njit(cache=True, nogil=True, error_model='numpy')
def _envelope_cholesky_solve(J, r, n, env):
    """Solve J x = r (x -> r) for SPD J whose row i has no non-zero left of column env[i]
    (envelope / skyline Cholesky: no fill outside the envelope, J overwritten by L)."""
    for j in range(n):
        inv = 0.0
        for i in range(j, n):
            if env[i] > j:
                continue
            t = J[i, j]
            k0 = env[i] if env[i] > env[j] else env[j]
            for k in range(k0, j):
                t -= J[i, k] * J[j, k]
            if i == j:
                if t <= 0.0:
                    return False
                dd = math.sqrt(t)
                J[j, j] = dd
                inv = 1.0 / dd
            else:
                J[i, j] = t * inv
    for i in range(n):
        t = r[i]
        for k in range(env[i], i):
            t -= J[i, k] * r[k]
        r[i] = t / J[i, i]
    for i in range(n - 1, -1, -1):
        t = r[i]
        for k in range(i + 1, n):
            if env[k] <= i:
                t -= J[k, i] * r[k]
        r[i] = t / J[i, i]
    return True


@njit(cache=True, nogil=True, error_model='numpy')
@fill_doc(_DOC)
def trbdf2_stage(
    qn,
    vn,
    rq,
    rv,
    d,
    A0,
    J,
    rr,
    rp,
    pinv,
    gidxp,
    env,
    acc,
    x1,
    act,
    act_used,
    stats,
    gptr,
    gidx,
    gval,
    minv,
    damp,
    clr,
    kt,
    et,
    edt,
    ft,
):
    """Solve the implicit stage y = r + d F(y) of TR-BDF2 for y = (q, v), i.e.
    M (q - rq - d rv) / d^2 = M q''(q, (q - rq) / d), by semismooth Newton with the exact
    piecewise Jacobian A0 + sum_j k_j [|x_j| > b_j] g_j g_j' (A0 = M / d^2 + C / d). The
    residual is linear in q on a fixed contact set, so the iteration stops as soon as the
    contact set of the new iterate equals the one its Jacobian was built with. On exit
    qn, vn hold the solution and acc, x1 the acceleration and spring deflections there.
    The linear algebra runs in a fill-reducing DOF order (pinv: old -> new index, gidxp =
    pinv[gidx], A0 permuted, env the envelope of the permuted Jacobian). Compiled kernel,
    shared with :mod:`planetary_monitor.gearbox.shooting`.

    Parameters
    ----------
    qn, vn : ndarray, shape (nd,)
        In: the Newton start ``qn``; out: the stage solution ``(q, v)``.
    rq, rv : ndarray, shape (nd,)
        The known parts ``rq``, ``rv`` of the stage equation.
    d : float
        The stage coefficient [s] (``gamma h / 2`` for TR-BDF2's trapezoidal stage).
    A0 : ndarray, shape (nd, nd)
        ``M / d^2 + C / d`` in the permuted order, lower envelope.
    J : ndarray, shape (nd, nd)
        Work: the Jacobian, factored in place.
    rr : ndarray, shape (nd,)
        Work vector (not used by the stage; the callers pass it).
    rp : ndarray, shape (nd,)
        Work: the Newton residual and step, in the permuted order.
    pinv : ndarray of int, shape (nd,)
        The fill-reducing order, old -> new DOF index.
    gidxp : ndarray of int
        ``pinv[gidx]``.
    env : ndarray of int, shape (nd,)
        The envelope of the permuted Jacobian: the first non-zero column of each row.
    acc : ndarray, shape (nd,)
        Out: the acceleration at the solution.
    x1 : ndarray, shape (ns,)
        Out: the spring deflections at the solution.
    act, act_used : ndarray of bool, shape (ns,)
        Work: the contact set of the iterate and the one its Jacobian was built with.
    stats : ndarray of int
        Counters, incremented: ``[0]`` Newton solves, ``[1]`` stages stopped at 12
        iterations.
    {spring_system}
    """
    nd = qn.shape[0]
    ns = kt.shape[0]
    for it in range(12):
        if it > 0:
            # cheap convergence check: deflections and contact set of the new iterate only;
            # on an unchanged contact set the residual is zero, and q'' follows exactly from
            # the stage equation itself.
            same = True
            for j in range(ns):
                dsum = 0.0
                for p in range(gptr[j], gptr[j + 1]):
                    dsum += gval[p] * qn[gidx[p]]
                xa = dsum - et[j]
                x1[j] = xa
                b = clr[j]
                a_j = (xa > b or xa < -b) if b > 0.0 else True
                act[j] = a_j
                if a_j != act_used[j]:
                    same = False
            if same:
                for i in range(nd):
                    vn[i] = (qn[i] - rq[i]) / d
                    acc[i] = (qn[i] - rq[i] - d * rv[i]) / (d * d)
                return
        for i in range(nd):
            vn[i] = (qn[i] - rq[i]) / d
        accelerations(qn, vn, acc, x1, gptr, gidx, gval, minv, damp, clr, kt, et, edt, ft)
        if it == 0:
            for j in range(ns):
                b = clr[j]
                xa = x1[j]
                act[j] = (xa > b or xa < -b) if b > 0.0 else True
        if it == 11:
            stats[1] += 1
            return
        for i in range(nd):
            rp[pinv[i]] = -((qn[i] - rq[i] - d * rv[i]) / (d * d) - acc[i]) / minv[i]
            for jj in range(env[i], i + 1):
                J[i, jj] = A0[i, jj]
        for j in range(ns):
            act_used[j] = act[j]
            if act[j]:
                kj = kt[j]
                for p in range(gptr[j], gptr[j + 1]):
                    gp = kj * gval[p]
                    ip = gidxp[p]
                    for r in range(gptr[j], gptr[j + 1]):
                        ir = gidxp[r]
                        if ir <= ip:
                            J[ip, ir] += gp * gval[r]
        _envelope_cholesky_solve(J, rp, nd, env)
        stats[0] += 1
        for i in range(nd):
            qn[i] += rp[pinv[i]]


@njit(cache=True, nogil=True, error_model='numpy')
def _trbdf2_run(
    q,
    v,
    s0,
    omega,
    h,
    n_per,
    n_steps,
    k_track,
    track,
    tau,
    xmax,
    xmin,
    poinc,
    samples,
    cdense,
    stats,
    pinv,
    gidxp,
    env,
    sa,
):
    """TR-BDF2 (Bank et al. 1985; Hosea & Shampine 1996), gamma = 2 - sqrt 2: per step a
    trapezoidal stage to t + gamma h and a BDF2 stage to t + h, both implicit with the same
    coefficient d = gamma h / 2 and solved by :func:`trbdf2_stage`. L-stable, second order. Same
    arguments and bookkeeping as _rk4_run; stats[0] += Newton solves, stats[1] += stages
    that hit the iteration cap."""
    gptr, gidx, gval, minv, damp, clr, tf = split_kernel_args(sa)
    nd = q.shape[0]
    ns = clr.shape[0]
    L = tf[1].shape[1]
    nt = track.shape[0]
    gm = 2.0 - math.sqrt(2.0)
    d = 0.5 * gm * h
    c1 = 1.0 / (gm * (2.0 - gm))
    c0 = (1.0 - gm) * (1.0 - gm) / (gm * (2.0 - gm))
    ds = omega * h / (TWO_PI)
    cl, sl, kt, et, edt, ft = _time_work(L, ns, nd)
    x1 = np.zeros(ns)
    xw = np.zeros(ns)
    act = np.zeros(ns, dtype=np.bool_)
    act_used = np.zeros(ns, dtype=np.bool_)
    acc0 = np.zeros(nd)
    acc1 = np.zeros(nd)
    accg = np.zeros(nd)
    qg = np.zeros(nd)
    vg = np.zeros(nd)
    qn = np.zeros(nd)
    vn = np.zeros(nd)
    rq = np.zeros(nd)
    rv = np.zeros(nd)
    rr = np.zeros(nd)
    J = np.zeros((nd, nd))
    A0 = np.zeros((nd, nd))
    xm1 = np.zeros(nt)
    xm2 = np.zeros(nt)
    rp = np.zeros(nd)
    for i in range(nd):
        for j in range(nd):
            if pinv[j] <= pinv[i]:
                A0[pinv[i], pinv[j]] = cdense[i, j] / d
        A0[pinv[i], pinv[i]] += 1.0 / (minv[i] * d * d)
    reset_extrema(xmax, xmin)
    it_s = 0
    ip = 0
    time_functions(s0, omega, tf, cl, sl, kt, et, edt, ft)
    accelerations(q, v, acc0, x1, gptr, gidx, gval, minv, damp, clr, kt, et, edt, ft)
    for k in range(n_steps + 1):
        if k >= k_track:
            ip = track_step(k - k_track, track, x1, xm1, xm2, xmax, xmin, n_per, poinc, ip, q, v)
        if k == n_steps:
            it_s = _end_samples(k, tau, it_s, samples, q, v)
            break
        s = s0 + k * ds
        # --- trapezoidal stage to t + gamma h
        time_functions(s + gm * ds, omega, tf, cl, sl, kt, et, edt, ft)
        for i in range(nd):
            rq[i] = q[i] + d * v[i]
            rv[i] = v[i] + d * acc0[i]
            qg[i] = q[i] + gm * h * v[i] + 0.5 * (gm * h) ** 2 * acc0[i]
        trbdf2_stage(
            qg,
            vg,
            rq,
            rv,
            d,
            A0,
            J,
            rr,
            rp,
            pinv,
            gidxp,
            env,
            accg,
            xw,
            act,
            act_used,
            stats,
            gptr,
            gidx,
            gval,
            minv,
            damp,
            clr,
            kt,
            et,
            edt,
            ft,
        )
        # --- BDF2 stage to t + h
        time_functions(s + ds, omega, tf, cl, sl, kt, et, edt, ft)
        for i in range(nd):
            rq[i] = c1 * qg[i] - c0 * q[i]
            rv[i] = c1 * vg[i] - c0 * v[i]
            qn[i] = q[i] + h * v[i] + 0.5 * h * h * accg[i]
        trbdf2_stage(
            qn,
            vn,
            rq,
            rv,
            d,
            A0,
            J,
            rr,
            rp,
            pinv,
            gidxp,
            env,
            acc1,
            x1,
            act,
            act_used,
            stats,
            gptr,
            gidx,
            gval,
            minv,
            damp,
            clr,
            kt,
            et,
            edt,
            ft,
        )
        it_s = _hermite_samples(k, tau, it_s, samples, h, q, v, acc0, qn, vn, acc1)
        for i in range(nd):
            q[i] = qn[i]
            v[i] = vn[i]
            acc0[i] = acc1[i]
    return it_s


@njit(cache=True, nogil=True, error_model='numpy')
def _rhs_into(
    s,
    omega,
    q,
    v,
    acc,
    cl,
    sl,
    kt,
    et,
    edt,
    ft,
    xw,
    sa,
):
    """acc = q'' at (s, q, v) with caller-provided work arrays (compiled_rhs)."""
    gptr, gidx, gval, minv, damp, clr, tf = split_kernel_args(sa)
    time_functions(s, omega, tf, cl, sl, kt, et, edt, ft)
    accelerations(q, v, acc, xw, gptr, gidx, gval, minv, damp, clr, kt, et, edt, ft)


@njit(cache=True, nogil=True, error_model='numpy')
def _rhs_kernel(
    s,
    omega,
    q,
    v,
    acc,
    xout,
    sa,
):
    """Test hook: one evaluation of the compiled right-hand side."""
    gptr, gidx, gval, minv, damp, clr, tf = split_kernel_args(sa)
    cl, sl, kt, et, edt, ft = _time_work(tf[1].shape[1], clr.shape[0], q.shape[0])
    time_functions(s, omega, tf, cl, sl, kt, et, edt, ft)
    accelerations(q, v, acc, xout, gptr, gidx, gval, minv, damp, clr, kt, et, edt, ft)


def kernel_rhs(system: SpringSystem, s: float, omega: float, q: np.ndarray, v: np.ndarray):
    """(q'', x) from the compiled kernel (for tests against :func:`reference_rhs`)."""
    acc = np.zeros(system.ndof)
    x = np.zeros(system.n_springs)
    _rhs_kernel(
        float(s),
        float(omega),
        np.ascontiguousarray(q, dtype=float),
        np.ascontiguousarray(v, dtype=float),
        acc,
        x,
        system.kernel_args(),
    )
    return acc, x


# --------------------------------------------------------------------------- step size
def _rk4_R(z):
    return 1.0 + z + z * z / 2.0 + z**3 / 6.0 + z**4 / 24.0


def rk4_stability_radius(lam: complex) -> float:
    """Largest step h with |R(h lam)| <= 1 on the whole segment [0, h lam] for classical RK4.

    R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 is the RK4 stability function; the radius is found
    by marching along the ray z = r lam / |lam| in steps of 0.01 to the first exit from the
    stability region and bisecting (60 halvings) on that interval.

    Parameters
    ----------
    lam : complex
        An eigenvalue of the linearised system [1/s].

    Returns
    -------
    float
        The step limit [s]; ``inf`` for lam = 0 or when the ray stays inside the region up
        to |z| = 4 (the imaginary-axis reach of RK4 is 2.83, the real one 2.79).
    """
    lam = complex(lam)
    if abs(lam) == 0.0:
        return math.inf
    u = lam / abs(lam)
    # march out to the first exit, then bisect
    r, dr = 0.0, 0.01
    while r < 4.0:
        if abs(_rk4_R((r + dr) * u)) > 1.0 + 1e-12:
            break
        r += dr
    else:
        return math.inf
    lo, hi = r, r + dr
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if abs(_rk4_R(mid * u)) > 1.0 + 1e-12:
            hi = mid
        else:
            lo = mid
    return lo / abs(lam)


_STEP_CACHE: dict = {}


def stable_step(system: SpringSystem) -> float:
    """RK4 stability limit [s] of a spring system, linearised.

    The smallest :func:`rk4_stability_radius` over the eigenvalues of the first-order system
    matrix [[0, I], [-M^-1 K, -M^-1 C]], for K with every spring engaged and with the
    dead-zone springs disengaged, each at the mean and at the peak mesh stiffness
    (``SpringSystem.state_matrix``). Cached per system object.

    Parameters
    ----------
    system : SpringSystem
        The flattened model.

    Returns
    -------
    float
        The step limit [s] (about 4.3 us for dong2021; docs/model.md).
    """
    key = id(system)
    hit = _STEP_CACHE.get(key)
    if hit is not None and hit[0] is system:
        return hit[1]
    h = math.inf
    for contact in ('all', 'free'):
        for stiff in ('mean', 'max'):
            for lam in np.linalg.eigvals(system.state_matrix(contact, stiff)):
                if abs(lam) > 1e-9:
                    h = min(h, rk4_stability_radius(lam))
    _STEP_CACHE[key] = (system, h)
    return h


#: fraction of the RK4 stability limit used by default (docs/model.md: accuracy study)
DEFAULT_SAFETY = 0.8


def steps_per_period(
    system: SpringSystem,
    omega: float,
    safety: float = DEFAULT_SAFETY,
    multiple_of: int = 1,
    min_steps: int = 32,
) -> int:
    """Steps per excitation period that keep RK4 within its stability limit.

    n = max(ceil(T / (safety h_s)), min_steps) rounded up to a multiple of ``multiple_of``,
    with T = 2 pi / omega and h_s = :func:`stable_step`.

    Parameters
    ----------
    system : SpringSystem
        The flattened model.
    omega : float
        Excitation frequency w_m [rad/s].
    safety : float, optional
        Fraction of the stability limit used (default 0.8).
    multiple_of : int, optional
        The count is rounded up to a multiple of this (samples per period), default 1.
    min_steps : int, optional
        Lower bound (default 32).

    Returns
    -------
    int
        Steps per period.
    """
    T = TWO_PI / omega
    n = max(int(math.ceil(T / (safety * stable_step(system)))), int(min_steps))
    m = max(1, int(multiple_of))
    return int(math.ceil(n / m) * m)


# --------------------------------------------------------------------------- driver
@dataclass
class PeriodRun:
    """Output of :func:`integrate_periods` (one trajectory)."""

    q: np.ndarray  # final state
    v: np.ndarray
    s: float  # final excitation phase [cycles]
    x_max: np.ndarray  # (n_track,) over the tracked window [m]
    x_min: np.ndarray
    poincare: np.ndarray  # (n_kept + 1, 2 ndof) states at period boundaries
    samples: np.ndarray  # (n_samples, 2 ndof)
    n_per: int
    dt: float


#: default method of the fast integrator and its steps per excitation period
DEFAULT_METHOD = 'trbdf2'
DEFAULT_STEPS = 64


def integrate_periods(
    system: SpringSystem,
    omega: float,
    q0,
    v0,
    s0: float,
    n_periods: int,
    kept_periods: int | None = None,
    track: Sequence[int] = (),
    samples_per_period: int = 0,
    n_per: int | None = None,
    method: str = DEFAULT_METHOD,
    safety: float = DEFAULT_SAFETY,
) -> PeriodRun:
    """Integrate whole excitation periods with a compiled fixed-step kernel.

    Solves M q'' = F(s) - sum_j [k_j(s) f_b(g_j.q - e_j(s)) + c_j (g_j.q' - e_j'(s))] g_j
    (docs/model.md, "The model as implemented") from (q0, v0) at phase s0 over
    ``n_periods`` periods T = 2 pi / omega, the phase advancing as s = s0 + omega t / 2 pi.
    Over the last ``kept_periods`` periods it tracks the extremes of x = g.q - e of the
    ``track`` springs (parabola-refined between steps), the state at every period boundary
    and, optionally, ``samples_per_period`` uniform samples per period (cubic Hermite
    between steps).

    Parameters
    ----------
    system : SpringSystem
        The flattened model.
    omega : float
        Excitation frequency w_m [rad/s].
    q0, v0 : array_like, shape (ndof,)
        Initial coordinates [m] and velocities [m/s] (u = r theta for rotations).
    s0 : float
        Initial excitation phase [mesh cycles].
    n_periods : int
        Periods to integrate.
    kept_periods : int, optional
        Periods tracked at the end (default all).
    track : sequence of int, optional
        Indices of the springs whose extremes are tracked.
    samples_per_period : int, optional
        Uniform samples per tracked period (default 0: none).
    n_per : int, optional
        Steps per period: TR-BDF2 default ``DEFAULT_STEPS`` (64) rounded up to a multiple of
        ``samples_per_period``; RK4 default from :func:`steps_per_period`.
    method : {'trbdf2', 'rk4'}, optional
        Kernel (default TR-BDF2: L-stable, second order, semismooth Newton per stage).
    safety : float, optional
        RK4 only: fraction of the stability limit (default 0.8).

    Returns
    -------
    PeriodRun
        Final state and phase, extremes x_max / x_min [m] of the tracked springs, Poincare
        states (kept + 1, 2 ndof), samples (n, 2 ndof), steps per period and step [s].

    Raises
    ------
    ValueError
        If ``method`` is unknown.
    """
    n_periods = int(n_periods)
    kept = n_periods if kept_periods is None else int(min(kept_periods, n_periods))
    spp = int(samples_per_period)
    mult = spp if spp > 0 else 1
    if n_per is None:
        if method == 'rk4':
            n_per = steps_per_period(system, omega, safety, multiple_of=mult)
        else:
            n_per = int(math.ceil(DEFAULT_STEPS / mult) * mult)
    n_per = int(n_per)
    q = np.array(q0, dtype=float)
    v = np.array(v0, dtype=float)
    track = np.asarray(track, dtype=np.int64)
    k_track = (n_periods - kept) * n_per
    xmax = np.zeros(len(track))
    xmin = np.zeros(len(track))
    poinc = np.zeros((kept + 1, 2 * system.ndof))
    if spp > 0:
        tau = k_track + np.arange(kept * spp) * (n_per / spp)
    else:
        tau = np.zeros(0)
    samples = np.zeros((len(tau), 2 * system.ndof))
    h = TWO_PI / omega / n_per
    _run_kernel(
        method,
        system,
        q,
        v,
        float(s0),
        float(omega),
        h,
        n_per,
        n_periods * n_per,
        k_track,
        track,
        tau,
        xmax,
        xmin,
        poinc,
        samples,
    )
    return PeriodRun(q, v, float(s0) + n_periods, xmax, xmin, poinc, samples, n_per, h)


def _run_kernel(
    method,
    system,
    q,
    v,
    s0,
    omega,
    h,
    n_per,
    n_steps,
    k_track,
    track,
    tau,
    xmax,
    xmin,
    poinc,
    samples,
):
    """Dispatch to a compiled kernel; returns [Newton solves, capped stages] (zeros for rk4)."""
    stats = np.zeros(2, dtype=np.int64)
    n_per, n_steps, k_track = int(n_per), int(n_steps), int(k_track)
    # the arguments both kernels take first, in their order
    run = (q, v, s0, omega, h, n_per, n_steps, k_track, track, tau, xmax, xmin, poinc, samples)
    if method == 'rk4':
        _rk4_run(*run, system.kernel_args())
    elif method == 'trbdf2':
        pinv, gidxp, env = system.solve_ordering
        _trbdf2_run(*run, system.damping_matrix, stats, pinv, gidxp, env, system.kernel_args())
    else:
        raise ValueError(f"method must be 'trbdf2' or 'rk4', got {method!r}")
    return stats


def default_workers() -> int:
    """Threads for batches: PLANETARY_MONITOR_THREADS, else min(2, cpu count)."""
    env = os.environ.get('PLANETARY_MONITOR_THREADS')
    if env:
        return max(1, int(env))
    return max(1, min(2, os.cpu_count() or 1))


def run_batch(jobs: Sequence[Callable[[], object]], workers: int | None = None) -> list:
    """Run independent jobs on a thread pool, results in order.

    The compiled kernels release the GIL, so trajectories (speeds, parameter sets, the two
    branches of a sweep) run in parallel threads.

    Parameters
    ----------
    jobs : sequence of callable
        Callables without arguments.
    workers : int, optional
        Threads (default :func:`default_workers`: ``PLANETARY_MONITOR_THREADS``, else
        min(2, cpus)); with one worker or one job the jobs run inline.

    Returns
    -------
    list
        The jobs' return values, in the order of ``jobs``.
    """
    workers = default_workers() if workers is None else max(1, int(workers))
    if workers == 1 or len(jobs) <= 1:
        return [job() for job in jobs]
    with ThreadPoolExecutor(max_workers=min(workers, len(jobs))) as ex:
        return list(ex.map(lambda job: job(), jobs))


_WARM = threading.Lock()
_warmed = False


def warm_up() -> float:
    """Compile (or load from the numba cache) the kernels; returns the seconds taken."""
    global _warmed
    t = time.perf_counter()
    with _WARM:
        if not _warmed:
            sysm = BacklashOscillator().system
            for method in ('trbdf2', 'rk4'):
                integrate_periods(
                    sysm,
                    1.0,
                    [0.0],
                    [0.0],
                    0.0,
                    1,
                    track=[0],
                    samples_per_period=4,
                    n_per=8,
                    method=method,
                )
            kernel_rhs(sysm, 0.0, 1.0, np.zeros(1), np.zeros(1))
            compiled_rhs(sysm, 1.0)(0.0, np.zeros(2))
            _warmed = True
    return time.perf_counter() - t


# --------------------------------------------------------------------------- reference
@dataclass
class ReferenceRun:
    t: np.ndarray
    y: np.ndarray  # (2 ndof, len(t))
    s: np.ndarray  # phases at t
    sol: object  # scipy OdeResult
    nfev: int


def compiled_rhs(system: SpringSystem, omega: float, s0: float = 0.0, t0: float = 0.0):
    """The compiled kernel's right-hand side as a ``f(t, y)`` callable with the signature
    of :func:`planetary_monitor.gearbox.model.reference_rhs` (same equations and arrays; the tests
    check both agree to rounding). For long reference runs where the numpy version's
    per-call cost dominates."""
    args = system.kernel_args()
    nd = system.ndof
    work = (*_time_work(system.n_harmonics, system.n_springs, nd), np.zeros(system.n_springs))

    def f(t, y, *_):
        y = np.ascontiguousarray(y, dtype=float)
        out = np.empty(2 * nd)
        out[:nd] = y[nd:]
        acc = out[nd:]
        _rhs_into(s0 + omega * (t - t0) / TWO_PI, omega, y[:nd], y[nd:], acc, *work, args)
        return out

    return f


def integrate_reference(
    system: SpringSystem,
    omega: float,
    y0,
    s0: float,
    n_periods: float,
    t_eval=None,
    method: str = 'DOP853',
    rtol: float = 1e-10,
    atol: float | None = None,
    dense_output: bool = False,
    max_step: float | None = None,
    rhs: str = 'numpy',
) -> ReferenceRun:
    """Adaptive high-accuracy reference solution with scipy ``solve_ivp``.

    Integrates y' = f(t, y), y = (q, q'), of the same equations and arrays as the fast
    kernels (:func:`planetary_monitor.gearbox.model.reference_rhs`), with the phase s = s0 +
    omega t / 2 pi and the time starting at 0.

    Parameters
    ----------
    system : SpringSystem
        The flattened model.
    omega : float
        Excitation frequency w_m [rad/s].
    y0 : array_like, shape (2 ndof,)
        Initial state (q [m], q' [m/s]).
    s0 : float
        Initial excitation phase [mesh cycles].
    n_periods : float
        Duration in excitation periods 2 pi / omega.
    t_eval : array_like, optional
        Output times [s] (``solve_ivp``'s ``t_eval``).
    method : str, optional
        ``solve_ivp`` method (default ``'DOP853'``).
    rtol : float, optional
        Relative tolerance (default 1e-10).
    atol : float or array_like, optional
        Absolute tolerance; default ``rtol`` x the state's scale: max(b, e_0) over the springs
        for coordinates [m], that times omega for velocities [m/s].
    dense_output : bool, optional
        Keep ``solve_ivp``'s dense output (``ReferenceRun.sol.sol``).
    max_step : float, optional
        Largest step [s].
    rhs : {'numpy', 'compiled'}, optional
        Right-hand side: the plain-numpy :func:`reference_rhs` (default) or the compiled
        kernel's (:func:`compiled_rhs`, ~10x cheaper per call).

    Returns
    -------
    ReferenceRun
        Times ``t`` [s], states ``y`` (2 ndof, n), phases ``s`` [cycles], the scipy result and
        the number of right-hand-side calls.

    Raises
    ------
    ValueError
        If ``rhs`` is unknown.
    RuntimeError
        If ``solve_ivp`` fails.
    """
    y0 = np.asarray(y0, dtype=float)
    T = TWO_PI / omega
    t_end = n_periods * T
    if atol is None:
        n = system.ndof
        scale_q = max(
            float(np.max(np.abs(system.clearance))), float(np.max(np.abs(system.e0))), 1e-12
        )
        if scale_q <= 1e-12:
            scale_q = 1.0
        atol_v = np.concatenate((np.full(n, scale_q), np.full(n, scale_q * omega)))
        atol = rtol * atol_v
    kw = {}
    if max_step is not None:
        kw['max_step'] = max_step
    if rhs == 'numpy':
        fun, args = reference_rhs, (system, omega, s0, 0.0)
    elif rhs == 'compiled':
        fun, args = compiled_rhs(system, omega, s0, 0.0), ()
    else:
        raise ValueError("rhs must be 'numpy' or 'compiled'")
    sol = solve_ivp(
        fun,
        (0.0, t_end),
        y0,
        method=method,
        rtol=rtol,
        atol=atol,
        t_eval=t_eval,
        dense_output=dense_output,
        args=args,
        **kw,
    )
    if sol.status != 0:
        raise RuntimeError(f'reference integration failed: {sol.message}')
    return ReferenceRun(sol.t, sol.y, s0 + omega * sol.t / TWO_PI, sol, sol.nfev)


# --------------------------------------------------------------------------- simulate
@dataclass
class SimState:
    """State carried between :func:`simulate` calls.

    Attributes
    ----------
    q, v : ndarray, shape (ndof,)
        Coordinates [m] and velocities [m/s].
    phase_cycles : float, optional
        Excitation phase s [mesh cycles] (kept bounded modulo the excitation period).
    time_s : float, optional
        Time [s].
    """

    q: np.ndarray
    v: np.ndarray
    phase_cycles: float = 0.0
    time_s: float = 0.0

    def copy(self) -> SimState:
        """A deep copy (own q and v arrays)."""
        return SimState(self.q.copy(), self.v.copy(), self.phase_cycles, self.time_s)


@dataclass
class SimResult:
    """Time history from :func:`simulate`; S samples.

    Attributes
    ----------
    model : DynamicModel
        The model simulated.
    speed : float
        Input speed [rpm] (Omega for ``kind: oscillator``).
    omega : float
        Excitation frequency w_m [rad/s].
    time_s : ndarray, shape (S,)
        Sample times [s].
    phase_cycles : ndarray, shape (S,)
        Excitation phase at the samples [mesh cycles].
    q, v : ndarray, shape (ndof, S)
        Coordinates [m] and velocities [m/s].
    state : SimState
        Final state; pass it as ``initial_state`` to continue.
    dt : float
        Integration step [s].
    """

    model: object
    speed: float
    omega: float
    time_s: np.ndarray
    phase_cycles: np.ndarray
    q: np.ndarray
    v: np.ndarray
    state: SimState
    dt: float

    def mesh_deflection_m(self) -> dict:
        """Relative mesh deflections delta - e = g.q - e(s) per mesh group.

        Returns
        -------
        dict of str to ndarray, shape (N, S)
            [m] (nondimensional for ``kind: oscillator``).
        """
        e, _ = self.model.system.transmission_error(self.phase_cycles)
        x = self.model.system.G @ self.q - e
        return {name: x[idx] for name, idx in self.model.mesh_groups.items()}

    def mesh_force_n(self) -> dict:
        """Dynamic mesh forces k_j(s) f_b(delta - e) + c_j (delta' - e') per mesh group.

        Returns
        -------
        dict of str to ndarray, shape (N, S)
            [N] (nondimensional for ``kind: oscillator``).
        """
        st = spring_state(self.model.system, self.phase_cycles, self.q, self.v, self.omega)
        return {name: st['force'][idx] for name, idx in self.model.mesh_groups.items()}

    def housing_force_n(self, frame: str = 'fixed') -> np.ndarray:
        """Net force on the housing (planetary models; :meth:`NonlinearModel.housing_force`).

        Parameters
        ----------
        frame : {'fixed', 'carrier'}, optional
            Frame of the x, y components (default the fixed housing frame).

        Returns
        -------
        ndarray, shape (2, S)
            Force x, y [N].

        Raises
        ------
        GearSetError
            For the oscillator kinds, whose isolated meshes have no housing.
        """
        return self.model.housing_force(self.q, self.v, self.phase_cycles, self.speed, frame=frame)


def simulate(
    model,
    speed: float,
    duration_s: float | None = None,
    periods: float | None = None,
    initial_state: SimState | None = None,
    sample_rate_hz: float | None = None,
    samples_per_period: int | None = None,
    method: str = DEFAULT_METHOD,
    steps_per_period: int | None = None,
    safety: float = DEFAULT_SAFETY,
) -> SimResult:
    """Integrate a model at constant speed for a given time and return sampled states.

    Time histories in blocks with continuity of state and excitation phase: the phase
    advances as s(t) = s0 + w_m (t - t0) / 2 pi within a block; samples start at the
    initial time and exclude the end point, so consecutive blocks tile the time axis. The
    step is at most T / ``steps_per_period`` (TR-BDF2) or ``safety`` x the RK4 stability
    limit, shortened so that the block holds a whole number of steps; samples between steps
    are cubic Hermite interpolants.

    Parameters
    ----------
    model : DynamicModel
        The model (its ``system_for(speed)`` when it has one: centrifugal preload).
    speed : float
        Input speed [rpm] (Omega for ``kind: oscillator``).
    duration_s : float, optional
        Duration [s]; give exactly one of ``duration_s`` and ``periods``.
    periods : float, optional
        Duration in excitation periods 2 pi / w_m.
    initial_state : SimState, optional
        Start (default: the static equilibrium, phase 0, time 0).
    sample_rate_hz : float, optional
        Output sample rate [Hz]; default ``samples_per_period`` per excitation period.
    samples_per_period : int, optional
        Output samples per excitation period when no rate is given (default 32).
    method : {'trbdf2', 'rk4'}, optional
        Kernel (default TR-BDF2).
    steps_per_period : int, optional
        TR-BDF2 steps per excitation period (default 64).
    safety : float, optional
        RK4 only: fraction of the stability limit (default 0.8).

    Returns
    -------
    SimResult
        The samples and the final state.

    Raises
    ------
    ValueError
        If neither or both of ``duration_s`` and ``periods`` are given, the duration is
        negative, or ``method`` is unknown.
    """
    omega = float(model.excitation_omega(speed))
    T = TWO_PI / omega
    if (duration_s is None) == (periods is None):
        raise ValueError('give exactly one of duration_s and periods')
    duration = float(duration_s) if duration_s is not None else float(periods) * T
    if duration < 0:
        raise ValueError('duration must be >= 0')
    if initial_state is None:
        q0, v0 = model.static_state()
        initial_state = SimState(q0, v0, 0.0, 0.0)
    if method == 'rk4':
        h_max = safety * stable_step(model.system)
    else:
        h_max = T / float(steps_per_period or DEFAULT_STEPS)
    n_steps = max(1, int(math.ceil(duration / h_max - 1e-9)))
    h = duration / n_steps
    dt_s = (
        1.0 / float(sample_rate_hz)
        if sample_rate_hz is not None
        else T / float(samples_per_period or 32)
    )
    n_samp = int(math.ceil(duration / dt_s - 1e-9)) if duration > 0 else 0
    t_rel = np.arange(n_samp) * dt_s
    tau = t_rel / h if h > 0 else np.zeros(0)
    system_for = getattr(model, 'system_for', None)
    sysm = system_for(speed) if system_for is not None else model.system
    q = np.array(initial_state.q, dtype=float)
    v = np.array(initial_state.v, dtype=float)
    samples = np.zeros((n_samp, 2 * sysm.ndof))
    if duration > 0:
        _run_kernel(
            method,
            sysm,
            q,
            v,
            float(initial_state.phase_cycles),
            omega,
            h,
            n_steps,
            n_steps,
            n_steps + 1,
            np.zeros(0, dtype=np.int64),
            tau,
            np.zeros(0),
            np.zeros(0),
            np.zeros((0, 2 * sysm.ndof)),
            samples,
        )
    s_end = initial_state.phase_cycles + omega * duration / TWO_PI
    state = SimState(q, v, _wrap_phase(model, s_end), initial_state.time_s + duration)
    nd = sysm.ndof
    return SimResult(
        model,
        float(speed),
        omega,
        initial_state.time_s + t_rel,
        initial_state.phase_cycles + omega * t_rel / TWO_PI,
        samples[:, :nd].T.copy(),
        samples[:, nd:].T.copy(),
        state,
        h,
    )


def _wrap_phase(model, s: float) -> float:
    """Keep the phase bounded: modulo a period of every excitation (mesh cycle, faults,
    carrier turn)."""
    per = getattr(model, 'phase_wrap_cycles', None) or getattr(
        model, 'excitation_period_cycles', 1
    )
    return float(s % per) if per else float(s)
