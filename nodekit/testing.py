"""Helpers for tests and benchmarks that run real node processes over DDS."""
from __future__ import annotations

import contextlib
import os
import random
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Iterator, Sequence

from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

if TYPE_CHECKING:
    from .launcher import Launcher, NodeSpec

REPO = Path(__file__).resolve().parent.parent


def isolate_dds(seed: int | None = None) -> int:
    """Give this process (and its children) a DDS domain of its own, localhost only.

    Must run before rclpy.init(). The domain is drawn from 1..200 by pid unless
    ROS_DOMAIN_ID is already set by the caller (e.g. `make test` in CI).
    """
    if 'LAB_TEST_DOMAIN_ID' in os.environ:
        domain = int(os.environ['LAB_TEST_DOMAIN_ID'])
    else:
        domain = random.Random(os.getpid() if seed is None else seed).randint(1, 200)
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.pop('ROS_STATIC_PEERS', None)
    os.environ.pop('ROS_LOCALHOST_ONLY', None)
    os.environ['PYTHONUNBUFFERED'] = '1'
    return domain


def tool_module(name: str) -> Any:
    """A script of the repository's ``tools/`` as a module (``tools/<name>.py``)."""
    import importlib.util
    path = Path(__file__).resolve().parents[1] / 'tools' / f'{name}.py'
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None, path
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod                  # its dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


def free_port() -> int:
    """A TCP port of localhost nobody listens on now (for a server a test starts)."""
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def spawn(module: str, *ros_args: str, args: Sequence[str] = (),
          env: dict[str, str] | None = None) -> subprocess.Popen:
    """Start ``python -m module args --ros-args ros_args`` in its own process group, bound
    to this process's life as a launcher binds its nodes (nodekit.lifeline): a test run that
    is killed leaves no node behind. Spawn from a thread that outlives the node (the kernel's
    parent-death signal follows the spawning thread)."""
    from .lifeline import ENV
    cmd = [sys.executable, '-m', module, *args]
    if ros_args:
        cmd += ['--ros-args', *ros_args]
    env = dict(os.environ, **{ENV: str(os.getpid())}, **(env or {}))
    return subprocess.Popen(cmd, cwd=str(REPO), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            stdin=subprocess.DEVNULL, env=env, start_new_session=True, text=True)


def stop(proc: subprocess.Popen, sig: int = signal.SIGINT, timeout: float = 10.0
         ) -> tuple[int, str, str]:
    """Signal a spawned process, wait, return (exit code, stdout, stderr)."""
    if proc.poll() is None:
        proc.send_signal(sig)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
    return proc.returncode, out, err


def spin_executor_until(executor: Any, predicate: Callable[[], bool] | None,
                        timeout: float, step_s: float = 0.02) -> bool:
    """Spin ``executor`` until ``predicate()`` holds (returns True) or ``timeout`` passes
    (returns the predicate then; False without one)."""
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if predicate is not None and predicate():
            return True
        executor.spin_once(timeout_sec=step_s)
    return predicate is not None and predicate()


def saying(publish: Callable[[], None], done: Callable[[], bool],
           period_s: float = 0.3) -> Callable[[], bool]:
    """A predicate for the spin loops that says a command (``publish()``) again every
    ``period_s`` until ``done()``: a node reads commands volatile (nodekit.qos.COMMAND), so
    one written before its reader matched the writer is not replayed to it."""
    due = [0.0]

    def predicate() -> bool:
        if done():
            return True
        now = time.monotonic()
        if now >= due[0]:
            publish()
            due[0] = now + period_s
        return False
    return predicate


def spin_until(node: Node, predicate: Callable[[], bool], timeout: float = 10.0) -> bool:
    """Spin ``node`` until ``predicate()`` holds or ``timeout`` passes."""
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        return spin_executor_until(executor, predicate, timeout)
    finally:
        executor.remove_node(node)


@contextlib.contextmanager
def graph_running(nodes: Sequence['NodeSpec']) -> Iterator[tuple['Launcher', list[str]]]:
    """A launcher running ``nodes`` in a thread for the duration of the block:
    yields (launcher, the nodes' output lines); stops the graph on exit."""
    from .launcher import Launcher
    lines: list[str] = []
    launcher = Launcher(nodes, out=lines.append)
    thread = threading.Thread(target=launcher.run)
    thread.start()
    try:
        yield launcher, lines
    finally:
        launcher.request_stop()
        thread.join(timeout=60)


