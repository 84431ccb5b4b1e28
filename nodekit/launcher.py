"""A launcher for graphs of nodes, each in its own OS process (no ros2launch needed).

A launch script lists its nodes as :class:`NodeSpec` and calls :func:`launch_main`. The
launcher starts each node as ``python -m <module> --ros-args ...`` with its node name,
namespace, parameter files, parameters and remaps; prefixes every line a node prints with
``[name]``; on Ctrl-C (SIGINT), SIGTERM or SIGHUP (its terminal closed) stops all nodes
(SIGINT, then SIGTERM, then SIGKILL after grace periods); and exits non-zero, naming the
node, when a *required* node dies. A node that is not required may die without taking the
others down (it is reported, and restarted ``respawn_delay_s`` later if ``respawn`` is set
and it had run ``RESPAWN_MIN_UPTIME_S``: a node that dies at its start is not restarted in a
loop). A death is reported with the node's name and its exit code or signal; a node that
stops running without dying (SIGSTOP, a debugger) is reported by name when it stops and when
it resumes. Every node ends by itself when the launcher is gone, even after a SIGKILL of the
launcher (nodekit.lifeline).

Restart policy of the robots' graphs (docs/safety.md): the mock hardware is required
(its death ends the graph, as an unplugged robot would); the control and drive processes
are required (a controller restarted mid-motion knows nothing of the arm it drove: the
graph stops, and the devices' watchdogs have already held the actuators); the master
consoles respawn (the teleop disengages when the console goes quiet and re-engages only when
the operator does); experiments, players and recorders are not restarted.

The one node with ``terminal=True`` (a keyboard console) gets the launcher's terminal as
its standard input, every other node /dev/null; the terminal's settings are restored when
the graph ends, whatever became of that node (nodekit.keyboard).

The graph is closed to other hosts by default: every node listens on shared memory and the
loopback interface only (nodekit.transport: a Fast DDS transport profile), unless the
environment opens it (``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``, ``ROS_STATIC_PEERS``, or a
Fast DDS profile of the user's own). The Fast DDS of these wheels has no DDS Security
plugins: what a participant listens on is the access control.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import termios
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

from .lifeline import ENV as LAUNCHER_PID_ENV, SHUTDOWN_GRACE_S
from .transport import dds_environment

REPO = Path(__file__).resolve().parent.parent
RESPAWN_MIN_UPTIME_S = 3.0        # a node that died sooner is not restarted (a start loop)


def config_path(name: str) -> str:
    """Path of ``config/<name>``: the installed share/lab_robots/config when the ament index
    knows the package, else the source tree's."""
    try:
        from ament_index_python.packages import get_package_share_directory
        candidate = Path(get_package_share_directory('lab_robots')) / 'config' / name
        if candidate.exists():
            return str(candidate)
    except (ImportError, LookupError, ValueError):
        pass
    return str(REPO / 'config' / name)


@dataclass
class NodeSpec:
    """One node of a graph."""

    name: str
    module: str                                  # python module with a main()
    namespace: str = ''
    params_files: Sequence[str] = ()
    params: dict[str, object] = field(default_factory=dict)
    remaps: dict[str, str] = field(default_factory=dict)
    required: bool = True                        # its death stops the graph, non-zero exit
    respawn: bool = False                        # restart a non-required node that died
    respawn_delay_s: float = 1.0                 # ... this long after its death
    exit_ends_graph: bool = False                # its clean exit ends the graph (exit 0)
    env: dict[str, str] = field(default_factory=dict)
    args: Sequence[str] = ()                     # extra arguments before --ros-args
    terminal: bool = False                       # reads the launcher's terminal (keyboard)
    clock_master: bool = False                   # the mock that owns time in lockstep
    waited_for: bool = True                      # lockstep starts only once it is up
    members: Sequence['NodeSpec'] = ()           # a container: these nodes in one process

    @property
    def fqn(self) -> str:
        return f"{self.namespace.rstrip('/')}/{self.name}"

    def leaves(self) -> list['NodeSpec']:
        """The nodes this spec runs: itself, or a container's members."""
        return list(self.members) or [self]

    def ros_args(self) -> list[str]:
        cmd = ['--ros-args', '-r', f'__node:={self.name}']
        if self.namespace:
            cmd += ['-r', f'__ns:={self.namespace}']
        for f in self.params_files:
            cmd += ['--params-file', f]
        for k, v in self.params.items():
            cmd += ['-p', f'{k}:={_param_literal(v)}']
        for a, b in self.remaps.items():
            cmd += ['-r', f'{a}:={b}']
        return cmd

    def command(self) -> list[str]:
        if self.members:
            spec = [{'module': m.module, 'args': m.ros_args()} for m in self.members]
            return [sys.executable, '-m', 'nodekit.container', json.dumps(spec)]
        return [sys.executable, '-m', self.module, *self.args, *self.ros_args()]


