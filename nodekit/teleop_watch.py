"""The teleop state machine (nodekit.safety.teleop_state) wired into a teleop node.

In: ``<device>/operating_state`` of every device the teleop drives (lab_robots_msgs/
OperatingState, latched), ``console/clutch`` and ``console/operator_present`` (Joy, the
first button), ``teleop/state_command`` (StringStamped: ``enable`` / ``disable``). Out:
``teleop/current_state`` (StringStamped, latched, on every change: DISABLED, ALIGNING,
ENABLED). A device state that goes stale is watched by the node's watchdogs, so leaving
ENABLED needs no polling; a FAULT leaves it in the callback that receives it.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Callable, Sequence

from lab_robots_msgs.msg import OperatingState, StringStamped
from sensor_msgs.msg import Joy

from . import qos
from .conversions import pressed
from .params import Param
from .safety.teleop_state import DISABLED, TeleopStateMachine

if TYPE_CHECKING:
    from .node import LabNode
    from .safety.watchdog import Watchdog

# the parameters every teleop declares
TELEOP_PARAMS = {
    'auto_enable': Param(True, 'start enabled: follow as soon as the devices and the '
                         'operator are ready (else wait for teleop/state_command enable)'),
    'state_timeout_s': Param(3.0, 'a device whose operating state (1 Hz heartbeat) is older '
                             'than this stops the teleop', range=(0.05, 60.0)),
}


class TeleopWatch:
    def __init__(self, node: 'LabNode', devices: Sequence[str], state_timeout_s: float,
                 auto_enable: bool = True,
                 on_change: Callable[[str, str], None] | None = None) -> None:
        self.node = node
        self.sm = TeleopStateMachine(devices, state_timeout_s, auto_enable)
        self._on_change = on_change
        self._pub = node.create_publisher(StringStamped, 'teleop/current_state', qos.STATE)
        self._msg = StringStamped()
        self._watchdogs: dict[str, 'Watchdog'] = {}
        for dev in self.sm.devices:
            node.create_subscription(OperatingState, f'{dev}/operating_state',
                                     lambda m, d=dev: self._on_device(d, m), qos.STATE)
            self._watchdogs[dev] = node.create_watchdog(
                f'{dev}/operating_state', state_timeout_s, 'hold',
                stale_cb=lambda _: self._apply(lambda: self.sm.update(self.node.now_s())),
                action='teleop disabled')
        node.create_subscription(Joy, 'console/clutch', self._on_clutch, qos.STATE)
        node.create_subscription(Joy, 'console/operator_present', self._on_present, qos.STATE)
        node.create_subscription(StringStamped, 'teleop/state_command', self._on_command,
                                 qos.COMMAND)
        node.add_status('teleop state', lambda: (
            1 if self.sm.state == DISABLED else 0,
            self.sm.state, {'reason': self.sm.reason, 'transitions': self.sm.transitions}))
        self._publish()

    @property
    def following(self) -> bool:
        return self.sm.following

    def _changed(self, old: str) -> None:
        new = self.sm.state
        self.node.get_logger().info(f'teleop {old} -> {new} ({self.sm.reason})')
        self._publish()
        if self._on_change:
            self._on_change(old, new)

    def _apply(self, fn: Callable[[], bool]) -> None:
        old = self.sm.state
        if fn():
            self._changed(old)

    def _on_device(self, dev: str, msg: OperatingState) -> None:
        self._watchdogs[dev].feed()
        self._apply(lambda: self.sm.device_state(dev, msg.state, self.node.now_s()))

    def _on_clutch(self, msg: Joy) -> None:
        self._apply(lambda: self.sm.operator(self.sm.present, pressed(msg), self.node.now_s()))

    def _on_present(self, msg: Joy) -> None:
        self._apply(lambda: self.sm.operator(pressed(msg), self.sm.clutch, self.node.now_s()))

    def console(self, fresh: bool) -> None:
        """The caller's console watchdog verdict (samples coming or not)."""
        if fresh != self.sm.console_ok:
            self._apply(lambda: self.sm.console(fresh, self.node.now_s()))

    def _on_command(self, msg: StringStamped) -> None:
        old = self.sm.state
        ok, why = self.sm.command(msg.string, self.node.now_s())
        if not ok:
            self.node.get_logger().warning(f'teleop command refused: {why}')
        if self.sm.state != old:
            self._changed(old)

    def _publish(self) -> None:
        self._msg.string = self.sm.state
        self._msg.header.stamp = self.node.stamp_now()
        self._pub.publish(self._msg)
