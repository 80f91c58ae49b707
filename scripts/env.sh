# shellcheck shell=bash
# Sourced by scripts/demo and scripts/test: creates (or reuses) the project's virtual
# environment, installs the pinned dependencies when requirements.txt or constraints.txt
# changed, and puts the source tree on the venv's import path.
#
#   PM_PYTHON_BIN  interpreter to build the venv from: Python 3.11 or 3.12 (default python3;
#                  Ubuntu 24.04 / ROS 2 Jazzy: python3.12)
#   PM_VENV        venv directory (default .venv; .venv-3.X when .venv holds another Python)
set -euo pipefail
PM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PM_PYTHON_BIN="${PM_PYTHON_BIN:-python3}"

pm_version="$("$PM_PYTHON_BIN" -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null || true)"
case "$pm_version" in
  3.11|3.12) ;;
  *)
    echo "planetary_monitor: needs Python 3.11 or 3.12 (the ROS 2 Jazzy wheels are built for them);" \
      "$PM_PYTHON_BIN is ${pm_version:-not a working interpreter}; set PM_PYTHON_BIN, e.g. PM_PYTHON_BIN=python3.12" >&2
    exit 2
    ;;
esac
venv_version() {
  "$1/bin/python" -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null || true
}
if [ -z "${PM_VENV:-}" ]; then
  PM_VENV="$PM_ROOT/.venv"
  if [ -x "$PM_VENV/bin/python" ] && [ "$(venv_version "$PM_VENV")" != "$pm_version" ]; then
    PM_VENV="$PM_ROOT/.venv-$pm_version"
  fi
fi
if [ -x "$PM_VENV/bin/python" ] && [ "$(venv_version "$PM_VENV")" != "$pm_version" ]; then
  echo "planetary_monitor: $PM_VENV holds Python $(venv_version "$PM_VENV"), not $pm_version;" \
    "remove it or set PM_VENV" >&2
  exit 2
fi
if [ ! -x "$PM_VENV/bin/python" ]; then
  echo "planetary_monitor: creating a Python $pm_version virtual environment in $PM_VENV" >&2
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
# Keep DDS traffic of tests and demos on this machine. Jazzy's setting is
# ROS_AUTOMATIC_DISCOVERY_RANGE; the deprecated ROS_LOCALHOST_ONLY (which makes every rclpy
# start print a deprecation warning) is translated and removed.
if [ -z "${ROS_AUTOMATIC_DISCOVERY_RANGE:-}" ] && [ "${ROS_LOCALHOST_ONLY:-}" = "0" ]; then
  export ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET
fi
unset ROS_LOCALHOST_ONLY
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
export PYTHONUNBUFFERED=1
export MPLBACKEND=Agg
