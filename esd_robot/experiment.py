"""The circle experiment of the seed (section 3.1, Table 1), through the ESD node graph.

``python -m esd_robot.experiment [--cycles N] [--out results] [--bags bags]`` runs the graph
twice with the scripted circle on the lifter, open loop then closed loop, each recorded by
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
from nodekit.experiment import add_run_arguments, record_run, run_then_report, set_params
from nodekit.stamps import stamp_to_s

NS = '/esd'
SETPOINT, MEASURED = f'{NS}/lifter/configuration/setpoint_js', f'{NS}/lifter/measured_cp'
RECORD_REGEX = (rf'^({NS}/(console/.*|lifter/configuration/setpoint_js|lifter/measured_cp|markers)'
                r'|/tf|/tf_static)$')        # the shape too: Foxglove shows the robot
MOVING_RAD = 0.02      # rad/s: the circle moves at 0.47; the console's noise at rest far less
SEED_TABLE = {'open_loop': (0.0785, 0.482, 0.0204), 'closed_loop': (0.0181, 0.150, 0.0067)}


DRIVE_LOOPS = ('/esd/servo_drive servo', '/esd/mock_arm hardware', '/esd/master_console device')


def run_mode(mode: str, bag: Path, cycles: float, clock: str = 'lockstep',
             real_time_factor: float = 0.0, overrides: list[str] = (),
             separate_processes: bool = False) -> int:
    args = launch_parser().parse_args(['--mode', mode, '--until-console-done',
                                       '--cycles', str(cycles), '--clock', clock,
                                       '--real-time-factor', str(real_time_factor)])
    nodes = graph(args)
    set_params(nodes, overrides)
    return record_run(nodes, bag, NS, RECORD_REGEX, 90.0 + 20.0 * cycles, mode,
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


def report(bags: list[Path], amplitude: float = 0.6) -> Report:
    """Table 1 from the open-loop and closed-loop bags (in that order)."""
    data: dict = {}
    series = {}
    for mode, bag in zip(('open_loop', 'closed_loop'), bags):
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
    ol, cl = data['open_loop'], data['closed_loop']
    data['reduction_pct'] = {'mean': 100.0 * (1.0 - cl['mean_abs_rad'] / ol['mean_abs_rad']),
                             'max': 100.0 * (1.0 - cl['max_rad'] / ol['max_rad'])}
    rows = [[label, f"{d['mean_abs_rad']:.4f} rad", f"{d['max_rad']:.4f} rad",
             f"{d['sd_rad']:.4f} rad", f'{SEED_TABLE[m][0]} / {SEED_TABLE[m][1]} / '
             f'{SEED_TABLE[m][2]} rad']
            for m, label, d in (('open_loop', 'Open loop', ol), ('closed_loop', 'Closed loop', cl))]
    md = ('Circle experiment (lifter), error |theta_d - theta_m| at the tracker measurements\n\n'
          + markdown_table(['', 'Mean absolute error', 'Maximum error', 'SD',
                            'seed (mean / max / SD)'], rows)
          + f"\nReduction by the feedback controller: mean {data['reduction_pct']['mean']:.0f} %,"
          f" max {data['reduction_pct']['max']:.0f} % (seed: 77 %, 68 %).\n")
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
    bags = {m: args.bags / f'esd_circle_{m}' for m in ('open_loop', 'closed_loop')}
    runs = {m: (lambda m=m, b=b: run_mode(m, b, args.cycles, args.clock, args.real_time_factor,
                                          args.set, args.separate_processes))
            for m, b in bags.items()}
    return run_then_report(runs, lambda: report(list(bags.values())), args.out,
                           args.report_only, args.jobs)


if __name__ == '__main__':
    sys.exit(main())
