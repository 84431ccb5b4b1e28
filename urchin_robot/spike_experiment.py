"""The thesis's own experiment: one spike along the appendix script's trajectory (seed 001).

The trajectory exactly as the appendix script ("TRANSFER AND STANCE TRAJECTORY") computes it:
transfer over t_f = 10 s, z from -1.5 to +1.5 cm (quintic, at rest at both ends), y from
3 sqrt(3) cm through 4.2 cm at t_h = 5 s rising at 2 cm/s (so its top is later: 6.4 cm at
6.9 s) and back down (two quintics), x_e = 9 cm, 500 samples; then support for 3 s, z back
at 1 cm/s, 500 samples; through the inverse kinematics of Fig. 1.3 with k = r = 4 cm;
velocities by ``gradient(., 0.02)`` (the script's step, although its support samples are 6 ms
apart: kept, as the script has it); four 13 s cycles. The desired joints between samples
are interpolated linearly (Simulink's "From Workspace").

The spike: the equations-of-motion script's links (prism 0.01 kg with its centre at 2 cm,
cylinder 0.05 kg at 4 cm + d_3 / 2, link inertias 1e-15 kg m^2; urchin_robot.dynamics) in the
air, gravity along the spike frame's y. No actuator model and no sampling: the thesis's
Simulink model is continuous, and with link inertias of ~1e-4 kg m^2 the Table 5.1 gains
need a continuous (stiff) integration (scipy's Radau), not a sampled loop. Controllers, in
continuous form: PID with the gains of Table 5.1 (derivative on the error rate, an integral
state per joint), and Salisbury stiffness control, eq. 5.2 (urchin_robot.controller; the
thesis gives no K_px or K_v: the project's). Starts at rest on the desired trajectory.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from urchin_robot import dynamics
from urchin_robot.controller import PidGains, Stiffness, StiffnessGains
from urchin_robot.gait import quintic          # the script's data_mtrx \\ [...] (eq. 2.4)
from urchin_robot.kinematics import ik

K = R = 4e-2                       # the script's k and r
T_H, T_F, T_SUPPORT = 5.0, 10.0, 3.0
CYCLES = 4
JOINTS = ('theta_1', 'theta_2', 'd_3')


def at(a: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The quintic with coefficients a at the sample times t."""
    return sum(a[i] * t ** i for i in range(6))


