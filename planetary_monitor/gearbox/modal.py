"""Linear modal analysis of a planetary stage (ROS-free).

The mean-stiffness linear model of :mod:`planetary_monitor.gearbox.structure` (no backlash, no
clearance, no damping, no time variation, gyroscopic terms neglected) has the undamped
free vibration

    M q'' + K q = 0,   K = sum_springs k g g^T  [N/m],   M = diag(m_i)  [kg],

with q the coordinates of the structure module (translations x, y, zeta, eta [m] and
rotations in translational units u = r theta [m]; the rotational "masses" are I / r^2).
Harmonic motion q = phi e^{i w t} gives the generalised symmetric eigenproblem

    K phi = w^2 M phi,   w = 2 pi f,

solved with :func:`scipy.linalg.eigh`. The mode shapes are mass-normalised,
Phi^T M Phi = I and Phi^T K Phi = diag(w^2). Which DOF set is used follows
``gearset.ring.fixed``: 3N+6 DOF with the ring fixed (the seed paper), 3N+9 with it
elastic (Lin & Parker 1999).

Mode classification (Lin & Parker, J. Vib. Acoust. 121 (1999) 316-321)
----------------------------------------------------------------------
For N >= 3 equally spaced planets the cyclic symmetry splits the coordinate space into
three K- and M-invariant subspaces. In mass-weighted coordinates y = M^(1/2) q, with the
planets' coordinates of one kind (zeta, eta or u) collected into a vector c in R^N:

- rotational:    central rotations u_j, and the planet component along (1, ..., 1)
                 (all planets move identically);
- translational: central translations x_j, y_j, and the planet components along
                 (cos psi_n) and (sin psi_n);
- planet:        the remaining planet motion, orthogonal to 1, cos psi_n and sin psi_n
                 (3(N-3) dimensions; the central members do not move).

The rotational subspace gives single modes (central members only rotate), the
translational subspace degenerate pairs (central members only translate), the planet
subspace modes of multiplicity N - 3. The planet subspace is invariant for *any*
spacing (a planet motion c with sum c_n = sum c_n cos psi_n = sum c_n sin psi_n = 0
exerts no net force or moment on the central members), and its frequencies are those of
one planet on its meshes and bearing with the central members held: they do not depend
on N. The rotational/translational split additionally needs sum_n exp(i psi_n) = 0 (true
for equal spacing and for diametrically opposed pairs); with unequally spaced planets
Lin & Parker's classes (and the multiplicities 2 and N - 3) no longer hold in general,
and modes that mix the subspaces are reported as 'mixed'.

Each mode group is classified from its energy fractions: for the M-orthonormal basis Y
of the group's eigenspace (mass-weighted), the fraction of the group's kinetic energy in
subspace c is trace(Y^T P_c Y) / m, with P_c the orthogonal projector onto the subspace.
This is independent of how eigh happened to pick the basis of a degenerate eigenspace.
A group is of class c when that fraction is >= 1 - ``purity_tol``. A group that is not
pure (an accidental coincidence of modes of different classes within ``rtol``) is
rotated within its eigenspace onto the subspaces (eigenvectors of Y^T (sum_c w_c P_c) Y)
and split, each part checked for purity again; if that fails the group is 'mixed'.

Consistency with Lin & Parker's multiplicities is checked for equally spaced planets
(rotational 1, translational 2 for N >= 3 (1 for N = 2), planet N - 3): a class part
whose size is a multiple k of the expected multiplicity becomes k entries at the same
frequency (an accidental coincidence, recorded in ``notes``); any other size is labelled
'mixed'. For unequally spaced planets the multiplicity is not checked (noted).

Tolerances (documented defaults of :func:`modal_analysis`):

- eigenvalues w^2 below ``zero_tol * max(w^2)`` (default 1e-12, i.e. f below 1e-6 f_max)
  are set to 0 (rigid-body modes; tiny negative round-off is clipped);
- frequencies are grouped as repeated when |f_j - f_i| <= ``rtol * max(f_i, f_j)``
  (default 1e-6), comparing with the first member of the group; numerically degenerate
  pairs agree to ~1e-12, physically distinct modes of a real gear set rarely come
  within 1e-6;
- purity of a class: energy fraction >= 1 - ``purity_tol`` (default 1e-6; in the
  bundled equally spaced sets the leakage is at round-off level, 1 - fraction ~1e-15).
  With unequally spaced planets a mode whose leakage is below the tolerance (it happens,
  e.g. 2e-9 .. 2e-8 for two modes of planets at 0, 100, 230 deg) is given its class.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from planetary_monitor.gearbox.gearset import GearSet
from planetary_monitor.gearbox.structure import Structure, build_structure
from planetary_monitor.units import TWO_PI, rad_s_to_hz

__all__ = [
    'MODE_TYPES',
    'ModeGroup',
    'ModalResult',
    'modal_analysis',
    'planet_block_frequencies_hz',
    'class_projectors',
    'energy_fractions',
    'planets_equally_spaced',
    'state_eigenvalues',
    'n_real_eigenvalues',
    'damped_modes',
    'mesh_mode_shares',
]

#: Mode types: Lin & Parker's three classes, and 'mixed' for modes outside them.
MODE_TYPES = ('rotational', 'translational', 'planet', 'mixed')
_CLASSES = ('rotational', 'translational', 'planet')
_BODIES = ('sun', 'ring', 'carrier', 'planets')


@dataclass(frozen=True)
class ModeGroup:
    """One natural frequency with its multiplicity.

    Attributes
    ----------
    frequency_hz
        natural frequency f = w / 2 pi [Hz] (mean over the group's modes).
    type
        'rotational', 'translational', 'planet' or 'mixed'.
    multiplicity
        number of independent mode shapes at this frequency.
    indices
        columns of :attr:`ModalResult.mode_shapes` spanning the group.
    energy_fraction
        share of the group's kinetic energy (equivalently, of its
        strain energy: they are equal in a mode) per body: 'sun', 'ring', 'carrier',
        'planets' (sums to 1; 'ring' is 0 with the ring fixed).
    class_fraction
        share of the kinetic energy in the rotational, translational and
        planet subspaces (diagnostic of the classification; sums to 1).
    """

    frequency_hz: float
    type: str
    multiplicity: int
    indices: tuple[int, ...]
    energy_fraction: Mapping[str, float] = field(default_factory=dict)
    class_fraction: Mapping[str, float] = field(default_factory=dict)

    @property
    def dominant_body(self) -> str:
        """The body holding most of the mode's kinetic energy."""
        return max(self.energy_fraction, key=self.energy_fraction.get)


