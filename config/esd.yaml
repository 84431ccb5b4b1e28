# ESD robot graph (namespace /esd). The seed gives no dimensions or device figures; these
# are the project's choices (see README, "ESD robot"). The mock's non-idealities put the
# open-loop error of the circle in the seed's range (mean absolute 0.06-0.10 rad).
/esd/master_console:
  ros__parameters:
    rate_hz: 200.0              # the console chain's rate, designed to the CPU budget: README
    source: scripted
    motion: circle
    amplitude_rad: 0.6          # |theta_d| of the circle
    period_s: 8.0
    cycles: 2.0
    ramp_s: 2.0
    start_s: 3.0                # every node is up and engaged before the motion starts
    teleop_scale: 0.25
    arm_length_mm: 30.0
    noise_mm: 0.005
    resolution_mm: 0.01
/esd/teleop:
  ros__parameters:
    rate_hz: 200.0              # the console's
    scale: 0.25
    tremor_cutoff_hz: 8.0
    arm_length_mm: 30.0
    home_insertion_mm: 20.0
    tool_rate_rad_s: 1.5
    spring_n_per_mm: 0.5
    publish_every: 1            # tip setpoints at the console rate
    tool_publish_every: 5
    console_timeout_s: 0.25
/esd/ik:
  ros__parameters:
    arm_length_mm: 30.0
    insertion_min_mm: 0.0
    insertion_max_mm: 60.0
/esd/feedback_controller:
  ros__parameters:
    mode: closed_loop
    gain: 15.0                  # K (1/s); the graph adds 10-25 ms of loop delay here
    error_limit_rad: 0.3
    rate_limit_mm_s: 20.0
    feedforward: true
    backlash_comp_mm: 0.1
    measurement_timeout_s: 0.1
    measurement_delay_s: 0.025  # tracker latency (15 ms) + two bus cycles
    wire_offset_mm: 2.5
    arm_length_mm: 30.0
    tracking_error_limit_mm: 8.0
    tracking_error_time_s: 0.5
/esd/servo_drive:
  ros__parameters:
    bus_rate_hz: 200.0          # answers every encoder sample of the bus
    drum_radius_mm: 4.0
    lead_mm_per_rev: 2.0
    insertion_range_mm: [0.0, 60.0]
    pair_limit_mm: 5.3
    tool_limit_rad: 1.1
    max_speed_rad_s: 30.0
    following_error_limit_rad: 1.0
    following_error_time_s: 0.3
    interpolate_max_s: 0.012
    setpoint_timeout_s: 0.1
    setpoint_delay_s: 0.005     # lockstep: one console period
/esd/tracker_driver:
  ros__parameters:
    marker_radius_mm: 8.0
    marker_offset_mm: 2.0
    max_residual_mm: 0.5
    timeout_s: 0.2
/esd/mock_arm:
  ros__parameters:
    rate_hz: 200.0              # the motor bus
    substeps: 5                 # drives and physics at 1 kHz (kd/J dt = 0.3)
    arm_length_mm: 30.0
    wire_offset_mm: 2.5
    drum_radius_mm: 4.0
    lead_mm_per_rev: 2.0
    home_insertion_mm: 20.0
    motor_inertia: 0.000002
    motor_viscous: 0.000001
    motor_coulomb: 0.0002
    drive_kp: 0.05
    drive_kd: 0.0006
    torque_limit: 0.2
    encoder_counts_per_rev: 16384
    backlash_mm: 0.1
    tendon_gain: 0.96
    tendon_tau_s: 0.01
    sag_rad: 0.02
    coupling: 0.03
    tracker_rate_hz: 60.0
    tracker_latency_s: 0.015
    tracker_noise_mm: 0.05
    tracker_dropout_prob: 0.002
    tracker_dropout_s: 0.2
    marker_radius_mm: 8.0
    command_timeout_s: 0.03     # the drives' communication watchdog: 6 bus cycles
