# The Otter USV (2 m, 3-DOF hull with two propellers, msg_config/vessels/otter.yaml)
# on a route with three 90 deg turns in a 0.4 m/s current.
# Frames: local NED (x North, y East, metres); headings clockwise from North.
name: otter
waypoints_ned: [[0.0, 0.0], [60.0, 0.0], [60.0, 60.0], [0.0, 60.0], [0.0, 120.0]]
start:
  north_m: -5.0
  east_m: -5.0
  heading_deg: 0.0
  surge_m_s: 1.0
current:
  speed_m_s: 0.4          # Uc
  direction_deg: 120.0    # beta_c: flowing toward ESE, across every leg
duration_s: 300.0
dt_s: 0.05                # guidance at 20 Hz
vessel: otter             # the built-in Otter (--vessel-file FILE for another hull)
guidance:
  lookahead_m: 8.0        # Delta: 4 hull lengths
  virtual_speed_m_s: 1.5  # Ut, about half the top speed (3.09 m/s)
  kx: 0.3
  k1: 2.0
  k2: 0.2
  k3: 2.0
  k4: 0.2
  theta_y_bound_m_s: 1.0  # M_theta: above the current, below Ur (about 1.5 m/s)
  alpha_sat: 1.0
  s_max: 0.99
  epsilon_m_s: 0.001
  u_rd_min_m_s: 0.3       # inside the hull autopilot's [0, 2.8] m/s
  u_rd_max_m_s: 2.8
hull_autopilot:
  heading_ref_natural_freq_rad_s: 1.0
  yaw_rate_max_rad_s: 0.26          # 15 deg/s
  heading_natural_freq_rad_s: 2.0
  heading_damping: 1.0
  surge_time_constant_s: 1.0
  surge_accel_max_m_s2: 0.3
  surge_natural_freq_rad_s: 1.0
  surge_min_m_s: 0.0
  surge_max_m_s: 2.8
