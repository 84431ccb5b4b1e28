"""Kill and hang injection: every process of the three default graphs, SIGKILL and SIGSTOP,
mid-motion, in real time (docs/safety.md).

    python tools/fault_injection.py [--graph esd delta urchin] [--process control ...]
        [--signal KILL STOP] [--report results/fault_injection.json]

For each trial a fresh graph is launched (the robot's launch script, real time, the scripted
console moving the robot), its device's commands and ``operating_state`` are recorded by a
monitor node in this process, and after ``--warm-s`` of motion one process (a launcher
entry: the mock hardware, a control container, a console ...) gets SIGKILL, or SIGSTOP and
``--hang-s`` later SIGCONT. Measured:
- **safe**: when the device's own watchdog held the actuators (its first ``is_busy: false``,
  stamped with the device cycle), the time from the last command it had received; when the
  commands kept coming (the drives hold the last setpoint), the time from the fault to the
  last change of the drives' setpoints (ESD: the motor position commands; Delta, urchin: the
  joint setpoints);
- **out of limits**: every command sent to the device in the trial, against its limits;
- **named**: the launcher's line that names the process (its death, or that it stopped);
- **recovery**: what the graph did (the launcher respawned the process, stopped the graph, or
  the process ran again), then, when the device FAULTed, an explicit ``enable`` of it;
  **jump ratio**: the fastest 0.1 s move of the robot (the ESD tips and the Delta platform as
  measured, the urchin's joints) in the 3 s after the recovery over the fastest in the 3 s
  before the fault (about 1 or less: it resumed as it moved before; large: it jumped).
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from nodekit import faults  # noqa: E402
from nodekit.bags.report import provenance  # noqa: E402
from nodekit.robots import ROBOTS  # noqa: E402
from nodekit.testing import isolate_dds  # noqa: E402

if TYPE_CHECKING:
    from nodekit.launcher import Launcher

SIGNALS = {'KILL': signal.SIGKILL, 'STOP': signal.SIGSTOP}


@dataclass
class GraphSpec:
    """One robot's graph as the trials see it."""

    name: str
    graph: Callable[..., list]         # (*extra arguments) -> the launch script's NodeSpecs
    processes: list[str]               # launcher entries to fault
    device: str                        # the hardware node (its operating_state, enable)
    commands: dict[str, tuple[str, np.ndarray, np.ndarray]]   # topic -> (field, lo, hi)
    still: list[str]                   # the drives' setpoints (JointState positions) ...
    tol: float                         # ... a change above this is motion
    motion: list[str]                  # what the robot does: PoseStamped (the tip, m) or
    hardware: str = ''                 # JointState topics; the process that is the hardware


def esd_spec() -> GraphSpec:
    from esd_robot.actuation import Transmission, motor_limits
    from esd_robot.parameters import DRUM_RADIUS, INSERTION_MAX, INSERTION_MIN, LEAD
    from esd_robot.joints import ARMS, TOOLS
    from esd_robot.nodes.servo_drive import ServoDrive
    sd = ServoDrive.PARAMS
    tr = Transmission(DRUM_RADIUS.default, LEAD.default)
    commands = {}
    for a in ARMS:
        lo, hi = motor_limits(tr, (INSERTION_MIN.default, INSERTION_MAX.default),
                              sd['pair_limit_mm'].default, sd['tool_limit_rad'].default,
                              len(TOOLS[a]))
        commands[f'/esd/{a}/actuators/servo_jp'] = ('position', lo - 1e-9, hi + 1e-9)
    return GraphSpec('esd', ROBOTS['esd'].moving_graph,
        ['mock_arm', 'control', 'master_console'], '/esd/mock_arm', commands,
        list(commands), 1e-4,
        [f'/esd/{a}/measured_cp' for a in ARMS], hardware='mock_arm')


def delta_spec() -> GraphSpec:
    # the mock apart from the drive process (the launch script composes them): a dying drive
    # then leaves the valve controller to its own watchdog, as on the rig
    return GraphSpec('delta', lambda *extra: ROBOTS['delta'].moving_graph('--mock-apart', *extra),
        ['mock_delta', 'drive', 'trajectory', 'master_console'], '/delta/mock_delta',
        {'/delta/valves/command': ('effort', np.zeros(12), np.full(12, 10.0))},
        ['/delta/actuators/setpoint_js'], 1e-5,
        ['/delta/measured_cp'], hardware='mock_delta')


