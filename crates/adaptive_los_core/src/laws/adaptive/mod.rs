//! The adaptive LOS guidance law with ocean current estimation of
//! Lekkas & Fossen (2014), eqs. (15)-(45) of docs/EQUATIONS.md (with the
//! corrected signs of (18), (35) and (42)).
//!
//! Pure: measurements and a time step in, references and estimates out. No
//! clock reads, no I/O, no allocation per step. The observers' states are
//! in [`state`], their equations in [`observer`], the references in
//! [`references`], the tuning in [`params`].

pub mod observer;
pub mod params;
mod quality;
pub mod references;
pub mod state;
pub mod trust;

use crate::angle::wrap_to_pi;
use crate::current::CurrentEstimate;
use crate::error::GuidanceError;
use crate::frames::PointNed;
use crate::interface::{
    check_speed, check_time_step, GuidanceLaw, GuidanceOutput, IdealSurgeLoop, Measurement,
};
use crate::path::{PathErrors, WaypointPath};

pub use params::{along_track_is_hurwitz, AdaptiveLosParams};
pub use references::ZETA_T_MAX_RAD;
pub use state::ObserverState;
pub use trust::{EndOfPath, EstimateQuality, EstimateStatus, Following};

use observer::{rate_floor_per_s, Hold};
use references::{surge_reference, zeta_t_parts};
use state::Drive;
use trust::{particle_speed_m_s, FollowCheck};

/// What the paper's law adds to every output: its observers, the terms of
/// eqs. (26) and (37), its current estimate and two flags.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveDetail {
    /// Observer states after this step.
    pub observer: ObserverState,
    /// alpha_x = -theta_x_hat, eq. (37), m/s.
    pub alpha_x_m_s: f64,
    /// alpha_y, eq. (26), metres.
    pub alpha_y_m: f64,
    /// Current estimate in NED, eqs. (44)-(45).
    pub current: CurrentEstimate,
    /// The u_rd limits clipped eq. (37); theta_x_hat is then frozen
    /// (anti-windup).
    pub u_rd_limited: bool,
    /// |theta_y_hat| >= Ur: the paper's assumption |theta_y| < Ur is
    /// violated and the cross-track current cannot be cancelled.
    pub current_exceeds_speed: bool,
    /// How the vessel followed the previous references (section 10.1).
    pub following: Following,
    /// Speed of the virtual particle over the next interval, m/s: Ut
    /// unless u_rd is limited or the hull is slow (the particle waits).
    pub particle_speed_m_s: f64,
    /// How far the particle has waited for the vessel, m.
    pub particle_lag_m: f64,
    /// `end_of_path: stop` and the vessel has passed the last waypoint:
    /// u_rd = 0, psi_d along the last segment, the estimate held.
    pub route_complete: bool,
    /// The current estimate's status and uncertainty.
    pub estimate: EstimateQuality,
}

/// One step of the paper's law.
pub type AdaptiveOutput = GuidanceOutput<AdaptiveDetail>;

/// Mutable state of the law; `Copy` so that a step can be tried without
/// committing (see [`AdaptiveLos::preview`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct LawState {
    observer: ObserverState,
    time_s: f64,
    segment: usize,
    /// Drive of the previous step; `None` before the first step.
    prev_drive: Option<Drive>,
    /// Arc length the particle has waited for the vessel, m: it is at
    /// Ut t - lag (0, and the paper's particle, while nothing saturates).
    lag_m: f64,
    /// Ut minus the particle's speed over the next interval, m/s.
    wait_m_s: f64,
    /// theta_x_hat is held over the next interval: the particle cannot
    /// restore (38) (it would have to run backwards, or it is parked).
    hold_theta_x: bool,
    follow: FollowCheck,
    route_complete: bool,
    /// Envelope of the uncertainty figure, m/s.
    spread_m_s: f64,
    /// Seconds of adaptation, s.
    learned_s: f64,
}

impl LawState {
    fn initial(observer: ObserverState) -> Self {
        Self {
            observer,
            time_s: 0.0,
            segment: 0,
            prev_drive: None,
            lag_m: 0.0,
            wait_m_s: 0.0,
            hold_theta_x: false,
            follow: FollowCheck::default(),
            route_complete: false,
            spread_m_s: 0.0,
            learned_s: 0.0,
        }
    }
}

