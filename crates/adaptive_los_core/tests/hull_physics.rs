//! Physics of the 3-DOF hull alone (the Otter): top speed, drift in a
//! current, sway in a turn, passivity, rotation invariance, step size.

use adaptive_los_core::angle::wrap_to_pi;
use adaptive_los_core::frames::{PointNed, VectorNed};
use adaptive_los_core::vessel::hull::otter::otter;
use adaptive_los_core::vessel::hull::{HullModel, HullSim, HullState, HULL_STEP_S};
use adaptive_los_core::vessel::{Vessel, VesselMode, VesselState};
use nalgebra::{Rotation2, Vector2, Vector3};

fn model() -> HullModel {
    HullModel::new(otter()).expect("built-in Otter")
}

fn at_rest(nu_r: Vector3<f64>) -> HullState {
    HullState {
        position_ned: PointNed::origin(),
        heading_rad: 0.0,
        nu_r,
        thrust_n: [0.0; 4],
    }
}

/// Open loop: both propellers commanded past full forward from rest.
#[test]
fn top_speed_at_full_thrust_is_3_09_m_s() {
    let m = model();
    let mut st = at_rest(Vector3::zeros());
    for _ in 0..600 {
        m.advance_open_loop(
            &mut st,
            &[1e4, 1e4, 0.0, 0.0],
            VectorNed::zeros(),
            0.1,
            HULL_STEP_S,
        );
    }
    let u = st.nu_r[0];
    println!("top speed {u:.4} m/s, thrust {:?}", st.thrust_n);
    assert!((3.0..3.2).contains(&u), "{u}");
    assert!((u - 3.0864).abs() < 1e-3, "{u}");
    assert!(st.nu_r[1].abs() < 1e-12 && st.nu_r[2].abs() < 1e-12);
    assert!((st.thrust_n[0] - 119.68).abs() < 1e-9);
}

/// Zero thrust in a current: the hull stops in the water and drifts with it.
#[test]
fn without_thrust_the_hull_drifts_with_the_current() {
    let m = model();
    let current = VectorNed::new(0.3, -0.4);
    let mut st = at_rest(Vector3::new(2.0, 0.3, 0.2));
    for _ in 0..3000 {
        m.advance_open_loop(&mut st, &[0.0; 4], current, 0.1, HULL_STEP_S);
    }
    let (s, c) = st.heading_rad.sin_cos();
    let nu = st.nu_r;
    let ground = Vector2::new(nu[0] * c - nu[1] * s, nu[0] * s + nu[1] * c) + current;
    println!(
        "after 300 s: nu_r = {nu:?}, |ground - current| = {:.2e}",
        (ground - current).norm()
    );
    assert!(nu[0].abs() < 1e-4, "ur = {}", nu[0]);
    // Sway has only square-law (cross-flow) damping here: it decays like 1 / t.
    assert!(nu[1].abs() < 5e-3 && nu[2].abs() < 1e-3, "{nu:?}");
    assert!((ground - current).norm() < 5e-3);
}

/// A steady starboard turn (r > 0): the hull slips outward, to port (vr < 0).
#[test]
fn a_starboard_turn_sways_the_hull_to_port() {
    let m = model();
    let mut st = at_rest(Vector3::new(2.0, 0.0, 0.0));
    // Port propeller (y = -0.395) harder: bow to starboard.
    for _ in 0..600 {
        m.advance_open_loop(
            &mut st,
            &[110.0, 40.0, 0.0, 0.0],
            VectorNed::zeros(),
            0.1,
            HULL_STEP_S,
        );
    }
    let nu = st.nu_r;
    let beta_r = nu[1].atan2(nu[0]).to_degrees();
    println!("steady turn: nu_r = {nu:?}, beta_r = {beta_r:.2} deg");
    assert!(nu[2] > 0.1, "r = {}", nu[2]);
    assert!(nu[1] < -0.02, "vr = {}", nu[1]);
}

/// Zero thrust, no current: 1/2 nu^T (M_RB + M_A) nu never increases.
#[test]
fn kinetic_energy_never_increases_without_thrust() {
    let m = model();
    for nu0 in [
        Vector3::new(2.0, 0.5, 0.5),
        Vector3::new(-1.0, 1.0, -0.8),
        Vector3::new(0.5, -1.5, 1.0),
    ] {
        let mut st = at_rest(nu0);
        let mut e = m.kinetic_energy_j(&st.nu_r);
        let e0 = e;
        for _ in 0..2000 {
            m.advance_open_loop(&mut st, &[0.0; 4], VectorNed::zeros(), 0.05, HULL_STEP_S);
            let next = m.kinetic_energy_j(&st.nu_r);
            assert!(next <= e * (1.0 + 1e-12), "{next} > {e}");
            e = next;
        }
        assert!(e < 0.01 * e0, "{e} of {e0}");
    }
}

fn vessel(position: PointNed, heading: f64, current: VectorNed) -> Vessel {
    Vessel {
        state: VesselState {
            position_ned: position,
            heading_rad: heading,
            yaw_rate_rad_s: 0.0,
            ur_m_s: 1.5,
            vr_m_s: 0.0,
        },
        current_ned_m_s: current,
        mode: VesselMode::Hull(Box::new(HullSim::otter())),
    }
}