def _param_literal(v: object) -> str:
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, (list, tuple)):
        return '[' + ','.join(_param_literal(x) for x in v) + ']'
    return str(v)


class _Proc:
    def __init__(self, spec: NodeSpec, out: Callable[[str], None]) -> None:
        self.spec, self._out = spec, out
        self.popen: subprocess.Popen | None = None
        self.threads: list[threading.Thread] = []
        self.started_at = 0.0
        self.died_at: float | None = None       # dead, waiting for its respawn
        self.reported = False
        self.stopped = False                    # not running without having died (SIGSTOP)

    @property
    def process(self) -> subprocess.Popen:
        """The running process (``start`` first)."""
        assert self.popen is not None, f'{self.spec.name} not started'
        return self.popen

    def running_state(self) -> str:
        """The process's state letter in /proc (R, S, D, T stopped, t traced, Z ...)."""
        try:
            with open(f'/proc/{self.process.pid}/stat', 'rb') as f:
                return f.read().rsplit(b')', 1)[1].split()[0].decode()
        except (OSError, IndexError):
            return '?'

    def start(self, stdin: int | None = None) -> None:
        env = dict(os.environ, PYTHONUNBUFFERED='1', **self.spec.env)
        env[LAUNCHER_PID_ENV] = str(os.getpid())
        env.update(dds_environment(env))
        env.setdefault('RCUTILS_CONSOLE_OUTPUT_FORMAT', '[{name}] [{severity}] {message}'
                       if self.spec.members else '[{severity}] {message}')
        self.popen = subprocess.Popen(self.spec.command(), stdout=subprocess.PIPE,
                                      stderr=subprocess.STDOUT,
                                      stdin=subprocess.DEVNULL if stdin is None else stdin,
                                      env=env, cwd=str(REPO), start_new_session=True)
        self.started_at, self.died_at, self.stopped = time.monotonic(), None, False
        t = threading.Thread(target=self._pump, daemon=True)
        t.start()
        self.threads = [t]

    def _pump(self) -> None:
        assert self.popen and self.popen.stdout
        for raw in self.popen.stdout:
            self._out(f'[{self.spec.name}] {raw.decode(errors="replace").rstrip()}')

    def signal(self, sig: int) -> None:
        if self.popen and self.popen.poll() is None:
            try:
                os.killpg(self.popen.pid, sig)
            except ProcessLookupError:
                pass


def exit_text(rc: int) -> str:
    """``exit code 1`` or ``killed by SIGKILL``: how a process ended, from Popen's code."""
    if rc < 0:
        try:
            return f'killed by {signal.Signals(-rc).name}'
        except ValueError:
            return f'killed by signal {-rc}'
    return f'exit code {rc}'


def failure_lines(lines: Sequence[str]) -> list[str]:
    """Of a graph's output, what says why it failed: the launcher's lines about a node that
    died, every ERROR line, and each traceback (up to 40 lines)."""
    out, in_tb = [], 0
    for line in lines:
        if 'Traceback' in line:
            in_tb = 40
        if in_tb or 'died' in line or 'ERROR' in line:
            out.append(line)
        in_tb = max(in_tb - 1, 0)
    return out


