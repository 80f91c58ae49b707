"""``python -m planetary_monitor ...`` as a subprocess whose stderr lines a thread collects,
and the group that kills every one a test started (the record / replay tests' helpers)."""

from __future__ import annotations

import subprocess
import sys
import threading
import time


class CliProcess:
    """A CLI subprocess; ``lines`` holds its stderr lines as they arrive.

    Parameters
    ----------
    *args : str
        The command line after ``python -m planetary_monitor``.
    env : dict of str to str
        The environment of the subprocess (its ROS domain).
    stdout : int, optional
        Where its stdout goes (default a pipe; ``subprocess.DEVNULL`` to drop it).
    """

    def __init__(self, *args: str, env: dict[str, str], stdout: int = subprocess.PIPE):
        self.popen = subprocess.Popen(
            [sys.executable, '-m', 'planetary_monitor', *args],
            stdout=stdout,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        self.lines: list[str] = []
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        for line in self.popen.stderr:
            self.lines.append(line.rstrip('\n'))

    def wait_line(self, text: str, timeout_s: float) -> bool:
        """Whether a stderr line containing ``text`` arrives within ``timeout_s`` [s]."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if any(text in line for line in self.lines):
                return True
            if self.popen.poll() is not None:
                self._thread.join(1.0)
                return any(text in line for line in self.lines)
            time.sleep(0.02)
        return False

    def wait(self, timeout_s: float) -> int:
        """Wait for the exit (at most ``timeout_s`` [s]) and the last stderr line; the code."""
        rc = self.popen.wait(timeout_s)
        self._thread.join(2.0)
        return rc

    def kill(self) -> None:
        """Kill it if it still runs, and close its pipes."""
        if self.popen.poll() is None:
            self.popen.kill()
            self.popen.wait(5.0)
        for stream in (self.popen.stdout, self.popen.stderr):
            if stream is not None:
                stream.close()

    @property
    def stderr(self) -> str:
        """The stderr lines so far, joined."""
        return '\n'.join(self.lines)


class CliProcesses:
    """Starts :class:`CliProcess` es with one environment and kills them all at the end.

    Parameters
    ----------
    env : dict of str to str
        The environment of every subprocess.
    prefix : tuple of str, optional
        Arguments put before each command line (e.g. ``('record',)``).
    stdout : int, optional
        As for :class:`CliProcess`.
    """

    def __init__(self, env: dict[str, str], prefix: tuple[str, ...] = (), stdout=subprocess.PIPE):
        self.env, self.prefix, self.stdout = env, prefix, stdout
        self.started: list[CliProcess] = []

    def start(self, *args: str) -> CliProcess:
        """Start ``prefix + args``; the running process."""
        proc = CliProcess(*self.prefix, *args, env=self.env, stdout=self.stdout)
        self.started.append(proc)
        return proc

    def kill_all(self) -> None:
        """Kill every process started (those still running) and close their pipes."""
        for proc in self.started:
            proc.kill()