class NodeRig:
    """A device node (a LabNode with an operating state) spun in the test's process beside
    the test's node, on one executor: the test talks to it over DDS (its state command,
    its inputs) and may look at its attributes between spins."""

    def __init__(self, node: Node, device: Any) -> None:    # a LabNode
        from lab_robots_msgs.msg import OperatingState, StringStamped

        from . import qos
        self.node, self.dev = node, device
        self.states: list[str] = []
        self.messages: list[OperatingState] = []     # every ~/operating_state heard
        name = device.get_fully_qualified_name()
        self._word = StringStamped
        self.cmd = node.create_publisher(StringStamped, f'{name}/state_command', qos.STATE)
        node.create_subscription(OperatingState, f'{name}/operating_state',
                                 self._on_state, qos.STATE)
        self.ex = SingleThreadedExecutor()
        self.ex.add_node(node)
        self.ex.add_node(device)

    def _on_state(self, msg: Any) -> None:
        self.messages.append(msg)
        self.states.append(msg.state)

    def spin(self, seconds: float, until: Callable[[], bool] | None = None) -> bool:
        """Spin both nodes for ``seconds`` or until ``until()`` holds (returns it)."""
        return spin_executor_until(self.ex, until, seconds, step_s=0.002)

    def command(self, word: str, state: str) -> None:
        """Send a state command; return as soon as the device's own state changed (its
        on-change callback has run; no bus tick needed after it)."""
        heard = saying(lambda: self.cmd.publish(self._word(string=word)),
                       lambda: self.dev.device_state.state == state)
        assert self.spin(5.0, heard), \
            f'{word}: device still {self.dev.device_state.state}'

    def close(self) -> None:
        self.ex.remove_node(self.dev)
        self.ex.remove_node(self.node)
        self.dev.destroy_node()


@contextlib.contextmanager
def network_namespaces() -> Iterator[tuple[str, str, str, str]]:
    """Two network namespaces joined by a veth pair, with addresses of their own and
    multicast routed over the pair (DDS discovery), removed afterwards: two hosts on one
    machine, nothing leaves them. Yields (namespace a, namespace b, address a, address b).
    Needs root and iproute2."""
    tag = os.getpid()
    a, b = f'lr{tag}a', f'lr{tag}b'
    va, vb = f'v{tag % 100000}a', f'v{tag % 100000}b'
    net = f'10.{tag % 200 + 20}.0'
    cmds = [['netns', 'add', a], ['netns', 'add', b],
            ['link', 'add', va, 'type', 'veth', 'peer', 'name', vb],
            ['link', 'set', va, 'netns', a], ['link', 'set', vb, 'netns', b],
            ['-n', a, 'addr', 'add', f'{net}.1/24', 'dev', va],
            ['-n', b, 'addr', 'add', f'{net}.2/24', 'dev', vb]]
    for ns, dev in ((a, va), (b, vb)):
        cmds += [['-n', ns, 'link', 'set', dev, 'up'], ['-n', ns, 'link', 'set', 'lo', 'up'],
                 ['-n', ns, 'route', 'add', '224.0.0.0/4', 'dev', dev]]
    try:
        for c in cmds:
            subprocess.run(['ip', *c], check=True, capture_output=True)
        yield a, b, f'{net}.1', f'{net}.2'
    finally:
        for ns in (a, b):
            subprocess.run(['ip', 'netns', 'delete', ns], capture_output=True)


def in_namespace(ns: str, args: Sequence[str], env: Sequence[str],
                 unset: Sequence[str] = ()) -> subprocess.Popen:
    """``python args`` in network namespace ``ns`` with ``env`` (NAME=value) added and the
    ``unset`` variables removed, from the repository, output (text) piped."""
    opts = [x for name in unset for x in ('-u', name)]
    return subprocess.Popen(['ip', 'netns', 'exec', ns, 'env', *opts, *env, sys.executable,
                             *args], cwd=str(REPO), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)

