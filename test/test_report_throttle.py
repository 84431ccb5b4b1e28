"""nodekit.report_throttle: a recurring report, throttled with a count."""


def test_recurring_reports_are_throttled_with_a_count():
    from nodekit.report_throttle import ReportThrottle
    now = [0.0]
    r = ReportThrottle(10.0, clock=lambda: now[0])
    assert r.due('wd') == 0                       # the first one is reported
    for k in range(5):                            # flapping: kept quiet, counted
        now[0] += 0.5
        assert r.due('wd') is None
    assert r.due('other') == 0                    # keys are independent
    now[0] = 10.5
    assert r.due('wd') == 5                       # reported again, with the count
    assert r.due('wd') is None
    assert ReportThrottle.suffix(5) == ' (5 more since the last report)'
    assert ReportThrottle.suffix(0) == ''
