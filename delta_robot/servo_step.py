"""The muscle servo law of delta_robot.controller, compiled: one control step of the six
drives (the servo runs it at 1 kHz, two steps per encoder frame).

``controller.MuscleServo.step_reference`` is the same law in numpy, the readable form; numpy
costs ~80 us a step on these 6- and 12-vectors (its per-call overhead), the compiled step a
few microseconds. test_delta_kinematics holds the two to each other.
"""
from __future__ import annotations

import math

import numba
import numpy as np

# the scalars of ``prm``, in this order (MuscleServo packs them from its ServoParams)
PARAMS = ('kp', 'ki', 'kd', 'derivative_filter_s', 'cocontraction_n', 'min_tension_n',
          'force_gain_pa_per_n', 'integral_limit', 'ki_hold', 'hold_speed_rad_s',
          'inertia_ff', 'viscous_ff', 'friction_ff', 'friction_ff_speed', 'friction_model',
          'accel_filter_s', 'accel_limit', 'max_speed_rad_s', 'jump_rad', 'lead_s',
          'u_max_v', 'pulley_diameter_m', 'rest_length_m', 'eps0', 'q_mid', 'p_max_pa',
          'valve_dead_zone_v', 'force_integral_pa_per_n_s')
(KP, KI, KD, DER_S, COCON, MIN_T, FORCE_GAIN, INT_LIMIT, KI_HOLD, HOLD_SPEED, INERTIA_FF,
 VISCOUS_FF, FRICTION_FF, FRICTION_FF_SPEED, FRICTION_MODEL, ACCEL_S, ACCEL_LIMIT, MAX_SPEED,
 JUMP, LEAD, U_MAX, PULLEY, REST, EPS0, Q_MID, P_MAX, DEAD_ZONE, FORCE_INT) = range(len(PARAMS))
# the tension integral corrects a muscle's pressure by at most this part of p_max
FORCE_INT_LIMIT = 0.2
# the columns of ``mus``: the servo's model of each muscle
C0, C1, C2, F_N, F_BAR, SIGMA = range(6)
# the flags of ``have``: the state that may be missing
HAVE_Q_CMD, HAVE_ERROR, HAVE_QD_DOT = range(3)


