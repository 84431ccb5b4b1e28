"""Names and parameters several urchin nodes share."""
from __future__ import annotations

from nodekit.params import Param
from urchin_robot.kinematics import K_PRISM, N_SPIKES, R_CONTACT

JOINT_TYPES = ('theta_1', 'theta_2', 'd_3')
SPIKES = [f'{"lower" if i < 6 else "upper"}{i % 6 + 1}' for i in range(N_SPIKES)]
JOINTS = [f'{s}_{j}' for s in SPIKES for j in JOINT_TYPES]        # 36 names, spike-major

GEOMETRY = {
    'shell_radius_m': Param(0.1, 'r_s (the seed gives no number)', range=(0.01, 2.0)),
    'prism_length_m': Param(K_PRISM, 'k of the IK (eq. 1.10)', range=(0.0, 1.0)),
    'contact_offset_m': Param(R_CONTACT, 'r of the IK: the script 0.04, the text 0.005',
                              range=(0.0, 1.0)),
}
