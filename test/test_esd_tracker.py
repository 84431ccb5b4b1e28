"""esd_robot.tracker (the rigid fit of the markers) and the optical tracker device
(esd_robot.devices.optical_tracker), without ROS."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from esd_robot import tracker as trk
from esd_robot.devices.optical_tracker import OpticalTracker, TrackerParams


def test_rigid_fit_recovers_pose_with_noise_and_rejects_dropout():
    lay = trk.marker_layout(8.0)
    rot = Rotation.from_rotvec([0.4, -0.2, 0.0])
    p = np.array([3.0, -2.0, 45.0])
    m = trk.markers_world(rot, p, lay)
    q2, p2, rms = trk.fit_pose(m, lay)
    r2 = Rotation.from_quat(q2)
    assert rms < 1e-9 and np.allclose(p2, p) and (r2.inv() * rot).magnitude() < 1e-9
    noisy = m + np.random.default_rng(1).normal(0, 0.05, m.shape)
    q3, _, rms = trk.fit_pose(noisy, lay)
    assert 0 < rms < 0.2 and (Rotation.from_quat(q3).inv() * rot).magnitude() < 0.02
    # the fit is scipy's (align_vectors), whatever the pose
    rng = np.random.default_rng(2)
    for _ in range(200):
        r = Rotation.from_rotvec(rng.normal(size=3) * 1.5)
        mm = trk.markers_world(r, rng.normal(size=3) * 20, lay) + rng.normal(0, 0.05, (3, 3))
        ref, _ = Rotation.align_vectors(mm - mm.mean(0), lay - lay.mean(0))
        assert (Rotation.from_quat(trk.fit_pose(mm, lay)[0]).inv() * ref).magnitude() < 1e-9
    m[1] = np.nan
    assert trk.fit_pose(m, lay) is None
    assert trk.fit_pose(np.zeros((3, 3)), lay) is None


def test_tracker_device_rate_latency_dropout():
    tr = OpticalTracker(TrackerParams(rate_hz=50.0, latency_s=0.02, dropout_prob=1.0,
                                      dropout_s=0.1))
    m = np.zeros((3, 3))
    frames = []
    for k in range(100):
        t = k * 0.001
        if tr.capture_due(t):
            tr.capture(t, m)
        frames += [(t, tc, x) for tc, x in tr.delivered(t)]
    assert [round(tc, 3) for _, tc, _ in frames] == [0.0, 0.02, 0.04, 0.06]
    assert all(t - tc >= 0.02 - 1e-9 for t, tc, _ in frames)
    assert all(np.isnan(x).any() for _, _, x in frames)       # dropout every frame
    with pytest.raises(ValueError):
        OpticalTracker(TrackerParams(rate_hz=120.0))
