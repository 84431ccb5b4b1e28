"""nodekit.params: parameter checks and their messages."""

import math

import pytest

from nodekit.params import Param, ParameterError


def test_param_range_and_message():
    p = Param(100.0, 'rate', range=(1.0, 1000.0))
    assert p.check('rate_hz', 500.0) == 500.0
    with pytest.raises(ParameterError) as e:
        p.check('rate_hz', 5000.0)
    assert "'rate_hz'" in str(e.value) and '5000.0' in str(e.value)
    assert 'in [1.0, 1000.0]' in str(e.value)
    with pytest.raises(ParameterError):
        p.check('rate_hz', math.nan)


def test_param_arrays_and_choices():
    gains = Param([1.0, 2.0], 'gains', range=(0.0, 10.0), length=2)
    assert gains.check('k', [0.0, 10.0]) == [0.0, 10.0]
    for bad in ([1.0], [1.0, 11.0], [1.0, math.inf]):
        with pytest.raises(ParameterError):
            gains.check('k', bad)
    mode = Param('open_loop', 'mode', choices=('open_loop', 'closed_loop'))
    assert mode.check('mode', 'closed_loop') == 'closed_loop'
    with pytest.raises(ParameterError) as e:
        mode.check('mode', 'feedback')
    assert 'one of open_loop, closed_loop' in str(e.value)


def test_a_plugin_parameter_names_an_importable_attribute_or_is_refused_by_name():
    import math
    from nodekit.params import ParameterError, plugin
    assert plugin('math:hypot', 'script_arm') is math.hypot
    for bad in ('math', 'math:', ':hypot', 'math:no_such', 'no_such_module:f', ''):
        with pytest.raises(ParameterError, match="'script_arm'"):
            plugin(bad, 'script_arm')
