//! A law and a vessel model closed into a loop, step after step: the inner
//! loop of every simulator of the project (offline runs, studies, the
//! simulated-vessel node's tests), pure like the rest of the core.

use crate::angle::wrap_to_pi;
use crate::frames::VectorNed;
use crate::interface::{GuidanceLaw, GuidanceOutput, IdealSurgeLoop};
use crate::vessel::{Vessel, VesselMode, VesselState};
use crate::GuidanceError;

/// Runs `law` on `vessel` for `steps` steps of `dt_s` (`steps + 1` outputs,
/// t = 0 to `steps * dt_s` inclusive) and calls `on_step(t_s, vessel,
/// output)` at each, with the vessel as it was measured. In ideal mode
/// (Remark 1 of [1]) the surge is the law's own reference, through
/// [`IdealSurgeLoop`], and the vessel shown is the one the reference
/// describes. Allocates nothing.
///
/// # Errors
/// The first guidance step that fails.
pub fn run<L, F>(
    law: &mut L,
    vessel: &mut Vessel,
    dt_s: f64,
    steps: usize,
    mut on_step: F,
) -> Result<(), GuidanceError>
where
    L: GuidanceLaw + ?Sized,
    F: FnMut(f64, &Vessel, GuidanceOutput<L::Detail>),
{
    let mut surge = IdealSurgeLoop::new(vessel.state.ur_m_s);
    for k in 0..=steps {
        let meas = vessel.state.measurement();
        let ideal = matches!(vessel.mode, VesselMode::Ideal);
        let out = if ideal {
            law.step_ideal(&meas, dt_s, &mut surge)?
        } else {
            law.step(&meas, dt_s)?
        };
        let (psi_d_rad, u_rd_m_s) = (out.psi_d_rad, out.u_rd_m_s);
        if ideal {
            vessel.state.heading_rad = psi_d_rad;
            vessel.state.ur_m_s = u_rd_m_s;
            vessel.state.vr_m_s = 0.0;
        }
        on_step(k as f64 * dt_s, vessel, out);
        if k < steps {
            vessel.advance(psi_d_rad, u_rd_m_s, dt_s);
        }
    }
    Ok(())
}

/// Steady state the law must reach on a straight segment: the ground
/// velocity is Ut along gamma_p, so the water-relative velocity is
/// Ut (cos gamma_p, sin gamma_p) - (Vx, Vy). Returns (speed through the
/// water u_rd, heading psi, absolute sideslip beta), m/s and radians.
pub fn analytic_steady_state(
    gamma_p_rad: f64,
    virtual_speed_m_s: f64,
    current_ned_m_s: VectorNed,
) -> (f64, f64, f64) {
    let ground = virtual_speed_m_s * VectorNed::new(gamma_p_rad.cos(), gamma_p_rad.sin());
    let water = ground - current_ned_m_s;
    let psi = water.y.atan2(water.x);
    (water.norm(), psi, wrap_to_pi(gamma_p_rad - psi))
}

/// Absolute sideslip beta = course - heading (radians, wrapped).
pub fn absolute_sideslip_rad(state: &VesselState, current_ned_m_s: VectorNed) -> f64 {
    let v = state.ground_velocity_ned(current_ned_m_s);
    wrap_to_pi(v.y.atan2(v.x) - state.heading_rad)
}
