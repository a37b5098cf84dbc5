//! The adaptive LOS guidance law with ocean current estimation of
//! Lekkas & Fossen (2014), eqs. (15)-(45), as restated with corrected signs in
//! `shared/paper/EQUATIONS.md`.
//!
//! Pure: measurements and a time step in, references and estimates out. No
//! clock reads, no I/O, no allocation per step.

use nalgebra::{Vector2, Vector4};

use crate::angle::wrap_to_pi;
use crate::error::GuidanceError;
use crate::law::{IdealSurgeLoop, LawDetail};
use crate::params::AdaptiveLosParams;
use crate::path::{Path, PathErrors, PointNed};

/// |zeta_t| is kept below this (radians, 85 deg). The law assumes
/// |zeta_t| < 90 deg; at 90 deg eq. (37) needs infinite speed.
pub const ZETA_T_MAX_RAD: f64 = 85.0 * std::f64::consts::PI / 180.0;

/// tan(ZETA_T_MAX_RAD), the largest xi_t of eq. (35) (checked by a test).
const XI_T_MAX: f64 = 11.430_052_302_761_348;

/// Upper bound on RK4 sub-steps in one call.
const MAX_SUBSTEPS: f64 = 100_000.0;

/// sqrt(x^2 + y^2) without libm's slow `hypot` where no overflow or
/// underflow can occur (the per-step hot path calls it a dozen times);
/// `hypot` otherwise.
#[inline]
pub(crate) fn fast_hypot(x: f64, y: f64) -> f64 {
    let m = x.abs().max(y.abs());
    if m > 1e-150 && m < 1e150 {
        (x * x + y * y).sqrt()
    } else {
        x.hypot(y)
    }
}

/// What the vessel's navigation reports at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Position (x North, y East), metres, local NED.
    pub position_ned: PointNed,
    /// Heading psi, radians clockwise from North. Not used by the law itself
    /// (eq. 15 needs only the sideslip), kept for logging and checks.
    pub heading_rad: f64,
    /// Relative (through-water) surge speed ur, body x forward, m/s.
    pub ur_m_s: f64,
    /// Relative (through-water) sway speed vr, body y starboard, m/s.
    pub vr_m_s: f64,
}

impl Measurement {
    /// Rejects non-finite fields and relative speeds beyond `max_speed_m_s`.
    pub(crate) fn validate(&self, max_speed_m_s: f64) -> Result<(), GuidanceError> {
        for (field, value) in [
            ("position_ned.north", self.position_ned.x),
            ("position_ned.east", self.position_ned.y),
            ("heading_rad", self.heading_rad),
            ("ur_m_s", self.ur_m_s),
            ("vr_m_s", self.vr_m_s),
        ] {
            if !value.is_finite() {
                return Err(GuidanceError::NonFiniteInput { field, value });
            }
        }
        check_speed("ur_m_s", self.ur_m_s, max_speed_m_s)?;
        check_speed("vr_m_s", self.vr_m_s, max_speed_m_s)
    }

    /// Relative speed Ur = hypot(ur, vr), eq. (4).
    pub fn relative_speed_m_s(&self) -> f64 {
        self.ur_m_s.hypot(self.vr_m_s)
    }
}

/// A relative speed component, measured or tried by the ideal loop, must
/// be finite and at most `max_m_s` in size.
fn check_speed(field: &'static str, value: f64, max_m_s: f64) -> Result<(), GuidanceError> {
    if !value.is_finite() {
        return Err(GuidanceError::NonFiniteInput { field, value });
    }
    if value.abs() > max_m_s {
        return Err(GuidanceError::SpeedOutOfRange {
            field,
            value,
            max: max_m_s,
        });
    }
    Ok(())
}

/// States of the two observers, in the path frame of the active segment.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ObserverState {
    /// Estimated along-track error xe_hat, eq. (39), metres.
    pub xe_hat_m: f64,
    /// Estimated cross-track error ye_hat, eq. (17), metres.
    pub ye_hat_m: f64,
    /// Estimated along-path current theta_x_hat, eq. (40), m/s.
    pub theta_x_hat_m_s: f64,
    /// Estimated cross-path current theta_y_hat, eq. (18), m/s.
    pub theta_y_hat_m_s: f64,
}

