//! The Maritime Robotics Otter USV, the default hull: a 2 m catamaran with
//! two fixed propellers and no rudder, so sway is unactuated.
//!
//! Sources: T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and
//! Motion Control*, 2nd ed., Wiley 2021 (its Otter USV example) and the
//! MSS toolbox model `otter.m` that accompanies the book, for: L = 2.0 m,
//! B = 1.08 m, hull 55 kg with CG at x = 0.2 m, payload 25 kg at
//! x = 0.05 m, radius of gyration in yaw R66 = 0.25 L, pontoon centrelines
//! (and propellers) at y = +-0.395 m, pontoon beam 0.25 m, block
//! coefficient 0.4, bollard thrust 24.4 kgf forward and 13.6 kgf astern
//! for both propellers together, top speed 6 knots, yaw time constant
//! T_yaw = 1 s, propeller time constant 0.1 s, and the added-mass
//! rules X_udot = -0.1 m, Y_vdot = -1.5 m (m the 55 kg hull, as in MSS),
//! N_rdot = -1.7 I_z. The derived numbers below are computed from these
//! and rounded; the hull file `msg_config/vessels/otter.yaml` holds the
//! same literals.
//!
//! Two choices differ from MSS: the yaw inertia about CO is the hull's
//! m R66^2 moved from its own CG (x = 0.2 m) plus the payload as a point
//! mass, I_z = 13.75 + 55 * 0.2^2 + 25 * 0.05^2 = 16.0125 kg m^2 (MSS
//! shifts the hull inertia by the combined CG, 15.10 kg m^2); and the
//! added-mass Coriolis terms, Munk moment included, are kept (MSS zeroes
//! them in 3 DOF), since they are part of the relative-velocity model.

use super::params::{
    AddedMass, CrossFlow, HullParams, LinearDamping, QuadraticDamping, ThrusterParams,
};

/// Standard gravity used for the kgf figures, m/s^2.
const G_M_S2: f64 = 9.81;

/// Top speed, 6 knots = 6 * 0.5144 m/s = 3.0864 m/s: with both propellers at
/// full forward thrust, linear surge damping alone balances it there.
pub const OTTER_TOP_SPEED_M_S: f64 = 3.0864;

/// The Otter with its 25 kg payload (80 kg in all).
pub fn otter() -> HullParams {
    // 12.2 kgf forward, 6.8 kgf astern per propeller: 119.68 N and 66.71 N.
    let propeller = |y_m: f64| ThrusterParams {
        // At the stern; x does not enter for a propeller pushing along body x.
        position_m: [-1.0, y_m],
        direction_rad: 0.0,
        max_forward_n: 119.68,
        max_astern_n: 66.71,
        time_constant_s: 0.1,
    };
    debug_assert!((0.5 * 24.4 * G_M_S2 - 119.68).abs() < 0.01);
    HullParams {
        name: "otter".to_string(),
        length_m: 2.0,
        beam_m: 1.08,
        mass_kg: 80.0,
        // (55 * 0.2 + 25 * 0.05) / 80.
        cg_m: [0.153125, 0.0],
        // About the CG: I_z(CO) 16.0125 - 80 * 0.153125^2.
        inertia_z_kg_m2: 14.13671875,
        water_density_kg_m3: 1025.0,
        added_mass: AddedMass {
            x_udot_kg: -5.5,
            y_vdot_kg: -82.5,
            // -1.7 * 16.0125.
            n_rdot_kg_m2: -27.221,
        },
        linear_damping: LinearDamping {
            // -(2 * 119.68 N) / 3.0864 m/s: full thrust balances at top speed.
            x_u_kg_s: -77.553,
            // None in sway: the cross-flow drag damps it (as in MSS).
            y_v_kg_s: 0.0,
            // -(I_z + |N_rdot|) / T_yaw = -43.2335 / 1 s.
            n_r_kg_m2_s: -43.234,
        },
        quadratic_damping: QuadraticDamping {
            x_uu_kg_m: 0.0,
            y_vv_kg_m: 0.0,
            // 10 times the linear yaw damping (MSS).
            n_rr_kg_m2: -432.34,
        },
        cross_flow: CrossFlow {
            // Hoerner's curve at B / 2T = 0.25 / (2 * 0.1951) = 0.64.
            drag_coefficient: 1.0,
            // (80 / 1025) m^3 / (2 pontoons * 0.4 * 0.25 m * 2 m).
            draft_m: 0.1951,
        },
        thrusters: vec![propeller(-0.395), propeller(0.395)],
    }
}
