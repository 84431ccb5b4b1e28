# Delta robot graph (namespace /delta): only what this graph sets differently from the nodes'
# defaults. Every default and limit is written once, in the code (delta_robot/parameters.py
# for what several nodes share: the geometry, the muscles; each node's PARAMS for the rest,
# from its core's dataclass where it has one); `ros2 param describe` shows each with its
# range and meaning. The geometry is the project's choice (the seed gives no dimensions):
# every trajectory of Tables 2-4 and every point of eq. 24 is reachable inside the limits of
# eq. 21 with margin (test_delta_kinematics). A shared value this graph changed would go in
# one /delta/** block. test_config checks that every entry names a declared parameter of
# its node, is valid, and differs from the default.
/delta/fk:
  ros__parameters:
    rate_hz: 250.0              # the pose at every second frame (delta_robot/README.md)
/delta/mock_delta:
  ros__parameters:
    tick_publish_hz: 100.0      # lockstep: the trajectory's samples
