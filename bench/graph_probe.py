"""Shared by the graph benchmarks: run a launch graph, read its /diagnostics, sample CPU.

The probe subscribes to /diagnostics only (1 Hz per node), so it adds almost no load: the
nodes count their own traffic (LabNode.count), measure their loop periods and, where a
command reaches the hardware, the latency from the source sample's stamp.
"""
from __future__ import annotations

import threading
import time
from typing import Sequence

import psutil
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor

from nodekit import qos
from nodekit.launcher import Launcher, NodeSpec


class GraphProbe:
    def __init__(self, nodes: Sequence[NodeSpec]) -> None:
        self.lines: list[str] = []
        self.launcher = Launcher(nodes, out=self.lines.append)
        self.thread = threading.Thread(target=self.launcher.run, daemon=True)
        self.status: dict[str, dict[str, str]] = {}
        if not rclpy.ok():
            rclpy.init()
        self.node = rclpy.create_node('graph_probe')
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diag,
                                      qos.DIAGNOSTICS)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)

    def _on_diag(self, msg: DiagnosticArray) -> None:
        now = time.monotonic()          # when this node's counters were read (~1 Hz each)
        for st in msg.status:
            self.status[st.name] = {kv.key: kv.value for kv in st.values} | {
                '_message': st.message, '_t': now}

    def spin_for(self, seconds: float) -> None:
        t_end = time.monotonic() + seconds
        while time.monotonic() < t_end:
            self.executor.spin_once(timeout_sec=0.05)

    def start(self, warmup_s: float) -> None:
        self.thread.start()
        self.spin_for(warmup_s)

    def snapshot(self) -> dict[str, dict[str, str]]:
        return {k: dict(v) for k, v in self.status.items()}

    def processes(self) -> dict[str, psutil.Process]:
        return {p.spec.name: psutil.Process(p.popen.pid) for p in self.launcher.procs
                if p.popen and p.popen.poll() is None}

    def measure(self, seconds: float) -> tuple[dict, dict, dict[str, float]]:
        """(diagnostics before, after, CPU % per node) over ``seconds``."""
        procs = self.processes()
        for p in procs.values():
            p.cpu_percent(None)
        before = self.snapshot()
        self.spin_for(seconds)
        after = self.snapshot()
        cpu = {n: p.cpu_percent(None) for n, p in procs.items()}
        return before, after, cpu

    def stop(self) -> None:
        self.launcher.request_stop()
        self.thread.join(timeout=30)
        self.node.destroy_node()


def loop_stats(after: dict, before: dict, node_fqn: str, loop: str) -> dict[str, float]:
    """A loop's achieved rate (its own period statistics, the last ~2000 periods), and its
    ticks, late ticks and overruns over the window."""
    a = after.get(f'{node_fqn}: loop {loop}', {})
    b = before.get(f'{node_fqn}: loop {loop}', {})

    def d(key: str) -> int:
        return int(a.get(key, 0)) - int(b.get(key, 0))
    return {'rate_hz': float(a.get('rate_hz', 'nan')), 'ticks': d('ticks'),
            'late_ticks': d('late_ticks'), 'overruns': d('overruns'),
            'period_p99_ms': float(a.get('period_p99_ms', 'nan'))}


def measure_graph(nodes, seconds: float, warmup_s: float = 8.0
                  ) -> tuple[dict, dict, dict[str, float], list[str]]:
    """Run ``nodes``, wait ``warmup_s``, measure for ``seconds``: (diagnostics before,
    after, CPU % per node, the nodes' output lines)."""
    probe = GraphProbe(nodes)
    probe.start(warmup_s)
    before, after, cpu = probe.measure(seconds)
    probe.stop()
    return before, after, cpu, probe.lines


def status_rate(before: dict, after: dict, status: str, key: str, seconds: float) -> float:
    """A counter's rate between two snapshots, over the time between the two reports it
    came in (the window ``seconds`` if they carry no time)."""
    a, b = after.get(status, {}), before.get(status, {})
    dt = float(a.get('_t', 0.0)) - float(b.get('_t', 0.0))
    n = int(a.get(key, 0)) - int(b.get(key, 0))
    return n / dt if dt > 0 else n / seconds


def hop_table(before: dict, after: dict, ns: str, hops: dict[str, tuple[str, str, str, str]],
              seconds: float) -> dict[str, dict[str, float]]:
    """Per hop (sender node, its counter, receiver node, its counter): sent, received, rate,
    loss % over the window, from the nodes' traffic counters. Each process reports its
    counters once a second at its own phase, so each side's count is divided by the time
    between its own two reports (else a hop between processes looks up to a second's worth
    of messages lossy or, the other way, negative); sent and received are those rates over
    ``seconds``."""
    def rate(node: str, key: str) -> float:
        return status_rate(before, after, f'{node}: traffic', key, seconds)
    out = {}
    for name, (src, src_key, dst, dst_key) in hops.items():
        s = rate(f'{ns}/{src}', src_key)
        r = rate(f'{ns}/{dst}', dst_key)
        out[name] = {'sent': round(s * seconds), 'received': round(r * seconds), 'rate_hz': s,
                     'loss_pct': 100.0 * (1 - r / s) if s else float('nan')}
    return out


def latencies(snap: dict, ns: str) -> dict[str, float]:
    """Every named latency the nodes of ``ns`` publish (``<node> <name>_p50/_p99``, ms): the
    hop-by-hop breakdown of the chains' end-to-end figures."""
    out = {}
    for status, values in sorted(snap.items()):
        if status.startswith(f'{ns}/') and status.endswith(': traffic'):
            node = status[len(ns) + 1:-len(': traffic')]
            for key, val in values.items():
                if key.endswith(('_p50_ms', '_p99_ms')):
                    out[f'{node} {key[:-3]}'] = float(val)
    return out


def cpu_ratios(runs: list[dict], key: str | None = None, unit: str = 'Hz') -> None:
    """Each run's CPU against the SingleThreadedExecutor run of the same ``key`` (a rate;
    None: the only one) of the same invocation, into ``cpu_ratio_to_single``, printed."""
    base = {r.get(key) if key else None: r for r in runs if r['executor'] == 'single'}
    for r in runs:
        b = base.get(r.get(key) if key else None)
        if b is not None and r is not b:
            r['cpu_ratio_to_single'] = r['cpu_total_pct'] / b['cpu_total_pct']
            at = f" at {r[key]:g} {unit}" if key else ''
            print(f"{r['executor']} / single{at}: CPU x{r['cpu_ratio_to_single']:.2f}")


def summary_line(r: dict, head: str, latency: tuple[str, str] | None = None) -> str:
    """One line of a graph benchmark run: loop rates, the worst hop loss, a stamp latency
    (``(label, key)``: ``<key>_p50``/``_p99`` of ``r['latency_ms']``), CPU, the bars."""
    worst = max(r['hops'].items(), key=lambda kv: kv[1]['loss_pct'])
    line = (f"{head}: loops " + ' / '.join(f"{lp['rate_hz']:.1f}" for lp in r['loops'].values())
            + f" Hz, worst loss {worst[1]['loss_pct']:.2f} % ({worst[0]})")
    if latency is not None:
        label, key = latency
        lat = r['latency_ms']
        line += f", {label} p50 {lat[key + '_p50']:.2f} / p99 {lat[key + '_p99']:.2f} ms"
    return line + (f", CPU {r['cpu_total_pct']:.0f} %, bars "
                   f"{'met' if r['meets_bars'] else 'NOT met'}")
