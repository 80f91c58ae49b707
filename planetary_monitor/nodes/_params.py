"""Shared parameter machinery of the planetary_monitor nodes.

Every node describes its parameters with a tuple of :class:`ParamSpec` (name, default,
type, range, read-only flag, meaning, extra checks). From that one table come

* the declarations (:func:`declare_parameters`) with a ``ParameterDescriptor`` each
  (description, ``FloatingPointRange`` / ``IntegerRange``, ``read_only``,
  ``additional_constraints``),
* the start-up validation: a bad value raises :class:`StartupError`, which
  :func:`run_nodes` turns into ONE fatal log line and exit status 2,
* the run-time validation (:class:`ParameterHandler`): ``add_on_set_parameters_callback``
  rejects a bad value with ``SetParametersResult(successful=False, reason=...)``; accepted
  changes are applied in ``add_post_set_parameters_callback``,
* the parameter tables of ``docs/nodes.md`` (:func:`markdown_table`, :func:`update_docs`;
  ``python -m planetary_monitor.nodes._params`` rewrites the tables, a test checks they are
  current).

The ``main`` helper :func:`run_nodes` follows ros2/demos ``demo_nodes_py``: ``rclpy.init``,
spin, ``KeyboardInterrupt`` / ``ExternalShutdownException`` end the spin quietly, nodes are
destroyed and ``rclpy.try_shutdown()`` is called.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = [
    'ParamSpec',
    'StartupError',
    'declare_parameters',
    'ParameterHandler',
    'run_nodes',
    'markdown_table',
    'update_docs',
    'check_value',
    'positive',
    'non_negative',
    'all_node_specs',
]

EXIT_CONFIG_ERROR = 2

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


class StartupError(Exception):
    """A node cannot start with its parameters; the message is the one log line shown."""

    def __init__(self, message: str, node_name: str = ''):
        super().__init__(message)
        self.node_name = node_name


def positive(value: Any) -> str | None:
    """Check: a finite number > 0."""
    return None if math.isfinite(value) and value > 0 else 'must be > 0'


def non_negative(value: Any) -> str | None:
    """Check: a finite number >= 0."""
    return None if math.isfinite(value) and value >= 0 else 'must be >= 0'


@dataclass(frozen=True)
class ParamSpec:
    """One node parameter.

    Attributes:
        name: parameter name.
        default: default value (its Python type gives the ROS type unless ``kind`` is set;
            a tuple of str is a string array).
        description: meaning, with the unit, shown in the descriptor and in docs/nodes.md.
        kind: 'double', 'integer', 'string', 'bool', 'string_array', 'double_array'
            ('' = from ``default``).
        range: inclusive (low, high) for doubles and integers -> ``FloatingPointRange`` /
            ``IntegerRange`` (enforced by rclpy itself).
        read_only: the value cannot change at run time (``ros2 param set`` is refused).
        choices: allowed values of a string parameter.
        check: extra check, value -> error text or None (e.g. :func:`positive`).
        constraints: human-readable constraint text (``additional_constraints``); derived
            from range/choices/check when empty.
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
            parts.append(f'[{_fmt(self.range[0])}, {_fmt(self.range[1])}]')
        if self.choices:
            parts.append('one of ' + ', '.join(f'`{c}`' for c in self.choices))
        if self.check is positive:
            parts.append('> 0')
        elif self.check is non_negative:
            parts.append('>= 0')
        return '; '.join(parts)

    def descriptor(self):
        """The ``rcl_interfaces/ParameterDescriptor`` of this parameter."""
        from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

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
        from rclpy.parameter import Parameter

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


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        if math.isinf(value):
            return 'inf' if value > 0 else '-inf'
        return f'{value:g}'
    return str(value)


