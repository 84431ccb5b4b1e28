"""Delta core without ROS: geometry, IK, FK, workspace, trajectories, serial frames, models."""
import math

import numpy as np
import pytest

from delta_robot import serial_frame, trajectories as tj
from delta_robot.devices.muscle import MuscleParams
from delta_robot.muscle_model import pressure_for_force, static_force
from delta_robot.plant import DeltaPlant, PlantParams
from delta_robot.devices.sensors import counts_to_angle, encoder_counts, RAD_PER_COUNT
from delta_robot.kinematics import (Q1_LIMITS, Q3_LIMITS, FKError, ForwardKinematics,
                                    actuator_jacobian, elbows, ik, platform_joints, rotation)
from delta_robot.parameters import default_geometry
from delta_robot.controller import MuscleServo, ServoParams
from delta_robot.workspace import sample

G = default_geometry()
MARGIN = 0.05      # rad from every limit of eq. 21


def test_every_seed_trajectory_and_point_is_reachable_with_margin():
    t = np.linspace(0.0, 4 * np.pi, 2000)
    for name, tr in tj.TRAJECTORIES.items():
        res = ik(G, tr(t), (Q1_LIMITS[0] + MARGIN, Q1_LIMITS[1] - MARGIN),
                 (Q3_LIMITS[0] + MARGIN, Q3_LIMITS[1] - MARGIN))
        assert res.ok.all(), name
    pts = np.array(list(tj.POINTS.values()))
    assert ik(G, pts, (Q1_LIMITS[0] + MARGIN, Q1_LIMITS[1] - MARGIN),
              (Q3_LIMITS[0] + MARGIN, Q3_LIMITS[1] - MARGIN)).ok.all()


def random_poses(n, seed=0):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-100, 100, (n, 2)), rng.uniform(440, 560, n),
                            rng.uniform(-math.pi / 12, math.pi / 12, (n, 3))])


def test_ik_closes_every_chain_and_keeps_the_smaller_root():
    p = random_poses(500)
    res = ik(G, p)
    assert res.ok.mean() > 0.95
    link = platform_joints(G, p) - elbows(G, res.q1)
    np.testing.assert_allclose(np.linalg.norm(link, axis=-1)[res.ok], G.l2, atol=1e-9)
    # the other root: q -> 2 phi - q also closes the chain; it must have the larger |q|
    for k in np.flatnonzero(res.ok)[:50]:
        from scipy.optimize import brentq
        def f(q, i, k=k):
            return np.linalg.norm(platform_joints(G, p[k])[i] - elbows(G, np.full(6, q))[i]) - G.l2
        for i in range(6):
            roots = [brentq(f, a, b, args=(i,)) for a, b in _brackets(lambda q: f(q, i))]
            assert min(roots, key=abs) == pytest.approx(res.q1[k, i], abs=1e-9)


def _brackets(f, lo=-math.pi, hi=math.pi, n=720):
    xs = np.linspace(lo, hi, n)
    ys = np.array([f(x) for x in xs])
    return [(xs[i], xs[i + 1]) for i in range(n - 1) if ys[i] * ys[i + 1] < 0]


def test_ik_vectorised_equals_one_by_one():
    p = random_poses(50, seed=3)
    batch = ik(G, p)
    for k in range(50):
        one = ik(G, p[k])
        np.testing.assert_allclose(one.q1, batch.q1[k], atol=1e-12)
        assert one.ok == batch.ok[k]


def test_secondary_coordinates_rebuild_the_platform_joint():
    p = random_poses(100, seed=5)
    res = ik(G, p)
    joints = platform_joints(G, p)
    for k in range(100):
        for i in range(6):
            # R2 = Rz(zeta) T(R, a, H) Ry(q1) Tz(b) Tx(l1); R3 = R2 Ry(q2) Rz(q3) Tx(l2)
            # (eq. 10, 13)
            def rz(a):
                return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0],
                                 [0, 0, 1]])

            def ry(a):
                return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0],
                                 [-math.sin(a), 0, math.cos(a)]])
            rot = rz(G.zeta[i]) @ ry(res.q1[k, i])
            origin = rz(G.zeta[i]) @ [G.R, G.a[i], G.H] + rot @ [G.l1, 0, G.b]
            tip = origin + rot @ ry(res.q2[k, i]) @ rz(res.q3[k, i]) @ [G.l2, 0, 0]
            np.testing.assert_allclose(tip, joints[k, i], atol=1e-9)


