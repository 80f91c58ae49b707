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
    """Eq. 22: x - b for x > b, 0 for |x| <= b, x + b for x < -b (b >= 0; b = 0: identity)."""
    x = np.asarray(x, dtype=float)
    return x - np.clip(x, -b, b)


def fault_window(x, width):
    """Smooth loaded-tooth window of a local fault, as a function of the distance ``x``
    (mesh cycles) from the window centre: 1 for |x| <= w/4, a raised-cosine ramp down to
    0 over w/4 < |x| < 3w/4, 0 beyond. Its half-height full width and its integral are
    both ``width`` (the rectangle of the same duration); it is C1, which a fixed-step
    integrator handles much better than a rectangle."""
    x = np.abs(np.asarray(x, dtype=float))
    u = (x - 0.25 * width) / (0.5 * width)
    return np.where(
        u <= 0.0, 1.0, np.where(u >= 1.0, 0.0, 0.5 * (1.0 + np.cos(np.pi * np.clip(u, 0.0, 1.0))))
    )


def lcm_int(values: Sequence[int]) -> int:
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
    """The flattened equations of motion (see the module docstring).

    Shapes: ``ndof`` coordinates, ``n`` springs, ``L`` harmonics, ``nf`` fault windows.

    Attributes:
        mass: (ndof,) diagonal mass matrix [kg].
        G: (n, ndof) deflection vectors g_j (dense); ``gptr, gidx, gval`` the same in CSR.
        k_mean, damping, clearance: (n,) mean stiffness [N/m], viscous damping [N s/m],
            dead-zone half-width b [m].
        kc, ks: (n, L) stiffness harmonics,
            k_j(s) = k_mean (1 + sum_l kc cos(l phi) - ks sin(l phi)), phi = 2 pi s
            (kc = k_l cos(lambda'), ks = k_l sin(lambda'), lambda' including the mesh phase).
        e0, ec, es: (n,), (n, L) transmission error
            e_j(s) = e0 (1 + sum_l ec sin(l phi) + es cos(l phi)).
        f0, fc, fs: (ndof,), (L, ndof) external force
            F(s) = f0 + sum_l fc cos(l phi) - fs sin(l phi) [N].
        fault_spring, fault_severity, fault_period, fault_center, fault_width: (nf,) fault
            windows: k_j is multiplied by (1 - severity * W(s - center, width)), the window
            W of :func:`fault_window` repeating every ``period`` mesh cycles.
        names: (n,) spring names ('sun_planet1', 'planet2.radial', 'sun.x', ...).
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
        """k_j(s) [N/m], shape (n, S): harmonics and fault windows included."""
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
        """(e_j(s), de_j/dt) [m, m/s], shape (n, S); ``omega`` = w_m [rad/s] = 2 pi ds/dt."""
        cl, sl, ell = self._harm(s)
        e = self.e0[:, None] * (1.0 + self.ec @ sl.T + self.es @ cl.T)
        edot = self.e0[:, None] * omega * ((self.ec * ell) @ cl.T - (self.es * ell) @ sl.T)
        return e, edot

    def force(self, s) -> np.ndarray:
        """External generalised force F(s) [N], shape (ndof, S)."""
        cl, sl, _ = self._harm(s)
        return self.f0[:, None] + self.fc.T @ cl.T - self.fs.T @ sl.T

    def linear_matrices(
        self, contact: str = 'all', stiffness: str = 'mean'
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M, K, C) of the linearised system. ``contact='all'`` keeps every spring,
        ``'free'`` drops the springs that have a dead zone (b > 0); ``stiffness`` 'mean' or
        'max' (k_mean (1 + sum |k_l|))."""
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

    def energy(self, q, v, s=0.0) -> np.ndarray:
        """Mechanical energy 1/2 v'Mv + sum_j k_j(s) F_b(g_j.q - e_j(s)), F_b = f_b^2 / 2 (the
        dead-zone potential); conserved when undamped, unforced and k, e constant.
        q, v: (ndof,) or (ndof, S)."""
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
    """Per-spring quantities for states q, v (ndof,) or (ndof, S) at phases s (S,):
    returns dict with 'x' = g.q - e (dead-zone argument, m), 'xdot' [m/s], 'k' [N/m],
    'force' = k f_b(x) + c xdot [N] (positive = compression), each (n, S)."""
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
    """Plain numpy right-hand side y' = F(t, y), y = (q, q'), of the equations of motion in
    the module docstring, with the excitation phase s = s0 + omega (t - t0) / 2 pi [cycles].
    The adaptive reference integrator of :mod:`planetary_monitor.gearbox.solvers` uses it; the
    compiled kernels implement exactly the same function on the same arrays."""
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
        """Fundamental excitation frequency w_m [rad/s] at ``speed``."""

    def static_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) of the static equilibrium under the mean load (the default start)."""


def static_equilibrium(system: SpringSystem, max_iter: int = 100) -> np.ndarray:
    """Static equilibrium under the mean force f0 with mean stiffness and mean transmission
    error: sum_j k_j f_b(g_j.q - e0_j) g_j = f0, solved by semismooth Newton on the
    piecewise-linear residual (springs inside their dead zone get a 1e-9 k regularisation
    in the Jacobian so that a floating member stays solvable)."""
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


# --------------------------------------------------------------------------- planetary
@dataclass(eq=False)
class NonlinearModel:
    """The planetary stage's nonlinear model, built from a :class:`GearSet`.

    Use :meth:`from_gearset` (or :func:`build_model`). Springs are ordered: sun-planet
    meshes 1..N, ring-planet meshes 1..N, planet bearings radial 1..N, tangential 1..N,
    then the central members' bearings (x, y, and u where a torsional stiffness or
    damping is given) for sun, [ring,] carrier. ``mesh_groups`` maps 'sun_planet' and
    'ring_planet' to the N spring indices of each family.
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
        """Build the model. ``convention`` ('physical' | 'paper') and ``mean_force`` (F_1)
        override the gear set's ``excitation`` section; the physics options (off by default,
        docs/model.md) ``force_harmonics_absolute`` (Eq. 14 read literally: f_l in units of
        the F_1 = 1 force) and ``centrifugal_preload`` (m_p r_c Omega_c^2 on every planet,
        see :meth:`system_for`) override ``excitation.force_harmonics_absolute`` /
        ``excitation.centrifugal_preload`` where the file has them."""
        gs = load_gearset(gearset) if isinstance(gearset, str) else gearset
        return _build_planetary(
            gs, convention, mean_force, force_harmonics_absolute, centrifugal_preload
        )

    # -- protocol ------------------------------------------------------------------------
    def mesh_frequency_hz(self, speed_rpm: float) -> float:
        """Kinematic gear-mesh frequency f_m [Hz] at input speed (Eqs. 9-11)."""
        return kinematics(self.gearset, speed_rpm).mesh_hz

    def excitation_omega(self, speed_rpm: float) -> float:
        """w_m [rad/s]: 2 pi f_m ('physical') or f_m numerically ('paper', model-notes item 7)."""
        fm = self.mesh_frequency_hz(speed_rpm)
        return TWO_PI * fm if self.convention == 'physical' else fm

    def excitation_hz(self, speed_rpm: float) -> float:
        """Frequency of the simulated mesh excitation, w_m / 2 pi [Hz] (= f_m, physical)."""
        return self.excitation_omega(speed_rpm) / TWO_PI

    def carrier_omega(self, speed_rpm: float) -> float:
        """Physical carrier speed Omega_c = 2 pi f_c [rad/s] at ``speed_rpm`` (either
        convention: the preload is a real-speed effect)."""
        return TWO_PI * kinematics(self.gearset, speed_rpm).carrier_hz

    def system_for(self, speed_rpm: float) -> SpringSystem:
        """The spring system at ``speed_rpm``: :attr:`system`, plus the centrifugal planet
        preload F_zeta = m_p r_c Omega_c^2 in f0 when ``excitation.centrifugal_preload`` is
        on (the only speed-dependent term; gyroscopic terms are neglected, docs/model.md)."""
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

    @property
    def ndof(self) -> int:
        return self.system.ndof

    @property
    def backlash_m(self) -> dict:
        c = self.system.clearance
        return {name: c[idx] for name, idx in self.mesh_groups.items()}

    # -- outputs -------------------------------------------------------------------------
    def springs(self, q, v, s, speed_rpm: float) -> dict:
        """:func:`spring_state` at this speed (all springs)."""
        return spring_state(self.system, s, q, v, self.excitation_omega(speed_rpm))

    def mesh_deflection(self, q, s) -> dict:
        """Relative mesh deflections delta - e [m] (the dead-zone argument; positive =
        drive-side compression): {'sun_planet': (N, S), 'ring_planet': (N, S)}."""
        q = np.asarray(q, dtype=float).reshape(self.ndof, -1)
        s = np.broadcast_to(np.asarray(s, dtype=float), (q.shape[1],))
        e, _ = self.system.transmission_error(s)
        x = self.system.G @ q - e
        return {name: x[idx] for name, idx in self.mesh_groups.items()}

    def mesh_force(self, q, v, s, speed_rpm: float) -> dict:
        """Dynamic mesh forces k(t) f(delta - e) + c (delta' - e') [N] along each line of
        action: {'sun_planet': (N, S), 'ring_planet': (N, S)}."""
        st = self.springs(q, v, s, speed_rpm)
        return {name: st['force'][idx] for name, idx in self.mesh_groups.items()}

    def bearing_force(self, q, v, s, speed_rpm: float) -> dict:
        """Bearing (support) spring forces k f_b(delta_b) + c delta_b' [N], positive =
        the spring stretched along its g (see structure): keys 'sun.x', 'sun.y', 'carrier.x',
        'carrier.y', ('ring.x', 'ring.y' if elastic), torsional 'sun.u'/'carrier.u'/'ring.u' when
        present, 'planet_radial' (N, S) and 'planet_tangential' (N, S). Carrier frame."""
        st = self.springs(q, v, s, speed_rpm)
        out = {}
        for name, idx in self.spring_index.items():
            if name in ('sun_planet', 'ring_planet'):
                continue
            out[name] = st['force'][idx]
        return out

    def carrier_angle_rad(self, s) -> np.ndarray:
        """Carrier rotation angle on the excitation timeline, 2 pi s / Z_r (one carrier turn
        per Z_r mesh cycles; = 2 pi f_c t in the physical convention)."""
        return TWO_PI * np.asarray(s, dtype=float) / self.gearset.geometry.ring_teeth

    def housing_force(self, q, v, s, speed_rpm: float, frame: str = 'fixed') -> np.ndarray:
        """Net force on the housing [N], shape (2, S) (x, y): the reactions of the ring-planet
        meshes (ring fixed) or of the ring bearing (ring elastic), plus the sun and carrier
        bearings. Computed in the carrier frame and, for ``frame='fixed'``, rotated by the
        carrier angle into the housing frame."""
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


