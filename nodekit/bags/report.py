"""bag_report: experiment metrics computed from bags -> JSON, Markdown table, PNG plots.

``bag_report <experiment> <bag> [<bag> ...] [--out results]`` looks the experiment up in
EXPERIMENTS (name -> ``module:function``), calls ``function(bags)`` which returns a
:class:`Report`, and writes ``<out>/<name>.json``, ``<out>/<name>.md`` and one PNG per
figure. The robots' experiment commands call the same function.
"""
from __future__ import annotations

import argparse
import importlib
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from .reader import open_bag

EXPERIMENTS = {
    'demo_tracking': 'nodekit.demo.experiment:report',
    'esd_circle': 'esd_robot.experiment:report',
    'delta_tracking': 'delta_robot.experiment:tracking_report',
    'delta_repeatability': 'delta_robot.experiment:repeatability_report',
    'urchin_tracking': 'urchin_robot.experiment:report',
}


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


def write(report: Report, out: str | Path) -> list[Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / f'{report.name}.json', out / f'{report.name}.md']
    paths[0].write_text(json.dumps(report.data, indent=2) + '\n')
    paths[1].write_text(report.markdown)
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


def experiment(name: str) -> Callable[..., Report]:
    if name not in EXPERIMENTS:
        raise KeyError(f'unknown experiment {name!r}; known: {", ".join(sorted(EXPERIMENTS))}')
    module, func = EXPERIMENTS[name].split(':')
    return getattr(importlib.import_module(module), func)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('experiment', help=f'one of {", ".join(sorted(EXPERIMENTS))}')
    parser.add_argument('bags', nargs='+', type=Path)
    parser.add_argument('--out', type=Path, default=Path('results'))
    args = parser.parse_args(argv)
    import matplotlib
    matplotlib.use('Agg')
    try:
        report = experiment(args.experiment)(args.bags)
    except (KeyError, FileNotFoundError, ValueError) as err:
        print(f'bag_report: {err}', file=sys.stderr)
        return 1
    emit(report, args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