def urchin_spec() -> GraphSpec:
    from urchin_robot.nodes.mock_urchin import MockUrchin
    lim = np.tile(MockUrchin.PARAMS['effort_limit'].default, 12)
    return GraphSpec('urchin', ROBOTS['urchin'].moving_graph,
        ['mock_urchin', 'control', 'master_console'], '/urchin/mock_urchin',
        {'/urchin/servo_jf': ('effort', -lim, lim)}, ['/urchin/setpoint_js'], 1e-5,
        ['/urchin/measured_js'],
        hardware='mock_urchin')


SPECS = {'esd': esd_spec, 'delta': delta_spec, 'urchin': urchin_spec}


@dataclass
class Recording:
    commands: dict[str, list] = field(default_factory=dict)    # topic -> [(stamp, values)]
    motion: dict[str, list] = field(default_factory=dict)      # topic -> [(stamp, values)]
    still: dict[str, list] = field(default_factory=dict)       # topic -> [(stamp, values)]
    busy: list = field(default_factory=list)                  # [(stamp, is_busy)]
    states: list = field(default_factory=list)                # [(wall ns, state)]
    out_of_limits: int = 0
    checked: int = 0

    def clear(self) -> None:
        self.__init__()


class Monitor:
    """The monitor node: the device's commands and operating state."""

    def __init__(self, spec: GraphSpec) -> None:
        import rclpy
        from lab_robots_msgs.msg import OperatingState, StringStamped
        from geometry_msgs.msg import PoseStamped
        from sensor_msgs.msg import JointState

        from nodekit import qos
        from nodekit.runtime import make_executor
        self.spec, self.rec, self.lock = spec, Recording(), threading.Lock()
        self.ignore: set[str] = set()     # topics someone else writes into now (the fuzzer)
        self.node = rclpy.create_node(f'fault_monitor_{spec.name}')
        for topic, (fld, lo, hi) in spec.commands.items():
            self.node.create_subscription(
                JointState, topic, lambda m, t=topic, f=fld, lo=lo, hi=hi:
                self._on_command(t, f, lo, hi, m), qos.STREAM)
        for topic in spec.still:
            if topic not in spec.commands:
                self.node.create_subscription(JointState, topic, lambda m, t=topic:
                                              self._on_motion(t, m, m.position, 'still'),
                                              qos.STREAM)
        for topic in spec.motion:
            if topic.endswith('_cp'):
                self.node.create_subscription(
                    PoseStamped, topic, lambda m, t=topic: self._on_motion(
                        t, m, (m.pose.position.x, m.pose.position.y, m.pose.position.z)),
                    qos.STREAM)
            else:
                self.node.create_subscription(JointState, topic, lambda m, t=topic:
                                              self._on_motion(t, m, m.position), qos.STREAM)
        self.node.create_subscription(OperatingState, f'{spec.device}/operating_state',
                                      self._on_state, qos.STATE)
        self.enable_pub = self.node.create_publisher(StringStamped,
                                                     f'{spec.device}/state_command', qos.STATE)
        self._word = StringStamped
        self.ex = make_executor()        # the graph's own (cheapest) executor: the monitor
        # takes about 1,000 messages a second from a graph with no CPU to spare
        self.ex.add_node(self.node)
        self._run = True
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self) -> None:
        while self._run:
            self.ex.spin_once(timeout_sec=0.05)

    def _on_command(self, topic: str, fld: str, lo: np.ndarray, hi: np.ndarray, m) -> None:
        if topic in self.ignore:
            return
        v = np.array(getattr(m, fld))
        t = m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec
        with self.lock:
            self.rec.checked += 1
            if len(v) != len(lo) or faults.out_of_limits(v, lo, hi):
                self.rec.out_of_limits += 1
            self.rec.commands.setdefault(topic, []).append((t, v))

    def _on_motion(self, topic: str, m, values, kind: str = 'motion') -> None:
        t = m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec
        with self.lock:
            getattr(self.rec, kind).setdefault(topic, []).append((t, np.array(values)))

    def _on_state(self, m) -> None:
        if f'{self.spec.device}/operating_state' in self.ignore:
            return                                   # the fuzzer's, not the device's
        with self.lock:
            self.rec.busy.append((m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec,
                                  m.is_busy))
            self.rec.states.append((time.time_ns(), m.state))

    def state(self) -> str:
        with self.lock:
            return self.rec.states[-1][1] if self.rec.states else ''

    def enable(self) -> None:
        self.enable_pub.publish(self._word(string='enable'))

    def close(self) -> None:
        self._run = False
        self.thread.join(timeout=2.0)
        self.ex.remove_node(self.node)    # else the executor keeps the node's entities alive
        self.ex.shutdown()                # (rclpy defers a destroy while they are in use)
        self.node.destroy_node()


