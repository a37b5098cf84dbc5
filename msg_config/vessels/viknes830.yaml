# The Viknes 830, an 8.3 m motor cruiser, as a 3-DOF hull (surge, sway,
# yaw) for `--vessel-file FILE`. Source: the maneuvering model of
# Ø. A. G. Loe, "Collision Avoidance for Unmanned Surface Vehicles", MSc
# thesis, NTNU 2008 (mass, inertia, damping and force limits below), as
# used in NTNU's USV simulators. That model has no added mass and a cubic
# yaw damping N_rrr = -3224 kg m^2 s (not in this hull model: left out,
# the autopilot's yaw-rate limit keeps r small); its rudder force limit
# (645 N) is a lateral thruster at the stern here, its propeller a
# forward one. Length from the model's 4.15 m half-length; the beam
# (about 3 m) only enters the cross-flow drag, which is off here (the
# model's sway damping is its Y_|v|v).
# Units SI; body axes x forward, y starboard, from the origin CO;
# hydrodynamic derivatives with Fossen's sign (<= 0).
name: viknes830
length_m: 8.3
beam_m: 3.0
mass_kg: 3980.0
cg_m: [0.0, 0.0]
inertia_z_kg_m2: 19703.0
water_density_kg_m3: 1025.0
added_mass:
  x_udot_kg: 0.0
  y_vdot_kg: 0.0
  n_rdot_kg_m2: 0.0
linear_damping:
  x_u_kg_s: -50.0
  y_v_kg_s: -200.0
  n_r_kg_m2_s: -3224.0
quadratic_damping:
  x_uu_kg_m: -135.0
  y_vv_kg_m: -2000.0
  n_rr_kg_m2: 0.0
cross_flow:
  drag_coefficient: 0.0
  draft_m: 0.5
thrusters:
  - position_m: [-4.15, 0.0]   # propeller
    direction_rad: 0.0
    max_forward_n: 13100.0
    max_astern_n: 6550.0
    time_constant_s: 0.5
  - position_m: [-4.15, 0.0]   # rudder: lateral force at the stern
    direction_rad: 1.5707963267948966
    max_forward_n: 645.0
    max_astern_n: 645.0
    time_constant_s: 0.5
