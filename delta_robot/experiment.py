"""The seed's experiments (section 4) through the Delta node graph.

    python -m delta_robot.experiment tracking [--trajectories ...] [--loads 0 1.1]
    python -m delta_robot.experiment repeatability [--cycles 117]

Each run launches the whole graph with the trajectory program, records setpoint_cp,
measured_cp (the online FK of the measured encoder angles) and trajectory/segment, and the
report is computed from the bags: the error of every measured pose against the prescribed
pose at the same stamp.
- tracking (Tables 2-4): per trajectory and load, the mean absolute errors e_x..e_gamma
  (eq. 22) over the trajectory's periods and l = sqrt(e_x^2 + e_y^2 + e_z^2) (eq. 23);
- repeatability (Tables 5-6): per hold the mean pose over seconds 4-5, its error against the
  point; per point and coordinate the mean absolute error, maximum and SD over the cycles.
Writes results/delta_tracking.{json,md,png} or results/delta_repeatability.{json,md,png}.
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from delta_robot import trajectories as tj
from delta_robot.launch.delta import NS, graph, parser as launch_parser
from delta_robot.parameters import POSE_NAMES
from delta_robot.pose import pose_from_msg
from nodekit.bags.report import (Report, RunRefused, check_health, decoded, markdown_table,
                                 run_health)
from delta_robot.controller import NOMINAL_MUSCLE, ServoParams
from nodekit.experiment import (add_run_arguments, mismatch_params, over_seed_runs, record_run,
                                run_then_report, seed_bag_sets, set_params, with_spread)
from nodekit.stamps import stamp_to_s

SETPOINT, MEASURED, SEGMENT = f'{NS}/setpoint_cp', f'{NS}/measured_cp', f'{NS}/trajectory/segment'
STATE = f'{NS}/servo_drive/operating_state'
RECORD_REGEX = (rf'^({NS}/(setpoint_cp|measured_cp|trajectory/segment|\w+/operating_state|markers)'
                r'|/tf|/tf_static)$')        # the shape too: Foxglove shows the robot
COORDS = POSE_NAMES


# the servo's own model (--mismatch scales it): the static muscle model's coefficients, the
# braid friction it compensates (delta_robot.controller.NOMINAL_MUSCLE), the platform's mass
NOMINAL_MODEL = {'servo_drive': {**{f'model_{k}': getattr(NOMINAL_MUSCLE, k)
                                    for k in ('c0', 'c1', 'c2', 'friction_n',
                                              'friction_per_bar')},
                                 'platform_mass_kg': ServoParams.platform_mass_kg}}


MODEL_WORDS = "the servo's model (muscles, platform mass)"


def run(bag: Path, launch_args: list[str], timeout_s: float, overrides: Sequence[str] = (),
        separate_processes: bool = False, mismatch: float = 0.0) -> int:
    """One recorded run; ``timeout_s`` of the program's time (the wall-clock limit allows a
    lockstep run four times slower than real time)."""
    nodes = graph(launch_parser().parse_args(launch_args + ['--until-done']))
    timeout_s = 60.0 + 4.0 * timeout_s
    set_params(nodes, overrides)
    mismatch_params(nodes, NOMINAL_MODEL, mismatch)
    return record_run(nodes, bag, NS, RECORD_REGEX, timeout_s,
                      ' '.join([*launch_args, *(f'--set {o}' for o in overrides)]),
                      separate_processes)


def series(bag: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[tuple[float, str]]]:
    """(t, measured p, prescribed p at t, segments [(start stamp, name)]) of a bag, up to the
    servo drive's first FAULT if there was one."""
    s = decoded(bag, [SETPOINT, MEASURED, SEGMENT, STATE])
    for topic in (SETPOINT, MEASURED, SEGMENT):
        if not s[topic]:
            raise RunRefused(f'{bag}: no {topic} messages')
    sp = sorted((stamp_to_s(m.header.stamp), pose_from_msg(m)) for _, m in s[SETPOINT])
    ts = np.array([t for t, _ in sp])
    ps = np.array([p for _, p in sp])
    meas = sorted((stamp_to_s(m.header.stamp), pose_from_msg(m)) for _, m in s[MEASURED])
    tm = np.array([t for t, _ in meas])
    pm = np.array([p for _, p in meas])
    # nothing after the servo drive's first FAULT counts (its drives are relaxed then)
    faults = [stamp_to_s(m.header.stamp) for _, m in s[STATE] if m.state == 'FAULT']
    t_end = min([ts[-1]] + faults)
    inside = (tm >= ts[0]) & (tm <= t_end)
    tm, pm = tm[inside], pm[inside]
    pd = np.column_stack([np.interp(tm, ts, ps[:, k]) for k in range(6)])
    segs = sorted((stamp_to_s(m.header.stamp), m.string) for _, m in s[SEGMENT])
    return tm, pm, pd, segs


