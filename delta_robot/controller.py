"""The muscle servo drive of the six arms (seed 002, section 3.3; refs [1, 22] there).

Inputs per arm: present angle q, prescribed angle q_d, the two measured muscle tensions;
output: the two valve voltages. Position PID (with a filtered derivative and conditional
integration as anti-windup) -> drive torque tau; antagonistic distribution with a
co-contraction (stiffness) term: T_1,2 = (T_sum +/- tau / r_p) / 2, each at least T_min;
the pressure that gives each tension by the inverse Tondu-Lopez model at the present
contraction, corrected by tension feedback; voltages clamped to 0-10 V. Vectorised over
the six arms.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nodekit.arrays import clip
from delta_robot import servo_step as ss
from delta_robot.kinematics import Geometry
from delta_robot.muscle_model import DahlFriction, MuscleModel, pressure_for_force
from delta_robot.parameters import default_geometry
from delta_robot.payload_estimate import PayloadEstimate
from delta_robot.statics import GravityFeedForward
from delta_robot.trajectories import NOMINAL

# The servo's own model of its muscles (one model for the type, all twelve): identified from a
# recorded run of the rig by ``python -m delta_robot.identification`` (results/
# delta_muscle_fit.json), the way a lab fits its rig; never the mock's parameters.
NOMINAL_MUSCLE = MuscleModel(c0=0.002823, c1=-0.008946, c2=-0.001731, friction_n=5.12,
                             friction_per_bar=2.57, dahl_stiffness_n_per_m=3e5)


@dataclass
class ServoParams:
    kp: float = 40.0                  # N m / rad
    ki: float = 100.0                 # N m / (rad s)
    kd: float = 0.4                   # N m s / rad
    derivative_filter_s: float = 0.004
    cocontraction_n: float = 900.0    # T_1 + T_2: the stiffness term
    min_tension_n: float = 40.0
    # tension feedback: it corrects the twelve muscles' difference from the identified model
    # and their friction's wander (on the mock, 1d_x_alpha without load, lockstep: l 1.84 mm
    # at 300, 1.21 at 800; at 1500 two loaded rows oscillate: docs/fidelity.md)
    force_gain_pa_per_n: float = 800.0
    # and its integral, per muscle: what the one identified model (pooled over the twelve)
    # misses of each muscle and valve as built, their unit spread, which the proportional
    # term, held below the valves' lag, leaves a third of; it settles in ~0.06 s (1 / (this
    # x ~8e-4 N/Pa)). Frozen while the tensions are stale or that drive saturates, at most
    # servo_step.FORCE_INT_LIMIT of p_max. What it buys: make experiment-delta-sensitivity
    force_integral_pa_per_n_s: float = 20000.0
    integral_limit: float = 0.05      # rad s: the integral torque is at most ki * this
    # while an arm's prescribed angle stands still (|q_d_dot| < hold_speed) the integral
    # gain is ki_hold: a hold integrates the braid friction's static error out in about a
    # second, while moving arms keep ki (more integral there hunts against the friction)
    ki_hold: float = 250.0            # N m / (rad s)
    hold_speed_rad_s: float = 1e-3
    # feed-forward from the prescribed motion (q_d_dot, and q_d_ddot by filtered difference)
    inertia_ff: float = 0.02          # N m s^2 / rad
    # the platform's weight at the drives from the nominal masses (delta_robot.statics), a
    # scale 0 (off) .. 1; the payload is what the lab says it mounted (the seed's loaded runs:
    # the servo not told, 0)
    gravity_ff: float = 1.0
    platform_mass_kg: float = 0.8     # the platform and passive links, weighed
    arm_mass_kg: float = 0.1          # 12 mm aluminium tube (seed)
    payload_kg: float = 0.0
    # the payload it was not told of, learnt from the position integral (delta_robot.
    # payload_estimate): the part of the integral's weight component moved per second into
    # the estimated mass, 0 (off); the estimate stays within -half the platform .. this
    payload_adapt_per_s: float = 1.0
    payload_max_kg: float = 3.0
    viscous_ff: float = 0.05          # N m s / rad
    friction_ff: float = 0.0          # N m, times tanh(q_d_dot / friction_ff_speed)
    friction_ff_speed: float = 0.02   # rad / s
    # model-based friction compensation: the braid friction of each muscle predicted with the
    # Dahl model (delta_robot.devices.muscle) from the prescribed motion and the commanded
    # pressure, and subtracted from the tension the static model is asked for; the scale is
    # 0 (off) .. 1 (the identified friction)
    friction_model: float = 1.0
    accel_filter_s: float = 0.02
    accel_limit: float = 5.0          # rad/s^2: the estimated q_d_ddot is clipped to this
    max_speed_rad_s: float = 0.5      # the prescribed angle is rate limited: no jumps
    jump_rad: float = 0.05            # a measured step this large restarts the rate limiter
    # the prescribed angle advanced by the loop + valve lag: 0, with the gravity feed-forward
    # (without it 0.02 s made up the lag of the weight the integral tracked)
    lead_s: float = 0.0
    u_max_v: float = 10.0
    # the drive's design (the drawings): pulley, muscle rest length and pre-contraction
    pulley_diameter_m: float = 0.06366
    rest_length_m: float = 0.40
    eps0: float = 0.12
    q_mid: float = -math.pi / 6
    p_max_pa: float = 6e5             # the pressure at 10 V (the supply setting)
    valve_dead_zone_v: float = 0.1    # the valves' datasheet dead zone, compensated


class MuscleServo:
    """The law of six drives and its state. ``step`` runs it compiled
    (delta_robot.servo_step); ``step_reference`` is the same law in numpy, its readable form
    (test_delta_kinematics holds the two to each other)."""

    def __init__(self, p: ServoParams, muscle: MuscleModel = NOMINAL_MUSCLE, n: int = 6,
                 geometry: Geometry | None = None) -> None:
        self.p, self.muscle = p, muscle
        self.gravity = GravityFeedForward(geometry or default_geometry(), NOMINAL)
        self.payload = PayloadEstimate()
        self._tau_ff = np.zeros(n)                # the gravity feed-forward of the last refresh
        self.integral = np.zeros(n)               # N m
        self.derivative = np.zeros(n)
        self.last_error = np.zeros(n)
        self.last_qd_dot = np.zeros(n)
        self.have = np.zeros(3, dtype=np.int64)   # servo_step.HAVE_*: the state that exists
        self._q_cmd = np.zeros(n)                 # the rate-limited prescribed angle
        self._last_q = np.zeros(n)
        self.qd_ddot = np.zeros(n)
        self.u = np.zeros(2 * n)
        self.saturated = np.zeros(n, dtype=bool)
        self.friction = DahlFriction(2 * n, muscle)
        self._pressure = np.full(2 * n, 0.5 * p.p_max_pa)
        self.tension_integral = np.zeros(2 * n)   # Pa, per muscle
        self._side_rp = np.tile([-1.0, 1.0], n) * 0.5 * p.pulley_diameter_m
        self._mus = np.column_stack([np.broadcast_to(np.asarray(v, dtype=float), (2 * n,))
                                     for v in (muscle.c0, muscle.c1, muscle.c2,
                                               muscle.friction_n, muscle.friction_per_bar,
                                               muscle.dahl_stiffness_n_per_m)])
        self._none = np.zeros(n)

    @property
    def q_cmd(self) -> np.ndarray | None:
        return self._q_cmd if self.have[ss.HAVE_Q_CMD] else None

    def reset(self) -> None:
        self.gravity.reset()
        self.payload.reset()
        self.integral[:] = 0.0
        self.derivative[:] = 0.0
        self.have[:] = 0

    def step(self, dt: float, q: np.ndarray, q_d: np.ndarray, tension: np.ndarray,
             qd_dot: np.ndarray | None = None, q_dot: np.ndarray | None = None) -> np.ndarray:
        """Twelve valve voltages (drive0 muscle1, drive0 muscle2, ...) from the present and
        prescribed angles, the measured tensions, the prescribed velocity and the measured
        velocity (if given, the derivative term uses it instead of differencing the error:
        robust to control steps that arrive in bursts)."""
        p = self.p
        prm = np.array([getattr(p, name) for name in ss.PARAMS], dtype=float)
        u = np.empty_like(self.u)
        f = np.asarray
        ss.servo_step(float(dt), f(q, dtype=float), f(q_d, dtype=float),
                      f(tension, dtype=float),
                      self._none if qd_dot is None else f(qd_dot, dtype=float), qd_dot is not None,
                      self._none if q_dot is None else f(q_dot, dtype=float), q_dot is not None,
                      prm, self._mus, self._side_rp, self.have, self._q_cmd, self._last_q,
                      self.integral, self.derivative, self.last_error, self.last_qd_dot,
                      self.qd_ddot, self.saturated, self.friction.force, self._pressure,
                      self.tension_integral, self.gravity_torque(dt, self.reference(q)), u)
        self.u = u
        return u

    def reference(self, q: np.ndarray) -> np.ndarray:
        """The rate-limited prescribed angles of the last step (the present ones before it)."""
        return self._q_cmd if self.have[ss.HAVE_Q_CMD] else np.asarray(q, dtype=float)

    def gravity_torque(self, dt: float, q: np.ndarray) -> np.ndarray:
        """The gravity feed-forward for this step: the nominal platform's weight at the
        drives at the prescribed angles ``q`` (a feed-forward: at the measured ones it would
        close a loop around the platform's lateral swing), refreshed every 20 ms, scaled by
        ``gravity_ff``; the masses and the scale as they are now (a live change takes effect
        at the next refresh), plus the payload it has estimated (at each refresh, from the
        integral)."""
        p, g, est = self.p, self.gravity, self.payload
        if p.gravity_ff <= 0.0:
            return self._none
        tau = g.update(dt, q, p.platform_mass_kg + p.payload_kg, p.arm_mass_kg)
        if g.fresh:
            est.transfer(g.period_s, self.integral, g.per_kg, p.gravity_ff,
                         p.ki * p.integral_limit, p.payload_adapt_per_s,
                         -0.5 * p.platform_mass_kg, p.payload_max_kg)
            self._tau_ff = p.gravity_ff * (tau + est.kg * g.per_kg)
        return self._tau_ff

    def step_reference(self, dt: float, q: np.ndarray, q_d: np.ndarray, tension: np.ndarray,
                       qd_dot: np.ndarray | None = None,
                       q_dot: np.ndarray | None = None) -> np.ndarray:
        """:meth:`step` in numpy (the law as written; ~80 us a step)."""
        p, have = self.p, self.have
        r_p = 0.5 * p.pulley_diameter_m
        tau_ff = self.gravity_torque(dt, self.reference(q))      # before this step's limit
        # rate limit: starting from the present angle, the prescribed one is approached at
        # most at max_speed (a step or a start far from the setpoint never saturates the
        # valves); while limiting, the limiter's own velocity is the feed-forward
        if not have[ss.HAVE_Q_CMD] or float(np.abs(q - self._last_q).max()) > p.jump_rad:
            # start, or the measurement jumped (the driver's initial values replaced by the
            # first frames): approach the prescribed angle from where the arm really is
            self._q_cmd[:] = q
            self.integral[:] = 0.0
            have[ss.HAVE_Q_CMD] = 1
        self._last_q[:] = q
        gap = q_d - self._q_cmd
        step = clip(gap, -p.max_speed_rad_s * dt, p.max_speed_rad_s * dt)
        limited = np.abs(gap) > np.abs(step) + 1e-12
        self._q_cmd[:] = np.where(limited, self._q_cmd + step, q_d)
        q_d = self._q_cmd.copy()
        if qd_dot is not None:
            qd_dot = np.where(limited, step / dt if dt > 0 else 0.0, qd_dot)
            q_d = q_d + p.lead_s * qd_dot       # first-order prediction over the pneumatic lag
        e = q_d - q
        if q_dot is not None:
            rate = (qd_dot if qd_dot is not None else 0.0) - q_dot
            a = dt / (p.derivative_filter_s + dt)
            self.derivative += a * (rate - self.derivative)
        elif have[ss.HAVE_ERROR] and dt > 0:
            a = dt / (p.derivative_filter_s + dt)
            self.derivative += a * ((e - self.last_error) / dt - self.derivative)
        self.last_error[:] = e
        have[ss.HAVE_ERROR] = 1
        # conditional integration: not while that arm's valves are saturated. The integral
        # is kept as a torque, so a change of gain (hold <-> moving) never bumps it
        grow = ~self.saturated | (np.sign(e) != np.sign(self.integral))
        ki = p.ki if qd_dot is None else np.where(np.abs(qd_dot) < p.hold_speed_rad_s,
                                                  p.ki_hold, p.ki)
        limit = p.ki * p.integral_limit
        self.integral[:] = np.where(grow, clip(self.integral + ki * e * dt, -limit, limit),
                                    self.integral)
        tau = p.kp * e + self.integral + p.kd * self.derivative + tau_ff
        if qd_dot is not None:
            if have[ss.HAVE_QD_DOT] and dt > 0:
                a = dt / (p.accel_filter_s + dt)
                self.qd_ddot += a * ((qd_dot - self.last_qd_dot) / dt - self.qd_ddot)
                clip(self.qd_ddot, -p.accel_limit, p.accel_limit, out=self.qd_ddot)
            self.last_qd_dot[:] = qd_dot
            have[ss.HAVE_QD_DOT] = 1
            tau = tau + p.inertia_ff * self.qd_ddot + p.viscous_ff * qd_dot + \
                p.friction_ff * np.tanh(qd_dot / p.friction_ff_speed)
        half = 0.5 * tau / r_p
        t1 = np.maximum(0.5 * p.cocontraction_n + half, p.min_tension_n)
        t2 = np.maximum(0.5 * p.cocontraction_n - half, p.min_tension_n)
        t_d = np.column_stack((t1, t2)).ravel()
        d = r_p * (q - p.q_mid) / p.rest_length_m
        eps = np.column_stack((p.eps0 + d, p.eps0 - d)).ravel()
        t_static = t_d
        if p.friction_model > 0.0 and qd_dot is not None:
            # muscle 1 lengthens as q falls: its lengthening velocity is -r_p q_dot
            f = self.friction.step(dt, self._side_rp * np.repeat(qd_dot, 2), self._pressure)
            t_static = np.maximum(t_d - p.friction_model * f, 0.0)
        pressure = pressure_for_force(self.muscle, t_static, eps, p.p_max_pa)
        self._pressure[:] = pressure
        err_t = t_d - tension
        if p.force_integral_pa_per_n_s > 0.0:
            grow = np.repeat(~self.saturated, 2) | \
                (np.sign(err_t) != np.sign(self.tension_integral))
            lim = ss.FORCE_INT_LIMIT * p.p_max_pa
            self.tension_integral[:] = np.where(
                grow, clip(self.tension_integral + p.force_integral_pa_per_n_s * err_t * dt,
                           -lim, lim), self.tension_integral)
        pressure = pressure + p.force_gain_pa_per_n * err_t + self.tension_integral
        # the valve's nominal map inverted: its dead zone at the bottom of the range
        dz = p.valve_dead_zone_v
        u = np.where(pressure > 0.0, dz + pressure / p.p_max_pa * (p.u_max_v - dz), 0.0)
        self.u = clip(u, 0.0, p.u_max_v)
        sat = (self.u != u).reshape(-1, 2)
        self.saturated[:] = sat.any(axis=1)
        return self.u


def between_frames(t_ns: int, q: np.ndarray, q_dot: np.ndarray | None, period_ns: int,
                   n: int) -> list[tuple[int, np.ndarray]]:
    """The control steps of one encoder frame stamped ``t_ns``: ``n`` steps, at t + j
    period / n (j = 0 .. n - 1, until the next frame is due), each on the frame's angles
    carried forward linearly with its velocity (seed 002, section 3.3: the serial block's
    "linear extrapolation of values, which enables the control system to operate at a
    higher computation frequency than the data reception frequency"). Without a velocity
    the angles hold."""
    h = period_ns // n
    q = np.asarray(q, dtype=float)
    if q_dot is None:
        return [(t_ns + j * h, q) for j in range(n)]
    return [(t_ns + j * h, q + q_dot * (j * h * 1e-9)) for j in range(n)]
