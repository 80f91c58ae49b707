"""The process side of the planetary_monitor nodes, and every private-rclpy access of the package.

:func:`run_nodes` is the ``main`` of every executable, in the manner of ros2/demos
``demo_nodes_py``: ``rclpy.init``, create the nodes, spin, ``KeyboardInterrupt`` /
``ExternalShutdownException`` end the spin quietly, nodes are destroyed and
``rclpy.try_shutdown()`` is called. A :class:`StartupError` raised while a node is created
becomes ONE fatal log line and exit status 2.

rclpy (Jazzy) has no public API for three things the nodes need; the attributes they rely on
are read here and nowhere else in the package, each behind a function that degrades to the
public behaviour when the attribute is missing (another rclpy version):

* :func:`parameter_overrides` - the ``-p`` / ``--params-file`` / ``parameter_overrides=``
  values a node was started with (``Node._parameter_overrides``), read before a declaration so
  that a bad override is reported in the package's own words;
* :func:`store_empty_array` - stores ``[]`` into a just-declared array parameter through the
  declaration path (``Node._declare_parameter_common``), since rclpy types a ``[]`` default as
  ``byte[]`` and refuses to set a read-only parameter afterwards;
* :func:`join_executor_pool` - waits for callbacks still running on a
  ``MultiThreadedExecutor``'s thread pool (``Executor._executor``) before nodes are destroyed.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable
from typing import Any

import rclpy
from rclpy.executors import (
    ExternalShutdownException,
    MultiThreadedExecutor,
    SingleThreadedExecutor,
)
from rclpy.parameter import Parameter

from planetary_monitor.errors import StartupError

__all__ = [
    'EXIT_CONFIG_ERROR',
    'StartupError',
    'run_nodes',
    'node_main',
    'exit_with',
    'parameter_overrides',
    'store_empty_array',
    'join_executor_pool',
]

EXIT_CONFIG_ERROR = 2


# --------------------------------------------------------------------------- private rclpy
def parameter_overrides(node) -> dict[str, Any]:
    """The node's parameter overrides (``Node._parameter_overrides``).

    Parameters
    ----------
    node : rclpy.node.Node
        The node.

    Returns
    -------
    dict
        ``{name: rclpy.parameter.Parameter}``, mutable: a value replaced here is what the next
        ``declare_parameter`` sees; ``{}`` if rclpy hides them.
    """
    return getattr(node, '_parameter_overrides', {})


def store_empty_array(node, name: str, ros_type, descriptor):
    """Store an empty array into a declared, unset parameter (``Node._declare_parameter_common``).

    Parameters
    ----------
    node : rclpy.node.Node
        The node.
    name : str
        The parameter.
    ros_type : rclpy.parameter.Parameter.Type
        Its array type.
    descriptor : rcl_interfaces.msg.ParameterDescriptor
        Its descriptor (its ``type`` is set here).

    Returns
    -------
    rclpy.parameter.Parameter
        The parameter; the unset one where rclpy offers no way to store it.
    """
    empty = Parameter(name, ros_type, [])
    fill = getattr(node, '_declare_parameter_common', None)
    if fill is None:  # pragma: no cover - other rclpy versions: leave it unset
        return empty
    descriptor.type = ros_type.value
    fill([empty], {name: descriptor})
    return node.get_parameter(name)


def join_executor_pool(executor) -> None:
    """Wait for the callbacks still running on a ``MultiThreadedExecutor``'s pool threads.

    rclpy Jazzy's ``shutdown`` does not (``Executor._executor``); nothing for other executors.

    Parameters
    ----------
    executor : rclpy.executors.Executor
        The executor, shut down.
    """
    pool = getattr(executor, '_executor', None)
    if pool is not None:
        pool.shutdown(wait=True, cancel_futures=True)


# --------------------------------------------------------------------------- main
def run_nodes(
    factories: Iterable[Callable[[], Any]],
    args: list[str] | None = None,
    multithreaded: bool = False,
) -> int:
    """Create the nodes, spin them until Ctrl-C / shutdown, clean up; returns the exit status.

    Parameters
    ----------
    factories : iterable of callables
        Each returns one started node, or None for none (called after ``rclpy.init``, in
        order).
    args : list of str, optional
        Command-line arguments for ``rclpy.init`` (``None``: ``sys.argv``).
    multithreaded : bool
        Spin on a ``MultiThreadedExecutor`` (the one-process ``monitor``) instead of a
        ``SingleThreadedExecutor``.

    Returns
    -------
    int
        0, or :data:`EXIT_CONFIG_ERROR` when ROS cannot start or a node raised
        :class:`StartupError` (logged as one fatal line on that node's logger).
    """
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
                node = factory()
                if node is not None:  # a factory may decline (e.g. an optional bridge)
                    nodes.append(node)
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
        except RuntimeError:
            # RCLError from a wait set the executor built while Ctrl-C / SIGTERM was shutting
            # the context down (a race inside rclpy's spin): a shutdown, not a failure
            if rclpy.ok():
                raise
        finally:
            executor.shutdown()
            join_executor_pool(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in reversed(nodes):
            node.destroy_node()
        rclpy.try_shutdown()
    return status


def node_main(
    executable: str, factories: Iterable[Callable[[], Any]], multithreaded: bool = False
) -> Callable[[list[str] | None], int]:
    """The ``main`` of an executable: :func:`run_nodes` over ``factories``.

    Parameters
    ----------
    executable : str
        The executable's name (``ros2 run planetary_monitor EXECUTABLE``), for the docstring.
    factories : iterable of callables
        As :func:`run_nodes` takes them (a node class is one).
    multithreaded : bool, optional
        As :func:`run_nodes` takes it.

    Returns
    -------
    callable
        ``main(args=None) -> int``: ``args`` the command line (``None``: ``sys.argv``), the
        exit status returned (:data:`EXIT_CONFIG_ERROR` for a start-up error).
    """
    factories = tuple(factories)

    def main(args: list[str] | None = None) -> int:
        return run_nodes(factories, args=args, multithreaded=multithreaded)

    main.__doc__ = (
        f'``ros2 run planetary_monitor {executable} [--ros-args ...]``: '
        f'``main(args=None) -> exit status`` (:func:`{__name__}.run_nodes`).'
    )
    return main


def exit_with(status: int) -> None:
    """``sys.exit`` for ``if __name__ == '__main__'`` blocks.

    Parameters
    ----------
    status : int
        The exit status.
    """
    sys.exit(status)