@dataclass(frozen=True, eq=False)
class ModalResult:
    """Natural frequencies, mass-normalised mode shapes and classified mode groups.

    Attributes
    ----------
    gearset_name
        ``gearset.name``.
    ring_fixed
        True for the 3N+6 model (ring fixed), False for 3N+9.
    n_planets
        N.
    equally_spaced
        whether the planets are equally spaced (Lin & Parker's classes).
    dof_names
        coordinate names (``Structure.dof_names``).
    mass
        diagonal of M [kg] (translational masses and I / r^2).
    stiffness
        mean stiffness matrix K [N/m].
    frequencies_hz
        all natural frequencies [Hz], ascending, repeats included.
    mode_shapes
        (ndof, ndof) array, column k the mode of ``frequencies_hz[k]``,
        normalised to phi^T M phi = 1 (units kg^-1/2).
    groups
        mode groups, ascending in frequency, each repeated frequency once.
    notes
        remarks on the classification (unequal spacing, coincidences, mixed modes).
    """

    gearset_name: str
    ring_fixed: bool
    n_planets: int
    equally_spaced: bool
    dof_names: tuple[str, ...]
    mass: np.ndarray
    stiffness: np.ndarray
    frequencies_hz: np.ndarray
    mode_shapes: np.ndarray
    groups: tuple[ModeGroup, ...]
    notes: tuple[str, ...] = ()

    @property
    def ndof(self) -> int:
        return len(self.dof_names)

    def count(self, mode_type: str) -> int:
        """Number of groups of one type.

        Parameters
        ----------
        mode_type : str
            ``'rotational'``, ``'translational'``, ``'planet'`` or ``'mixed'``.

        Returns
        -------
        int
            The groups of that type (a multiple mode counts once).
        """
        return sum(1 for g in self.groups if g.type == mode_type)

    def frequencies_of(self, mode_type: str) -> list[float]:
        """Group frequencies of one type, ascending.

        Parameters
        ----------
        mode_type : str
            ``'rotational'``, ``'translational'``, ``'planet'`` or ``'mixed'``.

        Returns
        -------
        list of float
            Natural frequencies [Hz].
        """
        return [g.frequency_hz for g in self.groups if g.type == mode_type]

    def to_dict(self) -> dict:
        """The JSON document of ``planetary-monitor modes --json``::

            {"gearset": name, "ring_fixed": bool, "dof": ndof,
             "modes": [{"frequency_hz", "type", "multiplicity", "energy_fraction"}, ...]}

        ascending, each repeated frequency listed once; frequencies rounded to 1 mHz,
        energy fractions to 1e-4. A "notes" list is added only when there are notes
        (unequally spaced planets, coincident or mixed modes).
        """
        doc = {
            'gearset': self.gearset_name,
            'ring_fixed': bool(self.ring_fixed),
            'dof': int(self.ndof),
            'modes': [
                {
                    'frequency_hz': round(float(g.frequency_hz), 3),
                    'type': g.type,
                    'multiplicity': int(g.multiplicity),
                    'energy_fraction': {
                        b: round(float(g.energy_fraction.get(b, 0.0)), 4) for b in _BODIES
                    },
                }
                for g in self.groups
            ],
        }
        if self.notes:
            doc['notes'] = list(self.notes)
        return doc

    def format_table(self) -> str:
        """Plain-text table: frequency, type, multiplicity, dominant body."""
        lines = [
            f'{self.gearset_name}: {self.ndof} DOF, ring '
            f'{"fixed" if self.ring_fixed else "elastic"}, '
            f'N = {self.n_planets}{"" if self.equally_spaced else " (unequally spaced)"}',
            f'  {"frequency (Hz)":>14s}  {"type":<13s} {"mult":>4s}  dominant',
        ]
        for g in self.groups:
            lines.append(
                f'  {g.frequency_hz:14.2f}  {g.type:<13s} {g.multiplicity:4d}  {g.dominant_body}'
            )
        lines += [f'  note: {n}' for n in self.notes]
        return '\n'.join(lines)


