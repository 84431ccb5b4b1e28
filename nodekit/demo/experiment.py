"""Tracking of the demo graph, computed from a bag of /demo/servo_jp and /demo/measured_js."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from nodekit.bags.report import Report, decoded, error_stats, markdown_table
from nodekit.stamps import stamp_to_s

COMMAND, FEEDBACK = '/demo/servo_jp', '/demo/measured_js'


def report(bags: list[Path]) -> Report:
    series = decoded(bags[0], [COMMAND, FEEDBACK])
    if not series[COMMAND] or not series[FEEDBACK]:
        raise ValueError(f'{bags[0]} needs messages on {COMMAND} and {FEEDBACK}')
    tc = np.array([stamp_to_s(m.header.stamp) for _, m in series[COMMAND]])
    qc = np.array([m.position[0] for _, m in series[COMMAND]])
    tm = np.array([stamp_to_s(m.header.stamp) for _, m in series[FEEDBACK]])
    qm = np.array([m.position[0] for _, m in series[FEEDBACK]])
    inside = (tc >= tm[0]) & (tc <= tm[-1])
    err = qc[inside] - np.interp(tc[inside], tm, qm)   # measured at the command's stamp
    stats = error_stats(err)
    data = {'samples': int(inside.sum()), 'error_rad': stats}
    md = markdown_table(['', 'mean absolute error', 'maximum error', 'SD'],
                        [['demo joint', f"{stats['mean_abs']:.4f} rad", f"{stats['max']:.4f} rad",
                          f"{stats['sd']:.4f} rad"]])
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.plot(tc - tc[0], qc, label='command')
    ax.plot(tm - tc[0], qm, label='measured')
    ax.set_xlabel('t [s]'), ax.set_ylabel('q [rad]'), ax.legend()
    return Report('demo_tracking', data, md, {'demo_tracking': fig})
