# Sea-urchin graph (namespace /urchin). The seed gives no shell radius and no actuator
# figures; these are the project's choices (README, "Sea-urchin robot").
/urchin/**:
  ros__parameters:
    shell_radius_m: 0.1
    prism_length_m: 0.04        # k
    contact_offset_m: 0.04      # r: the seed's trajectory script (the text says 0.005)
/urchin/master_console:
  ros__parameters:
    rate_hz: 20.0
    script: ["3 0 0", "40 0.004 0", "5 0 0"]
/urchin/gait:
  ros__parameters:
    rate_hz: 50.0
    stroke_m: 0.026              # the script: 0.03 for one spike
    t_stance_s: 6.5
    t_transfer_s: 6.5
    foot_x_m: 0.10               # the seed: 0.09 for one spike; 0.10 keeps d_3 >= 0 in every heading
    lift_velocity_m_s: 0.0       # the script: 0.02 m/s at the top, the foot then overshoots into the ground
    cmd_timeout_s: 0.5
/urchin/controller:
  ros__parameters:
    mode: pid
    kp: [10.0, 10.0, 10000.0]   # Table 5.1
    ki: [10.0, 10.0, 1000.0]
    kd: [10.0, 10.0, 100.0]
    k_px: [2000.0, 200.0, 2000.0]
    k_v: [10.0, 10.0, 100.0]
/urchin/mock_urchin:
  ros__parameters:
    rate_hz: 250.0              # the sensor bus
    substeps: 4                 # physics at 1 kHz
    tick_publish_hz: 125.0      # lockstep: the gait's (50 Hz) and the console's (20 Hz) samples
    actuator_inertia: [0.2, 0.2, 1.0]
    damping: [0.2, 0.2, 200.0]
    ground_press_m: 0.0002
    body_weight_n: 3.0