@numba.njit(cache=True)
def _sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@numba.njit(cache=True)
def servo_step(dt, q, q_d_in, tension, qd_dot_in, use_qd_dot, q_dot, use_q_dot, prm, mus,
               side_rp, have, q_cmd, last_q, integral, derivative, last_error, last_qd_dot,
               qd_ddot, saturated, friction, pressure_state, tension_integral, tau_ff,
               u_out):  # pragma: no cover
    """One step of the law (every state array in place; ``tau_ff``: the torques added
    whatever the motion, the gravity feed-forward; ``u_out``: the twelve voltages)."""
    n = q.shape[0]
    r_p = 0.5 * prm[PULLEY]
    jumped = False
    for i in range(n):
        if abs(q[i] - last_q[i]) > prm[JUMP]:
            jumped = True
    if have[HAVE_Q_CMD] == 0 or jumped:
        for i in range(n):
            q_cmd[i] = q[i]
            integral[i] = 0.0
        have[HAVE_Q_CMD] = 1
    qd = np.empty(n)
    qd_dot = np.empty(n)
    e = np.empty(n)
    lim = prm[MAX_SPEED] * dt
    for i in range(n):
        last_q[i] = q[i]
        gap = q_d_in[i] - q_cmd[i]
        step = min(max(gap, -lim), lim)
        limited = abs(gap) > abs(step) + 1e-12
        q_cmd[i] = q_cmd[i] + step if limited else q_d_in[i]
        qd[i] = q_cmd[i]
        if use_qd_dot:
            qd_dot[i] = (step / dt if dt > 0 else 0.0) if limited else qd_dot_in[i]
            qd[i] = qd[i] + prm[LEAD] * qd_dot[i]
        else:
            qd_dot[i] = 0.0
        e[i] = qd[i] - q[i]
    a_der = dt / (prm[DER_S] + dt)
    a_acc = dt / (prm[ACCEL_S] + dt)
    limit = prm[KI] * prm[INT_LIMIT]
    tau = np.empty(n)
    for i in range(n):
        if use_q_dot:
            rate = (qd_dot[i] if use_qd_dot else 0.0) - q_dot[i]
            derivative[i] += a_der * (rate - derivative[i])
        elif have[HAVE_ERROR] == 1 and dt > 0:
            derivative[i] += a_der * ((e[i] - last_error[i]) / dt - derivative[i])
        last_error[i] = e[i]
        grow = (not saturated[i]) or (_sign(e[i]) != _sign(integral[i]))
        ki = prm[KI]
        if use_qd_dot and abs(qd_dot[i]) < prm[HOLD_SPEED]:
            ki = prm[KI_HOLD]
        if grow:
            integral[i] = min(max(integral[i] + ki * e[i] * dt, -limit), limit)
        tau[i] = prm[KP] * e[i] + integral[i] + prm[KD] * derivative[i] + tau_ff[i]
        if use_qd_dot:
            if have[HAVE_QD_DOT] == 1 and dt > 0:
                qd_ddot[i] += a_acc * ((qd_dot[i] - last_qd_dot[i]) / dt - qd_ddot[i])
                qd_ddot[i] = min(max(qd_ddot[i], -prm[ACCEL_LIMIT]), prm[ACCEL_LIMIT])
            last_qd_dot[i] = qd_dot[i]
            tau[i] = tau[i] + prm[INERTIA_FF] * qd_ddot[i] + prm[VISCOUS_FF] * qd_dot[i] + \
                prm[FRICTION_FF] * math.tanh(qd_dot[i] / prm[FRICTION_FF_SPEED])
    have[HAVE_ERROR] = 1
    if use_qd_dot:
        have[HAVE_QD_DOT] = 1
    dz, u_max, p_max = prm[DEAD_ZONE], prm[U_MAX], prm[P_MAX]
    for i in range(n):
        half = 0.5 * tau[i] / r_p
        d = r_p * (q[i] - prm[Q_MID]) / prm[REST]
        sat = False
        for s in range(2):
            m = 2 * i + s
            t_d = max(0.5 * prm[COCON] + (half if s == 0 else -half), prm[MIN_T])
            eps = prm[EPS0] + (d if s == 0 else -d)
            t_static = t_d
            if prm[FRICTION_MODEL] > 0.0 and use_qd_dot:
                v = side_rp[m] * qd_dot[i]
                fc = max(mus[m, F_N] + mus[m, F_BAR] * pressure_state[m] * 1e-5, 1e-6)
                f_ss = fc * _sign(v)
                f = f_ss + (friction[m] - f_ss) * math.exp(-mus[m, SIGMA] * abs(v) * dt / fc)
                friction[m] = f
                t_static = max(t_d - prm[FRICTION_MODEL] * f, 0.0)
            gain = max(mus[m, C0] + eps * (mus[m, C1] + eps * mus[m, C2]), 1e-9)
            p = min(max(t_static / gain, 0.0), p_max)
            pressure_state[m] = p
            err_t = t_d - tension[m]
            if prm[FORCE_INT] > 0.0 and ((not saturated[i])
                                         or _sign(err_t) != _sign(tension_integral[m])):
                ti = tension_integral[m] + prm[FORCE_INT] * err_t * dt
                tension_integral[m] = min(max(ti, -FORCE_INT_LIMIT * p_max),
                                          FORCE_INT_LIMIT * p_max)
            p = p + prm[FORCE_GAIN] * err_t + tension_integral[m]
            u = dz + p / p_max * (u_max - dz) if p > 0.0 else 0.0
            uc = min(max(u, 0.0), u_max)
            u_out[m] = uc
            if uc != u:
                sat = True
        saturated[i] = sat
