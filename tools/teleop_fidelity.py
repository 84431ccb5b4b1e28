#!/usr/bin/env python3
"""Teleop fidelity: a scripted hand session through each teleop (ESD lifter, Delta platform)
in lockstep, recorded; the hand -> tool following error, split into its two parts.

    python tools/teleop_fidelity.py [--cycles 1] [--bags build/teleop_fidelity] [--out results]

For each session: from the instant the teleop state machine says ENABLED (its
``teleop/current_state``), the hand's motion since then is mapped as the teleop maps it,
without its tremor filter (the ideal tool pose: ESD p = p_0 + scale (h - h_0) in the arm
base frame; Delta p = p_0 + scale R_mb (h - h_0) and the rotation by ``rotation_scale`` of
the hand's turn, in the base frame). At every measurement of the tool (ESD: the tracker's
``lifter/measured_cp``; Delta: the FK's ``measured_cp``), position and orientation errors
are taken between the ideal pose, the teleop's setpoint and the measured tool:
hand -> setpoint (the teleop: filter, boundary), setpoint -> tool (the robot's tracking), and
hand -> tool (both). The ESD tip's orientation follows from the bending, so its position
alone is compared there; the hand's wrist maps to the tools instead (seed 000, Fig. 6): per
arm, the ideal tool pitch (pitch_0 + pitch_scale (hand pitch - hand pitch_0)) against the
tool setpoint's pointing (dissector: the knife hinge; lifter: the mean of its jaws) and the
tool motors' measured pointing, at every measurement of the tool motors. And the force
feedback: per arm, the force rendered on the hand (``servo_cf`` / ``force_scale``) against
the tissue's force on the tip (the mock's ground truth, ``<arm>/tissue/wrench``) while
ENABLED: RMS and max of their difference, the lag that fits best, and what is rendered while
the tip touches nothing; the gripper's likewise (``gripper/servo_jf`` / ``grip_force_scale``
against the held fold's force on the lifter's jaws, ``lifter/tissue/grasp_js``).
Writes ``<out>/teleop_fidelity.{json,md}``; the report prints the table.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # run as a script from anywhere
from nodekit.bags.report import (Report, RunRefused, check_health, decoded, markdown_table,
                                 run_health)
from nodekit.conversions import pitch
from nodekit.experiment import record_run, run_then_report
from nodekit.stamps import stamp_to_s

MASTER_TO_BASE = Rotation.from_euler('x', np.pi)      # delta_robot.teleop_core: device -> U0
ESD_HANDS = {'lifter': 'left', 'dissector': 'right'}   # esd_robot.nodes.teleop.HAND_OF
PARTS = ('hand -> setpoint', 'setpoint -> tool', 'hand -> tool')


def _poses(msgs: list) -> tuple[np.ndarray, np.ndarray, Rotation]:
    """(stamps s, positions m (n, 3), rotations) of PoseStamped messages, by stamp."""
    rows = sorted((stamp_to_s(m.header.stamp), m.pose) for _, m in msgs)
    t = np.array([r[0] for r in rows])
    p = np.array([(q.position.x, q.position.y, q.position.z) for _, q in rows])
    rot = Rotation.from_quat([(q.orientation.x, q.orientation.y, q.orientation.z,
                               q.orientation.w) for _, q in rows])
    return t, p, rot


def _at(t: np.ndarray, p: np.ndarray, rot: Rotation, when: np.ndarray
        ) -> tuple[np.ndarray, Rotation]:
    """Positions interpolated and rotations of the latest sample at or before ``when``."""
    pos = np.column_stack([np.interp(when, t, p[:, k]) for k in range(3)])
    idx = np.clip(np.searchsorted(t, when, side='right') - 1, 0, len(t) - 1)
    return pos, rot[idx]


def _enabled(states_msgs: list) -> tuple[float, float]:
    """(first ENABLED, the next leaving of it) of the teleop state machine, s."""
    states = sorted((stamp_to_s(m.header.stamp), m.string) for _, m in states_msgs)
    on = [t for t, st in states if st == 'ENABLED']
    if not on:
        raise RunRefused(f'the teleop never became ENABLED: {states}')
    return on[0], next((t for t, st in states if t > on[0] and st != 'ENABLED'), np.inf)


def _motion_end(t: np.ndarray, p: np.ndarray, tol_m: float = 5e-5) -> float:
    """The stamp at which the scripted hand stops: its last sample farther than ``tol_m`` (ten
    times the device's noise) from where it rests. The window ends there, not with the last
    message recorded (which moves with the shutdown: the table would not repeat)."""
    moved = np.flatnonzero(np.linalg.norm(p - p[-1], axis=1) > tol_m)
    return float(t[moved[-1]]) if len(moved) else float(t[-1])


def _latest(t: np.ndarray, v: np.ndarray, when: np.ndarray) -> np.ndarray:
    """The values of the latest sample at or before each of ``when``."""
    return v[np.clip(np.searchsorted(t, when, side='right') - 1, 0, len(t) - 1)]


def wrist(bag: Path) -> dict[str, Any]:
    """ESD: each hand's pitch -> its arm's tool pointing, the three parts' RMS and max."""
    from esd_robot.joints import TOOLS
    from esd_robot.nodes.teleop import Teleop
    pitch_scale = Teleop.PARAMS['pitch_scale'].default
    topics = {a: (f'/esd/console/{h}/measured_cp', f'/esd/{a}/tool/setpoint_js',
                  f'/esd/{a}/actuators/measured_js') for a, h in ESD_HANDS.items()}
    s = decoded(bag, [t for ts in topics.values() for t in ts] + ['/esd/teleop/current_state'])
    t_on, t_off = _enabled(s['/esd/teleop/current_state'])
    t_end = min(t_off, _motion_end(*_poses(s[topics['lifter'][0]])[:2]))
    out: dict[str, Any] = {'pitch_scale': pitch_scale}
    for arm, (hand_t, sp_t, motor_t) in topics.items():
        for topic in (hand_t, sp_t, motor_t):
            if not s[topic]:
                raise RunRefused(f'{bag}: no {topic} messages')
        hand = sorted((stamp_to_s(m.header.stamp), pitch(
            (m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z,
             m.pose.orientation.w))) for _, m in s[hand_t])
        h_t, h_p = (np.array(c) for c in zip(*hand))
        sp = sorted((stamp_to_s(m.header.stamp), float(np.mean(m.position))) for _, m in s[sp_t])
        sp_time, sp_p = (np.array(c) for c in zip(*sp))
        names = [f'{arm}_{t}' for t in TOOLS[arm]]
        motors = sorted((stamp_to_s(m.header.stamp),
                         float(np.mean([m.position[m.name.index(n)] for n in names])))
                        for _, m in s[motor_t])
        m_t, m_p = (np.array(c) for c in zip(*motors))
        when_ok = (m_t > t_on + 0.5) & (m_t < t_end)
        if when_ok.sum() < 50:
            raise RunRefused(f'{bag}: {int(when_ok.sum())} {arm} tool measurements while ENABLED')
        when = m_t[when_ok]
        t0 = np.array([t_on])
        ideal = _latest(sp_time, sp_p, t0) + pitch_scale * (_latest(h_t, h_p, when)
                                                            - _latest(h_t, h_p, t0))
        spw, tool = _latest(sp_time, sp_p, when), m_p[when_ok]
        row: dict[str, Any] = {'samples': int(len(when)), 'hand_pitch_range_rad':
                               float(np.ptp(_latest(h_t, h_p, when)))}
        for name, (a, b) in zip(PARTS, ((ideal, spw), (spw, tool), (ideal, tool))):
            e = np.abs(b - a)
            row[name] = {'rms_rad': float(np.sqrt(np.mean(e ** 2))), 'max_rad': float(e.max())}
        out[arm] = row
    return out


def _series(msgs: list, value) -> tuple[np.ndarray, np.ndarray]:
    """(stamps s, ``value`` of each message) in stamp order; values (n,) or (n, k)."""
    rows = sorted((stamp_to_s(m.header.stamp), value(m)) for _, m in msgs)
    return np.array([r[0] for r in rows]), np.array([r[1] for r in rows], dtype=float)


def _force(m) -> tuple[float, float, float]:
    f = m.wrench.force
    return f.x, f.y, f.z


def _engaged_window(s: dict[str, list]) -> tuple[float, float]:
    """(from, to) s: ENABLED, until the teleop leaves it or the scripted hand stops."""
    t_on, t_off = _enabled(s['/esd/teleop/current_state'])
    return t_on, min(t_off, _motion_end(*_poses(s['/esd/console/left/measured_cp'])[:2]))


def _rendered_against(tr: np.ndarray, fr: np.ndarray, tt: np.ndarray,
                      ft: np.ndarray) -> dict[str, Any]:
    """The force rendered ``fr`` (n, k) at ``tr`` against the true one ``ft`` (m, k) at
    ``tt``: RMS and max of their difference, the lag that fits best (0-0.3 s) and the RMS at
    it, what is rendered while the truth is zero, and how many samples touch."""
    def truth(lag: float) -> np.ndarray:
        return np.column_stack([np.interp(tr - lag, tt, ft[:, k]) for k in range(ft.shape[1])])

    def rms(e: np.ndarray) -> float:
        return float(np.sqrt(np.mean(np.sum(e ** 2, axis=1)))) if len(e) else 0.0

    lags = np.arange(0.0, 0.3001, 0.005)
    fit = [rms(fr - truth(lag)) for lag in lags]
    f0 = truth(0.0)
    free = np.linalg.norm(f0, axis=1) == 0.0
    return {'touching': int((~free).sum()), 'rms_n': rms(fr - f0),
            'max_n': float(np.linalg.norm(fr - f0, axis=1).max()),
            'lag_s': float(lags[int(np.argmin(fit))]), 'rms_at_lag_n': float(min(fit)),
            'free_rms_n': rms(fr[free])}


def force(bag: Path) -> dict[str, Any]:
    """ESD: per arm, the rendered force against the tissue's force on the tip."""
    from esd_robot.nodes.teleop import Teleop
    scale = Teleop.PARAMS['force_scale'].default
    topics = {a: (f'/esd/{a}/tissue/wrench', f'/esd/console/{h}/servo_cf')
              for a, h in ESD_HANDS.items()}
    s = decoded(bag, [t for ts in topics.values() for t in ts] + ['/esd/teleop/current_state',
                                                                  '/esd/console/left/measured_cp'])
    t_on, t_end = _engaged_window(s)
    out: dict[str, Any] = {'force_scale': scale}
    for arm, (true_t, cf_t) in topics.items():
        for topic in (true_t, cf_t):
            if not s[topic]:
                raise RunRefused(f'{bag}: no {topic} messages')
        tt, ft = _series(s[true_t], _force)
        tr, fr = _series(s[cf_t], _force)
        ok = (tr > t_on + 0.5) & (tr < t_end)
        tr, fr = tr[ok], fr[ok] / scale
        r = _rendered_against(tr, fr, tt, ft)
        out[arm] = {'samples': int(len(tr)), 'contact_samples': r.pop('touching'),
                    'contact_max_n': float(np.linalg.norm(ft, axis=1).max()),
                    'rendered_range_n': float(np.ptp(np.linalg.norm(fr, axis=1))), **r}
    return out


def grip(bag: Path) -> dict[str, Any]:
    """ESD: the gripper's rendered force against the fold's force on the lifter's jaws."""
    from esd_robot.nodes.teleop import Teleop
    scale = Teleop.PARAMS['grip_force_scale'].default
    true_t, jf_t = '/esd/lifter/tissue/grasp_js', '/esd/console/left/gripper/servo_jf'
    s = decoded(bag, [true_t, jf_t, '/esd/teleop/current_state', '/esd/console/left/measured_cp'])
    for topic in (true_t, jf_t):
        if not s[topic]:
            raise RunRefused(f'{bag}: no {topic} messages')
    t_on, t_end = _engaged_window(s)
    tt, ft = _series(s[true_t], lambda m: [0.5 * (m.effort[0] - m.effort[1])])
    tr, fr = _series(s[jf_t], lambda m: [m.effort[0]])
    ok = (tr > t_on + 0.5) & (tr < t_end)
    tr, fr = tr[ok], fr[ok] / scale
    r = _rendered_against(tr, fr, tt, ft)
    return {'grip_force_scale': scale, 'samples': int(len(tr)),
            'held_samples': r.pop('touching'), 'held_max_n': float(ft.max()),
            'rendered_range_n': float(np.ptp(fr)) if len(fr) else 0.0, **r}


def session(robot: str, bag: Path) -> dict[str, Any]:
    ns = '/esd' if robot == 'esd' else '/delta'
    hand_t = f'{ns}/console/left/measured_cp'
    sp_t = f'{ns}/lifter/setpoint_cp' if robot == 'esd' else f'{ns}/setpoint_cp'
    tool_t = f'{ns}/lifter/measured_cp' if robot == 'esd' else f'{ns}/measured_cp'
    state_t = f'{ns}/teleop/current_state'
    s = decoded(bag, [hand_t, sp_t, tool_t, state_t])
    for topic in (hand_t, sp_t, tool_t, state_t):
        if not s[topic]:
            raise RunRefused(f'{bag}: no {topic} messages')
    t_on, t_off = _enabled(s[state_t])
    h = _poses(s[hand_t])
    sp = _poses(s[sp_t])
    tool = _poses(s[tool_t])
    when = tool[0][(tool[0] > t_on + 0.5) & (tool[0] < min(t_off, _motion_end(*h[:2])))]
    if len(when) < 50:
        raise RunRefused(f'{bag}: {len(when)} tool measurements while ENABLED')
    h0_p, h0_r = _at(*h, np.array([t_on]))
    sp0_p, sp0_r = _at(*sp, np.array([t_on]))
    hp, hr = _at(*h, when)
    spp, spr = _at(*sp, when)
    at_tool = np.searchsorted(tool[0], when)        # ``when`` are the tool's own stamps
    tp, tr = tool[1][at_tool], tool[2][at_tool]
    if robot == 'esd':
        from esd_robot.nodes.teleop import Teleop
        scale = Teleop.PARAMS['scale'].default
        ideal_p = sp0_p + scale * (hp - h0_p)
        ideal_r = None
    else:
        from delta_robot.nodes.trajectory import Trajectory
        scale = Trajectory.PARAMS['teleop_scale'].default
        rscale = Trajectory.PARAMS['rotation_scale'].default
        ideal_p = sp0_p + MASTER_TO_BASE.apply(scale * (hp - h0_p))
        turn = MASTER_TO_BASE * (hr * h0_r.inv()) * MASTER_TO_BASE.inv()
        ideal_r = Rotation.from_rotvec(rscale * turn.as_rotvec()) * sp0_r
    if ideal_r is None:                  # ESD: the setpoint carries no orientation
        spr = tr = None
    pairs = {'hand -> setpoint': (ideal_p, spp, ideal_r, spr),
             'setpoint -> tool': (spp, tp, spr, tr),
             'hand -> tool': (ideal_p, tp, ideal_r, tr)}
    out: dict[str, Any] = {'samples': int(len(when)), 'engaged_s': float(when[-1] - when[0]),
                           'scale': scale, 'bag': str(bag)}
    for name, (pa, pb, ra, rb) in pairs.items():
        e = np.linalg.norm(pb - pa, axis=1)
        row = {'position_rms_m': float(np.sqrt(np.mean(e ** 2))), 'position_max_m': float(e.max())}
        if ra is not None and rb is not None:
            ang = (rb * ra.inv()).magnitude()
            row |= {'orientation_rms_rad': float(np.sqrt(np.mean(ang ** 2))),
                    'orientation_max_rad': float(ang.max())}
        out[name] = row
    if robot == 'delta':                 # the platform's tilt (roll, pitch) against level
        tilt = np.linalg.norm(tr.as_euler('XYZ')[:, :2], axis=1)
        sp_tilt = np.linalg.norm(spr.as_euler('XYZ')[:, :2], axis=1)
        whole = np.linalg.norm(tool[2].as_euler('XYZ')[:, :2], axis=1)   # engaging included
        out['tilt_max_rad'] = {'measured': float(tilt.max()), 'setpoint': float(sp_tilt.max()),
                               'measured_whole_session': float(whole.max())}
    if robot == 'esd':
        out['wrist'] = wrist(bag)
        out['force'] = force(bag)
        out['grip'] = grip(bag)
    out['health'] = run_health(bag)
    if robot == 'esd':
        from esd_robot.experiment import DRIVE_LOOPS
    else:
        from delta_robot.experiment import DRIVE_LOOPS
    check_health(out['health'], DRIVE_LOOPS)   # a starved real-time run is the machine's
    return out


def report(results: dict[str, dict[str, Any]]) -> Report:
    rows = []
    for robot, r in results.items():
        for part in PARTS:
            e = r[part]
            rows.append([robot, part, f'{1e3 * e["position_rms_m"]:.2f}',
                         f'{1e3 * e["position_max_m"]:.2f}',
                         f'{e["orientation_rms_rad"]:.4f}' if 'orientation_rms_rad' in e else '-',
                         f'{e["orientation_max_rad"]:.4f}' if 'orientation_max_rad' in e else '-'])
    md = ('Teleop fidelity (scripted hand circle, lockstep; errors at the tool measurements '
          'while ENABLED, after scale)\n\n' + markdown_table(
              ['teleop', 'part', 'position RMS (mm)', 'position max (mm)',
               'orientation RMS (rad)', 'orientation max (rad)'], rows))
    if 'esd' in results:
        w = results['esd']['wrist']
        md += ('\nESD wrist: the hand\'s pitch -> the tool\'s pointing (dissector: knife hinge; '
               'lifter: its jaws\' mean), at the tool motors\' measurements while ENABLED\n\n'
               + markdown_table(['arm', 'hand pitch range (rad)', *(f'{p} RMS / max (rad)'
                                                                   for p in PARTS)],
                                [[arm, f'{w[arm]["hand_pitch_range_rad"]:.3f}',
                                  *(f'{w[arm][p]["rms_rad"]:.4f} / {w[arm][p]["max_rad"]:.4f}'
                                    for p in PARTS)] for arm in ESD_HANDS]))
        f = results['esd']['force']
        md += ('\nESD force feedback: the force rendered on the hand (per tip N) against the '
               'tissue\'s force on the tip, while ENABLED\n\n' + markdown_table(
                   ['arm', 'contact max (N)', 'rendered - contact RMS / max (N)',
                    'best lag (s)', 'RMS at it (N)', 'rendered in free space RMS (N)'],
                   [[arm, f'{f[arm]["contact_max_n"]:.2f}',
                     f'{f[arm]["rms_n"]:.3f} / {f[arm]["max_n"]:.3f}', f'{f[arm]["lag_s"]:.3f}',
                     f'{f[arm]["rms_at_lag_n"]:.3f}', f'{f[arm]["free_rms_n"]:.3f}']
                    for arm in ESD_HANDS]))
        g = results['esd']['grip']
        md += ('\nESD gripper force: the force rendered on the left gripper (per N at the jaws) '
               'against the held fold\'s force on the lifter\'s jaws, while ENABLED\n\n'
               + markdown_table(['held max (N)', 'rendered - held RMS / max (N)', 'best lag (s)',
                                 'RMS at it (N)', 'rendered while nothing held RMS (N)'],
                                [[f'{g["held_max_n"]:.2f}', f'{g["rms_n"]:.3f} / {g["max_n"]:.3f}',
                                  f'{g["lag_s"]:.3f}', f'{g["rms_at_lag_n"]:.3f}',
                                  f'{g["free_rms_n"]:.3f}']]))
    if 'delta' in results:
        t = results['delta']['tilt_max_rad']
        md += (f'\nDelta platform tilt (|roll, pitch|) max while ENABLED: measured '
               f'{t["measured"]:.4f} rad, setpoint {t["setpoint"]:.4f} rad; over the whole '
               f'session (engaging included): {t["measured_whole_session"]:.4f} rad\n')
    return Report('teleop_fidelity', results, md)


def run(robot: str, bag: Path, cycles: float, clock: str = 'lockstep',
        separate_processes: bool = False) -> int:
    """One recorded scripted session of a teleop, ending with the script."""
    if robot == 'esd':
        from esd_robot.launch.esd import NS, graph, parser
        nodes = graph(parser().parse_args(['--until-console-done', '--cycles', str(cycles),
                                           '--clock', clock]))
        regex = (rf'^{NS}/(console/(left|right)/measured_cp|lifter/(setpoint|measured)_cp|'
                 r'(lifter|dissector)/(tool/setpoint_js|actuators/measured_js|tissue/wrench)|'
                 r'lifter/tissue/grasp_js|console/left/gripper/servo_jf|'
                 r'console/(left|right)/servo_cf|teleop/current_state)$')
        timeout = 90.0 + 20.0 * cycles
    else:
        from delta_robot.launch.delta import NS, graph, parser
        nodes = graph(parser().parse_args(['--mode', 'teleop', '--motion', 'circle',
                                           '--clock', clock]))
        console = next(n for n in nodes if n.name == 'master_console')
        console.params.update({'cycles': cycles, 'exit_when_done': True})
        console.exit_ends_graph = True
        regex = rf'^{NS}/(console/left/measured_cp|setpoint_cp|measured_cp|' \
                r'teleop/current_state)$'
        timeout = 120.0 + 40.0 * cycles
    return record_run(nodes, bag, NS, regex, timeout, f'{robot} teleop session',
                      separate_processes)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--robots', nargs='+', choices=('esd', 'delta'), default=['esd', 'delta'])
    ap.add_argument('--cycles', type=float, default=1.0, help='circles of the scripted hand')
    ap.add_argument('--bags', type=Path, default=Path('build/teleop_fidelity'))
    ap.add_argument('--out', type=Path, default=Path('results'))
    ap.add_argument('--report-only', action='store_true', help='use the existing bags')
    ap.add_argument('--clock', choices=('lockstep', 'realtime'), default='lockstep')
    ap.add_argument('--separate-processes', action='store_true',
                    help='lockstep: a process per node or container, over DDS')
    ap.add_argument('--jobs', type=int, default=1, help='sessions run side by side')
    args = ap.parse_args(argv)
    bags = {robot: args.bags / f'{robot}_teleop' for robot in args.robots}
    runs = {f'{r} session': (lambda r=r, b=b: run(r, b, args.cycles, args.clock,
                                                  args.separate_processes))
            for r, b in bags.items()}
    return run_then_report(runs, lambda: report({r: session(r, b) for r, b in bags.items()}),
                           args.out, args.report_only, args.jobs)


if __name__ == '__main__':
    sys.exit(main())
