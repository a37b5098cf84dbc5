# msg_config/guidance_viknes830.yaml: what `adaptive_los tune --vessel-file
# msg_config/vessels/viknes830.yaml --max-current 1.0` writes (docs/TUNING.md;
# a test keeps the parameters equal to the proposal, and
# tests/python/test_tuned_viknes.py flies them over DDS).
#
# Parameters of guidance_node (node `los_guidance`) proposed by `adaptive_los tune`
# for the hull `viknes830` (msg_config/vessels/viknes830.yaml): L = 8.3 m, top speed 9.67 m/s, yaw rate up to
# 14.9 deg/s, time constants 1 s (surge) and 6.11 s (yaw); currents up to
# 1 m/s in any direction. Rules (docs/TUNING.md), with their numbers:
#   u_rd_max_m_s: 0.9 x top speed 9.67 m/s, rounded: 8.7
#   u_rd_min_m_s: 0.1 x top speed, rounded: 0.97
#   virtual_speed_m_s: 0.5 x top speed, within [1.5 Vc, u_rd_max - Vc] = [1.50, 7.70]: 4.8
#   lookahead_m: max(4 L = 33.20 m, turn radius Ut / r_max = 18.46 m) x 7.594 (the check's search): 250
#   kx: min(1.5 Ut / Delta = 0.029, 0.5 / T_surge = 0.500) 1/s: 0.029
#   k1, k3: 10 Ut / Delta in [0.5, 5] 1/s: 0.5
#   k2, k4: (k1 + Ut / Delta) / T and (kx + k3) / T, T = max(2 Delta / Ut, 5 T_surge, 10 T_yaw) = 104.2 s: 0.005, 0.0051
#   theta_y_bound_m_s: min(2 Vc, Ut): 2
#   lookahead search: the check failed with 33 m: 0 %, 50 m: 0 %, 75 m: 0 %, 110 m: 0 %, 170 m: 0 % converged, so Delta grew by 1.5x per try
# Checked on that hull by a Monte Carlo of 200 runs (seed 1): 100.0 % converged;
# worst final position error 0.062 m, worst final current error 0.001 m/s.
# No path: the node waits for one on guidance/path (or set waypoints); it stops at
# the end of the route. Units in brackets and in the names; frames: local NED.
#
#   guidance_node --ros-args --params-file guidance_node.yaml
/**/los_guidance:
  ros__parameters:

    # --- Law and path ---
    # Guidance law: adaptive (the paper's) or a comparison law with its default
    # gains. (one of: adaptive, los, ilos, alos)
    law: adaptive
    # Path as a flat [n0, e0, n1, e1, ...] list in local NED, at least 2 distinct
    # points. [m]
    # waypoints: []   (empty by default)
    # Geodetic path [lat0, lon0, lat1, lon1, ...] (WGS84); when not empty it
    # replaces waypoints, converted about the datum (the first point if no datum
    # is set). [deg]
    # waypoints_geo: []   (empty by default)
    # Latitude of the local NED origin (WGS84); 0 with datum_longitude_deg 0 means
    # no datum. [deg] range [-90, 90]
    datum_latitude_deg: 0.0
    # Longitude of the local NED origin (WGS84). [deg] range [-180, 180]
    datum_longitude_deg: 0.0

    # --- Guidance law, eqs. (15)-(45) ---
    # Lookahead distance Delta, eq. (15). [m] range [0.1, 1e4]
    lookahead_m: 250.0
    # Speed Ut of the virtual particle, eqs. (6)-(7). [m/s] range [0.01, 50]
    virtual_speed_m_s: 4.8
    # Along-track error gain kx, eq. (37). [1/s] range [1e-3, 100]
    kx: 0.029
    # Cross-track observer injection gain k1, eq. (17). [1/s] range [0, 1e3]
    k1: 0.5
    # Cross-track adaptation gain k2, eq. (18). [1/s^2] range [1e-6, 1e6]
    k2: 0.005
    # Along-track observer injection gain k3, eq. (39); (41) needs kx + k3 > 0.
    # [1/s] range [-100, 1e3]
    k3: 0.5
    # Along-track adaptation gain k4, eq. (40); (41) needs k4 > 0. [1/s^2]
    # range [1e-6, 1e6]
    k4: 0.0051
    # Projection bound M_theta on |theta_y_hat|, eq. (18); keep it below the
    # vessel speed. [m/s] range [1e-3, 50]
    theta_y_bound_m_s: 2.0
    # Saturation v_max of eq. (27): |alpha_y| <= alpha_sat Delta.
    # range [1e-3, 100]
    alpha_sat: 1.0
    # Bound on |s| = |theta_y_hat / Ur| in eq. (26), so its root stays real.
    # range [0.01, 0.999]
    s_max: 0.99
    # sigma of eq. (28), added to Ur below it so eq. (26) stays finite. [m/s]
    # range [1e-6, 1]
    epsilon_m_s: 0.001
    # Lower limit of the surge reference u_rd, eq. (37) (the vessel's speed
    # range). [m/s] range [0, 100]
    u_rd_min_m_s: 0.97
    # Upper limit of u_rd (the hull's top speed through the water); while a limit
    # binds, the particle waits for the vessel. [m/s] range [0.01, 100]
    u_rd_max_m_s: 8.7
    # Past the last waypoint: stop (the particle stops there; once the vessel has
    # passed it, surge_ref is 0 and the route is complete) or continue (the
    # paper's: on along the last segment). (one of: continue, stop)
    end_of_path: stop

    # --- Following and the estimate's status (docs/EQUATIONS.md, 10.1) ---
    # Time constant of the follow check (is the vessel making u_rd and psi_d?) and
    # of the estimate's uncertainty envelope. [s] range [0.1, 600]
    follow_window_s: 5.0
    # u_rd - ur, low-passed over follow_window_s, above half of this holds
    # theta_x_hat; above all of it, the hull is slow and the particle waits for
    # it. [m/s] range [0.01, 10]
    follow_surge_tol_m_s: 0.3
    # A heading this far off psi_d holds theta_y_hat. [rad] range [0.01, 3.2]
    follow_heading_tol_rad: 0.3490658503988659
    # The current estimate is converged once its uncertainty stays below this.
    # [m/s] range [1e-6, 10]
    converged_tol_m_s: 0.05

    # --- Input checks and timing ---
    # Faster ur or vr readings are dropped as sensor faults. [m/s]
    # range [0.1, 100]
    max_relative_speed_m_s: 30.0
    # Positions (and waypoints) farther than this from the NED origin are faults.
    # [m] range [1, 1e8]
    max_position_m: 1000000.0
    # Most waypoints of a path (waypoints and waypoints_geo together, or a
    # nav_msgs/Path); a longer one is refused whole. At most 3500: a DDS parameter
    # reply above 65000 bytes is refused. range [2, 3500]
    max_waypoints: 2000
    # Longest dt the observers integrate over. [s] range [1e-3, 60]
    max_step_s: 5.0
    # A longer gap between steps re-initialises the observers (current kept); also
    # the stamp-glitch threshold; <= max_step_s. [s] range [1e-3, 60]
    reset_after_s: 5.0
    # Older heading, velocity or position stop the references; a stamp this far
    # back means the source restarted. [s] range [1e-3, 3600]
    input_timeout_s: 1.0

    # --- Lifecycle ---
    # Configure and activate at start; false: wait unconfigured for lifecycle
    # change_state. (start-up only)
    autostart: true

    # --- Inputs, frames and outputs (REP 103/105) ---
    # Position and heading from: split (nav/position + nav/heading), odometry
    # (nav/odometry pose; its twist is over ground, unused) or navsatfix (nav/fix
    # about the datum + nav/imu heading). (one of: split, odometry, navsatfix)
    # (start-up only)
    pose_input: split
    # World frame of inputs whose frame_id is empty (a named frame is NED if it is
    # ned or ends in _ned, else ENU). (one of: ned, enu)
    default_world_frame: ned
    # Body frame of twists whose frame_id is empty (a named frame is FRD if it
    # ends in _frd, else FLU). (one of: frd, flu)
    default_body_frame: frd
    # Frame of heading_ref, current direction and vectors: ned (heading clockwise
    # from North) or enu (REP 103 yaw, counter-clockwise from East).
    # (one of: ned, enu)
    output_frame: ned

    # --- ROS ---
    # Node time from /clock (rosgraph_msgs/Clock) instead of the wall clock.
    use_sim_time: false
