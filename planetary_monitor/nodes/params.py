"""The parameters of the planetary_monitor nodes: :class:`ParamSpec` and what is made of it.

Every node describes its parameters with a tuple of :class:`ParamSpec` (name, default,
type, range, read-only flag, meaning, extra checks), in
:mod:`~planetary_monitor.nodes.param_tables`. From that one table come

* the declarations (:func:`declare_parameters`) with a ``ParameterDescriptor`` each
  (description, ``FloatingPointRange`` / ``IntegerRange``, ``read_only``,
  ``additional_constraints``),
* the start-up validation: a bad value raises
  :class:`~planetary_monitor.nodes.runtime.StartupError`, which
  :func:`~planetary_monitor.nodes.runtime.run_nodes` turns into ONE fatal log line and exit
  status 2,
* the run-time validation (:class:`ParameterHandler`): ``add_on_set_parameters_callback``
  rejects a bad value with ``SetParametersResult(successful=False, reason=...)``; accepted
  changes are applied in ``add_post_set_parameters_callback``,
* the parameter tables of ``docs/nodes.md`` (:mod:`planetary_monitor.nodes.param_docs`).

This module imports no node module (the node modules import it) and reaches rclpy's
internals only through :mod:`planetary_monitor.nodes.runtime`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.exceptions import ParameterException
from rclpy.parameter import Parameter

from planetary_monitor.docstrings import fill_doc
from planetary_monitor.errors import PlanetaryMonitorError
from planetary_monitor.gearbox.gearset import GearSetError, load_gearset
from planetary_monitor.nodes.runtime import StartupError, parameter_overrides, store_empty_array

__all__ = [
    'ParamSpec',
    'StartupError',
    'declare_parameters',
    'ParameterHandler',
    'check_value',
    'positive',
    'non_negative',
    'format_value',
    'load_gearset_param',
    'startup_errors',
]

_KINDS = {
    # kind: (ROS type name for docs, python check)
    'double': ('double', lambda v: isinstance(v, float)),
    'integer': ('integer', lambda v: isinstance(v, int) and not isinstance(v, bool)),
    'string': ('string', lambda v: isinstance(v, str)),
    'bool': ('bool', lambda v: isinstance(v, bool)),
    'string_array': (
        'string[]',
        lambda v: isinstance(v, (list, tuple)) and all(isinstance(x, str) for x in v),
    ),
    'double_array': (
        'double[]',
        lambda v: isinstance(v, (list, tuple)) and all(isinstance(x, float) for x in v),
    ),
}


_CHECK_DOC = {
    'check': """Parameters
----------
value : float
    The value.

