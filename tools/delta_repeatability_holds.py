"""Per-hold look at a Delta repeatability bag: the holds whose error exceeds a threshold,
the FK samples in each hold's measuring second, and the FK's recorded rate per minute (how
starved the graph was when an outlier happened).

    python tools/delta_repeatability_holds.py bags/delta_repeatability_0kg [--over-mm 1.0]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from delta_robot.experiment import holds, series  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('bag', type=Path)
    ap.add_argument('--over-mm', type=float, default=1.0)
    a = ap.parse_args(argv)
    t, pm, _, segs = series(a.bag)
    start = t[0]
    by_point: dict[str, list[tuple[float, float, int]]] = {}
    for name, t0, err, n in holds(t, pm, segs):          # the holds the report averages
        by_point.setdefault(name, []).append((t0 - start, float(np.abs(err[:3]).max()), n))
    for name, rows in sorted(by_point.items()):
        r = np.array(rows)
        out = r[r[:, 1] > a.over_mm]
        rest = r[r[:, 1] <= a.over_mm]
        print(f'{name}: {len(r)} holds, FK samples per measuring second median '
              f'{np.median(r[:, 2]):.0f}; over {a.over_mm:g} mm: '
              + (', '.join(f'{ts:.0f} s {e:.2f} mm ({n:.0f} samples)' for ts, e, n in out)
                 or 'none')
              + (f'; the others at most {rest[:, 1].max():.3f} mm' if len(rest) else ''))
    per_min, _ = np.histogram(t - start, bins=np.arange(0.0, t[-1] - start + 60.0, 60.0))
    print('measured_cp rate per minute (Hz):', ' '.join(str(int(v / 60)) for v in per_min))
    return 0


if __name__ == '__main__':
    sys.exit(main())