def test_fk_round_trip_to_1e_9_mm():
    p = random_poses(300, seed=7)
    res = ik(G, p)
    fk = ForwardKinematics(G, tj.NOMINAL)
    rng = np.random.default_rng(1)
    for k in np.flatnonzero(res.ok):
        fk.reset(p[k] + rng.normal(0.0, [3, 3, 3, 0.03, 0.03, 0.03]))
        np.testing.assert_allclose(fk.solve(res.q1[k]), p[k], atol=1e-9)


def test_fk_warm_start_follows_a_trajectory():
    tr = tj.TRAJECTORIES['3d_xyz']
    t = np.arange(0.0, 2 * np.pi, 0.002)
    q = ik(G, tr(t)).q1
    fk = ForwardKinematics(G, tr(0.0))
    iters = []
    for k in range(0, len(t), 7):
        np.testing.assert_allclose(fk.solve(q[k]), tr(t[k]), atol=1e-9)
        iters.append(fk.iterations)
    assert max(iters) <= 4


def test_fk_fails_loudly_outside_the_workspace():
    fk = ForwardKinematics(G, tj.NOMINAL)
    q_far = ik(G, tj.NOMINAL).q1 + np.array([1.2, -1.2, 1.2, -1.2, 1.2, -1.2])
    with pytest.raises(FKError):
        fk.solve(q_far)
    # near the boundary: either the true pose or an error, never a wrong pose
    edge = np.array([0.0, 0.0, 500.0, 0.0, 0.0, 0.0])
    for z in np.linspace(500.0, 900.0, 41):
        edge[2] = z
        res = ik(G, edge, (-7, 7), (-7, 7))
        if not res.reachable:
            break
        fk.reset(tj.NOMINAL)
        try:
            p = fk.solve(res.q1)
        except FKError:
            continue
        np.testing.assert_allclose(p, edge, atol=1e-6)


def test_fk_never_returns_another_assembly_mode():
    """The closure equations have other solutions for the same angles (the platform turned
    by about pi, at z ~ 305 or ~ 400 mm for the home angles) that the IK maps back to the
    same angles: from far warm starts the solver returns the true pose or fails, never one of
    them. (Before the orientation check, 400 such starts returned 36 distinct parameter vectors
    besides the true pose, aliases of it and other modes among them; an
    80-cycle repeatability run recorded z = 300 mm for minutes.)"""
    rng = np.random.default_rng(1)
    for target in (tj.NOMINAL, tj.NOMINAL + [30.0, -20.0, 10.0, 0.1, -0.1, 0.2]):
        q1 = ik(G, target).q1
        returned = 0
        for _ in range(200):
            fk = ForwardKinematics(G, target + rng.normal(0.0, [150, 150, 200, 0.6, 0.6, 0.6]),
                                   max_iter=60)
            try:
                p = fk.solve(q1)
            except FKError:
                continue
            returned += 1
            np.testing.assert_allclose(p, target, atol=1e-6)
        assert returned > 150
    # a wrong solution the solver is started on is refused, and a reset recovers
    q1 = ik(G, tj.NOMINAL).q1
    fk = ForwardKinematics(G, [0.0, 0.0, 305.22, 0.0, 0.0, math.pi])
    with pytest.raises(FKError, match='assembly mode'):
        fk.solve(q1)
    fk.reset(tj.NOMINAL)
    np.testing.assert_allclose(fk.solve(q1), tj.NOMINAL, atol=1e-9)


def test_rotation_is_intrinsic_xyz():
    from scipy.spatial.transform import Rotation
    a = np.array([0.2, -0.3, 0.25])
    np.testing.assert_allclose(rotation(a), Rotation.from_euler('XYZ', a).as_matrix(), atol=1e-12)


def test_workspace_sampling():
    poses, ok = sample(G, n=20_000, seed=2)
    assert 0.01 < ok.mean() < 0.9
    assert ok[(np.abs(poses[:, 0]) < 20) & (np.abs(poses[:, 1]) < 20)
              & (np.abs(poses[:, 2] - 500) < 20)].all()
    assert not ok[np.hypot(poses[:, 0], poses[:, 1]) > 480].any()


