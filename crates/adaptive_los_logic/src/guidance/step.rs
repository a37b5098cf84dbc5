//! One law step on a position message, in three named parts: admit the
//! message (its checks and what a stamp far back or ahead means), step the
//! law on it, and record what the step leaves behind.

use adaptive_los_core::{AnyOutput, GuidanceError, GuidanceLaw, LawDetail, Measurement, PointNed};

use super::inputs::{
    self, DropReason, Dropped, Input, RelativeVelocity, StampVerdict, Stamped, SuspectRun,
};
use super::{Activation, GuidanceLogic, NoStep, NodeEvent};

impl GuidanceLogic {
    /// One position message: [`Self::admit`] it, step the law on it
    /// ([`Self::step_law`]), and [`Self::record_step`].
    pub(super) fn try_step(
        &mut self,
        stamp_s: f64,
        position_ned: PointNed,
        now_s: f64,
    ) -> Result<AnyOutput, NoStep> {
        self.admit(stamp_s, position_ned, now_s)?;
        let (out, heading_rad, v) = self.step_law(stamp_s, position_ned, now_s)?;
        self.record_step(&out, stamp_s, position_ned, heading_rad, v, now_s);
        Ok(out)
    }

    /// The checks of one position message, in order: finite, within
    /// `max_position_m`, the node active, stamp not backwards (a jump back
    /// by more than `input_timeout_s` restarts guidance instead), stamp not
    /// a glitch far ahead, not late. Stamps are compared with the last
    /// position that produced a step, so a position re-sent with the same
    /// stamp after a "waiting"/"stale" answer is still accepted. An
    /// admitted position is kept.
    fn admit(&mut self, stamp_s: f64, position_ned: PointNed, now_s: f64) -> Result<(), NoStep> {
        inputs::check_position(stamp_s, position_ned, self.config.max_position_m)
            .map_err(|d| self.drop_input(d))?;
        if self.activation != Activation::Active {
            self.record_position(position_ned, now_s);
            return Err(NoStep::Inactive(self.activation));
        }
        if let Some(prev) = self.last_step {
            let c = &self.config;
            let far_back = match inputs::classify_stamp(
                prev,
                stamp_s,
                now_s,
                c.input_timeout_s,
                c.reset_after_s,
            ) {
                StampVerdict::Next => {
                    self.suspect = None;
                    None
                }
                StampVerdict::FarBack => Some(true),
                StampVerdict::FarAhead => Some(false),
                StampVerdict::Drop(d) => return Err(self.drop_input(d)),
            };
            // A stamp far back is a restart (below); one far ahead that is
            // old on the node clock is a backlog all the same.
            if far_back != Some(true) {
                self.check_late(stamp_s, now_s)?;
            }
            if let Some(back) = far_back {
                let run = SuspectRun::extend(self.suspect, back, stamp_s, now_s);
                if !run.confirmed() {
                    self.suspect = Some(run);
                    return Err(self.drop_input(run.held(stamp_s, prev.stamp_s)));
                }
                self.suspect = None;
                if back {
                    // Time went far back and stayed there: the source
                    // restarted. Start over.
                    self.event(NodeEvent::SourceRestarted {
                        from_s: prev.stamp_s,
                        to_s: stamp_s,
                    });
                    self.counters.restarts += 1;
                    self.reset_law();
                    self.late.reset();
                    self.queue.reset();
                    self.law_started = false;
                    self.last_step = None;
                    self.water.reset();
                }
                // Far ahead and confirmed: a gap, stepped over below.
            }
        }
        if self.last_step.is_none() {
            self.check_late(stamp_s, now_s)?;
        }
        self.record_position(position_ned, now_s);
        Ok(())
    }

