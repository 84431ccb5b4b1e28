"""bag_report: experiment metrics computed from bags -> JSON, Markdown table, PNG plots.

``bag_report <experiment> <bag> [<bag> ...] [--out results]`` looks the experiment up in
``experiments()`` (name -> ``module:function``, registered by the robot packages), calls
``function(bags)`` which returns a :class:`Report`, and writes ``<out>/<name>.json``,
``<out>/<name>.md`` and one PNG per figure. The robots' experiment commands call the same function.
"""
from __future__ import annotations

import argparse
import datetime
import importlib
import json
import os
import platform
import sys
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from .reader import open_bag

# the experiments by name: nodekit's own demo, and those the robot packages register
# (``lab_robots.experiments`` entry points, setup.py)
GROUP = 'lab_robots.experiments'


def experiments() -> dict[str, str]:
    """Name -> ``module:function`` of every experiment's report."""
    return {'demo_tracking': 'nodekit.demo.experiment:report',
            **{ep.name: ep.value for ep in entry_points(group=GROUP)}}


@dataclass
class Report:
    name: str
    data: dict[str, Any]
    markdown: str
    figures: dict[str, Any] = field(default_factory=dict)   # file stem -> matplotlib Figure


def decoded(bag: str | Path, topics: Iterable[str]) -> dict[str, list[tuple[int, Any]]]:
    """Deserialize the messages of ``topics``: topic -> [(receive time ns, message)]."""
    wanted = set(topics)
    out: dict[str, list[tuple[int, Any]]] = {t: [] for t in wanted}
    with open_bag(bag) as reader:
        conns = [c for c in reader.connections if c.topic in wanted]
        for conn, t, raw in reader.messages(connections=conns):
            out[conn.topic].append((t, reader.deserialize(raw, conn.msgtype)))
    return out


class RunRefused(ValueError):
    """A recorded run that does not measure what the experiment claims (say why, run again)."""


def run_health(bag: str | Path) -> dict[str, Any]:
    """How the graph ran while it was recorded, from the last /diagnostics of each node:
    every loop's achieved rate, ticks, late ticks (missed samples or periods) and overruns;
    the clock master's lockstep state (achieved real-time factor); latencies. Empty if the
    bag holds no /diagnostics."""
    last: dict[str, dict[str, str]] = {}
    for _, msg in decoded(bag, ['/diagnostics'])['/diagnostics']:
        for st in msg.status:
            last[st.name] = {kv.key: kv.value for kv in st.values} | {'_message': st.message}
    out: dict[str, Any] = {'loops': {}, 'lockstep': None, 'latency_ms': {}}
    for name, vals in sorted(last.items()):
        node, _, what = name.partition(': ')
        if what.startswith('loop ') and 'ticks' in vals:
            out['loops'][f'{node} {what[5:]}'] = {
                'rate_hz': float(vals['rate_hz']), 'ticks': int(vals['ticks']),
                'late_ticks': int(vals['late_ticks']), 'overruns': int(vals['overruns'])}
        elif what == 'lockstep':
            out['lockstep'] = {'node': node, 'sim_time_s': float(vals['sim_time_s']),
                               'real_time_factor': float(vals['real_time_factor']),
                               'achieved_real_time_factor':
                                   float(vals['achieved_real_time_factor'])}
            for k in ('messages_per_tick', 'deliveries_per_tick'):   # composed only
                if k in vals:
                    out['lockstep'][k] = float(vals[k])
        elif what == 'traffic':
            for k, v in vals.items():
                if k.endswith('_p99_ms') or k.endswith('_p50_ms'):
                    out['latency_ms'][f'{node} {k[:-3]}'] = float(v)
    return out