def check_value(spec: ParamSpec, value: Any) -> str | None:
    """Validate one value against its spec; returns the reason it is bad, or None."""
    if not _KINDS[spec.kind][1](value):
        return f'must be of type {spec.type_name}, got {value!r}'
    if spec.kind == 'double' and not math.isfinite(value):
        return f'must be finite, got {value!r}'
    if spec.range is not None and not spec.range[0] <= value <= spec.range[1]:
        return f'must be within [{_fmt(spec.range[0])}, {_fmt(spec.range[1])}], got {value!r}'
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

    Raises:
        StartupError: naming the parameter, for a value of the wrong type, out of range or
            failing its check.
    """
    from rclpy.exceptions import ParameterException
    from rclpy.parameter import Parameter

    overrides = getattr(node, '_parameter_overrides', {})  # rclpy keeps no public accessor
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
                    empty = Parameter(spec.name, spec.ros_type(), [])
                    fill = getattr(node, '_declare_parameter_common', None)
                    if fill is not None:
                        descriptor = spec.descriptor()
                        descriptor.type = spec.ros_type().value
                        fill([empty], {spec.name: descriptor})
                        param = node.get_parameter(spec.name)
                    else:  # pragma: no cover - other rclpy versions: leave it unset
                        param = empty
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
        from rcl_interfaces.msg import SetParametersResult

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


# --------------------------------------------------------------------------- shared specs
def gearset_specs() -> tuple[ParamSpec, ...]:
    """``gearset`` and ``gearset_overrides``, common to every node."""
    return (
        ParamSpec(
            'gearset',
            'dong2021',
            'gear-set file: a path or the name of a bundled set '
            '(dong2021, dong2021_consistent, lin_parker_1999)',
            read_only=True,
            check=lambda v: None if v.strip() else 'must not be empty',
        ),
        ParamSpec(
            'gearset_overrides',
            (),
            'gear-set overrides `dotted.key=value` (values read '
            'as YAML), e.g. `[meshes.sun_planet.backlash_m=5e-6, supports.sun.clearance_m=1e-5]`',
            kind='string_array',
            read_only=True,
        ),
    )


def input_joint_spec() -> ParamSpec:
    return ParamSpec(
        'input_joint',
        'input_shaft',
        'joint of `gearbox/input_speed` '
        '(sensor_msgs/JointState) whose velocity [rad/s] is the input speed',
        read_only=True,
        check=lambda v: None if v.strip() else 'must not be empty',
    )


def load_gearset_param(values: Mapping[str, Any], node_name: str):
    """Load the gear set named by the ``gearset``/``gearset_overrides`` values.

    Raises:
        StartupError: one line naming the file, the key and the reason.
    """
    from planetary_monitor.gearbox.gearset import GearSetError, load_gearset

    try:
        return load_gearset(values['gearset'], tuple(values.get('gearset_overrides', ())))
    except GearSetError as exc:
        raise StartupError(f"invalid parameter 'gearset': {exc}", node_name) from None


# --------------------------------------------------------------------------- main
def run_nodes(
    factories: Iterable[Callable[[], Any]],
    args: list[str] | None = None,
    multithreaded: bool = False,
) -> int:
    """Create the nodes, spin them until Ctrl-C / shutdown, clean up; returns the exit status.

    A :class:`StartupError` while creating a node is logged as one fatal line (the node's
    logger) and gives exit status 2.
    """
    import rclpy
    from rclpy.executors import (
        ExternalShutdownException,
        MultiThreadedExecutor,
        SingleThreadedExecutor,
    )

    try:
        rclpy.init(args=args)
    except RuntimeError as exc:  # RCLError: e.g. a params file that cannot be read or parsed
        print(f'planetary_monitor: cannot start ROS: {exc}', file=sys.stderr)
        return EXIT_CONFIG_ERROR
    nodes = []
    status = 0
    try:
        try:
            for factory in factories:
                nodes.append(factory())
        except StartupError as exc:
            rclpy.logging.get_logger(exc.node_name or 'planetary_monitor').fatal(str(exc))
            return EXIT_CONFIG_ERROR
        executor = MultiThreadedExecutor() if multithreaded else SingleThreadedExecutor()
        for node in nodes:
            executor.add_node(node)
            message = getattr(node, 'startup_message', '')
            if message:  # after every node started: a start-up error stays the only line
                node.get_logger().info(message)
        try:
            executor.spin()
        finally:
            executor.shutdown()
            # rclpy (Jazzy) does not wait for callbacks still running on the
            # MultiThreadedExecutor's threads; wait before the nodes are destroyed.
            pool = getattr(executor, '_executor', None)
            if pool is not None:
                pool.shutdown(wait=True, cancel_futures=True)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in reversed(nodes):
            node.destroy_node()
        rclpy.try_shutdown()
    return status


def exit_with(status: int) -> None:
    """``sys.exit`` for ``if __name__ == '__main__'`` blocks."""
    sys.exit(status)


# --------------------------------------------------------------------------- docs
def markdown_table(specs: Sequence[ParamSpec]) -> str:
    """The parameter table of docs/nodes.md for one node."""
    rows = [
        '| name | type | default | range / allowed | read-only | meaning |',
        '|---|---|---|---|---|---|',
    ]
    for s in specs:
        if isinstance(s.default, tuple):
            default = '[' + ', '.join(_fmt(v) for v in s.default) + ']'
        elif isinstance(s.default, str):
            default = s.default if s.default else "''"
        else:
            default = _fmt(s.default)
        rows.append(
            f'| `{s.name}` | {s.type_name} | `{default}` | {s.constraint_text} | '
            f'{"yes" if s.read_only else "no"} | {s.description} |'
        )
    return '\n'.join(rows) + '\n'


def all_node_specs() -> dict[str, Sequence[ParamSpec]]:
    """``{node name: specs}`` of every node (imports the node modules)."""
    from planetary_monitor.nodes import sensor_node, simulator_node, spectral_comparison_node

    return {
        'sensor_node': sensor_node.PARAMS,
        'simulator_node': simulator_node.PARAMS,
        'spectral_comparison_node': spectral_comparison_node.PARAMS,
    }


def update_docs(text: str, tables: Mapping[str, Sequence[ParamSpec]] | None = None) -> str:
    """Replace every ``<!-- params:NODE:begin -->...<!-- params:NODE:end -->`` block."""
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


DOCS_PATH = Path(__file__).resolve().parents[2] / 'docs' / 'nodes.md'


def main(argv: list[str] | None = None) -> int:
    """Rewrite the parameter tables of docs/nodes.md from the code."""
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
