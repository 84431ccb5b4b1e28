"""The circle experiment of the seed (section 3.1, Table 1), through the ESD node graph.

``python -m esd_robot.experiment [--cycles N] [--seeds N] [--mismatch F]`` runs the graph with
the scripted circle on the lifter, open loop, closed loop, and closed loop under the seed's
own law (regulation, no feed-forward, no backlash compensation), per noise seed, each recorded by
bag_recorder (console topics, the lifter's configuration setpoint and the tracker's
measurement), then computes from the bags the error |theta_d - theta_m| (rad) at every
tracker measurement of the circle phase: theta_m from the measured tip orientation, theta_d
the setpoint at the measurement's capture stamp (as the seed did: tracker against
setpoint). Writes results/esd_circle.{json,md,png}.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from esd_robot import kinematics as kin
from esd_robot.launch.esd import graph, parser as launch_parser
from nodekit.bags.report import (Report, RunRefused, check_health, decoded, error_stats,
                                 markdown_table, run_health)
from esd_robot.controller import FeedbackConfig
from esd_robot.parameters import WIRE_OFFSET
from nodekit.experiment import (add_run_arguments, mismatch_params, over_seed_runs, record_run,
                                run_then_report, seed_bag_sets, set_params, with_spread)
from nodekit.stamps import stamp_to_s

NS = '/esd'
SETPOINT, MEASURED = f'{NS}/lifter/configuration/setpoint_js', f'{NS}/lifter/measured_cp'
RECORD_REGEX = (rf'^({NS}/(console/.*|lifter/configuration/setpoint_js|lifter/measured_cp|markers)'
                r'|/tf|/tf_static)$')        # the shape too: Foxglove shows the robot
MOVING_RAD = 0.02      # rad/s: the circle moves at 0.47; the console's noise at rest far less
SEED_TABLE = {'open_loop': (0.0785, 0.482, 0.0204), 'closed_loop': (0.0181, 0.150, 0.0067)}
# the runs per noise seed: (name, the graph's mode, parameter overrides); the seed's own law
# is the closed loop as the seed states it: regulation, no feed-forward, no backlash
# compensation
RUNS = (('open_loop', 'open_loop', ()), ('closed_loop', 'closed_loop', ()),
        ('seed_law', 'closed_loop', ('feedback_controller.feedforward=false',
                                     'feedback_controller.backlash_comp_mm=0.0')))
LABELS = {'open_loop': 'Open loop', 'closed_loop': 'Closed loop (this controller)',
          'seed_law': "Closed loop (the seed's law)"}


DRIVE_LOOPS = ('/esd/servo_drive servo', '/esd/mock_arm hardware', '/esd/master_console device')


# the controllers' own nominal model (--mismatch scales it): the wire offset d of the
# configuration Jacobian and the inverse-backlash width (FeedbackConfig)
NOMINAL_MODEL = {'feedback_controller': {'wire_offset_mm': WIRE_OFFSET.default,
                                         'backlash_comp_mm': FeedbackConfig().backlash_comp_mm}}


def run_mode(mode: str, bag: Path, cycles: float, clock: str = 'lockstep',
             real_time_factor: float = 0.0, overrides: list[str] = (),
             separate_processes: bool = False, seed: int = 0, mismatch: float = 0.0,
             label: str | None = None) -> int:
    args = launch_parser().parse_args(['--mode', mode, '--until-console-done', '--no-tissue',
                                       '--cycles', str(cycles), '--clock', clock,
                                       '--real-time-factor', str(real_time_factor)])
    nodes = graph(args)
    set_params(nodes, [f'mock_arm.seed={seed}', *overrides])
    mismatch_params(nodes, NOMINAL_MODEL, mismatch)
    return record_run(nodes, bag, NS, RECORD_REGEX, 90.0 + 20.0 * cycles, label or mode,
                      separate_processes)


def errors(bag: Path, amplitude: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(t, error, theta_d, theta_m) at the tracker measurements of the circle phase."""
    s = decoded(bag, [SETPOINT, MEASURED])
    if not s[SETPOINT] or not s[MEASURED]:
        raise RunRefused(f'{bag}: no {SETPOINT} or {MEASURED} messages')
    td = np.array([stamp_to_s(m.header.stamp) for _, m in s[SETPOINT]])
    qd = np.array([m.position[:2] for _, m in s[SETPOINT]])
    order = np.argsort(td)
    td, qd = td[order], qd[order]
    on_circle = np.linalg.norm(qd, axis=1) > 0.95 * amplitude
    if not on_circle.any():
        raise RunRefused(f'{bag}: the setpoint never reached the circle')
    t_start = td[np.argmax(on_circle)] + 0.5          # settled onto the circle
    # the end of the motion: the last setpoint still moving along the circle (the script
    # then holds for a second and ends, and a recording's last messages depend on how its
    # processes stop; the motion's end is the same instant in every run)
    step = np.r_[0.0, np.linalg.norm(np.diff(qd, axis=0), axis=1)]
    moving = on_circle & (step > MOVING_RAD * (td[1] - td[0] if len(td) > 1 else 1.0))
    if not moving.any():
        raise RunRefused(f'{bag}: the setpoint never moved along the circle')
    t_end = td[len(moving) - 1 - np.argmax(moving[::-1])]
    rows = []
    for _, m in s[MEASURED]:
        t = stamp_to_s(m.header.stamp)
        if not t_start <= t <= t_end:
            continue
        o = m.pose.orientation
        theta_m = kin.theta_from_pointing(Rotation.from_quat([o.x, o.y, o.z, o.w]).apply(
            [0.0, 0.0, 1.0]))
        theta_d = np.array([np.interp(t, td, qd[:, 0]), np.interp(t, td, qd[:, 1])])
        rows.append((t, np.linalg.norm(theta_d - theta_m), *theta_d, *theta_m))
    a = np.array(rows)
    return a[:, 0], a[:, 1], a[:, 2:4], a[:, 4:6]