def test_tracking_program_is_continuous_and_measures_each_trajectory_once():
    prog = tj.tracking_program(['1d_x_alpha', '2d_xz_beta'], periods=1.0)
    t = np.arange(0.0, prog.duration, 0.001)
    p = np.array([prog.at(x)[0] for x in t])
    assert np.abs(np.diff(p[:, :3], axis=0)).max() < 0.2        # mm per ms: no jump
    measured = [s.name for s in prog.segments if s.measured]
    assert measured == ['1d_x_alpha', '2d_xz_beta']


def test_repeatability_program():
    prog = tj.repeatability_program(2)
    assert prog.duration == pytest.approx(2 * 5 * 10.0)
    p, i, local = prog.at(5.0 + 4.5)
    assert prog.segments[i].name == 'P1'
    np.testing.assert_allclose(p, tj.POINTS['P1'])
    with pytest.raises(KeyError):
        tj.tracking_program(['nope'])


def test_serial_frames():
    counts = np.array([0, 1, 65535, 32768, 1234, 40000])
    frame = serial_frame.encode(7, counts)
    assert len(frame) == serial_frame.FRAME_LEN == 16
    assert serial_frame.line_load(500, 115200) < 1.0
    parser = serial_frame.FrameParser()
    # split across reads, preceded by garbage
    out = parser.feed(b'\x00\x13' + frame[:5]) + parser.feed(frame[5:] + frame)
    assert [(s, tuple(c)) for s, c in out] == [(7, tuple(counts))] * 2
    bad = bytearray(frame)
    bad[6] ^= 0x10
    truncated = frame[:9]
    out = parser.feed(bytes(bad) + truncated + serial_frame.encode(8, counts))
    assert [s for s, _ in out] == [8]
    assert parser.corrupt >= 1


def test_encoder_quantisation():
    q = np.array([-1.0, -0.5, 0.0, 0.1, 0.5, 0.52])
    back = counts_to_angle(encoder_counts(q))
    assert np.abs(back - q).max() <= RAD_PER_COUNT / 2 + 1e-12


def test_muscle_model_inverse():
    m = MuscleParams().model()
    eps = np.array([0.05, 0.12, 0.2])
    f = static_force(m, np.array([1e5, 3e5, 5e5]), eps)
    np.testing.assert_allclose(pressure_for_force(m, f, eps, 6e5), [1e5, 3e5, 5e5])
    assert static_force(m, np.array([6e5]), np.array([0.35]))[0] == 0.0   # beyond max contraction
    # the expanded form is Tondu-Lopez's pi r0^2 P [a (1 - k eps)^2 - b]
    p = MuscleParams()
    a, b = 3.0 / math.tan(math.radians(p.braid_angle_deg)) ** 2, \
        1.0 / math.sin(math.radians(p.braid_angle_deg)) ** 2
    np.testing.assert_allclose(f, math.pi * p.radius_m ** 2 * np.array([1e5, 3e5, 5e5])
                               * (a * (1.0 - p.k * eps) ** 2 - b))


def test_servo_output_is_clamped_to_the_valve_range():
    servo = MuscleServo(ServoParams())
    q = np.zeros(6)
    for target in (np.full(6, 3.0), np.full(6, -3.0)):
        for _ in range(100):
            u = servo.step(0.002, q, target, np.full(12, 450.0), np.zeros(6), np.zeros(6))
            assert np.all((u >= 0.0) & (u <= 10.0))


def test_friction_model_asks_the_static_model_for_less_on_the_lengthening_muscle():
    """Moving at constant prescribed speed, the Dahl friction of each muscle settles at its
    Coulomb level against that muscle's lengthening: the compensated servo asks the static
    muscle model for that much less tension on the lengthening muscle and that much more on
    the shortening one (muscle 1 lengthens as q falls), so the measured tensions match."""
    plain = MuscleServo(ServoParams(friction_model=0.0, force_gain_pa_per_n=0.0))
    comp = MuscleServo(ServoParams(friction_model=1.0, force_gain_pa_per_n=0.0))
    m = comp.muscle
    q, v = np.full(6, -0.5), np.full(6, -0.2)             # q falling: muscle 1 lengthens
    for k in range(200):
        qd = q + v * 0.002
        u0 = plain.step(0.002, q, qd, np.full(12, 450.0), v, v)
        u1 = comp.step(0.002, q, qd, np.full(12, 450.0), v, v)
        q = qd
    du = (u1 - u0).reshape(6, 2)
    assert np.all(du[:, 0] < 0) and np.all(du[:, 1] > 0)
    fc = m.friction_n + m.friction_per_bar * comp._pressure * 1e-5
    np.testing.assert_allclose(np.abs(comp.friction.force), fc, rtol=2e-3)   # last pressure


