"""The ESD arms' joint names: what every node of the graph and the hardware agree on.

Motor order per arm: insertion, bend_x pair, bend_y pair, then the tool motors (lifter:
upper and lower jaw; dissector: knife hinge). Tools are direct-drive angles.
"""
from __future__ import annotations

JAWS = ('jaw_upper', 'jaw_lower')
TOOLS = {'lifter': JAWS, 'dissector': ('knife_hinge',)}
ARMS = tuple(TOOLS)                 # ('lifter', 'dissector')

# joint names of the chain's JointStates: the configuration (ik -> controller) and the
# actuator space (controller -> servo drive)
CONFIG_NAMES = ('theta_x', 'theta_y', 'insertion')
ACTUATOR_NAMES = ('insertion', 'bend_x', 'bend_y')


def motor_names(arm: str) -> list[str]:
    return [f'{arm}_insertion', f'{arm}_bend_x', f'{arm}_bend_y',
            *(f'{arm}_{t}' for t in TOOLS[arm])]