def setpoint_circle(qd: np.ndarray) -> tuple[np.ndarray, float, float]:
    """The circle through the setpoint samples by least squares: (centre, radius, largest
    radial residual). |q - c|^2 = r^2 is linear in c and r^2 - |c|^2, so the fit is exact
    for any arc, whether or not the recorded window holds whole circles (the mean of the
    samples is not: off by 0.14 rad for 0.8 of a circle of 0.6)."""
    a = np.column_stack([2.0 * qd, np.ones(len(qd))])
    sol = np.linalg.lstsq(a, (qd ** 2).sum(axis=1), rcond=None)[0]
    centre = sol[:2]
    dist = np.linalg.norm(qd - centre, axis=1)
    radius = float(np.sqrt(max(sol[2] + centre @ centre, 0.0)))
    return centre, radius, float(np.abs(dist - radius).max())


def check_setpoint_circle(mode: str, qd: np.ndarray, amplitude: float,
                          tolerance_rad: float = 0.05) -> dict:
    """Whether teleop stayed engaged through the motion: a re-engagement re-centres the
    mapping, which moves the rest of the circle off the one the script drew (its centre off
    zero, or two arcs that no single circle fits). Raises RunRefused, else returns the fit."""
    centre, radius, residual = setpoint_circle(qd)
    off = float(np.hypot(*centre))
    fit = {'centre_rad': [float(c) for c in centre], 'radius_rad': radius,
           'max_residual_rad': residual}
    for what, value in (('off-centre by', off), ('off its radius by', abs(radius - amplitude)),
                        ('off a single circle by', residual)):
        if value > tolerance_rad:
            raise RunRefused(f'the {mode} run is not a measurement: its setpoint circle is '
                             f'{what} {value:.3f} rad (teleop re-engaged during the motion)')
    return fit


