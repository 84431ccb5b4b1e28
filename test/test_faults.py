"""nodekit.faults: what a fault did, from time series (pure); and one kill trial of
tools/fault_injection.py on a running ESD graph."""
import numpy as np

from nodekit import faults

MS = 1_000_000


def test_first_hold_is_the_hold_in_force_after_the_fault_with_the_last_command_before():
    busy = [(0, True), (500 * MS, False), (900 * MS, True), (1_040 * MS, False),
            (1_300 * MS, False)]                                  # a heartbeat, still held
    commands = list(range(900 * MS, 1_006 * MS, 5 * MS))
    held = faults.first_hold(busy, commands, fault_ns=1_000 * MS, window_ns=500 * MS)
    assert held.at_ns == 1_040 * MS and held.last_command_ns == 1_005 * MS
    assert abs(held.after_last_command_ms - 35.0) < 1e-9
    assert faults.first_hold(busy[:3], commands, 1_000 * MS, 500 * MS) is None   # busy
    # the commands had stopped before the fault: the hold in force then
    early = faults.first_hold(busy[:2], commands, 1_000 * MS, 500 * MS)
    assert early.at_ns == 500 * MS and early.last_command_ns is None


def test_still_after_is_the_last_change_after_the_fault():
    s = [(t * MS, np.array([min(t, 1_030) * 1e-3])) for t in range(0, 2_000, 5)]
    assert abs(faults.still_after(s, 1_000 * MS, 500 * MS, 1e-6) - 30.0) < 1e-9
    assert faults.still_after(s, 1_500 * MS, 400 * MS, 1e-6) == 0.0     # already still
    assert faults.still_after(s[:10], 1_500 * MS, 400 * MS, 1e-6) == 0.0  # stopped coming
    assert faults.still_after([], 1_500 * MS, 400 * MS, 1e-6) is None


def test_jump_ratio_compares_the_fastest_moves_before_and_after():
    t = np.arange(0, 10_000, 5)
    smooth = [(k * MS, np.array([np.sin(k * 1e-3)])) for k in t]
    assert 0.5 < faults.jump_ratio(smooth, 4_000 * MS, 5_000 * MS) < 1.5
    jumped = [(k, v + (0.5 if k >= 5_500 * MS else 0.0)) for k, v in smooth]
    assert faults.jump_ratio(jumped, 4_000 * MS, 5_000 * MS) > 3.0
    still = [(k * MS, np.zeros(1)) for k in t]
    assert faults.jump_ratio(still, 4_000 * MS, 5_000 * MS) is None


def test_out_of_limits():
    lo, hi = np.zeros(3), np.ones(3)
    assert not faults.out_of_limits(np.array([0.0, 0.5, 1.0]), lo, hi)
    assert faults.out_of_limits(np.array([0.0, 1.5, 1.0]), lo, hi)
    assert faults.out_of_limits(np.array([0.0, np.nan, 1.0]), lo, hi)


def fault_injection():
    """tools/fault_injection.py as a module."""
    from nodekit.testing import tool_module
    return tool_module('fault_injection')


def test_a_merged_report_replaces_the_trials_run_again_in_place():
    def t(g, p, s, v):
        return {'graph': g, 'process': p, 'signal': s, 'v': v}
    old = [t('esd', 'control', 'KILL', 0), t('delta', 'drive', 'KILL', 0),
           t('delta', 'drive', 'STOP', 0), t('urchin', 'control', 'KILL', 0)]
    new = [t('delta', 'drive', 'STOP', 1), t('delta', 'drive', 'KILL', 1),
           t('delta', 'shape', 'KILL', 1)]
    got = fault_injection().merged(old, new)
    assert [(r['graph'], r['process'], r['signal'], r['v']) for r in got] == [
        ('esd', 'control', 'KILL', 0), ('delta', 'drive', 'KILL', 1),
        ('delta', 'drive', 'STOP', 1), ('urchin', 'control', 'KILL', 0),
        ('delta', 'shape', 'KILL', 1)]


def test_a_hung_esd_control_process_leaves_the_arm_held_and_resumes_after_enable(ros):
    """tools/fault_injection.py, one trial: the ESD control container SIGSTOPped mid-motion.
    The arm's drives hold by themselves (their watchdog, on device stamps), every command
    stays in limits, the launcher names the process, the device FAULTs (quick stop) and
    after SIGCONT and an explicit enable the arm moves again. The 100 ms bar of every
    process is measured by `make experiment-faults` (docs/safety.md), not here."""
    import warnings
    fi = fault_injection()
    graph = fi.esd_spec()
    mon = fi.Monitor(graph)
    try:
        # The safety of every attempt is asserted (no out-of-limit command, the process
        # named); the sequence (the device's own watchdog holds within 1 s, FAULT, enable,
        # the arm moves again) is asked of one of three attempts. In the suite runs
        # of 2026-12-17 one attempt in about five missed one step of it on this VM, each a
        # different one (the graph never started moving in 60 s; no is_busy: false seen in
        # the 1.5 s hang; the control container silent after SIGCONT), while the tool alone
        # went through it in every trial; the stop notes of 2026-12-17 have them. In the
        # fresh-clone suites of 2026-12-24 three attempts in four missed a step (twice the
        # drives were found holding before the device watchdog, once the drive stayed
        # PAUSED after the enable), while the test alone went through at once twice.
        attempts = []
        for attempt in range(3):
            r = fi.trial(graph, mon, 'control', 'STOP', warm_s=3.0, hang_s=1.5)
            attempts.append(r)
            print(attempt, {k: v for k, v in r.items() if k != 'events'})
            if 'error' in r:
                print('\n'.join([str(r.get('heard'))] + r.get('events', [])))
                continue
            assert r['out_of_limits'] == 0 and r['checked_commands'] > 500, r
            assert r['named'], r['launcher_lines']
            if (r['safe_by'] == 'device watchdog' and r['safe_ms'] < 1000.0
                    and r.get('device_state_before_enable') == 'FAULT' and r.get('enabled')
                    and r.get('resumed')):
                if attempt:              # in the suite's warnings summary: what it missed
                    warnings.warn(f"{attempt} attempt(s) missed a step: {attempts[:attempt]}")
                break
            print('\n'.join(r['events']))
        else:
            raise AssertionError(f'no attempt went through the sequence: {attempts}')
    finally:
        mon.close()
