"""nodekit.lockstep.ClockMaster in real time."""

from nodekit.params import Param


def test_a_real_time_hardware_loop_ticks_only_once_its_node_is_built(ros):
    """nodekit.lockstep.ClockMaster in real time: its thread starts from the executor, after
    the mock's constructor has returned (a tick inside a constructor slowed by a loaded
    machine found the node half-built: mock_delta died of "no attribute 'clock'")."""
    import time

    from rclpy.executors import SingleThreadedExecutor

    from nodekit.lockstep import CLOCK_PARAMS, ClockMaster
    from nodekit.node import LabNode

    class Device(LabNode):
        PARAMS = {**CLOCK_PARAMS, 'rate_hz': Param(500.0, 'bus rate', range=(1.0, 1000.0))}

        def __init__(self) -> None:
            super().__init__('device_under_test')
            self.clock = ClockMaster.of(self, self.tick)
            time.sleep(0.05)                   # 25 periods while the constructor goes on
            self.ticks: list[int] = []

        def tick(self, t_ns: int) -> None:
            self.ticks.append(t_ns)

    dev = Device()
    try:
        assert dev.exit_code is None and not dev.ticks
        ex = SingleThreadedExecutor()
        ex.add_node(dev)
        t_end = time.monotonic() + 2.0
        while len(dev.ticks) < 10 and time.monotonic() < t_end:
            ex.spin_once(timeout_sec=0.01)
        assert len(dev.ticks) >= 10 and dev.exit_code is None
        ex.remove_node(dev)
    finally:
        dev.destroy_node()