def script_trajectory() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, q_d, q_d_dot) of the appendix script: (4000,), (4000, 3), (4000, 3)."""
    foot_zi, foot_zf = -1.5e-2, 1.5e-2
    foot_yi = foot_yf = 3 * np.sqrt(3) * 1e-2
    foot_yh, foot_x = 4.2e-2, 9e-2
    a_z = quintic(0.0, T_F, (foot_zi, 0, 0), (foot_zf, 0, 0))
    a_yl = quintic(0.0, T_H, (foot_yi, 0, 0), (foot_yh, 2e-2, 0))
    a_ys = quintic(T_H, T_F, (foot_yh, 2e-2, 0), (foot_yf, 0, 0))
    t = np.linspace(0.0, T_F, 500)
    z = at(a_z, t)
    y = np.concatenate([at(a_yl, t[:250]), at(a_ys, t[250:])])
    t_sup = np.linspace(0.0, T_SUPPORT, 500)
    z_sup = foot_zf - 1e-2 * t_sup
    feet = np.concatenate([np.column_stack([np.full(500, foot_x), y, z]),
                           np.column_stack([np.full(500, foot_x), np.full(500, foot_yf),
                                            z_sup])])
    q, ok = ik(feet, R, K)
    if not ok.all():
        raise ValueError('the script trajectory leaves the joint limits')
    qd = np.gradient(q, 0.02, axis=0)              # the script's gradient(., 0.02)
    t_cycle = np.concatenate([t, t[-1] + t_sup])
    period = T_F + T_SUPPORT
    tt = np.concatenate([t_cycle + c * period for c in range(CYCLES)])
    return tt, np.tile(q, (CYCLES, 1)), np.tile(qd, (CYCLES, 1))


@dataclass
class SpikeRun:
    t: np.ndarray
    q_d: np.ndarray
    q: np.ndarray

    def errors(self) -> dict[str, dict[str, float]]:
        e = self.q_d - self.q
        return {j: {'rms': float(np.sqrt(np.mean(e[:, i] ** 2))),
                    'max': float(np.abs(e[:, i]).max())} for i, j in enumerate(JOINTS)}


def simulate(controller: str, samples_hz: float = 100.0, t_end: float | None = None) -> SpikeRun:
    """One controller on the script's spike along the script's trajectory (up to ``t_end``,
    default its end); the state sampled at ``samples_hz`` for the figures and statistics."""
    t_d, q_des, qd_des = script_trajectory()
    t_end = t_d[-1] if t_end is None else min(t_end, t_d[-1])
    pid = PidGains()
    stiff = Stiffness(StiffnessGains(), np.full(3, np.inf), R, K)

    def desired(t: float) -> tuple[np.ndarray, np.ndarray]:
        return (np.array([np.interp(t, t_d, q_des[:, i]) for i in range(3)]),
                np.array([np.interp(t, t_d, qd_des[:, i]) for i in range(3)]))

    def rhs(t: float, x: np.ndarray) -> np.ndarray:
        q, w, z = x[0:3], x[3:6], x[6:9]
        qd, wd = desired(t)
        e = qd - q
        if controller == 'pid':                        # Table 5.1, continuous
            tau = pid.kp * e + pid.ki * z + pid.kd * (wd - w)
        else:                                          # eq. 5.2
            tau = stiff.joint_stiffness(q) @ e + stiff.g.k_v * (wd - w)
        acc = (tau - dynamics.coriolis_times_qdot(q, w, K) - dynamics.gravity(q, k=K)) \
            / dynamics.inertia(q, K)
        return np.concatenate([w, acc, e])

    x0 = np.concatenate([q_des[0], np.zeros(6)])
    t_out = np.arange(0.0, t_end, 1.0 / samples_hz)
    sol = solve_ivp(rhs, (0.0, t_end), x0, method='Radau', t_eval=t_out, rtol=1e-6,
                    atol=1e-9, max_step=0.01)
    if not sol.success:
        raise RuntimeError(f'{controller}: the integration failed: {sol.message}')
    q_d = np.column_stack([np.interp(sol.t, t_d, q_des[:, i]) for i in range(3)])
    return SpikeRun(sol.t, q_d, sol.y[0:3].T)


def report():
    """urchin_spike.{json,md,png}: desired and measured theta_1, theta_2, d_3 per controller
    (Figs. 5.2-5.4: stiffness, 5.6-5.8: PID), the RMS and maximum error of each joint."""
    from nodekit.bags.report import Report, markdown_table
    runs = {c: simulate(c) for c in ('pid', 'stiffness')}
    data = {'controllers': {c: r.errors() for c, r in runs.items()},
            'trajectory': {'t_h_s': T_H, 't_f_s': T_F, 'support_s': T_SUPPORT,
                           'cycles': CYCLES, 'x_e_m': 9e-2, 'stroke_m': 3e-2,
                           'y_velocity_at_t_h_m_s': 2e-2, 'k_m': K, 'r_m': R},
            'links': {'m_prism_kg': dynamics.M_PRISM, 'm_cylinder_kg': dynamics.M_CYL,
                      'c_prism_m': dynamics.C_PRISM, 'i_link_kg_m2': dynamics.I_LINK,
                      'gravity_m_s2': dynamics.GRAVITY},
            'gains': {'pid': {k: getattr(PidGains(), k).tolist() for k in ('kp', 'ki', 'kd')},
                      'stiffness': {'k_px': StiffnessGains().k_px.tolist(),
                                    'k_v': StiffnessGains().k_v.tolist()}}}
    rows = [[c, j, f"{e[j]['rms']:.5f}", f"{e[j]['max']:.5f}"]
            for c, e in data['controllers'].items() for j in JOINTS]
    md = ("One spike along the appendix script's trajectory (t_h = 5 s, t_f = 10 s, 3 s "
          'support, x_e = 9 cm, four cycles), the script\'s links, continuous control: error '
          'desired - measured (rad, m)\n\n'
          + markdown_table(['controller', 'joint', 'RMS', 'max'], rows))
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, 2, figsize=(12, 8), sharex=True)
    for col, (c, r) in enumerate(runs.items()):
        for row, name in enumerate(JOINTS):
            ax = axes[row, col]
            ax.plot(r.t, r.q_d[:, row], 'k-', lw=0.8, label=f'{name} desired')
            ax.plot(r.t, r.q[:, row], lw=0.8, label=f'{name} measured')
            ax.set_ylabel(f"{name} [{'m' if name == 'd_3' else 'rad'}]")
            if row == 0:
                ax.set_title(c)
            ax.legend(fontsize=7, loc='upper right')
        axes[-1, col].set_xlabel('t [s]')
    fig.tight_layout()
    return Report('urchin_spike', data, md, {'urchin_spike': fig})
