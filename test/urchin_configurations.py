"""Random spike configurations for the urchin's tests (not a test module)."""
import numpy as np

from urchin_robot.kinematics import D3_LIMITS


def random_q(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` configurations (theta_1, theta_2, d_3) across the spike's workspace."""
    return np.column_stack([rng.uniform(-1.2, 1.2, n), rng.uniform(0.3, 2.5, n),
                            rng.uniform(*D3_LIMITS, n)])
