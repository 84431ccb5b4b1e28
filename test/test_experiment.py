"""nodekit.experiment: results over seeds and the model mismatch."""

import numpy as np
import pytest


def test_results_over_seeds_are_means_with_their_sd_beside():
    from nodekit.experiment import over_seeds, with_spread
    a = {'mode': 'x', 'err': {'mean': 1.0, 'n': 3}, 'rows': [{'name': 'P1', 'sd': 0.1}]}
    b = {'mode': 'y', 'err': {'mean': 3.0, 'n': 5}, 'rows': [{'name': 'P1', 'sd': 0.3}]}
    m = over_seeds([a, b])
    assert m['seeds'] == 2 and m['mode'] == 'x'
    assert m['err']['mean'] == 2.0 and m['err']['mean_sd'] == pytest.approx(np.sqrt(2.0))
    assert m['rows'][0]['sd'] == pytest.approx(0.2) and m['rows'][0]['name'] == 'P1'
    assert with_spread(m['err'], 'mean', '.1f') == '2.0 +- 1.4'
    assert over_seeds([a]) is a and with_spread(a['err'], 'mean', '.1f') == '1.0'


def test_mismatch_scales_the_controllers_model_as_the_graph_sets_it():
    from nodekit.experiment import mismatch_params
    from nodekit.launcher import NodeSpec
    nodes = [NodeSpec('ctl', 'x.ctl', params={'gain': 2.0}), NodeSpec('other', 'x.other')]
    mismatch_params(nodes, {'ctl': {'gain': 1.0, 'width': 0.1}}, 0.3)
    assert nodes[0].params == {'gain': pytest.approx(2.6), 'width': pytest.approx(0.13)}
    with pytest.raises(ValueError, match='factor > -1'):
        mismatch_params(nodes, {'ctl': {'gain': 1.0}}, -1.0)
