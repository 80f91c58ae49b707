"""The bags under the paths of an ``analyze-fleet`` call (ROS-free).

A path is a bag (a rosbag2 directory, i.e. one with ``metadata.yaml``, or a single
``.mcap``/``.db3`` storage file) or a folder searched recursively for bags. A bag directory
is not searched further (its storage files belong to it); a storage file outside a bag
directory is a bag of its own, as ``analyze-bag`` reads it.
"""

from __future__ import annotations

import os
from pathlib import Path

from planetary_monitor.errors import DiscoveryError

__all__ = ['DiscoveryError', 'find_bags', 'bag_labels']

_STORAGE_SUFFIXES = ('.mcap', '.db3')


def _is_bag_dir(path: Path) -> bool:
    return (path / 'metadata.yaml').is_file()


def find_bags(paths: list[str | Path]) -> list[Path]:
    """Every bag under ``paths``, each once, in a stable (sorted per path) order.

    A bag is a folder with ``metadata.yaml`` (not searched further) or a ``.mcap``/``.db3``
    file; hidden folders are skipped.

    Parameters
    ----------
    paths : list of str or Path
        Bags, or folders searched recursively for bags.

    Returns
    -------
    list of Path
        The bags, as found (not resolved); a bag reached twice is listed once.

    Raises
    ------
    DiscoveryError
        a path does not exist, or no bag is found under any of them.
    """
    found: list[Path] = []
    seen: set[Path] = set()

    def add(p: Path) -> None:
        key = p.resolve()
        if key not in seen:
            seen.add(key)
            found.append(p)

    for raw in paths:
        path = Path(raw)
        if not path.exists():
            raise DiscoveryError(f'{path}: no such file or directory')
        if path.is_file():
            add(path)
            continue
        if _is_bag_dir(path):
            add(path)
            continue
        for root, dirs, files in os.walk(path):
            here = Path(root)
            dirs.sort()
            bag_dirs = [d for d in dirs if _is_bag_dir(here / d)]
            for d in bag_dirs:
                add(here / d)
            dirs[:] = [d for d in dirs if d not in bag_dirs and not d.startswith('.')]
            for f in sorted(files):
                if f.endswith(_STORAGE_SUFFIXES):
                    add(here / f)
    if not found:
        raise DiscoveryError(
            f'no bag found in {", ".join(str(p) for p in paths)} '
            '(a bag is a folder with metadata.yaml, or a .mcap/.db3 file)'
        )
    return found


def bag_labels(bags: list[Path]) -> list[str]:
    """A short, unique, file-system-safe label per bag (for its figures folder).

    The bag's name, with its parent folders prepended (joined by ``__``) where two bags
    share a name; characters other than letters, digits and ``._-`` become ``_``.

    Parameters
    ----------
    bags : list of Path
        The bags (:func:`find_bags`).

    Returns
    -------
    list of str
        One label per bag, in order.
    """
    parts = [list(b.resolve().parts[1:]) for b in bags]
    depth = [1] * len(bags)
    while True:
        labels = ['__'.join(p[-d:]) for p, d in zip(parts, depth)]
        clashes = {lb for lb in labels if labels.count(lb) > 1}
        if not clashes:
            break
        grown = False
        for i, lb in enumerate(labels):
            if lb in clashes and depth[i] < len(parts[i]):
                depth[i] += 1
                grown = True
        if not grown:  # pragma: no cover - resolved paths are unique
            labels = [f'{lb}_{i}' for i, lb in enumerate(labels)]
            break
    safe = []
    for lb in labels:
        text = ''.join(c if c.isalnum() or c in '._-' else '_' for c in lb)
        safe.append(text or 'bag')
    return safe