# --------------------------------------------------------------------------- helpers
def planets_equally_spaced(angles_rad, tol_rad: float = 1e-8) -> bool:
    """Whether the planet position angles are equally spaced (any common offset).

    Parameters
    ----------
    angles_rad : sequence of float
        Planet position angles psi_n [rad].
    tol_rad : float, optional
        Tolerance on each gap against 2 pi / N [rad].

    Returns
    -------
    bool
        True for equal spacing (and for one or no planet).
    """
    n = len(angles_rad)
    if n <= 1:
        return True
    a = np.sort(np.mod(np.asarray(angles_rad, dtype=float), TWO_PI))
    gaps = np.diff(np.append(a, a[0] + TWO_PI))
    return bool(np.all(np.abs(gaps - TWO_PI / n) <= tol_rad))


def _orthonormal_columns(a: np.ndarray, rtol: float = 1e-10) -> np.ndarray:
    """Orthonormal basis of the column space of ``a`` (rank-revealing SVD)."""
    if a.size == 0:
        return a.reshape(a.shape[0], 0)
    u, s, _ = np.linalg.svd(a, full_matrices=False)
    if s.size == 0 or s[0] == 0:
        return u[:, :0]
    return u[:, s > rtol * s[0]]


def class_projectors(structure: Structure) -> dict[str, np.ndarray]:
    """Orthogonal projectors (ndof x ndof, mass-weighted coordinates y = M^(1/2) q) onto
    the rotational, translational and planet subspaces (module docstring). They are
    mutually orthogonal and sum to the identity.

    The planet split uses the actual angles psi_n: B0 = span{1}, B1 = span{cos psi_n,
    sin psi_n} minus its B0 part, B2 = the rest. For equal spacing these are the cyclic
    harmonics 0, +-1 and 2..N-2. Planet coordinates of one kind share one mass, so
    the projection commutes with the mass weighting.

    Parameters
    ----------
    structure : Structure
        The DOF layout (:func:`~planetary_monitor.gearbox.structure.build_structure`).

    Returns
    -------
    dict
        ``'rotational'``, ``'translational'``, ``'planet'`` -> (ndof, ndof) projector.
    """
    names = structure.dof_names
    ndof = len(names)
    n = structure.n_planets
    psi = np.asarray(structure.planet_angles_rad, dtype=float)
    ones = np.ones((n, 1)) / math.sqrt(n)
    trig = np.column_stack([np.cos(psi), np.sin(psi)])
    trig = trig - ones @ (ones.T @ trig)
    b1 = _orthonormal_columns(trig)
    p0 = ones @ ones.T
    p1 = b1 @ b1.T
    p2 = np.eye(n) - p0 - p1
    proj = {c: np.zeros((ndof, ndof)) for c in _CLASSES}
    for k, name in enumerate(names):
        body, coord = name.split('.')
        if not body.startswith('planet'):
            proj['rotational' if coord == 'u' else 'translational'][k, k] = 1.0
    for coord in ('zeta', 'eta', 'u'):
        idx = [structure.index(f'planet{i + 1}.{coord}') for i in range(n)]
        ix = np.ix_(idx, idx)
        proj['rotational'][ix] = p0
        proj['translational'][ix] = p1
        proj['planet'][ix] = p2
    return proj