def run_loop(prog, load, servo_params=None, seconds=None, units_seed=None, servo=None):
    """IK -> servo -> plant at 500 Hz control with 4 ms of sensing delay, as in the graph;
    yields (segment index, time in the segment, FK of the measured angles - prescribed).
    ``units_seed``: the rig's twelve muscles and valves drawn from it (None: all nominal)."""
    q0 = ik(G, tj.NOMINAL).q1
    pp = PlantParams(payload_kg=load)
    if units_seed is not None:
        pp = pp.units(np.random.default_rng(units_seed))
    plant = DeltaPlant(G, pp, 0.001, q0, tj.NOMINAL)
    servo = servo or MuscleServo(servo_params or ServoParams())
    fk = ForwardKinematics(G, tj.NOMINAL)
    delayed = [(q0, np.zeros(6))] * 2
    prev = q0
    dt = 0.002
    for k in range(int((seconds or prog.duration) / dt)):
        pd, i, t_in = prog.at(k * dt)
        qd = ik(G, pd).q1
        qd_next = ik(G, prog.at((k + 1) * dt)[0]).q1
        qm = counts_to_angle(encoder_counts(plant.q))
        delayed.append((qm, (qm - prev) / dt))
        prev = qm
        qm_d, vm_d = delayed.pop(0)
        u = servo.step(dt, qm_d, qd, plant.tension, (qd_next - qd) / dt, vm_d)
        plant.step(u)
        plant.step(u)
        if prog.segments[i].measured:
            yield i, t_in, fk.solve(qm) - pd


def closed_loop(name, load, seconds=None, servo_params=None, units_seed=None, periods=1.0):
    """Mean absolute pose error over the measured part of one tracking trajectory."""
    prog = tj.tracking_program([name], periods=periods, move_s=1.0, settle_s=1.0)
    return np.mean([np.abs(e) for _, _, e in run_loop(prog, load, servo_params, seconds,
                                                      units_seed)], axis=0)


def hold_errors(points, servo_params=None):
    """|mean position error| over seconds 4-5 of each hold of one repeatability cycle (mm)."""
    holds = {}
    for i, t_in, e in run_loop(tj.repeatability_program(1, points=points), 0.0, servo_params):
        if 4.0 <= t_in < 5.0:
            holds.setdefault(i, []).append(e[:3])
    return np.array([np.abs(np.mean(v, axis=0)) for v in holds.values()])


def test_closed_loop_tracks_and_the_load_makes_it_worse():
    """The payload the servo is not told of costs it accuracy, less once it has learnt it
    (delta_robot.payload_estimate): the weight that changes along an x stroke lags the move
    when only the integral holds it. Two periods, as the experiment: the first the
    estimate is still learning."""
    free = closed_loop('1d_x_alpha', 0.0, periods=2.0)
    loaded = closed_loop('1d_x_alpha', 1.1, periods=2.0)
    unlearnt = closed_loop('1d_x_alpha', 1.1, servo_params=ServoParams(payload_adapt_per_s=0.0),
                           periods=2.0)
    l_free, l_loaded, l_unlearnt = (np.linalg.norm(v[:3]) for v in (free, loaded, unlearnt))
    print(f'l without load {l_free:.3f} mm, with 1.1 kg {l_loaded:.3f} mm, '
          f'{l_unlearnt:.3f} mm without the payload estimate')
    assert l_free < 1.1                # the seed's 1-D bar (no middleware here: deterministic)
    assert l_loaded > 1.1 * l_free
    assert l_loaded < 0.8 * l_unlearnt


