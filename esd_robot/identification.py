"""Identification of the mock arm's tendon-sheath transmission to the seed's open loop (Table 1).

``python -m esd_robot.identification [--seeds N] [--out results]`` simulates the circle
experiment's open-loop run on the mock's own plant core (esd_robot.plant: motors,
tendon-sheath, continuum; the optical tracker's noise and rate), without the graph: the
lifter commanded u = d theta_d (the open-loop law) along the scripted circle, the error
|theta_d - theta_m| at every tracker frame of the experiment's window. It fits the
transmission's free parameters (the stretch compliance, the median and spread of the static
friction's excess) on a grid, each point the mean over noise seeds (each seed its own units,
as mock_arm draws them) of (mean, max, SD), against the seed's open loop (0.0785 / 0.482 /
0.0204 rad), and writes the fit and the grid to
results/esd_tendon_fit.{json,md}. The fitted values are the mock's defaults
(TendonSheathParams); the graph's experiment (``make experiment-esd``) is the check.
"""
from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import sys
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from esd_robot import kinematics as kin
from esd_robot import tracker as trk
from esd_robot.actuation import Transmission
from console.script import ScriptConfig, theta_path
from esd_robot.devices.optical_tracker import OpticalTracker, TrackerParams
from esd_robot.devices.tendon_sheath import TendonSheathParams
from esd_robot.plant import ArmModel, ArmParams, arm_unit

SEED_OPEN_LOOP = (0.0785, 0.482, 0.0204)          # Table 1: mean, max, SD (rad)
FREE = ('compliance_mm_per_n', 'stick_excess', 'stick_spread', 'stick_excess_max')
BUS_HZ, SUBSTEPS = 200.0, 5
HOME_INSERTION_MM = 20.0


def open_loop_errors(tendon: TendonSheathParams, seed: int, cfg: ScriptConfig = ScriptConfig(),
                     tracker: TrackerParams = TrackerParams()) -> np.ndarray:
    """|theta_d - theta_m| (rad) at the tracker frames of the experiment's window: from 0.5 s
    after the setpoint reached the circle to the end of the circle."""
    # the lifter as mock_arm builds it for this seed: its unit drawn first, its streams
    p = arm_unit(ArmParams(tendon=(tendon, tendon)), np.random.default_rng([seed, 1]))
    arm = ArmModel('lifter', p, np.random.default_rng([seed, 2, 0]))
    tr: Transmission = p.transmission
    track = OpticalTracker(tracker, seed=seed)
    layout = trk.marker_layout(8.0)
    arm.motors.phi[0] = tr.motor_from_insertion(HOME_INSERTION_MM)
    dt = 1.0 / (BUS_HZ * SUBSTEPS)
    t_on = cfg.start_s + cfg.ramp_s + 0.5
    t_end = cfg.start_s + cfg.ramp_s + cfg.cycles * cfg.period_s
    phi = arm.motors.phi.copy()
    omega = np.zeros_like(phi)
    errors, frames = [], {}
    n = int(round((t_end + 0.1) * BUS_HZ))
    for k in range(n):
        t = k / BUS_HZ
        theta_d = theta_path(cfg, t)
        nxt = theta_path(cfg, t + 1.0 / BUS_HZ)
        u, u_dot = p.geometry.d_mm * theta_d, p.geometry.d_mm * (nxt - theta_d) * BUS_HZ
        phi[1:3] = [tr.motor_from_pair(x) for x in u]
        omega[1:3] = [tr.motor_from_pair(x) for x in u_dot]
        for _ in range(SUBSTEPS):
            arm.step(dt, phi, omega, True)
        if track.capture_due(t):
            rot, p_tip = arm.tip_pose()
            track.capture(t, trk.markers_world(rot, p_tip, layout))
            frames[t] = theta_d
        for tc, markers in track.delivered(t):
            fit = trk.fit_pose(markers, layout)
            if fit is None or not t_on <= tc <= t_end:
                continue
            theta_m = kin.theta_from_pointing(Rotation.from_quat(fit[0]).apply([0.0, 0.0, 1.0]))
            errors.append(float(np.linalg.norm(frames[tc] - theta_m)))
    return np.array(errors)


def statistics(tendon: TendonSheathParams, seeds: range) -> np.ndarray:
    """[[mean, max, SD] per seed]."""
    out = []
    for s in seeds:
        e = open_loop_errors(tendon, s)
        out.append([e.mean(), e.max(), e.std()])
    return np.array(out)