/// A step before the relative velocity enters it (see `AdaptiveLos::prepare`).
#[derive(Debug, Clone, Copy)]
struct Pending {
    /// Time, segment and observers after any segment switch or gap.
    state: LawState,
    /// Drive at the start of the interval; `None`: hold the new one (first
    /// step, or a segment switch).
    prev: Option<Drive>,
    /// Integrate the observers over `dt_s` (not on a first step, a gap or
    /// a completed route).
    integrate: bool,
    /// Adaptation held over the interval.
    hold: Hold,
    /// The particle sits at the last waypoint (`end_of_path: stop`).
    parked: bool,
    dt_s: f64,
    errors: PathErrors,
    particle_ned: PointNed,
}

/// A step taken up to the observers (particle, errors, integration), before
/// the references are evaluated from it.
#[derive(Debug, Clone, Copy)]
struct Advanced {
    state: LawState,
    drive: Drive,
    errors: PathErrors,
    particle_ned: PointNed,
    /// What was integrated: the interval (0 if nothing) and the holds.
    learned_over_s: f64,
    hold: Hold,
    parked: bool,
    dt_s: f64,
}

/// The adaptive LOS law of Lekkas & Fossen (2014) on a waypoint path.
#[derive(Debug, Clone)]
pub struct AdaptiveLos {
    params: AdaptiveLosParams,
    /// The observers' fastest rate that does not depend on the speed, 1/s.
    rate_floor_per_s: f64,
    path: WaypointPath,
    state: LawState,
    /// The caller holds adaptation (its inputs are in doubt).
    held_by_caller: bool,
}

impl AdaptiveLos {
    /// A law with all observer states at zero (no prior knowledge of the
    /// current, as in Section VI).
    ///
    /// # Errors
    /// Invalid parameters (see [`AdaptiveLosParams::validate`]).
    pub fn new(params: AdaptiveLosParams, path: WaypointPath) -> Result<Self, GuidanceError> {
        params.validate()?;
        Ok(Self {
            params,
            rate_floor_per_s: rate_floor_per_s(&params),
            path,
            state: LawState::initial(ObserverState::default()),
            held_by_caller: false,
        })
    }

    /// Holds theta_x_hat and theta_y_hat from the next step on, while `on`
    /// (the caller doubts its inputs: two sources on one topic, say); the
    /// references are computed as usual and the estimate reads
    /// [`EstimateStatus::Held`].
    pub fn hold_adaptation(&mut self, on: bool) {
        self.held_by_caller = on;
    }

    /// The parameters in force.
    pub fn params(&self) -> &AdaptiveLosParams {
        &self.params
    }

    /// The path in force.
    pub fn path(&self) -> &WaypointPath {
        &self.path
    }

    /// Observer states as of the last step.
    pub fn observer(&self) -> ObserverState {
        self.state.observer
    }

    /// Replaces the parameters; they apply from the next step.
    ///
    /// # Errors
    /// Invalid parameters; the old ones are kept.
    pub fn set_params(&mut self, params: AdaptiveLosParams) -> Result<(), GuidanceError> {
        params.validate()?;
        self.params = params;
        self.rate_floor_per_s = rate_floor_per_s(&params);
        let m = params.theta_y_bound_m_s;
        let o = &mut self.state.observer;
        o.theta_y_hat_m_s = o.theta_y_hat_m_s.clamp(-m, m);
        Ok(())
    }

    /// Replaces the path. The particle restarts at the new first waypoint on
    /// the next step; the learned current is kept, re-expressed in the new
    /// path frame (it is a property of the water, not of the path).
    pub fn set_path(&mut self, path: WaypointPath) {
        let current = self.current_estimate();
        let mut observer = ObserverState::default();
        self.path = path;
        (observer.theta_x_hat_m_s, observer.theta_y_hat_m_s) = self.re_express(&current, 0);
        self.state = LawState::initial(observer);
    }

    /// Forgets everything learned: observer states to zero, particle back to
    /// the first waypoint on the next step.
    pub fn reset(&mut self) {
        self.state = LawState::initial(ObserverState::default());
    }