def build_model(gearset: GearSet | str, **options):
    """The dynamic model of a gear set, by its ``kind``: :class:`NonlinearModel`
    ('planetary', :meth:`NonlinearModel.from_gearset`), :class:`MeshOscillatorModel`
    ('mesh_oscillators') or :class:`OscillatorModel` ('oscillator'). ``options``:
    ``convention`` ('physical' | 'paper'; ignored by 'oscillator') and ``mean_force`` (F_1)
    override the file's ``excitation`` section."""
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
    conv = convention or exc.convention
    if conv not in ('physical', 'paper'):
        raise ValueError(f"convention must be 'physical' or 'paper', got {conv!r}")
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
    """Single-DOF backlash oscillator x'' + 2 zeta x' + f_b(x) = F_m + F_a cos(Omega t)
    (dimensionless, Kahraman & Singh 1990 type), in the same :class:`SpringSystem` form so
    that it runs through the same kernels, steady-state and sweep code as the gear model.
    The 'speed' of this model is the excitation frequency Omega itself."""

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
        return float(speed)

    def static_state(self) -> tuple[np.ndarray, np.ndarray]:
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


class _SingleSpringOutputs:
    """Outputs shared by the oscillator kinds (every coordinate is one mesh's deflection)."""

    system: SpringSystem
    mesh_groups: dict
    excitation_period_cycles: int = 1
    phase_wrap_cycles: int = 1

    @property
    def ndof(self) -> int:
        return self.system.ndof

    @property
    def n_planets(self) -> int:
        return 1

    @property
    def backlash_m(self) -> dict:
        c = self.system.clearance
        return {name: c[idx] for name, idx in self.mesh_groups.items()}

    def excitation_hz(self, speed: float) -> float:
        return self.excitation_omega(speed) / TWO_PI

    def static_state(self) -> tuple[np.ndarray, np.ndarray]:
        q = static_equilibrium(self.system)
        return q, np.zeros(self.system.ndof)

    def springs(self, q, v, s, speed: float) -> dict:
        """:func:`spring_state` at this speed (one spring per mesh)."""
        return spring_state(self.system, s, q, v, self.excitation_omega(speed))

    def mesh_deflection(self, q, s) -> dict:
        """Relative deflections x - e per mesh, {mesh: (1, S)}."""
        q = np.asarray(q, dtype=float).reshape(self.ndof, -1)
        s = np.broadcast_to(np.asarray(s, dtype=float), (q.shape[1],))
        e, _ = self.system.transmission_error(s)
        x = self.system.G @ q - e
        return {name: x[idx] for name, idx in self.mesh_groups.items()}

    def mesh_force(self, q, v, s, speed: float) -> dict:
        st = self.springs(q, v, s, speed)
        return {name: st['force'][idx] for name, idx in self.mesh_groups.items()}

    def housing_force(self, *args, **kwargs):
        raise GearSetError(
            self.gearset.source,
            'kind',
            f'{self.gearset.kind} gear sets have no housing: their meshes are isolated',
        )


