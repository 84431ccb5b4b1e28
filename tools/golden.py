#!/usr/bin/env python3
"""Golden runs: short lockstep runs of every robot, recorded, to compare before and after a
change that should not change what the robots do (a refactor).

    python tools/golden.py record DIR          # the runs into DIR/<run>/ (bags)
    python tools/golden.py compare BEFORE AFTER

The runs: the ESD circle in open and closed loop (mock_arm, servo_drive,
feedback_controller), a Delta trajectory (mock_delta and the drive chain), the urchin
walking under PID control (mock_urchin, controller), each composed in one process as the
experiments run them. ``compare`` holds every recorded topic of each run equal, byte for
byte, at every stamp both recordings hold (nodekit.bags.compare) and exits 1 otherwise.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Callable

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # run as a script from anywhere
from nodekit.bags.compare import compare  # noqa: E402


def _runs() -> dict[str, Callable[[Path], int]]:
    from delta_robot import experiment as delta
    from esd_robot import experiment as esd
    from urchin_robot import experiment as urchin
    return {
        'esd_open_loop': lambda bag: esd.run_mode('open_loop', bag, 0.3),
        'esd_closed_loop': lambda bag: esd.run_mode('closed_loop', bag, 0.3),
        'delta_tracking': lambda bag: delta.run(
            bag, ['--mode', 'tracking', '--periods', '0.5', '--trajectories', '1d_x_alpha'],
            20.0),
        'urchin_pid': lambda bag: urchin.run('pid', bag, 3.0, 0.02),
    }


def record(out: Path) -> int:
    codes = {name: run(out / name) for name, run in _runs().items()}
    failed = [n for n, c in codes.items() if c]
    if failed:
        print(f'[golden] failed: {", ".join(failed)}', file=sys.stderr)
    return 1 if failed else 0


def compare_all(before: Path, after: Path) -> int:
    ok = True
    for name in _runs():
        result = compare(before / name, after / name)
        for c in result.values():
            if not c.same:
                ok = False
                what = (f'{len(c.differing)} of {c.common} differ, first at {c.differing[0]} ns'
                        if c.differing else 'in one recording only')
                print(f'[golden] {name} {c.topic}: {what}')
        common = sum(c.common for c in result.values())
        print(f'[golden] {name}: {len(result)} topics, {common} messages compared')
    print('[golden] the same at every stamp' if ok else '[golden] DIFFERENT')
    return 0 if ok else 1


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest='cmd', required=True)
    sub.add_parser('record').add_argument('dir', type=Path)
    c = sub.add_parser('compare')
    c.add_argument('before', type=Path)
    c.add_argument('after', type=Path)
    args = ap.parse_args(argv)
    return record(args.dir) if args.cmd == 'record' else compare_all(args.before, args.after)


if __name__ == '__main__':
    sys.exit(main())
