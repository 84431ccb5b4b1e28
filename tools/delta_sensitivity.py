#!/usr/bin/env python3
"""The Delta sensitivity table, from the runs of ``make experiment-delta-sensitivity``: one
row per variant in results/delta_sensitivity/<variant>/ (its servo overrides or its model
mismatch, read from the command that wrote it), l (mm) per trajectory.

    python tools/delta_sensitivity.py [--dir results/delta_sensitivity]

Writes <dir>.md (delta_robot/README.md includes it).
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from nodekit.bags.report import provenance  # noqa: E402
from delta_robot.experiment import MODEL_WORDS  # noqa: E402

ORDER = ('defaults', 'no_friction_model', 'lead_20ms', 'no_gravity_ff', 'no_tension_integral',
         'tension_integral_10000', 'model_mismatch_-0.3',
         'model_mismatch_0.3')


def variant(md: str) -> str:
    """What a variant changes, from the command line in its results file."""
    cmd = re.search(r'Written by `([^`]*)`', md)
    line = cmd.group(1) if cmd else ''
    sets = re.findall(r'--set ((?:\S+=\S+ ?)+)', line)
    mismatch = re.search(r'--mismatch (\S+)', line)
    if mismatch:
        return f'{MODEL_WORDS} off by {float(mismatch.group(1)):+.0%} (`--mismatch`)'
    if sets:
        return ' '.join(f'`{s}`' for s in sets[0].split())
    return ('defaults (identified model, Dahl friction compensation, gravity feed-forward, '
            'no lead)')


def table(d: Path) -> str:
    rows, names = [], None
    found = sorted(p.name for p in d.iterdir() if (p / 'delta_tracking.json').is_file())
    for name in sorted(found, key=lambda n: ORDER.index(n) if n in ORDER else len(ORDER)):
        data = json.loads((d / name / 'delta_tracking.json').read_text())
        ls = {t['name']: t['l_mm'] for t in data['trajectories']}
        names = names or list(ls)
        what = variant((d / name / 'delta_tracking.md').read_text())
        rows.append(f'| {what} | ' + ' | '.join(f'{ls[n]:.3f}' for n in names) + ' |')
    if not rows:
        raise SystemExit(f'no runs in {d}: make experiment-delta-sensitivity')
    head = ['The Delta servo\'s variants without load, l (mm) per trajectory (noise seed 0)', '',
            '| variant | ' + ' | '.join(f'l {n} (mm)' for n in names) + ' |',
            '|---|' + '---|' * len(names)]
    return '\n'.join(head + rows) + '\n'


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--dir', type=Path, default=ROOT / 'results' / 'delta_sensitivity')
    args = ap.parse_args()
    out = args.dir.with_suffix('.md')
    out.write_text(table(args.dir) + '\n' + provenance())
    print(out.read_text())
    return 0


if __name__ == '__main__':
    sys.exit(main())
