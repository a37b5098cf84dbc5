//! Two checks on inputs that are valid one by one but must not steer:
//! a position answered long after it was stamped (a backlog after the
//! process was stopped), and a single surge sample far from its
//! neighbours (one bad DVL reading). Pure: stamps, times and values in.

use super::inputs::Received;
use super::inputs::{DropReason, Dropped, Input, RelativeVelocity};
use super::{GuidanceLogic, NoStep};

/// A source whose first position is stamped within this of the node
/// clock is taken to stamp on the node clock (as ROS asks: the same wall
/// clock, or the same `/clock`), s. Farther, it stamps in a time base of
/// its own (a lockstep harness, a bag replayed without `--clock`), where a
/// stamp says nothing about age.
pub const SAME_CLOCK_S: f64 = 60.0;

/// Is a position too old when it is processed? On the node clock, a
/// position stamped more than `input_timeout_s` before now waited in a
/// queue (the node was stopped or starved) and gets no reference: it
/// says where the vessel was, not where it is. Judged only for a source
/// that stamps on the node clock (see [`SAME_CLOCK_S`]); decided on its
/// first position after a start or a source restart.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LateCheck {
    same_clock: Option<bool>,
}

impl LateCheck {
    /// The position stamped `stamp_s`, processed at `now_s`: `Some(age)`
    /// when it must get no reference.
    pub fn check(&mut self, stamp_s: f64, now_s: f64, timeout_s: f64) -> Option<f64> {
        let age_s = now_s - stamp_s;
        let same = *self
            .same_clock
            .get_or_insert(age_s.abs() <= SAME_CLOCK_S.max(timeout_s));
        (same && age_s > timeout_s).then_some(age_s)
    }

    /// Decide again on the next position (the source restarted).
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}

/// Did a position wait in a queue? Its transport delay, the receiving
/// host's wall clock at receipt minus the writer's at send (the DDS source
/// timestamp), is compared with the smallest delay seen, which holds the
/// clock offset between the two hosts and the network's latency: one that
/// exceeds it by more than `input_timeout_s` waited that long in a socket
/// buffer or a reader queue (the process was stopped or starved), however
/// the node clock was fed meanwhile (on sim time, `/clock` waits in the
/// same buffers and replays the stop). Independent of every stamp and of
/// the node clock.
///
/// A writer's clock stepped back (NTP) raises every delay alike: once the
/// excess has lasted `input_timeout_s` of wall time, and at least
/// [`QueueCheck::OFFSET_CONFIRM_S`], on samples that keep arriving, it is
/// the new offset, not a queue (a backlog drains in milliseconds).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct QueueCheck {
    baseline_s: Option<f64>,
    excess_since_wall_s: Option<f64>,
}

impl QueueCheck {
    /// Wall time an excess must last, at least, before it is taken for a
    /// new clock offset, s: a queue drains in milliseconds, even on a 10x
    /// simulation whose timeout is 0.1 s of wall time.
    pub const OFFSET_CONFIRM_S: f64 = 1.0;

    /// A sample with transport delay `delay_s`, received at `wall_s`:
    /// `Some(excess)` when it waited in a queue and must not steer.
    pub fn check(&mut self, delay_s: f64, wall_s: f64, timeout_s: f64) -> Option<f64> {
        let base = *self.baseline_s.get_or_insert(delay_s);
        if delay_s < base {
            self.baseline_s = Some(delay_s);
        }
        let excess_s = delay_s - base;
        if excess_s <= timeout_s {
            self.excess_since_wall_s = None;
            return None;
        }
        let since = *self.excess_since_wall_s.get_or_insert(wall_s);
        if wall_s - since > timeout_s.max(Self::OFFSET_CONFIRM_S) {
            // A lasting offset: the writer's clock moved.
            *self = Self {
                baseline_s: Some(delay_s),
                excess_since_wall_s: None,
            };
            return None;
        }
        Some(excess_s)
    }

    /// Forget the baseline (a new source).
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}

/// How fast the node clock runs against the wall clock (1 on wall time,
/// the time scale of a simulation), measured over at least
/// [`ClockRate::SPAN_S`] of wall time between positions taken.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ClockRate {
    mark: Option<(f64, f64)>,
    rate: Option<f64>,
}

impl ClockRate {
    /// Wall time a measurement spans, s.
    pub const SPAN_S: f64 = 1.0;

    /// Node-clock seconds per wall second: 1 until measured, and within
    /// [0.01, 1000].
    pub fn rate(&self) -> f64 {
        self.rate.unwrap_or(1.0).clamp(0.01, 1000.0)
    }