def check_health(health: dict[str, Any], loops: Iterable[str], limit: float = 0.01) -> None:
    """Refuse a run whose named drive loops (substrings of the loop names) missed more than
    ``limit`` of their ticks: a starved run is reported as starved, not as the robot's
    accuracy. A lockstep run cannot miss a tick (the hardware waits for its answers)."""
    if health.get('lockstep'):
        return
    for name, st in health.get('loops', {}).items():
        if any(w in name for w in loops) and st['ticks'] and \
                (st['late_ticks'] + st['overruns']) > limit * st['ticks']:
            raise RunRefused(
                f'the machine starved the graph: loop {name} missed {st["late_ticks"]} and '
                f'overran {st["overruns"]} of {st["ticks"]} ticks (more than '
                f'{100 * limit:g} %); the result would be the machine\'s, not the robot\'s')


def error_stats(err: np.ndarray) -> dict[str, float]:
    """Mean absolute, maximum absolute and standard deviation of an error series."""
    a = np.abs(np.asarray(err, dtype=float))
    return {'mean_abs': float(a.mean()), 'max': float(a.max()), 'sd': float(np.std(err))}


def markdown_table(header: list[str], rows: list[list[Any]]) -> str:
    def cell(v: Any) -> str:
        return f'{v:.4g}' if isinstance(v, float) else str(v)
    lines = ['| ' + ' | '.join(header) + ' |', '|' + '---|' * len(header)]
    lines += ['| ' + ' | '.join(cell(v) for v in r) + ' |' for r in rows]
    return '\n'.join(lines) + '\n'


def invocation(argv: list[str] | None = None) -> str:
    """The command line that is running, as a user types it (``python -m pkg.mod`` for a
    module of a package, ``python tools/x.py`` for a script)."""
    argv = list(sys.argv if argv is None else argv)
    path = Path(argv[0]).resolve()
    try:
        rel = path.relative_to(Path.cwd())
    except ValueError:
        rel = path
    if path.suffix == '.py' and (path.parent / '__init__.py').exists():
        mod = '.'.join(rel.with_suffix('').parts)
        return ' '.join(['python', '-m', mod, *argv[1:]])
    return ' '.join(['python', str(rel), *argv[1:]])


def provenance() -> str:
    """What made a results file: the command, the date, the machine."""
    return (f'Written by `{invocation()}` on {datetime.date.today().isoformat()}, '
            f'{os.cpu_count()} CPUs ({platform.machine()}).\n')


def write(report: Report, out: str | Path) -> list[Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / f'{report.name}.json', out / f'{report.name}.md']
    paths[0].write_text(json.dumps(report.data, indent=2) + '\n')
    paths[1].write_text(report.markdown.rstrip('\n') + '\n\n' + provenance())
    for stem, fig in report.figures.items():
        p = out / f'{stem}.png'
        fig.savefig(p, dpi=110, bbox_inches='tight')
        paths.append(p)
    return paths


def emit(report: Report, out: str | Path) -> None:
    """Write the report's files into ``out``, name them and print its Markdown table."""
    for p in write(report, out):
        print(f'wrote {p}')
    print(report.markdown)


def emit_report(make: Callable[[], Report], out: str | Path, prefix: str = '[experiment]',
                refusals: tuple[type[Exception], ...] = (RunRefused, FileNotFoundError)
                ) -> int:
    """Build a report and write it (``emit``); a refused run (or missing bags) is one line on
    stderr and exit code 1, not a traceback. Returns the exit code."""
    try:
        rep = make()
    except refusals as err:
        print(f'{prefix} {err}; run the same command again', file=sys.stderr)
        return 1
    emit(rep, out)
    return 0


def experiment(name: str) -> Callable[..., Report]:
    known = experiments()
    if name not in known:
        raise KeyError(f'unknown experiment {name!r}; known: {", ".join(sorted(known))}')
    module, func = known[name].split(':')
    return getattr(importlib.import_module(module), func)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('experiment', help=f'one of {", ".join(sorted(experiments()))}')
    parser.add_argument('bags', nargs='+', type=Path)
    parser.add_argument('--out', type=Path, default=Path('results'))
    args = parser.parse_args(argv)
    import matplotlib
    matplotlib.use('Agg')
    return emit_report(lambda: experiment(args.experiment)(args.bags), args.out, 'bag_report:',
                       (KeyError, FileNotFoundError, ValueError))   # RunRefused included


if __name__ == '__main__':
    sys.exit(main())