/// psi_d: a 90 deg turn to starboard, then back 45 deg.
fn refs(k: usize) -> (f64, f64) {
    let psi = if k < 200 {
        90f64.to_radians()
    } else {
        45f64.to_radians()
    };
    (psi, 2.0)
}

/// The same manoeuvre, everything rotated by a: the trajectory rotates too.
#[test]
fn a_rotated_scenario_gives_the_rotated_trajectory() {
    let (p0, psi0, c0) = (PointNed::new(3.0, -2.0), 0.3, VectorNed::new(0.3, -0.25));
    let mut base = vessel(p0, psi0, c0);
    let mut track = Vec::new();
    for k in 0..400 {
        let (psi_d, u_rd) = refs(k);
        base.advance(psi_d, u_rd, 0.1);
        track.push(base.state);
    }
    for a in [0.7, -2.5, 3.0, std::f64::consts::PI] {
        let rot = Rotation2::new(a);
        let mut v = vessel(PointNed::from(rot * p0.coords), psi0 + a, rot * c0);
        v.state.heading_rad = wrap_to_pi(v.state.heading_rad);
        let mut worst: f64 = 0.0;
        for (k, s0) in track.iter().enumerate() {
            let (psi_d, u_rd) = refs(k);
            v.advance(wrap_to_pi(psi_d + a), u_rd, 0.1);
            let s = v.state;
            let dp = (s.position_ned.coords - rot * s0.position_ned.coords).norm();
            let dpsi = wrap_to_pi(s.heading_rad - s0.heading_rad - a).abs();
            let dnu = (Vector3::new(s.ur_m_s, s.vr_m_s, s.yaw_rate_rad_s)
                - Vector3::new(s0.ur_m_s, s0.vr_m_s, s0.yaw_rate_rad_s))
            .norm();
            worst = worst.max(dp).max(dpsi).max(dnu);
        }
        println!("rotation {a}: worst difference {worst:.2e}");
        assert!(worst < 1e-9, "rotation {a}: {worst}");
    }
}

/// Halving the internal step moves a 60 s closed-loop run with two turns
/// (about 120 m) by less than 1 mm (measured: 0.08 mm; the clamps of
/// thrust, rate limit and anti-windup make RK4 locally low-order where they
/// switch): h = HULL_STEP_S is converged.
#[test]
fn halving_the_step_changes_the_trajectory_by_under_a_millimetre() {
    let run = |h: f64| {
        let mut sim = HullSim::otter();
        let mut st = vessel(PointNed::origin(), 0.0, VectorNed::new(0.3, 0.2)).state;
        let mut out = Vec::new();
        for k in 0..600 {
            let (psi_d, u_rd) = refs(k);
            sim.advance_with_step(&mut st, VectorNed::new(0.3, 0.2), psi_d, u_rd, 0.1, h);
            out.push(st);
        }
        out
    };
    let (a, b) = (run(HULL_STEP_S), run(HULL_STEP_S / 2.0));
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x.position_ned - y.position_ned).norm())
        .fold(0.0, f64::max);
    let max_vr = a.iter().map(|s| s.vr_m_s.abs()).fold(0.0, f64::max);
    println!("step halving: worst position change {worst:.2e} m; max |vr| {max_vr:.3} m/s");
    assert!(worst < 1e-3, "{worst}");
    assert!(max_vr > 0.05, "{max_vr}");
}

/// The autopilot alone: a 90 deg heading step at 2 m/s stays near the
/// yaw-rate limit (measured 14.4 deg/s for 15), settles on psi_d (0.01 deg
/// by 35 s) and u_rd, and never asks a propeller for more than its bollard
/// thrust. Without the Coriolis cancellation it was 2.7 deg off at 60 s.
#[test]
fn the_autopilot_settles_within_its_limits() {
    let mut sim = HullSim::otter();
    let ap = *sim.autopilot();
    let mut st = vessel(PointNed::origin(), 0.0, VectorNed::zeros()).state;
    let (mut max_r, mut max_f, mut min_f) = (0.0_f64, 0.0_f64, 0.0_f64);
    for _ in 0..600 {
        sim.advance(&mut st, VectorNed::zeros(), 90f64.to_radians(), 2.0, 0.1);
        max_r = max_r.max(st.yaw_rate_rad_s.abs());
        for f in sim.thrust_n() {
            max_f = max_f.max(*f);
            min_f = min_f.min(*f);
        }
    }
    println!(
        "heading step: psi = {:.3} deg, ur = {:.4} m/s, max r = {:.2} deg/s (limit {:.0}), thrust in [{min_f:.1}, {max_f:.1}] N",
        st.heading_rad.to_degrees(),
        st.ur_m_s,
        max_r.to_degrees(),
        ap.yaw_rate_max_rad_s.to_degrees()
    );
    assert!((st.heading_rad.to_degrees() - 90.0).abs() < 0.01);
    assert!((st.ur_m_s - 2.0).abs() < 1e-3);
    assert!(max_r < 1.05 * ap.yaw_rate_max_rad_s, "{max_r}");
    assert!(max_f <= 119.68 + 1e-9 && min_f >= -66.71 - 1e-9);
}
