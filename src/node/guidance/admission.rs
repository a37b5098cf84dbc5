//! Two checks on inputs that are valid one by one but must not steer:
//! a position answered long after it was stamped (a backlog after the
//! process was stopped), and a single surge sample far from its
//! neighbours (one bad DVL reading). Pure: stamps, times and values in.

use super::inputs::Received;
use super::inputs::{DropReason, Dropped, Input, RelativeVelocity};
use super::{GuidanceNode, NoStep};

/// How fast the latency baseline forgets its minimum, s per s: a source
/// whose clock drifts against the node's by less than 1 % is followed.
const BASELINE_LEAK: f64 = 0.01;

/// Is a position processed later than its peers? The latency of a
/// position, node clock minus stamp, is its transport delay plus any
/// offset between the two clocks (another epoch, a sim clock). The
/// smallest latency seen is the baseline; a position more than
/// `input_timeout_s` above it waited in a queue (the node was stopped, or
/// starved) and gets no reference. A backlog drains in a burst; lateness
/// that lasts longer than `input_timeout_s` of node time is a clock that
/// changed, and becomes the new baseline.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LateCheck {
    baseline_s: Option<f64>,
    last_now_s: f64,
    late_since_s: Option<f64>,
}

impl LateCheck {
    /// The position stamped `stamp_s`, processed at `now_s`: `Some`
    /// (seconds late) when it must get no reference.
    pub fn check(&mut self, stamp_s: f64, now_s: f64, timeout_s: f64) -> Option<f64> {
        let latency_s = now_s - stamp_s;
        let elapsed_s = (now_s - self.last_now_s).max(0.0);
        self.last_now_s = now_s;
        let baseline_s = self.baseline_s.map_or(latency_s, |b| {
            (b + BASELINE_LEAK * elapsed_s).min(latency_s)
        });
        let late_s = latency_s - baseline_s;
        if late_s <= timeout_s {
            self.baseline_s = Some(baseline_s);
            self.late_since_s = None;
            return None;
        }
        let since_s = *self.late_since_s.get_or_insert(now_s);
        if now_s - since_s > timeout_s {
            // Not a backlog: the clocks moved apart for good.
            self.baseline_s = Some(latency_s);
            self.late_since_s = None;
            return None;
        }
        self.baseline_s = Some(baseline_s);
        Some(late_s)
    }

    /// Forget the baseline (the source restarted).
    pub fn reset(&mut self) {
        *self = Self::default();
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

impl GuidanceNode {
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

    /// A position in sequence that waited longer than its peers is not
    /// answered ([`LateCheck`]); stamp jumps are judged before, by the
    /// restart and gap rules.
    pub(super) fn check_late(&mut self, stamp_s: f64, now_s: f64) -> Result<(), NoStep> {
        let timeout_s = self.config.input_timeout_s;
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
    /// answers the 60 queued positions within 60 ms: all of them are more
    /// than 1 s late but the last 20, and the next fresh one is taken.
    #[test]
    fn a_backlog_is_late_and_fresh_positions_are_not() {
        let mut c = LateCheck::default();
        for k in 0..100 {
            let stamp = k as f64 * 0.05;
            assert_eq!(c.check(stamp, stamp + 0.005, 1.0), None);
        }
        let stopped_at = 99.0 * 0.05;
        let resumed = stopped_at + 3.0;
        let mut late = 0;
        for k in 1..=60 {
            let stamp = stopped_at + k as f64 * 0.05;
            if c.check(stamp, resumed + k as f64 * 0.001, 1.0).is_some() {
                late += 1;
            }
        }
        // Stamps up to resumed - 1 s (+ the 1 % leak and the burst's 60 ms).
        assert!((39..=41).contains(&late), "{late} late");
        assert_eq!(c.check(resumed + 0.1, resumed + 0.105, 1.0), None);
    }

    /// A source whose clock is 1000 s off, or jumps 50 s once: taken, at
    /// once and after input_timeout_s respectively.
    #[test]
    fn a_clock_offset_is_learned_not_dropped() {
        let mut c = LateCheck::default();
        for k in 0..20 {
            let t = k as f64 * 0.05;
            assert_eq!(c.check(t - 1000.0, t, 1.0), None);
        }
        let mut dropped = 0;
        for k in 20..100 {
            let t = k as f64 * 0.05;
            dropped += usize::from(c.check(t - 1050.0, t, 1.0).is_some());
        }
        // Dropped for 1 s of node time (21 positions at 20 Hz), then taken.
        assert_eq!(dropped, 21);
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
}
