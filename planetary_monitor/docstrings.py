"""numpydoc fragments that several docstrings share, written once (ROS-free).

A docstring line that is nothing but ``{name}`` is replaced, when the function is defined,
by the fragment ``name``, every line indented as the placeholder was; so ``help()``, IDEs and
``test/test_docstrings.py`` see the full text, while the source holds it once (as scipy's
``doccer`` and matplotlib's ``_docstring`` do)::

    _DOC = {'samples': 'x : array_like\\n    Samples [signal units].'}

    @fill_doc(_DOC)
    def rms(x):
        \"\"\"Root mean square.

        Parameters
        ----------
        {samples}
        \"\"\"
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from typing import TypeVar

__all__ = ['fill_doc']

F = TypeVar('F', bound=Callable)

_PLACEHOLDER = re.compile(r'^(?P<indent>[ \t]*)\{(?P<name>[A-Za-z_]\w*)\}[ \t]*$')


def fill_doc(parts: Mapping[str, str]) -> Callable[[F], F]:
    """A decorator that puts the fragments ``parts`` into a docstring's placeholder lines.

    Parameters
    ----------
    parts : mapping of str to str
        Fragment name -> its text, unindented (continuation lines indented relative to the
        first, as in a numpydoc section); leading and trailing newlines are dropped.

    Returns
    -------
    callable
        The decorator; it returns the function itself with ``__doc__`` filled (unchanged
        under ``python -OO``, where there is no docstring).

    Raises
    ------
    KeyError
        When the decorated docstring has a placeholder line naming no fragment (a typo
        would otherwise leave ``{name}`` in the documentation).
    """

    def decorate(func: F) -> F:
        if not func.__doc__:
            return func
        lines = []
        for line in func.__doc__.split('\n'):
            m = _PLACEHOLDER.match(line)
            if m is None:
                lines.append(line)
                continue
            name = m.group('name')
            if name not in parts:
                raise KeyError(f'{func.__qualname__}: no docstring fragment {name!r}')
            fragment = parts[name].strip('\n').split('\n')
            lines += [(m.group('indent') + part).rstrip() for part in fragment]
        func.__doc__ = '\n'.join(lines)
        return func

    return decorate