def segment_windows(segs: list[tuple[float, str]]) -> list[tuple[str, float, float]]:
    return [(name, t0, segs[i + 1][0] if i + 1 < len(segs) else np.inf)
            for i, (t0, name) in enumerate(segs)]


def load_of(bag: Path) -> float:
    """The payload a run's bag is named for (``..._1.1kg`` or ``..._1.1kg_seed2``), kg."""
    m = re.search(r'_(\d+(?:\.\d+)?)kg(?:_seed\d+)?$', bag.name)
    return float(m.group(1)) if m else 0.0


DRIVE_LOOPS = ('/delta/servo_drive control', '/delta/mock_delta hardware',
               '/delta/encoder_driver frames')


def bag_health(bags: list[Path]) -> dict[str, dict]:
    """How each run went (nodekit.bags.report.run_health); refuses a starved real-time run."""
    out = {}
    for bag in bags:
        h = run_health(bag)
        check_health(h, DRIVE_LOOPS)
        out[str(bag)] = h | {'clock': 'lockstep' if h['lockstep'] else 'realtime'}
    return out


def tracking_data(bags: list[Path]) -> tuple[dict, list]:
    """One seed's tracking table ({'trajectories': rows, 'runs': health}) and its plots."""
    data, plots = [], []
    runs = bag_health([Path(b) for b in bags])
    for bag in bags:
        bag = Path(bag)
        load = load_of(bag)
        t, pm, pd, segs = series(bag)
        for name, t0, t1 in segment_windows(segs):
            if name not in tj.TRAJECTORIES:
                continue
            sel = (t >= t0) & (t < t1)
            tr = tj.TRAJECTORIES[name]
            seed_l = tr.seed_l_mm[1 if load > 0 else 0]
            if sel.sum() < 0.5 * (t1 - t0) * 100:
                # the FK stopped publishing (a FAULT relaxed the drives): no result, said so
                data.append({'name': name, 'dims': tr.dims, 'load_kg': load, 'text': tr.text,
                             'failed': f'{int(sel.sum())} measured poses', 'bag': str(bag)})
                continue
            e = np.abs(pm[sel] - pd[sel]).mean(axis=0)                  # eq. 22
            l_mm = float(np.linalg.norm(e[:3]))                         # eq. 23
            data.append({'name': name, 'dims': tr.dims, 'load_kg': load, 'text': tr.text,
                         'e_mm': dict(zip(COORDS[:3], map(float, e[:3]))),
                         'e_rad': dict(zip(COORDS[3:], map(float, e[3:]))),
                         'l_mm': l_mm, 'max_abs_mm': float(np.abs(pm[sel] - pd[sel])[:, :3].max()),
                         'samples': int(sel.sum()), 'seed_l_mm': seed_l, 'bag': str(bag)})
            plots.append((name, load, t[sel] - t0, pm[sel], pd[sel]))
    return {'trajectories': data, 'runs': runs}, plots


