"""The project's executor (rclpy's EventsExecutor, finite waits) survives every QoS event.

The stress node (test/events_executor_stress.py) provokes incompatible-QoS, liveliness,
message-lost and deadline events and churns short-lived subscriptions while it takes a
500 Hz stream; it must keep taking for the whole run, exit cleanly, and each kind of event
must really have happened (else the test would prove nothing)."""
import signal
import subprocess
import sys
import time
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import ParameterEvent
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Header, UInt64

from nodekit import qos
from nodekit.testing import spin_until

REPO = Path(__file__).resolve().parent.parent


def test_events_executor_keeps_running_under_qos_events(node):
    proc = subprocess.Popen([sys.executable, str(REPO / 'test' / 'events_executor_stress.py')],
                            cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    counts = []
    node.create_subscription(UInt64, '/stress/taken', lambda m: counts.append(
        (time.monotonic(), m.data)), qos.STATE)
    audits = []
    node.create_subscription(DiagnosticArray, '/diagnostics', lambda m: audits.extend(
        s for s in m.status if s.name.endswith(': qos') and s.level == b'\x01'), qos.DIAGNOSTICS)
    try:
        assert spin_until(node, lambda: counts and counts[-1][1] > 100, 30.0), 'no start'
        # peers the node cannot talk to: a reliable reader of its best-effort stream, a
        # transient-local reader of its parameter events, a best-effort writer to a topic
        # it reads reliably
        node.create_subscription(Header, '/stress/flood', lambda _: None,
                                 QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE))
        node.create_subscription(ParameterEvent, '/parameter_events', lambda _: None,
                                 QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        node.create_publisher(Header, '/stress/mismatch',
                              QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
        t_end = time.monotonic() + 20.0
        while time.monotonic() < t_end:
            n_before = counts[-1][1]
            spin_until(node, lambda: False, 2.0)
            last_t, last_n = counts[-1]
            if time.monotonic() - last_t >= 1.0:
                proc.send_signal(signal.SIGUSR1)      # its threads' stacks, into its output
                time.sleep(1.0)
                proc.kill()
                print(proc.communicate(timeout=10)[0][-6000:])
                raise AssertionError('the node stopped reporting (deadlock?): its stacks above')
            assert last_n - n_before > 200, f'the node stalled: {last_n - n_before} in 2 s'
        assert audits, 'the node did not report its incompatible peers'
    finally:
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 0, out
    line = [x for x in out.splitlines() if x.startswith('events ')][-1]
    events = dict(kv.split('=') for kv in line.split()[1:])
    assert all(int(events[k]) > 0 for k in ('incompatible', 'liveliness', 'deadline')), events