def test_the_payload_estimate_moves_the_integral_s_weight_into_a_mass():
    """PayloadEstimate: each transfer leaves the torque (integral + mass x weight per kg)
    as it was, the mass converges on the one the integral holds, within its bounds; and in
    the loop the servo learns most of the 1.1 kg disc it was not told of."""
    from delta_robot.payload_estimate import PayloadEstimate
    w = np.array([-0.5, -0.3, -0.6, -0.4, -0.7, -0.2])
    extra = np.array([0.1, -0.1, 0.05, 0.0, 0.0, -0.05])         # not along w: stays
    extra -= (extra @ w) / (w @ w) * w
    integral = 1.1 * w + extra
    est = PayloadEstimate()
    for _ in range(500):                                          # 10 s of 20 ms refreshes
        before = integral + est.kg * w
        est.transfer(0.02, integral, w, 1.0, 5.0, 1.0, -0.4, 3.0)
        np.testing.assert_allclose(integral + est.kg * w, before, atol=1e-12)
    assert est.kg == pytest.approx(1.1, rel=1e-3)
    np.testing.assert_allclose(integral, extra, atol=2e-3)
    big = PayloadEstimate()
    for _ in range(500):
        big.transfer(0.02, 10.0 * w, w, 1.0, 50.0, 1.0, -0.4, 3.0)
    assert big.kg == 3.0
    servo = MuscleServo(ServoParams())
    prog = tj.tracking_program(['1d_x_alpha'], periods=1.0, move_s=1.0, settle_s=1.0)
    learnt = [servo.payload.kg for _ in run_loop(prog, 1.1, servo=servo)]
    print(f'payload estimate {learnt[-1]:.3f} kg after the trajectory (mounted: 1.1 kg)')
    assert 0.7 < learnt[-1] < 1.5


def test_hold_integral_gain_removes_the_friction_offset_at_holds():
    """Without the tension integral, the braid friction leaves a static error at a hold
    that ki integrates out slowly (0.25 mm in z at P3/P4 after 4 s); ki_hold while the
    prescribed angle stands still removes it, without a bump when the gain changes."""
    alone = ServoParams(force_integral_pa_per_n_s=0.0)
    boosted = hold_errors(('P3', 'P4'), alone)
    plain_p = ServoParams(ki_hold=ServoParams().ki, force_integral_pa_per_n_s=0.0)
    plain = hold_errors(('P3', 'P4'), plain_p)
    print('hold errors (mm), ki_hold:', boosted.round(3).tolist(), 'ki:', plain.round(3).tolist())
    assert boosted.max() < 0.1 and plain.max() > 2 * boosted.max()
    # its price: the integral built in the settle hold carries into the motion (README)
    l_boost = np.linalg.norm(closed_loop('1d_x_alpha', 0.0, None, alone)[:3])
    l_plain = np.linalg.norm(closed_loop('1d_x_alpha', 0.0, None, plain_p)[:3])
    print(f'1d_x_alpha l {l_boost:.3f} mm with ki_hold, {l_plain:.3f} mm without')
    assert l_boost < 1.25 * l_plain
    servo = MuscleServo(ServoParams())
    q, qd = np.full(6, -0.5), np.full(6, -0.495)
    for _ in range(500):                                    # a hold with a standing error
        u_hold = servo.step(0.002, q, qd, np.full(12, 450.0), np.zeros(6), np.zeros(6)).copy()
    u_move = servo.step(0.002, q, qd, np.full(12, 450.0), np.full(6, 0.01), np.zeros(6))
    assert np.abs(u_move - u_hold).max() < 0.05            # volts: no bump at the switch


def test_the_tension_integral_learns_the_muscles_the_model_misses():
    """The servo's one identified model misses each muscle and valve as built; the
    integral of the tension error, per muscle, takes that up: holds without the static
    friction error, 1d_x_alpha tracked closer on a rig of drawn units (on nominal ones the
    model misses only its identification: 0.67 against 0.75 mm)."""
    without = ServoParams(force_integral_pa_per_n_s=0.0)
    holds = hold_errors(('P3', 'P4'), ServoParams(ki_hold=ServoParams().ki))
    holds_without = hold_errors(('P3', 'P4'), ServoParams(ki_hold=ServoParams().ki,
                                                         force_integral_pa_per_n_s=0.0))
    print('hold errors (mm) with:', holds.round(3).tolist(), 'without:',
          holds_without.round(3).tolist())
    assert holds.max() < 0.75 * holds_without.max()
    l_with = np.linalg.norm(closed_loop('1d_x_alpha', 0.0, units_seed=0)[:3])
    l_without = np.linalg.norm(closed_loop('1d_x_alpha', 0.0, None, without, units_seed=0)[:3])
    print(f'1d_x_alpha l {l_with:.3f} mm with the tension integral, {l_without:.3f} without')
    assert l_with < 0.9 * l_without


