# Sea-urchin graph (namespace /urchin): only what this graph sets differently from the nodes'
# defaults. Every default and limit is written once, in the code (urchin_robot/parameters.py
# for what several nodes share: shell radius, prism length, contact offset; each node's
# PARAMS for the rest); `ros2 param describe` shows each with its range and meaning. The
# seed gives no shell radius and no actuator figures: the defaults are the project's choices
# (README, "Sea-urchin robot"). test_config checks every entry.
/urchin/mock_urchin:
  ros__parameters:
    tick_publish_hz: 125.0      # lockstep: the gait's (50 Hz) and the console's (20 Hz) samples
