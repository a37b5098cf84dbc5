# The Maritime Robotics Otter USV with a 25 kg payload: a 3-DOF hull
# (surge, sway, yaw) for `--vessel otter` / `--vessel-file FILE`.
# Sources: T. I. Fossen, Handbook of Marine Craft Hydrodynamics and Motion
# Control, 2nd ed., Wiley 2021, and its MSS model otter.m; the derivations
# are in crates/adaptive_los_core/src/vessel/hull/otter.rs and docs/HULL.md.
# Units SI; body axes x forward, y starboard, from the origin CO;
# hydrodynamic derivatives with Fossen's sign (<= 0).
name: otter
length_m: 2.0
beam_m: 1.08
mass_kg: 80.0                  # 55 kg hull + 25 kg payload
cg_m: [0.153125, 0.0]          # (55 * 0.2 + 25 * 0.05) / 80
inertia_z_kg_m2: 14.13671875   # about the CG (16.0125 about CO)
water_density_kg_m3: 1025.0
added_mass:
  x_udot_kg: -5.5              # -0.1 * 55 kg
  y_vdot_kg: -82.5             # -1.5 * 55 kg
  n_rdot_kg_m2: -27.221        # -1.7 * I_z(CO)
linear_damping:
  x_u_kg_s: -77.553            # 2 * 119.68 N / 3.0864 m/s (top speed 6 kn)
  y_v_kg_s: 0.0                # sway is damped by the cross-flow drag
  n_r_kg_m2_s: -43.234         # -(I_z + |N_rdot|) / T_yaw, T_yaw = 1 s
quadratic_damping:
  x_uu_kg_m: 0.0
  y_vv_kg_m: 0.0
  n_rr_kg_m2: -432.34          # 10 * N_r
cross_flow:
  drag_coefficient: 1.0        # Hoerner, B / 2T = 0.64
  draft_m: 0.1951
thrusters:                     # the two fixed propellers, no rudder
  - position_m: [-1.0, -0.395] # port
    direction_rad: 0.0
    max_forward_n: 119.68      # 12.2 kgf
    max_astern_n: 66.71        # 6.8 kgf
    time_constant_s: 0.1
  - position_m: [-1.0, 0.395]  # starboard
    direction_rad: 0.0
    max_forward_n: 119.68
    max_astern_n: 66.71
    time_constant_s: 0.1
