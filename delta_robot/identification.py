"""Identification of the servo's muscle model from a recorded run of the rig, as a lab fits its own.

``python -m delta_robot.identification [--bag BAG] [--out results]`` records (unless given a
bag) an excitation run of the Delta graph in lockstep: the tracking program on the
trajectories in EXCITATION, which sweep every arm through its range in both directions,
with the valve commands, the measured tensions and the encoder angles recorded. From the
bag alone (what a lab has: the commands it sent and what its sensors read), it fits the
static Tondu-Lopez model in its linear form and the braid friction,

    T = P (c0 + c1 eps + c2 eps^2) + sign(v) (friction_n + friction_per_bar P / 1 bar)

by least squares over all twelve muscles (one model for the type), with P the pressure the
valves' datasheet model gives for the command (dead zone, 10 V = the supply setting, first
order lag and dead time), eps and the lengthening velocity v from the drive's design
(pulley, rest length, pre-contraction) and the measured angle. It writes
results/delta_muscle_fit.{json,md}: the values of delta_robot.controller.NOMINAL_MUSCLE
(test_delta_kinematics checks they agree). The Dahl pre-sliding stiffness is not
identifiable at these speeds; the servo keeps the literature's value.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from delta_robot.controller import ServoParams
from delta_robot.launch.delta import NS, graph, parser as launch_parser
from delta_robot.parameters import MUSCLES
from nodekit.bags.report import RunRefused, decoded
from nodekit.experiment import record_run, set_params
from nodekit.stamps import stamp_to_s

EXCITATION = ('1d_z_gamma', '1d_x_alpha', '1d_y_beta', '2d_alpha_beta')
COMMAND, FORCE, ANGLES = f'{NS}/valves/command', f'{NS}/muscles/measured_force', \
    f'{NS}/actuators/measured_js'
# the valves' datasheet (what the lab knows of them, not the mock's units)
VALVE_TAU_S, VALVE_DELAY_S = 0.012, 0.002
MIN_SPEED_M_S = 2e-3        # friction is fitted where the muscle slides, not in pre-sliding


def record(bag: Path, seed: int = 0, overrides: list[str] = ()) -> int:
    args = launch_parser().parse_args(['--mode', 'tracking', '--payload', '0', '--periods', '1',
                                       '--until-done', '--trajectories', *EXCITATION])
    nodes = graph(args)
    set_params(nodes, [f'mock_delta.seed={seed}', *overrides])
    regex = rf'^{NS}/(valves/command|muscles/measured_force|actuators/measured_js)$'
    return record_run(nodes, bag, NS, regex, 600.0, 'identification run')


def samples(bag: Path, p: ServoParams = ServoParams()) -> dict[str, np.ndarray]:
    """Per valve command: the modelled pressure P, contraction eps, lengthening velocity v and
    the measured tension T, each (n, 12)."""
    s = decoded(bag, [COMMAND, FORCE, ANGLES])
    for topic in (COMMAND, FORCE, ANGLES):
        if not s[topic]:
            raise RunRefused(f'{bag}: no {topic} messages')
    cmd = sorted((stamp_to_s(m.header.stamp), np.array(m.effort)) for _, m in s[COMMAND]
                 if list(m.name) == MUSCLES)
    tc = np.array([t for t, _ in cmd])
    u = np.array([x for _, x in cmd])
    frc = sorted((stamp_to_s(m.header.stamp), np.array(m.effort)) for _, m in s[FORCE])
    tf, tension = np.array([t for t, _ in frc]), np.array([x for _, x in frc])
    ang = sorted((stamp_to_s(m.header.stamp), np.array(m.position), np.array(m.velocity))
                 for _, m in s[ANGLES])
    ta = np.array([t for t, _, _ in ang])
    q, qdot = np.array([x for _, x, _ in ang]), np.array([v for _, _, v in ang])
    # the valve's datasheet model: dead zone, gain, then the lag behind the dead time,
    # integrated over the command sequence (the command holds until the next)
    dz = p.valve_dead_zone_v
    p_cmd = np.clip((u - dz) / (p.u_max_v - dz), 0.0, 1.0) * p.p_max_pa
    pressure = np.empty_like(p_cmd)
    x = p_cmd[0].copy()
    for k in range(len(tc)):
        dt = tc[k] - tc[k - 1] if k else 0.0
        target = p_cmd[np.searchsorted(tc, tc[k] - VALVE_DELAY_S, side='right') - 1]
        x += (1.0 - np.exp(-dt / VALVE_TAU_S)) * (target - x)
        pressure[k] = x
    at = lambda ts, ys: np.column_stack([np.interp(tc, ts, ys[:, j])     # noqa: E731
                                         for j in range(ys.shape[1])])
    q_c, qd_c, t_c = at(ta, q), at(ta, qdot), at(tf, tension)
    r_p = 0.5 * p.pulley_diameter_m
    d = r_p * (q_c - p.q_mid) / p.rest_length_m
    eps = np.stack([p.eps0 + d, p.eps0 - d], axis=2).reshape(len(tc), 12)
    v = np.stack([-r_p * qd_c, r_p * qd_c], axis=2).reshape(len(tc), 12)
    return {'P': pressure, 'eps': eps, 'v': v, 'T': t_c, 't': tc}


def fit(data: dict[str, np.ndarray]) -> dict:
    """Least squares for (c0, c1, c2, friction_n, friction_per_bar) over all muscles."""
    P, eps, v, T = (data[k].ravel() for k in ('P', 'eps', 'v', 'T'))
    sliding = np.abs(v) > MIN_SPEED_M_S
    sgn = np.where(sliding, np.sign(v), 0.0)
    keep = (P > 0.2 * P.max()) & (T > 0.0)        # the muscle pulls, away from the dead zone
    a = np.column_stack([P, P * eps, P * eps ** 2, sgn, sgn * P * 1e-5])[keep]
    sol, *_ = np.linalg.lstsq(a, T[keep], rcond=None)
    resid = T[keep] - a @ sol
    names = ('c0', 'c1', 'c2', 'friction_n', 'friction_per_bar')
    return {'model': dict(zip(names, map(float, sol))), 'samples': int(keep.sum()),
            'sliding_samples': int((keep & sliding).sum()),
            'rms_residual_n': float(np.sqrt(np.mean(resid ** 2))),
            'tension_range_n': [float(T[keep].min()), float(T[keep].max())]}


def against_rig(model: dict, seed: int) -> dict[str, float]:
    """The fitted static gain over the rig's own mean muscle (the mock's units drawn for
    ``seed``; what only the mock's developer can know), at contractions 0.07 .. 0.17."""
    from delta_robot.plant import PlantParams
    rig = [m.model() for m in PlantParams().units(np.random.default_rng([seed, 1])).muscles]
    out = {}
    for eps in (0.07, 0.10, 0.12, 0.15, 0.17):
        true = np.mean([m.c0 + eps * (m.c1 + eps * m.c2) for m in rig])
        fitted = model['c0'] + eps * (model['c1'] + eps * model['c2'])
        out[f'{eps:.2f}'] = float(fitted / true - 1.0)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--bag', type=Path, help='a recorded run (default: record one)')
    ap.add_argument('--bags', type=Path, default=Path('bags'))
    ap.add_argument('--out', type=Path, default=Path('results'))
    ap.add_argument('--set', nargs='+', default=[], metavar='NODE.PARAM=VALUE',
                    help='change node parameters for the excitation run')
    args = ap.parse_args(argv)
    bag = args.bag
    if bag is None:
        bag = args.bags / 'delta_identification'
        if record(bag, 0, args.set) != 0:
            print('[identification] the run failed (its errors are above)', file=sys.stderr)
            return 1
    try:
        result = fit(samples(bag))
    except RunRefused as err:
        print(f'[identification] {err}', file=sys.stderr)
        return 1
    result['bag'] = str(bag)
    result['excitation'] = list(EXCITATION)
    result['gain_error_vs_rig_seed0'] = against_rig(result['model'], 0)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / 'delta_muscle_fit.json').write_text(json.dumps(result, indent=2) + '\n')
    m = result['model']
    md = ('Servo muscle model identified from a recorded excitation run (trajectories '
          f"{', '.join(EXCITATION)}; {result['samples']} samples x muscle, all twelve)\n\n"
          '| c0 m^2 | c1 m^2 | c2 m^2 | friction N | friction N/bar | RMS residual N |\n'
          '|---|---|---|---|---|---|\n'
          f"| {m['c0']:.6f} | {m['c1']:.6f} | {m['c2']:.6f} | {m['friction_n']:.2f} | "
          f"{m['friction_per_bar']:.2f} | {result['rms_residual_n']:.1f} |\n\n"
          'Its static gain against the mock rig\'s own mean muscle (noise seed 0), by '
          'contraction: ' + ', '.join(f'{k}: {100.0 * v:+.1f} %' for k, v in
                                      result['gain_error_vs_rig_seed0'].items()) + '\n')
    (args.out / 'delta_muscle_fit.md').write_text(md)
    print(md)
    return 0


if __name__ == '__main__':
    sys.exit(main())