class Launcher:
    """Runs a graph; ``run()`` returns the exit code."""

    def __init__(self, nodes: Sequence[NodeSpec], duration_s: float | None = None,
                 grace_s: float = SHUTDOWN_GRACE_S, out: Callable[[str], None] | None = None,
                 duration_is_error: bool = False) -> None:
        """``duration_is_error``: the graph should have ended by itself (an experiment whose
        console exits when done); reaching ``duration_s`` is then a failure (exit 1)."""
        names = [n.name for n in nodes]
        if len(set(names)) != len(names):
            raise ValueError(f'duplicate node names in graph: {names}')
        readers = [n.name for n in nodes if n.terminal]
        if len(readers) > 1:
            raise ValueError(f'only one node can read the terminal, not {readers}')
        self._lock = threading.Lock()
        self._out = out or self._print
        self.procs = [_Proc(n, self._out) for n in nodes]
        self.duration_s = duration_s
        self.duration_is_error = duration_is_error
        self.grace_s = grace_s
        self._stop = threading.Event()
        self.reason = ''
        self._tty_fd: int | None = None         # the terminal handed to a keyboard node
        self._tty_saved: list | None = None
        self._silent = False                    # the terminal is gone: output dropped

    def _print(self, line: str) -> None:
        with self._lock:
            if self._silent:
                return
            try:
                print(line, flush=True)
            except OSError:                     # the terminal hung up (EIO) or a closed pipe
                self._silent = True

    def _terminal_for(self, spec: NodeSpec) -> int | None:
        """The launcher's terminal for the node that reads it, its settings saved."""
        if not spec.terminal:
            return None
        try:
            if not os.isatty(0):
                return None
            if self._tty_saved is None:
                self._tty_saved = termios.tcgetattr(0)
                self._tty_fd = 0
        except (OSError, termios.error):
            return None
        return 0

    def _restore_terminal(self) -> None:
        if self._tty_saved is not None and self._tty_fd is not None:
            try:
                termios.tcsetattr(self._tty_fd, termios.TCSADRAIN, self._tty_saved)
            except (OSError, termios.error):
                pass                            # hung up: nothing to restore

    def request_stop(self, signum: int | None = None, _frame: object = None) -> None:
        if not self.reason:
            self.reason = (f'{signal.Signals(signum).name} received' if signum
                           else 'stop requested')
        self._stop.set()

    def run(self) -> int:
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            try:
                signal.signal(sig, self.request_stop)
            except ValueError:  # not the main thread (tests): rely on request_stop()
                pass
        try:
            return self._run()
        finally:
            self._restore_terminal()

    def _run(self) -> int:
        for p in self.procs:
            p.start(self._terminal_for(p.spec))
            self._out(f'[launch] started {p.spec.name} (pid {p.process.pid})')
        code = 0
        t_end = None if self.duration_s is None else time.monotonic() + self.duration_s
        while not self._stop.is_set():
            if t_end is not None and time.monotonic() >= t_end:
                self.reason = f'duration {self.duration_s:g} s elapsed'
                if self.duration_is_error:
                    self.reason += ' before the graph finished'
                    self._out(f'[launch] ERROR: {self.reason}')
                    code = 1
                break
            for p in self.procs:
                code = self._watch(p) or code
            self._stop.wait(0.05)
        self._out(f'[launch] shutting down: {self.reason}')
        self.shutdown()
        if code:
            self._out(f'[launch] exit 1: {self.reason}')
        return code

    def _watch(self, p: _Proc) -> int:
        """One look at one node: its death (stop the graph, respawn or report), its
        respawn when due, a stop (SIGSTOP) or resumption; returns 1 when the graph fails."""
        now = time.monotonic()
        if p.died_at is not None:
            if now - p.died_at >= p.spec.respawn_delay_s:
                p.start(self._terminal_for(p.spec))
                self._out(f'[launch] respawned {p.spec.name} (pid {p.process.pid})')
            return 0
        rc = p.process.poll()
        if rc is None:
            stopped = p.running_state() in ('T', 't')
            if stopped != p.stopped:
                p.stopped = stopped
                self._out(f'[launch] WARNING: {p.spec.name} (pid {p.process.pid}) is stopped: '
                          'not running, not dead' if stopped else
                          f'[launch] {p.spec.name} (pid {p.process.pid}) runs again')
            return 0
        how = exit_text(rc)
        if p.spec.exit_ends_graph and rc == 0:
            self.reason = f'{p.spec.name} finished'
            self._stop.set()
        elif p.spec.required:
            self.reason = f'required node {p.spec.name} died ({how})'
            self._out(f'[launch] ERROR: {self.reason}; stopping the graph')
            self._stop.set()
            return 1
        elif p.spec.respawn and now - p.started_at >= RESPAWN_MIN_UPTIME_S:
            self._out(f'[launch] ERROR: {p.spec.name} died ({how}); respawning in '
                      f'{p.spec.respawn_delay_s:g} s')
            p.died_at = now
        elif not p.reported:
            why = (f'not respawned: it ran only {now - p.started_at:.1f} s' if p.spec.respawn
                   else 'not required')
            self._out(f'[launch] ERROR: {p.spec.name} died ({how}); {why}, the graph goes on')
            p.reported = True
        return 0

    def shutdown(self) -> None:
        for sig, wait in ((signal.SIGINT, self.grace_s), (signal.SIGTERM, 2.0),
                          (signal.SIGKILL, 2.0)):
            alive = [p for p in self.procs if p.popen and p.popen.poll() is None]
            if not alive:
                break
            for p in alive:
                p.signal(sig)
                if p.stopped or p.running_state() in ('T', 't'):
                    p.signal(signal.SIGCONT)     # a stopped process cannot end by itself
            deadline = time.monotonic() + wait
            while time.monotonic() < deadline and any(p.process.poll() is None for p in alive):
                time.sleep(0.02)
            if sig != signal.SIGINT:
                for p in alive:
                    if p.process.poll() is not None:
                        self._out(f'[launch] {p.spec.name} needed {signal.Signals(sig).name}')
        for p in self.procs:
            for t in p.threads:
                t.join(timeout=1.0)