def _body_of(name: str) -> str:
    body = name.split('.')[0]
    return 'planets' if body.startswith('planet') else body


def energy_fractions(dof_names, mass: np.ndarray, shapes: np.ndarray) -> dict[str, float]:
    """Kinetic-energy share per body of the modes in the columns of ``shapes`` together.

    sum_k m_i phi_ik^2 over each body's DOFs, divided by the total (basis-independent within
    a degenerate eigenspace).

    Parameters
    ----------
    dof_names : sequence of str
        Coordinate names (``'sun.x'``, ``'planet2.u'``, ...).
    mass : ndarray
        Diagonal of the mass matrix [kg].
    shapes : ndarray
        Mode shapes, (ndof,) or (ndof, k).

    Returns
    -------
    dict
        Body ('sun', 'ring', 'carrier', 'planets') -> share in [0, 1].
    """
    shapes = np.asarray(shapes, dtype=float).reshape(len(dof_names), -1)
    e = np.asarray(mass)[:, None] * shapes**2
    per_dof = e.sum(axis=1)
    total = per_dof.sum()
    out = {b: 0.0 for b in _BODIES}
    for name, v in zip(dof_names, per_dof):
        out[_body_of(name)] += float(v)
    if total > 0:
        out = {b: v / total for b, v in out.items()}
    return out


def planet_block_frequencies_hz(gearset: GearSet) -> np.ndarray:
    """Natural frequencies of one planet on its meshes and bearing, central members fixed.

    The planet's (zeta, eta, u) on its sun mesh, ring mesh and bearing: the planet-mode
    frequencies of Lin & Parker (independent of N and of the spacing).

    Parameters
    ----------
    gearset : GearSet
        A planetary gear set.

    Returns
    -------
    ndarray
        Three frequencies [Hz], ascending.
    """
    st = build_structure(gearset)
    K = st.mean_stiffness_matrix(gearset)
    idx = [st.index(f'planet1.{c}') for c in ('zeta', 'eta', 'u')]
    w2 = scipy.linalg.eigh(K[np.ix_(idx, idx)], np.diag(st.mass[idx]), eigvals_only=True)
    return rad_s_to_hz(np.sqrt(np.clip(w2, 0.0, None)))


def _group_eigenvalues(freqs: np.ndarray, rtol: float) -> list[list[int]]:
    groups: list[list[int]] = []
    for k, f in enumerate(freqs):
        if groups:
            f0 = freqs[groups[-1][0]]
            if (f == 0.0 and f0 == 0.0) or abs(f - f0) <= rtol * max(f, f0):
                groups[-1].append(k)
                continue
        groups.append([k])
    return groups


def _expected_multiplicity(mode_class: str, n: int, equally_spaced: bool) -> int | None:
    """Lin & Parker's multiplicity of a class, or None when it is not fixed."""
    if mode_class == 'planet':
        return n - 3 if n >= 4 else None
    if not equally_spaced or n < 2:
        return None
    if mode_class == 'rotational':
        return 1
    return 2 if n >= 3 else 1