    /// A position taken at `wall_s`, node clock `now_s`.
    pub fn note(&mut self, wall_s: f64, now_s: f64) {
        match self.mark {
            Some((w, n)) if wall_s - w >= Self::SPAN_S => {
                let r = (now_s - n) / (wall_s - w);
                // A clock that jumped (a restart, a bag looped) says nothing.
                if r.is_finite() && r > 0.0 {
                    self.rate = Some(r);
                }
                self.mark = Some((wall_s, now_s));
            }
            Some(_) => {}
            None => self.mark = Some((wall_s, now_s)),
        }
    }
}

/// A surge sample this much (a fraction of max(|ur|, 1 m/s)) from the one
/// in use waits for the next sample to confirm it.
pub const SURGE_JUMP_FRACTION: f64 = 0.25;

/// What to do with a relative-velocity sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SurgeVerdict {
    /// Use it.
    Use(RelativeVelocity),
    /// Hold it until the next sample says whether it was real; keep using
    /// the previous one meanwhile.
    Hold,
    /// Use it; the sample held before it was a glitch (not confirmed).
    UseAfterGlitch(RelativeVelocity),
}

/// The single-sample surge rule (docs/EQUATIONS.md, section 10.1): by
/// (26) alpha_y = Delta s / sqrt(1 - s^2) with s = theta_y_hat / Ur, so
/// the heading reference depends on Ur most steeply where Ur is small; a
/// lone ur near 0 drives s to s_max and alpha_y to its saturation. No hull
/// changes its speed through the water by a quarter in one sample (drag
/// and inertia take seconds), so such a jump is held for one sample: the
/// next confirms it (it is used, one sample late) or not (it is dropped).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SurgeGlitch {
    held: Option<RelativeVelocity>,
}

impl SurgeGlitch {
    /// The verdict on `v`, given the velocity in use.
    pub fn admit(&mut self, v: RelativeVelocity, in_use: Option<RelativeVelocity>) -> SurgeVerdict {
        let jump = |from: RelativeVelocity| {
            (v.ur_m_s - from.ur_m_s).abs() > SURGE_JUMP_FRACTION * from.ur_m_s.abs().max(1.0)
        };
        match (self.held.take(), in_use) {
            // Confirmed: as far from the old value, close to the held one.
            (Some(h), _) if !jump(h) => SurgeVerdict::Use(v),
            (Some(_), Some(u)) if jump(u) => {
                self.held = Some(v);
                SurgeVerdict::Hold
            }
            (Some(_), _) => SurgeVerdict::UseAfterGlitch(v),
            (None, Some(u)) if jump(u) => {
                self.held = Some(v);
                SurgeVerdict::Hold
            }
            (None, _) => SurgeVerdict::Use(v),
        }
    }

    /// Forget a held sample.
    pub fn reset(&mut self) {
        self.held = None;
    }
}

impl GuidanceLogic {
    /// The law takes heading and velocity as measured at the position's
    /// stamp. Their freshness is judged on arrival; this counts the steps
    /// whose inputs' own stamps are more than `input_timeout_s` from the
    /// position's: unset (0, a driver that never fills its header), or
    /// otherwise off (a lagging driver, a bag replayed beside live
    /// positions). Reported, not dropped: the values are fresh on arrival,
    /// and refusing them would stop guidance over a header field.
    pub(super) fn check_input_stamps(&mut self, position_stamp_s: f64) {
        for input in Input::BESIDE_POSITION {
            let i = input.index();
            let Some(stamp_s) = self.input_stamps[i] else {
                continue;
            };
            let lag_s = position_stamp_s - stamp_s;
            // 0 is a time like any other in a simulation that starts there;
            // it means "unset" only where the positions are far from it.
            if lag_s.abs() <= self.config.input_timeout_s {
                self.stamp_lags_s[i] = Some(lag_s);
            } else if stamp_s == 0.0 {
                self.counters.stamps_unset[i] += 1;
                self.stamp_lags_s[i] = None;
            } else {
                self.counters.stamps_skewed[i] += 1;
                self.stamp_lags_s[i] = Some(lag_s);
            }
        }
    }

    /// The value of an input if it is fresh enough to steer by: received,
    /// within `input_timeout_s` on the node clock (and on the wall clock
    /// while `/clock` stalls).
    pub(super) fn fresh<T: Copy>(
        &self,
        input: Option<Received<T>>,
        which: Input,
        now_s: f64,
    ) -> Result<T, NoStep> {
        let r = input.ok_or(NoStep::Waiting(which))?;
        let age_s = now_s - r.at_s;
        // An input received "in the future" came before the node clock
        // jumped back (sim time restarted): it proves nothing about now.
        if age_s.abs() > self.config.input_timeout_s {
            return Err(NoStep::Stale {
                input: which,
                age_s,
            });
        }
        if let Some(Some(stalled_s)) = self.clock_stalled {
            let wall_age_s = self.clock_seen.2 - r.wall_s;
            if wall_age_s > self.config.input_timeout_s {
                return Err(NoStep::ClockStalled {
                    for_s: Some(stalled_s),
                });
            }
        }
        Ok(r.value)
    }

