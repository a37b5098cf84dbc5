//! The guidance node's inputs: what each message must satisfy, why one is
//! dropped, and how old a stored input may be.

use std::fmt;

use adaptive_los_core::PointNed;

/// One of the node's input streams.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Input {
    /// `nav/position`: one guidance step per message.
    Position,
    /// `nav/heading`.
    Heading,
    /// `nav/relative_velocity` (through the water).
    RelativeVelocity,
    /// `guidance/path`: a new route.
    Path,
}

impl Input {
    /// Every input, in diagnostics order.
    pub const ALL: [Input; 4] = [
        Input::Position,
        Input::Heading,
        Input::RelativeVelocity,
        Input::Path,
    ];

    /// The inputs each step uses beside the position.
    pub const BESIDE_POSITION: [Input; 2] = [Input::Heading, Input::RelativeVelocity];

    /// The name used in diagnostics keys and log lines.
    pub fn name(self) -> &'static str {
        match self {
            Input::Position => "position",
            Input::Heading => "heading",
            Input::RelativeVelocity => "relative_velocity",
            Input::Path => "path",
        }
    }

    pub(super) fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for Input {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why an input message was dropped. Each reason has its own counter in the
/// diagnostics (`dropped_<key>`) and its own rate limit on `/rosout`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DropReason {
    /// A NaN or infinite field.
    NonFinite,
    /// A position farther than `max_position_m` from the origin.
    PositionOutOfRange,
    /// |ur| or |vr| beyond `max_relative_speed_m_s`.
    SpeedOutOfRange,
    /// A position stamp not after the one of the last guidance step (by at
    /// most `input_timeout_s`: further back means the source restarted).
    StampBackwards,
    /// A position stamp more than `reset_after_s` ahead of the last
    /// guidance step's while less than that passed on the node clock.
    StampJumpAhead,
    /// A satellite fix with status NO_FIX, or a non-finite covariance.
    NoFix,
    /// An orientation that gives no heading (not a unit quaternion, the
    /// bow vertical, or an IMU saying it has no orientation estimate).
    NoOrientation,
    /// A position processed more than `input_timeout_s` later than its
    /// peers (a backlog after the node was stopped): answering it would
    /// steer by where the vessel was.
    Late,
    /// A sample from a second writer of an input while the one in use is
    /// still publishing (see `SourceWatch`).
    OtherSource,
    /// A surge sample a quarter off its neighbours that the next sample
    /// did not confirm (see `SurgeGlitch`).
    SurgeGlitch,
}

impl DropReason {
    /// Every reason, in diagnostics order.
    pub const ALL: [DropReason; 10] = [
        DropReason::NonFinite,
        DropReason::PositionOutOfRange,
        DropReason::SpeedOutOfRange,
        DropReason::StampBackwards,
        DropReason::StampJumpAhead,
        DropReason::NoFix,
        DropReason::NoOrientation,
        DropReason::Late,
        DropReason::OtherSource,
        DropReason::SurgeGlitch,
    ];

    /// Snake-case name, as in the diagnostics key `dropped_<key>`.
    pub fn key(self) -> &'static str {
        match self {
            DropReason::NonFinite => "non_finite",
            DropReason::PositionOutOfRange => "position_out_of_range",
            DropReason::SpeedOutOfRange => "speed_out_of_range",
            DropReason::StampBackwards => "stamp_backwards",
            DropReason::StampJumpAhead => "stamp_jump_ahead",
            DropReason::NoFix => "no_fix",
            DropReason::NoOrientation => "no_orientation",
            DropReason::Late => "late",
            DropReason::OtherSource => "other_source",
            DropReason::SurgeGlitch => "surge_glitch",
        }
    }

    pub(super) fn index(self) -> usize {
        self as usize
    }
}

/// A dropped input message: which input, why, and the values involved.
#[derive(Debug, Clone, PartialEq)]
pub struct Dropped {
    /// Which input.
    pub input: Input,
    /// Why.
    pub reason: DropReason,
    /// The offending values, for a human.
    pub detail: String,
}

impl fmt::Display for Dropped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "dropped {} message ({}): {}",
            self.input,
            self.reason.key(),
            self.detail
        )
    }
}