    /// The current estimate as of the last step, eqs. (44)-(45).
    pub fn current_estimate(&self) -> CurrentEstimate {
        self.current_estimate_in(&self.state.observer, self.state.segment)
    }

    /// One guidance step. `dt_s` is the time since the previous step; on the
    /// first step after construction, [`reset`](Self::reset) or
    /// [`set_path`](Self::set_path) the particle starts at the first waypoint
    /// and `dt_s` is only validated.
    ///
    /// # Errors
    /// A non-finite measurement, or `dt_s` not in (0, `max_step_s`]. The state
    /// is then left untouched.
    pub fn step(&mut self, meas: &Measurement, dt_s: f64) -> Result<AdaptiveOutput, GuidanceError> {
        let (state, out) = self.advance(meas, dt_s, false)?;
        self.state = state;
        Ok(out)
    }

    /// What [`step`](Self::step) would return, without changing the state.
    ///
    /// # Errors
    /// As [`step`](Self::step).
    pub fn preview(&self, meas: &Measurement, dt_s: f64) -> Result<AdaptiveOutput, GuidanceError> {
        self.advance(meas, dt_s, false).map(|(_, out)| out)
    }

    /// One step after a gap of `gap_s` seconds without usable measurements
    /// (beyond the paper: a node's inputs went stale and came back). The
    /// virtual particle is a trajectory in time, so its clock runs on by
    /// `gap_s`; the observers are not integrated across the gap (there is
    /// no drive to integrate); the learned current theta_x_hat, theta_y_hat
    /// is kept (the water did not change); and the error estimates xe_hat,
    /// ye_hat are seeded with the errors measured now, so the injection
    /// terms k1, k3 see no artificial jump. The first step after
    /// construction, [`reset`](Self::reset) or [`set_path`](Self::set_path)
    /// is an ordinary first step.
    ///
    /// # Errors
    /// A non-finite or out-of-range measurement, or `gap_s` not finite and
    /// > 0 (any length is accepted). The state is then left untouched.
    pub fn step_after_gap(
        &mut self,
        meas: &Measurement,
        gap_s: f64,
    ) -> Result<AdaptiveOutput, GuidanceError> {
        let (state, out) = self.advance(meas, gap_s, true)?;
        self.state = state;
        Ok(out)
    }

    /// The first step after a pause in which the law was switched off (see
    /// [`GuidanceLaw::resume_at`]): the particle restarts at the point of
    /// the path nearest the vessel, so the vessel is not left far behind a
    /// particle that ran on; the learned current is kept (it belongs to the
    /// water), re-expressed in the frame of that segment; the error
    /// estimates xe_hat, ye_hat are seeded with the errors measured there,
    /// and nothing is integrated across the pause.
    ///
    /// # Errors
    /// A non-finite or out-of-range measurement. The state is then left
    /// untouched.
    pub fn resume_at(&mut self, meas: &Measurement) -> Result<AdaptiveOutput, GuidanceError> {
        meas.validate(self.params.max_relative_speed_m_s)?;
        let current = self.current_estimate();
        let (s_m, segment) = self.path.nearest(meas.position_ned);
        let particle_ned = self.path.point_at(s_m, segment);
        let errors = self
            .path
            .errors_on(meas.position_ned, particle_ned, segment);
        let (tx, ty) = self.re_express(&current, segment);
        let before = self.state;
        self.state = LawState {
            time_s: s_m / self.params.virtual_speed_m_s,
            segment,
            // What was learned is kept, and how sure it is.
            spread_m_s: before.spread_m_s,
            learned_s: before.learned_s,
            ..LawState::initial(ObserverState {
                xe_hat_m: errors.xe_m,
                ye_hat_m: errors.ye_m,
                theta_x_hat_m_s: tx,
                theta_y_hat_m_s: ty,
            })
        };
        // A first step from there: dt is only validated.
        self.step(meas, self.params.max_step_s)
            .inspect_err(|_| self.state = before)
    }