def test_platform_teleop_relative_clutched_and_held_at_the_boundary():
    from scipy.spatial.transform import Rotation
    from delta_robot.teleop_core import PlatformTeleop, PlatformTeleopConfig
    tele = PlatformTeleop(PlatformTeleopConfig(scale=1.0, rotation_scale=0.5), G, tj.NOMINAL)
    ident = Rotation.identity()
    m0 = np.array([30.0, -20.0, 100.0])                    # wherever the hand happens to be

    def run(m, rot=ident, follow=True, n=100):
        for _ in range(n):
            out = tele.update(m, rot, follow)
        return out
    out = tele.update(m0, ident, True)
    np.testing.assert_allclose(out.pose, tj.NOMINAL, atol=1e-9)   # engaging: no jump
    out = run(m0 + [10.0, 0.0, 5.0])                       # master z up = platform up (z down)
    np.testing.assert_allclose(out.pose[:3] - tj.NOMINAL[:3], [10.0, 0.0, -5.0], atol=1e-3)
    held = out.pose.copy()
    out = run(m0 + [60.0, 0.0, 5.0], follow=False)         # clutched: the hand moves alone
    assert not out.engaged
    np.testing.assert_allclose(out.pose, held)
    out = tele.update(m0 + [60.0, 0.0, 5.0], ident, True)    # re-engaged: no jump
    np.testing.assert_allclose(out.pose, held, atol=1e-9)
    out = run(m0 + [60.0, 0.0, 5.0], Rotation.from_euler('z', 0.2))  # a turn, halved
    assert abs(out.pose[5] - (held[5] - 0.1)) < 1e-6        # z flipped: gamma turns back
    out = run(m0 + [5000.0, 0.0, 5.0], n=20)               # far out of reach: held, said so
    assert out.at_boundary and bool(ik(G, out.pose).ok) and tele.refused > 0
    out = tele.update(np.array([np.nan, 0.0, 0.0]), ident, True)
    assert tele.rejected == 1 and np.all(np.isfinite(out.pose))
    before = out.pose.copy()
    out = run(m0 + [20.0, 0.0, 0.0], follow=False)          # the operator left: nothing moves
    assert not out.engaged
    np.testing.assert_allclose(out.pose, before)
    # the devices stopped driving: the held setpoint becomes the measured pose (if reachable),
    # and engaging again moves relative to it
    sagged = before + [0.0, 0.0, 4.0, 0.0, 0.0, 0.0]
    assert tele.hold_at(sagged) and not tele.hold_at(before + [5000.0, 0, 0, 0, 0, 0])
    assert not tele.hold_at(np.full(6, np.nan)) and not tele.hold_at(np.zeros(3))
    np.testing.assert_allclose(tele.pose, sagged)
    out = tele.update(m0 + [20.0, 0.0, 0.0], ident, True)
    np.testing.assert_allclose(out.pose, sagged, atol=1e-9)
    assert not tele.hold_at(before)                           # engaged: the teleop drives


def test_friction_model_beats_a_constant_friction_torque():
    """Without middleware timing in the way: the Dahl-model compensation tracks 1d_y_beta
    better than the constant friction feed-forward it replaced (config until this change)."""
    model = np.linalg.norm(closed_loop('1d_y_beta', 0.0)[:3])
    constant = np.linalg.norm(closed_loop('1d_y_beta', 0.0, servo_params=ServoParams(
        friction_model=0.0, friction_ff=0.6))[:3])
    print(f'l with the friction model {model:.3f} mm, with a constant torque {constant:.3f} mm')
    assert model < 0.8 * constant


