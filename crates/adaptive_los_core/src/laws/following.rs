//! The part every *path-following* law shares (LOS, ILOS, ALOS): the
//! virtual particle and segment bookkeeping, the common parameters, the
//! constant surge reference Ut and the [`GuidanceLaw`] implementation.
//! Each law supplies only its heading law and its state through
//! [`HeadingLaw`].
//!
//! These laws steer onto the line but hold ur = Ut, so nothing makes the
//! vessel keep pace with the particle: the along-track error xe (measured
//! against the same particle as for the paper's law, eqs. 6-10) drifts
//! whenever the current has an along-path component.

use crate::error::{check, GuidanceError};
use crate::interface::{check_time_step, GuidanceLaw, GuidanceOutput, Measurement};
use crate::math::{rk4_with_input, substeps};
use crate::path::{PathErrors, WaypointPath};

/// The parameters every path-following law has, validated in one place.
/// Defaults: the Section VI values Delta = 50 m, Ut = 5 m/s and the input
/// limits of the paper's law.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct FollowingParams {
    /// Lookahead distance Delta, metres.
    pub lookahead_m: f64,
    /// Speed Ut of the virtual particle, m/s; also the constant surge
    /// reference ur_d.
    pub virtual_speed_m_s: f64,
    /// Largest |ur| or |vr| accepted, m/s.
    pub max_relative_speed_m_s: f64,
    /// Longest time step accepted by one call, s.
    pub max_step_s: f64,
}

impl Default for FollowingParams {
    fn default() -> Self {
        Self {
            lookahead_m: 50.0,
            virtual_speed_m_s: 5.0,
            max_relative_speed_m_s: 30.0,
            max_step_s: 5.0,
        }
    }
}

impl FollowingParams {
    /// Checks every field.
    ///
    /// # Errors
    /// The first field that is not finite and positive.
    pub fn validate(&self) -> Result<(), GuidanceError> {
        for (name, value) in [
            ("lookahead_m", self.lookahead_m),
            ("virtual_speed_m_s", self.virtual_speed_m_s),
            ("max_relative_speed_m_s", self.max_relative_speed_m_s),
            ("max_step_s", self.max_step_s),
        ] {
            check(name, value, value > 0.0, "must be > 0")?;
        }
        Ok(())
    }
}

/// Where the particle is and what the errors are at the end of one
/// interval, for a heading law to use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// Errors at the end of the interval, eqs. (8)-(10).
    pub errors: PathErrors,
    /// gamma_p of the active segment, radians.
    pub gamma_p_rad: f64,
    /// ye at the start of the interval, in the frame of the active segment
    /// (the current ye, held, right after a segment switch).
    pub ye_start_m: f64,
}

impl Tick {
    /// ye at fraction `tau` in [0, 1] of the interval (linear between samples).
    pub fn ye_at(&self, tau: f64) -> f64 {
        self.ye_start_m + (self.errors.ye_m - self.ye_start_m) * tau
    }
}

/// RK4 of a scalar state x' = f(x, tau) over one interval of `dt_s`
/// seconds, where tau in [0, 1] is the fraction of the interval (for an
/// input interpolated between samples, as [`Tick::ye_at`]), in sub-steps
/// sized to `rate_bound_per_s`, a bound on |df/dx|.
pub fn integrate_over(
    x0: f64,
    dt_s: f64,
    rate_bound_per_s: f64,
    f: impl Fn(f64, f64) -> f64,
) -> f64 {
    let n = substeps(dt_s, rate_bound_per_s.max(1.0));
    rk4_with_input(
        x0,
        dt_s / n as f64,
        n,
        |k| k as f64 / n as f64,
        |t0, t1| 0.5 * (t0 + t1),
        |x, tau| f(*x, *tau),
        |x| x,
    )
}

/// A path-following heading law: its parameters, its learned state and
/// how both give psi_d. [`PathFollowing`] does the rest.
pub trait HeadingLaw {
    /// The law's parameters.
    type Params: Copy + std::fmt::Debug + PartialEq;
    /// What the law learns (`()` for none). Zero at the start.
    type State: Copy + Default + std::fmt::Debug + PartialEq;
    /// What every output carries of the law.
    type Detail;

    /// Short lowercase name.
    const NAME: &'static str;

    /// The parameters every path-following law has.
    fn following(p: &Self::Params) -> FollowingParams;

    /// Checks every field, the common ones included.
    ///
    /// # Errors
    /// The first invalid field.
    fn validate(p: &Self::Params) -> Result<(), GuidanceError>;

    /// The state at the end of an interval of `dt_s` seconds, from its
    /// value at the start (not called on a first step).
    fn integrate(p: &Self::Params, state: Self::State, tick: &Tick, dt_s: f64) -> Self::State;

    /// psi_d at the end of the interval, radians (wrapped).
    fn heading(p: &Self::Params, state: &Self::State, tick: &Tick, meas: &Measurement) -> f64;

    /// The output's detail.
    fn detail(state: &Self::State) -> Self::Detail;
}

/// Virtual particle and segment bookkeeping.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tracker {
    time_s: f64,
    segment: usize,
    /// ye of the previous step, in that step's segment frame; `None` before
    /// the first step.
    prev_ye_m: Option<f64>,
}