/// Relative velocity through the water, body frame (x forward, y starboard).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelativeVelocity {
    /// ur, m/s.
    pub ur_m_s: f64,
    /// vr, m/s.
    pub vr_m_s: f64,
}

/// A position unchanged (bit for bit) for longer than `input_timeout_s`
/// while the vessel moves at least this fast through the water is reported
/// as a likely frozen sensor, m/s.
pub const FROZEN_POSITION_MIN_SPEED_M_S: f64 = 0.5;

/// A stored input and its arrival time on the node clock, s.
#[derive(Debug, Clone, Copy)]
pub(super) struct Received<T> {
    pub value: T,
    pub at_s: f64,
    /// Wall time of arrival as the shell last told it (`on_clock`), s:
    /// inputs age on it while a sim clock is stalled.
    pub wall_s: f64,
}

/// Stamp and arrival time (node clock) of a position message, s.
#[derive(Debug, Clone, Copy)]
pub(super) struct Stamped {
    pub stamp_s: f64,
    pub at_s: f64,
}

pub(super) fn dropped(input: Input, reason: DropReason, detail: String) -> Dropped {
    Dropped {
        input,
        reason,
        detail,
    }
}

/// A heading must be finite.
pub(super) fn check_heading(heading_rad: f64) -> Result<(), Dropped> {
    if heading_rad.is_finite() {
        Ok(())
    } else {
        Err(dropped(
            Input::Heading,
            DropReason::NonFinite,
            format!("heading {heading_rad} rad is not finite"),
        ))
    }
}

/// A relative velocity must be finite and within `max_m_s` per component.
pub(super) fn check_velocity(v: &RelativeVelocity, max_m_s: f64) -> Result<(), Dropped> {
    if !(v.ur_m_s.is_finite() && v.vr_m_s.is_finite()) {
        return Err(dropped(
            Input::RelativeVelocity,
            DropReason::NonFinite,
            format!(
                "relative velocity ({}, {}) m/s is not finite",
                v.ur_m_s, v.vr_m_s
            ),
        ));
    }
    if v.ur_m_s.abs() > max_m_s || v.vr_m_s.abs() > max_m_s {
        return Err(dropped(
            Input::RelativeVelocity,
            DropReason::SpeedOutOfRange,
            format!(
                "relative velocity ({}, {}) m/s beyond max_relative_speed_m_s = {max_m_s}",
                v.ur_m_s, v.vr_m_s
            ),
        ));
    }
    Ok(())
}

/// A position and its stamp must be finite, and the position within
/// `max_m` of the origin.
pub(super) fn check_position(
    stamp_s: f64,
    position_ned: PointNed,
    max_m: f64,
) -> Result<(), Dropped> {
    if !(stamp_s.is_finite() && position_ned.x.is_finite() && position_ned.y.is_finite()) {
        return Err(dropped(
            Input::Position,
            DropReason::NonFinite,
            format!(
                "position ({}, {}) m at stamp {stamp_s} s is not finite",
                position_ned.x, position_ned.y
            ),
        ));
    }
    if position_ned.x.hypot(position_ned.y) > max_m {
        return Err(dropped(
            Input::Position,
            DropReason::PositionOutOfRange,
            format!(
                "position ({}, {}) m lies beyond max_position_m = {max_m} m",
                position_ned.x, position_ned.y
            ),
        ));
    }
    Ok(())
}

/// What a position stamp says relative to the last stepped one.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum StampVerdict {
    /// After it, by a plausible amount.
    Next,
    /// Far before it (more than `input_timeout_s`): a source restart, if
    /// the next stamps confirm it.
    FarBack,
    /// Ahead of it by [`SUSPECT_AHEAD_S`] more than the node clock saw
    /// pass (a source clock that jumped, if the next stamps confirm it).
    FarAhead,
    /// Not after it, or a glitch far ahead of the node clock: drop.
    Drop(Dropped),
}

/// A stamp that claims this much more time passed since the last stepped
/// one than the node clock saw, s, is held until the next stamps continue
/// from it: a single stamp 1-5 s in the future (a wrong nanosec field, a
/// clock glitch) must not become a 5 s integration step after which every
/// good stamp looks like a jump back. An outage is no suspect (the node
/// clock ran through it too), nor is a burst after a network stall (each
/// stamp is compared with the one stepped just before it). 0.5 s is ten
/// samples at 20 Hz, far above transport jitter.
pub const SUSPECT_AHEAD_S: f64 = 0.5;

