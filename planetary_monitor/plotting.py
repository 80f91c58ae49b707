"""Plotting plumbing shared by every figure of the project (matplotlib, Agg backend).

Figures are drawn by the layer that owns their data (:mod:`planetary_monitor.gearbox.plots`
for model analyses, :mod:`planetary_monitor.monitoring.figures` for monitoring); this module
only makes and saves them, so no computing module imports a plotting one.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ['new_figure', 'save_figure']


def new_figure(rows: int = 1, cols: int = 1, width: float = 10.0, row_height: float = 3.2):
    """A figure with a ``rows`` x ``cols`` grid of axes (always 2-D), constrained layout.

    Parameters
    ----------
    rows, cols : int
        Grid of axes.
    width : float
        Figure width [in].
    row_height : float
        Height of one row [in].

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : ndarray of Axes, shape (rows, cols)
    """
    fig, axes = plt.subplots(
        rows, cols, figsize=(width, row_height * rows), squeeze=False, constrained_layout=True
    )
    return fig, axes


def save_figure(fig, path: str | Path, dpi: int = 110) -> Path:
    """Write ``fig`` as a PNG at ``path`` (parent folders created) and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or Path
        Output file.
    dpi : int
        Resolution [dots per inch].

    Returns
    -------
    Path
        The written file.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path
