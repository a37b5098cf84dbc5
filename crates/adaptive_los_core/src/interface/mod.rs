//! The interface of every guidance law, so that a simulator, a comparison
//! or a ROS node can swap them: measurements and a time step in, heading
//! and surge references out (one call per tick, as nav2's controller
//! plugins). This layer knows no particular law; the laws are in
//! [`crate::laws`] and the enum of all of them in [`crate::registry`].

mod ideal;
mod measurement;
mod output;

pub use ideal::IdealSurgeLoop;
pub use measurement::{check_speed, check_time_step, Measurement};
pub use output::GuidanceOutput;

use crate::error::GuidanceError;
use crate::path::WaypointPath;

/// A guidance law on a waypoint path.
pub trait GuidanceLaw {
    /// The law's own states and flags, carried by every output.
    type Detail;

    /// Short lowercase name: `adaptive`, `los`, `ilos` or `alos`.
    fn name(&self) -> &'static str;

    /// One guidance step. `dt_s` is the time since the previous step; on the
    /// first step after construction, [`reset`](Self::reset) or
    /// [`set_path`](Self::set_path) the virtual particle starts at the first
    /// waypoint and `dt_s` is only validated.
    ///
    /// # Errors
    /// A non-finite or out-of-range measurement, or `dt_s` not in
    /// (0, `max_step_s`]. The state is then left untouched.
    fn step(
        &mut self,
        meas: &Measurement,
        dt_s: f64,
    ) -> Result<GuidanceOutput<Self::Detail>, GuidanceError>;

    /// What [`step`](Self::step) would return, without changing the state.
    ///
    /// # Errors
    /// As [`step`](Self::step).
    fn preview(
        &self,
        meas: &Measurement,
        dt_s: f64,
    ) -> Result<GuidanceOutput<Self::Detail>, GuidanceError>;

    /// One step after a gap of `gap_s` seconds without usable measurements,
    /// longer than a step the law should integrate over (the paper's law
    /// keeps its particle's clock running and its learned current, and
    /// re-seeds its error estimates: `AdaptiveLos::step_after_gap`).
    ///
    /// The default, used by the comparison laws, is the documented fallback:
    /// forget everything ([`reset`](Self::reset)) and take a first step, so
    /// the particle restarts at the first waypoint. Their integral states
    /// (y_int, beta_hat) compensate the current for the errors they have
    /// seen, which the gap made meaningless.
    ///
    /// # Errors
    /// A non-finite or out-of-range measurement, or `gap_s` not finite and
    /// > 0. The state is then left untouched.
    fn step_after_gap(
        &mut self,
        meas: &Measurement,
        gap_s: f64,
    ) -> Result<GuidanceOutput<Self::Detail>, GuidanceError> {
        check_time_step(gap_s, f64::INFINITY)?;
        // Validates the measurement before anything is forgotten. On the
        // first step after a reset dt is only validated, so any valid dt
        // will do.
        self.preview(meas, f64::MIN_POSITIVE)?;
        self.reset();
        self.step(meas, f64::MIN_POSITIVE)
    }

    /// The first step after the law was switched off and on again (a
    /// managed node deactivated, an operator at the helm): the vessel may
    /// be anywhere, so the particle restarts at the point of the path
    /// nearest the vessel rather than where it would have got to, and
    /// nothing is integrated across the pause. What the law learned is
    /// kept (each law says how).
    ///
    /// # Errors
    /// A non-finite or out-of-range measurement. The state is then left
    /// untouched.
    fn resume_at(
        &mut self,
        meas: &Measurement,
    ) -> Result<GuidanceOutput<Self::Detail>, GuidanceError>;

    /// One step of Remark 1's ideal vessel, which tracks the heading and
    /// surge references exactly: its relative surge speed *is* the u_rd this
    /// step produces (ur = u_rd, vr = 0; `meas.ur_m_s` and `meas.vr_m_s`
    /// are ignored). That is an algebraic loop, since u_rd depends on Ur
    /// through alpha_y and the observers; `surge` solves it
    /// (see [`IdealSurgeLoop`]).
    ///
    /// The default tries the step with [`preview`](Self::preview), then takes
    /// it at the solution; a law can do better (the paper's law keeps its
    /// last trial).
    ///
    /// # Errors
    /// As [`step`](Self::step).
    fn step_ideal(
        &mut self,
        meas: &Measurement,
        dt_s: f64,
        surge: &mut IdealSurgeLoop,
    ) -> Result<GuidanceOutput<Self::Detail>, GuidanceError> {
        let mut trial = Measurement {
            vr_m_s: 0.0,
            ..*meas
        };
        let (ur_m_s, ()) = surge.solve(|ur_m_s| {
            trial.ur_m_s = ur_m_s;
            Ok((self.preview(&trial, dt_s)?.u_rd_m_s, ()))
        })?;
        trial.ur_m_s = ur_m_s;
        self.step(&trial, dt_s)
    }

    /// Replaces the path; the particle restarts at its first waypoint on the
    /// next step. What each law keeps across the change is documented on the
    /// law.
    fn set_path(&mut self, path: WaypointPath);

    /// Forgets every learned state; the particle restarts at the first
    /// waypoint on the next step.
    fn reset(&mut self);

    /// The path in force.
    fn path(&self) -> &WaypointPath;
}