impl Tracker {
    const INITIAL: Tracker = Tracker {
        time_s: 0.0,
        segment: 0,
        prev_ye_m: None,
    };
}

/// A path-following law on a waypoint path: `H`'s heading law, a constant
/// surge reference Ut, and the particle of eqs. (6)-(7).
#[derive(Debug, Clone)]
pub struct PathFollowing<H: HeadingLaw> {
    params: H::Params,
    path: WaypointPath,
    tracker: Tracker,
    state: H::State,
}

impl<H: HeadingLaw> PathFollowing<H> {
    /// A law with its state at zero.
    ///
    /// # Errors
    /// Invalid parameters.
    pub fn new(params: H::Params, path: WaypointPath) -> Result<Self, GuidanceError> {
        H::validate(&params)?;
        Ok(Self {
            params,
            path,
            tracker: Tracker::INITIAL,
            state: H::State::default(),
        })
    }

    /// The parameters in force.
    pub fn params(&self) -> &H::Params {
        &self.params
    }

    /// The learned state as of the last step.
    pub fn state(&self) -> &H::State {
        &self.state
    }

    /// Validates the inputs, moves the particle by `dt_s` (not on the first
    /// step), evaluates eqs. (5)-(10), integrates the law's state and
    /// evaluates its heading.
    #[allow(clippy::type_complexity)]
    fn advance(
        &self,
        meas: &Measurement,
        dt_s: f64,
    ) -> Result<(Tracker, H::State, GuidanceOutput<H::Detail>), GuidanceError> {
        let c = H::following(&self.params);
        meas.validate(c.max_relative_speed_m_s)?;
        check_time_step(dt_s, c.max_step_s)?;
        let t = &self.tracker;
        let started = t.prev_ye_m.is_some();
        let time_s = if started { t.time_s + dt_s } else { t.time_s };
        let s_m = c.virtual_speed_m_s * time_s;
        let segment = self.path.segment_at(s_m, t.segment);
        let gamma_p_rad = self.path.gamma_p_rad(segment);
        let particle_ned = self.path.point_at(s_m, segment);
        let errors = self
            .path
            .errors_on(meas.position_ned, particle_ned, segment);
        let ye_start_m = match t.prev_ye_m {
            Some(ye) if segment == t.segment => ye,
            _ => errors.ye_m,
        };
        let tick = Tick {
            errors,
            gamma_p_rad,
            ye_start_m,
        };
        let state = if started {
            H::integrate(&self.params, self.state, &tick, dt_s)
        } else {
            self.state
        };
        let out = GuidanceOutput {
            psi_d_rad: H::heading(&self.params, &state, &tick, meas),
            u_rd_m_s: c.virtual_speed_m_s,
            errors,
            gamma_p_rad,
            segment,
            particle_ned,
            time_s,
            detail: H::detail(&state),
        };
        let tracker = Tracker {
            time_s,
            segment,
            prev_ye_m: Some(errors.ye_m),
        };
        Ok((tracker, state, out))
    }
}

impl<H: HeadingLaw> GuidanceLaw for PathFollowing<H> {
    type Detail = H::Detail;

    fn name(&self) -> &'static str {
        H::NAME
    }

    fn step(
        &mut self,
        meas: &Measurement,
        dt_s: f64,
    ) -> Result<GuidanceOutput<H::Detail>, GuidanceError> {
        let (tracker, state, out) = self.advance(meas, dt_s)?;
        self.tracker = tracker;
        self.state = state;
        Ok(out)
    }

    fn preview(
        &self,
        meas: &Measurement,
        dt_s: f64,
    ) -> Result<GuidanceOutput<H::Detail>, GuidanceError> {
        self.advance(meas, dt_s).map(|(_, _, out)| out)
    }

    /// The particle restarts abeam the vessel; the learned state (ILOS's
    /// integral, ALOS's crab angle) is kept, as at a segment switch, and
    /// re-converges if the pause changed what it compensates.
    fn resume_at(
        &mut self,
        meas: &Measurement,
    ) -> Result<GuidanceOutput<H::Detail>, GuidanceError> {
        let c = H::following(&self.params);
        meas.validate(c.max_relative_speed_m_s)?;
        let (s_m, segment) = self.path.nearest(meas.position_ned);
        let before = self.tracker;
        self.tracker = Tracker {
            time_s: s_m / c.virtual_speed_m_s,
            segment,
            prev_ye_m: None,
        };
        // A first step from there: dt is only validated.
        self.step(meas, c.max_step_s)
            .inspect_err(|_| self.tracker = before)
    }

    /// The learned state belongs to one path direction (ILOS's integral,
    /// ALOS's crab angle), so a new path starts it from zero, with the
    /// particle at the new first waypoint. (At a switch between segments
    /// of the same path it is kept and re-converges, as in the laws'
    /// straight-line and Dubins-path settings.)
    fn set_path(&mut self, path: WaypointPath) {
        self.path = path;
        self.reset();
    }

    fn reset(&mut self) {
        self.tracker = Tracker::INITIAL;
        self.state = H::State::default();
    }

    fn path(&self) -> &WaypointPath {
        &self.path
    }
}