# --------------------------------------------------------------------------- analysis
def modal_analysis(
    gearset: GearSet, *, rtol: float = 1e-6, purity_tol: float = 1e-6, zero_tol: float = 1e-12
) -> ModalResult:
    """Natural frequencies [Hz], mass-normalised mode shapes and Lin & Parker mode
    classes of the mean-stiffness linear model of ``gearset``.

    Solves K phi = w^2 M phi (scipy.linalg.eigh) for the 3N+6 (ring fixed) or 3N+9
    (ring elastic) DOF model of :mod:`planetary_monitor.gearbox.structure`; f = w / 2 pi.

    Parameters
    ----------
    gearset
        a validated gear set.
    rtol
        relative tolerance on f for grouping repeated frequencies.
    purity_tol
        a group is of a class when >= 1 - purity_tol of its kinetic energy
        lies in that class's subspace.
    zero_tol
        eigenvalues w^2 below zero_tol * max(w^2) are rigid-body modes, set to 0.

    Returns
    -------
    ModalResult
        a :class:`ModalResult`.
    """
    st = build_structure(gearset)
    n = st.n_planets
    M = st.mass_matrix()
    K = st.mean_stiffness_matrix(gearset)
    K = 0.5 * (K + K.T)
    lam, phi = scipy.linalg.eigh(K, M)
    lam_max = float(np.max(np.abs(lam))) if lam.size else 0.0
    lam = np.where(lam < zero_tol * lam_max, 0.0, lam)
    # Deterministic signs: the largest mass-weighted component of each mode positive.
    sqrt_m = np.sqrt(st.mass)
    y = sqrt_m[:, None] * phi
    lead = np.argmax(np.abs(y), axis=0)
    phi = phi * np.where(y[lead, np.arange(y.shape[1])] < 0, -1.0, 1.0)
    freqs = rad_s_to_hz(np.sqrt(lam))

    equal = planets_equally_spaced(st.planet_angles_rad)
    proj = class_projectors(st)
    notes: list[str] = []
    if not equal:
        notes.append(
            "planets are not equally spaced: Lin & Parker's rotational/translational classes "
            "and multiplicities hold for equal spacing; modes outside a class are 'mixed' "
            '(planet modes persist for any spacing)'
        )
    elif n < 3:
        notes.append(
            f"N = {n}: Lin & Parker's classes are stated for N >= 3"
            + (
                ' (N = 2: translational modes are single)'
                if n == 2
                else " (one planet couples central translation and rotation: modes are 'mixed')"
            )
        )

    groups: list[ModeGroup] = []
    for members in _group_eigenvalues(freqs, rtol):
        idx = np.asarray(members)
        yg = sqrt_m[:, None] * phi[:, idx]
        m = len(members)
        cf = {c: float(np.trace(yg.T @ proj[c] @ yg)) / m for c in _CLASSES}
        parts: list[tuple[str, list[int]]] = []
        best = max(cf, key=cf.get)
        if cf[best] >= 1.0 - purity_tol:
            parts = [(best, list(members))]
        elif m > 1:
            # Accidental coincidence of classes: rotate the basis onto the subspaces.
            a = sum(w * (yg.T @ proj[c] @ yg) for w, c in zip((1.0, 2.0, 4.0), _CLASSES))
            _, v = np.linalg.eigh(0.5 * (a + a.T))
            rotated = phi[:, idx] @ v
            yr = sqrt_m[:, None] * rotated
            labels = []
            for j in range(m):
                fr = {c: float(yr[:, j] @ proj[c] @ yr[:, j]) for c in _CLASSES}
                c = max(fr, key=fr.get)
                labels.append(c if fr[c] >= 1.0 - purity_tol else None)
            if None not in labels:
                phi[:, idx] = rotated
                for c in _CLASSES:
                    cols = [members[j] for j in range(m) if labels[j] == c]
                    if cols:
                        parts.append((c, cols))
                notes.append(
                    f'modes of different classes coincide at {freqs[idx].mean():.3f} Hz ('
                    + ', '.join(f'{c} {len(cols)}' for c, cols in parts)
                    + ')'
                )
        if not parts:
            parts = [('mixed', list(members))]
            if equal and n >= 3:
                notes.append(
                    f'modes at {freqs[idx].mean():.3f} Hz mix the classes '
                    f'(rotational {cf["rotational"]:.3g}, translational '
                    f'{cf["translational"]:.3g}, '
                    f'planet {cf["planet"]:.3g})'
                )
        for c, cols in parts:
            expected = _expected_multiplicity(c, n, equal) if c != 'mixed' else None
            chunks = [cols]
            if expected is not None and len(cols) != expected:
                if len(cols) % expected == 0:
                    chunks = [cols[i : i + expected] for i in range(0, len(cols), expected)]
                    notes.append(
                        f'{len(chunks)} {c} modes coincide at {freqs[cols].mean():.3f} Hz'
                    )
                else:
                    notes.append(
                        f'{len(cols)} {c}-like mode(s) at {freqs[cols].mean():.3f} Hz where '
                        f"Lin & Parker give multiplicity {expected}: labelled 'mixed'"
                    )
                    c = 'mixed'
            for chunk in chunks:
                ci = np.asarray(chunk)
                w2 = np.einsum('ik,ij,jk->k', phi[:, ci], K, phi[:, ci])
                f = (
                    float(rad_s_to_hz(np.sqrt(max(float(np.mean(w2)), 0.0))))
                    if lam[ci].any()
                    else 0.0
                )
                yc = sqrt_m[:, None] * phi[:, ci]
                groups.append(
                    ModeGroup(
                        frequency_hz=f,
                        type=c,
                        multiplicity=len(chunk),
                        indices=tuple(int(i) for i in chunk),
                        energy_fraction=energy_fractions(st.dof_names, st.mass, phi[:, ci]),
                        class_fraction={
                            k: float(np.trace(yc.T @ proj[k] @ yc)) / len(chunk) for k in _CLASSES
                        },
                    )
                )
    groups.sort(key=lambda g: (g.frequency_hz, g.indices))
    n_mixed = sum(g.multiplicity for g in groups if g.type == 'mixed')
    if n_mixed and not (equal and n >= 3):
        notes.append(f"{n_mixed} of {st.ndof} modes mix the classes ('mixed')")
    for arr in (phi, freqs):
        arr.setflags(write=False)
    mass = np.array(st.mass)
    mass.setflags(write=False)
    K.setflags(write=False)
    return ModalResult(
        gearset_name=str(gearset.name),
        ring_fixed=st.ring_fixed,
        n_planets=n,
        equally_spaced=equal,
        dof_names=st.dof_names,
        mass=mass,
        stiffness=K,
        frequencies_hz=freqs,
        mode_shapes=phi,
        groups=tuple(groups),
        notes=tuple(notes),
    )


