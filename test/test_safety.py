"""nodekit.safety, the shared safety layer, without ROS: the CRTK operating state, the input
and drive watchdogs, a device's drives together, the device follower, the teleop state
machine. Each as a table of inputs and the state they must lead to."""
import pytest

from nodekit.safety import teleop_state as ts
from nodekit.safety.drives import DriveGroup
from nodekit.safety.follower import RESYNC_GAP_S, DeviceFollower
from nodekit.safety.operating_state import (COMMANDS, DISABLED, ENABLED, FAULT, PAUSED, STATES,
                                            OperatingState)
from nodekit.safety.watchdog import DriveState, DriveWatchdog, Watchdog

MS = 1_000_000

# every (command, state) pair: the state it leads to, or None where it is refused
TRANSITIONS = {
    ('enable', DISABLED): ENABLED, ('enable', ENABLED): ENABLED, ('enable', PAUSED): None,
    ('enable', FAULT): ENABLED,
    ('disable', DISABLED): DISABLED, ('disable', ENABLED): DISABLED,
    ('disable', PAUSED): DISABLED, ('disable', FAULT): DISABLED,
    ('pause', DISABLED): None, ('pause', ENABLED): PAUSED, ('pause', PAUSED): PAUSED,
    ('pause', FAULT): None,
    ('resume', DISABLED): None, ('resume', ENABLED): ENABLED, ('resume', PAUSED): ENABLED,
    ('resume', FAULT): None,
}


@pytest.mark.parametrize('cmd,state', sorted(TRANSITIONS))
def test_every_state_command_in_every_state(cmd, state):
    s = OperatingState(state)
    ok, why = s.command(f' {cmd.upper()} ')          # as a tool may send it
    expected = TRANSITIONS[cmd, state]
    assert ok == (expected is not None), why
    assert s.state == (expected or state)
    assert s.enabled == (s.state == ENABLED)


def test_the_transition_table_covers_every_command_and_state():
    assert set(TRANSITIONS) == {(c, s) for c in COMMANDS for s in STATES}


def test_watchdog_transitions():
    now = [0.0]
    events = []
    wd = Watchdog('cmd', 0.1, 'hold', lambda w: events.append('stale'),
                  lambda w: events.append('fresh'), clock=lambda: now[0])
    assert wd.check() and wd.stale           # never fed: stale, no transition event
    wd.feed()
    assert not wd.check() and events == ['fresh']
    now[0] = 0.05
    assert not wd.check()
    now[0] = 0.2
    assert wd.check() and events == ['fresh', 'stale'] and wd.trips == 1
    assert wd.check() and events == ['fresh', 'stale']   # reported once
    with pytest.raises(ValueError):
        Watchdog('x', 0.0, 'stop')
    with pytest.raises(ValueError):
        Watchdog('x', 1.0, 'explode')


def test_drive_watchdog_holds_then_quick_stops_and_refuses_stale_commands():
    ms = 1_000_000
    wd = DriveWatchdog(command_timeout_s=0.03, quick_stop_s=0.5)
    assert wd.update(0) == DriveState.IDLE and not wd.live     # never commanded: not armed
    assert wd.update(10_000 * ms) == DriveState.IDLE            # ... and never quick-stops
    assert not wd.command(9_900 * ms, 10_000 * ms)             # a command 100 ms late
    assert not wd.command(11_001 * ms, 10_000 * ms)            # stamped over 1 s ahead
    assert wd.refused == 2 and wd.update(10_000 * ms) == DriveState.IDLE
    assert wd.command(10_300 * ms, 10_000 * ms)                # ahead (device thread late)
    assert wd.update(10_031 * ms) == DriveState.HOLD            # ... ages from now
    assert wd.command(10_000 * ms, 10_002 * ms) and wd.live
    assert wd.update(10_030 * ms) == DriveState.LIVE            # 30 ms: still the command
    assert wd.update(10_031 * ms) == DriveState.HOLD and wd.holds == 2
    assert wd.command(10_040 * ms, 10_041 * ms) and wd.live     # commands again: live
    assert wd.update(10_500 * ms) == DriveState.HOLD and wd.holds == 3
    assert wd.update(10_570 * ms) == DriveState.HOLD            # 530 ms: not yet
    assert wd.update(10_571 * ms) == DriveState.QUICK_STOP and wd.quick_stops == 1
    assert not wd.command(10_571 * ms, 10_571 * ms)            # until re-armed (enable)
    assert wd.update(20_000 * ms) == DriveState.QUICK_STOP and wd.quick_stops == 1
    wd.rearm(20_000 * ms)
    assert wd.update(20_000 * ms) == DriveState.IDLE
    assert wd.command(20_000 * ms, 20_000 * ms) and wd.live
    # re-armed at 30 s: a command stamped before (sent to the disabled device, delivered
    # after the enable) is refused though it is fresh; one stamped at the enable or later
    # is taken
    wd.rearm(30_000 * ms)
    assert not wd.command(29_990 * ms, 30_005 * ms) and wd.update(30_005 * ms) == \
        DriveState.IDLE
    assert wd.command(30_000 * ms, 30_006 * ms) and wd.live
    with pytest.raises(ValueError, match='command_timeout_s'):
        DriveWatchdog(0.0, 0.5)


