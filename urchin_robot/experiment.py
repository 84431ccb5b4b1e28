"""The walking experiment (seed 001, Figs. 5.2-5.8) through the urchin node graph.

``python -m urchin_robot.experiment [--walk-s 40] [--speed 0.004]`` runs the graph once per
controller (PID with the gains of Table 5.1, then Salisbury stiffness control), each with
the scripted console (stand, walk straight, stand), records cmd_vel, setpoint_js,
measured_js and odom, and computes from the bags:
- per controller and joint type, the RMS and maximum of setpoint - measured over the six
  walking (lower) spikes while walking (setpoint_js interpolated at the measurement stamps);
- the compliance in y: the mean |y| deflection of the stance feet (contact point of the
  measured joints against that of the setpoint, spike frame y), where the ground pushes back;
- the distance walked (odometry) against the commanded one (the integral of |cmd_vel|).
Writes results/urchin_tracking.{json,md,png}. ``--spike``: the thesis's own single-spike
experiment instead (urchin_robot.spike_experiment), results/urchin_spike.{json,md,png}.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from nodekit.bags.report import (Report, RunRefused, check_health, decoded, markdown_table,
                                 run_health)
from nodekit.experiment import (add_run_arguments, emit_report, over_seed_runs, record_run,
                                run_then_report, seed_bag_sets, set_params, with_spread)
from nodekit.stamps import stamp_to_s
from urchin_robot.kinematics import K_PRISM, R_CONTACT, contact
from urchin_robot.launch.urchin import NS, graph, parser as launch_parser
from urchin_robot.parameters import JOINT_TYPES

CONTROLLERS = ('pid', 'stiffness')
SP, MEAS, ODOM, CMD = (f'{NS}/setpoint_js', f'{NS}/measured_js', f'{NS}/odom', f'{NS}/cmd_vel')
RECORD_REGEX = rf'^({NS}/(cmd_vel|setpoint_js|measured_js|odom|markers)|/tf|/tf_static)$'
Y_STANCE = 3 * np.sqrt(3) * 1e-2


DRIVE_LOOPS = ('/urchin/controller control', '/urchin/mock_urchin hardware')


def run(controller: str, bag: Path, walk_s: float, speed: float, clock: str = 'lockstep',
        real_time_factor: float = 0.0, separate_processes: bool = False, seed: int = 0) -> int:
    args = launch_parser().parse_args(['--controller', controller, '--until-console-done',
                                       '--script', '4 0 0', f'{walk_s} {speed} 0', '4 0 0',
                                       '--clock', clock,
                                       '--real-time-factor', str(real_time_factor)])
    nodes = graph(args)
    set_params(nodes, [f'mock_urchin.seed={seed}'])
    return record_run(nodes, bag, NS, RECORD_REGEX, 60.0 + 4.0 * (8.0 + walk_s),
                      controller, separate_processes)


def analyse(bag: Path) -> dict:
    s = decoded(bag, [SP, MEAS, ODOM, CMD])
    for topic in (SP, MEAS, ODOM, CMD):
        if not s[topic]:
            raise RunRefused(f'{bag}: no {topic} messages')
    tsp = np.array([stamp_to_s(m.header.stamp) for _, m in s[SP]])
    qsp = np.array([m.position for _, m in s[SP]])
    tm = np.array([stamp_to_s(m.header.stamp) for _, m in s[MEAS]])
    qm = np.array([m.position for _, m in s[MEAS]])
    # the walk: from the first to the last command with a speed
    tc = np.array([stamp_to_s(m.header.stamp) for _, m in s[CMD]])
    speed = np.array([np.hypot(m.twist.linear.x, m.twist.linear.y) for _, m in s[CMD]])
    moving = speed > 0
    if not moving.any():
        raise RunRefused(f'{bag}: the console never commanded a walk')
    t0, t1 = tc[moving][0], tc[moving][-1]
    commanded = float(np.sum(speed[:-1] * np.diff(tc)))
    # every time here is a stamp: the sample times of the console, the gait and the sensors
    sel = (tm >= max(t0, tsp[0])) & (tm <= min(t1, tsp[-1]))
    qd = np.column_stack([np.interp(tm[sel], tsp, qsp[:, j]) for j in range(36)])
    err = (qd - qm[sel]).reshape(-1, 12, 3)[:, :6]            # lower (walking) spikes
    stats = {name: {'rms': float(np.sqrt(np.mean(err[..., j] ** 2))),
                    'max': float(np.abs(err[..., j]).max())} for j, name in enumerate(JOINT_TYPES)}
    # compliance in y: stance feet (setpoint foot at the stance height)
    xd = contact(qd.reshape(-1, 12, 3)[:, :6], R_CONTACT, K_PRISM)
    xm = contact(qm[sel].reshape(-1, 12, 3)[:, :6], R_CONTACT, K_PRISM)
    stance = np.abs(xd[..., 1] - Y_STANCE) < 2e-4
    dy = float(np.abs(xm[..., 1] - xd[..., 1])[stance].mean())
    # walked: the odometry 3 s into the closing stand (the script holds 4 s, then ends; a
    # recording's last messages depend on how its processes stop, this instant does not)
    t_odom = t1 + 3.0
    odom_at = [m for _, m in s[ODOM] if stamp_to_s(m.header.stamp) <= t_odom]
    if not odom_at or stamp_to_s(odom_at[-1].header.stamp) < t_odom - 0.5:
        raise RunRefused(f'{bag}: the recording ends before the closing stand')
    odom = odom_at[-1].pose.pose.position
    health = run_health(bag)
    check_health(health, DRIVE_LOOPS)
    return {'joints': stats, 'stance_y_deflection_mm': 1e3 * dy, 'run': health,
            'walked_m': float(np.hypot(odom.x, odom.y)), 'commanded_m': commanded,
            'series': (tm[sel] - tm[sel][0], qd.reshape(-1, 12, 3)[:, 0],
                       qm[sel].reshape(-1, 12, 3)[:, 0])}


def seed_data(bags: list[Path]) -> tuple[dict, dict]:
    """One seed's walk (data, the analyses) from its PID bag and stiffness bag."""
    res = {c: analyse(Path(b)) for c, b in zip(CONTROLLERS, bags)}
    data = {'controllers': {c: r['joints'] for c, r in res.items()},
            'stance_y_deflection_mm': {c: r['stance_y_deflection_mm'] for c, r in res.items()},
            'walked_m': {c: r['walked_m'] for c, r in res.items()},
            'commanded_m': {c: r['commanded_m'] for c, r in res.items()},
            'runs': {c: r['run'] for c, r in res.items()},
            'bags': [str(b) for b in bags]}
    return data, res


