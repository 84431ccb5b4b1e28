"""nodekit.conversions: message <-> numpy conversions."""


def test_pose_to_np_refuses_what_it_cannot_normalise():
    from geometry_msgs.msg import Pose

    from nodekit.conversions import pose_parts, pose_to_np
    ok = Pose()
    ok.orientation.w = 2.0
    p, r = pose_to_np(ok)
    assert abs(r.as_quat()[3] - 1.0) < 1e-12
    for q in ((0.0, 0.0, 0.0, 0.0), (1e308, 1e308, 0.0, 0.0), (float('nan'), 0.0, 0.0, 1.0)):
        bad = Pose()
        bad.orientation.x, bad.orientation.y, bad.orientation.z, bad.orientation.w = q
        assert pose_to_np(bad) is None and pose_parts(bad) is None, q     # found by fuzzing
