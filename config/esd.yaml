# ESD robot graph (namespace /esd): only what this graph sets differently from the nodes'
# defaults. Every default and limit is written once, in the code (esd_robot/parameters.py
# for what several nodes share: arm length, wire offset, drum, lead, insertion range; each
# node's PARAMS for the rest, from its core's dataclass where it has one); `ros2 param
# describe` shows each with its range and meaning. The seed gives no dimensions or device
# figures: the defaults are the project's choices (README, "ESD robot"); the mock's
# non-idealities put the open-loop error of the circle in the seed's range. A shared value
# this graph changed would go in one /esd/** block. test_config checks every entry.
/esd/master_console:
  ros__parameters:
    start_s: 3.0                # every node is up and engaged before the motion starts
/esd/teleop:
  ros__parameters:
    publish_every: 1            # tip setpoints at the console rate
    tool_publish_every: 5
    console_timeout_s: 0.25
