"""What the robots' experiment commands share: one recorded run of a graph, and the report's
output (files and the Markdown table on stdout)."""
from __future__ import annotations

import argparse
import difflib
import os
import shutil
import sys
import threading
from pathlib import Path
from typing import Any, Callable, Sequence

import yaml

from .bags.report import Report, emit, emit_report
from .launcher import (Launcher, NodeSpec, compose_all, failure_lines, lockstep_master,
                       recorder)

__all__ = ['add_run_arguments', 'bag_sets', 'emit', 'emit_report', 'mismatch_params',
           'over_seed_runs', 'over_seeds',
           'record_run', 'run_then_report', 'seed_bag_sets', 'set_params', 'with_spread']

_job = threading.local()      # the DDS domain of the run this thread does (--jobs)


def record_run(nodes: Sequence[NodeSpec], bag: Path, namespace: str, regex: str,
               timeout_s: float, label: str, separate_processes: bool = False) -> int:
    """Run ``nodes`` plus a recorder of ``regex`` into ``bag`` (replaced) until the graph
    ends (exit 1 if it has not after ``timeout_s``); only ERROR lines of the nodes are shown,
    and when the run fails, the tracebacks of the nodes that died. The recorder also keeps
    /clock and /diagnostics (how the graph ran: nodekit.bags.report.run_health). In
    lockstep every node, the recorder included, runs in one process (launcher.compose_all)
    unless ``separate_processes`` (the graph's own deployment: a process per node or
    container, over DDS); both give the same result. Returns the exit code."""
    if bag.exists():
        shutil.rmtree(bag)
    print(f'[experiment] {label}: recording into {bag}', flush=True)
    rec = recorder(namespace, str(bag), f'(?:{regex})|^/(clock|diagnostics)$')
    master = lockstep_master(nodes)
    if master is not None:       # on the simulated clock, and waited for before t = 0
        rec.params['use_sim_time'] = True
        waited: list[str] = list(master.params['lockstep_nodes'])   # type: ignore[call-overload]
        rec.params['lockstep_nodes'] = [*waited, master.fqn]
        master.params['lockstep_nodes'] = [*waited, rec.fqn]
    lines: list[str] = []

    def out(line: str) -> None:
        lines.append(line)
        if 'ERROR' in line or 'invalid parameter' in line:
            print(line, flush=True)
    graph = [*nodes, rec]
    if master is not None and not separate_processes:
        graph = compose_all(graph)
    domain = getattr(_job, 'domain', None)
    if domain is not None:          # a run beside others (--jobs): a domain of its own
        for spec in graph:
            for n in (spec, *spec.members):
                n.env['ROS_DOMAIN_ID'] = str(domain)
    code = Launcher(graph, duration_s=timeout_s, duration_is_error=True, out=out).run()
    if code:                  # why: the tracebacks of the nodes that died
        tracebacks = [line for line in failure_lines(lines) if 'ERROR' not in line]
        if tracebacks:
            print('\n'.join(tracebacks), file=sys.stderr, flush=True)
    return code


def set_params(nodes: Sequence[NodeSpec], overrides: Sequence[str]) -> None:
    """Apply ``NODE.PARAM=VALUE`` overrides (VALUE parsed as YAML) to the graph's NodeSpecs:
    how an experiment is rerun with one parameter changed (a sensitivity study)."""
    by_name = _leaves_by_name(nodes)
    for item in overrides:
        key, sep, value = item.partition('=')
        node, dot, param = key.partition('.')
        if not (sep and dot and param) or node not in by_name:
            raise ValueError(f'--set {item!r}: expected NODE.PARAM=VALUE with NODE one of '
                             f'{", ".join(by_name)}')
        by_name[node].params[param] = _checked(item, by_name[node], param,
                                               yaml.safe_load(value))


