"""The schema tables of ``docs/gearsets.md``, generated from the gear-set schema.

``python -m planetary_monitor.gearbox.schema_docs`` rewrites, for every gear-set kind of
:data:`~planetary_monitor.gearbox.gearset.KIND_SCHEMAS`, the block
``<!-- schema:KIND:begin -->...<!-- schema:KIND:end -->`` of docs/gearsets.md with that kind's
schema table; ``--check`` only reports whether the file is current (exit status 1 if not).
``test/gearbox/test_schema_docs.py`` checks the file is current, so a new kind cannot go
undocumented. Nothing in the package imports this module.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

from planetary_monitor.gearbox.gearset import KIND_SCHEMAS, schema_markdown

__all__ = ['DOCS_PATH', 'main', 'markers', 'update_docs']

#: The generated file (in the source tree).
DOCS_PATH = Path(__file__).resolve().parents[2] / 'docs' / 'gearsets.md'


def markers(kind: str) -> tuple[str, str]:
    """The begin and end markers of the schema table of a gear-set kind.

    Parameters
    ----------
    kind : str
        A key of :data:`~planetary_monitor.gearbox.gearset.KIND_SCHEMAS`.

    Returns
    -------
    tuple of str
        ``('<!-- schema:KIND:begin -->', '<!-- schema:KIND:end -->')``.
    """
    return f'<!-- schema:{kind}:begin -->', f'<!-- schema:{kind}:end -->'


def update_docs(text: str) -> str:
    """Return ``text`` with every generated block replaced by the current table.

    Parameters
    ----------
    text : str
        The Markdown document (docs/gearsets.md).

    Returns
    -------
    str
        The document with the schema table of every gear-set kind regenerated.

    Raises
    ------
    ValueError
        If a block's begin or end marker is missing or out of order.
    """
    for kind, schema in KIND_SCHEMAS.items():
        begin, end = markers(kind)
        i = text.find(begin)
        j = text.find(end, i + len(begin)) if i >= 0 else -1
        if i < 0 or j < 0:
            raise ValueError(
                f'docs: the markers {begin} ... {end} of gear-set kind {kind!r} are missing'
            )
        text = f'{text[:i]}{begin}\n{schema_markdown(schema)}\n{text[j:]}'
    return text


def main(argv: Sequence[str] | None = None) -> int:
    """Rewrite docs/gearsets.md (or, with ``--check``, report whether it is current).

    Parameters
    ----------
    argv : sequence of str, optional
        ``['--check']`` or nothing (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0 when the file is (now) current, 1 when ``--check`` finds it stale.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    text = DOCS_PATH.read_text(encoding='utf-8')
    new = update_docs(text)
    if '--check' in argv:
        if new != text:
            print(f'{DOCS_PATH}: out of date (run python -m {__spec__.name})', file=sys.stderr)
            return 1
        return 0
    if new != text:
        DOCS_PATH.write_text(new, encoding='utf-8')
        print(f'{DOCS_PATH}: updated')
    return 0


if __name__ == '__main__':  # pragma: no cover
    sys.exit(main())