    /// The law's step on an admitted position: the clock running, heading
    /// and velocity fresh, a path; across a gap or after an activation the
    /// law's own restart. Returns the output with the heading and velocity
    /// it used.
    fn step_law(
        &mut self,
        stamp_s: f64,
        position_ned: PointNed,
        now_s: f64,
    ) -> Result<(AnyOutput, f64, RelativeVelocity), NoStep> {
        if let Some(None) = self.clock_stalled {
            return Err(NoStep::ClockStalled { for_s: None });
        }
        let heading_rad = self.fresh(self.heading, Input::Heading, now_s)?;
        let v = self.fresh(self.velocity, Input::RelativeVelocity, now_s)?;
        let mixed = self.sources.mixed(now_s, self.config.input_timeout_s);
        let Some(law) = self.law.as_mut() else {
            return Err(NoStep::NoPath);
        };
        law.hold_adaptation(mixed);
        let meas = Measurement {
            position_ned,
            heading_rad,
            ur_m_s: v.ur_m_s,
            vr_m_s: v.vr_m_s,
        };
        let dt_s = self.last_step.map(|prev| stamp_s - prev.stamp_s);
        let gap_s = dt_s.filter(|dt| *dt > self.config.reset_after_s);
        let result = match (dt_s, gap_s) {
            // First step after an activation: wherever the vessel is now.
            _ if self.resume => law.resume_at(&meas),
            // First step: the particle starts at the first waypoint; dt is
            // only validated.
            (None, _) => law.step(&meas, self.config.law.max_step_s),
            // Stale for a while (or positions lost): do not integrate the
            // observers blindly across the gap.
            (_, Some(gap_s)) => law.step_after_gap(&meas, gap_s),
            (Some(dt_s), None) => law.step(&meas, dt_s),
        };
        let out = match result {
            Ok(out) if self.resume => {
                self.resume = false;
                self.event(NodeEvent::Resumed {
                    along_m: out.time_s * self.config.law.virtual_speed_m_s,
                    segment: out.segment,
                });
                out
            }
            Ok(out) => {
                if let Some(gap_s) = gap_s {
                    self.water.reset();
                    self.counters.gap_resumes += 1;
                    self.event(NodeEvent::ResumedAfterGap { gap_s });
                }
                out
            }
            // Inputs that became invalid after they were stored (a parameter
            // change): drop them like a bad message.
            Err(e @ GuidanceError::NonFiniteInput { .. }) => {
                return Err(self.drop_input(Dropped {
                    input: Input::Position,
                    reason: DropReason::NonFinite,
                    detail: e.to_string(),
                }))
            }
            Err(e @ GuidanceError::SpeedOutOfRange { .. }) => {
                return Err(self.drop_input(Dropped {
                    input: Input::RelativeVelocity,
                    reason: DropReason::SpeedOutOfRange,
                    detail: e.to_string(),
                }))
            }
            Err(e) => return Err(self.internal(e.to_string())),
        };
        if !output_is_finite(&out) {
            return Err(self.internal(format!("non-finite output {out:?}")));
        }
        Ok((out, heading_rad, v))
    }

    /// What a step leaves behind: the status changes it made, the stamp
    /// the next position is compared with, and the ground-track check's
    /// sample.
    fn record_step(
        &mut self,
        out: &AnyOutput,
        stamp_s: f64,
        position_ned: PointNed,
        heading_rad: f64,
        v: RelativeVelocity,
        now_s: f64,
    ) {
        self.note_changes(out);
        self.last_step = Some(Stamped {
            stamp_s,
            at_s: now_s,
        });
        self.check_input_stamps(stamp_s);
        self.law_started = true;
        // Only a law that estimates the current can say what the ground
        // track should be.
        if let Some(c) = out.current() {
            self.water.on_step(
                stamp_s,
                position_ned,
                heading_rad,
                (v.ur_m_s, v.vr_m_s),
                c.velocity_ned_m_s,
            );
        }
    }
}

/// Every number a step publishes is finite (the last guard before DDS).
pub fn output_is_finite(o: &AnyOutput) -> bool {
    let c = o.current().map_or([0.0; 4], |c| {
        [
            c.speed_m_s,
            c.direction_rad,
            c.velocity_ned_m_s.x,
            c.velocity_ned_m_s.y,
        ]
    });
    // The law's own state too: a NaN observer state can hide behind finite
    // references for a while (a clamp, a frozen integrator) and would never
    // leave by itself.
    let state = match o.detail {
        LawDetail::Adaptive(a) => [
            a.observer.xe_hat_m,
            a.observer.ye_hat_m,
            a.observer.theta_x_hat_m_s,
            a.observer.theta_y_hat_m_s,
            a.alpha_y_m,
        ],
        LawDetail::Ilos(i) => [i.y_int_s; 5],
        LawDetail::Alos(a) => [a.beta_hat_rad; 5],
        LawDetail::Los => [0.0; 5],
    };
    [o.psi_d_rad, o.u_rd_m_s, o.errors.xe_m, o.errors.ye_m]
        .iter()
        .chain(c.iter())
        .chain(state.iter())
        .all(|v| v.is_finite())
}