def _checked(item: str, spec: NodeSpec, param: str, value: Any) -> Any:
    """``value`` for ``param`` of the node ``spec`` runs, checked by its declaration before
    the run (nodekit.params.Param.check, as the node would at start): a name the node does
    not declare is refused here (a node ignores an undeclared override, and the run would go
    ahead without it), an integer given for a double becomes a double (a node refuses the
    integer). Unchecked when the node's class cannot be found."""
    from .container import node_class
    from .node import BASE_PARAMS
    try:
        cls: Any = node_class(spec.module)
        declared = {**BASE_PARAMS, **cls.PARAMS}
    except (ImportError, LookupError):
        return value
    decl = declared.get(param)
    if decl is None:
        if param == 'use_sim_time':                       # rclpy's own
            return value
        near = difflib.get_close_matches(param, declared, n=3)
        raise ValueError(f'--set {item!r}: {spec.name} has no parameter {param!r}'
                         + (f' (did you mean {", ".join(near)}?)' if near else ''))
    if decl.element_type is float:
        def as_float(v: Any) -> Any:
            return float(v) if type(v) is int else v
        value = [as_float(v) for v in value] if decl.is_array and isinstance(value, list) \
            else as_float(value)
    return decl.check(f'{spec.name}.{param}', value)


def _leaves_by_name(nodes: Sequence[NodeSpec]) -> dict[str, NodeSpec]:
    """Every node of the graph (containers' members included) by its name."""
    return {leaf.name: leaf for n in nodes for leaf in n.leaves()}


def mismatch_params(nodes: Sequence[NodeSpec], nominal: dict[str, dict[str, float]],
                    factor: float) -> None:
    """Give the controllers a nominal model off by ``factor`` (``--mismatch``): each
    ``nominal[node][param]`` (the controller's own model value: its default, unless the
    graph set it) times (1 + factor), on the graph's NodeSpecs."""
    if factor <= -1.0:
        raise ValueError(f'--mismatch {factor}: the model would be scaled by '
                         f'{1.0 + factor:g}, it must stay positive (factor > -1)')
    by_name = _leaves_by_name(nodes)
    for node, params in nominal.items():
        for param, default in params.items():
            spec = by_name[node]
            value: Any = spec.params.get(param, default)
            spec.params[param] = float(value) * (1.0 + factor)


def bag_sets(bags: Sequence) -> list[list[Path]]:
    """A report's bags per noise seed: ``[[bag, ...] per seed]``; a flat list of bags (one
    seed, as bag_report passes them) is one set."""
    if bags and isinstance(bags[0], (str, Path)):
        return [[Path(b) for b in bags]]
    return [[Path(b) for b in s] for s in bags]


def over_seed_runs(bags: Sequence, one_seed: Callable[[list[Path]], tuple[dict, Any]],
                   mismatch: float, model: str) -> tuple[dict, Any, str]:
    """A report's data over its noise seeds: ``one_seed(bags of a seed) -> (data, extra)``
    for each seed (bag_sets), the data merged (over_seeds) with ``mismatch`` beside, the
    first seed's extra (what its figures plot), and the title's words for both (``model``:
    what the mismatch changed, e.g. "the controller's model")."""
    per_seed = [one_seed(b) for b in bag_sets(bags)]
    merged = over_seeds([d for d, _ in per_seed])
    merged['mismatch'] = mismatch
    words = f' over {len(per_seed)} noise seeds (mean +- SD)' if len(per_seed) > 1 else ''
    if mismatch:
        words += f', {model} off by {100.0 * mismatch:+.0f} %'
    return merged, per_seed[0][1], words


def seed_bag_sets(bags_dir: Path, labels: Sequence[str], seeds: int) -> list[list[Path]]:
    """The bags of an experiment's runs, ``[[bag per label] per seed]``: each named for its
    label alone with one seed (the bags' names as ever), else ``label_seedN``."""
    return [[bags_dir / (label if seeds == 1 else f'{label}_seed{s}') for label in labels]
            for s in range(seeds)]


def over_seeds(datas: Sequence[dict]) -> dict:
    """One experiment's results over noise seeds: every number the mean over the seeds
    (the key as for one seed) with its sample SD beside it (``key_sd``), recursively through
    dicts and lists of rows (dicts, the same rows in every seed); what is not a number in
    every seed (names, paths, flags) from the first seed; ``seeds`` the count. One seed: its
    data unchanged."""
    if len(datas) == 1:
        return datas[0]
    return {**_merged(datas), 'seeds': len(datas)}