@dataclass(eq=False)
class MeshOscillatorModel(_SingleSpringOutputs):
    """``kind: mesh_oscillators``: each mesh of a planetary stage as its own isolated
    single-DOF backlash oscillator (the uncoupled reading of the seed paper, docs/model.md).

    Mesh j (sun-planet, ring-planet) in physical units, x_j its deflection [m]:

        m_j x_j'' + c_j (x_j' - e_j') + k_j(t) f_b(x_j - e_j(t)) = F_j(t)

    with m_sp = 1 / (1/m_es + 1/m_ep), m_rp = m_ep (ring fixed), omega_j = sqrt(k_j / m_j),
    c_j = 2 xi_j sqrt(k_j m_j) (Eq. 23), k_j(t) of Eq. 20, e_j(t) of Eq. 21 and the force
    F_j(t) = F_1 b_c k_j (1 + sum_l f_l cos(l w_m t)) (``force_harmonics_absolute``:
    F_1 b_c k_j + sum_l f_l b_c k_j cos(l w_m t), Eq. 14 read literally). Divided by
    b_c omega_j^2 m_j this is the paper's dimensionless form with tau = omega_j t, F_1 and
    Omega = w_m / omega_j. w_m = f_m numerically ('paper', the paper's convention) or
    2 pi f_m ('physical'). Coordinates, springs and ``mesh_groups`` are 0: 'sun_planet',
    1: 'ring_planet'; ``omega_n`` (the dX/dtau scale of the reports) is the sun-planet one.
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
        cls, gearset: GearSet | str, *, convention: str | None = None, mean_force=None
    ) -> MeshOscillatorModel:
        gs = load_gearset(gearset) if isinstance(gearset, str) else gearset
        exc = gs.excitation
        conv = convention or exc.convention
        if conv not in ('physical', 'paper'):
            raise ValueError(f"convention must be 'physical' or 'paper', got {conv!r}")
        b_c = gs.nondimensional.length_scale_m
        m_es = gs.equivalent_mass_kg('sun')
        m_ep = gs.equivalent_mass_kg('planet')
        masses = {'sun_planet': 1.0 / (1.0 / m_es + 1.0 / m_ep), 'ring_planet': m_ep}
        F1 = exc.mean_force if mean_force is None else float(mean_force)
        fh = _harmonic_list(exc.force_harmonics)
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
            scale = f_unit if exc.force_harmonics_absolute else F1 * f_unit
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

    def mesh_frequency_hz(self, speed_rpm: float) -> float:
        """Kinematic gear-mesh frequency f_m [Hz] (Eqs. 9-11)."""
        return kinematics(self.gearset, speed_rpm).mesh_hz

    def excitation_omega(self, speed_rpm: float) -> float:
        """w_m [rad/s]: 2 pi f_m ('physical') or f_m numerically ('paper')."""
        fm = self.mesh_frequency_hz(speed_rpm)
        return TWO_PI * fm if self.convention == 'physical' else fm

    def frequency_ratio(self, speed_rpm: float) -> dict:
        """Omega_j = w_m / omega_j of each mesh oscillator at ``speed_rpm``."""
        w = self.excitation_omega(speed_rpm)
        return {n: w / om for n, om in self.mesh_omega_n.items()}

    def resonance_rpm(self, order: float = 1.0) -> dict:
        """Input speed [rpm] at which Omega_j = ``order`` (1: primary resonance) per mesh."""
        per_rpm = self.excitation_omega(1000.0) / 1000.0
        return {n: order * om / per_rpm for n, om in self.mesh_omega_n.items()}

    def describe(self) -> dict:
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
    mesh group ``'mesh'`` and its length scale 1 (x is reported as is)."""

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
        """Excitation frequency Omega / 2 pi (per unit tau)."""
        return float(speed) / TWO_PI

    def excitation_omega(self, speed: float) -> float:
        """Omega: the swept 'speed' of an oscillator is the frequency ratio itself."""
        return float(speed)

    def describe(self) -> dict:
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