impl ObserverState {
    /// (xe_hat, ye_hat, theta_x_hat, theta_y_hat) as one vector for the integrator.
    fn to_vector(self) -> Vector4<f64> {
        Vector4::new(
            self.xe_hat_m,
            self.ye_hat_m,
            self.theta_x_hat_m_s,
            self.theta_y_hat_m_s,
        )
    }

    fn from_vector(x: &Vector4<f64>) -> Self {
        Self {
            xe_hat_m: x[0],
            ye_hat_m: x[1],
            theta_x_hat_m_s: x[2],
            theta_y_hat_m_s: x[3],
        }
    }
}

/// The ocean current estimate in NED, eqs. (44)-(45).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentEstimate {
    /// Uc_hat, eq. (44), m/s.
    pub speed_m_s: f64,
    /// beta_c_hat, eq. (45): direction the current flows toward, radians
    /// clockwise from North, in (-pi, pi].
    pub direction_rad: f64,
    /// (Vx_hat North, Vy_hat East), m/s.
    pub velocity_ned_m_s: Vector2<f64>,
}

impl CurrentEstimate {
    /// Eqs. (44)-(45): rotate the path-frame estimate into NED.
    pub fn from_path_frame(theta_x_m_s: f64, theta_y_m_s: f64, gamma_p_rad: f64) -> Self {
        let speed_m_s = fast_hypot(theta_x_m_s, theta_y_m_s);
        let direction_rad = wrap_to_pi(gamma_p_rad + theta_y_m_s.atan2(theta_x_m_s));
        Self {
            speed_m_s,
            direction_rad,
            velocity_ned_m_s: speed_m_s * Vector2::new(direction_rad.cos(), direction_rad.sin()),
        }
    }

    /// As [`from_path_frame`](Self::from_path_frame), with the segment's unit
    /// tangent (cos gamma_p, sin gamma_p) already known: the NED velocity is
    /// the path-frame vector rotated by gamma_p (no trigonometry but atan2).
    pub(crate) fn from_path_frame_with(
        theta_x_m_s: f64,
        theta_y_m_s: f64,
        gamma_p_rad: f64,
        tangent_ned: PointNed,
    ) -> Self {
        let (c, s) = (tangent_ned.x, tangent_ned.y);
        Self {
            speed_m_s: fast_hypot(theta_x_m_s, theta_y_m_s),
            direction_rad: wrap_to_pi(gamma_p_rad + theta_y_m_s.atan2(theta_x_m_s)),
            velocity_ned_m_s: Vector2::new(
                theta_x_m_s * c - theta_y_m_s * s,
                theta_x_m_s * s + theta_y_m_s * c,
            ),
        }
    }

    /// Eqs. (13)/(42)-(43): the path-frame components (theta_x, theta_y) of
    /// this current for a segment of angle `gamma_p_rad`.
    pub fn in_path_frame(&self, gamma_p_rad: f64) -> (f64, f64) {
        let rel = self.direction_rad - gamma_p_rad;
        (self.speed_m_s * rel.cos(), self.speed_m_s * rel.sin())
    }
}