    /// A position that reached the node `delay_s` after its writer sent it
    /// (wall clocks; received at `wall_s`, node clock `now_s`): refused if
    /// it waited in a queue ([`QueueCheck`]) longer than `input_timeout_s`
    /// of node-clock time, converted to wall time at the rate the node
    /// clock has been running (10 on a 10x simulation).
    ///
    /// # Errors
    /// [`NoStep::Rejected`] with [`DropReason::Late`], counted.
    pub fn check_queued(&mut self, delay_s: f64, wall_s: f64, now_s: f64) -> Result<(), NoStep> {
        let timeout_s = self.config.input_timeout_s;
        let rate = self.clock_rate.rate();
        match self.queue.check(delay_s, wall_s, timeout_s / rate) {
            None => {
                self.clock_rate.note(wall_s, now_s);
                Ok(())
            }
            Some(waited_s) => Err(self.drop_input(Dropped {
                input: Input::Position,
                reason: DropReason::Late,
                detail: format!(
                    "it waited {waited_s:.2} s of wall time in a queue, {:.2} s on the node clock (more than input_timeout_s = {timeout_s} s)",
                    waited_s * rate
                ),
            })),
        }
    }

    /// A step judged fresh and then delayed `delay_s` of wall time before
    /// its references could go out (the process was stopped or starved
    /// between the two) is not published: its position is as old as the
    /// delay. Its state change stands (the law stepped on a position that
    /// was fresh when it was judged).
    ///
    /// # Errors
    /// [`NoStep::Rejected`] with [`DropReason::Late`], counted.
    pub fn check_answer_delay(&mut self, delay_s: f64) -> Result<(), NoStep> {
        if delay_s <= self.config.input_timeout_s {
            return Ok(());
        }
        Err(self.drop_input(Dropped {
            input: Input::Position,
            reason: DropReason::Late,
            detail: format!(
                "its references were ready {delay_s:.2} s of wall time after the position was judged fresh (more than input_timeout_s = {} s): not published",
                self.config.input_timeout_s
            ),
        }))
    }

