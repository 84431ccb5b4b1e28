# Parameters of the demo graph (nodekit/demo; node names as launched in namespace /demo):
# only what the graph sets differently from the nodes' defaults, which are its settings
# today (test_config checks every entry). Add a block to change one, e.g.
#   /demo/device:
#     ros__parameters:
#       noise_rad: 0.001
