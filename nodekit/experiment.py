"""What the robots' experiment commands share: one recorded run of a graph, and the report's
output (files and the Markdown table on stdout)."""
from __future__ import annotations

import shutil
from pathlib import Path
from typing import Sequence

from .bags.report import Report, write
from .launcher import Launcher, NodeSpec, recorder


def record_run(nodes: Sequence[NodeSpec], bag: Path, namespace: str, regex: str,
               timeout_s: float, label: str) -> int:
    """Run ``nodes`` plus a recorder of ``regex`` into ``bag`` (replaced) until the graph
    ends or ``timeout_s``; only ERROR lines of the nodes are shown. Returns the exit code."""
    if bag.exists():
        shutil.rmtree(bag)
    print(f'[experiment] {label}: recording into {bag}', flush=True)
    return Launcher([*nodes, recorder(namespace, str(bag), regex)], duration_s=timeout_s,
                    out=lambda line: print(line, flush=True) if 'ERROR' in line else None).run()


def emit(report: Report, out: Path) -> None:
    for p in write(report, out):
        print(f'wrote {p}')
    print(report.markdown)
