"""What a new user does first: `make demo`, the keyboard console in a terminal, and closing
that terminal (or killing the launcher in any way) without leaving a node of the graph."""
import os
import pty
import re
import signal
import subprocess
import sys
import termios
import threading
import time
from pathlib import Path

import psutil
from geometry_msgs.msg import PoseStamped
from lab_robots_msgs.msg import StringStamped

from nodekit import qos
from nodekit.testing import spin_until

REPO = Path(__file__).resolve().parent.parent


def demo_arguments() -> list[str]:
    """The arguments `make demo` gives the experiment, read from the Makefile itself."""
    text = (REPO / 'Makefile').read_text()
    recipe = re.search(r'^demo: .*\n\t\$\(PY\) -m esd_robot\.experiment (.*)$', text, re.M)
    assert recipe, 'the demo recipe of the Makefile runs esd_robot.experiment'
    return recipe.group(1).replace('$(BUILD)', 'build').split()


def test_the_demo_entry_point_with_the_demos_arguments_prints_the_table(tmp_path):
    args = demo_arguments()
    assert '--cycles' in args and args[args.index('--cycles') + 1] == '1'
    # same arguments, outputs under tmp_path (the Makefile writes them under build/demo)
    args[args.index('--bags') + 1] = str(tmp_path / 'bags')
    args[args.index('--out') + 1] = str(tmp_path / 'results')
    proc = subprocess.run([sys.executable, '-m', 'esd_robot.experiment', *args], cwd=REPO,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert 'Traceback' not in proc.stdout + proc.stderr
    for row in ('| Open loop |', '| Closed loop (this controller) |',
                "| Closed loop (the seed's law) |", 'Reduction by the feedback controller'):
        assert row in proc.stdout, proc.stdout
    assert (tmp_path / 'results' / 'esd_circle.json').exists()


def _alive(pid: int) -> bool:
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


class _Pty:
    """A launch script run in a pseudo-terminal, as from a person's terminal window."""

    def __init__(self, *argv: str) -> None:
        self.master, slave = pty.openpty()
        self.slave = slave
        self.saved = termios.tcgetattr(slave)
        self.proc = subprocess.Popen([sys.executable, *argv], cwd=REPO, stdin=slave,
                                     stdout=slave, stderr=slave, start_new_session=True)
        self.text = ''
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        while True:
            try:
                data = os.read(self.master, 4096)
            except OSError:
                return
            if not data:
                return
            self.text += data.decode(errors='replace')

    def wait_for(self, pattern: str, timeout: float = 60.0) -> re.Match:
        t_end = time.monotonic() + timeout
        while time.monotonic() < t_end:
            m = re.search(pattern, self.text)
            if m:
                return m
            time.sleep(0.1)
        raise AssertionError(f'{pattern!r} not seen in:\n{self.text[-3000:]}')

    def node_pids(self) -> list[int]:
        return [int(p) for p in re.findall(r'\[launch\] started \S+ \(pid (\d+)\)', self.text)]

    def type(self, keys: str) -> None:
        os.write(self.master, keys.encode())

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(10)
        os.close(self.slave)
        os.close(self.master)


def test_the_keyboard_console_is_driven_from_the_launchers_terminal(node):
    term = _Pty('-m', 'esd_robot.launch.esd', '--console', 'keyboard')
    try:
        term.wait_for(r'keyboard: w/s a/d r/f')                # the one-line help
        setpoints, teleop = [], []
        node.create_subscription(PoseStamped, '/esd/lifter/setpoint_cp',
                                 lambda m: setpoints.append(m.pose.position.x), qos.STREAM)
        node.create_subscription(StringStamped, '/esd/teleop/current_state',
                                 lambda m: teleop.append(m.string), qos.STATE)
        assert spin_until(node, lambda: len(setpoints) > 20 and teleop[-1:] == ['ENABLED'],
                          60.0), f'teleop {teleop}\n{term.text[-3000:]}'
        for attempt in range(3):
            assert spin_until(node, lambda: teleop[-1:] == ['ENABLED'], 30.0), teleop
            x0, seen = setpoints[-1], len(teleop)
            term.type('w' * 10)              # 10 x 2 mm of the left hand, x 0.25: 5 mm
            if spin_until(node, lambda: setpoints[-1] - x0 > 0.004, 10.0):
                break
            # only a re-engagement (the graph stalled on a loaded machine: the teleop went
            # ALIGNING and re-centred on the moved hand) may absorb the keys; type again
            assert set(teleop[seen:]) - {'ENABLED'}, (
                f'lifter setpoint x {x0:.4f} -> {setpoints[-1]:.4f} m, teleop ENABLED '
                f'throughout\n{term.text[-3000:]}')
        else:
            raise AssertionError(f'three re-engagements absorbed the keys: {teleop}')
        assert not re.search(r'(?m)^w{3,}', term.text), 'the keys were echoed'
        term.type('q')
        assert term.proc.wait(30) == 0, term.text[-3000:]
        restored = termios.tcgetattr(term.slave)
        assert restored[3] & termios.ECHO and restored[3] & termios.ICANON
        assert restored == term.saved
        assert not [p for p in term.node_pids() if _alive(p)]
    finally:
        term.close()


def _start_demo_graph() -> tuple[_Pty, list[int]]:
    term = _Pty('-m', 'nodekit.demo.launch')
    term.wait_for(r'\[launch\] started monitor')
    term.wait_for(r'\[device\] .*ENABLED')            # the nodes are up and running
    pids = term.node_pids()
    assert len(pids) == 2 and all(_alive(p) for p in pids)
    return term, pids


def _gone(pids: list[int], timeout: float) -> bool:
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if not any(_alive(p) for p in pids):
            return True
        time.sleep(0.1)
    return False


def test_closing_the_terminal_stops_the_graph():
    term, pids = _start_demo_graph()
    try:
        term.proc.send_signal(signal.SIGHUP)            # what a closing terminal sends
        assert term.proc.wait(30) == 0
        assert _gone(pids, 10.0), [p for p in pids if _alive(p)]
        assert 'SIGHUP received' in term.text
    finally:
        term.close()


def test_a_killed_launcher_leaves_no_node_running():
    term, pids = _start_demo_graph()
    try:
        term.proc.kill()                                  # SIGKILL: no clean-up in it
        term.proc.wait(10)
        assert _gone(pids, 10.0), [p for p in pids if _alive(p)]
    finally:
        term.close()


def test_a_node_whose_shutdown_hangs_still_ends():
    """After a stop signal a clean-up that never returns ends the process within the grace,
    its stacks on stderr (nodekit.lifeline.bound_shutdown): no node outlives the graph."""
    code = ('import signal, time\n'
            'from nodekit.lifeline import bound_shutdown\n'
            'signal.signal(signal.SIGTERM, lambda *a: bound_shutdown(1.0))\n'
            'print("ready", flush=True)\n'
            'while True:\n'
            '    time.sleep(0.05)            # the clean-up that hangs\n')
    proc = subprocess.Popen([sys.executable, '-c', code], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == 'ready'
        t0 = time.monotonic()
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(10) == 1
        assert 0.9 < time.monotonic() - t0 < 4.0
        assert 'line 6' in proc.stderr.read()             # where it hung
    finally:
        if proc.poll() is None:
            proc.kill()
