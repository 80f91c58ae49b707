"""The parameter tables of ``docs/nodes.md``, generated from :mod:`.param_tables`.

``python -m planetary_monitor.nodes.param_docs`` rewrites every
``<!-- params:NODE:begin -->...<!-- params:NODE:end -->`` block of docs/nodes.md;
``test/nodes/test_params.py`` checks the file is current. Nothing in the package imports
this module.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

from planetary_monitor.nodes import param_tables
from planetary_monitor.nodes.params import ParamSpec, format_value

__all__ = ['markdown_table', 'all_node_specs', 'update_docs', 'DOCS_PATH', 'main']

DOCS_PATH = Path(__file__).resolve().parents[2] / 'docs' / 'nodes.md'


def markdown_table(specs: Sequence[ParamSpec]) -> str:
    """The parameter table of docs/nodes.md for one node.

    Parameters
    ----------
    specs : sequence of ParamSpec
        The node's parameter table.

    Returns
    -------
    str
        The markdown table, one row per parameter.
    """
    rows = [
        '| name | type | default | range / allowed | read-only | meaning |',
        '|---|---|---|---|---|---|',
    ]
    for s in specs:
        if isinstance(s.default, tuple):
            default = '[' + ', '.join(format_value(v) for v in s.default) + ']'
        elif isinstance(s.default, str):
            default = s.default if s.default else "''"
        else:
            default = format_value(s.default)
        rows.append(
            f'| `{s.name}` | {s.type_name} | `{default}` | {s.constraint_text} | '
            f'{"yes" if s.read_only else "no"} | {s.description} |'
        )
    return '\n'.join(rows) + '\n'


def all_node_specs() -> dict[str, Sequence[ParamSpec]]:
    """``{node name: specs}`` of every node."""
    return {
        'sensor_node': param_tables.SENSOR_PARAMS,
        'simulator_node': param_tables.SIMULATOR_PARAMS,
        'spectral_comparison_node': param_tables.COMPARISON_PARAMS,
        'opcua_bridge': param_tables.BRIDGE_PARAMS,
    }


def update_docs(text: str, tables: Mapping[str, Sequence[ParamSpec]] | None = None) -> str:
    """Replace every ``<!-- params:NODE:begin -->...<!-- params:NODE:end -->`` block.

    Parameters
    ----------
    text : str
        The markdown (docs/nodes.md).
    tables : mapping, optional
        ``{node name: specs}`` (default :func:`all_node_specs`).

    Returns
    -------
    str
        ``text`` with every block rewritten from the tables.

    Raises
    ------
    KeyError
        A block names a node that has no table.
    """
    tables = all_node_specs() if tables is None else tables

    def sub(match: re.Match) -> str:
        node = match.group(1)
        if node not in tables:
            raise KeyError(f'docs refer to unknown node {node!r}')
        return (
            f'<!-- params:{node}:begin -->\n{markdown_table(tables[node])}'
            f'<!-- params:{node}:end -->'
        )

    return re.sub(r'<!-- params:(\w+):begin -->.*?<!-- params:\1:end -->', sub, text, flags=re.S)


def main(argv: list[str] | None = None) -> int:
    """Rewrite the parameter tables of docs/nodes.md from the code.

    Parameters
    ----------
    argv : list of str, optional
        ``[path]`` of the file to rewrite (default docs/nodes.md).

    Returns
    -------
    int
        0.
    """
    path = Path(argv[0]) if argv else DOCS_PATH
    text = path.read_text()
    new = update_docs(text)
    if new != text:
        path.write_text(new)
        print(f'{path}: parameter tables updated')
    else:
        print(f'{path}: up to date')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
