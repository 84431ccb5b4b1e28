"""nodekit.tolerance: units drawn around their nominal values."""

import numpy as np
import pytest


def test_units_are_drawn_within_their_tolerance_and_fixed_by_the_seed():
    import dataclasses

    from nodekit.tolerance import TRUNCATE, drawn

    @dataclasses.dataclass
    class Part:
        friction: float = 2.0
        gain: float = 1.0
    spread = {'friction': 0.2}
    units = [drawn(Part(), spread, np.random.default_rng([7, i])) for i in range(200)]
    f = np.array([u.friction for u in units])
    assert np.all(np.abs(f / 2.0 - 1.0) <= 0.2 * TRUNCATE + 1e-12)
    assert 0.1 < f.std() / 2.0 < 0.25 and all(u.gain == 1.0 for u in units)
    assert drawn(Part(), spread, np.random.default_rng(3)) == \
        drawn(Part(), spread, np.random.default_rng(3))
    assert drawn(Part(), spread, np.random.default_rng(3), scale=0.0) == Part()
    with pytest.raises(ValueError, match='stiffness'):
        drawn(Part(), {'stiffness': 0.1}, np.random.default_rng(0))


def test_a_wandering_parameter_keeps_its_spread_and_its_correlation_time():
    from nodekit.tolerance import Wander
    w = Wander(0.1, 2.0, np.random.default_rng(1), n=400)
    xs = [w.step(0.5).copy() for _ in range(40)]
    assert 0.08 < np.std(xs[-1]) < 0.12                    # stationary SD
    lag1 = np.corrcoef(xs[-1], xs[-2])[0, 1]
    assert abs(lag1 - np.exp(-0.5 / 2.0)) < 0.1            # e^(-dt/tau)
    assert np.all(Wander(0.0, 1.0, np.random.default_rng(1), 3).step(1.0) == 0.0)