def test_operating_state_machine():
    s = OperatingState()
    assert s.state == DISABLED and not s.enabled
    assert s.command('pause') == (False, "'pause' is not allowed in state DISABLED")
    assert s.command('enable')[0] and s.state == ENABLED and s.enabled
    assert s.command('pause')[0] and s.state == PAUSED and not s.enabled
    assert s.command('resume')[0] and s.state == ENABLED
    assert s.fault('tracking error') and s.state == FAULT and s.reason == 'tracking error'
    assert not s.fault('again')
    assert not s.command('resume')[0] and s.state == FAULT
    assert s.command('enable')[0] and s.state == ENABLED
    assert not s.command('selfdestruct')[0]


def test_teleop_state_machine():
    sm = ts.TeleopStateMachine(['ctrl', 'drive'], state_timeout_s=3.0)
    assert sm.state == ts.DISABLED
    sm.operator(True, False, 0.0)
    sm.console(True, 0.0)
    assert sm.state == ts.DISABLED and sm.reason == 'no operating state from ctrl'
    sm.device_state('ctrl', ENABLED, 0.0)
    assert not sm.following and sm.reason == 'no operating state from drive'
    assert not sm.hold_measured                          # never ready yet: nothing to resync
    assert sm.device_state('drive', ENABLED, 0.1) and sm.following
    assert sm.operator(True, True, 0.2) and sm.state == ts.ALIGNING    # clutch: hold
    assert sm.operator(True, False, 0.3) and sm.following              # re-engage
    assert sm.console(False, 0.4) and sm.state == ts.ALIGNING
    assert sm.console(True, 0.5) and sm.following
    assert sm.operator(False, False, 0.6) and sm.reason == 'operator not present'
    sm.operator(True, False, 0.7)
    assert sm.device_state('drive', FAULT, 0.8) and sm.state == ts.DISABLED
    assert sm.reason == 'drive FAULT' and sm.hold_measured
    assert sm.device_state('drive', ENABLED, 0.9) and sm.following     # the fault cleared
    assert not sm.hold_measured
    sm.device_state('ctrl', ENABLED, 1.0)
    assert sm.next_deadline() == pytest.approx(3.9)
    assert not sm.update(3.85) and sm.update(3.95) and sm.state == ts.DISABLED
    assert 'drive operating state stale' in sm.reason
    sm.device_state('drive', PAUSED, 4.0)
    assert sm.state == ts.DISABLED and sm.reason == 'drive PAUSED'
    sm.device_state('drive', ENABLED, 4.1)
    sm.device_state('ctrl', ENABLED, 4.1)
    assert sm.command('disable', 4.2) == (True, 'commanded disable')
    assert sm.state == ts.DISABLED and not sm.update(4.3)
    assert not sm.hold_measured                          # disabled, the devices still drive
    assert sm.command('enable', 4.4)[0] and sm.following
    assert not sm.command('home', 4.5)[0] and sm.following
    with pytest.raises(ValueError):
        ts.TeleopStateMachine([], 0.0)


# (device cycle of the command, device time now) -> taken?
DRIVE_COMMANDS = [
    ((900, 1000), False),      # answered a cycle 100 ms ago: late
    ((1000, 1000), True),
    ((2001, 1000), False),     # stamped over 1 s ahead
    ((1300, 1000), True),      # ahead, within 1 s: a device thread that ran late
]


@pytest.mark.parametrize('stamps,taken', DRIVE_COMMANDS)
def test_a_drive_takes_a_command_only_for_a_recent_cycle(stamps, taken):
    wd = DriveWatchdog(command_timeout_s=0.03, quick_stop_s=0.5)
    assert wd.command(stamps[0] * MS, stamps[1] * MS) == taken
    assert wd.state == (DriveState.LIVE if taken else DriveState.IDLE)