Returns
-------
str or None
    The problem, or None.""",
}


@fill_doc(_CHECK_DOC)
def positive(value: Any) -> str | None:
    """Check (a :attr:`ParamSpec.check`): a finite number > 0.

    {check}
    """
    return None if math.isfinite(value) and value > 0 else 'must be > 0'


@fill_doc(_CHECK_DOC)
def non_negative(value: Any) -> str | None:
    """Check (a :attr:`ParamSpec.check`): a finite number >= 0.

    {check}
    """
    return None if math.isfinite(value) and value >= 0 else 'must be >= 0'


@dataclass(frozen=True)
class ParamSpec:
    """One node parameter.

    Attributes
    ----------
    name : str
        Parameter name.
    default : object
        Default value (its Python type gives the ROS type unless ``kind`` is set; a tuple of
        str is a string array).
    description : str
        Meaning, with the unit, shown in the descriptor and in docs/nodes.md.
    kind : str
        'double', 'integer', 'string', 'bool', 'string_array', 'double_array'
        ('' = from ``default``).
    range : tuple of float, optional
        Inclusive (low, high) for doubles and integers -> ``FloatingPointRange`` /
        ``IntegerRange`` (enforced by rclpy itself).
    read_only : bool
        The value cannot change at run time (``ros2 param set`` is refused).
    choices : tuple of str
        Allowed values of a string parameter.
    check : callable, optional
        Extra check, value -> error text or None (e.g. :func:`positive`).
    constraints : str
        Human-readable constraint text (``additional_constraints``); derived from
        range/choices/check when empty.
    """

    name: str
    default: Any
    description: str
    kind: str = ''
    range: tuple[float, float] | None = None
    read_only: bool = False
    choices: tuple[str, ...] = ()
    check: Callable[[Any], str | None] | None = None
    constraints: str = ''

    def __post_init__(self):
        kind = self.kind or _infer_kind(self.default)
        object.__setattr__(self, 'kind', kind)
        if kind not in _KINDS:
            raise ValueError(f'{self.name}: unknown parameter kind {kind!r}')
        if isinstance(self.default, list):
            object.__setattr__(self, 'default', tuple(self.default))

    @property
    def type_name(self) -> str:
        return _KINDS[self.kind][0]

    @property
    def constraint_text(self) -> str:
        if self.constraints:
            return self.constraints
        parts = []
        if self.range is not None:
            parts.append(f'[{format_value(self.range[0])}, {format_value(self.range[1])}]')
        if self.choices:
            parts.append('one of ' + ', '.join(f'`{c}`' for c in self.choices))
        if self.check is positive:
            parts.append('> 0')
        elif self.check is non_negative:
            parts.append('>= 0')
        return '; '.join(parts)

    def descriptor(self):
        """The ``rcl_interfaces/ParameterDescriptor`` of this parameter."""
        d = ParameterDescriptor(
            description=self.description,
            read_only=self.read_only,
            additional_constraints=self.constraint_text,
        )
        if self.range is not None and self.kind == 'double':
            d.floating_point_range = [
                FloatingPointRange(
                    from_value=float(self.range[0]), to_value=float(self.range[1]), step=0.0
                )
            ]
        elif self.range is not None and self.kind == 'integer':
            d.integer_range = [
                IntegerRange(from_value=int(self.range[0]), to_value=int(self.range[1]), step=1)
            ]
        return d

    def ros_type(self):
        """The ``rclpy.parameter.Parameter.Type`` of this parameter."""
        return {
            'double': Parameter.Type.DOUBLE,
            'integer': Parameter.Type.INTEGER,
            'string': Parameter.Type.STRING,
            'bool': Parameter.Type.BOOL,
            'string_array': Parameter.Type.STRING_ARRAY,
            'double_array': Parameter.Type.DOUBLE_ARRAY,
        }[self.kind]


def _infer_kind(default: Any) -> str:
    if isinstance(default, bool):
        return 'bool'
    if isinstance(default, int):
        return 'integer'
    if isinstance(default, float):
        return 'double'
    if isinstance(default, str):
        return 'string'
    if isinstance(default, (list, tuple)):
        if default and all(isinstance(x, float) for x in default):
            return 'double_array'
        return 'string_array'
    raise ValueError(f'cannot infer a parameter type from {default!r}')


def format_value(value: Any) -> str:
    """A parameter value as docs and error messages print it (``inf``, ``%g``).

    Parameters
    ----------
    value : object
        The value.

    Returns
    -------
    str
        Its text.
    """
    if isinstance(value, float):
        if math.isinf(value):
            return 'inf' if value > 0 else '-inf'
        return f'{value:g}'
    return str(value)


def check_value(spec: ParamSpec, value: Any) -> str | None:
    """Validate one value against its spec.

    Parameters
    ----------
    spec : ParamSpec
        The parameter.
    value : object
        The value.

    Returns
    -------
    str or None
        The reason it is bad, or None.
    """
    if not _KINDS[spec.kind][1](value):
        return f'must be of type {spec.type_name}, got {value!r}'
    if spec.kind == 'double' and not math.isfinite(value):
        return f'must be finite, got {value!r}'
    if spec.range is not None and not spec.range[0] <= value <= spec.range[1]:
        low, high = (format_value(v) for v in spec.range)
        return f'must be within [{low}, {high}], got {value!r}'
    if spec.choices and value not in spec.choices:
        return f'must be one of {", ".join(spec.choices)}; got {value!r}'
    if spec.check is not None:
        problem = spec.check(value)
        if problem:
            return f'{problem}, got {value!r}'
    return None


def declare_parameters(node, specs: Sequence[ParamSpec]) -> dict[str, Any]:
    """Declare ``specs`` on ``node`` and return ``{name: value}`` (arrays as tuples).

    Parameter overrides (``-p``, ``--params-file``, ``parameter_overrides=``) take
    precedence over the defaults. An integer given for a double parameter
    (``-p window_s:=2``) is accepted as a double. An empty list (which ROS reads as
    "not set") gives the empty array.

    Parameters
    ----------
    node : rclpy.node.Node
        The node.
    specs : sequence of ParamSpec
        Its parameter table.

    Returns
    -------
    dict
        ``{name: value}`` (arrays as tuples).

    Raises
    ------
    StartupError
        Naming the parameter, for a value of the wrong type, out of range or failing its
        check.
    """
    overrides = parameter_overrides(node)
    values: dict[str, Any] = {}
    for spec in specs:
        ov = overrides.get(spec.name)
        if spec.kind == 'double' and ov is not None and ov.type_ == Parameter.Type.INTEGER:
            ov = overrides[spec.name] = Parameter(
                spec.name, Parameter.Type.DOUBLE, float(ov.value)
            )
        if ov is not None and ov.type_ != Parameter.Type.NOT_SET and spec.ros_type() == ov.type_:
            value = ov.value
            problem = check_value(spec, tuple(value) if spec.kind.endswith('_array') else value)
            if problem:  # our wording, before rclpy's range check words it
                raise StartupError(
                    f"invalid parameter '{spec.name}': {problem}", node.get_logger().name
                )
        try:
            if spec.kind in ('string_array', 'double_array') and not spec.default:
                # rclpy types a default of [] as byte[]: declare by type, then store the
                # empty array (through the declaration path, which may set read-only ones).
                param = node.declare_parameter(spec.name, spec.ros_type(), spec.descriptor())
                if param.type_ == Parameter.Type.NOT_SET:
                    param = store_empty_array(node, spec.name, spec.ros_type(), spec.descriptor())
            else:
                default = list(spec.default) if isinstance(spec.default, tuple) else spec.default
                param = node.declare_parameter(spec.name, default, spec.descriptor())
        except ParameterException as exc:
            raise StartupError(
                f"invalid parameter '{spec.name}': {_exception_reason(exc, spec)}",
                node.get_logger().name,
            ) from None
        value = param.value
        if value is None and spec.kind.endswith('_array'):
            value = ()  # ROS reads an empty list as "not set"
        if isinstance(value, list) or (
            spec.kind.endswith('_array') and value is not None and not isinstance(value, str)
        ):
            value = tuple(value)
        problem = check_value(spec, value)
        if problem:
            raise StartupError(
                f"invalid parameter '{spec.name}': {problem}", node.get_logger().name
            )
        values[spec.name] = value
    return values


def _exception_reason(exc: Exception, spec: ParamSpec) -> str:
    text = str(exc)
    if 'expecting type' in text or 'Wrong parameter type' in text:
        return f'must be of type {spec.type_name} ({text})'
    return text


class ParameterHandler:
    """Run-time parameter changes: validate in on-set, apply in post-set.

    ``validate(changes)`` gets ``{name: new value}`` of the parameters being set (already
    type/range/read-only checked by rclpy and checked against their specs here) and returns a
    reason to refuse, or None. ``apply(changes)`` is called after rclpy stored the values.

    Parameters
    ----------
    node : rclpy.node.Node
        The node whose parameter callbacks are added.
    specs : sequence of ParamSpec
        Its parameter table.
    validate : callable, optional
        ``validate(changes) -> reason or None``; an exception it raises refuses the change
        with the exception's text.
    apply : callable, optional
        ``apply(changes)``, after rclpy stored the values.
    """

    def __init__(
        self,
        node,
        specs: Sequence[ParamSpec],
        validate: Callable[[dict[str, Any]], str | None] | None = None,
        apply: Callable[[dict[str, Any]], None] | None = None,
    ):
        self._node = node
        self._specs = {s.name: s for s in specs}
        self._validate = validate
        self._apply = apply
        node.add_on_set_parameters_callback(self._on_set)
        node.add_post_set_parameters_callback(self._post_set)

    def _changes(self, params) -> dict[str, Any]:
        out = {}
        for p in params:
            if p.name in self._specs:
                value = p.value
                out[p.name] = (
                    tuple(value)
                    if isinstance(value, (list, tuple))
                    or (
                        self._specs[p.name].kind.endswith('_array')
                        and value is not None
                        and not isinstance(value, str)
                    )
                    else value
                )
        return out

    def _on_set(self, params):
        changes = self._changes(params)
        for name, value in changes.items():
            problem = check_value(self._specs[name], value)
            if problem:
                return SetParametersResult(successful=False, reason=f'{name} {problem}')
        if self._validate is not None and changes:
            try:
                problem = self._validate(changes)
            except Exception as exc:  # noqa: BLE001 - a bad value must not kill the node
                problem = f'{type(exc).__name__}: {exc}'
            if problem:
                return SetParametersResult(successful=False, reason=problem)
        return SetParametersResult(successful=True)

    def _post_set(self, params) -> None:
        changes = self._changes(params)
        if self._apply is not None and changes:
            self._apply(changes)
            self._node.get_logger().info(
                'parameters changed: ' + ', '.join(f'{k}={v!r}' for k, v in changes.items())
            )


def load_gearset_param(values: Mapping[str, Any], node_name: str):
    """Load the gear set named by the ``gearset``/``gearset_overrides`` values.

    Parameters
    ----------
    values : mapping
        The node's parameter values.
    node_name : str
        The node's logger name, for the error.

    Returns
    -------
    GearSet
        The gear set.

    Raises
    ------
    StartupError
        One line naming the file, the key and the reason.
    """
    try:
        return load_gearset(values['gearset'], tuple(values.get('gearset_overrides', ())))
    except GearSetError as exc:
        raise StartupError(f"invalid parameter 'gearset': {exc}", node_name) from None


@contextmanager
def startup_errors(node, prefix: str = '') -> Iterator[None]:
    """Turn a core error raised while ``node`` starts into its one fatal line.

    Parameters
    ----------
    node : rclpy.node.Node
        The node that starts.
    prefix : str, optional
        Put before the error's message (``"invalid parameter 'baseline_file': "``).

    Raises
    ------
    StartupError
        ``prefix`` + the message of a :class:`~planetary_monitor.errors.PlanetaryMonitorError`
        raised inside the block (a ``StartupError`` passes unchanged).
    """
    try:
        yield
    except StartupError:
        raise
    except PlanetaryMonitorError as exc:
        raise StartupError(f'{prefix}{exc}', node.get_logger().name) from None
