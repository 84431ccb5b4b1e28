# Delta robot graph (namespace /delta): only what this graph sets differently from the nodes'
# defaults. Every default and limit is written once, in the code (delta_robot/parameters.py
# for what several nodes share: the geometry, the muscles; each node's PARAMS for the rest,
# from its core's dataclass where it has one); `ros2 param describe` shows each with its
# range and meaning. The geometry is the project's choice (the seed gives no dimensions):
# every trajectory of Tables 2-4 and every point of eq. 24 is reachable inside the limits of
# eq. 21 with margin (test_delta_kinematics). A shared value this graph changed would go in
# one /delta/** block. test_config checks that every entry names a declared parameter of
# its node, is valid, and differs from the default.
/delta/encoder_driver:
  ros__parameters:
    publish_every: 2            # the drive loop at 250 Hz on the 500 Hz frames (README, Rates)
/delta/servo_drive:
  ros__parameters:
    frame_rate_hz: 250.0        # the encoder samples it answers (statistics)
    # braid friction compensated with the Dahl model of the muscles (the values identified for
    # them; the mock's own are under mock_delta) instead of a constant friction torque
/delta/fk:
  ros__parameters:
    rate_hz: 250.0              # every sample of the drive loop
/delta/mock_delta:
  ros__parameters:
    answer_every: 2             # lockstep: the encoder driver's publish_every
    tick_publish_hz: 100.0      # lockstep: the trajectory's samples