# --------------------------------------------------------------------------- damped system
def state_eigenvalues(system) -> np.ndarray:
    """Eigenvalues lambda [1/s] of the damped linearised system.

    All springs engaged at their mean stiffness (``system.state_matrix('all', 'mean')``, from
    M, K, C of a :class:`planetary_monitor.gearbox.model.SpringSystem`), in first-order form

        x' = A x,   A = [[0, I], [-M^-1 K, -M^-1 C]],   x = (q, q').

    Parameters
    ----------
    system : SpringSystem
        The flattened model (``model.system``).

    Returns
    -------
    numpy.ndarray
        The 2 ndof eigenvalues, complex [1/s].
    """
    return np.linalg.eigvals(system.state_matrix('all', 'mean'))


def n_real_eigenvalues(system) -> int:
    """Number of real eigenvalues of :func:`state_eigenvalues` (overdamped motions).

    Parameters
    ----------
    system : SpringSystem
        The flattened model.

    Returns
    -------
    int
        Count of eigenvalues with |Im lambda| <= 1e-6 max |lambda|.
    """
    lam = state_eigenvalues(system)
    return int(np.sum(np.abs(lam.imag) <= 1e-6 * np.abs(lam).max()))


def damped_modes(system, rtol: float = 1e-4) -> list[dict]:
    """The oscillating modes of the *damped* linearised system, lowest first.

    For each complex pair lambda = -zeta w_n +/- i w_n sqrt(1 - zeta^2) of
    :func:`state_eigenvalues`: the natural frequency f = |lambda| / 2 pi, the damped
    frequency f_d = Im(lambda) / 2 pi and the damping ratio zeta = -Re(lambda) / |lambda|.
    Overdamped (real) eigenvalues are left out (:func:`n_real_eigenvalues` counts them);
    frequencies within ``rtol`` of the previous one count as one mode of higher
    multiplicity.

    Parameters
    ----------
    system : SpringSystem
        The flattened model (``model.system``).
    rtol : float
        Relative tolerance for repeated frequencies.

    Returns
    -------
    list of dict
        ``frequency_hz`` (|lambda| / 2 pi), ``damped_frequency_hz``, ``damping_ratio``,
        ``multiplicity``.
    """
    lam = state_eigenvalues(system)
    cx = lam[lam.imag > 1e-6 * np.abs(lam).max()]
    w = np.abs(cx)
    out: list[dict] = []
    seen: list[float] = []
    for i in np.argsort(w):
        f = float(rad_s_to_hz(w[i]))
        if seen and abs(f - seen[-1]) <= rtol * f:
            out[-1]['multiplicity'] += 1
            continue
        seen.append(f)
        out.append(
            {
                'frequency_hz': f,
                'damped_frequency_hz': float(rad_s_to_hz(cx[i].imag)),
                'damping_ratio': float(-cx[i].real / w[i]),
                'multiplicity': 1,
            }
        )
    return out


