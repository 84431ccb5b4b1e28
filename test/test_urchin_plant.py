"""urchin_robot.plant: the simulated spikes walking under both controllers, without ROS."""
import numpy as np

from urchin_robot.controller import Pid, PidGains, Stiffness, StiffnessGains
from urchin_robot.gait import FootCycle, GaitScheduler
from urchin_robot.kinematics import (contact, ik)
from urchin_robot.plant import PlantParams, SpikePlant

def test_plant_walks_and_stiffness_complies_in_y():
    cyc = FootCycle(stroke=0.026, t_stance=6.5, t_transfer=6.5, t_lift=3.25, x0=0.10,
                    y_lift_velocity=0.0)
    out = {}
    for kind in ('pid', 'stiffness'):
        g = GaitScheduler(cyc, 0.1)
        pp = PlantParams()
        t, _, _ = g.step(0.0, 0.0, 0.0)
        q0, _ = ik(t)
        plant = SpikePlant(pp, q0, 0.001)
        law = (Pid(PidGains(), pp.torque_limit) if kind == 'pid'
               else Stiffness(StiffnessGains(), pp.torque_limit, pp.r, pp.k))
        prev, dy = q0, []
        for k in range(int(8.0 / 0.004)):
            t, _, st = g.step(0.004, cyc.speed, 0.0)
            qd, _ = ik(t)
            tau = law(0.004, qd, (qd - prev) / 0.004, plant.q, plant.qd)
            prev = qd
            for _ in range(4):
                plant.step(tau)
            if k * 0.004 > 2:
                dy.append(np.abs(contact(plant.q[:6])[:, 1] - t[:6, 1])[st[:6]].mean())
        out[kind] = (np.mean(dy), plant.odometry[0])
    assert out['stiffness'][0] > 2 * out['pid'][0]
    assert out['pid'][1] > 0.005 and out['stiffness'][1] > 0.005      # both walk forward