def tracking_report(bag_sets: list[list[Path]], mismatch: float = 0.0) -> Report:
    """Tables 2-4 from each noise seed's bags (one per load): each entry the mean over the
    seeds, l with its SD beside it when there are several."""
    merged, plots, words = over_seed_runs(bag_sets, tracking_data, mismatch, MODEL_WORDS)
    rows = []
    for d in merged['trajectories']:
        if 'failed' in d:
            rows.append([d['name'], f"{d['load_kg']:g}", *['-'] * 7, d.get('seed_l_mm', '-')])
            continue
        e = [d['e_mm'][c] for c in COORDS[:3]] + [d['e_rad'][c] for c in COORDS[3:]]
        rows.append([d['name'], f"{d['load_kg']:g}", *[f'{v:.3f}' for v in e],
                     with_spread(d, 'l_mm', '.3f'), d['seed_l_mm']])
    md = ('Tracking (Tables 2-4): mean absolute errors (eq. 22), l (eq. 23), from the online '
          f'FK of the measured encoder angles{words}\n\n'
          + markdown_table(['trajectory', 'load kg', 'e_x mm', 'e_y mm', 'e_z mm', 'e_alpha rad',
                            'e_beta rad', 'e_gamma rad', 'l mm', 'seed l mm'], rows))
    merged['within_half_of_seed'] = near = {}
    for load in sorted({d['load_kg'] for d in merged['trajectories']}):
        ds = [d for d in merged['trajectories'] if d['load_kg'] == load]
        near[f'{load:g}'] = sum(1 for d in ds if 'l_mm' in d
                                and 0.5 <= d['l_mm'] / d['seed_l_mm'] <= 1.5)
        md += f"\nl within +-50 % of the seed's: {near[f'{load:g}']} of {len(ds)} at {load:g} kg."
    md += '\n'
    import matplotlib.pyplot as plt
    names = sorted({p[0] for p in plots}, key=list(tj.TRAJECTORIES).index)
    # every run faulted: a figure that says so rather than none
    fig, axes = plt.subplots(max(len(names), 1), 2, figsize=(12, 2.6 * max(len(names), 1)),
                             squeeze=False)
    if not names:
        axes[0, 0].set_title('no trajectory measured (see the table)')
    for r, name in enumerate(names):
        for name_, load, tt, pm_, pd_ in plots:
            if name_ != name:
                continue
            varied = int(np.argmax(np.ptp(pd_, axis=0)[:3] + 1e3 * np.ptp(pd_, axis=0)[3:]))
            axes[r, 0].plot(tt, pd_[:, varied], 'k-', lw=0.8)
            axes[r, 0].plot(tt, pm_[:, varied], lw=0.8, label=f'{load:g} kg')
            axes[r, 0].set_ylabel(f'{name}\n{COORDS[varied]}', fontsize=8)
            axes[r, 1].plot(tt, np.linalg.norm(pm_[:, :3] - pd_[:, :3], axis=1), lw=0.8,
                            label=f'{load:g} kg')
            axes[r, 1].set_ylabel('|position error| mm', fontsize=8)
        axes[r, 0].legend(fontsize=7, loc='upper right')
    axes[-1, 0].set_xlabel('t [s] (black: prescribed)')
    axes[-1, 1].set_xlabel('t [s]')
    fig.tight_layout()
    return Report('delta_tracking', merged, md, {'delta_tracking': fig})


def holds(t: np.ndarray, pm: np.ndarray, segs: list[tuple[float, str]]
          ) -> list[tuple[str, float, np.ndarray, int]]:
    """Every complete hold at a repeatability point: (point, start stamp, error of the mean
    measured pose over seconds 4-5 of the hold against the point, samples in that second)."""
    out = []
    for name, t0, t1 in segment_windows(segs):
        if name not in tj.POINTS or not np.isfinite(t1):
            continue
        sel = (t >= t0 + 4.0) & (t < t0 + 5.0)          # the mean of seconds 4-5 of the hold
        n = int(sel.sum())
        if n >= 10:
            out.append((name, t0, pm[sel].mean(axis=0) - tj.POINTS[name], n))
    return out


