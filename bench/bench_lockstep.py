#!/usr/bin/env python3
"""What a simulated tick costs: the lockstep experiments of the three robots, in one process
(the default) and as separate processes, as fast as they go and paced to the wall clock.

    python bench/bench_lockstep.py [--graphs esd delta urchin] [--placements one separate]
        [--paced] [--runs N]

Each graph runs a short version of its experiment (ESD: one circle per mode; Delta: the
``1d_x_alpha`` trajectory, one period, no load; urchin: a 10 s walk per controller) through
the experiment command itself, recorder included, and reads each run's achieved real-time
factor (``run.lockstep`` in the experiment's JSON: simulated over wall time from t = 0 to the
last /diagnostics of the clock master). The wall time of one tick is the bus period over that
factor (ESD 200 Hz, Delta 500 Hz, urchin 250 Hz). ``--paced`` runs them at
``--real-time-factor 1`` as well (the bar: an achieved factor >= 0.99). Before each run a
fixed pure-Python loop is timed (``reference_loop_s``): the VM's speed moves with the
hypervisor, so placements are compared within one run. Writes bench/results/lockstep.json
and .md (the runs side by side, for docs/time.md).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable

ROOT = Path(__file__).resolve().parent.parent

GRAPHS = {   # command, JSON file, bus rate (Hz)
    'esd': (['-m', 'esd_robot.experiment', '--cycles', '1'], 'esd_circle.json', 200.0),
    'delta': (['-m', 'delta_robot.experiment', 'tracking', '--trajectories', '1d_x_alpha',
               '--loads', '0', '--periods', '1'], 'delta_tracking.json', 500.0),
    'urchin': (['-m', 'urchin_robot.experiment', '--walk-s', '10'], 'urchin_tracking.json',
               250.0),
}
PLACEMENTS = {'one': [], 'separate': ['--separate-processes']}


def lockstep_entries(doc: dict) -> dict[str, dict]:
    """run path -> the clock master's lockstep figures (``run.lockstep``), wherever the
    experiment's JSON keeps them."""
    out: dict[str, dict] = {}

    def walk(d: object, path: str) -> None:
        if isinstance(d, dict):
            if 'achieved_real_time_factor' in d and 'sim_time_s' in d:
                out[path] = d
                return
            for k, v in d.items():
                walk(v, f'{path}/{k}' if path else k)
    walk(doc, '')
    return out


def factors(doc: dict) -> dict[str, float]:
    """run path -> achieved real-time factor."""
    return {k: float(v['achieved_real_time_factor']) for k, v in lockstep_entries(doc).items()}


def label(path: str) -> str:
    """A run's name from its path in the JSON (open_loop/run/lockstep, runs/pid/lockstep,
    runs/bags/delta_tracking_0kg/lockstep)."""
    parts = [p for p in path.split('/') if p not in ('runs', 'run', 'lockstep')]
    return parts[-1] if parts else path


def reference_loop_s() -> float:
    """The machine's speed now: a fixed pure-Python loop (10^7 additions), in seconds; this
    VM's speed moves with the hypervisor, so each run's figures go with the reference taken
    beside them, and placements are compared within one run."""
    t0 = time.perf_counter()
    s = 0
    for i in range(10_000_000):
        s += i
    return round(time.perf_counter() - t0, 3)


def run_json(graph: str, placement: str, rtf: float) -> dict:
    """One short experiment of ``graph``: its JSON (``doc``) and wall time, or its error."""
    cmd, name, rate = GRAPHS[graph]
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.monotonic()
        p = subprocess.run([sys.executable, *cmd, *PLACEMENTS[placement],
                            '--real-time-factor', str(rtf), '--bags', f'{tmp}/bags',
                            '--out', f'{tmp}/results'], cwd=str(ROOT), capture_output=True,
                           text=True)
        wall = time.monotonic() - t0
        if p.returncode != 0:
            return {'error': (p.stdout + p.stderr)[-2000:], 'wall_s': wall}
        doc = json.loads((Path(tmp) / 'results' / name).read_text())
    return {'doc': doc, 'command_wall_s': round(wall, 1)}