/// Everything one step produces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceOutput {
    /// Heading reference psi_d, eq. (15) (or the other law's heading law),
    /// radians in (-pi, pi].
    pub psi_d_rad: f64,
    /// Relative surge speed reference u_rd, eq. (37), m/s, after the optional
    /// limits; the constant Ut for the path-following laws (LOS, ILOS, ALOS).
    pub u_rd_m_s: f64,
    /// Measured along/cross-track errors, eqs. (8)-(9).
    pub errors: PathErrors,
    /// Observer states after this step. All zero for the laws that have no
    /// observer (LOS, ILOS, ALOS); their own states are in `detail`.
    pub observer: ObserverState,
    /// alpha_x = -theta_x_hat, eq. (37), m/s. Zero for the other laws.
    pub alpha_x_m_s: f64,
    /// alpha_y, eq. (26), metres. Zero for the other laws.
    pub alpha_y_m: f64,
    /// Current estimate in NED, eqs. (44)-(45); `None` for a law that does
    /// not estimate the current.
    pub current: Option<CurrentEstimate>,
    /// Which law produced this output, with the states specific to it.
    pub detail: LawDetail,
    /// gamma_p of the active segment, radians.
    pub gamma_p_rad: f64,
    /// Index of the active segment (0-based).
    pub segment: usize,
    /// Position of the virtual particle, NED, metres.
    pub particle_ned: PointNed,
    /// Time since the particle left the first waypoint, s.
    pub time_s: f64,
    /// The u_rd limits clipped eq. (37); theta_x_hat is then frozen
    /// (anti-windup). Always false for the other laws.
    pub u_rd_limited: bool,
    /// |theta_y_hat| >= Ur: the paper's assumption |theta_y| < Ur is violated
    /// and the cross-track current cannot be cancelled. Always false for
    /// the laws without a current estimate.
    pub current_exceeds_speed: bool,
}

/// Measured signals that drive the observers over one interval.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Drive {
    xe_m: f64,
    ye_m: f64,
    ur_m_s: f64,
    vr_m_s: f64,
}

impl Drive {
    fn lerp(a: &Drive, b: &Drive, tau: f64) -> Drive {
        let l = |x: f64, y: f64| x + (y - x) * tau;
        Drive {
            xe_m: l(a.xe_m, b.xe_m),
            ye_m: l(a.ye_m, b.ye_m),
            ur_m_s: l(a.ur_m_s, b.ur_m_s),
            vr_m_s: l(a.vr_m_s, b.vr_m_s),
        }
    }

    fn relative_speed_m_s(&self) -> f64 {
        fast_hypot(self.ur_m_s, self.vr_m_s)
    }
}

/// Mutable state of the law; `Copy` so that a step can be tried without
/// committing (see [`AdaptiveLos::preview`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct LawState {
    observer: ObserverState,
    time_s: f64,
    segment: usize,
    /// Drive of the previous step; `None` before the first step.
    prev_drive: Option<Drive>,
    u_rd_limited: bool,
}

