"""Nonlinear lumped-parameter dynamics of a planetary stage (ROS-free).

The 3N+6-DOF (ring fixed, the seed paper) or 3N+9-DOF (ring elastic) bending-torsion
model of :mod:`planetary_monitor.gearbox.structure`, with every nonlinear and parametric
ingredient of the seed paper (Dong et al. 2021) in the sound formulation of the model
notes (docs/model.md): backlash dead zones on every mesh, support clearances, time-varying
mesh stiffness (Eq. 20), transmission error (Eq. 21) entering as delta - e, mesh damping
from damping ratios (Eq. 23), input torque with harmonics (Eq. 14), plus planet mesh
phasing, the excitation-frequency convention and local tooth faults. docs/model.md
documents the equations as implemented and every deviation from the paper.

Everything the integrators need is flattened into a :class:`SpringSystem`: a mass vector
and a list of *springs*, each with a deflection vector g (delta = g . q), a mean
stiffness, a viscous damping coefficient, a dead-zone half-width and (for meshes)
stiffness/transmission-error harmonics and fault windows. The equations of motion are

    M q'' = F(s) - sum_j [ k_j(s) f_b(g_j.q - e_j(s)) + c_j (g_j.q' - e_j'(s)) ] g_j

with f_b the dead zone of half-width b (Eq. 22) and s the excitation phase in mesh
cycles (s' = w_m / 2 pi). The same arrays drive the plain-numpy reference right-hand
side :func:`reference_rhs` and the compiled kernels of :mod:`planetary_monitor.gearbox.solvers`.

Models follow a small protocol used by :mod:`planetary_monitor.gearbox.steady_state` and
:mod:`planetary_monitor.gearbox.sweep` (:class:`DynamicModel`): ``system``, ``mesh_groups``,
``length_scale_m``, ``excitation_omega(speed)``, ``excitation_period_cycles`` and
``static_state()``. :class:`NonlinearModel` (the planetary stage) and
:class:`BacklashOscillator` (the single-DOF test oscillator) implement it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Protocol

import numpy as np

from planetary_monitor.docstrings import fill_doc
from planetary_monitor.gearbox.gearset import DYNAMIC_KINDS, GearSet, GearSetError, load_gearset
from planetary_monitor.gearbox.kinematics import kinematics
from planetary_monitor.gearbox.structure import Structure, build_structure
from planetary_monitor.units import TWO_PI

__all__ = [
    'SpringSystem',
    'DynamicModel',
    'NonlinearModel',
    'BacklashOscillator',
    'OscillatorModel',
    'MeshOscillatorModel',
    'build_model',
    'dead_zone',
    'fault_window',
    'reference_rhs',
    'spring_state',
    'static_equilibrium',
    'lcm_int',
]


# --------------------------------------------------------------------------- helpers
def dead_zone(x, b):
    """The backlash (dead-zone) function f_b of Eq. 22.

        f_b(x) = x - b  (x > b),   0  (|x| <= b),   x + b  (x < -b),

    i.e. x - clip(x, -b, b); b = 0 gives the identity (a linear spring).

    Parameters
    ----------
    x : array_like
        Relative deflection delta - e [m] (or nondimensional).
    b : float or array_like
        Half-width b >= 0 of the dead zone, in the units of x (broadcast against x).

    Returns
    -------
    ndarray
        f_b(x), in the units of x.
    """
    x = np.asarray(x, dtype=float)
    return x - np.clip(x, -b, b)


def fault_window(x, width):
    """Smooth loaded-tooth window W of a local tooth fault.

    With u = (|x| - w/4) / (w/2):

        W = 1  (u <= 0),   (1 + cos(pi u)) / 2  (0 < u < 1),   0  (u >= 1),

    a flat top for |x| <= w/4 and a raised-cosine ramp to 0 at |x| = 3w/4. Its half-height
    full width and its integral both equal w (the rectangle of the same duration), and it is
    C1, which a fixed-step integrator resolves without an event search. The mesh stiffness
    of the faulty tooth's mesh is multiplied by 1 - severity W (docs/model.md, "Local tooth
    faults").

    Parameters
    ----------
    x : array_like
        Distance from the window centre [mesh cycles].
    width : float
        Engagement duration w of one tooth [mesh cycles] (``engagement_fraction``).

    Returns
    -------
    ndarray
        W(x), between 0 and 1.
    """
    x = np.abs(np.asarray(x, dtype=float))
    u = (x - 0.25 * width) / (0.5 * width)
    return np.where(
        u <= 0.0, 1.0, np.where(u >= 1.0, 0.0, 0.5 * (1.0 + np.cos(np.pi * np.clip(u, 0.0, 1.0))))
    )


def lcm_int(values: Sequence[int]) -> int:
    """Least common multiple of positive integers (the excitation period with several faults).

    Parameters
    ----------
    values : sequence of int
        The integers (e.g. the fault periods Z_s, Z_p, Z_r in mesh cycles).

    Returns
    -------
    int
        Their lcm; 1 for an empty sequence.
    """
    out = 1
    for v in values:
        out = out * int(v) // math.gcd(out, int(v))
    return out


def _get(section, key, default):
    """A key that some sections have and others lack (the ring support has no clearance)."""
    try:
        value = section.get(key, None) if hasattr(section, 'get') else None
    except Exception:  # pragma: no cover - defensive
        value = None
    return default if value is None else value


# --------------------------------------------------------------------------- system
@dataclass(frozen=True, eq=False)
class SpringSystem:
    """The flattened equations of motion of every model kind.

    A diagonal mass matrix and n springs, each with a deflection vector g_j (delta_j =
    g_j . q), so that

        M q'' = F(s) - sum_j [ k_j(s) f_b(g_j.q - e_j(s)) + c_j (g_j.q' - e_j'(s)) ] g_j

    with s the excitation phase [mesh cycles], phi = 2 pi s, f_b the dead zone of Eq. 22
    (:func:`dead_zone`), k_j(s) the mesh stiffness of Eq. 20, e_j(s) the transmission error
    of Eq. 21 (zero on bearings) and F(s) the input torque of Eq. 14 in u = r_b theta units
    (docs/model.md, "The model as implemented"). The CSR form of G (``gptr``, ``gidx``,
    ``gval``) is derived on construction; every array is made read-only. Shapes: ``ndof``
    coordinates, n springs, L harmonics, nf fault windows. Units as given are those of the
    planetary model; the oscillator kinds use the same arrays nondimensionally.

    Attributes
    ----------
    mass : ndarray, shape (ndof,)
        Diagonal of the mass matrix M [kg] (equivalent masses I / r_b^2 for rotations).
    G : ndarray, shape (n, ndof)
        Deflection vectors g_j as rows (dimensionless; positive delta = compression).
    k_mean : ndarray, shape (n,)
        Mean stiffness [N/m].
    damping : ndarray, shape (n,)
        Viscous damping c_j [N s/m] (Eq. 23 on meshes).
    clearance : ndarray, shape (n,)
        Dead-zone half-width b_j [m] (mesh backlash, bearing clearance; 0: linear).
    kc, ks : ndarray, shape (n, L)
        Stiffness harmonics, k_j(s) = k_mean,j (1 + sum_l kc_jl cos(l phi) - ks_jl
        sin(l phi)); kc = k_l cos(lambda_l'), ks = k_l sin(lambda_l'), lambda_l' including
        the planet's mesh-phasing lag.
    e0 : ndarray, shape (n,)
        Mean transmission error [m].
    ec, es : ndarray, shape (n, L)
        Transmission-error harmonics, e_j(s) = e0_j (1 + sum_l ec_jl sin(l phi) + es_jl
        cos(l phi)).
    f0 : ndarray, shape (ndof,)
        Mean external generalised force [N].
    fc, fs : ndarray, shape (L, ndof)
        Force harmonics, F(s) = f0 + sum_l fc_l cos(l phi) - fs_l sin(l phi) [N].
    fault_spring : ndarray of int, shape (nf,)
        Spring of each fault window.
    fault_severity : ndarray, shape (nf,)
        Fractional stiffness loss at the window's top: k_j is multiplied by
        1 - severity W(s - center).
    fault_period : ndarray, shape (nf,)
        Repetition period of the window [mesh cycles].
    fault_center : ndarray, shape (nf,)
        Window centre [mesh cycles], modulo the period.
    fault_width : ndarray, shape (nf,)
        Window width w of :func:`fault_window` [mesh cycles].
    names : tuple of str
        Spring names (``'sun_planet1'``, ``'planet2.radial'``, ``'sun.x'``, ...).
    """

    mass: np.ndarray
    G: np.ndarray
    k_mean: np.ndarray
    damping: np.ndarray
    clearance: np.ndarray
    kc: np.ndarray
    ks: np.ndarray
    e0: np.ndarray
    ec: np.ndarray
    es: np.ndarray
    f0: np.ndarray
    fc: np.ndarray
    fs: np.ndarray
    fault_spring: np.ndarray
    fault_severity: np.ndarray
    fault_period: np.ndarray
    fault_center: np.ndarray
    fault_width: np.ndarray
    names: tuple[str, ...]

    def __post_init__(self):
        G = np.ascontiguousarray(self.G, dtype=float)
        ptr = [0]
        idx: list[int] = []
        val: list[float] = []
        for row in G:
            nz = np.flatnonzero(row)
            idx += nz.tolist()
            val += row[nz].tolist()
            ptr.append(len(idx))
        object.__setattr__(self, 'gptr', np.asarray(ptr, dtype=np.int64))
        object.__setattr__(self, 'gidx', np.asarray(idx, dtype=np.int64))
        object.__setattr__(self, 'gval', np.asarray(val, dtype=float))
        for name in (
            'mass',
            'G',
            'k_mean',
            'damping',
            'clearance',
            'kc',
            'ks',
            'e0',
            'ec',
            'es',
            'f0',
            'fc',
            'fs',
            'fault_severity',
            'fault_period',
            'fault_center',
            'fault_width',
        ):
            a = np.ascontiguousarray(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        fsp = np.ascontiguousarray(self.fault_spring, dtype=np.int64)
        fsp.setflags(write=False)
        object.__setattr__(self, 'fault_spring', fsp)

    @property
    def ndof(self) -> int:
        return self.mass.shape[0]

    @property
    def n_springs(self) -> int:
        return self.G.shape[0]

    @property
    def n_harmonics(self) -> int:
        return self.kc.shape[1]

    def kernel_args(self) -> tuple:
        """The arrays in the order the compiled kernels take them."""
        return self._kernel_args

    @cached_property
    def damping_matrix(self) -> np.ndarray:
        """Dense viscous damping matrix C = sum_j c_j g_j g_j' [N s/m]."""
        C = np.ascontiguousarray((self.G.T * self.damping) @ self.G)
        C.setflags(write=False)
        return C

    @cached_property
    def solve_ordering(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """DOF order for the implicit solves: (pinv, gidx permuted, envelope). The cheapest
        (in envelope-Cholesky flops) of the natural order, its reverse and a greedy
        minimum-degree order of the Jacobian's pattern (M, C and every g g'); for a
        planetary stage the reverse order (planets first, central members last) wins, an
        arrow matrix with no fill. env[i] is the first non-zero column of row i in the new
        order; pinv maps old -> new indices."""
        nd = self.ndof
        pattern = (np.abs(self.damping_matrix) > 0) | np.eye(nd, dtype=bool)
        nzG = (np.abs(self.G) > 0).astype(int)
        pattern |= (nzG.T @ nzG) > 0
        adj = [set(np.flatnonzero(pattern[i])) - {i} for i in range(nd)]
        left = set(range(nd))
        md: list[int] = []
        while left:
            i = min(left, key=lambda k: (len(adj[k] & left), k))
            nb = adj[i] & left
            for a in nb:  # eliminating i makes its neighbours a clique
                adj[a] |= nb - {a}
            md.append(i)
            left.remove(i)

        def envelope(order):
            P = pattern[np.ix_(order, order)]
            return np.array(
                [int(np.flatnonzero(P[i, : i + 1])[0]) for i in range(nd)], dtype=np.int64
            )

        def flops(env):
            return sum(
                j - max(env[i], env[j]) for i in range(nd) for j in range(env[i], i + 1)
            ) + 2 * int(np.sum(np.arange(nd) - env))

        candidates = [np.arange(nd), np.arange(nd)[::-1].copy(), np.asarray(md, dtype=np.int64)]
        order = min(candidates, key=lambda o: flops(envelope(o)))  # new -> old
        pinv = np.empty(nd, dtype=np.int64)
        pinv[order] = np.arange(nd)
        env = envelope(order)
        gidxp = pinv[self.gidx].astype(np.int64)
        for a in (pinv, gidxp, env):
            a.setflags(write=False)
        return pinv, gidxp, env

    @cached_property
    def _kernel_args(self) -> tuple:
        # nh: per spring, the number of harmonics up to the last non-zero one (0: constant)
        nz = (self.kc != 0) | (self.ks != 0) | (self.ec != 0) | (self.es != 0)
        nh = np.array(
            [int(np.flatnonzero(r)[-1]) + 1 if r.any() else 0 for r in nz], dtype=np.int64
        )
        minv = 1.0 / self.mass
        return (
            self.gptr,
            self.gidx,
            self.gval,
            minv,
            self.k_mean,
            self.damping,
            self.clearance,
            self.kc,
            self.ks,
            self.e0,
            self.ec,
            self.es,
            self.f0,
            self.fc,
            self.fs,
            nh,
            self.fault_spring,
            self.fault_severity,
            self.fault_period,
            self.fault_center,
            self.fault_width,
        )

    # -- time functions (vectorised over samples s, shape (S,)) -------------------------
    def _harm(self, s):
        s = np.atleast_1d(np.asarray(s, dtype=float))
        ell = np.arange(1, self.n_harmonics + 1)
        ph = TWO_PI * np.outer(s, ell)  # (S, L)
        return np.cos(ph), np.sin(ph), ell

    def stiffness(self, s) -> np.ndarray:
        """Spring stiffness k_j(s) with harmonics (Eq. 20) and fault windows.

        k_j(s) = k_mean,j (1 + sum_l kc_jl cos(2 pi l s) - ks_jl sin(2 pi l s)), multiplied by
        1 - severity W(s - center) for every fault window on spring j.

        Parameters
        ----------
        s : float or array_like, shape (S,)
            Excitation phase [mesh cycles].

        Returns
        -------
        ndarray, shape (n, S)
            k_j(s) [N/m].
        """
        cl, sl, _ = self._harm(s)
        k = self.k_mean[:, None] * (1.0 + self.kc @ cl.T - self.ks @ sl.T)
        s = np.atleast_1d(np.asarray(s, dtype=float))
        for j, sev, per, cen, wid in zip(
            self.fault_spring,
            self.fault_severity,
            self.fault_period,
            self.fault_center,
            self.fault_width,
        ):
            x = np.mod(s - cen + 0.5 * per, per) - 0.5 * per
            k[j] *= 1.0 - sev * fault_window(x, wid)
        return k

    def transmission_error(self, s, omega: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Static transmission error e_j(s) (Eq. 21) and its time derivative.

        e_j(s) = e0_j (1 + sum_l ec_jl sin(2 pi l s) + es_jl cos(2 pi l s)); with s' = omega /
        2 pi its rate is de_j/dt = e0_j omega sum_l l (ec_jl cos(2 pi l s) - es_jl sin(2 pi l
        s)).

        Parameters
        ----------
        s : float or array_like, shape (S,)
            Excitation phase [mesh cycles].
        omega : float, optional
            Excitation frequency w_m = 2 pi ds/dt [rad/s] (default 0: the rate is zero).

        Returns
        -------
        e : ndarray, shape (n, S)
            e_j(s) [m].
        edot : ndarray, shape (n, S)
            de_j/dt [m/s].
        """
        cl, sl, ell = self._harm(s)
        e = self.e0[:, None] * (1.0 + self.ec @ sl.T + self.es @ cl.T)
        edot = self.e0[:, None] * omega * ((self.ec * ell) @ cl.T - (self.es * ell) @ sl.T)
        return e, edot

    def force(self, s) -> np.ndarray:
        """External generalised force F(s) = f0 + sum_l fc_l cos(2 pi l s) - fs_l sin(2 pi l s).

        Parameters
        ----------
        s : float or array_like, shape (S,)
            Excitation phase [mesh cycles].

        Returns
        -------
        ndarray, shape (ndof, S)
            F(s) [N] (the input torque T / r_bs on the sun's u coordinate for a planetary
            model, Eq. 14).
        """
        cl, sl, _ = self._harm(s)
        return self.f0[:, None] + self.fc.T @ cl.T - self.fs.T @ sl.T

    def linear_matrices(
        self, contact: str = 'all', stiffness: str = 'mean'
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Mass, stiffness and damping matrices of the linearised system.

        K = sum_j k_j g_j g_j' and C = sum_j c_j g_j g_j' over the springs kept.

        Parameters
        ----------
        contact : {'all', 'free'}, optional
            ``'all'`` keeps every spring engaged (default); ``'free'`` drops the springs that
            have a dead zone (b > 0), as when every contact is open.
        stiffness : {'mean', 'max'}, optional
            k_j = k_mean,j (default) or its peak k_mean,j (1 + sum_l |k_l|).

        Returns
        -------
        M : ndarray, shape (ndof, ndof)
            diag(mass) [kg].
        K : ndarray, shape (ndof, ndof)
            Stiffness [N/m].
        C : ndarray, shape (ndof, ndof)
            Damping [N s/m].

        Raises
        ------
        ValueError
            If ``contact`` or ``stiffness`` is not one of its values.
        """
        k = self.k_mean.copy()
        if stiffness == 'max':
            k = k * (1.0 + np.hypot(self.kc, self.ks).sum(axis=1))
        elif stiffness != 'mean':
            raise ValueError(stiffness)
        if contact == 'free':
            k = np.where(self.clearance > 0, 0.0, k)
        elif contact != 'all':
            raise ValueError(contact)
        K = (self.G.T * k) @ self.G
        C = (self.G.T * self.damping) @ self.G
        return np.diag(self.mass), K, C

    def state_matrix(self, contact: str = 'all', stiffness: str = 'mean') -> np.ndarray:
        """First-order system matrix of the linearised system.

        x' = A x with x = (q, q') and A = [[0, I], [-M^-1 K, -M^-1 C]], M, K, C from
        :meth:`linear_matrices`.

        Parameters
        ----------
        contact, stiffness : str, optional
            As for :meth:`linear_matrices` (default every spring engaged, mean stiffness).

        Returns
        -------
        ndarray, shape (2 ndof, 2 ndof)
            A; its eigenvalues are in [1/s].

        Raises
        ------
        ValueError
            If ``contact`` or ``stiffness`` is not one of its values.
        """
        M, K, C = self.linear_matrices(contact, stiffness)
        n = len(M)
        mi = 1.0 / np.diag(M)
        return np.block([[np.zeros((n, n)), np.eye(n)], [-K * mi[:, None], -C * mi[:, None]]])

    def energy(self, q, v, s=0.0) -> np.ndarray:
        """Mechanical energy of the spring system.

        E = 1/2 v' M v + sum_j k_j(s) f_b(g_j.q - e_j(s))^2 / 2 (the dead-zone potential);
        conserved when the system is undamped, unforced and k, e are constant (the energy tests
        of the integrators).

        Parameters
        ----------
        q : array_like, shape (ndof,) or (ndof, S)
            Coordinates [m].
        v : array_like, shape (ndof,) or (ndof, S)
            Velocities [m/s].
        s : float or array_like, optional
            Excitation phase [mesh cycles] (default 0).

        Returns
        -------
        float or ndarray, shape (S,)
            E [J]; a float for a single state.
        """
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        qq = q.reshape(self.ndof, -1)
        vv = v.reshape(self.ndof, -1)
        k = self.stiffness(np.broadcast_to(np.asarray(s, dtype=float), (qq.shape[1],)))
        e, _ = self.transmission_error(np.broadcast_to(np.asarray(s, dtype=float), (qq.shape[1],)))
        x = self.G @ qq - e
        fd = x - np.clip(x, -self.clearance[:, None], self.clearance[:, None])
        out = 0.5 * np.einsum('i,is,is->s', self.mass, vv, vv) + 0.5 * np.sum(k * fd * fd, axis=0)
        return out if q.ndim > 1 else out[0]


def spring_state(system: SpringSystem, s, q, v, omega: float):
    """Per-spring deflections, rates, stiffness and forces for given states.

    x_j = g_j.q - e_j(s) (the dead-zone argument), x_j' = g_j.q' - e_j'(s) and the spring
    force k_j(s) f_b(x_j) + c_j x_j' (positive = compression).

    Parameters
    ----------
    system : SpringSystem
        The flattened model.
    s : float or array_like, shape (S,)
        Excitation phase [mesh cycles].
    q : array_like, shape (ndof,) or (ndof, S)
        Coordinates [m].
    v : array_like, shape (ndof,) or (ndof, S)
        Velocities [m/s].
    omega : float
        Excitation frequency w_m [rad/s] (for e_j').

    Returns
    -------
    dict
        ``'x'`` [m], ``'xdot'`` [m/s], ``'k'`` [N/m], ``'force'`` [N], each of shape (n, S).
    """
    q = np.asarray(q, dtype=float).reshape(system.ndof, -1)
    v = np.asarray(v, dtype=float).reshape(system.ndof, -1)
    s = np.broadcast_to(np.asarray(s, dtype=float), (q.shape[1],))
    k = system.stiffness(s)
    e, edot = system.transmission_error(s, omega)
    x = system.G @ q - e
    xdot = system.G @ v - edot
    fd = x - np.clip(x, -system.clearance[:, None], system.clearance[:, None])
    return {'x': x, 'xdot': xdot, 'k': k, 'force': k * fd + system.damping[:, None] * xdot}


def reference_rhs(
    t: float, y: np.ndarray, system: SpringSystem, omega: float, s0: float = 0.0, t0: float = 0.0
) -> np.ndarray:
    """Plain-numpy right-hand side of the equations of motion, y' = f(t, y).

    y = (q, q'), q'' = M^-1 [F(s) - sum_j (k_j(s) f_b(g_j.q - e_j(s)) + c_j (g_j.q' -
    e_j'(s))) g_j] with s = s0 + omega (t - t0) / 2 pi. The adaptive reference integrator
    (:func:`planetary_monitor.gearbox.solvers.integrate_reference`) uses it; the compiled
    kernels implement the same function on the same arrays (tests check both agree to
    rounding).

    Parameters
    ----------
    t : float
        Time [s].
    y : ndarray, shape (2 ndof,)
        State (q [m], q' [m/s]).
    system : SpringSystem
        The flattened model.
    omega : float
        Excitation frequency w_m [rad/s].
    s0 : float, optional
        Excitation phase at t0 [mesh cycles] (default 0).
    t0 : float, optional
        Time of s0 [s] (default 0).

    Returns
    -------
    ndarray, shape (2 ndof,)
        (q' [m/s], q'' [m/s^2]).
    """
    n = system.ndof
    q = y[:n]
    v = y[n:]
    s = s0 + omega * (t - t0) / TWO_PI
    L = system.n_harmonics
    if L:
        ph = TWO_PI * s * np.arange(1, L + 1)
        cl, sl = np.cos(ph), np.sin(ph)
        lw = omega * np.arange(1, L + 1)
        k = system.k_mean * (1.0 + system.kc @ cl - system.ks @ sl)
        e = system.e0 * (1.0 + system.ec @ sl + system.es @ cl)
        edot = system.e0 * (system.ec @ (lw * cl) - system.es @ (lw * sl))
        force = system.f0 + cl @ system.fc - sl @ system.fs
    else:
        k = system.k_mean.copy()
        e = system.e0.copy()
        edot = np.zeros_like(e)
        force = system.f0.copy()
    for j, sev, per, cen, wid in zip(
        system.fault_spring,
        system.fault_severity,
        system.fault_period,
        system.fault_center,
        system.fault_width,
    ):
        xw = math.fmod(s - cen + 0.5 * per, per)
        xw = (xw + per if xw < 0 else xw) - 0.5 * per
        k[j] *= 1.0 - sev * float(fault_window(xw, wid))
    x = system.G @ q - e
    fd = x - np.clip(x, -system.clearance, system.clearance)
    fsp = k * fd + system.damping * (system.G @ v - edot)
    acc = (force - system.G.T @ fsp) / system.mass
    return np.concatenate((v, acc))


# --------------------------------------------------------------------------- protocol
class DynamicModel(Protocol):
    """What steady_state / sweep / simulate need from a model."""

    system: SpringSystem
    #: reporting groups: name -> spring indices (one per planet for the planetary model)
    mesh_groups: dict[str, np.ndarray]
    #: deflections are reported divided by this (b_c)
    length_scale_m: float
    #: excitation period in mesh cycles (1, or the fault period)
    excitation_period_cycles: int

    def excitation_omega(self, speed: float) -> float:
        """Fundamental excitation frequency w_m at a speed.

        Parameters
        ----------
        speed : float
            Input speed [rpm] (the nondimensional Omega for an oscillator).

        Returns
        -------
        float
            w_m [rad/s] (Omega for an oscillator).
        """

    def static_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) of the static equilibrium under the mean load (the default start)."""


def static_equilibrium(system: SpringSystem, max_iter: int = 100) -> np.ndarray:
    """Static equilibrium under the mean load, mean stiffness and mean transmission error.

    Solves sum_j k_mean,j f_b(g_j.q - e0_j) g_j = f0 by semismooth Newton on the
    piecewise-linear residual, starting from the fully engaged linear solution; springs
    inside their dead zone get a 1e-9 k regularisation in the Jacobian so that a floating
    member stays solvable (least squares). Stops when max |r| <= 1e-10 max(1, max |f0|) and
    the step is below 1e-15 m.

    Parameters
    ----------
    system : SpringSystem
        The flattened model.
    max_iter : int, optional
        Newton iterations at most (default 100).

    Returns
    -------
    ndarray, shape (ndof,)
        q [m] (the velocities of the static state are zero).
    """
    G, k, b = system.G, system.k_mean, system.clearance
    q = np.zeros(system.ndof)
    # start from the fully engaged linear solution
    K = (G.T * k) @ G
    rhs0 = system.f0 + G.T @ (k * (system.e0 + np.where(b > 0, b, 0.0)))
    try:
        q = np.linalg.solve(K + 1e-12 * np.trace(K) / len(K) * np.eye(len(K)), rhs0)
    except np.linalg.LinAlgError:  # pragma: no cover
        q = np.zeros(system.ndof)
    scale = max(1.0, float(np.max(np.abs(system.f0))))
    for _ in range(max_iter):
        x = G @ q - system.e0
        fd = x - np.clip(x, -b, b)
        r = G.T @ (k * fd) - system.f0
        active = np.where(np.abs(x) > b, 1.0, 1e-9)
        J = (G.T * (k * active)) @ G
        dq = np.linalg.lstsq(J, -r, rcond=None)[0]
        q = q + dq
        if np.max(np.abs(r)) <= 1e-10 * scale and np.max(np.abs(dq)) < 1e-15:
            break
    return q


# --------------------------------------------------------------------------- shared outputs
#: numpydoc fragments shared by several docstrings (filled in by :func:`fill_doc`)
_DOC_PARTS = {
    'state': """q : array_like, shape (ndof,) or (ndof, S)
    Coordinates [m].
v : array_like, shape (ndof,) or (ndof, S)
    Velocities [m/s].
s : float or array_like, shape (S,)
    Excitation phase [mesh cycles].""",
    'speed': """speed : float
    Input speed [rpm] (the nondimensional Omega for ``kind: oscillator``).""",
    'speed_rpm': """speed_rpm : float
    Input (sun) speed [rpm].""",
}
_DOC_PARTS['state_at_speed'] = _DOC_PARTS['state'] + '\n' + _DOC_PARTS['speed']
_DOC_PARTS['state_at_rpm'] = _DOC_PARTS['state'] + '\n' + _DOC_PARTS['speed_rpm']


_shared_doc = fill_doc(_DOC_PARTS)


class _MeshOutputs:
    """Outputs every model kind derives from its spring system (needs ``system``,
    ``mesh_groups`` and ``excitation_omega``)."""

    system: SpringSystem
    mesh_groups: dict

    @property
    def ndof(self) -> int:
        """Number of coordinates."""
        return self.system.ndof

    @property
    def backlash_m(self) -> dict:
        """Dead-zone half-width b of every mesh, {mesh: (N,)} [m]."""
        c = self.system.clearance
        return {name: c[idx] for name, idx in self.mesh_groups.items()}

    @_shared_doc
    def springs(self, q, v, s, speed: float) -> dict:
        """:func:`spring_state` of every spring at this speed.

        Parameters
        ----------
        {state_at_speed}

        Returns
        -------
        dict
            ``'x'`` [m], ``'xdot'`` [m/s], ``'k'`` [N/m], ``'force'`` [N], each (n, S).
        """
        return spring_state(self.system, s, q, v, self.excitation_omega(speed))

    def mesh_deflection(self, q, s) -> dict:
        """Relative mesh deflections delta - e = g.q - e(s), the dead-zone argument.

        Parameters
        ----------
        q : array_like, shape (ndof,) or (ndof, S)
            Coordinates [m].
        s : float or array_like, shape (S,)
            Excitation phase [mesh cycles].

        Returns
        -------
        dict of str to ndarray, shape (N, S)
            Per mesh group [m]; positive = drive-side compression.
        """
        q = np.asarray(q, dtype=float).reshape(self.ndof, -1)
        s = np.broadcast_to(np.asarray(s, dtype=float), (q.shape[1],))
        e, _ = self.system.transmission_error(s)
        x = self.system.G @ q - e
        return {name: x[idx] for name, idx in self.mesh_groups.items()}

    @_shared_doc
    def mesh_force(self, q, v, s, speed: float) -> dict:
        """Dynamic mesh forces k(s) f_b(delta - e) + c (delta' - e') along each line of action.

        Parameters
        ----------
        {state_at_speed}

        Returns
        -------
        dict of str to ndarray, shape (N, S)
            Per mesh group [N]; positive = compression.
        """
        st = self.springs(q, v, s, speed)
        return {name: st['force'][idx] for name, idx in self.mesh_groups.items()}


class _KinematicExcitation:
    """The excitation of the gear-set kinds, from the kinematic mesh frequency (needs
    ``gearset`` and ``convention``)."""

    @_shared_doc
    def mesh_frequency_hz(self, speed_rpm: float) -> float:
        """Kinematic gear-mesh frequency f_m = Z_r f_c (Eqs. 9-11).

        Parameters
        ----------
        {speed_rpm}

        Returns
        -------
        float
            f_m [Hz] (0.24 n for dong2021).
        """
        return kinematics(self.gearset, speed_rpm).mesh_hz

    @_shared_doc
    def excitation_omega(self, speed_rpm: float) -> float:
        """Excitation frequency w_m of the simulation.

        w_m = 2 pi f_m (``'physical'``) or w_m = f_m taken numerically (``'paper'``,
        model-notes item 7).

        Parameters
        ----------
        {speed_rpm}

        Returns
        -------
        float
            w_m [rad/s].
        """
        fm = self.mesh_frequency_hz(speed_rpm)
        return TWO_PI * fm if self.convention == 'physical' else fm

    @_shared_doc
    def excitation_hz(self, speed_rpm: float) -> float:
        """Frequency of the simulated mesh excitation, f_exc = w_m / 2 pi.

        Parameters
        ----------
        {speed_rpm}

        Returns
        -------
        float
            f_exc [Hz]; equals f_m in the physical convention, f_m / 2 pi in the paper one.
        """
        return self.excitation_omega(speed_rpm) / TWO_PI


# --------------------------------------------------------------------------- planetary
@dataclass(eq=False)
class NonlinearModel(_KinematicExcitation, _MeshOutputs):
    """The nonlinear lumped-parameter model of a planetary stage (``kind: planetary``).

    3N+6 DOF with the ring fixed (the seed paper), 3N+9 with it elastic
    (:mod:`planetary_monitor.gearbox.structure`). Build it with :meth:`from_gearset` or
    :func:`build_model`. Springs in order: sun-planet meshes 1..N, ring-planet meshes 1..N,
    planet bearings radial 1..N and tangential 1..N, then the central members' bearings
    (x, y, and u where a torsional stiffness or damping is given) for sun, [ring,] carrier.

    Attributes
    ----------
    gearset : GearSet
        The gear set it was built from.
    structure : Structure
        DOF layout and deflection vectors.
    system : SpringSystem
        The flattened equations (at zero speed; :meth:`system_for` adds the speed terms).
    mesh_groups : dict of str to ndarray
        ``'sun_planet'``, ``'ring_planet'``: the N spring indices of each mesh family.
    length_scale_m : float
        b_c [m], the unit of the reported X = (delta - e) / b_c.
    convention : str
        ``'physical'`` (w_m = 2 pi f_m) or ``'paper'`` (w_m = f_m numerically,
        model-notes item 7).
    omega_n : float
        w_n = sqrt(k_sm (1/m_es + 1/m_ep)) [rad/s] (model-notes item 5): maps F_1 to the
        torque and scales dX/dtau.
    input_torque_n_m : float
        Mean input torque T_1 on the sun [N m] (``excitation.input_torque_n_m``, or
        F_1 b_c w_n^2 m_es r_bs, Eq. 13).
    excitation_period_cycles : int
        Excitation period P [mesh cycles]: 1, or the lcm of the fault periods.
    mesh_phase_cycles : dict of str to ndarray
        Mesh-phasing lags gamma_sn, gamma_rn of each planet [mesh cycles].
    spring_index : dict
        Spring indices by name: the mesh families, ``'planet_radial'``,
        ``'planet_tangential'``, ``'sun.x'``, ``'carrier.u'``, ...
    centrifugal_force_per_rad2 : ndarray, shape (ndof,), optional
        m_p r_c on every planet's radial coordinate [kg m] when
        ``excitation.centrifugal_preload`` is on (times Omega_c^2 gives the force [N]);
        zeros otherwise.
    """

    gearset: GearSet
    structure: Structure
    system: SpringSystem
    mesh_groups: dict
    length_scale_m: float
    convention: str
    omega_n: float
    input_torque_n_m: float
    excitation_period_cycles: int
    mesh_phase_cycles: dict = field(default_factory=dict)
    spring_index: dict = field(default_factory=dict)
    #: (ndof,) centrifugal force per (rad/s)^2 of carrier speed (zero unless
    #: ``excitation.centrifugal_preload``): m_p r_c on every planet's radial coordinate
    centrifugal_force_per_rad2: np.ndarray | None = None

    # -- construction ------------------------------------------------------------------
    @classmethod
    def from_gearset(
        cls,
        gearset: GearSet | str,
        *,
        convention: str | None = None,
        mean_force: float | None = None,
        force_harmonics_absolute: bool | None = None,
        centrifugal_preload: bool | None = None,
    ) -> NonlinearModel:
        """Build the planetary model from a gear set.

        Assembles the springs of docs/model.md ("Coordinates and springs"): mesh damping by
        Eq. 23 with m_e = I / r_b^2, c = 2 xi sqrt(k_m / (1/m_e1 + 1/m_e2)); mesh stiffness
        and transmission error with their harmonics (Eqs. 20-21) and the planets' mesh-phasing
        lags; the mean input torque T_1 = F_1 b_c w_n^2 m_es r_bs (Eq. 13, w_n^2 = k_sm
        (1/m_es + 1/m_ep)) with its harmonics (Eq. 14) on the sun; the local-fault windows.

        Parameters
        ----------
        gearset : GearSet or str
            A gear set, or a file path / bundled name to load.
        convention : {'physical', 'paper'}, optional
            Excitation convention; default ``excitation.convention`` of the file.
        mean_force : float, optional
            F_1, the nondimensional mean load: the static deflection, in b_c, of one
            sun-planet pair carrying the whole torque (docs/model.md, "Mapping of F_1");
            overrides ``excitation.mean_force`` and, when given, ``input_torque_n_m``.
        force_harmonics_absolute : bool, optional
            Read the f_l of Eq. 14 as absolute, in units of the F_1 = 1 torque, instead of
            relative to F_1; default the file's ``excitation.force_harmonics_absolute`` (false).
        centrifugal_preload : bool, optional
            Add the radial planet load m_p r_c Omega_c^2 (:meth:`system_for`); default the
            file's ``excitation.centrifugal_preload`` (false).

        Returns
        -------
        NonlinearModel
            The model.

        Raises
        ------
        ValueError
            If the convention is unknown.
        GearSetError
            If ``gearset`` names no loadable file or lacks data the model needs.
        """
        gs = load_gearset(gearset) if isinstance(gearset, str) else gearset
        return _build_planetary(
            gs, convention, mean_force, force_harmonics_absolute, centrifugal_preload
        )

    # -- protocol ------------------------------------------------------------------------
    def carrier_omega(self, speed_rpm: float) -> float:
        """Physical carrier speed Omega_c = 2 pi f_c (Eq. 11), in either convention.

        Parameters
        ----------
        speed_rpm : float
            Input speed [rpm].

        Returns
        -------
        float
            Omega_c [rad/s] (the centrifugal preload is a real-speed effect).
        """
        return TWO_PI * kinematics(self.gearset, speed_rpm).carrier_hz

    def system_for(self, speed_rpm: float) -> SpringSystem:
        """The spring system at a speed.

        :attr:`system` plus, when ``excitation.centrifugal_preload`` is on, the radial planet
        force m_p r_c Omega_c^2 in f0 (the only speed-dependent term; gyroscopic and
        centripetal-stiffness terms are neglected, docs/model.md).

        Parameters
        ----------
        speed_rpm : float
            Input speed [rpm].

        Returns
        -------
        SpringSystem
            :attr:`system` itself when there is no preload.
        """
        cf = self.centrifugal_force_per_rad2
        if cf is None or not np.any(cf):
            return self.system
        f0 = self.system.f0 + cf * self.carrier_omega(speed_rpm) ** 2
        return dataclasses.replace(self.system, f0=f0)

    @cached_property
    def _static(self) -> np.ndarray:
        q = static_equilibrium(self.system)
        q.setflags(write=False)
        return q

    def static_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Static equilibrium under the mean load (:func:`static_equilibrium`), cached.

        Returns
        -------
        q : ndarray, shape (ndof,)
            Coordinates [m].
        v : ndarray, shape (ndof,)
            Zero velocities [m/s].
        """
        return self._static.copy(), np.zeros(self.system.ndof)

    @property
    def phase_wrap_cycles(self) -> int:
        """Period (mesh cycles) of every phase-dependent quantity: mesh cycle, faults and
        the carrier turn (Z_r cycles); phases are kept modulo this."""
        g = self.gearset.geometry
        return lcm_int([self.excitation_period_cycles, g.sun_teeth, g.planet_teeth, g.ring_teeth])

    @property
    def n_planets(self) -> int:
        return self.structure.n_planets

    # -- outputs -------------------------------------------------------------------------
    @_shared_doc
    def bearing_force(self, q, v, s, speed_rpm: float) -> dict:
        """Bearing (support) spring forces k f_b(delta_b) + c delta_b', in the carrier frame.

        Positive = the spring stretched along its g (:mod:`planetary_monitor.gearbox.structure`).

        Parameters
        ----------
        {state_at_rpm}

        Returns
        -------
        dict of str to ndarray
            [N]: ``'sun.x'``, ``'sun.y'``, ``'carrier.x'``, ``'carrier.y'`` (and ``'ring.x'``,
            ``'ring.y'`` when the ring is elastic), the torsional ``'sun.u'``, ``'carrier.u'``,
            ``'ring.u'`` where present, each (S,); ``'planet_radial'`` and
            ``'planet_tangential'`` (N, S).
        """
        st = self.springs(q, v, s, speed_rpm)
        out = {}
        for name, idx in self.spring_index.items():
            if name in ('sun_planet', 'ring_planet'):
                continue
            out[name] = st['force'][idx]
        return out

    def carrier_angle_rad(self, s) -> np.ndarray:
        """Carrier rotation angle on the excitation timeline, theta_c = 2 pi s / Z_r.

        One carrier turn per Z_r mesh cycles; equals 2 pi f_c t in the physical convention.

        Parameters
        ----------
        s : float or array_like
            Excitation phase [mesh cycles].

        Returns
        -------
        ndarray
            theta_c [rad].
        """
        return TWO_PI * np.asarray(s, dtype=float) / self.gearset.geometry.ring_teeth

    @_shared_doc
    def housing_force(self, q, v, s, speed_rpm: float, frame: str = 'fixed') -> np.ndarray:
        """Net force the housing receives, x and y.

        The reactions of the ring-planet meshes (ring fixed: the mesh force on the ring is
        -F (-sin psi_rn, cos psi_rn), psi_rn = psi_n + alpha_r) or of the ring bearing (ring
        elastic), plus the sun and carrier bearings; computed in the carrier frame and, for
        ``frame='fixed'``, rotated by the carrier angle theta_c = 2 pi s / Z_r. A test checks
        Newton for the whole train: it equals minus the sum of the bodies' m a.

        Parameters
        ----------
        {state_at_rpm}
        frame : {'fixed', 'carrier'}, optional
            Frame of the components (default the fixed housing frame).

        Returns
        -------
        ndarray, shape (2, S)
            Force x, y [N].

        Raises
        ------
        ValueError
            If ``frame`` is not one of the two.
        """
        st = self.springs(q, v, s, speed_rpm)
        F = st['force']
        fx = np.zeros(F.shape[1])
        fy = np.zeros(F.shape[1])
        members = ['sun', 'carrier'] + ([] if self.structure.ring_fixed else ['ring'])
        for m in members:
            # bearing spring stretch = +x_m: the spring pulls the member back with -F and
            # pushes the housing with +F.
            fx += F[self.spring_index[f'{m}.x']]
            fy += F[self.spring_index[f'{m}.y']]
        if self.structure.ring_fixed:
            a_r = self.gearset.ring_pressure_angle_rad
            for n, j in enumerate(self.mesh_groups['ring_planet']):
                pr = self.structure.planet_angles_rad[n] + a_r
                # ring-side direction of the mesh g (as if the ring had coordinates):
                # the mesh force on the ring is -F (-sin psi_rn, cos psi_rn).
                fx += F[j] * math.sin(pr)
                fy += -F[j] * math.cos(pr)
        if frame == 'carrier':
            return np.vstack((fx, fy))
        if frame != 'fixed':
            raise ValueError("frame must be 'fixed' or 'carrier'")
        th = np.broadcast_to(self.carrier_angle_rad(s), fx.shape)
        c, sn = np.cos(th), np.sin(th)
        return np.vstack((c * fx - sn * fy, sn * fx + c * fy))

    def describe(self) -> dict:
        """Derived constants (for docs and the CLI)."""
        sy = self.system
        return {
            'ndof': self.ndof,
            'convention': self.convention,
            'omega_n_rad_s': self.omega_n,
            'input_torque_n_m': self.input_torque_n_m,
            'mesh_damping_n_s_per_m': {
                k: float(sy.damping[v[0]]) for k, v in self.mesh_groups.items()
            },
            'mean_mesh_load_n': {
                k: float(
                    sy.k_mean[v[0]]
                    * (dead_zone(sy.G[v[0]] @ self._static - sy.e0[v[0]], sy.clearance[v[0]]))
                )
                for k, v in self.mesh_groups.items()
            },
            'excitation_period_cycles': self.excitation_period_cycles,
            'mesh_phase_cycles': {
                k: list(map(float, v)) for k, v in self.mesh_phase_cycles.items()
            },
        }


def _convention(convention: str | None, excitation) -> str:
    """The excitation convention of a model: ``convention`` when given (not None or empty),
    else the gear set's ``excitation.convention``; ValueError unless physical or paper."""
    conv = convention or excitation.convention
    if conv not in ('physical', 'paper'):
        raise ValueError(f"convention must be 'physical' or 'paper', got {conv!r}")
    return conv


def build_model(gearset: GearSet | str, **options):
    """The dynamic model of a gear set, chosen by its ``kind``.

    ``'planetary'``: :class:`NonlinearModel`; ``'mesh_oscillators'``:
    :class:`MeshOscillatorModel`; ``'oscillator'``: :class:`OscillatorModel`.

    Parameters
    ----------
    gearset : GearSet or str
        A gear set, or a file path / bundled name (``'dong2021'``).
    **options
        Passed to the kind's ``from_gearset``: ``convention`` (``'physical'`` |
        ``'paper'``; ignored by ``'oscillator'``) and ``mean_force`` (F_1) for every kind;
        ``force_harmonics_absolute`` for ``'planetary'`` and ``'mesh_oscillators'``;
        ``centrifugal_preload`` for ``'planetary'``.

    Returns
    -------
    NonlinearModel or MeshOscillatorModel or OscillatorModel
        The model.

    Raises
    ------
    GearSetError
        If the file cannot be loaded or its kind has no dynamic model (``parallel``).
    """
    gs = load_gearset(gearset) if isinstance(gearset, str) else gearset
    if gs.kind == 'mesh_oscillators':
        return MeshOscillatorModel.from_gearset(gs, **options)
    if gs.kind == 'oscillator':
        return OscillatorModel.from_gearset(gs, **options)
    if gs.kind != 'planetary':
        raise GearSetError(
            gs.source,
            'kind',
            f'{gs.kind} gear sets have no dynamic model (kinds with one: '
            + ', '.join(DYNAMIC_KINDS)
            + ')',
        )
    return NonlinearModel.from_gearset(gs, **options)


def _harmonic_list(items) -> list[tuple[float, float]]:
    return [(float(h.amplitude), float(h.phase_rad)) for h in (items or ())]


def _build_planetary(
    gs: GearSet,
    convention: str | None,
    mean_force: float | None,
    force_harmonics_absolute: bool | None = None,
    centrifugal_preload: bool | None = None,
) -> NonlinearModel:
    st = build_structure(gs)
    n = st.n_planets
    ndof = st.ndof
    geo = gs.geometry
    zs, zp, zr = geo.sun_teeth, geo.planet_teeth, geo.ring_teeth
    psi = np.asarray(st.planet_angles_rad)
    meshes = gs.meshes
    sup = gs.supports
    exc = gs.excitation
    conv = _convention(convention, exc)
    b_c = gs.nondimensional.length_scale_m

    # ---- equivalent masses and Eq. 23 damping
    m_es = gs.equivalent_mass_kg('sun')
    m_ep = gs.equivalent_mass_kg('planet')
    inv_m_er = 0.0 if st.ring_fixed else 1.0 / gs.equivalent_mass_kg('ring')
    sp, rp = meshes.sun_planet, meshes.ring_planet
    c_sp = (
        2.0 * sp.damping_ratio * math.sqrt(sp.mean_stiffness_n_per_m / (1.0 / m_es + 1.0 / m_ep))
    )
    c_rp = 2.0 * rp.damping_ratio * math.sqrt(rp.mean_stiffness_n_per_m / (inv_m_er + 1.0 / m_ep))

    # ---- mesh phasing (cycles of lag): k_n(t) = k(t - gamma_n T_m)
    phasing = bool(gs.planets.mesh_phasing)
    gamma_rs = float(gs.planets.sun_ring_phase_cycles)
    if phasing:
        g_s = np.mod(zs * psi / TWO_PI, 1.0)
        g_r = np.mod(-zr * psi / TWO_PI + gamma_rs, 1.0)
    else:
        g_s = np.zeros(n)
        g_r = np.zeros(n)
    g_s = np.where(np.isclose(g_s, 1.0, atol=1e-12), 0.0, g_s)
    g_r = np.where(np.isclose(g_r, 1.0, atol=1e-12), 0.0, g_r)

    kh = {
        'sun_planet': _harmonic_list(sp.stiffness_harmonics),
        'ring_planet': _harmonic_list(rp.stiffness_harmonics),
    }
    eh = {
        'sun_planet': _harmonic_list(sp.transmission_error.harmonics),
        'ring_planet': _harmonic_list(rp.transmission_error.harmonics),
    }
    fh = _harmonic_list(exc.force_harmonics)
    L = max([len(v) for v in kh.values()] + [len(v) for v in eh.values()] + [len(fh), 0])

    rows: list[np.ndarray] = []
    names: list[str] = []
    kmean: list[float] = []
    damp: list[float] = []
    clear: list[float] = []
    e0: list[float] = []
    kc_rows, ks_rows, ec_rows, es_rows = [], [], [], []
    spring_index: dict = {}

    def add(name, g, k, c, b, e_mean=0.0, kharm=(), eharm=(), gamma=0.0):
        j = len(rows)
        rows.append(np.asarray(g, dtype=float))
        names.append(name)
        kmean.append(float(k))
        damp.append(float(c))
        clear.append(float(b))
        e0.append(float(e_mean))
        kc = np.zeros(L)
        ks = np.zeros(L)
        ec = np.zeros(L)
        es = np.zeros(L)
        for ell, (a, lam) in enumerate(kharm, start=1):
            ph = lam - TWO_PI * ell * gamma
            kc[ell - 1], ks[ell - 1] = a * math.cos(ph), a * math.sin(ph)
        for ell, (a, phi) in enumerate(eharm, start=1):
            ph = phi - TWO_PI * ell * gamma
            ec[ell - 1], es[ell - 1] = a * math.cos(ph), a * math.sin(ph)
        kc_rows.append(kc)
        ks_rows.append(ks)
        ec_rows.append(ec)
        es_rows.append(es)
        return j

    idx_sp = [
        add(
            f'sun_planet{i + 1}',
            st.sun_mesh[i],
            sp.mean_stiffness_n_per_m,
            c_sp,
            sp.backlash_m,
            sp.transmission_error.mean_m,
            kh['sun_planet'],
            eh['sun_planet'],
            g_s[i],
        )
        for i in range(n)
    ]
    idx_rp = [
        add(
            f'ring_planet{i + 1}',
            st.ring_mesh[i],
            rp.mean_stiffness_n_per_m,
            c_rp,
            rp.backlash_m,
            rp.transmission_error.mean_m,
            kh['ring_planet'],
            eh['ring_planet'],
            g_r[i],
        )
        for i in range(n)
    ]
    spring_index['sun_planet'] = np.asarray(idx_sp)
    spring_index['ring_planet'] = np.asarray(idx_rp)
    pl = sup.planet
    spring_index['planet_radial'] = np.asarray(
        [
            add(
                f'planet{i + 1}.radial',
                st.planet_bearing_radial[i],
                pl.stiffness_n_per_m,
                pl.damping_n_s_per_m,
                pl.clearance_m,
            )
            for i in range(n)
        ]
    )
    spring_index['planet_tangential'] = np.asarray(
        [
            add(
                f'planet{i + 1}.tangential',
                st.planet_bearing_tangential[i],
                pl.stiffness_n_per_m,
                pl.damping_n_s_per_m,
                pl.clearance_m,
            )
            for i in range(n)
        ]
    )
    for member in st.central_x:
        s_ = sup[member]
        clr = float(_get(s_, 'clearance_m', 0.0))
        spring_index[f'{member}.x'] = add(
            f'{member}.x', st.central_x[member], s_.stiffness_n_per_m, s_.damping_n_s_per_m, clr
        )
        spring_index[f'{member}.y'] = add(
            f'{member}.y', st.central_y[member], s_.stiffness_n_per_m, s_.damping_n_s_per_m, clr
        )
        ku = s_.torsional_stiffness_n_per_m
        cu = s_.torsional_damping_n_s_per_m
        if ku > 0 or cu > 0:
            spring_index[f'{member}.u'] = add(f'{member}.u', st.central_u[member], ku, cu, 0.0)

    # ---- mean load (Eq. 13): T_1 = F_1 b_c w_n^2 m_es r_bs, w_n^2 = k_sm (1/m_es + 1/m_ep)
    omega_n = math.sqrt(sp.mean_stiffness_n_per_m * (1.0 / m_es + 1.0 / m_ep))
    r_bs = gs.base_radius_m('sun')
    F1 = exc.mean_force if mean_force is None else float(mean_force)
    torque = exc.input_torque_n_m
    T1 = (
        float(torque)
        if torque is not None and mean_force is None
        else F1 * b_c * omega_n**2 * m_es * r_bs
    )
    f0 = np.zeros(ndof)
    fc = np.zeros((L, ndof))
    fs = np.zeros((L, ndof))
    iu = st.index('sun.u')
    f0[iu] = T1 / r_bs  # torque on the sun in u = r_bs theta units
    # Eq. 14: f_l relative to F_1 (default) or, read literally, absolute in units of the
    # F_1 = 1 force b_c w_n^2 m_es (``excitation.force_harmonics_absolute``)
    T_unit = b_c * omega_n**2 * m_es * r_bs
    if force_harmonics_absolute is None:
        force_harmonics_absolute = bool(_get(exc, 'force_harmonics_absolute', False))
    if centrifugal_preload is None:
        centrifugal_preload = bool(_get(exc, 'centrifugal_preload', False))
    T_harm = T_unit if force_harmonics_absolute else T1
    for ell, (a, p) in enumerate(fh, start=1):
        fc[ell - 1, iu] = T_harm / r_bs * a * math.cos(p)
        fs[ell - 1, iu] = T_harm / r_bs * a * math.sin(p)
    # centrifugal planet preload m_p r_c Omega_c^2 (radial, outward; per (rad/s)^2 of Omega_c)
    centrifugal = np.zeros(ndof)
    if centrifugal_preload:
        r_c = gs.carrier_radius_m
        for i in range(n):
            centrifugal[st.index(f'planet{i + 1}.zeta')] = gs.members.planet.mass_kg * r_c

    # ---- local tooth faults
    f_spring, f_sev, f_per, f_cen, f_wid = [], [], [], [], []
    periods = [1]
    for flt in gs.faults:
        p = int(flt.planet_index)
        j = int(flt.tooth_index)
        eps = float(flt.engagement_fraction)
        if flt.member == 'sun':
            entries = [
                (idx_sp[i], zs, j + g_s[p] + zs * (psi[i] - psi[p]) / TWO_PI) for i in range(n)
            ]
            periods.append(zs)
        elif flt.member == 'ring':
            entries = [
                (idx_rp[i], zr, j + g_r[p] - zr * (psi[i] - psi[p]) / TWO_PI) for i in range(n)
            ]
            periods.append(zr)
        else:  # planet: its sun mesh, and its ring mesh half a planet turn later
            entries = [(idx_sp[p], zp, j + g_s[p]), (idx_rp[p], zp, j + g_s[p] + 0.5 * zp)]
            periods.append(zp)
        for spring, per, entry in entries:
            f_spring.append(spring)
            f_sev.append(float(flt.severity))
            f_per.append(float(per))
            f_cen.append(float(np.mod(entry + 0.5 * eps, per)))
            f_wid.append(eps)

    system = SpringSystem(
        mass=st.mass.copy(),
        G=np.vstack(rows),
        k_mean=np.asarray(kmean),
        damping=np.asarray(damp),
        clearance=np.asarray(clear),
        kc=np.asarray(kc_rows).reshape(len(rows), L),
        ks=np.asarray(ks_rows).reshape(len(rows), L),
        e0=np.asarray(e0),
        ec=np.asarray(ec_rows).reshape(len(rows), L),
        es=np.asarray(es_rows).reshape(len(rows), L),
        f0=f0,
        fc=fc,
        fs=fs,
        fault_spring=np.asarray(f_spring, dtype=np.int64),
        fault_severity=np.asarray(f_sev),
        fault_period=np.asarray(f_per),
        fault_center=np.asarray(f_cen),
        fault_width=np.asarray(f_wid),
        names=tuple(names),
    )
    return NonlinearModel(
        gearset=gs,
        structure=st,
        system=system,
        mesh_groups={
            'sun_planet': spring_index['sun_planet'],
            'ring_planet': spring_index['ring_planet'],
        },
        length_scale_m=b_c,
        convention=conv,
        omega_n=omega_n,
        input_torque_n_m=T1,
        excitation_period_cycles=lcm_int(periods),
        mesh_phase_cycles={'sun_planet': g_s, 'ring_planet': g_r},
        spring_index=spring_index,
        centrifugal_force_per_rad2=centrifugal,
    )


# --------------------------------------------------------------------------- SDOF oscillator
@dataclass(eq=False)
class BacklashOscillator:
    """Single-DOF nondimensional backlash oscillator (Kahraman & Singh 1990 type).

        x'' + 2 zeta x' + k(t) f_b(x) = F_m + F_a cos(Omega t),
        k(t) = 1 + sum_l k_l cos(l Omega t + lambda_l),

    in the same :class:`SpringSystem` form as the gear model, so that it runs through the
    same kernels, steady-state, sweep and continuation code. Its "speed" is the excitation
    frequency Omega itself (natural frequency 1), its mesh group ``'mesh'``, its length
    scale 1.

    Parameters
    ----------
    zeta : float, optional
        Damping ratio (default 0.05).
    backlash : float, optional
        Dead-zone half-width b (default 1).
    mean_force : float, optional
        F_m (default 0.1).
    alternating_force : float, optional
        F_a (default 0.05).
    stiffness_harmonics : tuple of (float, float), optional
        (k_l, lambda_l [rad]) per harmonic (default none: k = 1).
    """

    zeta: float = 0.05
    backlash: float = 1.0
    mean_force: float = 0.1
    alternating_force: float = 0.05
    stiffness_harmonics: tuple = ()

    def __post_init__(self):
        L = max(1, len(self.stiffness_harmonics))
        kc = np.zeros((1, L))
        ks = np.zeros((1, L))
        for ell, (a, lam) in enumerate(self.stiffness_harmonics, start=1):
            kc[0, ell - 1], ks[0, ell - 1] = a * math.cos(lam), a * math.sin(lam)
        fc = np.zeros((L, 1))
        fc[0, 0] = self.alternating_force
        self.system = SpringSystem(
            mass=np.ones(1),
            G=np.ones((1, 1)),
            k_mean=np.ones(1),
            damping=np.array([2.0 * self.zeta]),
            clearance=np.array([float(self.backlash)]),
            kc=kc,
            ks=ks,
            e0=np.zeros(1),
            ec=np.zeros((1, L)),
            es=np.zeros((1, L)),
            f0=np.array([float(self.mean_force)]),
            fc=fc,
            fs=np.zeros((L, 1)),
            fault_spring=np.zeros(0, dtype=np.int64),
            fault_severity=np.zeros(0),
            fault_period=np.zeros(0),
            fault_center=np.zeros(0),
            fault_width=np.zeros(0),
            names=('mesh',),
        )
        self.mesh_groups = {'mesh': np.array([0])}
        self.length_scale_m = 1.0
        self.excitation_period_cycles = 1

    def excitation_omega(self, speed: float) -> float:
        """The excitation frequency: the 'speed' itself.

        Parameters
        ----------
        speed : float
            Omega (nondimensional).

        Returns
        -------
        float
            Omega.
        """
        return float(speed)

    def static_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Static equilibrium under F_m (:func:`static_equilibrium`) and zero velocity.

        Returns
        -------
        q, v : ndarray, shape (1,)
            x and x'.
        """
        return static_equilibrium(self.system), np.zeros(1)


# --------------------------------------------------------------------------- oscillator kinds
def _single_spring_system(
    mass, k, c, b, e0=None, kharm=None, eharm=None, f0=None, fharm=None
) -> SpringSystem:
    """A SpringSystem of independent single-DOF oscillators (one spring per coordinate,
    G = identity). ``kharm``/``eharm``: per oscillator lists of (amplitude, phase) of
    k(s) = k (1 + sum k_l cos(l phi + lambda_l)) and e(s) = e0 (1 + sum e_l sin(l phi +
    phi_l)); ``fharm``: per oscillator lists of (absolute force amplitude, phase) of
    F(s) = f0 + sum F_l cos(l phi + p_l), phi = 2 pi s."""
    n = len(mass)
    e0 = np.zeros(n) if e0 is None else np.asarray(e0, dtype=float)
    f0 = np.zeros(n) if f0 is None else np.asarray(f0, dtype=float)
    kharm = kharm or [()] * n
    eharm = eharm or [()] * n
    fharm = fharm or [()] * n
    L = max(1, *(len(h) for h in (*kharm, *eharm, *fharm)))
    kc, ks, ec, es = (np.zeros((n, L)) for _ in range(4))
    fc, fs = np.zeros((L, n)), np.zeros((L, n))
    for j in range(n):
        for h, (a, p) in enumerate(kharm[j]):
            kc[j, h], ks[j, h] = a * math.cos(p), a * math.sin(p)
        for h, (a, p) in enumerate(eharm[j]):
            ec[j, h], es[j, h] = a * math.cos(p), a * math.sin(p)
        for h, (a, p) in enumerate(fharm[j]):
            fc[h, j], fs[h, j] = a * math.cos(p), a * math.sin(p)
    return SpringSystem(
        mass=np.asarray(mass, dtype=float),
        G=np.eye(n),
        k_mean=np.asarray(k, dtype=float),
        damping=np.asarray(c, dtype=float),
        clearance=np.asarray(b, dtype=float),
        kc=kc,
        ks=ks,
        e0=e0,
        ec=ec,
        es=es,
        f0=f0,
        fc=fc,
        fs=fs,
        fault_spring=np.zeros(0, dtype=np.int64),
        fault_severity=np.zeros(0),
        fault_period=np.zeros(0),
        fault_center=np.zeros(0),
        fault_width=np.zeros(0),
        names=tuple(f'osc{j}' for j in range(n)),
    )


class _SingleSpringOutputs(_MeshOutputs):
    """Outputs shared by the oscillator kinds (every coordinate is one mesh's deflection)."""

    excitation_period_cycles: int = 1
    phase_wrap_cycles: int = 1

    @property
    def n_planets(self) -> int:
        """Planets of the model: 1 (an oscillator stands for one mesh path)."""
        return 1

    @_shared_doc
    def excitation_hz(self, speed: float) -> float:
        """Frequency of the simulated mesh excitation, f_exc = w_m / 2 pi.

        Parameters
        ----------
        {speed}

        Returns
        -------
        float
            f_exc [Hz] (for ``kind: oscillator`` Omega / 2 pi in nondimensional time).
        """
        return self.excitation_omega(speed) / TWO_PI

    def static_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Static equilibrium under the mean load (:func:`static_equilibrium`).

        Returns
        -------
        q : ndarray, shape (ndof,)
            Deflections [m] (nondimensional for ``kind: oscillator``).
        v : ndarray, shape (ndof,)
            Zero velocities.
        """
        q = static_equilibrium(self.system)
        return q, np.zeros(self.system.ndof)

    def housing_force(self, *args, **kwargs):
        """Not defined for the oscillator kinds: their meshes are isolated, with no housing.

        Parameters
        ----------
        *args, **kwargs
            As :meth:`NonlinearModel.housing_force`; ignored.

        Raises
        ------
        GearSetError
            Always.
        """
        raise GearSetError(
            self.gearset.source,
            'kind',
            f'{self.gearset.kind} gear sets have no housing: their meshes are isolated',
        )


@dataclass(eq=False)
class MeshOscillatorModel(_KinematicExcitation, _SingleSpringOutputs):
    """``kind: mesh_oscillators``: each mesh of a planetary stage as an isolated single-DOF
    backlash oscillator (the uncoupled reading of the seed paper, docs/model.md).

    Mesh j (sun-planet, ring-planet) in physical units, x_j its deflection [m]:

        m_j x_j'' + c_j (x_j' - e_j') + k_j(t) f_b(x_j - e_j(t)) = F_j(t)

    with m_sp = 1 / (1/m_es + 1/m_ep), m_rp = m_ep (ring fixed), omega_j = sqrt(k_j / m_j),
    c_j = 2 xi_j sqrt(k_j m_j) (Eq. 23), k_j(t) of Eq. 20, e_j(t) of Eq. 21 and
    F_j(t) = F_1 b_c k_j (1 + sum_l f_l cos(l w_m t + p_l)) (with
    ``excitation.force_harmonics_absolute``: F_1 b_c k_j + sum_l f_l b_c k_j cos(l w_m t +
    p_l), Eq. 14 read literally). Divided by b_c omega_j^2 m_j this is the paper's
    dimensionless form with tau = omega_j t, F_1 and Omega_j = w_m / omega_j. The meshes
    share the excitation but are not coupled; there is no housing force.

    Attributes
    ----------
    gearset : GearSet
        The gear set.
    system : SpringSystem
        Two independent oscillators (G = I); coordinate and spring 0 is
        ``'sun_planet'``, 1 is ``'ring_planet'``.
    mesh_groups : dict of str to ndarray
        ``{'sun_planet': [0], 'ring_planet': [1]}``.
    length_scale_m : float
        b_c [m].
    convention : str
        ``'physical'`` (w_m = 2 pi f_m) or ``'paper'`` (w_m = f_m numerically).
    omega_n : float
        The sun-planet omega_j [rad/s] (the dX/dtau scale of the reports).
    mesh_omega_n : dict of str to float
        omega_j per mesh [rad/s] (2208.5 and 1732.5 for Table 1 as printed).
    equivalent_mass_kg : dict of str to float
        m_j per mesh [kg].
    input_torque_n_m : float, optional
        NaN (the meshes are loaded by forces, not a torque).
    """

    gearset: GearSet
    system: SpringSystem
    mesh_groups: dict
    length_scale_m: float
    convention: str
    omega_n: float
    mesh_omega_n: dict
    equivalent_mass_kg: dict
    input_torque_n_m: float = float('nan')

    @classmethod
    def from_gearset(
        cls,
        gearset: GearSet | str,
        *,
        convention: str | None = None,
        mean_force=None,
        force_harmonics_absolute: bool | None = None,
    ) -> MeshOscillatorModel:
        """Build the two mesh oscillators from a planetary gear set's data.

        Parameters
        ----------
        gearset : GearSet or str
            A gear set of ``kind: mesh_oscillators``, or a file path / bundled name
            (``'dong2021_uncoupled'``).
        convention : {'physical', 'paper'}, optional
            Excitation convention; default the file's.
        mean_force : float, optional
            F_1; default ``excitation.mean_force``.
        force_harmonics_absolute : bool, optional
            Read the f_l of Eq. 14 as absolute, in units of the F_1 = 1 force b_c k_j,
            instead of relative to F_1; default the file's
            ``excitation.force_harmonics_absolute`` (false).

        Returns
        -------
        MeshOscillatorModel
            The model.

        Raises
        ------
        ValueError
            If the convention is unknown.
        """
        gs = load_gearset(gearset) if isinstance(gearset, str) else gearset
        exc = gs.excitation
        conv = _convention(convention, exc)
        b_c = gs.nondimensional.length_scale_m
        m_es = gs.equivalent_mass_kg('sun')
        m_ep = gs.equivalent_mass_kg('planet')
        masses = {'sun_planet': 1.0 / (1.0 / m_es + 1.0 / m_ep), 'ring_planet': m_ep}
        F1 = exc.mean_force if mean_force is None else float(mean_force)
        fh = _harmonic_list(exc.force_harmonics)
        absolute = (
            bool(exc.force_harmonics_absolute)
            if force_harmonics_absolute is None
            else bool(force_harmonics_absolute)
        )
        mass, k, c, b, e0, kh, eh, f0, fhs = ([] for _ in range(9))
        for name in MESH_NAMES:
            mesh = gs.meshes[name]
            m, km = masses[name], mesh.mean_stiffness_n_per_m
            mass.append(m)
            k.append(km)
            c.append(2.0 * mesh.damping_ratio * math.sqrt(km * m))
            b.append(mesh.backlash_m)
            e0.append(mesh.transmission_error.mean_m)
            kh.append(_harmonic_list(mesh.stiffness_harmonics))
            eh.append(_harmonic_list(mesh.transmission_error.harmonics))
            f_unit = b_c * km  # the force of F_1 = 1: b_c omega_j^2 m_j
            f0.append(F1 * f_unit)
            scale = f_unit if absolute else F1 * f_unit
            fhs.append([(a * scale, p) for a, p in fh])
        system = _single_spring_system(mass, k, c, b, e0, kh, eh, f0, fhs)
        omegas = {n: math.sqrt(kj / mj) for n, kj, mj in zip(MESH_NAMES, k, mass)}
        return cls(
            gearset=gs,
            system=system,
            mesh_groups={n: np.array([j]) for j, n in enumerate(MESH_NAMES)},
            length_scale_m=b_c,
            convention=conv,
            omega_n=omegas['sun_planet'],
            mesh_omega_n=omegas,
            equivalent_mass_kg=masses,
        )

    def frequency_ratio(self, speed_rpm: float) -> dict:
        """Frequency ratio Omega_j = w_m / omega_j of each mesh oscillator.

        Parameters
        ----------
        speed_rpm : float
            Input speed [rpm].

        Returns
        -------
        dict of str to float
            Omega_j per mesh (1: primary resonance).
        """
        w = self.excitation_omega(speed_rpm)
        return {n: w / om for n, om in self.mesh_omega_n.items()}

    def resonance_rpm(self, order: float = 1.0) -> dict:
        """Input speed at which Omega_j = ``order``, per mesh.

        Parameters
        ----------
        order : float, optional
            Frequency ratio (default 1, the primary resonance; 2 or 1/2 for super- and
            subharmonic ones).

        Returns
        -------
        dict of str to float
            Speed [rpm] per mesh (9202 and 7219 rpm for dong2021_uncoupled at order 1, paper
            convention).
        """
        per_rpm = self.excitation_omega(1000.0) / 1000.0
        return {n: order * om / per_rpm for n, om in self.mesh_omega_n.items()}

    def describe(self) -> dict:
        """Derived constants for docs and the CLI: omega_j, m_j, primary-resonance speeds, mesh
        damping [N s/m] and mean mesh load [N] per mesh.
        """
        sy = self.system
        return {
            'ndof': self.ndof,
            'kind': 'mesh_oscillators',
            'convention': self.convention,
            'omega_n_rad_s': self.omega_n,
            'mesh_omega_n_rad_s': dict(self.mesh_omega_n),
            'equivalent_mass_kg': dict(self.equivalent_mass_kg),
            'primary_resonance_rpm': self.resonance_rpm(),
            'mesh_damping_n_s_per_m': {
                n: float(sy.damping[i[0]]) for n, i in self.mesh_groups.items()
            },
            'mean_mesh_load_n': {n: float(sy.f0[i[0]]) for n, i in self.mesh_groups.items()},
            'excitation_period_cycles': 1,
        }


#: mesh names of the planetary and mesh-oscillator models
MESH_NAMES = ('sun_planet', 'ring_planet')


@dataclass(eq=False)
class OscillatorModel(_SingleSpringOutputs):
    """``kind: oscillator``: one nondimensional backlash oscillator (time tau, natural
    frequency 1),

        x'' + 2 zeta x' + k(tau) f_b(x) = F_m + F_a cos(Omega tau),
        k(tau) = 1 + sum_l k_l cos(l Omega tau + lambda_l),

    built from a gear-set file's ``oscillator`` section (the :class:`BacklashOscillator` of
    the tests, with file, validation and the commands). Its "speed" is Omega itself, its
    mesh group ``'mesh'`` and its length scale 1 (x is reported as is).

    Attributes
    ----------
    gearset : GearSet
        The gear set.
    system : SpringSystem
        One spring on one coordinate.
    mesh_groups : dict of str to ndarray
        ``{'mesh': [0]}``.
    length_scale_m : float, optional
        1.
    convention : str, optional
        ``'nondimensional'``.
    omega_n : float, optional
        1 (tau is the oscillator's own time).
    input_torque_n_m : float, optional
        NaN.
    """

    gearset: GearSet
    system: SpringSystem
    mesh_groups: dict
    length_scale_m: float = 1.0
    convention: str = 'nondimensional'
    omega_n: float = 1.0
    input_torque_n_m: float = float('nan')

    @classmethod
    def from_gearset(
        cls, gearset: GearSet | str, *, convention: str | None = None, mean_force=None
    ) -> OscillatorModel:
        """Build the oscillator from a gear set's ``oscillator`` section.

        Parameters
        ----------
        gearset : GearSet or str
            A gear set of ``kind: oscillator``, or a file path / bundled name
            (``'backlash_oscillator'``).
        convention : str, optional
            Ignored (accepted for :func:`build_model`'s common options).
        mean_force : float, optional
            F_m; default ``oscillator.mean_force``.

        Returns
        -------
        OscillatorModel
            The model.
        """
        gs = load_gearset(gearset) if isinstance(gearset, str) else gearset
        o = gs.oscillator
        fm = o.mean_force if mean_force is None else float(mean_force)
        system = _single_spring_system(
            [1.0],
            [1.0],
            [2.0 * o.damping_ratio],
            [o.backlash],
            kharm=[_harmonic_list(o.stiffness_harmonics)],
            f0=[fm],
            fharm=[[(o.alternating_force, 0.0)]],
        )
        return cls(gearset=gs, system=system, mesh_groups={'mesh': np.array([0])})

    def mesh_frequency_hz(self, speed: float) -> float:
        """Excitation frequency per unit of tau, Omega / 2 pi.

        Parameters
        ----------
        speed : float
            Omega.

        Returns
        -------
        float
            Omega / 2 pi (cycles per unit tau).
        """
        return float(speed) / TWO_PI

    def excitation_omega(self, speed: float) -> float:
        """The excitation frequency: the swept 'speed' of an oscillator is Omega itself.

        Parameters
        ----------
        speed : float
            Omega.

        Returns
        -------
        float
            Omega.
        """
        return float(speed)

    def describe(self) -> dict:
        """Derived constants for docs and the CLI: damping ratio, backlash, mean and alternating
        force.
        """
        o = self.gearset.oscillator
        return {
            'ndof': 1,
            'kind': 'oscillator',
            'damping_ratio': o.damping_ratio,
            'backlash': o.backlash,
            'mean_force': float(self.system.f0[0]),
            'alternating_force': o.alternating_force,
            'excitation_period_cycles': 1,
        }
