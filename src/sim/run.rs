//! The closed loop of one scenario: law and vessel, step after step.

use adaptive_los_core::interface::{GuidanceLaw, IdealSurgeLoop};
use adaptive_los_core::vessel::hull::MAX_THRUSTERS;
use adaptive_los_core::{AnyOutput, LawDetail, VesselMode, VesselState};

use super::{Scenario, SimError};

/// One sample of a run: the vessel at time `t_s` and the law's output there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Simulated time, s.
    pub t_s: f64,
    /// Vessel state at `t_s` (in ideal mode, with psi = psi_d and ur = u_rd).
    pub vessel: VesselState,
    /// Guidance output at `t_s`.
    pub out: AnyOutput,
    /// Delivered thrust of each thruster at `t_s`, N (a hull only; the
    /// hull's thrusters first, then zeros).
    pub thrust_n: Option<[f64; MAX_THRUSTERS]>,
}

/// Runs a scenario with its law (`scenario.law`) and calls `on_sample` at
/// every step, from t = 0 to `duration_s` inclusive. Allocates nothing per
/// step.
///
/// # Errors
/// An invalid scenario, or a guidance step that fails.
pub fn run_with<F: FnMut(&Sample)>(scenario: &Scenario, mut on_sample: F) -> Result<(), SimError> {
    scenario.validate()?;
    let mut law = scenario.build_law()?;
    run_law_with(scenario, &mut law, &mut on_sample)
}

/// As [`run_with`], with a law the caller built (and may inspect
/// afterwards): any [`GuidanceLaw`], including `&mut dyn GuidanceLaw`. The
/// scenario's `law` field is not consulted.
///
/// # Errors
/// A guidance step that fails.
pub fn run_law_with<L, F>(
    scenario: &Scenario,
    law: &mut L,
    mut on_sample: F,
) -> Result<(), SimError>
where
    L: GuidanceLaw + ?Sized,
    L::Detail: Into<LawDetail>,
    F: FnMut(&Sample),
{
    let mut vessel = scenario.vessel()?;
    let dt = scenario.dt_s;
    let steps = (scenario.duration_s / dt).round() as usize;
    // Remark 1: the ideal vessel's surge is the law's own reference.
    let mut surge = IdealSurgeLoop::new(vessel.state.ur_m_s);
    for k in 0..=steps {
        let meas = vessel.state.measurement();
        let ideal = matches!(vessel.mode, VesselMode::Ideal);
        let out = if ideal {
            law.step_ideal(&meas, dt, &mut surge)?
        } else {
            law.step(&meas, dt)?
        }
        .map_detail(Into::into);
        if ideal {
            vessel.state.heading_rad = out.psi_d_rad;
            vessel.state.ur_m_s = out.u_rd_m_s;
            vessel.state.vr_m_s = 0.0;
        }
        on_sample(&Sample {
            t_s: k as f64 * dt,
            vessel: vessel.state,
            out,
            thrust_n: vessel.thrust_n(),
        });
        if k < steps {
            vessel.advance(out.psi_d_rad, out.u_rd_m_s, dt);
        }
    }
    Ok(())
}

/// Runs a scenario and keeps every sample.
///
/// # Errors
/// As [`run_with`].
pub fn run(scenario: &Scenario) -> Result<Vec<Sample>, SimError> {
    let mut samples = Vec::with_capacity((scenario.duration_s / scenario.dt_s) as usize + 2);
    run_with(scenario, |s| samples.push(*s))?;
    Ok(samples)
}
