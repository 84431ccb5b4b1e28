#!/usr/bin/env python3
"""Compile the numba kernels into their caches (``make env``), so that no node compiles at
start-up (a few seconds each) and no two processes of a first run compile at once.

Each kernel's owner compiles it when constructed: the Delta forward kinematics
(delta_robot.closure_newton), the Delta plant (delta_robot.devices.drive_step), the Delta
servo (delta_robot.servo_step) and the urchin plant (urchin_robot.spike_step). numba
recompiles by itself when a kernel's source changes.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def main() -> int:
    t0 = time.monotonic()
    from delta_robot import trajectories as tj
    from delta_robot.controller import MuscleServo, ServoParams
    from delta_robot.plant import DeltaPlant, PlantParams
    from delta_robot.kinematics import ForwardKinematics, ik
    from delta_robot.parameters import default_geometry
    from urchin_robot.plant import PlantParams as SpikeParams, SpikePlant
    g = default_geometry()
    ForwardKinematics(g, tj.NOMINAL)
    DeltaPlant(g, PlantParams(), 1e-3, ik(g, tj.NOMINAL).q1, tj.NOMINAL)
    MuscleServo(ServoParams()).step(1e-3, np.zeros(6), np.zeros(6), np.zeros(12), np.zeros(6),
                                   np.zeros(6))
    SpikePlant(SpikeParams(), np.tile([0.1, 0.05, 0.0], (12, 1)), 1e-3)
    print(f'numba kernels compiled or cached ({time.monotonic() - t0:.1f} s)')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
