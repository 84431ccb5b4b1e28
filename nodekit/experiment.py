"""What the robots' experiment commands share: one recorded run of a graph, and the report's
output (files and the Markdown table on stdout)."""
from __future__ import annotations

import shutil
import sys
from pathlib import Path
from typing import Sequence

import yaml

from .bags.report import emit
from .launcher import Launcher, NodeSpec, failure_lines, recorder

__all__ = ['emit', 'record_run', 'set_params']      # emit: the report's output, re-exported


def record_run(nodes: Sequence[NodeSpec], bag: Path, namespace: str, regex: str,
               timeout_s: float, label: str) -> int:
    """Run ``nodes`` plus a recorder of ``regex`` into ``bag`` (replaced) until the graph
    ends (exit 1 if it has not after ``timeout_s``); only ERROR lines of the nodes are shown,
    and when the run fails, the tracebacks of the nodes that died. The recorder also keeps
    /clock and /diagnostics (how the graph ran: nodekit.bags.report.run_health). Returns
    the exit code."""
    if bag.exists():
        shutil.rmtree(bag)
    print(f'[experiment] {label}: recording into {bag}', flush=True)
    rec = recorder(namespace, str(bag), f'(?:{regex})|^/(clock|diagnostics)$')
    masters = [n for n in nodes if n.clock_master and n.params.get('clock') == 'lockstep']
    if masters:                  # on the simulated clock, and waited for before t = 0
        rec.params['use_sim_time'] = True
        rec.params['lockstep_nodes'] = [*masters[0].params['lockstep_nodes'], masters[0].fqn]
        masters[0].params['lockstep_nodes'] = [*masters[0].params['lockstep_nodes'], rec.fqn]
    lines: list[str] = []

    def out(line: str) -> None:
        lines.append(line)
        if 'ERROR' in line or 'invalid parameter' in line:
            print(line, flush=True)
    code = Launcher([*nodes, rec], duration_s=timeout_s, duration_is_error=True,
                    out=out).run()
    if code:                  # why: the tracebacks of the nodes that died
        tracebacks = [line for line in failure_lines(lines) if 'ERROR' not in line]
        if tracebacks:
            print('\n'.join(tracebacks), file=sys.stderr, flush=True)
    return code


def set_params(nodes: Sequence[NodeSpec], overrides: Sequence[str]) -> None:
    """Apply ``NODE.PARAM=VALUE`` overrides (VALUE parsed as YAML) to the graph's NodeSpecs:
    how an experiment is rerun with one parameter changed (a sensitivity study)."""
    by_name = {leaf.name: leaf for n in nodes for leaf in n.leaves()}
    for item in overrides:
        key, sep, value = item.partition('=')
        node, dot, param = key.partition('.')
        if not (sep and dot and param) or node not in by_name:
            raise ValueError(f'--set {item!r}: expected NODE.PARAM=VALUE with NODE one of '
                             f'{", ".join(by_name)}')
        by_name[node].params[param] = yaml.safe_load(value)