def test_a_drive_group_holds_and_quick_stops_each_channel_once():
    g = DriveGroup(('lifter', 'dissector'), command_timeout_s=0.02, quick_stop_s=0.5)
    assert g.update(0) == ([], []) and not g.live()            # IDLE: nothing to hold
    assert g.command('lifter', 0, 0) and g.command('dissector', 10 * MS, 10 * MS)
    assert g.live() and g.live('lifter')
    # (time, channels held at that update, channels quick-stopped, any live after)
    table = [(20, [], [], True), (21, ['lifter'], [], True), (25, [], [], True),
             (31, ['dissector'], [], False), (100, [], [], False),
             (521, [], ['lifter'], False), (531, [], ['dissector'], False),
             (900, [], [], False)]
    for t, held, stopped, live in table:
        assert g.update(t * MS) == (held, stopped), t
        assert g.live() == live, t
    assert (g.holds, g.quick_stops) == (2, 2)
    assert not g.command('lifter', 900 * MS, 900 * MS) and g.refused == 1  # until enabled
    g.rearm(1000 * MS)
    assert g.state('lifter') == g.state('dissector') == DriveState.IDLE
    assert not g.command('lifter', 999 * MS, 1001 * MS)        # sent before the enable
    assert g.command('lifter', 1000 * MS, 1001 * MS) and g.live('lifter')
    assert not g.live('dissector')
    with pytest.raises(ValueError):
        DriveGroup((), 0.02, 0.5)


def test_a_follower_pauses_while_a_device_blocks_and_resumes_only_its_own_pause():
    f = DeviceFollower(['drive', 'mock'])
    s = OperatingState(ENABLED)
    # (device, its state, stamp; whether that changed anything, the follower's state after,
    # its reason)
    table = [
        ('mock', ENABLED, 0, False, ENABLED, ''),          # never heard = ENABLED already
        ('mock', FAULT, 1, True, PAUSED, 'paused: mock FAULT'),
        ('drive', PAUSED, 2, True, PAUSED, 'paused: drive PAUSED'),
        ('drive', ENABLED, 3, True, PAUSED, 'paused: mock FAULT'),
        ('mock', FAULT, 4, False, PAUSED, 'paused: mock FAULT'),
        ('mock', ENABLED, 5, True, ENABLED, 'commanded resume'),
    ]
    for name, state, t, changed, after, reason in table:
        assert f.heard_state(name, state, t) == changed, (name, state)
        f.apply(s)
        assert (s.state, s.reason) == (after, reason), (name, state)
    # an operator's pause is not the follower's to resume
    s.command('pause')
    f.heard_state('mock', FAULT, 6)
    f.apply(s)
    f.heard_state('mock', ENABLED, 7)
    f.apply(s)
    assert s.state == PAUSED and s.reason == 'commanded pause'
    s2, f2 = OperatingState(ENABLED), DeviceFollower(['mock'])
    f2.heard_state('mock', DISABLED, 0)
    f2.apply(s2)
    s2.command('disable')
    f2.heard_state('mock', ENABLED, 1)
    f2.apply(s2)
    assert s2.state == DISABLED                              # disabled stays disabled


def test_after_a_gap_a_follower_waits_for_states_stamped_after_it():
    gap_ns = int(RESYNC_GAP_S * 1e9)
    assert DeviceFollower.gap(gap_ns, 0) == '' and DeviceFollower.gap(5, None) == ''
    assert DeviceFollower.gap(gap_ns + 1, 0) == '0.25 s without a cycle'
    f = DeviceFollower(['mock', 'never'])
    s = OperatingState(ENABLED)
    assert not f.doubt(100, 'x')                  # nothing heard yet: nothing to doubt
    f.heard_state('mock', ENABLED, 50)
    assert f.doubt(100, '0.30 s without a cycle')
    f.apply(s)
    assert s.state == PAUSED and s.reason == 'paused: mock UNKNOWN (0.30 s without a cycle)'
    assert not f.heard_state('mock', ENABLED, 99)          # sent before the gap: stale
    f.apply(s)
    assert s.state == PAUSED
    assert f.heard_state('mock', ENABLED, 100)             # stamped at the gap: it is
    f.apply(s)
    assert s.state == ENABLED and f.states == {'mock': ENABLED, 'never': ENABLED}


def test_a_following_error_faults_once_it_stayed_above_its_limit_for_its_time():
    from nodekit.safety.following import FollowingError
    f = FollowingError(limit=0.1, time_s=0.3)
    ms = 1_000_000
    # (error, t ns, fault): below the limit resets the time; NaN counts as above it
    table = [(0.0, 0, False), (0.2, 1000 * ms, False), (0.2, 1299 * ms, False),
             (0.05, 1350 * ms, False), (0.2, 1400 * ms, False), (0.2, 1699 * ms, False),
             (0.2, 1700 * ms, True), (float('nan'), 1800 * ms, True)]
    for error, t, faults in table:
        assert f.check(error, t) == faults, t
    f.reset()
    assert not f.check(0.2, 2000 * ms) and f.over_since_ns == 2000 * ms
    assert FollowingError(limit=0.1, time_s=0.0).check(0.2, 0)      # no time: at once
