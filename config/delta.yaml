# Delta robot graph (namespace /delta). The seed gives no dimensions; the geometry is the
# project's choice: every trajectory of Tables 2-4 and every point of eq. 24 is reachable
# inside the limits of eq. 21 with margin (test_delta_kinematics). The base frame U0 is on
# top with z pointing down to the platform (the platform hangs from the arms). Lengths mm.
/delta/**:
  ros__parameters:
    R_mm: 250.0
    H_mm: -200.0
    b_mm: 20.0
    l1_mm: 300.0
    l2_mm: 800.0
    r_mm: 100.0
    h_mm: 0.0
    zeta_deg: [-45.0, 45.0, 75.0, 165.0, 195.0, 285.0]
    a_mm: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    d_mm: [-60.0, 60.0, -60.0, 60.0, -60.0, 60.0]
    muscle_rest_length_m: 0.40
    muscle_radius_m: 0.010
    muscle_braid_angle_deg: 23.0
    supply_bar: 6.0
    pulley_diameter_mm: 63.66
/delta/trajectory:
  ros__parameters:
    mode: tracking
    rate_hz: 100.0
    periods: 2.0
    move_s: 3.0
    settle_s: 2.0
    start_s: 3.0
/delta/encoder_driver:
  ros__parameters:
    baud: 115200
    frame_rate_hz: 500.0
    publish_every: 2            # the drive loop at 250 Hz on the 500 Hz frames (README, Rates)
/delta/servo_drive:
  ros__parameters:
    frame_rate_hz: 250.0        # the encoder samples it answers (statistics)
    kp: 40.0
    ki: 100.0
    kd: 0.4
    ki_hold: 250.0              # while the prescribed angle stands still (holds): README
    cocontraction_n: 900.0
    force_gain_pa_per_n: 300.0
    # braid friction compensated with the Dahl model of the muscles (the values identified for
    # them; the mock's own are under mock_delta) instead of a constant friction torque
    friction_ff: 0.0
    friction_model: 1.0
    model_friction_n: 3.0
    model_friction_per_bar: 3.0
    model_dahl_stiffness: 300000.0
    lead_s: 0.02
    inertia_ff: 0.02
    fault_error_rad: 0.15
/delta/fk:
  ros__parameters:
    rate_hz: 250.0              # every sample of the drive loop
/delta/mock_delta:
  ros__parameters:
    rate_hz: 500.0              # converter frames
    answer_every: 2             # lockstep: the encoder driver's publish_every
    tick_publish_hz: 100.0      # lockstep: the trajectory's samples
    substeps: 2                 # physics at 1 kHz
    payload_kg: 0.0
    platform_mass_kg: 0.8
    arm_inertia: 0.004
    viscous: 0.6
    muscle_friction_n: 3.0
    muscle_friction_per_bar: 3.0
    muscle_dahl_stiffness: 300000.0
    valve_tau_s: 0.012
    valve_delay_s: 0.002
    force_samples: 40            # per 2 ms tick: 40 per control period
    force_every: 2               # one block of 80 readings every 4 ms
    force_noise_v: 0.02
