"""nodekit.arrays: the per-tick helpers give numpy's own values."""
import numpy as np
from hypothesis import given, strategies as st
from hypothesis.extra.numpy import arrays

from nodekit.arrays import clip

FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64)


@given(arrays(np.float64, st.integers(0, 13), elements=FLOATS),
       st.floats(-1e3, 0.0), st.floats(0.0, 1e3))
def test_clip_is_np_clip(a, lo, hi):
    out = clip(a, lo, hi)
    ref = np.clip(a, lo, hi)
    assert np.array_equal(out, ref, equal_nan=True)      # -0.0 == 0.0: a zero's sign aside
    assert np.array_equal(np.isnan(out), np.isnan(a))


def test_clip_in_place_and_with_array_bounds():
    a = np.array([-2.0, 0.5, 3.0])
    lo, hi = np.array([-1.0, 0.6, 0.0]), np.array([1.0, 1.0, 2.0])
    assert clip(a, lo, hi, out=a) is a
    np.testing.assert_array_equal(a, [-1.0, 0.6, 2.0])


@given(FLOATS, st.floats(-1e3, 0.0), st.floats(0.0, 1e3))
def test_clamp_is_np_clip_of_one_value(x, lo, hi):
    from nodekit.arrays import clamp
    out, ref = clamp(x, lo, hi), float(np.clip(x, lo, hi))
    assert isinstance(out, float)
    assert out == ref or (np.isnan(out) and np.isnan(ref))
