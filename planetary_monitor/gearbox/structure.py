"""Lumped-parameter structure of a planetary stage: degrees of freedom, mass matrix
and the deflection vectors of every mesh and bearing (Lin & Parker 1999 formulation,
as in the model notes: docs/model.md).

Coordinates live in the carrier frame. Central members j in (sun, [ring,] carrier) have
(x_j, y_j, u_j = r_j theta_j), r_j the base radius (carrier: planet-centre radius); planet
n has (zeta_n radial, eta_n tangential, u_n = r_bp theta_n). The DOF order is
sun, ring (only when elastic), carrier, planet 1..N: 3N+6 DOF with the ring fixed (the
paper), 3N+9 with it elastic.

Every spring of the model stretches by a linear function of the coordinates,
``delta = g . q``; this module gives the vectors g (rows of a matrix per spring family):

- sun-planet mesh:
  delta_sn = -x_s sin psi_sn + y_s cos psi_sn + u_s - zeta_n sin a_s - eta_n cos a_s + u_n
- ring-planet mesh:
  delta_rn = -x_r sin psi_rn + y_r cos psi_rn + u_r + zeta_n sin a_r - eta_n cos a_r - u_n
- planet bearing, radial:     x_c cos psi_n + y_c sin psi_n - zeta_n
- planet bearing, tangential: -x_c sin psi_n + y_c cos psi_n + u_c - eta_n
- central-member bearings: x_j, y_j (translational) and u_j (torsional), each alone,

with psi_sn = psi_n - a_s and psi_rn = psi_n + a_r (positive deflection = compression).
A spring of stiffness k adds k g g^T to the stiffness matrix and the force -k f(delta) g
to the equations of motion. Gyroscopic and centripetal terms (Omega_c G qdot,
Omega_c^2 K_Omega) are neglected: at the speeds of interest they are small (model-notes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planetary_monitor.gearbox.gearset import GearSet

__all__ = ['Structure', 'build_structure']


@dataclass(frozen=True)
class Structure:
    """DOF layout and spring geometry of one gear set.

    Attributes
    ----------
    dof_names : tuple of str
        Names of the coordinates, e.g. 'sun.x', 'planet2.u'.
    mass : ndarray
        Diagonal of the mass matrix [kg] (translational masses and I / r^2); read-only.
    sun_mesh, ring_mesh : ndarray
        (N, ndof) deflection vectors g of the sun-planet and ring-planet meshes (one row per
        planet; delta = g . q, positive = compression).
    planet_bearing_radial, planet_bearing_tangential : ndarray
        (N, ndof) deflection vectors of the planet bearings.
    central_x, central_y, central_u : dict
        Member -> (ndof,) unit vectors of the central members' bearing deflections (sun,
        carrier, ring if elastic).
    planet_angles_rad : tuple of float
        Planet position angles psi_n [rad].
    ring_fixed : bool
        Whether the ring coordinates are absent (3N+6 DOF) or present (3N+9).
    """

    dof_names: tuple[str, ...]
    mass: np.ndarray
    sun_mesh: np.ndarray
    ring_mesh: np.ndarray
    planet_bearing_radial: np.ndarray
    planet_bearing_tangential: np.ndarray
    central_x: dict
    central_y: dict
    central_u: dict
    planet_angles_rad: tuple[float, ...]
    ring_fixed: bool

    @property
    def ndof(self) -> int:
        return len(self.dof_names)

    @property
    def n_planets(self) -> int:
        return len(self.planet_angles_rad)

    def index(self, name: str) -> int:
        """Index of a coordinate by name.

        Parameters
        ----------
        name : str
            The coordinate, e.g. 'sun.u', 'planet1.zeta'.

        Returns
        -------
        int
            Its index in :attr:`dof_names`.
        """
        return self.dof_names.index(name)

    def mass_matrix(self) -> np.ndarray:
        """The diagonal mass matrix M [kg], (ndof, ndof)."""
        return np.diag(self.mass)

    def mean_stiffness_matrix(self, gearset: GearSet) -> np.ndarray:
        """Mean (linear, clearance-free) stiffness matrix K = sum_j k_j g_j g_j^T [N/m].

        Parameters
        ----------
        gearset : GearSet
            The gear set whose mean mesh and support stiffnesses are used.

        Returns
        -------
        ndarray
            K, (ndof, ndof), symmetric [N/m].
        """
        s = gearset.supports
        m = gearset.meshes
        K = (
            m.sun_planet.mean_stiffness_n_per_m * self.sun_mesh.T @ self.sun_mesh
            + m.ring_planet.mean_stiffness_n_per_m * self.ring_mesh.T @ self.ring_mesh
            + s.planet.stiffness_n_per_m
            * (
                self.planet_bearing_radial.T @ self.planet_bearing_radial
                + self.planet_bearing_tangential.T @ self.planet_bearing_tangential
            )
        )
        for member in self.central_x:
            sup = s[member]
            K += sup.stiffness_n_per_m * (
                np.outer(self.central_x[member], self.central_x[member])
                + np.outer(self.central_y[member], self.central_y[member])
            )
            K += sup.torsional_stiffness_n_per_m * np.outer(
                self.central_u[member], self.central_u[member]
            )
        return K


def build_structure(gearset: GearSet) -> Structure:
    """The DOF layout, masses and spring vectors of a gear set (see the module docstring).

    Parameters
    ----------
    gearset : GearSet
        A planetary gear set.

    Returns
    -------
    Structure
        Coordinates, masses [kg] and deflection vectors.
    """
    ring_fixed = bool(gearset.ring.fixed)
    central = ['sun'] + ([] if ring_fixed else ['ring']) + ['carrier']
    n = gearset.n_planets
    names: list[str] = []
    mass: list[float] = []
    for member in central:
        names += [f'{member}.x', f'{member}.y', f'{member}.u']
        m = gearset.members[member].mass_kg
        mass += [m, m, gearset.equivalent_mass_kg(member)]
    for i in range(n):
        names += [f'planet{i + 1}.zeta', f'planet{i + 1}.eta', f'planet{i + 1}.u']
        m = gearset.members.planet.mass_kg
        mass += [m, m, gearset.equivalent_mass_kg('planet')]
    ndof = len(names)
    idx = {name: k for k, name in enumerate(names)}
    a_s = gearset.sun_pressure_angle_rad
    a_r = gearset.ring_pressure_angle_rad
    psi = gearset.planet_angles_rad

    sun_mesh = np.zeros((n, ndof))
    ring_mesh = np.zeros((n, ndof))
    radial = np.zeros((n, ndof))
    tangential = np.zeros((n, ndof))
    for i, p in enumerate(psi):
        pl = f'planet{i + 1}'
        ps, pr = p - a_s, p + a_r
        g = sun_mesh[i]
        g[idx['sun.x']], g[idx['sun.y']], g[idx['sun.u']] = -math.sin(ps), math.cos(ps), 1.0
        g[idx[pl + '.zeta']], g[idx[pl + '.eta']], g[idx[pl + '.u']] = (
            -math.sin(a_s),
            -math.cos(a_s),
            1.0,
        )
        g = ring_mesh[i]
        if not ring_fixed:
            g[idx['ring.x']], g[idx['ring.y']], g[idx['ring.u']] = -math.sin(pr), math.cos(pr), 1.0
        g[idx[pl + '.zeta']], g[idx[pl + '.eta']], g[idx[pl + '.u']] = (
            math.sin(a_r),
            -math.cos(a_r),
            -1.0,
        )
        g = radial[i]
        g[idx['carrier.x']], g[idx['carrier.y']], g[idx[pl + '.zeta']] = (
            math.cos(p),
            math.sin(p),
            -1.0,
        )
        g = tangential[i]
        g[idx['carrier.x']], g[idx['carrier.y']], g[idx['carrier.u']] = (
            -math.sin(p),
            math.cos(p),
            1.0,
        )
        g[idx[pl + '.eta']] = -1.0

    def unit(name: str) -> np.ndarray:
        v = np.zeros(ndof)
        v[idx[name]] = 1.0
        v.setflags(write=False)
        return v

    cx = {m: unit(f'{m}.x') for m in central}
    cy = {m: unit(f'{m}.y') for m in central}
    cu = {m: unit(f'{m}.u') for m in central}
    arrays = [np.asarray(mass, dtype=float), sun_mesh, ring_mesh, radial, tangential]
    for a in arrays:
        a.setflags(write=False)
    return Structure(
        tuple(names),
        arrays[0],
        sun_mesh,
        ring_mesh,
        radial,
        tangential,
        cx,
        cy,
        cu,
        tuple(psi),
        ring_fixed,
    )
