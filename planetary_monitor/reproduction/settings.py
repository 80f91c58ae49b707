"""What the reproduction of the seed paper runs: the gear sets, the claims' speeds and
tolerances, the Sect. 4.2 parameter studies and the grids (:class:`Settings`: the full run
or the ``--quick`` smoke test). Shared by runs, verdicts and report."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass

import numpy as np

from planetary_monitor.gearbox.analyses import speed_grid

__all__ = [
    'GEARSET',
    'CONTEXT_GEARSET',
    'CONVENTIONS',
    'PERIOD_SPEEDS',
    'SPECTRUM_SPEEDS',
    'JUMP_CLAIMS',
    'JUMP_TOL',
    'SENSITIVITY',
    'NO_PLANET_CLEARANCE',
    'ANCHOR_PROBE_FACTOR',
    'STUDIES',
    'UNCOUPLED',
    'UNCOUPLED_GEARSET',
    'COLUMNS',
    'GAMMA_RS_BASE',
    'GAMMA_RS_VARY',
    'MAP_FORCE_KEY',
    'MAP_DAMPING_KEY',
    'MAP_TE_KEY',
    'Settings',
    'Progress',
]

GEARSET = 'dong2021'
#: the third column of the report: each mesh as an isolated oscillator (issue 12)
UNCOUPLED_GEARSET = 'dong2021_uncoupled'
UNCOUPLED = 'uncoupled'
CONTEXT_GEARSET = 'dong2021_consistent'
CONVENTIONS = ('physical', 'paper')
#: the report's columns: the coupled model in both conventions, the uncoupled reading
COLUMNS = (*CONVENTIONS, UNCOUPLED)
#: gamma_rs sensitivity: the sun-ring mesh phase, with planet mesh phasing on
GAMMA_RS_BASE = 'planets.mesh_phasing=true'
GAMMA_RS_VARY = 'planets.sun_ring_phase_cycles=0,0.25,0.5'
#: regime maps: the smallest X_min over (F_1, zeta) and (F_1, e_1) at the resonance speeds
MAP_FORCE_KEY = 'excitation.mean_force'
MAP_DAMPING_KEY = 'meshes.*.damping_ratio'
MAP_TE_KEY = 'meshes.*.transmission_error.harmonics[0].amplitude'
PERIOD_SPEEDS = {2000.0: 3, 4000.0: 2, 8000.0: 1}  # Figs. 3-4
SPECTRUM_SPEEDS = (1500.0, 2000.0, 2500.0)  # Figs. 15-17, Tables 4-6
JUMP_CLAIMS = {'sun_planet': 9100.0, 'ring_planet': 7100.0}  # Fig. 5a, 5b
JUMP_TOL = 0.05  # +-5 % of the claimed speed
SENSITIVITY = 'excitation.mean_force=0.1'  # context run, not used in the verdicts
NO_PLANET_CLEARANCE = 'supports.planet.clearance_m=0'  # diagnostic of non-periodic responses
#: the carrier anchor probe: the lowest mode again with a this-times stiffer anchor
ANCHOR_PROBE_FACTOR = 4.0

# Sect. 4.2 parameter sets. Sect. 4.1 gives external k = 0.1, 0.04, 0.05 and internal
# k = 0.05, 0.02, 0.01 (the gear-set file); Figs. 7-9 use external k3 = 0.02.
K3_FIGS_7_9 = 'meshes.sun_planet.stiffness_harmonics[2].amplitude=0.02'
STUDIES = {
    'fig6': dict(
        title='Fig. 6: time-varying mesh stiffness harmonics (both meshes)',
        base=['meshes.sun_planet.damping_ratio=0.035', 'meshes.ring_planet.damping_ratio=0.035'],
        vary=[
            'meshes.*.stiffness_harmonics[0].amplitude=0,0.05,0.1',
            'meshes.*.stiffness_harmonics[1].amplitude=0,0.02,0.04',
            'meshes.*.stiffness_harmonics[2].amplitude=0,0.01,0.05',
        ],
        labels=['k = 0, 0, 0', 'k = 0.05, 0.02, 0.01', 'k = 0.1, 0.04, 0.05'],
    ),
    'fig7': dict(
        title='Fig. 7: mesh damping ratio (both meshes)',
        base=[K3_FIGS_7_9],
        vary=['meshes.*.damping_ratio=0.025,0.04,0.1'],
        labels=None,
    ),
    'fig8': dict(
        title='Fig. 8: external exciting force F_1',
        base=[K3_FIGS_7_9],
        vary=['excitation.mean_force=1,1.25,1.5'],
        labels=None,
    ),
    'fig9': dict(
        title='Fig. 9: backlash (both meshes)',
        base=[K3_FIGS_7_9],
        vary=['meshes.*.backlash_m=10e-6,5e-6,0'],
        labels=['b = 10 µm', 'b = 5 µm', 'b = 0'],
    ),
}


@dataclass
class Settings:
    """Grids and period counts of a reproduction run (:meth:`make`).

    Attributes
    ----------
    quick : bool
        The ``--quick`` smoke test (coarse grids, few periods) rather than the full run.
    speeds : ndarray
        Input speeds of Fig. 5 and the bifurcation diagrams [rpm].
    study_speeds : ndarray
        Input speeds of the parameter studies and the context run [rpm].
    sweep_transient, sweep_kept : int
        Excitation periods discarded and kept per sweep point.
    resp_transient, resp_kept : int
        Excitation periods discarded and kept per time response (Figs. 3-4).
    spec_kept : int
        Excitation periods of a spectrum (one Hann window).
    bif_kept : int
        Excitation periods kept per speed of a bifurcation diagram.
    persistence_factor : int
        A response that is not period-1 is re-run with this many times the transient.
    map_speeds : int
        Speeds per resonance window of a regime map.
    map_force : tuple of float
        Nondimensional mean mesh forces F_1 of the regime maps.
    map_damping : tuple of float
        Mesh damping ratios zeta of the regime maps [-].
    map_te : tuple of float
        First transmission-error harmonic amplitudes e_1 of the regime maps
        (nondimensional).
    """

    quick: bool
    speeds: np.ndarray
    study_speeds: np.ndarray
    sweep_transient: int
    sweep_kept: int
    resp_transient: int
    resp_kept: int
    spec_kept: int
    bif_kept: int
    persistence_factor: int
    map_speeds: int = 12
    map_force: tuple = (0.25, 0.5, 1.0, 1.5, 2.0)
    map_damping: tuple = (0.01, 0.025, 0.05, 0.1)
    map_te: tuple = (0.0, 0.05, 0.1, 0.2)

    @classmethod
    def make(cls, quick: bool) -> Settings:
        """The settings of the full run or of the quick smoke test.

        Parameters
        ----------
        quick : bool
            The ``--quick`` settings (1000-10000 rpm in 1500 rpm steps, short responses).

        Returns
        -------
        Settings
            The full run: 50-12000 rpm in 50 rpm steps (studies 100-12000 in 100), 150 + 50
            periods per sweep point.
        """
        if quick:
            return cls(
                True,
                speed_grid(1000, 10000, 1500),
                speed_grid(1000, 10000, 1500),
                40,
                16,
                60,
                32,
                64,
                16,
                3,
                4,
                (0.5, 1.0, 2.0),
                (0.025, 0.1),
                (0.05, 0.2),
            )
        return cls(
            False,
            speed_grid(50, 12000, 50),
            speed_grid(100, 12000, 100),
            150,
            50,
            300,
            128,
            256,
            64,
            40,
        )

    def describe(self) -> str:
        """The grids and periods in one paragraph, for the report."""
        s, q = self.speeds, self.study_speeds
        return (
            f'Fig. 5 and bifurcation diagrams: speeds {s[0]:g}–{s[-1]:g} rpm in steps of '
            f'{s[1] - s[0]:g} rpm '
            f'({len(s)} speeds); parameter studies and the context run: {q[0]:g}–{q[-1]:g} rpm in '
            'steps of '
            f'{q[1] - q[0]:g} rpm ({len(q)} speeds); sweeps with continuation up and down; each '
            f'sweep point {self.sweep_transient} transient + '
            f'{self.sweep_kept} kept excitation periods (the first point of a branch 3× the '
            'transient); '
            f'time responses {self.resp_transient} + {self.resp_kept} periods; spectra over '
            f'{self.spec_kept} periods (one Hann window); bifurcation diagrams '
            f'{self.sweep_transient} + '
            f'{self.bif_kept} periods per speed, speed up'
        )


class Progress:
    """Progress messages on stderr, each with the time since the start [s].

    Parameters
    ----------
    enabled : bool
        Print them (False: silent).
    """

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.t0 = time.perf_counter()

    def __call__(self, msg: str) -> None:
        if self.enabled:
            print(f'[{time.perf_counter() - self.t0:7.1f} s] {msg}', file=sys.stderr, flush=True)