def _wait(pred: Callable[[], bool], timeout: float, step: float = 0.05) -> bool:
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if pred():
            return True
        time.sleep(step)
    return pred()


def _moving(mon: Monitor, since_ns: int) -> bool:
    """Whether the drives' setpoints moved since ``since_ns``."""
    with mon.lock:
        every = {**mon.rec.commands, **mon.rec.still}
        series = [every.get(topic, []) for topic in mon.spec.still]
    return any(faults.fastest_move(s, since_ns, time.time_ns()) > mon.spec.tol for s in series)


def start_moving(spec: GraphSpec, mon: Monitor, warm_s: float, *extra: str
                 ) -> tuple['Launcher', threading.Thread, list, bool]:
    """Launch the graph (``extra``: more launch-script arguments), wait until the device
    is busy and the robot has moved for ``warm_s``: (launcher, its thread, its output lines
    as (wall ns, line), whether it moved)."""
    from nodekit.launcher import Launcher
    lines: list[tuple[int, str]] = []
    launcher = Launcher(spec.graph(*extra), out=lambda s: lines.append((time.time_ns(), s)),
                        grace_s=3.0)
    mon.rec.clear()
    runner = threading.Thread(target=launcher.run, daemon=True)
    runner.start()
    busy = _wait(lambda: any(b for _, b in mon.rec.busy), 60.0)
    t_busy = time.time_ns()
    moved = busy and _wait(lambda: time.time_ns() - t_busy > warm_s * 1e9 and
                           _moving(mon, time.time_ns() - 1_000_000_000), 60.0)
    return launcher, runner, lines, moved


def never_moved(mon: Monitor, lines: list) -> dict:
    """The error of a start that never moved, with what the monitor heard and what the
    launcher printed: which part of the start failed."""
    with mon.lock:
        heard = {'device_states': [s for _, s in mon.rec.states][-5:],
                 'busy': sum(b for _, b in mon.rec.busy),
                 **{t: len(s) for t, s in {**mon.rec.commands, **mon.rec.motion,
                                           **mon.rec.still}.items()}}
    t0 = lines[0][0] if lines else 0           # the events at seconds from the first line
    return {'error': 'the robot never moved', 'heard': heard,
            'events': [f'{(t - t0) * 1e-9:.3f} {s}' for t, s in lines
                       if 'ERROR' in s or 'WARN' in s or 'state' in s or '[launch]' in s][-30:]}


