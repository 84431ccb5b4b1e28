"""Parameters several Delta nodes share: the geometry (ik, fk, mock) and the names."""
from __future__ import annotations

from types import SimpleNamespace

from delta_robot.kinematics import Geometry
from nodekit.params import Param

ACTUATORS = [f'arm{i + 1}' for i in range(6)]
MUSCLES = [f'arm{i + 1}_muscle_{s}' for i in range(6) for s in ('a', 'b')]
POSE_NAMES = ('x', 'y', 'z', 'alpha', 'beta', 'gamma')

# the servo's control steps per 500 Hz encoder frame, each with its valve command (seed 002,
# section 3.3: the control faster than the frames, on linearly extrapolated angles): 2, 1 kHz.
# servo_drive computes them; mock_delta's lockstep waits for the last of them
STEPS_PER_FRAME = 2

# The seed gives no dimensions; these are chosen so that every trajectory of Tables 2-4 and
# the points of eq. 24 are reachable inside eq. 21 with margin (test_delta_kinematics).
GEOMETRY = {
    'R_mm': Param(250.0, 'base radius of the actuator axes R', range=(1.0, 5000.0)),
    'H_mm': Param(-200.0, 'height of the actuator axes H', range=(-5000.0, 5000.0)),
    'b_mm': Param(20.0, 'elbow offset b along the arm frame Z (eq. 5)', range=(-1000.0, 1000.0)),
    'l1_mm': Param(300.0, 'active arm length l1', range=(1.0, 5000.0)),
    'l2_mm': Param(800.0, 'passive link length l2', range=(1.0, 5000.0)),
    'r_mm': Param(100.0, 'platform joint radius r', range=(0.0, 5000.0)),
    'h_mm': Param(0.0, 'platform joint height h', range=(-1000.0, 1000.0)),
    'zeta_deg': Param([-45.0, 45.0, 75.0, 165.0, 195.0, 285.0], 'arm directions zeta_i',
                      range=(-360.0, 360.0), length=6),
    'a_mm': Param([0.0] * 6, 'actuator offsets a_i along the arm frame Y',
                  range=(-1000.0, 1000.0), length=6),
    'd_mm': Param([-60.0, 60.0, -60.0, 60.0, -60.0, 60.0], 'platform joint offsets d_i',
                  range=(-1000.0, 1000.0), length=6),
}


def geometry(p: SimpleNamespace) -> Geometry:
    return Geometry.from_params(p.R_mm, p.H_mm, p.b_mm, p.l1_mm, p.l2_mm, p.r_mm, p.h_mm,
                                p.zeta_deg, p.a_mm, p.d_mm)


def default_geometry() -> Geometry:
    return geometry(SimpleNamespace(**{k: v.default for k, v in GEOMETRY.items()}))