def repeatability_data(bags: list[Path]) -> tuple[dict, dict]:
    """One seed's repeatability table and the errors per (point, load)."""
    points: dict[tuple[str, float], list[np.ndarray]] = {}
    cycles = 0
    for bag in bags:
        bag = Path(bag)
        load = load_of(bag)
        t, pm, _, segs = series(bag)
        for name, _, err, _ in holds(t, pm, segs):
            points.setdefault((name, load), []).append(err)
        cycles = max([cycles] + [len(v) for v in points.values()])
    if not points:
        raise RunRefused('no complete hold in the bags')
    data = []
    for (name, load), errs in sorted(points.items()):
        e = np.array(errs)
        coords = {c: {'mean_abs': float(np.abs(e[:, k]).mean()),
                      'max': float(np.abs(e[:, k]).max()), 'sd': float(e[:, k].std())}
                  for k, c in enumerate(COORDS)}
        data.append({'name': name, 'load_kg': load, 'cycles': len(errs), 'coords': coords})
    return ({'cycles': cycles, 'points': data, 'runs': bag_health([Path(b) for b in bags])},
            points)


def repeatability_report(bag_sets: list[list[Path]], mismatch: float = 0.0) -> Report:
    """Tables 5-6 from each noise seed's bags: each entry the mean over the seeds, with its
    SD beside it when there are several."""
    merged, points, words = over_seed_runs(bag_sets, repeatability_data, mismatch, MODEL_WORDS)
    rows = []
    for d in merged['points']:
        for stat in ('mean_abs', 'max', 'sd'):
            seed = tj.SEED_REPEATABILITY.get(d['name'], {}).get(stat)
            rows.append([d['name'], f"{d['load_kg']:g}", stat,
                         *[with_spread(d['coords'][c], stat, '.3f') for c in COORDS],
                         ' / '.join(f'{v:.3f}' for v in seed) if seed else '-'])
    md = (f'Repeatability (Tables 5-6): error of the mean pose over seconds 4-5 of each hold, '
          f"{int(merged['cycles'])} cycles (mm, rad){words}\n\n"
          + markdown_table(['point', 'load kg', 'stat', *COORDS, 'seed'], rows))
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    for (name, load), errs in sorted(points.items()):
        e = np.array(errs)
        axes[0].plot(np.linalg.norm(e[:, :3], axis=1), '.-', label=f'{name} {load:g} kg')
        axes[1].plot(np.linalg.norm(e[:, 3:], axis=1), '.-', label=f'{name} {load:g} kg')
    axes[0].set_ylabel('|position error| mm'), axes[1].set_ylabel('|orientation error| rad')
    for ax in axes:
        ax.set_xlabel('cycle'), ax.legend(fontsize=7)
    fig.tight_layout()
    return Report('delta_repeatability', merged, md, {'delta_repeatability': fig})


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('experiment', choices=('tracking', 'repeatability'))
    ap.add_argument('--trajectories', nargs='+', default=list(tj.TRAJECTORIES))
    ap.add_argument('--periods', type=float, default=2.0)
    ap.add_argument('--loads', nargs='+', type=float, default=[0.0, 1.1])
    ap.add_argument('--cycles', type=int, default=117)
    add_run_arguments(ap)
    args = ap.parse_args(argv)
    bag_sets = seed_bag_sets(args.bags, [f'delta_{args.experiment}_{load:g}kg'
                                         for load in args.loads], args.seeds)

    def run_load(load: float, bag: Path, seed: int) -> int:
        clock = ['--clock', args.clock, '--real-time-factor', str(args.real_time_factor)]
        if args.experiment == 'tracking':
            launch = [*clock, '--mode', 'tracking', '--payload', str(load), '--periods',
                      str(args.periods), '--trajectories', *args.trajectories]
            timeout = 30.0 + len(args.trajectories) * (5.0 + args.periods * 2 * np.pi + 1.0)
        else:
            launch = [*clock, '--mode', 'repeatability', '--payload', str(load), '--cycles',
                      str(args.cycles)]
            timeout = 30.0 + args.cycles * 50.0 + 10.0
        return run(bag, launch, timeout, [f'mock_delta.seed={seed}', *args.set],
                   args.separate_processes, args.mismatch)
    runs = {bag.name: (lambda load=load, bag=bag, s=s: run_load(load, bag, s))
            for s, bags in enumerate(bag_sets) for load, bag in zip(args.loads, bags)}
    make = tracking_report if args.experiment == 'tracking' else repeatability_report
    return run_then_report(runs, lambda: make(bag_sets, args.mismatch), args.out,
                           args.report_only, args.jobs)


if __name__ == '__main__':
    sys.exit(main())