def _merged(datas: Sequence[dict]) -> dict:
    import numpy as np
    out: dict = {}
    for key, first in datas[0].items():
        vals: list[Any] = [d.get(key) for d in datas]
        if all(isinstance(v, dict) for v in vals):
            out[key] = _merged(vals)
        elif (all(isinstance(v, list) and len(v) == len(first) for v in vals)
              and all(isinstance(x, dict) for v in vals for x in v)):
            out[key] = [_merged(items) for items in zip(*vals)]     # rows, in the same order
        elif all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
            out[key] = float(np.mean(vals))
            out[f'{key}_sd'] = float(np.std(vals, ddof=1))
        else:
            out[key] = first
    return out


def with_spread(d: dict, key: str, fmt: str = '.4f', unit: str = '') -> str:
    """``d[key]`` formatted, with ``+- SD`` when ``d`` holds it (over_seeds)."""
    text = f'{d[key]:{fmt}}'
    if f'{key}_sd' in d:
        text += f" +- {d[f'{key}_sd']:{fmt}}"
    return text + unit


def add_run_arguments(ap: argparse.ArgumentParser, overrides: bool = True) -> None:
    """The options every experiment command has: where the bags and results go, the report
    alone, the clock, and (``overrides``) ``--set NODE.PARAM=VALUE``."""
    ap.add_argument('--bags', type=Path, default=Path('bags'))
    ap.add_argument('--out', type=Path, default=Path('results'))
    ap.add_argument('--report-only', action='store_true', help='use the existing bags')
    ap.add_argument('--clock', choices=('lockstep', 'realtime'), default='lockstep',
                    help='lockstep (default): the result does not depend on the machine\'s '
                    'load; realtime: what this machine delivers live')
    ap.add_argument('--real-time-factor', type=float, default=0.0,
                    help='lockstep: 0 (default) as fast as the graph goes, 1 paced')
    ap.add_argument('--jobs', type=int, default=1,
                    help='independent runs side by side, each in its own ROS_DOMAIN_ID '
                    '(the same result as one after the other)')
    ap.add_argument('--separate-processes', action='store_true',
                    help='lockstep: run each node (or container) in its own process over DDS, '
                    'as the real-time graphs deploy (default: the whole graph in one process; '
                    'the same result)')
    ap.add_argument('--seeds', type=int, default=1,
                    help='noise seeds (the mock\'s noise and the units it draws): every '
                    'table entry the mean over the seeds, with its SD')
    ap.add_argument('--mismatch', type=float, default=0.0, metavar='F',
                    help='the controllers\' nominal model off by the factor F (e.g. 0.3: '
                    '+30 %%)')
    if overrides:
        ap.add_argument('--set', nargs='+', default=[], metavar='NODE.PARAM=VALUE',
                        help='change node parameters for this run (e.g. servo_drive.kp=60)')


def run_then_report(runs: dict[str, Callable[[], int]], make: Callable[[], Report],
                    out: str | Path, report_only: bool = False, jobs: int = 1) -> int:
    """An experiment command's end: the recorded runs (``label -> run()``, skipped with
    ``report_only``), one after the other stopping at the first that fails, or ``jobs`` of
    them side by side (each in a DDS domain of its own: ROS_DOMAIN_ID + 1, + 2, ...), then
    the report (emit_report). Returns the exit code."""
    import matplotlib
    matplotlib.use('Agg')
    if not report_only:
        failed = _run_side_by_side(runs, jobs) if jobs > 1 and len(runs) > 1 else next(
            (label for label, run in runs.items() if run() != 0), None)
        if failed is not None:
            print(f"[experiment] the {failed} run failed (its nodes' errors are above): "
                  'run the same command again', file=sys.stderr)
            return 1
    return emit_report(make, out)


def _run_side_by_side(runs: dict[str, Callable[[], int]], jobs: int) -> str | None:
    """The runs in ``jobs`` threads, each run in its own domain; the first label that
    failed (in the runs' order), or None."""
    from concurrent.futures import ThreadPoolExecutor
    base = int(os.environ.get('ROS_DOMAIN_ID', '0') or 0)
    labels = list(runs)

    def one(i: int) -> int:
        _job.domain = (base + 1 + i) % 233
        try:
            return runs[labels[i]]()
        finally:
            _job.domain = None
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        codes = list(pool.map(one, range(len(labels))))
    return next((label for label, code in zip(labels, codes) if code != 0), None)