    /// One step of Remark 1's ideal vessel, whose relative surge speed is
    /// the reference this step produces (ur = u_rd, vr = 0; `meas.ur_m_s`
    /// and `meas.vr_m_s` are ignored). See [`GuidanceLaw::step_ideal`];
    /// here the trial steps stop at u_rd (no heading, no current estimate)
    /// and the last trial is the step taken, so a step costs one observer
    /// integration per trial and one full evaluation.
    ///
    /// # Errors
    /// As [`step`](Self::step).
    pub fn step_ideal(
        &mut self,
        meas: &Measurement,
        dt_s: f64,
        surge: &mut IdealSurgeLoop,
    ) -> Result<AdaptiveOutput, GuidanceError> {
        let pending = self.prepare(
            &Measurement {
                vr_m_s: 0.0,
                ..*meas
            },
            dt_s,
            false,
            // The ideal vessel follows by construction.
            false,
        )?;
        let max_speed_m_s = self.params.max_relative_speed_m_s;
        let (_, advanced) = surge.solve(|ur_m_s| {
            check_speed("ur_m_s", ur_m_s, max_speed_m_s)?;
            let a = self.complete(&pending, ur_m_s, 0.0);
            Ok::<_, GuidanceError>((
                surge_reference(&self.params, &a.state.observer, &a.drive).u_rd_m_s,
                a,
            ))
        })?;
        let (state, out) = self.finish(&advanced);
        self.state = state;
        Ok(out)
    }

    /// `gap`: `dt_s` is a gap to skip (see [`step_after_gap`](Self::step_after_gap))
    /// rather than a step to integrate over.
    fn advance(
        &self,
        meas: &Measurement,
        dt_s: f64,
        gap: bool,
    ) -> Result<(LawState, AdaptiveOutput), GuidanceError> {
        let pending = self.prepare(meas, dt_s, gap, true)?;
        Ok(self.finish(&self.complete(&pending, meas.ur_m_s, meas.vr_m_s)))
    }

    /// The references at the end of a step, and the state to keep.
    fn finish(&self, a: &Advanced) -> (LawState, AdaptiveOutput) {
        let (out, particle_speed_m_s, holds_38) =
            self.evaluate(&a.state, &a.drive, &a.errors, a.particle_ned);
        let mut st = a.state;
        st.prev_drive = Some(a.drive);
        st.wait_m_s = self.params.virtual_speed_m_s - particle_speed_m_s;
        st.hold_theta_x = !holds_38 || a.parked;
        st.follow.prev_refs = Some((out.psi_d_rad, out.u_rd_m_s));
        st.learned_s += a.learned_over_s;
        // A completed route integrates nothing: the estimate, and how sure
        // it is, stay as they were.
        if !st.route_complete {
            st.spread_m_s = self.spread_m_s(&st, &a.drive, a.dt_s);
        }
        let mut out = out;
        out.detail.estimate = EstimateQuality {
            status: self.status(&st, &out.detail, a.hold, a.parked),
            uncertainty_m_s: st.spread_m_s,
            learned_s: st.learned_s,
        };
        (st, out)
    }

