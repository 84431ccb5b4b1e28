"""The ESD arm's statics: tip force <-> motor torques through the tip's Jacobian per motor.

J_phi (3x3, mm/rad) is the tip's motion per angle of the insertion, bend_x and bend_y motors:
the insertion on its lead screw, the pairs through the drum and the wire offset (theta_i =
u_i / d, u_i = drum radius * phi_i) into the section's position Jacobian (A20,
``kinematics.jacobian_position``). A tip force F loads the motors with J_phi^T F; the motors'
drive torques that hold it say F = -(J_phi^T)^-1 tau. The mock's plant uses the first with
its true build, the teleop's force feedback the second with its own nominal one.
"""
from __future__ import annotations

import numpy as np

from . import kinematics as kin
from .actuation import Transmission, WireGeometry


def tip_per_motor(theta: np.ndarray, geom: WireGeometry, tr: Transmission) -> np.ndarray:
    """J_phi (3x3, mm/rad): the tip's motion per angle of the insertion, bend_x and bend_y
    motors: the section's position Jacobian (A20) through the wire map's (A18) and the
    drum's; the insertion on its lead screw (both transmission maps are linear)."""
    j = np.empty((3, 3))
    j[:, 0] = (0.0, 0.0, tr.insertion_from_motor(1.0))
    j[:, 1:] = kin.jacobian_position(theta, geom.s_mm) @ geom.jacobian * tr.pair_from_motor(1.0)
    return j


def motor_loads(theta: np.ndarray, geom: WireGeometry, tr: Transmission,
                force_n: np.ndarray) -> np.ndarray:
    """The torque (N m) a tip force ``force_n`` puts on the insertion, bend_x and bend_y
    motors: J_phi^T F (N mm -> N m)."""
    return tip_per_motor(theta, geom, tr).T @ np.asarray(force_n) * 1e-3


def tip_force_from_efforts(theta: np.ndarray, geom: WireGeometry, tr: Transmission,
                           efforts: np.ndarray) -> np.ndarray:
    """The tip force (N) that the motors' drive torques ``efforts`` (N m: insertion, bend_x,
    bend_y) hold against, F = -(J_phi^T)^-1 tau, on a model's geometry and transmission
    (its own nominal ones: the force feedback's estimate). Zero where J_phi is singular."""
    j = tip_per_motor(theta, geom, tr)
    try:
        return -np.linalg.solve(j.T, np.asarray(efforts, dtype=float) * 1e3)
    except np.linalg.LinAlgError:
        return np.zeros(3)


def grip_force_from_efforts(efforts: np.ndarray, jaw_length_mm: float) -> float:
    """The force (N) at the jaws' tips that the upper and lower jaw drives' torques
    ``efforts`` (N m, friction taken off) hold apart: each jaw's drive closes it against
    F * jaw_length (the upper towards -, the lower towards +), F = (tau_lower - tau_upper) /
    (2 L); on a model's own jaw length."""
    tau_upper, tau_lower = (float(x) for x in efforts)
    return (tau_lower - tau_upper) / (2.0 * jaw_length_mm * 1e-3)


def friction_compensated(tau: np.ndarray, omega: np.ndarray, coulomb: np.ndarray,
                         still_rad_s: float = 0.02) -> np.ndarray:
    """The drive torques less the drives' own Coulomb friction ``coulomb`` (N m, per motor).
    A moving motor's drive also pushes its friction: the load is tau - c sign(omega). A still
    one holds its load to within +/- c (stiction takes the rest): only what exceeds c is
    counted, a dead band, so that free space never renders a phantom force, at the price of
    up to c less while pressing still."""
    tau, omega, c = (np.asarray(x, dtype=float) for x in (tau, omega, coulomb))
    moving = np.abs(omega) > still_rad_s
    return np.where(moving, tau - c * np.sign(omega),
                    np.sign(tau) * np.maximum(np.abs(tau) - c, 0.0))
