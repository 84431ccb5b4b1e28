#!/usr/bin/env python3
"""Soak: one graph in real time for ``--minutes`` with a recorder on, the scripted console
moving the robot; the first minute against the last (docs/safety.md).

    python bench/soak.py --graph esd|delta|urchin [--minutes 10] [--warmup-s 60]

Every 10 s: the resident memory and the CPU of every process of the graph (psutil; the
CPU per interval goes into the report's ``series`` beside the loop rates), every loop's rate
and every latency the nodes publish on /diagnostics (graph_probe: the probe reads
/diagnostics only), and the bag's size on disk. Reported: RSS growth of the graph (and of its
worst process) from the end of the first minute to the end; each loop rate's and each p99
latency's drift, the last minute's mean over the first's; the bag's megabytes a minute.
The ``--minutes`` start after ``--warmup-s`` of running: the nodes report a loop's rate over
its last 2,048 periods and a latency's p99 over its last 4,096 samples (8-20 s of a 200-250 Hz
stream), so without the warm-up the first minute measures the start-up (the processes
importing, discovery, the recorder opening its bag), not a drift; the warm-up's samples are
in the ``series`` too (``warmup: true``).
Bars (issue 15): RSS growth < 5 %, loop-rate and p99 drift < 10 %.
Writes bench/results/soak_<graph>.json.
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from nodekit.robots import ROBOTS  # noqa: E402
from nodekit.testing import isolate_dds  # noqa: E402

isolate_dds()

import numpy as np  # noqa: E402
import psutil  # noqa: E402

EVERY_S = 10.0


def dir_bytes(path: Path) -> int:
    return sum(f.stat().st_size for f in path.rglob('*') if f.is_file())


class MachineCpu:
    """The machine's CPU since the last call, % of one CPU: busy (all processes) and stolen by
    the hypervisor (a VM's cores given to others: the same work then takes longer); nothing
    at the first call."""

    def __init__(self) -> None:
        self.last = None

    def since_last(self) -> dict[str, float]:
        now, last = psutil.cpu_times(), self.last
        self.last = now
        if last is None:
            return {}
        d = {f: getattr(now, f) - getattr(last, f) for f in now._fields}
        total = sum(d.values()) or 1.0
        n = psutil.cpu_count() or 1
        busy = total - d.get('idle', 0.0) - d.get('iowait', 0.0) - d.get('steal', 0.0)
        return {'busy_pct': round(100.0 * n * busy / total, 1),
                'steal_pct': round(100.0 * n * d.get('steal', 0.0) / total, 1)}


def sample(probe, ns: str, bag: Path, kept: dict[int, psutil.Process],
           machine: MachineCpu) -> dict:
    """One sample; ``kept`` holds the processes (by pid) between samples, so that a CPU % is
    since the last sample."""
    from graph_probe import latencies
    snap = probe.snapshot()
    rss, cpu = {}, {}
    for name, proc in probe.processes().items():
        first = proc.pid not in kept
        proc = kept.setdefault(proc.pid, proc)
        try:
            rss[name] = proc.memory_info().rss
            c = proc.cpu_percent(None)
            if not first:                  # a process's first call has no interval
                cpu[name] = c
        except psutil.Error:
            pass
    loops = {k: float(v['rate_hz']) for k, v in snap.items()
             if ': loop ' in k and k.startswith(ns) and 'rate_hz' in v}
    return {'t': time.monotonic(), 'rss': rss, 'cpu': cpu, 'machine': machine.since_last(),
            'graph_cpu': {'graph': sum(cpu.values())} if cpu else {},
            'loops': loops,
            'latency': {k: v for k, v in latencies(snap, ns).items() if k.endswith('_p99')},
            'bag_bytes': dir_bytes(bag) if bag.exists() else 0}


def drift(first: list[dict], last: list[dict], key: str) -> dict[str, dict[str, float]]:
    """Per series of ``key``: the first minute's mean, the last's, and last / first - 1 (%)."""
    out = {}
    for name in sorted(set().union(*(s[key] for s in first)) & set().union(
            *(s[key] for s in last))):
        a = np.mean([s[key][name] for s in first if name in s[key]])
        b = np.mean([s[key][name] for s in last if name in s[key]])
        out[name] = {'first': round(float(a), 4), 'last': round(float(b), 4),
                     'drift_pct': round(100.0 * (b / a - 1.0), 2) if a else float('nan')}
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--graph', choices=sorted(ROBOTS), required=True)
    ap.add_argument('--minutes', type=float, default=10.0)
    ap.add_argument('--warmup-s', type=float, default=60.0,
                    help='run this long before the first minute (start-up out of the windows)')
    args = ap.parse_args()
    from graph_probe import GraphProbe
    robot = ROBOTS[args.graph]
    ns = robot.namespace
    tmp = Path(tempfile.mkdtemp(prefix='soak_'))
    bag = tmp / 'bag'
    nodes = robot.moving_graph('--record', str(bag))
    probe = GraphProbe(nodes)
    samples, kept = [], {}
    machine = MachineCpu()
    try:
        probe.start(8.0)
        t0 = time.monotonic()
        t_end = t0 + args.warmup_s + args.minutes * 60.0
        while time.monotonic() < t_end:
            probe.spin_for(EVERY_S)
            samples.append(sample(probe, ns, bag, kept, machine))
            samples[-1]['warmup'] = samples[-1]['t'] - t0 <= args.warmup_s
            if not probe.thread.is_alive():
                raise SystemExit('the graph ended: ' + '\n'.join(probe.lines[-20:]))
        died = [line for line in probe.lines if ' died ' in line]
    finally:
        probe.stop()
        shutil.rmtree(tmp, ignore_errors=True)
    per_min = int(round(60.0 / EVERY_S))
    series, samples = samples, [s for s in samples if not s['warmup']]
    first, last = samples[:per_min], samples[-per_min:]
    rss0, rss1 = first[-1]['rss'], last[-1]['rss']
    procs = {n: round(100.0 * (rss1[n] / rss0[n] - 1.0), 2) for n in rss0 if n in rss1}
    minutes = (samples[-1]['t'] - samples[0]['t']) / 60.0
    report = {
        'graph': args.graph, 'minutes': args.minutes, 'warmup_s': args.warmup_s,
        'samples': len(samples),
        'rss_mb_first_minute': round(sum(rss0.values()) / 2**20, 1),
        'rss_mb_end': round(sum(rss1.values()) / 2**20, 1),
        'rss_growth_pct': round(100.0 * (sum(rss1.values()) / sum(rss0.values()) - 1.0), 2),
        'rss_growth_pct_per_process': procs,
        # the same work's CPU (the sum over the graph's processes), first minute and last: how
        # fast the machine ran then (on this VM it moves by 10-30 % within minutes)
        'graph_cpu_pct': drift(first, last, 'graph_cpu')['graph'],
        'loops': drift(first, last, 'loops'),
        'latency_p99_ms': drift(first, last, 'latency'),
        'bag_mb_per_minute': round((samples[-1]['bag_bytes'] - samples[0]['bag_bytes'])
                                   / 2**20 / minutes, 2) if minutes > 0 else None,
        'bag_mb': round(samples[-1]['bag_bytes'] / 2**20, 1),
        'died': died,
        # every 10 s: each process's and the machine's CPU % over the interval, each loop's
        # rate, each p99
        'series': [{'t_s': round(s['t'] - series[0]['t'] + EVERY_S, 1), 'warmup': s['warmup'],
                    'cpu_pct': {n: round(v, 1) for n, v in s['cpu'].items()},
                    'machine_pct': s['machine'],
                    'loops_hz': {n: round(v, 1) for n, v in s['loops'].items()},
                    'p99_ms': {n: round(v, 3) for n, v in s['latency'].items()}}
                   for s in series],
    }
    out = ROOT / 'bench' / 'results' / f'soak_{args.graph}.json'
    out.write_text(json.dumps(report, indent=1) + '\n')
    worst_loop = max((abs(v['drift_pct']) for v in report['loops'].values()), default=0.0)
    worst_lat = max((abs(v['drift_pct']) for v in report['latency_p99_ms'].values()),
                    default=0.0)
    cpu = report['graph_cpu_pct']
    print(f"{args.graph}: RSS {report['rss_mb_first_minute']} -> {report['rss_mb_end']} MB "
          f"({report['rss_growth_pct']:+.2f} %, worst process "
          f"{max(procs.values(), default=0.0):+.2f} %); loop rates drift at most "
          f"{worst_loop:.2f} %, p99 latencies at most {worst_lat:.2f} %; bag "
          f"{report['bag_mb_per_minute']} MB/min; graph CPU {cpu['first']:.0f} -> "
          f"{cpu['last']:.0f} %; {len(died)} deaths; {out}")
    return 0


if __name__ == '__main__':
    sys.exit(main())
