//! The closed loop of one scenario: law and vessel, step after step.

use adaptive_los_core::closed_loop;
use adaptive_los_core::interface::GuidanceLaw;
use adaptive_los_core::vessel::hull::MAX_THRUSTERS;
use adaptive_los_core::{AnyOutput, LawDetail, VesselState};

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
    let steps = (scenario.duration_s / scenario.dt_s).round() as usize;
    closed_loop::run(law, &mut vessel, scenario.dt_s, steps, |t_s, v, out| {
        on_sample(&Sample {
            t_s,
            vessel: v.state,
            out: out.map_detail(Into::into),
            thrust_n: v.thrust_n(),
        });
    })?;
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