def mesh_mode_shares(model, mesh: str = 'sun_planet', planet: int = 0, rtol: float = 1e-6):
    """How much of one mesh's motion each coupled mode carries, and the resonant
    amplification of the mesh deflection that results.

    Undamped mean-stiffness modes K phi_r = w_r^2 M phi_r (mass-normalised). A force pair
    F along the mesh (its deflection vector g, delta = g . q) deflects the mesh statically
    by delta_st = g' K^-1 g F = sum_r (g . phi_r)^2 / w_r^2 F. Mode r's share of that
    compliance is

        s_r = ((g . phi_r)^2 / w_r^2) / (g' K^-1 g),   sum_r s_r = 1,

    (summed over a degenerate group), and at its resonance the mesh deflection is amplified
    over the static one by about

        A_r = s_r / (2 zeta_r) + (1 - s_r),   zeta_r = phi_r' C phi_r / (2 w_r)

    (the resonant mode plus the others quasi-statically; modal damping from the diagonal of
    the modal damping matrix). An isolated mesh has s = 1 and A = 1 / (2 zeta).

    Parameters
    ----------
    model : DynamicModel
        A model with ``system`` and ``mesh_groups`` (e.g. ``build_model('dong2021')``).
    mesh : str
        Mesh group (``'sun_planet'`` or ``'ring_planet'``).
    planet : int
        Which planet's mesh (0-based).
    rtol : float
        Relative tolerance for grouping degenerate frequencies.

    Returns
    -------
    list of dict
        Per mode group, lowest first: ``frequency_hz``, ``multiplicity``, ``damping_ratio``
        (modal), ``share`` (s_r), ``amplification`` (A_r).
    """
    sy = model.system
    M, K, C = sy.linear_matrices('all', 'mean')
    w2, phi = scipy.linalg.eigh(K, M)
    w2 = np.clip(w2, 0.0, None)
    g = sy.G[int(model.mesh_groups[mesh][planet])]
    compliance = float(g @ np.linalg.solve(K, g))
    proj = (g @ phi) ** 2
    zeta = np.einsum('ir,ij,jr->r', phi, C, phi) / (2.0 * np.sqrt(np.maximum(w2, 1e-300)))
    f = rad_s_to_hz(np.sqrt(w2))
    out: list[dict] = []
    for r in range(len(w2)):
        if w2[r] <= 0:
            continue
        share = float(proj[r] / w2[r] / compliance)
        if out and abs(f[r] - out[-1]['frequency_hz']) <= rtol * f[r]:
            out[-1]['multiplicity'] += 1
            out[-1]['share'] += share
            continue
        out.append(
            {
                'frequency_hz': float(f[r]),
                'multiplicity': 1,
                'damping_ratio': float(zeta[r]),
                'share': share,
            }
        )
    for o in out:
        o['amplification'] = o['share'] / (2.0 * o['damping_ratio']) + (1.0 - o['share'])
    return out