def test_the_compiled_drive_step_is_the_models_step():
    """delta_robot.devices.drive_step (compiled) against the device models' numpy functions:
    ValveMap, ValveBank, static_force, DahlFriction and the arm dynamics, step by step, for a
    rig whose twelve muscles and valves are each their own (drawn units)."""
    from delta_robot.devices.valve import ValveBank, ValveMap
    from delta_robot.muscle_model import DahlFriction
    p = PlantParams(payload_kg=1.1, load_update_s=1e9).units(np.random.default_rng(3))
    plant = DeltaPlant(G, p, 1e-3, ik(G, tj.NOMINAL).q1, tj.NOMINAL)
    u0 = plant.holding_voltages()
    plant.step(u0, 1)                                         # the one refresh of M, g
    vmap = ValveMap(list(p.valves))
    vmap.play = plant.valve_map.play.copy()
    valves = ValveBank(12, p.valve, 1e-3, np.array([v.time_constant_s for v in p.valves]))
    valves.pressure[:] = plant.valves.pressure
    oldest_first = np.roll(plant._ring, -plant._head, axis=0)           # noqa: SLF001
    valves._queue = type(valves._queue)(list(oldest_first))             # noqa: SLF001
    models = [m.model() for m in p.muscles]
    frictions = [DahlFriction(1, m) for m in models]
    for i, f in enumerate(frictions):
        f.force[:] = plant.friction.force[i]
    q, qd = plant.q.copy(), plant.qd.copy()
    side = plant._side                                        # noqa: SLF001
    for k in range(2000):
        u = u0 + 2.0 * np.sin(0.004 * k + np.arange(12))
        plant.step(u, 1)
        pressure = valves.step(vmap.pressure(u))
        eps = plant._eps_offset - side * np.repeat(q, 2)       # noqa: SLF001
        v = plant._side_rp * np.repeat(qd, 2)                  # noqa: SLF001
        tension = np.array([static_force(m, pressure[i], eps[i])
                            + frictions[i].step(1e-3, v[i:i + 1], pressure[i:i + 1])[0]
                            for i, m in enumerate(models)])
        tau = p.r_p * (tension[0::2] - tension[1::2])
        qd = qd + 1e-3 * (plant._minv @ (tau + plant._gq - p.viscous * qd))   # noqa: SLF001
        q = q + 1e-3 * qd
        lo, hi = plant.stops
        hit = (q < lo) | (q > hi)
        q, qd[hit] = np.clip(q, lo, hi), 0.0
        assert np.allclose(plant.tension, tension, rtol=1e-12, atol=1e-9), k
        assert np.allclose(plant.q, q, rtol=0, atol=1e-12), k


def test_the_servo_steps_between_frames_on_linearly_extrapolated_angles():
    """Seed 002, section 3.3: the control runs faster than the 500 Hz frames come, on the
    frame's angles carried forward with its velocity (delta_robot.controller.between_frames)."""
    from delta_robot.controller import between_frames
    q, v = np.linspace(-0.6, -0.1, 6), np.linspace(-1.0, 1.0, 6)
    steps = between_frames(4_000_000, q, v, 2_000_000, 2)          # 2 ms frames, 1 kHz
    assert [t for t, _ in steps] == [4_000_000, 5_000_000]
    np.testing.assert_array_equal(steps[0][1], q)                   # the frame itself
    np.testing.assert_allclose(steps[1][1], q + v * 1e-3, rtol=0, atol=1e-15)
    four = between_frames(0, q, v, 2_000_000, 4)
    np.testing.assert_allclose(np.diff([a for _, a in four], axis=0), np.tile(v * 5e-4, (3, 1)),
                               atol=1e-15)                          # evenly, in a line
    held = between_frames(0, q, None, 2_000_000, 2)                 # no velocity: they hold
    assert all(np.array_equal(a, q) for _, a in held)
    assert len(between_frames(0, q, v, 2_000_000, 1)) == 1


