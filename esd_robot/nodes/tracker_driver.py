"""tracker_driver: optical-tracker marker positions -> the tip pose ``<arm>/measured_cp``.

In: ``<arm>/tracker/markers`` (PoseArray of the three IR markers, m, capture-stamped). Out:
``<arm>/measured_cp`` (PoseStamped, m: tip position and orientation from the least-squares
rigid fit, esd_robot.tracker, with the capture stamp), on receipt. A frame with an occluded
marker, a wrong number of markers, or a fit residual above ``max_residual_mm`` (garbage) is
dropped and counted; a silent tracker is reported by the watchdog.
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import PoseArray, PoseStamped

from esd_robot.joints import ARMS
from esd_robot import tracker as trk
from nodekit.conversions import fill_pose
from nodekit.diagnostics import WARN
from nodekit.node import LabNode
from nodekit.runtime import run_node
from nodekit.params import Param

MM = 1e-3


class TrackerDriver(LabNode):
    PARAMS = {
        'marker_radius_mm': Param(8.0, 'marker triangle radius', range=(0.5, 100.0)),
        'marker_offset_mm': Param(2.0, 'marker plane beyond the tip', range=(-100.0, 100.0)),
        'max_residual_mm': Param(0.5, 'reject fits with a larger rms residual',
                                 range=(0.001, 100.0), live=True),
        'timeout_s': Param(0.2, 'tracker watchdog', range=(0.01, 10.0)),
    }

    def __init__(self) -> None:
        super().__init__('tracker_driver')
        self.layout = trk.marker_layout(self.p.marker_radius_mm, self.p.marker_offset_mm)
        self.dropped = {a: 0 for a in ARMS}
        self.garbage = {a: 0 for a in ARMS}
        self.frames = {a: 0 for a in ARMS}
        self.pub = {a: self.create_publisher(PoseStamped, f'{a}/measured_cp', self.qos_stream)
                    for a in ARMS}
        self.out = {a: PoseStamped() for a in ARMS}
        for a, m in self.out.items():
            m.header.frame_id = f'{a}_base'
        self.wd = {}
        for a in ARMS:
            self.create_subscription(PoseArray, f'{a}/tracker/markers',
                                     lambda m, a=a: self.on_markers(a, m), self.qos_stream)
            self.wd[a] = self.create_watchdog(f'{a}/tracker/markers', self.p.timeout_s, 'hold')
        self.add_status('fit', lambda: (WARN if any(self.garbage.values()) else 0, 'fitting', {
            **{f'{a}_frames': n for a, n in self.frames.items()},
            **{f'{a}_occluded': n for a, n in self.dropped.items()},
            **{f'{a}_rejected': n for a, n in self.garbage.items()}}))

    def on_markers(self, arm: str, msg: PoseArray) -> None:
        self.wd[arm].feed()
        self.frames[arm] += 1
        pts = np.array([(p.position.x, p.position.y, p.position.z) for p in msg.poses]) / MM
        if pts.shape != self.layout.shape:
            self.garbage[arm] += 1
            return
        if not np.all(np.isfinite(pts)):
            self.dropped[arm] += 1
            return
        fit = trk.fit_pose(pts, self.layout)
        if fit is None or fit[2] > self.p.max_residual_mm:
            self.garbage[arm] += 1
            self.report_recurring(f'{arm} frame', f'{arm}: marker frame rejected (bad geometry)')
            return
        quat, p_tip, _ = fit
        self.pub[arm].publish(fill_pose(self.out[arm], p_tip * MM, quat, msg.header.stamp))


def main() -> None:
    run_node(TrackerDriver)


if __name__ == '__main__':
    main()