def with_free(x: np.ndarray, base: TendonSheathParams) -> TendonSheathParams:
    return dataclasses.replace(base, **{k: float(v) for k, v in zip(FREE, x)})


GRID = {'compliance_mm_per_n': (0.05, 0.065, 0.08, 0.095),
        'stick_excess': (0.25, 0.5, 1.0),
        'stick_spread': (0.6, 1.2),
        'stick_excess_max': (1.0, 4.0)}


def fit(seeds: range, base: TendonSheathParams = TendonSheathParams()) -> dict:
    """The grid GRID over the free parameters, each point the mean over ``seeds`` of (mean,
    max, SD). The fit: the point whose mean and SD are nearest the seed's (log ratio), the
    largest max among those within +-10 % of both. The whole grid is kept: it is the front
    between the max and the SD this transmission can reach."""
    target = np.array(SEED_OPEN_LOOP)
    points = []
    for values in itertools.product(*GRID.values()):
        st = statistics(with_free(np.array(values), base), seeds)
        m = st.mean(axis=0)
        points.append({**dict(zip(FREE, values)), 'mean': float(m[0]), 'max': float(m[1]),
                       'sd': float(m[2]), 'max_sd_over_seeds': float(st[:, 1].std())})

    def miss(pt: dict) -> float:           # the mean and SD against the seed's
        return max(abs(np.log(pt['mean'] / target[0])), abs(np.log(pt['sd'] / target[2])))
    near = [pt for pt in points if miss(pt) <= np.log(1.1)]
    best = max(near, key=lambda pt: pt['max']) if near else min(points, key=miss)
    params = with_free(np.array([best[k] for k in FREE]), base)
    st = statistics(params, seeds)
    reach = [pt for pt in points if pt['sd'] <= 1.25 * target[2]]
    return {'params': dataclasses.asdict(params), 'free': list(FREE), 'seeds': len(seeds),
            'mean_sd_rad': {k: [float(st[:, i].mean()), float(st[:, i].std())]
                            for i, k in enumerate(('mean', 'max', 'sd'))},
            'largest_max_with_sd_in_bar_rad': max((pt['max'] for pt in reach), default=None),
            'seed_open_loop_rad': dict(zip(('mean', 'max', 'sd'), SEED_OPEN_LOOP)),
            'grid': points}


def markdown(result: dict) -> str:
    s = result['mean_sd_rad']
    top = max(result['grid'], key=lambda pt: pt['max'])
    return ('Tendon-sheath identification to the open loop of Table 1 (offline plant, '
            f"{result['seeds']} noise seeds)\n\n| | mean | max | SD |\n|---|---|---|---|\n"
            f"| fit (mean +- SD over seeds) | {s['mean'][0]:.4f} +- {s['mean'][1]:.4f} | "
            f"{s['max'][0]:.3f} +- {s['max'][1]:.3f} | {s['sd'][0]:.4f} +- {s['sd'][1]:.4f} |\n"
            f'| seed | {SEED_OPEN_LOOP[0]} | {SEED_OPEN_LOOP[1]} | {SEED_OPEN_LOOP[2]} |\n\n'
            f"Largest max on the grid with the SD within +25 % of the seed's: "
            f"{result['largest_max_with_sd_in_bar_rad']:.3f} rad; the largest max on the grid, "
            f"{top['max']:.3f} rad, comes with a mean of {top['mean']:.4f} and an SD of "
            f"{top['sd']:.4f} rad.\n\n"
            + ''.join(f"- {k} = {result['params'][k]:.4g}\n" for k in FREE))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seeds', type=int, default=4)
    ap.add_argument('--out', type=Path, default=Path('results'))
    ap.add_argument('--evaluate', action='store_true',
                    help='only evaluate the present defaults over the seeds')
    args = ap.parse_args(argv)
    seeds = range(args.seeds)
    if args.evaluate:
        st = statistics(TendonSheathParams(), seeds)
        print('mean / max / SD per seed:\n', np.round(st, 4), '\nmean', st.mean(axis=0))
        return 0
    result = fit(seeds)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / 'esd_tendon_fit.json').write_text(json.dumps(result, indent=2) + '\n')
    md = markdown(result)
    (args.out / 'esd_tendon_fit.md').write_text(md)
    print(md)
    return 0


if __name__ == '__main__':
    sys.exit(main())
