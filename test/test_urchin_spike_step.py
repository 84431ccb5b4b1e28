"""urchin_robot.spike_step: the compiled physics step of the twelve spikes against the
functions it writes out, the dynamics of urchin_robot.dynamics and the contact point of
urchin_robot.kinematics, without ROS."""
import numpy as np

from urchin_configurations import random_q
from urchin_robot import dynamics as dyn
from urchin_robot.kinematics import D3_LIMITS, N_SPIKES, contact
from urchin_robot.plant import PlantParams, SpikePlant
from urchin_robot.spike_step import spike_step

RNG = np.random.default_rng(3)


def _plant(q: np.ndarray, dt: float) -> SpikePlant:
    p = PlantParams()
    return SpikePlant(p.units(np.random.default_rng(1)), q, dt)   # each spike its own


def test_in_the_air_a_step_is_the_dynamics_integrated_implicit_in_the_damping():
    q, qd, tau = random_q(RNG, N_SPIKES), RNG.normal(0, 1, (N_SPIKES, 3)), \
        RNG.normal(0, 0.5, (N_SPIKES, 3))
    dt = 1e-3
    plant = _plant(q, dt)
    units = plant._units                                     # noqa: SLF001 (as built)
    ai, c = units[:, 0:3], units[:, 3:6]
    m_prism, m_cyl, c_prism = units[:, 6], units[:, 7], units[:, 8]
    qj, qdj = np.ascontiguousarray(q.T), np.ascontiguousarray(qd.T)
    spike_step(qj, qdj, np.ascontiguousarray(tau.T), np.zeros(N_SPIKES), np.zeros(N_SPIKES),
               np.zeros(N_SPIKES, bool), np.zeros((N_SPIKES, 3)), np.zeros(N_SPIKES, bool),
               plant._rot, dt, 0.0, plant._consts, units)   # noqa: SLF001
    for i in range(N_SPIKES):         # dynamics.py with spike i's own links, one at a time
        saved = dyn.M_PRISM, dyn.M_CYL, dyn.C_PRISM
        dyn.M_PRISM, dyn.M_CYL, dyn.C_PRISM = m_prism[i], m_cyl[i], c_prism[i]
        try:
            d = dyn.inertia(q[i]) + ai[i]
            rhs = tau[i] - dyn.coriolis_times_qdot(q[i], qd[i]) - dyn.gravity(q[i], -9.807)
        finally:
            dyn.M_PRISM, dyn.M_CYL, dyn.C_PRISM = saved
        w = (d * qd[i] + dt * rhs) / (d + dt * c[i])
        new = q[i] + dt * w
        if not D3_LIMITS[0] <= new[2] <= D3_LIMITS[1]:      # the d_3 stops
            new[2], w[2] = np.clip(new[2], *D3_LIMITS), 0.0
        np.testing.assert_allclose(qdj[:, i], w, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(qj[:, i], new, rtol=1e-12, atol=1e-12)


def test_a_foot_that_touches_down_pushes_back_from_where_kinematics_puts_it():
    q = random_q(RNG, N_SPIKES)
    plant = _plant(q, 1e-3)
    p = plant.p
    x = contact(q, p.r, p.k)                                 # eq. 1.7, in each spike's frame
    ground = x[:, 1].min() + 1e-3                            # some feet below it
    consts = plant._consts.copy()                            # noqa: SLF001
    consts[2] = ground
    force = np.zeros((N_SPIKES, 3))
    spike_step(np.ascontiguousarray(q.T), np.zeros((3, N_SPIKES)), np.zeros((3, N_SPIKES)),
               np.zeros(N_SPIKES), np.zeros(N_SPIKES), np.zeros(N_SPIKES, bool), force,
               np.ones(N_SPIKES, bool), plant._rot, 1e-3, 0.0, consts,   # noqa: SLF001
               plant._units)                                 # noqa: SLF001
    touching = x[:, 1] > ground
    assert touching.any() and not touching.all()
    np.testing.assert_allclose(force[touching, 1], -p.ground_stiffness * (x[touching, 1] - ground),
                               rtol=1e-12)
    assert not force[~touching].any() and not force[touching][:, [0, 2]].any()