def trial(spec: GraphSpec, mon: Monitor, proc_name: str, sig_name: str,
          warm_s: float, hang_s: float, dump: Path | None = None) -> dict:
    launcher, runner, lines, moved = start_moving(spec, mon, warm_s)
    result: dict = {'graph': spec.name, 'process': proc_name, 'signal': sig_name}
    try:
        if not moved:
            result.update(never_moved(mon, lines))
            return result
        proc = next(p for p in launcher.procs if p.spec.name == proc_name)
        pid = proc.popen.pid
        fault_ns = time.time_ns()
        os.killpg(pid, SIGNALS[sig_name])
        time.sleep(hang_s)
        if sig_name == 'STOP':
            os.killpg(pid, signal.SIGCONT)
        named = _wait(lambda: any(t >= fault_ns and '[launch]' in s and proc_name in s and
                                  ('died' in s or 'is stopped' in s) for t, s in lines), 3.0)
        result['named'] = named
        # recovery
        if sig_name == 'KILL':
            if _wait(lambda: not runner.is_alive(), 3.0):
                result['recovery'] = 'the launcher stopped the graph'
            elif _wait(lambda: any(f'respawned {proc_name}' in s for _, s in lines), 10.0):
                result['recovery'] = 'respawned'
            else:
                result['recovery'] = 'not restarted, the graph goes on'
        else:
            result['recovery'] = 'SIGCONT'
        resume_ns = None
        if runner.is_alive():
            time.sleep(3.0 if result['recovery'] == 'respawned' else 1.0)
            result['device_state_before_enable'] = mon.state()
            if mon.state() != 'ENABLED':
                mon.enable()
                result['enabled'] = _wait(lambda: mon.state() == 'ENABLED', 5.0)
            resume_ns = time.time_ns()
            result['resumed'] = _wait(lambda: _moving(mon, resume_ns), 10.0)
            time.sleep(3.0)
        with mon.lock:
            rec = mon.rec
            if dump:
                dump.mkdir(parents=True, exist_ok=True)
                np.savez(dump / f'{spec.name}_{proc_name}_{sig_name}.npz', fault_ns=fault_ns,
                         resume_ns=resume_ns or 0, **{
                             topic.strip('/').replace('/', '.') + suffix: arr
                             for topic, ser in {**rec.commands, **rec.motion,
                                                **rec.still}.items()
                             for suffix, arr in (('.t', np.array([t for t, _ in ser])),
                                                 ('.v', np.array([v for _, v in ser])))})
            stamps = sorted(t for s in rec.commands.values() for t, _ in s)
            window = int(hang_s * 1e9)             # until SIGCONT, before any respawn
            held = faults.first_hold(rec.busy, stamps, fault_ns, window)
            result['checked_commands'] = rec.checked
            result['out_of_limits'] = rec.out_of_limits
            if proc_name == spec.hardware:
                # the process is the device: it holds or stops with itself (a frozen mock
                # is detected by the drives' encoder watchdogs)
                result['safe_by'] = 'the hardware is the process'
                result['safe_ms'] = None
            elif held is not None:
                result['safe_by'] = 'device watchdog'
                result['safe_ms'] = held.after_last_command_ms
                result['held_after_fault_ms'] = (held.at_ns - fault_ns) * 1e-6
                if held.last_command_ns is not None:
                    result['last_command_after_fault_ms'] = \
                        (held.last_command_ns - fault_ns) * 1e-6
            else:
                series = {**rec.commands, **rec.still}
                still = [faults.still_after(series.get(topic, []), fault_ns, window, spec.tol)
                         for topic in spec.still]
                still = [s for s in still if s is not None]
                result['safe_by'] = 'drives hold the last setpoint'
                result['safe_ms'] = max(still) if still else None
            if resume_ns is not None:
                ratios = {topic: r for topic, s in rec.motion.items()
                          if (r := faults.jump_ratio(s, fault_ns, resume_ns)) is not None}
                if ratios:
                    topic, worst = max(ratios.items(), key=lambda kv: kv[1])
                    result['jump_ratio'], result['jump_at'] = worst, topic
                else:
                    result['jump_ratio'] = None
        result['launcher_lines'] = [s for t, s in lines if t >= fault_ns and '[launch]' in s][:6]
        with mon.lock:     # the device's is_busy changes around the fault: (ms after, busy)
            changes, prev = [], None
            for t, b in sorted(mon.rec.busy):
                if t >= fault_ns - 200_000_000 and b != prev:
                    changes.append((round((t - fault_ns) * 1e-6, 1), b))
                prev = b
            result['busy_changes'] = changes[:12]
        # what the nodes said about their states after the fault (the report's story)
        result['events'] = [s for t, s in lines if t >= fault_ns and (
            'state' in s or 'FAULT' in s or 'ERROR' in s)][:40]
        return result
    finally:
        launcher.request_stop()
        runner.join(timeout=60)


def _key(r: dict) -> tuple[str, str, str]:
    return r['graph'], r['process'], r['signal']


def _checked(r: dict) -> str:
    return f"{r['out_of_limits']} ({r['checked_commands']})"