def test_the_compiled_servo_step_is_the_law_as_written():
    """delta_robot.servo_step against MuscleServo.step_reference (numpy): the same voltages
    and the same state over a run with every branch (start, rate limit, a jump, holds,
    saturation, no velocities, a reset)."""
    from delta_robot.controller import MuscleServo, ServoParams
    from delta_robot.muscle_model import MuscleModel
    rng = np.random.default_rng(4)
    muscles = MuscleModel(c0=0.0028, c1=-0.0089, c2=-0.0017, friction_n=rng.uniform(3, 6, 12),
                          friction_per_bar=2.5, dahl_stiffness_n_per_m=3e5)
    saturated = 0
    for params in (ServoParams(), ServoParams(friction_model=0.0, force_gain_pa_per_n=0.0),
                   ServoParams(force_integral_pa_per_n_s=2000.0)):
        a, b = MuscleServo(params, muscles), MuscleServo(params, muscles)
        q = np.full(6, -0.5)
        for k in range(600):
            q = q + rng.normal(0.0, 0.002, 6) + (0.2 if k == 300 else 0.0)   # a jump at 300
            q_d = -0.5 + 0.3 * np.sin(k / 40.0 + np.arange(6)) * (k % 200 < 150)
            qd_dot = None if k % 97 == 5 else rng.normal(0.0, 0.3, 6) * (k % 50 > 10)
            q_dot = None if k % 31 == 3 else rng.normal(0.0, 0.3, 6)
            tension = rng.uniform(0.0, 1500.0, 12)
            dt = 0.0 if k == 400 else 0.001
            if k == 450:
                a.reset(), b.reset()
            ua = a.step(dt, q, q_d, tension, qd_dot, q_dot)
            ub = b.step_reference(dt, q, q_d, tension, qd_dot, q_dot)
            np.testing.assert_allclose(ua, ub, rtol=1e-12, atol=1e-9, err_msg=str(k))
            for name in ('integral', 'derivative', 'qd_ddot', 'saturated', '_pressure',
                         'tension_integral'):
                np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-12,
                                           atol=1e-9, err_msg=f'{name} at {k}')
            np.testing.assert_allclose(a.friction.force, b.friction.force, rtol=1e-12,
                                       atol=1e-9)
            saturated += int(a.saturated.any())
    assert 0 < saturated < 1800                       # the anti-windup branch both ways


def test_the_weight_at_the_drives_is_the_potential_energy_s_slope():
    """delta_robot.statics by virtual work: the generalised gravity force on each drive angle
    is -dU/dq of the platform's and arms' potential energy (z points down: U = -m g z),
    differenced through the FK; and the servo's feed-forward holds exactly that weight."""
    from delta_robot.statics import GRAVITY, GravityFeedForward, gravity_torques, \
        inverse_jacobian
    p = np.array([40.0, -25.0, 470.0, 0.05, -0.04, 0.03])
    q = ik(G, p).q1
    m, m_arm = 1.3, 0.1
    fk = ForwardKinematics(G, p)

    def energy(qq):
        z_platform = fk.solve(qq)[2] * 1e-3
        z_arms = 0.5e-3 * (G.b * np.cos(qq) - G.l1 * np.sin(qq))   # each arm at half length
        return -GRAVITY * (m * z_platform + m_arm * z_arms.sum())
    h = 1e-6
    slope = np.array([(energy(q + h * np.eye(6)[i]) - energy(q - h * np.eye(6)[i])) / (2 * h)
                      for i in range(6)])
    tau_g = gravity_torques(G, inverse_jacobian(G, p, q), q, m, m_arm)
    np.testing.assert_allclose(tau_g, -slope, atol=2e-4 * np.abs(slope).max())
    ff = GravityFeedForward(G, p)
    np.testing.assert_allclose(ff.update(1e-3, q, m, m_arm), -tau_g, rtol=1e-9)


def test_the_actuator_jacobian_is_the_ik_s_derivative():
    """kinematics.actuator_jacobian (from the closure equations, compiled) against central
    differences of the IK, over poses of the workspace."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        p = tj.NOMINAL + np.concatenate((rng.uniform(-80, 80, 3), rng.uniform(-0.2, 0.2, 3)))
        q = ik(G, p).q1
        dp = np.eye(6) * 1e-6
        fd = (ik(G, p + dp, (-7.0, 7.0), (-7.0, 7.0)).q1
              - ik(G, p - dp, (-7.0, 7.0), (-7.0, 7.0)).q1).T / 2e-6
        np.testing.assert_allclose(actuator_jacobian(G, p, q), fd, atol=1e-6 * np.abs(fd).max())
        np.testing.assert_allclose(actuator_jacobian(G, p), actuator_jacobian(G, p, q))