def seed_data(bags: list[Path], amplitude: float) -> tuple[dict, dict]:
    """One seed's Table 1 (data, plotted series) from its bags, in the order of RUNS (the
    open and closed loop, and the seed's law if there is a third)."""
    data: dict = {}
    series = {}
    for (mode, _, _), bag in zip(RUNS, bags):
        t, e, qd, qm = errors(Path(bag), amplitude)
        st = error_stats(e)
        health = run_health(bag)
        check_health(health, DRIVE_LOOPS)
        data[mode] = {'mean_abs_rad': st['mean_abs'], 'max_rad': st['max'], 'sd_rad': st['sd'],
                      'samples': int(len(e)), 'bag': str(bag),
                      'setpoint_circle': check_setpoint_circle(mode, qd, amplitude),
                      'clock': 'lockstep' if health['lockstep'] else 'realtime',
                      'run': health}
        series[mode] = (t - t[0], e, qd, qm)
    ol = data['open_loop']
    for mode, key in (('closed_loop', 'reduction_pct'), ('seed_law', 'seed_law_reduction_pct')):
        if mode in data:
            cl = data[mode]
            data[key] = {'mean': 100.0 * (1.0 - cl['mean_abs_rad'] / ol['mean_abs_rad']),
                         'max': 100.0 * (1.0 - cl['max_rad'] / ol['max_rad'])}
    return data, series


def report(bag_sets: list[list[Path]], amplitude: float = 0.6, mismatch: float = 0.0) -> Report:
    """Table 1 from each noise seed's open-loop and closed-loop bags (in that order): each
    entry the mean over the seeds, with its SD beside it when there are several."""
    data, series, words = over_seed_runs(bag_sets, lambda bags: seed_data(bags, amplitude),
                                         mismatch, "the controller's model")
    red = data['reduction_pct']
    seed_row = {'open_loop': 'open_loop', 'closed_loop': 'closed_loop', 'seed_law': 'closed_loop'}
    rows = [[LABELS[m], with_spread(data[m], 'mean_abs_rad', unit=' rad'),
             with_spread(data[m], 'max_rad', unit=' rad'),
             with_spread(data[m], 'sd_rad', unit=' rad'),
             ' / '.join(map(str, SEED_TABLE[seed_row[m]])) + ' rad']
            for m, _, _ in RUNS if m in data]
    md = ('Circle experiment (lifter), error |theta_d - theta_m| at the tracker measurements'
          f'{words}\n\n'
          + markdown_table(['', 'Mean absolute error', 'Maximum error', 'SD',
                            'seed (mean / max / SD)'], rows)
          + f"\nReduction by the feedback controller: mean {with_spread(red, 'mean', '.0f')} %,"
          f" max {with_spread(red, 'max', '.0f')} % (seed: 77 %, 68 %).\n")
    if 'seed_law_reduction_pct' in data:
        red = data['seed_law_reduction_pct']
        md += (f"By the seed's law: mean {with_spread(red, 'mean', '.0f')} %, max "
               f"{with_spread(red, 'max', '.0f')} %.\n")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    for col, mode in enumerate(('open_loop', 'closed_loop')):
        t, e, qd, qm = series[mode]
        ax = axes[0, col]
        ax.plot(qd[:, 0], qd[:, 1], label='desired theta_d')
        ax.plot(qm[:, 0], qm[:, 1], '.', ms=2, label='measured theta_m')
        ax.set_title(mode.replace('_', ' ')), ax.set_xlabel('theta_x [rad]')
        ax.set_ylabel('theta_y [rad]'), ax.axis('equal'), ax.legend(loc='upper right')
        axes[1, col].plot(t, e)
        axes[1, col].set_xlabel('t [s]'), axes[1, col].set_ylabel('|theta_d - theta_m| [rad]')
    fig.tight_layout()
    return Report('esd_circle', data, md, {'esd_circle': fig})


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--cycles', type=float, default=2.0)
    add_run_arguments(ap)
    args = ap.parse_args(argv)
    bag_sets = seed_bag_sets(args.bags, [f'esd_circle_{name}' for name, _, _ in RUNS],
                             args.seeds)
    runs = {b.name: (lambda mode=mode, b=b, s=s, extra=extra: run_mode(
        mode, b, args.cycles, args.clock, args.real_time_factor, [*extra, *args.set],
        args.separate_processes, s, args.mismatch, b.name))
        for s, bags in enumerate(bag_sets) for (_, mode, extra), b in zip(RUNS, bags)}
    return run_then_report(runs, lambda: report(bag_sets, mismatch=args.mismatch), args.out,
                           args.report_only, args.jobs)


if __name__ == '__main__':
    sys.exit(main())