def markdown(results: list[dict]) -> str:
    """One row per trial (graph, process, signal), each run's figures side by side."""
    def f(v: float | None, fmt: str = '{:.1f}') -> str:
        return '-' if v is None else fmt.format(v)

    trials: dict[tuple[str, str, str], list[dict]] = {}
    for r in results:
        trials.setdefault(_key(r), []).append(r)
    runs = max(len(v) for v in trials.values()) if trials else 0
    each = f', run {" / ".join(str(i + 1) for i in range(runs))}' if runs > 1 else ''
    rows = [f'| graph | process | signal | safe after (ms){each} | how | out-of-limit '
            f'(checked){each} | named | recovery | jump ratio{each} |',
            '|---|---|---|---|---|---|---|---|---|']
    for (graph, proc, sig), rs in trials.items():
        if any('error' in r for r in rs):
            rows.append(f"| {graph} | {proc} | {sig} | "
                        f"{'; '.join(r.get('error', 'ok') for r in rs)} | | | | | |")
            continue
        first = rs[0]
        rows.append(
            f"| {graph} | {proc} | {sig} | {' / '.join(f(r.get('safe_ms')) for r in rs)} "
            f"| {first['safe_by']} | "
            f"{' / '.join(_checked(r) for r in rs)} | "
            f"{' / '.join('yes' if r['named'] else 'NO' for r in rs)} | {first['recovery']}"
            f"{', enable' if 'enabled' in first else ''} | "
            f"{' / '.join(f(r.get('jump_ratio'), '{:.2f}') for r in rs)} |")
    ok = [r for r in results if 'error' not in r]
    rows += ['', f"{len(results)} trials ({len(trials)} in each of {runs} runs): "
             f"{sum(r['out_of_limits'] for r in ok)} out-of-limit commands of "
             f"{sum(r['checked_commands'] for r in ok):,} checked; the launcher named the "
             f"process in {sum(bool(r['named']) for r in ok)} of {len(results)}."]
    return '\n'.join(rows)


def merged(old: list[dict], new: list[dict]) -> list[dict]:
    """``old`` with each trial that ``new`` ran again (same graph, process, signal and run)
    replaced in place, and the trials ``new`` adds at the end."""
    def key(r: dict) -> tuple[str, str, str, int]:
        return (*_key(r), r.get('run', 1))
    fresh = {key(r): r for r in new}
    out = [fresh.pop(key(r), r) for r in old]
    return out + [r for r in new if key(r) in fresh]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--graph', nargs='+', choices=list(SPECS), default=list(SPECS))
    ap.add_argument('--process', nargs='+', default=None, help='default: every process')
    ap.add_argument('--signal', nargs='+', choices=list(SIGNALS), default=list(SIGNALS))
    ap.add_argument('--warm-s', type=float, default=4.0, help='motion before the fault')
    ap.add_argument('--hang-s', type=float, default=1.5, help='SIGSTOP -> SIGCONT')
    ap.add_argument('--dump', type=Path, default=None,
                    help='save each trial\'s commands here (npz)')
    ap.add_argument('--verbose', action='store_true', help='the nodes\' state changes')
    ap.add_argument('--report', type=Path, default=None, help='JSON of every trial (+ .md)')
    ap.add_argument('--runs', type=int, default=1, help='every trial this many times (the '
                    'report puts the runs side by side)')
    ap.add_argument('--merge', action='store_true',
                    help='into an existing --report: replace its trials of the same graph, '
                    'process and signal, keep the others')
    args = ap.parse_args(argv)
    isolate_dds()
    import rclpy
    rclpy.init()
    results = []
    try:
        for run in range(1, args.runs + 1):
            for g in args.graph:
                spec = SPECS[g]()
                mon = Monitor(spec)
                try:
                    for proc in args.process or spec.processes:
                        if proc not in spec.processes:
                            continue
                        for sig in args.signal:
                            r = trial(spec, mon, proc, sig, args.warm_s, args.hang_s,
                                      args.dump)
                            r['run'] = run
                            print(json.dumps({k: v for k, v in r.items() if k not in
                                              ('launcher_lines', 'events')}), flush=True)
                            if args.verbose:
                                print('\n'.join(r.get('events', [])), flush=True)
                            results.append(r)
                finally:
                    mon.close()
    finally:
        rclpy.try_shutdown()
    print(markdown(results))
    if args.report:
        report = merged(json.loads(args.report.read_text()), results) \
            if args.merge and args.report.exists() else results
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text(json.dumps(report, indent=1) + '\n')
        args.report.with_suffix('.md').write_text(markdown(report) + '\n\n' + provenance()
                                                  + '\n')
    bad = [r for r in results if 'error' in r or r['out_of_limits'] or not r['named']]
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
