"""The workspace of eq. (20): uniform samples of x, y in [-500, 500] mm, z in [300, 700] mm at
zero orientation, kept where the IK succeeds inside the limits of eq. 21 (vectorised)."""
from __future__ import annotations

import numpy as np

from delta_robot.kinematics import Geometry, ik


def sample(g: Geometry, n: int = 500_000, seed: int = 0, chunk: int = 100_000,
           orientation: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> tuple[np.ndarray,
                                                                            np.ndarray]:
    """(poses (n, 6), reachable mask (n,))."""
    rng = np.random.default_rng(seed)
    poses = np.empty((n, 6))
    poses[:, 0:2] = rng.uniform(-500.0, 500.0, (n, 2))
    poses[:, 2] = rng.uniform(300.0, 700.0, n)
    poses[:, 3:] = orientation
    ok = np.empty(n, dtype=bool)
    for i in range(0, n, chunk):
        ok[i:i + chunk] = ik(g, poses[i:i + chunk]).ok
    return poses, ok


def plot(poses: np.ndarray, ok: np.ndarray, path: str) -> None:
    """Projections of the reachable samples on the XY, XZ and YZ planes."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    r = poses[ok]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.5))
    for ax, (i, j, name) in zip(axes, [(0, 1, 'XY'), (0, 2, 'XZ'), (1, 2, 'YZ')]):
        ax.plot(r[:, i], r[:, j], ',', alpha=0.3)
        ax.set_title(f'{name} ({ok.sum()} of {ok.size} samples reachable)', fontsize=9)
        ax.set_xlabel('xyz'[i] + ' [mm]'), ax.set_ylabel('xyz'[j] + ' [mm]')
        ax.set_aspect('equal')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
