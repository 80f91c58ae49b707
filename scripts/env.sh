# shellcheck shell=bash
# Sourced by scripts/demo and scripts/test: creates (or reuses) the project's virtual
# environment in .venv, installs the pinned dependencies when requirements.txt or
# constraints.txt changed, and puts the source tree on the venv's import path.
set -euo pipefail
PM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PM_VENV="${PM_VENV:-$PM_ROOT/.venv}"
PM_PYTHON_BIN="${PM_PYTHON_BIN:-python3}"

if ! "$PM_PYTHON_BIN" -c 'import sys; sys.exit(0 if sys.version_info[:2] == (3, 11) else 1)' 2>/dev/null; then
  echo "planetary_monitor: needs Python 3.11 (the ROS 2 Jazzy wheels are built for it); set PM_PYTHON_BIN" >&2
  exit 2
fi
if [ ! -x "$PM_VENV/bin/python" ]; then
  echo "planetary_monitor: creating virtual environment in $PM_VENV" >&2
  "$PM_PYTHON_BIN" -m venv "$PM_VENV"
fi
stamp="$PM_VENV/.planetary_monitor-deps"
want="$(cat "$PM_ROOT/requirements.txt" "$PM_ROOT/constraints.txt" | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null || true)" != "$want" ]; then
  echo "planetary_monitor: installing pinned dependencies (first run only)" >&2
  "$PM_VENV/bin/python" -m pip install --quiet --disable-pip-version-check \
    -r "$PM_ROOT/requirements.txt" -c "$PM_ROOT/constraints.txt"
  echo "$want" > "$stamp"
fi
# The source tree is importable from the venv (like an editable install, without
# letting pip reinterpret setup.cfg's ROS script directories).
site="$("$PM_VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
echo "$PM_ROOT" > "$site/planetary_monitor_src.pth"
export PM_ROOT PM_VENV
export PATH="$PM_VENV/bin:$PATH"
# Keep DDS traffic of tests and demos on this machine.
export ROS_LOCALHOST_ONLY="${ROS_LOCALHOST_ONLY:-1}"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
export PYTHONUNBUFFERED=1
export MPLBACKEND=Agg