def run(graph: str, placement: str, rtf: float) -> dict:
    r = run_json(graph, placement, rtf)
    if 'error' in r:
        return r
    rate = GRAPHS[graph][2]
    f = factors(r['doc'])
    return {'achieved_real_time_factor': f, 'command_wall_s': r['command_wall_s'],
            'tick_us': {k: round(1e6 / (rate * v), 1) for k, v in f.items() if v > 0}}


def one_run(args: argparse.Namespace) -> dict:
    result: dict = {'date': time.strftime('%Y-%m-%d %H:%M')}
    for graph in args.graphs:
        for placement in args.placements:
            for rtf in ([0.0, 1.0] if args.paced else [0.0]):
                ref = reference_loop_s()
                r = run(graph, placement, rtf)
                r['reference_loop_s'] = ref
                result[f'{graph} {placement} rtf={rtf:g}'] = r
                fac = r.get('achieved_real_time_factor', {})
                print(f'{graph:6s} {placement:8s} rtf {rtf:g}: ' + (', '.join(
                    f'{label(k)} x{v:.2f} '
                    f'({r["tick_us"].get(k, 0):.0f} us/tick)' for k, v in fac.items())
                    or r.get('error', '')[-300:]) + f'; {r.get("command_wall_s", 0)} s; '
                    f'reference loop {ref} s',
                    flush=True)
    return result


def markdown(results: dict) -> str:
    """Per graph and run: the achieved factors, in one process, as separate processes and
    paced (each run's figures: open / closed / the seed's law; PID / stiffness)."""
    titles = {'one rtf=0': 'one process', 'separate rtf=0': 'separate processes',
              'one rtf=1': 'one process, paced (1.0)', 'separate rtf=1': 'separate, paced'}
    cols = [c for c in titles if any(f'{g} {c}' in run for run in results['runs']
                                     for g in GRAPHS)]
    lines = ['The achieved real-time factor of each robot\'s experiment, shortened, recorder '
             'included (ESD: open / closed loop / the seed\'s law; urchin: PID / stiffness)',
             '', '| graph | run | ' + ' | '.join(titles[c] for c in cols) + ' | reference loop |',
             '|---|---|' + '---|' * len(cols) + '---|']
    for graph in GRAPHS:
        for i, run in enumerate(results['runs'], 1):
            got = [run.get(f'{graph} {c}') for c in cols]
            if not any(got):
                continue
            cells = [' / '.join(f'{v:.2f}' for v in r['achieved_real_time_factor'].values())
                     if r and 'achieved_real_time_factor' in r else 'failed' for r in got]
            refs = ' / '.join(f'{r["reference_loop_s"]:.2f}' for r in got if r)
            lines.append(f'| {graph} | {i} | ' + ' | '.join(cells) + f' | {refs} s |')
    return '\n'.join(lines) + '\n'


def write_results(out: Path, results: dict, markdown: Callable[[dict], str]) -> None:
    """``out`` (JSON) and its Markdown beside it (``.md``, with the command and date that
    made it: what the docs include)."""
    from nodekit.bags.report import provenance
    out.write_text(json.dumps(results, indent=1) + '\n')
    md = out.with_suffix('.md')
    md.write_text(markdown(results) + '\n' + provenance())
    print(out, md)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--graphs', nargs='+', choices=list(GRAPHS), default=list(GRAPHS))
    ap.add_argument('--placements', nargs='+', choices=list(PLACEMENTS),
                    default=list(PLACEMENTS))
    ap.add_argument('--paced', action='store_true', help='also at --real-time-factor 1')
    ap.add_argument('--runs', type=int, default=1, help='the whole measurement, N times')
    ap.add_argument('--out', type=Path, default=ROOT / 'bench' / 'results' / 'lockstep.json')
    args = ap.parse_args()
    os.environ.setdefault('ROS_DOMAIN_ID', str(os.getpid() % 100 + 120))
    results = {'cores': os.cpu_count(), 'runs': [one_run(args) for _ in range(args.runs)]}
    write_results(args.out, results, markdown)
    return 0


if __name__ == '__main__':
    sys.exit(main())
