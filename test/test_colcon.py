"""colcon builds the package; the executables land where `ros2 run` looks for them."""

from __future__ import annotations

import json
import subprocess

from ros_install import installed_env


def test_colcon_build_installs_executables_and_data(colcon_install):
    pkg = colcon_install / 'planetary_monitor'
    lib = pkg / 'lib' / 'planetary_monitor'
    assert (lib / 'planetary-monitor').is_file()
    share = pkg / 'share' / 'planetary_monitor'
    assert (share / 'package.xml').is_file()
    assert (
        pkg / 'share' / 'ament_index' / 'resource_index' / 'packages' / 'planetary_monitor'
    ).is_file()
    for name in ('dong2021', 'dong2021_consistent', 'lin_parker_1999'):
        assert (share / 'config' / 'gearsets' / f'{name}.yaml').is_file()


def test_installed_cli_runs_from_the_install_space(colcon_install, tmp_path):
    exe = colcon_install / 'planetary_monitor' / 'lib' / 'planetary_monitor' / 'planetary-monitor'
    env = installed_env(colcon_install)
    code = 'import planetary_monitor; print(planetary_monitor.__file__)'
    interpreter = exe.read_text().splitlines()[0][2:]  # the script's shebang
    where = subprocess.run(
        [interpreter, '-c', code],
        env=env,
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert str(colcon_install) in where.stdout, where.stdout + where.stderr
    proc = subprocess.run(
        [str(exe), 'kinematics', 'dong2021', '--speed-rpm', '1500', '--json'],
        env=env,
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)['mesh_hz'] == 360.0
