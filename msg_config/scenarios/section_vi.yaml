# Lekkas & Fossen (2014), Section VI: the paper's simulation scenario.
# Frames: local NED (x North, y East, metres); headings clockwise from North.
name: section_vi
waypoints_ned: [[0.0, 0.0], [60.0, 200.0]]   # gamma_p = 73.30 deg
start:
  north_m: -20.0
  east_m: 10.0
  heading_deg: 0.0
current:
  speed_m_s: 1.0          # Uc
  direction_deg: -40.0    # beta_c: direction the current flows toward
duration_s: 250.0
dt_s: 0.01
vessel: ideal             # ideal (Remark 1) | autopilot | otter
guidance:
  lookahead_m: 50.0       # Delta
  virtual_speed_m_s: 5.0  # Ut
  kx: 0.5
  k1: 10.0
  k2: 0.8
  k3: 10.0
  k4: 1.0
  # Design constants the paper leaves open; never active in this scenario.
  theta_y_bound_m_s: 2.5  # M_theta
  alpha_sat: 1.0          # v_max of eq. (27)
  s_max: 0.99
  epsilon_m_s: 0.001      # sigma of eq. (28)