/// A stamp far back (a restart) or far ahead (a clock jump) is believed
/// once this many consecutive positions agree on it (each after the
/// previous by what the node clock saw pass, within [`SUSPECT_AHEAD_S`],
/// so a 1 Hz fix counts as well as a 50 Hz one): 0.1 s at 20 Hz, 2 s at
/// 1 Hz, and no single outlier, nor two, ever restarts guidance or wipes
/// the learned current.
pub const STAMP_CONFIRMATIONS: u32 = 3;

/// Classifies `stamp_s` (arriving at `now_s`) against the last stepped
/// position `prev`: more than `input_timeout_s` back is a restart
/// candidate; not after it is a drop; more than `reset_after_s` ahead while
/// less than that passed on the node clock is a glitch; further ahead than
/// the node clock by [`SUSPECT_AHEAD_S`] is a clock-jump candidate.
pub(super) fn classify_stamp(
    prev: Stamped,
    stamp_s: f64,
    now_s: f64,
    input_timeout_s: f64,
    reset_after_s: f64,
) -> StampVerdict {
    let d_stamp = stamp_s - prev.stamp_s;
    let elapsed_s = now_s - prev.at_s;
    if d_stamp < -input_timeout_s {
        StampVerdict::FarBack
    } else if d_stamp <= 0.0 {
        StampVerdict::Drop(dropped(
            Input::Position,
            DropReason::StampBackwards,
            format!(
                "stamp {stamp_s:.3} s is not after the previous {:.3} s",
                prev.stamp_s
            ),
        ))
    } else if d_stamp > reset_after_s
        && elapsed_s < reset_after_s
        // A node clock that jumped back cannot tell a glitch from a gap:
        // accept the stamp (as a gap).
        && elapsed_s >= -input_timeout_s
    {
        StampVerdict::Drop(dropped(
            Input::Position,
            DropReason::StampJumpAhead,
            format!(
                "stamp {stamp_s:.3} s is {d_stamp:.3} s after the previous one, but only {elapsed_s:.3} s passed on the node clock"
            ),
        ))
    } else if d_stamp > elapsed_s.max(0.0) + SUSPECT_AHEAD_S {
        StampVerdict::FarAhead
    } else {
        StampVerdict::Next
    }
}

/// Consecutive positions whose stamps left the last stepped one far behind
/// (or far ahead): believed after [`STAMP_CONFIRMATIONS`] of them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SuspectRun {
    /// Far back (true) or far ahead.
    pub back: bool,
    /// The latest stamp of the run, s.
    pub last_stamp_s: f64,
    /// When it arrived on the node clock, s.
    pub last_at_s: f64,
    /// How many positions agree so far.
    pub count: u32,
}

impl SuspectRun {
    /// The run after one more suspect stamp (arriving at `now_s`):
    /// continued if it follows the latest one as the node clock did, else
    /// a new run.
    pub fn extend(run: Option<SuspectRun>, back: bool, stamp_s: f64, now_s: f64) -> SuspectRun {
        let start = SuspectRun {
            back,
            last_stamp_s: stamp_s,
            last_at_s: now_s,
            count: 1,
        };
        match run {
            Some(r)
                if r.back == back
                    && stamp_s > r.last_stamp_s
                    && ((stamp_s - r.last_stamp_s) - (now_s - r.last_at_s)).abs()
                        <= SUSPECT_AHEAD_S =>
            {
                SuspectRun {
                    count: r.count + 1,
                    ..start
                }
            }
            _ => start,
        }
    }

    /// Enough positions agree.
    pub fn confirmed(&self) -> bool {
        self.count >= STAMP_CONFIRMATIONS
    }

    /// The drop of a position held in this run.
    pub fn held(&self, stamp_s: f64, prev_s: f64) -> Dropped {
        let (reason, what) = if self.back {
            (DropReason::StampBackwards, "far before")
        } else {
            (DropReason::StampJumpAhead, "far after")
        };
        dropped(
            Input::Position,
            reason,
            format!(
                "stamp {stamp_s:.3} s is {what} the previous {prev_s:.3} s: held until {STAMP_CONFIRMATIONS} consecutive positions agree ({} so far)",
                self.count
            ),
        )
    }
}