def apply_clock(nodes: Sequence[NodeSpec], clock: str,
                real_time_factor: float | None = None) -> None:
    """Put a graph on one clock (nodekit.lockstep): ``realtime``, or ``lockstep`` with its
    clock master (the mock) publishing /clock, told which nodes to wait for before t = 0,
    and every other node on ``use_sim_time``."""
    nodes = [leaf for n in nodes for leaf in n.leaves()]
    masters = [n for n in nodes if n.clock_master]
    if clock == 'realtime':
        for m in masters:
            m.params['clock'] = 'realtime'
        return
    if clock != 'lockstep':
        raise ValueError(f'clock {clock!r}: expected realtime or lockstep')
    if len(masters) != 1:
        raise ValueError('lockstep needs the mock hardware (one clock master) in the graph; '
                         f'this one has {len(masters)} (a real device runs in real time)')
    master = masters[0]
    master.params['clock'] = 'lockstep'
    if real_time_factor is not None:
        master.params['real_time_factor'] = float(real_time_factor)
    waited = [n.fqn for n in nodes if n is not master and n.waited_for]
    master.params['lockstep_nodes'] = waited
    for n in nodes:
        if n is not master:
            n.params['use_sim_time'] = True
        if n.module == 'nodekit.bags.recorder':   # it must subscribe before t = 0
            n.params['lockstep_nodes'] = [f for f in waited if f != n.fqn] + [master.fqn]


