"""esd_robot.devices.tendon_sheath: the transmission's hysteresis and stick-slip, without ROS."""
import dataclasses
import math
import numpy as np
import pytest

from esd_robot.devices.tendon_sheath import TendonSheath, TendonSheathParams


def test_tendon_sheath_hysteresis_widens_with_the_sheath_and_the_bend():
    """The friction-stretched half-width b = c (T_pre + k |theta|) (exp(mu Phi) - 1): the play
    operator's width, wider on a more curved sheath and at a larger bend."""
    p = TendonSheathParams(stick_excess=0.0, gain=1.0, tau_s=0.0, section_n_per_rad=0.0)
    b = p.half_width_mm(0.0, p.friction)
    assert b == pytest.approx(p.compliance_mm_per_n * p.pretension_n
                              * math.expm1(p.friction * p.sheath_bend_rad))
    ts = TendonSheath([p], d_mm=2.5)
    assert ts.step(0.001, [0.5 * b])[0] == pytest.approx(0.0)          # inside the play
    assert ts.step(0.001, [1.0])[0] == pytest.approx(1.0 - b)
    assert ts.step(0.001, [1.0 - b])[0] == pytest.approx(1.0 - b)      # reversal: slack
    assert ts.step(0.001, [0.0])[0] == pytest.approx(b)
    curved = dataclasses.replace(p, sheath_bend_rad=2.0 * p.sheath_bend_rad)
    assert curved.half_width_mm(0.0, p.friction) > 2.0 * b              # capstan: exponential
    loaded = dataclasses.replace(p, section_n_per_rad=3.0)
    assert loaded.half_width_mm(0.6, p.friction) > loaded.half_width_mm(0.0, p.friction)


def test_tendon_sheath_sticks_after_a_reversal_and_slips_with_a_jump():
    """Static friction above the sliding one: after a reversal the distal end stays until the
    static width is exceeded, then jumps onto the sliding width."""
    p = TendonSheathParams(stick_excess=1.0, stick_spread=0.0, gain=1.0, tau_s=0.0,
                           section_n_per_rad=0.0)
    b, bs = p.half_width_mm(0.0, p.friction), p.half_width_mm(0.0, 2.0 * p.friction)
    ts = TendonSheath([p], d_mm=2.5)
    x = np.linspace(0.0, 1.0, 1001)
    out = [ts.step(0.001, [v])[0] for v in x]
    assert out[-1] == pytest.approx(1.0 - b)
    first = x[np.argmax(np.array(out) != 0.0)]
    assert first == pytest.approx(bs, abs=2e-3)                        # stuck up to b_s
    assert max(np.diff(out)) == pytest.approx(bs - b, abs=2e-3)        # then the jump
    assert ts.slips == 1
    down = [ts.step(0.001, [v])[0] for v in x[::-1]]                   # reversal: sticks again
    assert down[-1] == pytest.approx(b) and ts.slips == 2
