//! What the guidance node tells its event loop besides references: why a
//! message produced none, and what it did on its own.

use super::inputs::{Dropped, Input};
use super::Activation;

/// Why a position message produced no references.
#[derive(Debug, Clone, PartialEq)]
pub enum NoStep {
    /// An input has never arrived.
    Waiting(Input),
    /// `use_sim_time` is on and no `/clock` has arrived (`None`), or it has
    /// not advanced for `for_s` of wall time and an input is older than
    /// `input_timeout_s` on the wall clock: nothing is steered.
    ClockStalled {
        /// Wall seconds since `/clock` last advanced, if it ever did.
        for_s: Option<f64>,
    },
    /// An input is older than `input_timeout_s`.
    Stale {
        /// Which input.
        input: Input,
        /// How old, s (negative: received before the node clock jumped
        /// back).
        age_s: f64,
    },
    /// The message was dropped; the reason says why. Counted.
    Rejected(Dropped),
    /// The law produced a non-finite output (a bug, never observed); the
    /// output is not published and the law is reset. Counted.
    Internal(String),
    /// The node is not active (lifecycle): inputs are checked and kept,
    /// no references are produced.
    Inactive(Activation),
}

/// Something the node did on its own that a human should hear about (the
/// event loop logs these to `/rosout`).
#[derive(Debug, Clone, PartialEq)]
pub enum NodeEvent {
    /// Position stamps went back by more than `input_timeout_s`: the source
    /// restarted, and so did guidance (observers and particle reset).
    SourceRestarted {
        /// Previous stamp, s.
        from_s: f64,
        /// New stamp, s.
        to_s: f64,
    },
    /// A gap longer than `reset_after_s` between stepped positions: the
    /// observers were re-initialised (the particle's clock ran on, the
    /// learned current was kept).
    ResumedAfterGap {
        /// Length of the gap, s.
        gap_s: f64,
    },
    /// The law produced a non-finite output and was reset.
    Internal(String),
    /// More than one writer publishes an input.
    SeveralSources {
        /// Which input.
        input: Input,
        /// How many writers within `input_timeout_s`.
        writers: usize,
    },
    /// The first step after an activation: the particle restarted abeam
    /// the vessel.
    Resumed {
        /// Arc length of the particle from the first waypoint, m.
        along_m: f64,
        /// Its segment (0 is the first).
        segment: usize,
    },
}

impl std::fmt::Display for NodeEvent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NodeEvent::SourceRestarted { from_s, to_s } => write!(
                f,
                "position stamp jumped back from {from_s:.3} s to {to_s:.3} s: source restarted, guidance restarts (observers reset)"
            ),
            NodeEvent::ResumedAfterGap { gap_s } => write!(
                f,
                "resumed after {gap_s:.3} s without a guidance step: observers re-initialised, current estimate kept"
            ),
            NodeEvent::Internal(what) => write!(f, "internal error: {what}; guidance reset"),
            NodeEvent::Resumed { along_m, segment } => write!(
                f,
                "activated: particle restarts abeam the vessel, {along_m:.1} m along the path (segment {segment}); learned state kept"
            ),
            NodeEvent::SeveralSources { input, writers } => write!(
                f,
                "{writers} publishers on {input}: two sources (two sims, a stale navigation stack still running, a bag beside the live feed?); guidance follows every sample, whoever sent it"
            ),
        }
    }
}
