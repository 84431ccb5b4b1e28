#!/usr/bin/env python3
"""The Foxglove bridge on the running ESD graph: what a client receives and what the bridge
costs (issue 16's bars).

    python bench/bench_foxglove_bridge.py [--graph esd|delta|urchin] [--runs 2] [--seconds 10]

Per run: the graph's launch script with ``--view`` in real time, moving (ESD: the circle;
Delta: teleop, its scripted console; urchin: walking; nodekit.robots), warm-up, then
1. idle: no client connected: the bridge's CPU (psutil, all its threads) and the graph's;
2. a client (nodekit.foxglove_client, the protocol Foxglove speaks) subscribed to /tf and
   the robot's markers: their rates at the client, the bridge's CPU, the graph's (the
   ``shape`` node's among them: what the view costs when it is always on);
3. the client subscribed to every advertised channel for a few seconds: every channel that
   carried a message decoded with rosbags against the schema the bridge advertised;
and before it, the same graph with ``--no-shape`` and no bridge: its CPU without the view.
Bars: /tf and the markers >= 25 Hz at the client; the bridge < 5 % of a core with that
client, < 1 % with none. Writes bench/results/foxglove_bridge_<graph>.json.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from nodekit.robots import ROBOTS  # noqa: E402
from nodekit.testing import free_port, graph_running, isolate_dds  # noqa: E402

isolate_dds()

import psutil  # noqa: E402

BARS = {'rate_hz': 25.0, 'cpu_subscribed_pct': 5.0, 'cpu_idle_pct': 1.0}


def _cpu(procs: dict[str, psutil.Process], seconds: float) -> dict[str, float]:
    """% of one core per process over ``seconds``."""
    t0 = {n: sum(p.cpu_times()[:2]) for n, p in procs.items()}
    time.sleep(seconds)
    return {n: 100.0 * (sum(p.cpu_times()[:2]) - t0[n]) / seconds for n, p in procs.items()}


def baseline(robot: str, seconds: float, warmup: float) -> dict[str, float]:
    """The graph's CPU per process without the view (``--no-shape``, no bridge)."""
    with graph_running(ROBOTS[robot].moving_graph('--no-shape')) as (launcher, _lines):
        time.sleep(warmup)
        return _cpu({p.spec.name: psutil.Process(p.popen.pid) for p in launcher.procs},
                    seconds)


def one_run(robot: str, seconds: float, warmup: float) -> dict:
    from nodekit.foxglove_client import FoxgloveClient, decode
    markers = f'/{robot}/markers'
    port = free_port()
    with graph_running(ROBOTS[robot].moving_graph('--view', '--view-port', str(port))) as (
            launcher, _lines):
        time.sleep(warmup)
        procs = {p.spec.name: psutil.Process(p.popen.pid) for p in launcher.procs}
        procs = {n: p for n, p in procs.items()
                 if p.is_running()}
        idle = _cpu(procs, seconds)
        client = FoxgloveClient(f'ws://127.0.0.1:{port}')
        try:
            for t in ('/tf', markers):
                if client.wait_channel(t, 20.0) is None:
                    raise RuntimeError(f'{t} not advertised')
            sids = {t: client.subscribe(client.channel(t)['id']) for t in ('/tf', markers)}
            time.sleep(2.0)
            busy = _cpu(procs, seconds)
            rates = {t: client.rate(sid, seconds) for t, sid in sids.items()}
            with client.lock:
                chans = dict(client.channels)
            every = {cid: client.subscribe(cid) for cid in chans if cid not in
                     {client.channel(t)['id'] for t in sids}}
            time.sleep(5.0)
            decoded, failed = [], {}
            with_msgs = 0
            for cid, ch in chans.items():
                sid = every.get(cid) or sids.get(ch['topic'])
                payloads = client.payloads(sid)
                if not payloads:
                    continue
                with_msgs += 1
                try:
                    decode(payloads[-1], ch['schemaName'], ch['schema'])
                    decoded.append(ch['topic'])
                except Exception as err:                         # a schema that does not fit
                    failed[ch['topic']] = repr(err)
        finally:
            client.close()
    graph_idle = sum(v for n, v in idle.items() if n != 'foxglove_bridge')
    graph_busy = sum(v for n, v in busy.items() if n != 'foxglove_bridge')
    return {'graph': robot, 'seconds': seconds, 'rates_hz': rates,
            'shape_cpu_idle_pct': idle.get('shape'),
            'shape_cpu_subscribed_pct': busy.get('shape'),
            'bridge_cpu_idle_pct': idle['foxglove_bridge'],
            'bridge_cpu_subscribed_pct': busy['foxglove_bridge'],
            'graph_cpu_idle_pct': graph_idle, 'graph_cpu_subscribed_pct': graph_busy,
            'cpu_idle_pct': idle, 'cpu_subscribed_pct': busy,
            'channels': len(chans), 'channels_with_messages': with_msgs,
            'decoded': len(decoded), 'failed': failed,
            'bars_met': (min(rates.values()) >= BARS['rate_hz'] and
                         busy['foxglove_bridge'] < BARS['cpu_subscribed_pct'] and
                         idle['foxglove_bridge'] < BARS['cpu_idle_pct'] and not failed)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--graph', choices=list(ROBOTS), default='esd')
    ap.add_argument('--runs', type=int, default=2)
    ap.add_argument('--seconds', type=float, default=10.0)
    ap.add_argument('--warmup', type=float, default=10.0)
    ap.add_argument('--out', type=Path, default=None)
    args = ap.parse_args(argv)
    out = args.out or ROOT / 'bench' / 'results' / f'foxglove_bridge_{args.graph}.json'
    runs = []
    for i in range(args.runs):
        base = baseline(args.graph, args.seconds, args.warmup)
        r = one_run(args.graph, args.seconds, args.warmup)
        r['graph_cpu_without_view_pct'] = sum(base.values())
        r['cpu_without_view_pct'] = base
        runs.append(r)
        print(f"{args.graph} run {i + 1}: /tf {r['rates_hz']['/tf']:.1f} Hz, markers "
              f"{r['rates_hz'][f'/{args.graph}/markers']:.1f} Hz; shape CPU "
              f"{r['shape_cpu_idle_pct']:.1f} % unwatched, {r['shape_cpu_subscribed_pct']:.1f} %"
              f" watched; bridge CPU idle "
              f"{r['bridge_cpu_idle_pct']:.2f} %, subscribed "
              f"{r['bridge_cpu_subscribed_pct']:.2f} %;"
              f" graph CPU {r['graph_cpu_without_view_pct']:.0f} % without the view, "
              f"{r['graph_cpu_idle_pct']:.0f} / {r['graph_cpu_subscribed_pct']:.0f} % with it; "
              f"decoded {r['decoded']} of {r['channels_with_messages']} channels with messages "
              f"({r['channels']} advertised); bars {'met' if r['bars_met'] else 'NOT met'}",
              flush=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({'bars': BARS, 'runs': runs}, indent=1) + '\n')
    return 0 if all(r['bars_met'] for r in runs) else 1


if __name__ == '__main__':
    sys.exit(main())
