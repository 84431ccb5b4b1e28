"""nodekit.filters: the velocity estimator and the extrapolated setpoint."""

import numpy as np
import pytest


def test_velocity_estimator_filters_skips_old_samples_and_restarts_after_a_gap():
    from nodekit.filters import VelocityEstimator
    est = VelocityEstimator(0.5, max_gap_s=0.25)
    assert not est.update(0.0, [0.0, 1.0]).any()              # the first sample: zero
    np.testing.assert_allclose(est.update(0.1, [0.1, 1.0]), [0.5, 0.0])   # half of 1 m/s
    np.testing.assert_allclose(est.update(0.2, [0.2, 1.0]), [0.75, 0.0])
    np.testing.assert_allclose(est.update(0.2, [9.0, 9.0]), [0.75, 0.0])  # not newer: ignored
    assert not est.update(1.0, [5.0, 5.0]).any()              # after a 0.8 s gap: restart
    np.testing.assert_allclose(est.update(1.1, [5.1, 5.0]), [0.5, 0.0])
    est.zero()
    np.testing.assert_allclose(est.update(1.2, [5.2, 5.0]), [0.5, 0.0])
    with pytest.raises(ValueError):
        VelocityEstimator(0.0)


def test_extrapolated_setpoint_goes_forward_at_most_max_s():
    from nodekit.filters import extrapolated
    q, v = np.array([1.0]), np.array([2.0])
    np.testing.assert_allclose(extrapolated(q, v, 1_010_000_000, 1_000_000_000, 0.05), [1.02])
    np.testing.assert_allclose(extrapolated(q, v, 2_000_000_000, 1_000_000_000, 0.05), [1.1])
    np.testing.assert_allclose(extrapolated(q, v, 900_000_000, 1_000_000_000, 0.05), [1.0])


@pytest.mark.parametrize('rate_hz', [100.0, 200.0, 500.0, 1000.0])
def test_butter2_is_scipys_second_order_butterworth_to_the_bit(rate_hz):
    from scipy.signal import butter
    from nodekit.filters import butter2
    for cutoff_hz in np.linspace(0.5, rate_hz / 2.0 - 1.0, 37):
        b, a = butter2(cutoff_hz, rate_hz)
        b_ref, a_ref = butter(2, cutoff_hz, fs=rate_hz)
        assert np.array_equal(b, b_ref) and np.array_equal(a, a_ref), cutoff_hz


@pytest.mark.parametrize('cutoff_hz', [0.0, -1.0, 50.0, 80.0])
def test_butter2_refuses_a_cutoff_outside_zero_to_nyquist(cutoff_hz):
    from nodekit.filters import butter2
    with pytest.raises(ValueError, match='cutoff'):
        butter2(cutoff_hz, 100.0)
