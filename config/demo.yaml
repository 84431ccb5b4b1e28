# Parameters of the demo graph (nodekit/demo). Node names as launched in namespace /demo.
/demo/device:
  ros__parameters:
    rate_hz: 100.0
    time_constant_s: 0.05
    noise_rad: 0.0001
    command_timeout_s: 0.5
    auto_enable: false
/demo/monitor:
  ros__parameters:
    rate_hz: 50.0
    amplitude_rad: 0.5
    period_s: 2.0