    /// The part of a step that does not depend on the relative velocity:
    /// validation, particle, errors, segment switch, gap handling, and
    /// (`follow`) the follow check of section 10.1.
    fn prepare(
        &self,
        meas: &Measurement,
        dt_s: f64,
        gap: bool,
        follow: bool,
    ) -> Result<Pending, GuidanceError> {
        meas.validate(self.params.max_relative_speed_m_s)?;
        let max_s = if gap {
            f64::INFINITY
        } else {
            self.params.max_step_s
        };
        check_time_step(dt_s, max_s)?;
        let p = &self.params;
        let mut st = self.state;
        let started = st.prev_drive.is_some();
        if started {
            st.time_s += dt_s;
            // 0 while the particle runs at Ut: the paper's particle exactly.
            st.lag_m += st.wait_m_s * dt_s;
        }
        let mut s_m = p.virtual_speed_m_s * st.time_s - st.lag_m;
        let end_m = self.path.length_m();
        let parked = p.end_of_path == EndOfPath::Stop && s_m >= end_m;
        if parked {
            s_m = end_m;
        }
        let segment = self.path.segment_at(s_m, st.segment);
        let particle_ned = self.path.point_at(s_m, segment);
        let errors = self
            .path
            .errors_on(meas.position_ned, particle_ned, segment);
        let mut prev = st.prev_drive;
        if segment != st.segment {
            // Segment switch (beyond the paper, which treats one line). The
            // current is a property of the water: keep it, rotated into the
            // new path frame, so the estimate is not thrown away. The measured
            // errors jump because the reference line changed; seed the error
            // estimates with them so the injection terms k1, k3 see no
            // artificial jump, and hold the new drive over this interval
            // (the old one is in the other frame).
            let current = self.current_estimate_in(&st.observer, st.segment);
            let (tx, ty) = self.re_express(&current, segment);
            st.observer = ObserverState {
                xe_hat_m: errors.xe_m,
                ye_hat_m: errors.ye_m,
                theta_x_hat_m_s: tx,
                theta_y_hat_m_s: ty,
            };
            st.segment = segment;
            prev = None;
        }
        if started && gap {
            // Nothing measured across the gap: keep the learned current,
            // restart the error estimates from the measured errors.
            st.observer.xe_hat_m = errors.xe_m;
            st.observer.ye_hat_m = errors.ye_m;
        }
        // The vessel has passed the parked particle: the route is done.
        st.route_complete |= parked && errors.xe_m >= 0.0;
        st.follow.now = if started && !gap && follow {
            st.follow
                .update(&p.follow_tolerances(), meas.ur_m_s, meas.heading_rad, dt_s)
        } else {
            Following::default()
        };
        let f = st.follow.now;
        let hold = Hold {
            // A slow hull is handled by the particle (finish), a shortfall
            // not yet confirmed is not.
            theta_x: st.hold_theta_x || (f.surge_short && !f.hull_slow) || self.held_by_caller,
            theta_y: f.heading_off || self.held_by_caller,
        };
        Ok(Pending {
            state: st,
            prev,
            integrate: started && !gap && !st.route_complete,
            hold,
            parked,
            dt_s,
            errors,
            particle_ned,
        })
    }

    /// A prepared step completed with the relative velocity (ur, vr), m/s,
    /// already validated: the observers integrated over the interval.
    fn complete(&self, pending: &Pending, ur_m_s: f64, vr_m_s: f64) -> Advanced {
        let mut st = pending.state;
        let drive = Drive {
            xe_m: pending.errors.xe_m,
            ye_m: pending.errors.ye_m,
            ur_m_s,
            vr_m_s,
        };
        if pending.integrate {
            let prev = pending.prev.unwrap_or(drive);
            st.observer = observer::integrate(
                &self.params,
                self.rate_floor_per_s,
                &st.observer,
                &prev,
                &drive,
                pending.dt_s,
                pending.hold,
            );
        }
        let learning = pending.integrate && !pending.hold.any() && !pending.parked;
        Advanced {
            state: st,
            drive,
            errors: pending.errors,
            particle_ned: pending.particle_ned,
            learned_over_s: if learning { pending.dt_s } else { 0.0 },
            hold: pending.hold,
            parked: pending.parked,
            dt_s: pending.dt_s,
        }
    }

    fn current_estimate_in(&self, o: &ObserverState, segment: usize) -> CurrentEstimate {
        CurrentEstimate::from_path_frame(
            o.theta_x_hat_m_s,
            o.theta_y_hat_m_s,
            self.path.gamma_p_rad(segment),
        )
    }

    /// theta_x = Uc cos(beta_c - gamma_p), theta_y = Uc sin(beta_c - gamma_p)
    /// for `segment`, with theta_y kept inside the projection bound.
    fn re_express(&self, current: &CurrentEstimate, segment: usize) -> (f64, f64) {
        let (tx, ty) = current.in_path_frame(self.path.gamma_p_rad(segment));
        let m = self.params.theta_y_bound_m_s;
        (tx, ty.clamp(-m, m))
    }

