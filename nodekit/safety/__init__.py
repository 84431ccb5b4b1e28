"""The safety layer: the state logic every robot shares, pure Python (no rclpy), each part
testable alone.

- ``operating_state``: the CRTK device state (DISABLED, ENABLED, PAUSED, FAULT) and its
  commands.
- ``watchdog``: an input's watchdog (``Watchdog``, on a node's clock) and a drive's
  communication watchdog (``DriveWatchdog``, on device time: LIVE, HOLD, QUICK_STOP).
- ``drives``: the communication watchdogs of a device's drives together (``DriveGroup``), as
  a mock device (nodekit.mock_device) and a real one run them.
- ``follower``: what a node commanding devices makes of their states (``DeviceFollower``:
  heard, doubted after a gap, PAUSED or resumed, with the reason).
- ``teleop_state``: the teleop state machine (operator present, clutch, devices ENABLED).
- ``following``: a drive's following-error watch (``FollowingError``: above its limit for
  its time -> fault).

The nodes wire them: nodekit.node.LabNode (the operating state and the devices it follows),
nodekit.mock_device.MockDevice (the drives of a mock), nodekit.drive_node.DriveNode (a servo
drive), nodekit.teleop_watch (a teleop).
"""
