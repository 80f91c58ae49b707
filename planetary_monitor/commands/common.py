"""Shared pieces of the subcommands: gear-set options, JSON output, user errors."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from planetary_monitor.errors import UserError
from planetary_monitor.gearbox.gearset import GearSet, GearSetError, load_gearset

__all__ = [
    'UserError',
    'add_gearset_arguments',
    'add_joint_argument',
    'add_overrides_argument',
    'add_param_argument',
    'pipeline_param',
    'gearset_from_args',
    'json_text',
    'print_json',
    'positive_float',
    'non_negative_float',
    'positive_int',
    'non_negative_int',
]


def add_gearset_arguments(parser: argparse.ArgumentParser, optional: bool = False) -> None:
    """GEARSET (a path or a bundled name) and the repeatable ``--set dotted.key=value``."""
    if optional:
        parser.add_argument(
            'gearset',
            nargs='?',
            default=None,
            metavar='GEARSET',
            help='gear-set file or bundled name (e.g. dong2021)',
        )
    else:
        parser.add_argument(
            'gearset', metavar='GEARSET', help='gear-set file or bundled name (e.g. dong2021)'
        )
    add_overrides_argument(
        parser, 'override a gear-set value, e.g. --set planets.count=4 (repeatable)'
    )


def add_overrides_argument(
    parser: argparse.ArgumentParser, help: str = 'override a gear-set value (repeatable)'
) -> None:
    """The repeatable ``--set dotted.key=value`` (gear-set overrides, into ``overrides``)."""
    parser.add_argument(
        '--set', dest='overrides', action='append', default=[], metavar='KEY=VALUE', help=help
    )


def add_param_argument(parser: argparse.ArgumentParser, help: str) -> None:
    """The repeatable ``--param FIELD=VALUE`` (pipeline parameters, into ``params``)."""
    parser.add_argument(
        '--param',
        dest='params',
        action='append',
        default=[],
        type=pipeline_param,
        metavar='FIELD=VALUE',
        help=help,
    )


def add_joint_argument(parser: argparse.ArgumentParser) -> None:
    """``--joint NAME``: the joint of the input speed in the bag's joint states."""
    parser.add_argument(
        '--joint',
        default='input_shaft',
        help='joint name of the input speed (default input_shaft)',
    )


def pipeline_param(text: str) -> tuple[str, str]:
    """An argparse type: ``FIELD=VALUE`` with FIELD a :class:`PipelineConfig` field."""
    from planetary_monitor.monitoring.config import PipelineConfig

    key, sep, value = text.partition('=')
    if not sep or key not in PipelineConfig.field_names():
        names = ', '.join(PipelineConfig.field_names())
        raise argparse.ArgumentTypeError(
            f'expected FIELD=VALUE with FIELD one of {names}; got {text!r}'
        )
    return key, value


def gearset_from_args(args: argparse.Namespace) -> GearSet:
    try:
        return load_gearset(args.gearset, args.overrides)
    except GearSetError as exc:
        raise UserError(str(exc)) from None


def _json_default(obj: Any) -> Any:
    try:
        import numpy as np

        if isinstance(obj, np.generic):
            return obj.item()
        if isinstance(obj, np.ndarray):
            return obj.tolist()
    except ImportError:  # pragma: no cover
        pass
    raise TypeError(f'not JSON serialisable: {type(obj).__name__}')


def _finite(obj: Any) -> Any:
    """NaN/inf are not JSON: they become null."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def json_text(document: Any) -> str:
    """The text of one JSON document as the commands write it, with its final newline.

    Parameters
    ----------
    document : any
        Dicts, lists, tuples, str, int, float, bool, None, and numpy scalars and arrays
        (written as numbers and lists); a NaN or infinite float is written as ``null``.

    Returns
    -------
    str
        The document, indented by 2, ending in ``'\\n'``.
    """
    text = json.dumps(_finite(document), indent=2, default=_json_default, allow_nan=False)
    return text + '\n'


def print_json(document: Any) -> None:
    """Write one JSON document to stdout (and nothing else)."""
    sys.stdout.write(json_text(document))


def _number_parser(kind: type, accept, rule: str):
    """An argparse type: ``kind`` (float or int) that satisfies ``accept``, else an error
    naming ``rule``."""
    noun = 'a number' if kind is float else 'an integer'

    def parse(text: str):
        try:
            v = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f'expected {noun}, got {text!r}') from None
        if (kind is float and not math.isfinite(v)) or not accept(v):
            raise argparse.ArgumentTypeError(f'must be {rule}, got {text!r}')
        return v

    return parse


positive_float = _number_parser(float, lambda v: v > 0, 'a positive number')
non_negative_float = _number_parser(float, lambda v: v >= 0, 'a number >= 0')
positive_int = _number_parser(int, lambda v: v >= 1, 'an integer >= 1')
non_negative_int = _number_parser(int, lambda v: v >= 0, 'an integer >= 0')