def report(bags: list) -> Report:
    """results/urchin_tracking from each noise seed's PID bag and stiffness bag (in that
    order): each figure the mean over the seeds, with its SD beside it when there are
    several."""
    data, res, words = over_seed_runs(bags, seed_data, 0.0, '')
    rows = [[c, j, with_spread(data['controllers'][c][j], 'rms', '.5f'),
             with_spread(data['controllers'][c][j], 'max', '.5f')]
            for c in CONTROLLERS for j in JOINT_TYPES]
    md = ('Walking: tracking error setpoint - measured of the six walking spikes (rad, m)'
          f'{words}\n\n'
          + markdown_table(['controller', 'joint', 'RMS', 'max'], rows)
          + '\n' + markdown_table(
              ['controller', 'stance foot |y| deflection mm', 'walked m', 'commanded m'],
              [[c, with_spread(data['stance_y_deflection_mm'], c, '.3f'),
                with_spread(data['walked_m'], c, '.4f'),
                with_spread(data['commanded_m'], c, '.4f')] for c in CONTROLLERS]))
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, 2, figsize=(12, 8), sharex=True)
    for col, (c, r) in enumerate(res.items()):
        t, qd, qm = r['series']
        for row, name in enumerate(JOINT_TYPES):
            ax = axes[row, col]
            ax.plot(t, qd[:, row], 'k-', lw=0.8, label='desired')
            ax.plot(t, qm[:, row], lw=0.8, label='measured')
            ax.set_ylabel(f'lower1 {name}')
            if row == 0:
                ax.set_title(c), ax.legend(fontsize=7)
        axes[-1, col].set_xlabel('t [s]')
    fig.tight_layout()
    return Report('urchin_tracking', data, md, {'urchin_tracking': fig})


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--walk-s', type=float, default=40.0)
    ap.add_argument('--speed', type=float, default=0.004)
    ap.add_argument('--spike', action='store_true',
                    help="the thesis's own experiment instead: one spike along the appendix "
                    "script's trajectory under PID and stiffness control "
                    '(urchin_robot.spike_experiment; no graph)')
    add_run_arguments(ap, overrides=False)
    args = ap.parse_args(argv)
    if args.spike:
        import matplotlib
        matplotlib.use('Agg')
        from urchin_robot.spike_experiment import report as spike_report
        return emit_report(spike_report, args.out)
    if args.mismatch:
        ap.error("--mismatch: the urchin's controllers hold no model of the plant to put off "
                 "(their gains are Table 5.1's, gravity compensation is off)")
    bag_sets = seed_bag_sets(args.bags, [f'urchin_walk_{c}' for c in CONTROLLERS], args.seeds)
    runs = {b.name: (lambda c=c, b=b, s=s: run(c, b, args.walk_s, args.speed, args.clock,
                                               args.real_time_factor,
                                               args.separate_processes, s))
            for s, bags in enumerate(bag_sets) for c, b in zip(CONTROLLERS, bags)}
    return run_then_report(runs, lambda: report(bag_sets), args.out, args.report_only,
                           args.jobs)


if __name__ == '__main__':
    sys.exit(main())