    /// A position older than `input_timeout_s` on the node clock is not
    /// answered ([`LateCheck`]), nor any while the node's sim clock is
    /// behind after the node did not run; a stamp far back is judged by
    /// the restart rule instead.
    pub(super) fn check_late(&mut self, stamp_s: f64, now_s: f64) -> Result<(), NoStep> {
        let timeout_s = self.config.input_timeout_s;
        if let Some((_, not_run_s)) = self.clock_behind {
            return Err(self.drop_input(Dropped {
                input: Input::Position,
                reason: DropReason::Late,
                detail: format!(
                    "stamped {stamp_s:.3} s, processed after the node did not run for {not_run_s:.1} s of wall time and before /clock caught up"
                ),
            }));
        }
        match self.late.check(stamp_s, now_s, timeout_s) {
            None => Ok(()),
            Some(late_s) => Err(self.drop_input(Dropped {
                input: Input::Position,
                reason: DropReason::Late,
                detail: format!(
                    "stamped {stamp_s:.3} s, processed {late_s:.2} s later than its peers (more than input_timeout_s = {timeout_s} s)"
                ),
            })),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ur(u: f64) -> RelativeVelocity {
        RelativeVelocity {
            ur_m_s: u,
            vr_m_s: 0.0,
        }
    }

    /// 20 Hz positions 5 ms late; the process stops for 3 s and then
    /// answers the 60 queued positions within 60 ms: those stamped more
    /// than 1 s before now (40 of them) get none, the rest and the next
    /// fresh one do.
    #[test]
    fn a_backlog_is_late_and_fresh_positions_are_not() {
        let mut c = LateCheck::default();
        for k in 0..100 {
            let stamp = 1000.0 + k as f64 * 0.05;
            assert_eq!(c.check(stamp, stamp + 0.005, 1.0), None);
        }
        let stopped_at = 1000.0 + 99.0 * 0.05;
        let resumed = stopped_at + 3.0;
        let late = (1..=60)
            .filter(|k| {
                let stamp = stopped_at + *k as f64 * 0.05;
                c.check(stamp, resumed + *k as f64 * 0.001, 1.0).is_some()
            })
            .count();
        assert!((39..=41).contains(&late), "{late} late");
        assert_eq!(c.check(resumed + 0.1, resumed + 0.105, 1.0), None);
    }

    /// Stamps in a time base of their own (a lockstep harness from 0
    /// against a wall clock) are never judged late; a source on the node
    /// clock whose clock is 5 s behind is (every position is 5 s old).
    #[test]
    fn stamps_of_another_time_base_are_not_judged() {
        let mut c = LateCheck::default();
        for k in 0..100 {
            let t = k as f64 * 0.05;
            assert_eq!(c.check(t, 1.7e9 + 0.3 * t, 1.0), None);
        }
        let mut c = LateCheck::default();
        assert_eq!(c.check(995.0, 1000.0, 1.0), Some(5.0));
    }

    #[test]
    fn a_lone_surge_glitch_is_dropped_and_a_real_drop_is_taken_late() {
        let mut g = SurgeGlitch::default();
        let in_use = Some(ur(2.0));
        assert_eq!(g.admit(ur(2.1), in_use), SurgeVerdict::Use(ur(2.1)));
        // One 0 among 2 m/s samples: held, then found a glitch.
        assert_eq!(g.admit(ur(0.0), in_use), SurgeVerdict::Hold);
        assert_eq!(
            g.admit(ur(2.0), in_use),
            SurgeVerdict::UseAfterGlitch(ur(2.0))
        );
        // A real stop: held once, then confirmed.
        assert_eq!(g.admit(ur(0.0), in_use), SurgeVerdict::Hold);
        assert_eq!(g.admit(ur(0.05), in_use), SurgeVerdict::Use(ur(0.05)));
        // Near rest, steps under 0.25 m/s pass.
        assert_eq!(g.admit(ur(0.2), Some(ur(0.0))), SurgeVerdict::Use(ur(0.2)));
        // Two glitches in a row far from each other: the second is held.
        assert_eq!(g.admit(ur(9.0), in_use), SurgeVerdict::Hold);
        assert_eq!(g.admit(ur(0.0), in_use), SurgeVerdict::Hold);
        assert_eq!(
            g.admit(ur(2.0), in_use),
            SurgeVerdict::UseAfterGlitch(ur(2.0))
        );
    }

    /// 20 Hz positions 2 ms on their way, from a host whose clock is an
    /// hour ahead; the process stops for 3 s and then drains the 60 queued
    /// in 60 ms: those that waited more than the 1 s timeout are refused,
    /// the newest 20 (which waited less) and the live ones after are not.
    #[test]
    fn a_queue_after_a_stop_is_refused_and_an_offset_is_not() {
        let mut q = QueueCheck::default();
        let offset = -3600.0;
        let mut wall = 0.0;
        for _ in 0..100 {
            wall += 0.05;
            assert_eq!(q.check(offset + 0.002, wall, 1.0), None);
        }
        let stop_end = wall + 3.0;
        let mut refused = 0;
        for k in 0..60 {
            let sent = wall + 0.05 * (k + 1) as f64;
            let received = stop_end + 0.001 * k as f64;
            if q.check(offset + received - sent, received, 1.0).is_some() {
                refused += 1;
            }
        }
        assert_eq!(refused, 40);
        assert_eq!(q.check(offset + 0.002, stop_end + 0.1, 1.0), None);
    }

    /// The writer's clock steps 10 s back: refused for the timeout's worth
    /// of wall time (1 s, 20 positions at 20 Hz), then the new offset.
    #[test]
    fn a_writer_clock_step_is_refused_for_the_timeout_then_taken() {
        let mut q = QueueCheck::default();
        for k in 0..20 {
            assert_eq!(q.check(0.002, 0.05 * k as f64, 1.0), None);
        }
        let refused = (20..80)
            .filter(|&k| q.check(10.002, 0.05 * k as f64, 1.0).is_some())
            .count();
        assert_eq!(refused, 21);
        assert_eq!(q.check(10.002, 4.0, 1.0), None);
        // On a 10x simulation (0.1 s of wall time): still 1 s of wall time.
        let mut q = QueueCheck::default();
        assert_eq!(q.check(0.002, 0.0, 0.1), None);
        let refused = (1..60)
            .filter(|&k| q.check(10.002, 0.05 * k as f64, 0.1).is_some())
            .count();
        assert_eq!(refused, 21);
    }

    /// The node clock's rate: 1 until a second of wall time has passed,
    /// then the slope (10 on a 10x simulation); a jump back is ignored.
    #[test]
    fn the_clock_rate_is_measured_over_a_second() {
        let mut r = ClockRate::default();
        for k in 0..=40 {
            let wall = 0.05 * k as f64;
            r.note(wall, 100.0 + 10.0 * wall);
            if wall < ClockRate::SPAN_S {
                assert_eq!(r.rate(), 1.0);
            }
        }
        assert!((r.rate() - 10.0).abs() < 1e-9, "{}", r.rate());
        r.note(5.0, 0.0);
        assert!((r.rate() - 10.0).abs() < 1e-9);
    }
}