def launch_argparser(description: str, clock: str = 'realtime') -> argparse.ArgumentParser:
    """The arguments every launch script has: --duration, and the clock of the graph
    (``clock`` the default: lockstep for a scripted simulation, real time with a person or
    a device in the loop)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument('--duration', type=float, default=None,
                        help='stop the graph after this many seconds (default: run until Ctrl-C)')
    parser.add_argument('--clock', choices=('realtime', 'lockstep'), default=None,
                        help='realtime: the mocks on the wall clock; lockstep: the mock is the '
                        f'clock master and the graph cannot fall behind it (default: {clock}, '
                        'real time with a keyboard console or a real device)')
    parser.add_argument('--real-time-factor', type=float, default=None,
                        help='lockstep: simulated per wall time (1: paced; 0: as fast as the '
                        'graph goes)')
    parser.add_argument('--shape', action=argparse.BooleanOptionalAction, default=True,
                        help='the robot\'s shape on /tf and <ns>/markers at 30 Hz (default; '
                        '--no-shape saves its CPU: bench/bench_foxglove_bridge.py)')
    parser.add_argument('--view', action='store_true',
                        help='serve the graph to Foxglove (nodekit.foxglove_bridge on '
                        'ws://127.0.0.1:PORT; open config/foxglove/<robot>.json)')
    parser.add_argument('--view-port', type=int, default=8765, help='the bridge\'s port')
    parser.add_argument('--view-publish', nargs='*', default=[],
                        help='topics Foxglove may publish to (default: none)')
    return parser


RECORDER = 'nodekit.bags.recorder'
# what a recording adds to carry the robot's shape (nodekit.shape_node)
SHAPE_TOPICS = ('/tf', '/tf_static')


def viewer(namespace: str, node: Callable[..., NodeSpec], args: argparse.Namespace
           ) -> list[NodeSpec]:
    """The view of a graph: the robot's ``shape`` node (always: bags carry the shape),
    and with ``--view`` the Foxglove bridge. Neither is in the control path: not required
    (a viewer that dies leaves the graph running), respawned, the bridge not waited for."""
    out = [node('shape', required=False, respawn=True)] if getattr(args, 'shape', True) else []
    if getattr(args, 'view', False):
        out.append(NodeSpec('foxglove_bridge', 'nodekit.foxglove_bridge', namespace=namespace,
                            required=False, respawn=True, waited_for=False,
                            params={'port': args.view_port, **(
                                {'client_publish_topics': list(args.view_publish)}
                                if args.view_publish else {})}))
    return out


def lockstep_master(nodes: Sequence[NodeSpec]) -> NodeSpec | None:
    """The clock master of a lockstep graph (None: a real-time graph)."""
    return next((leaf for n in nodes for leaf in n.leaves()
                 if leaf.clock_master and leaf.params.get('clock') == 'lockstep'), None)


def compose_graph(nodes: Sequence[NodeSpec]) -> list[NodeSpec]:
    """The processes a launch script runs: a lockstep graph in one process (compose_all), and
    a real-time graph that records (the recorder and every node whose topics it takes, as
    rosbag2's composable recorder is composed: no DDS hop per recorded message), both but
    the Foxglove bridge (a viewer that dies leaves the graph running); any other real-time
    graph as it is."""
    recording = any(leaf.module == RECORDER for n in nodes for leaf in n.leaves())
    if lockstep_master(nodes) is None and not recording:
        return list(nodes)
    views = [n for n in nodes if n.module == 'nodekit.foxglove_bridge']
    return compose_all([n for n in nodes if n not in views]) + views


def launch_main(graph: Callable[[argparse.Namespace], Sequence[NodeSpec]],
                parser: argparse.ArgumentParser, argv: Sequence[str] | None = None) -> int:
    """Parse the launch script's arguments, build its graph, run it; returns the exit code.
    In lockstep, or recording, the graph runs in one process (compose_graph) unless
    ``--no-compose``."""
    args = parser.parse_args(argv)
    nodes = graph(args)
    if getattr(args, 'compose', True):
        nodes = compose_graph(nodes)
    return Launcher(nodes, duration_s=args.duration).run()


def compose_all(nodes: Sequence[NodeSpec], name: str = 'graph') -> list[NodeSpec]:
    """Every node of ``nodes`` (containers' members included) in one process: how a lockstep
    experiment runs (in-process delivery for every topic, DDS only for readers outside; the
    clock master's tick loop runs the whole graph without a wake-up per tick), as rclcpp
    composition and rosbag2's composable recorder do. Each stays its own node. The process
    ends when any of them ends, and its end ends the graph."""
    leaves = [leaf for n in nodes for leaf in n.leaves()]
    # the clock master first: a member that polls its device after each bus cycle (the
    # Delta's encoder driver) finds it while it is constructed
    leaves.sort(key=lambda leaf: not leaf.clock_master)
    env: dict[str, str] = {}
    for leaf in leaves:
        env.update(leaf.env)
    return [NodeSpec(name, 'nodekit.container', namespace=leaves[0].namespace,
                     members=leaves, required=True, exit_ends_graph=True, env=env,
                     terminal=any(leaf.terminal for leaf in leaves))]


def container(name: str, members: Sequence[NodeSpec], **kw: Any) -> NodeSpec:
    """Run ``members`` in one process (nodekit.container): what they publish to each other
    is delivered in-process; each stays its own node, with its parameters and topics."""
    return NodeSpec(name, 'nodekit.container', namespace=members[0].namespace,
                    members=list(members), **kw)


def node_factory(package: str, namespace: str, params_files: Sequence[str]
                 ) -> Callable[..., NodeSpec]:
    """``node(name, **kw)`` -> the NodeSpec of ``<package>.nodes.<name>`` in ``namespace``
    with the graph's parameter files: what every robot's launch script lists."""
    def node(name: str, **kw: Any) -> NodeSpec:
        return NodeSpec(name, f'{package}.nodes.{name}', namespace=namespace,
                        params_files=params_files, **kw)
    return node


def recorder(namespace: str, output: str, regex: str) -> NodeSpec:
    """bag_recorder on the topics matching ``regex``; not required (a graph outlives it).
    In lockstep it records on the simulated clock, and the simulation starts only once it
    has subscribed to every topic it records."""
    return NodeSpec('recorder', RECORDER, namespace=namespace, required=False,
                    params={'output': output, 'regex': regex})
