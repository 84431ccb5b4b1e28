"""nodekit.period_stats: a loop's period statistics."""

import pytest

from nodekit.period_stats import PeriodStats


def test_period_stats():
    st = PeriodStats(0.002)
    t = 0.0
    for i in range(1000):
        t += 0.002 if i != 500 else 0.010       # one missed tick
        st.tick(t, 0.003 if i == 10 else 0.0005)
    s = st.summary()
    assert s.count == 1000 and s.late == 1 and s.overruns == 1
    assert s.p50_s == pytest.approx(0.002)
    assert s.max_s == pytest.approx(0.010)
