"""fk: ``actuators/measured_js`` -> ``measured_cp`` (platform pose, PoseStamped in m), online.

Newton on the six closure equations, warm-started from the last pose (kinematics.
ForwardKinematics), on receipt of an encoder sample at most every 1 / ``rate_hz`` of the
samples' own time (their stamps), stamped with the sample's stamp. A failed solve publishes
nothing, is counted on /diagnostics and restarts the next solve from the last good pose.
"""
from __future__ import annotations

import time

from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from delta_robot.kinematics import FKError, ForwardKinematics
from delta_robot.parameters import ACTUATORS, GEOMETRY, geometry
from delta_robot.pose import pose_msg
from delta_robot.trajectories import NOMINAL
from nodekit.conversions import finite_joint_values
from nodekit.diagnostics import WARN
from nodekit.node import LabNode, stamp_ns
from nodekit.runtime import run_node
from nodekit.params import Param
from nodekit.period_stats import PercentileWindow


class Fk(LabNode):
    PARAMS = {**GEOMETRY,
              'rate_hz': Param(500.0, 'maximum solve rate', range=(1.0, 5000.0))}

    def __init__(self) -> None:
        super().__init__('fk')
        self.fk = ForwardKinematics(geometry(self.p), NOMINAL)
        self.good = NOMINAL.copy()
        self.failures = 0
        self.rejected = 0
        self.solve_time = PercentileWindow()
        self.min_dt_ns = int(0.9e9 / self.p.rate_hz)
        self.last_t = -self.min_dt_ns
        self.pub = self.create_publisher(PoseStamped, 'measured_cp', self.qos_stream)
        self.out = PoseStamped()
        self.out.header.frame_id = 'delta_base'
        self.create_subscription(JointState, 'actuators/measured_js', self.on_js,
                                 self.qos_stream)

        def status():
            pct = self.solve_time.percentiles([50.0, 99.0])
            vals = {'failures': self.failures, 'rejected': self.rejected}
            if pct is not None:
                vals.update(solve_p50_us=f'{1e6 * pct[0]:.1f}', solve_p99_us=f'{1e6 * pct[1]:.1f}')
            return (WARN if self.failures else 0, 'solving', vals)
        self.add_status('fk', status)

    def on_js(self, msg: JointState) -> None:
        t = stamp_ns(msg.header.stamp)
        if t - self.last_t < self.min_dt_ns:
            return
        self.last_t = t
        q = finite_joint_values(msg, ACTUATORS)
        if q is None:
            self.rejected += 1
            return
        t0 = time.perf_counter()
        try:
            p = self.fk.solve(q)
        except FKError as err:
            self.failures += 1
            self.fk.reset(self.good)
            self.report_recurring('fk', f'FK failed: {err}')
            return
        self.solve_time.add(time.perf_counter() - t0)
        self.good = p
        self.pub.publish(pose_msg(p, msg.header.stamp, msg=self.out))
        self.count('measured_cp')


def main() -> None:
    run_node(Fk)


if __name__ == '__main__':
    main()
