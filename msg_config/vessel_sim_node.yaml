# Parameters of vessel_sim_node (node `vessel_sim`): the paper's Section VI
# vessel and current, with an autopilot that lags the references. They equal
# the built-in defaults. Generated from the node's parameter table
# (`adaptive_los params-file vessel-sim`); `vessel_sim_node --help` and
# `describe_parameters` say the same.
#
#   ros2 run adaptive_los vessel_sim_node --ros-args --params-file vessel_sim_node.yaml
#   vessel_sim_node --ros-args --params-file msg_config/vessel_sim_node.yaml
/**/vessel_sim:
  ros__parameters:

    # --- Timing ---
    # Publications per simulated second. [Hz] range [0.1, 1e3] (start-up only)
    rate_hz: 20.0
    # Simulated seconds per wall second; != 1 publishes /clock. range [1e-3, 1e3]
    # (start-up only)
    time_scale: 1.0
    # Publish /clock also at time_scale 1.
    publish_clock: false
    # Also publish nav/odometry (REP 105: pose in ENU map, twist over ground in
    # FLU base_link). (start-up only)
    publish_odometry: false
    # Hold t = 0 until a guidance node matches, at most this long (wall time). [s]
    # range [0, 3600] (start-up only)
    wait_for_guidance_s: 10.0

    # --- Current and start ---
    # Current speed Uc. [m/s] range [0, 20]
    current_speed_m_s: 1.0
    # Current direction beta_c, flowing toward, clockwise from North. [deg]
    # range [-360, 360]
    current_direction_deg: -40.0
    # Start position North. [m] range [-1e7, 1e7] (start-up only)
    start_north_m: -20.0
    # Start position East. [m] range [-1e7, 1e7] (start-up only)
    start_east_m: 10.0
    # Start heading, clockwise from North. [deg] range [-360, 360] (start-up only)
    start_heading_deg: 0.0
    # Start relative surge speed ur. [m/s] range [-30, 30] (start-up only)
    start_surge_m_s: 5.0

    # --- Vessel and autopilot ---
    # autopilot (lags the references), ideal (psi = psi_d, ur = u_rd at once,
    # Remark 1) or otter (3-DOF hull with two propellers and its heading and surge
    # autopilot: sways, vr != 0; the gains below are the autopilot mode's).
    # (one of: autopilot, ideal, otter)
    vessel_mode: autopilot
    # Hull file of vessel_mode otter (as msg_config/vessels/otter.yaml: mass,
    # inertia, added mass, damping, thrusters); empty: the built-in Otter USV.
    # (start-up only)
    vessel_file: ""
    # Natural frequency omega_n of the heading response. [rad/s] range [1e-3, 100]
    heading_natural_freq_rad_s: 0.5
    # Damping ratio zeta of the heading response. range [1e-3, 100]
    heading_damping: 1.0
    # Yaw-rate limit. [rad/s] range [1e-3, 10]
    yaw_rate_max_rad_s: 0.17453292519943295
    # Time constant T of the surge response. [s] range [1e-3, 1e3]
    surge_time_constant_s: 2.0
    # Surge acceleration limit. [m/s^2] range [1e-3, 100]
    surge_accel_max_m_s2: 0.5

    # --- Hull autopilot (vessel_mode otter; read at start) ---
    # vessel_mode otter: natural frequency of the heading reference model. [rad/s]
    # range [1e-3, 100] (start-up only)
    hull_heading_ref_natural_freq_rad_s: 1.0
    # vessel_mode otter: yaw-rate limit of the heading reference model. [rad/s]
    # range [1e-3, 10] (start-up only)
    hull_yaw_rate_max_rad_s: 0.2617993877991494
    # vessel_mode otter: natural frequency w of the heading PID loop. [rad/s]
    # range [1e-3, 100] (start-up only)
    hull_heading_natural_freq_rad_s: 2.0
    # vessel_mode otter: damping ratio zeta of the heading PID loop.
    # range [1e-3, 100] (start-up only)
    hull_heading_damping: 1.0
    # vessel_mode otter: time constant of the surge reference lag. [s]
    # range [1e-3, 1e3] (start-up only)
    hull_surge_time_constant_s: 1.0
    # vessel_mode otter: limit on the surge reference's rate. [m/s^2]
    # range [1e-3, 100] (start-up only)
    hull_surge_accel_max_m_s2: 0.3
    # vessel_mode otter: natural frequency of the surge PI loop. [rad/s]
    # range [1e-3, 100] (start-up only)
    hull_surge_natural_freq_rad_s: 1.0
    # vessel_mode otter: lowest surge reference followed. [m/s] range [-10, 50]
    # (start-up only)
    hull_surge_min_m_s: 0.0
    # vessel_mode otter: highest surge reference followed (inside the hull's top
    # speed, so thrust is left for steering). [m/s] range [0.01, 50]
    # (start-up only)
    hull_surge_max_m_s: 2.5

    # --- Sensor noise (Gaussian, 0 = off) ---
    # Standard deviation of the position noise. [m] range [0, 100]
    position_noise_std_m: 0.0
    # Standard deviation of the heading noise. [rad] range [0, 3.2]
    heading_noise_std_rad: 0.0
    # Standard deviation of the ur and vr noise. [m/s] range [0, 100]
    velocity_noise_std_m_s: 0.0
    # Seed of the noise generator. (start-up only)
    noise_seed: 1

    # --- Fault injection (all off by default; times are simulated seconds) ---
    # Each tick's sample set (heading, velocity, position) is not published.
    # range [0, 1]
    drop_probability: 0.0
    # Added delay of every sample set. [s] range [0, 10]
    latency_s: 0.0
    # Plus a uniform delay in [0, jitter_s]; order is kept. [s] range [0, 10]
    jitter_s: 0.0
    # This sensor repeats its value from stuck_after_s on (stamps still advance).
    # (one of: none, position, heading, velocity)
    stuck_sensor: none
    # When the stuck sensor freezes. [s] range [0, 1e6]
    stuck_after_s: 0.0
    # Every period (0 = never) a burst of NaN in every field ... [s]
    # range [0, 1e6]
    nan_burst_period_s: 0.0
    # ... lasting this many sample sets. range [1, 1000000]
    nan_burst_length: 1
    # Compass glitch: added to the heading (0 = never) ... [rad] range [-10, 10]
    heading_step_rad: 0.0
    # ... from this time ... [s] range [0, 1e6]
    heading_step_at_s: 0.0
    # ... for this long. [s] range [1e-3, 1e6]
    heading_step_duration_s: 1.0
    # Seed of the drop and jitter draws.
    fault_seed: 1

    # --- ROS ---
    # Node time from /clock (rosgraph_msgs/Clock) instead of the wall clock.
    use_sim_time: false
