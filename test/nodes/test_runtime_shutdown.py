"""nodes.runtime.run_nodes at shutdown: an RCLError that rclpy's spin raises because Ctrl-C /
SIGTERM shut the context down while it built a wait set is a clean exit (status 0); the
same error while the context is still valid is not hidden."""

from __future__ import annotations

import pytest
import rclpy

from planetary_monitor.nodes import runtime


class _RacingExecutor:
    """An executor whose spin sees the context shut down under it (as the SIGINT handler
    does) and then fails to build its wait set, as rclpy's does."""

    shut_down_first = True

    def __init__(self, *args, **kwargs):
        self.nodes = []

    def add_node(self, node):
        self.nodes.append(node)

    def spin(self):
        if self.shut_down_first:
            rclpy.shutdown()
        raise RuntimeError('failed to initialize wait set: the given context is not valid')

    def shutdown(self):
        pass


class _BrokenExecutor(_RacingExecutor):
    shut_down_first = False


def test_a_wait_set_error_after_the_context_shut_down_is_a_clean_exit(monkeypatch):
    monkeypatch.setattr(runtime, 'SingleThreadedExecutor', _RacingExecutor)
    assert runtime.run_nodes([], args=[]) == 0
    assert not rclpy.ok()


def test_the_same_error_while_the_context_is_valid_is_raised(monkeypatch):
    monkeypatch.setattr(runtime, 'SingleThreadedExecutor', _BrokenExecutor)
    with pytest.raises(RuntimeError, match='wait set'):
        runtime.run_nodes([], args=[])
    assert not rclpy.ok()  # the context is shut down all the same