    /// Eqs. (15), (26), (34)-(37), (44)-(45) at the current state and
    /// drive; with the particle's speed over the next interval and whether
    /// (38) holds at it (section 10.1). The estimate's quality is filled
    /// in by `finish`.
    fn evaluate(
        &self,
        st: &LawState,
        d: &Drive,
        errors: &PathErrors,
        particle_ned: PointNed,
    ) -> (AdaptiveOutput, f64, bool) {
        let o = st.observer;
        let p = &self.params;
        let gamma_p_rad = self.path.gamma_p_rad(st.segment);
        let surge = surge_reference(p, &o, d);
        let (num, den) = zeta_t_parts(d, surge.e_m, p);
        // eq. (15): psi_d = gamma_p - beta_r - atan(e / Delta) = gamma_p - zeta_t
        // (before the clamp of zeta_t, which only limits eq. (37)).
        let mut psi_d_rad = wrap_to_pi(gamma_p_rad - num.atan2(den));
        let mut u_rd_m_s = surge.u_rd_m_s;
        // What the vessel is expected to make of u_rd: all of it, or, once
        // the hull is known slow, what it measurably makes.
        let following = st.follow.now;
        let u_made_m_s = if following.hull_slow {
            u_rd_m_s.min(d.ur_m_s)
        } else {
            u_rd_m_s
        };
        let (particle_speed_m_s, holds_38) = particle_speed_m_s(
            p.virtual_speed_m_s,
            surge.u_rd_raw_m_s,
            u_made_m_s,
            1.0 / surge.sec_zeta_t,
        );
        if st.route_complete {
            psi_d_rad = gamma_p_rad;
            u_rd_m_s = 0.0;
        }
        let out = GuidanceOutput {
            psi_d_rad,
            u_rd_m_s,
            errors: *errors,
            gamma_p_rad,
            segment: st.segment,
            particle_ned,
            time_s: st.time_s,
            detail: AdaptiveDetail {
                observer: o,
                alpha_x_m_s: -o.theta_x_hat_m_s,
                alpha_y_m: surge.alpha_y_m,
                current: CurrentEstimate::from_path_frame_with(
                    o.theta_x_hat_m_s,
                    o.theta_y_hat_m_s,
                    gamma_p_rad,
                    self.path.tangent_ned(st.segment),
                ),
                u_rd_limited: surge.limited,
                current_exceeds_speed: o.theta_y_hat_m_s.abs() >= d.relative_speed_m_s(),
                following,
                particle_speed_m_s,
                particle_lag_m: st.lag_m,
                route_complete: st.route_complete,
                // Filled in by `finish`.
                estimate: EstimateQuality {
                    status: EstimateStatus::Converging,
                    uncertainty_m_s: 0.0,
                    learned_s: 0.0,
                },
            },
        };
        (out, particle_speed_m_s, holds_38)
    }
}

/// The paper's law behind the common interface; every method delegates to
/// the inherent one of the same name.
impl GuidanceLaw for AdaptiveLos {
    type Detail = AdaptiveDetail;

    fn name(&self) -> &'static str {
        "adaptive"
    }

    fn step(&mut self, meas: &Measurement, dt_s: f64) -> Result<AdaptiveOutput, GuidanceError> {
        AdaptiveLos::step(self, meas, dt_s)
    }

    fn preview(&self, meas: &Measurement, dt_s: f64) -> Result<AdaptiveOutput, GuidanceError> {
        AdaptiveLos::preview(self, meas, dt_s)
    }

    fn step_after_gap(
        &mut self,
        meas: &Measurement,
        gap_s: f64,
    ) -> Result<AdaptiveOutput, GuidanceError> {
        AdaptiveLos::step_after_gap(self, meas, gap_s)
    }

    fn step_ideal(
        &mut self,
        meas: &Measurement,
        dt_s: f64,
        surge: &mut IdealSurgeLoop,
    ) -> Result<AdaptiveOutput, GuidanceError> {
        AdaptiveLos::step_ideal(self, meas, dt_s, surge)
    }

    fn resume_at(&mut self, meas: &Measurement) -> Result<AdaptiveOutput, GuidanceError> {
        AdaptiveLos::resume_at(self, meas)
    }

    fn set_path(&mut self, path: WaypointPath) {
        AdaptiveLos::set_path(self, path);
    }

    fn reset(&mut self) {
        AdaptiveLos::reset(self);
    }

    fn path(&self) -> &WaypointPath {
        AdaptiveLos::path(self)
    }
}
