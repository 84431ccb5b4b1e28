"""`ros2 run lab_robots <exe>` finds every executable: the same lookup ros2run does."""
import os
import subprocess
from importlib.metadata import distribution

from ament_index_python.packages import get_package_prefix, get_package_share_directory


def ros2run_executable_paths(package_name):
    """ros2pkg.api.get_executable_paths, as `ros2 run` calls it."""
    prefix_path = get_package_prefix(package_name)
    base_path = os.path.join(prefix_path, 'lib', package_name)
    paths = []
    for dirpath, dirnames, filenames in os.walk(base_path):
        dirnames[:] = sorted(d for d in dirnames if d[0] not in ['.'])
        for filename in sorted(filenames):
            path = os.path.join(dirpath, filename)
            if os.access(path, os.X_OK):
                paths.append(path)
    return paths


def test_every_executable_found_by_ros2_run_lookup():
    eps = [ep for ep in distribution('lab_robots').entry_points if ep.group == 'console_scripts']
    assert eps
    found = {os.path.basename(p): p for p in ros2run_executable_paths('lab_robots')}
    for ep in eps:
        assert ep.name in found, f'ros2 run lab_robots {ep.name} would not be found'
        ep.load()                     # the module:function it names exists
    share = get_package_share_directory('lab_robots')
    assert os.path.isfile(os.path.join(share, 'package.xml'))
    assert os.path.isdir(os.path.join(share, 'config'))


def test_executable_runs_from_its_ament_path(tmp_path):
    path = dict((os.path.basename(p), p) for p in ros2run_executable_paths('lab_robots'))
    bad = tmp_path / 'p.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    rate_hz: 0.5\n')
    proc = subprocess.run([path['demo_device'], '--ros-args', '--params-file', str(bad)],
                          capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2 and "'rate_hz'" in proc.stderr
