"""Parameters several ESD nodes share (one definition, so ranges and meanings agree)."""
from esd_robot.kinematics import INSERTION_RANGE_MM
from nodekit.params import Param

ARM_LENGTH = Param(30.0, 'continuum section (backbone) length s, mm', range=(1.0, 500.0))
WIRE_OFFSET = Param(2.5, 'wire offset d from the backbone, mm', range=(0.1, 50.0))
DRUM_RADIUS = Param(4.0, 'wire drum radius, mm', range=(0.1, 100.0))
LEAD = Param(2.0, 'insertion lead screw, mm per revolution', range=(0.01, 100.0))
HOME_INSERTION = Param(20.0, 'insertion of the arms at start, mm', range=(0.0, 500.0))
# the insertion range: the arm's IK, the teleop's boundary and the drive's limits
INSERTION_MIN = Param(INSERTION_RANGE_MM[0], 'insertion range start, mm', range=(-100.0, 500.0),
                      live=True)
INSERTION_MAX = Param(INSERTION_RANGE_MM[1], 'insertion range end, mm', range=(0.0, 500.0),
                      live=True)