impl LawState {
    fn initial(observer: ObserverState) -> Self {
        Self {
            observer,
            time_s: 0.0,
            segment: 0,
            prev_drive: None,
            u_rd_limited: false,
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
    /// Integrate the observers over `dt_s` (not on a first step or a gap).
    integrate: bool,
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
}

/// The surge reference of eq. (37) and what it is built from.
#[derive(Debug, Clone, Copy)]
struct SurgeReference {
    /// alpha_y, eq. (26), metres.
    alpha_y_m: f64,
    /// e = ye + alpha_y, metres.
    e_m: f64,
    /// u_rd after the optional limits, m/s.
    u_rd_m_s: f64,
    /// The limits clipped it.
    limited: bool,
}

/// The adaptive LOS law of Lekkas & Fossen (2014) on a waypoint path.
#[derive(Debug, Clone)]
pub struct AdaptiveLos {
    params: AdaptiveLosParams,
    /// The observers' fastest rate that does not depend on the speed, 1/s
    /// (see [`rate_floor_per_s`]).
    rate_floor_per_s: f64,
    path: Path,
    state: LawState,
}

/// max(kx + k3, sqrt(k2), sqrt(|k4|), 1), 1/s: the speed-independent part
/// of the fastest observer rate, which sizes the RK4 sub-steps.
fn rate_floor_per_s(p: &AdaptiveLosParams) -> f64 {
    (p.kx + p.k3)
        .max(p.k2.sqrt())
        .max(p.k4.abs().sqrt())
        .max(1.0)
}

impl AdaptiveLos {
    /// A law with all observer states at zero (no prior knowledge of the
    /// current, as in Section VI).
    ///
    /// # Errors
    /// Invalid parameters (see [`AdaptiveLosParams::validate`]).
    pub fn new(params: AdaptiveLosParams, path: Path) -> Result<Self, GuidanceError> {
        params.validate()?;
        Ok(Self {
            params,
            rate_floor_per_s: rate_floor_per_s(&params),
            path,
            state: LawState::initial(ObserverState::default()),
        })
    }

    /// The parameters in force.
    pub fn params(&self) -> &AdaptiveLosParams {
        &self.params
    }

    /// The path in force.
    pub fn path(&self) -> &Path {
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
    pub fn set_path(&mut self, path: Path) {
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
        let o = &self.state.observer;
        CurrentEstimate::from_path_frame(
            o.theta_x_hat_m_s,
            o.theta_y_hat_m_s,
            self.path.gamma_p_rad(self.state.segment),
        )
    }

    /// One guidance step. `dt_s` is the time since the previous step; on the
    /// first step after construction, [`reset`](Self::reset) or
    /// [`set_path`](Self::set_path) the particle starts at the first waypoint
    /// and `dt_s` is only validated.
    ///
    /// # Errors
    /// A non-finite measurement, or `dt_s` not in (0, `max_step_s`]. The state
    /// is then left untouched.
    pub fn step(&mut self, meas: &Measurement, dt_s: f64) -> Result<GuidanceOutput, GuidanceError> {
        let (state, out) = self.advance(meas, dt_s, false)?;
        self.state = state;
        Ok(out)
    }

    /// What [`step`](Self::step) would return, without changing the state.
    /// Used to resolve the algebraic loop of Remark 1 in the ideal vessel.
    ///
    /// # Errors
    /// As [`step`](Self::step).
    pub fn preview(&self, meas: &Measurement, dt_s: f64) -> Result<GuidanceOutput, GuidanceError> {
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
    ) -> Result<GuidanceOutput, GuidanceError> {
        let (state, out) = self.advance(meas, gap_s, true)?;
        self.state = state;
        Ok(out)
    }

    /// One step of Remark 1's ideal vessel, whose relative surge speed is
    /// the reference this step produces (ur = u_rd, vr = 0; `meas.ur_m_s`
    /// and `meas.vr_m_s` are ignored). See
    /// [`GuidanceLaw::step_ideal`](crate::GuidanceLaw::step_ideal); here
    /// the trial steps stop at u_rd (no heading, no current estimate) and
    /// the last trial is the step taken, so a step costs one observer
    /// integration per trial and one full evaluation.
    ///
    /// # Errors
    /// As [`step`](Self::step).
    pub fn step_ideal(
        &mut self,
        meas: &Measurement,
        dt_s: f64,
        surge: &mut IdealSurgeLoop,
    ) -> Result<GuidanceOutput, GuidanceError> {
        let pending = self.prepare(
            &Measurement {
                vr_m_s: 0.0,
                ..*meas
            },
            dt_s,
            false,
        )?;
        let max_speed_m_s = self.params.max_relative_speed_m_s;
        let (_, advanced) = surge.solve(|ur_m_s| {
            check_speed("ur_m_s", ur_m_s, max_speed_m_s)?;
            let a = self.complete(&pending, ur_m_s, 0.0);
            Ok((
                self.surge_reference(&a.state.observer, &a.drive).u_rd_m_s,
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
    ) -> Result<(LawState, GuidanceOutput), GuidanceError> {
        Ok(self.finish(&self.advance_observers(meas, dt_s, gap)?))
    }

    /// The references at the end of a step, and the state to keep.
    fn finish(&self, a: &Advanced) -> (LawState, GuidanceOutput) {
        let out = self.evaluate(&a.state, &a.drive, &a.errors, a.particle_ned);
        let mut st = a.state;
        st.prev_drive = Some(a.drive);
        st.u_rd_limited = out.u_rd_limited;
        (st, out)
    }

    /// The step up to the observers: particle, errors, segment switch and
    /// the integration of eqs. (17), (18), (39), (40) over `dt_s`.
    fn advance_observers(
        &self,
        meas: &Measurement,
        dt_s: f64,
        gap: bool,
    ) -> Result<Advanced, GuidanceError> {
        Ok(self.complete(&self.prepare(meas, dt_s, gap)?, meas.ur_m_s, meas.vr_m_s))
    }

    /// The part of a step that does not depend on the relative velocity:
    /// validation, particle, errors, segment switch, gap handling.
    fn prepare(&self, meas: &Measurement, dt_s: f64, gap: bool) -> Result<Pending, GuidanceError> {
        meas.validate(self.params.max_relative_speed_m_s)?;
        let max_s = if gap {
            f64::INFINITY
        } else {
            self.params.max_step_s
        };
        if !(dt_s.is_finite() && dt_s > 0.0 && dt_s <= max_s) {
            return Err(GuidanceError::InvalidTimeStep { dt_s, max_s });
        }
        let p = &self.params;
        let mut st = self.state;
        let started = st.prev_drive.is_some();
        if started {
            st.time_s += dt_s;
        }
        let s_m = p.virtual_speed_m_s * st.time_s;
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
        Ok(Pending {
            state: st,
            prev,
            integrate: started && !gap,
            dt_s,
            errors,
            particle_ned,
        })
    }

    /// A prepared step completed with the relative velocity (ur, vr), m/s,
    /// already validated.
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
            self.integrate(
                &mut st.observer,
                &prev,
                &drive,
                pending.dt_s,
                st.u_rd_limited,
            );
        }
        Advanced {
            state: st,
            drive,
            errors: pending.errors,
            particle_ned: pending.particle_ned,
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

    /// alpha_y of eqs. (26)-(28), metres.
    fn alpha_y_m(&self, theta_y_hat_m_s: f64, ur_total_m_s: f64) -> f64 {
        let p = &self.params;
        // eq. (28), applied below epsilon rather than only at Ur = 0 so that
        // a tiny Ur cannot make s huge; |s| <= s_max keeps the root real.
        let sigma = if ur_total_m_s < p.epsilon_m_s {
            p.epsilon_m_s
        } else {
            0.0
        };
        let u = ur_total_m_s + sigma;
        // eqs. (26)-(27) with s = theta_y_hat / u clamped to +-s_max:
        // s / sqrt(1 - s^2) = theta / sqrt(u^2 - theta^2) for u > 0, one
        // division and one root fewer on the observers' critical path.
        let theta = theta_y_hat_m_s.clamp(-p.s_max * u, p.s_max * u);
        p.lookahead_m * (theta / (u * u - theta * theta).sqrt()).clamp(-p.alpha_sat, p.alpha_sat)
    }

    /// Right-hand sides of eqs. (17), (18), (39), (40).
    fn observer_rates(&self, o: &ObserverState, d: &Drive, freeze_theta_x: bool) -> ObserverState {
        let p = &self.params;
        let ur_total = d.relative_speed_m_s();
        let alpha_y = self.alpha_y_m(o.theta_y_hat_m_s, ur_total);
        let e = d.ye_m + alpha_y;
        let ye_tilde = d.ye_m - o.ye_hat_m;
        let xe_tilde = d.xe_m - o.xe_hat_m;
        let alpha_x = -o.theta_x_hat_m_s;
        ObserverState {
            // eq. (17): numerator with ye_hat, root with ye.
            ye_hat_m: -ur_total * (o.ye_hat_m + alpha_y) / fast_hypot(p.lookahead_m, e)
                + o.theta_y_hat_m_s
                + p.k1 * ye_tilde,
            // eq. (18), corrected sign.
            theta_y_hat_m_s: project(o.theta_y_hat_m_s, p.k2 * ye_tilde, p.theta_y_bound_m_s),
            // eq. (39)
            xe_hat_m: -p.kx * o.xe_hat_m + o.theta_x_hat_m_s + alpha_x + p.k3 * xe_tilde,
            // eq. (40); frozen while u_rd is limited, since eq. (38) then does
            // not hold and the estimate would wind up.
            theta_x_hat_m_s: if freeze_theta_x { 0.0 } else { p.k4 * xe_tilde },
        }
    }

    /// RK4 over `dt_s` with the drive interpolated linearly between the two
    /// samples, sub-stepped so that h times the fastest observer rate stays
    /// at or below 0.2 (accurate, and far inside RK4's stability region).
    fn integrate(&self, o: &mut ObserverState, d0: &Drive, d1: &Drive, dt_s: f64, freeze: bool) {
        let p = &self.params;
        let ur_max = d0.relative_speed_m_s().max(d1.relative_speed_m_s());
        let fastest = (p.k1 + ur_max / p.lookahead_m).max(self.rate_floor_per_s);
        // Speeds are bounded by validation, so n is too; the cap is a last guard.
        let n = (dt_s * fastest / 0.2).ceil().clamp(1.0, MAX_SUBSTEPS) as usize;
        let h = dt_s / n as f64;
        let m = p.theta_y_bound_m_s;
        let f = |x: &Vector4<f64>, d: &Drive| {
            self.observer_rates(&ObserverState::from_vector(x), d, freeze)
                .to_vector()
        };
        let mut x = o.to_vector();
        let mut d_start = *d0;
        for i in 0..n {
            let d_end = if i + 1 == n {
                *d1
            } else {
                Drive::lerp(d0, d1, (i as f64 + 1.0) / n as f64)
            };
            let d_mid = Drive::lerp(&d_start, &d_end, 0.5);
            let k1 = f(&x, &d_start);
            let k2 = f(&(x + 0.5 * h * k1), &d_mid);
            let k3 = f(&(x + 0.5 * h * k2), &d_mid);
            let k4 = f(&(x + h * k3), &d_end);
            d_start = d_end;
            x += (k1 + 2.0 * k2 + 2.0 * k3 + k4) * (h / 6.0);
            // The continuous projection can be overshot by a discrete step.
            x[3] = x[3].clamp(-m, m);
        }
        *o = ObserverState::from_vector(&x);
    }

    /// Eqs. (26), (34)-(37): u_rd at observer state `o` and drive `d`.
    fn surge_reference(&self, o: &ObserverState, d: &Drive) -> SurgeReference {
        let p = &self.params;
        let alpha_y_m = self.alpha_y_m(o.theta_y_hat_m_s, d.relative_speed_m_s());
        let e_m = d.ye_m + alpha_y_m;
        let (num, den) = zeta_t_parts(d, e_m, p.lookahead_m);
        // eq. (35), corrected: xi_t = tan(zeta_t) = num / den while
        // |zeta_t| < 90 deg (den > 0); zeta_t is clamped to +-85 deg.
        let xi_t = if den > 0.0 && num.abs() <= XI_T_MAX * den {
            num / den
        } else {
            XI_T_MAX.copysign(num.atan2(den))
        };
        // eq. (37), alpha_x = -theta_x_hat
        let u_rd_raw = -d.vr_m_s * xi_t
            + (1.0 + xi_t * xi_t).sqrt()
                * (p.virtual_speed_m_s - o.theta_x_hat_m_s - p.kx * d.xe_m);
        let u_rd_m_s = u_rd_raw
            .max(p.u_rd_min_m_s.unwrap_or(f64::NEG_INFINITY))
            .min(p.u_rd_max_m_s.unwrap_or(f64::INFINITY));
        SurgeReference {
            alpha_y_m,
            e_m,
            u_rd_m_s,
            limited: u_rd_m_s != u_rd_raw,
        }
    }

    /// Eqs. (15), (26), (34)-(37), (44)-(45) at the current state and drive.
    fn evaluate(
        &self,
        st: &LawState,
        d: &Drive,
        errors: &PathErrors,
        particle_ned: PointNed,
    ) -> GuidanceOutput {
        let o = st.observer;
        let gamma_p_rad = self.path.gamma_p_rad(st.segment);
        let surge = self.surge_reference(&o, d);
        let (num, den) = zeta_t_parts(d, surge.e_m, self.params.lookahead_m);
        // eq. (15): psi_d = gamma_p - beta_r - atan(e / Delta) = gamma_p - zeta_t
        // (before the clamp of zeta_t, which only limits eq. (37)).
        let psi_d_rad = wrap_to_pi(gamma_p_rad - num.atan2(den));
        GuidanceOutput {
            psi_d_rad,
            u_rd_m_s: surge.u_rd_m_s,
            errors: *errors,
            observer: o,
            alpha_x_m_s: -o.theta_x_hat_m_s,
            alpha_y_m: surge.alpha_y_m,
            current: Some(CurrentEstimate::from_path_frame_with(
                o.theta_x_hat_m_s,
                o.theta_y_hat_m_s,
                gamma_p_rad,
                self.path.tangent_ned(st.segment),
            )),
            detail: LawDetail::Adaptive,
            gamma_p_rad,
            segment: st.segment,
            particle_ned,
            time_s: st.time_s,
            u_rd_limited: surge.limited,
            current_exceeds_speed: o.theta_y_hat_m_s.abs() >= d.relative_speed_m_s(),
        }
    }
}

/// zeta_t = beta_r + atan(e / Delta), eq. (34), with beta_r = atan2(vr, ur)
/// (0 at rest), is the argument of (ur + i vr)(Delta + i e): returns its
/// imaginary and real parts (vr Delta + ur e, ur Delta - vr e), so that
/// zeta_t = atan2(num, den) and, eq. (35) corrected, tan(zeta_t) = num / den.
fn zeta_t_parts(d: &Drive, e_m: f64, lookahead_m: f64) -> (f64, f64) {
    let (ur, vr) = if d.ur_m_s == 0.0 && d.vr_m_s == 0.0 {
        (1.0, 0.0)
    } else {
        (d.ur_m_s, d.vr_m_s)
    };
    (vr * lookahead_m + ur * e_m, ur * lookahead_m - vr * e_m)
}

/// Scalar parameter projection (Krstic, Kanellakopoulos & Kokotovic 1995,
/// App. E) onto |theta| <= bound: the update passes unless theta is at the
/// bound and the update points outward.
pub fn project(theta: f64, update: f64, bound: f64) -> f64 {
    if theta.abs() >= bound && theta * update > 0.0 {
        0.0
    } else {
        update
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xi_t_max_is_tan_of_zeta_t_max() {
        assert!((XI_T_MAX - ZETA_T_MAX_RAD.tan()).abs() < 1e-12);
    }

    /// The one-atan2 form of eqs. (15), (34)-(35) against the direct one
    /// (beta_r + atan(e / Delta), wrapped, clamped, tangent), over every
    /// quadrant of (ur, vr) and both signs of e.
    #[test]
    fn zeta_t_parts_match_the_direct_formulas() {
        let delta = 50.0;
        for &(ur, vr) in &[
            (5.0, 0.0),
            (4.0, 1.5),
            (4.0, -1.5),
            (-3.0, 0.5),
            (0.2, 3.0),
            (0.0, 0.0),
            (-2.0, -2.0),
        ] {
            for &e in &[0.0, 10.0, -30.0, 400.0, -400.0] {
                let d = Drive {
                    xe_m: 0.0,
                    ye_m: e,
                    ur_m_s: ur,
                    vr_m_s: vr,
                };
                let (num, den) = zeta_t_parts(&d, e, delta);
                let beta_r = f64::atan2(vr, ur);
                let zeta = wrap_to_pi(beta_r + (e / delta).atan());
                let diff = wrap_to_pi(num.atan2(den) - zeta);
                assert!(diff.abs() < 1e-12, "ur {ur} vr {vr} e {e}: {diff}");
                let xi = zeta.clamp(-ZETA_T_MAX_RAD, ZETA_T_MAX_RAD).tan();
                let xi_ratio = if den > 0.0 && num.abs() <= XI_T_MAX * den {
                    num / den
                } else {
                    XI_T_MAX.copysign(num.atan2(den))
                };
                assert!(
                    (xi - xi_ratio).abs() < 1e-9 * xi.abs().max(1.0),
                    "{xi} {xi_ratio}"
                );
            }
        }
    }
}
