//! What the guidance node tells its event loop besides references: why a
//! message produced none, and what it did on its own.

use adaptive_los_core::EstimateStatus;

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
    /// No path has been given: no mission, no references.
    NoPath,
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
    /// `virtual_speed_m_s` is above `u_rd_max_m_s`: the hull cannot keep
    /// up with the particle, which will wait for it.
    ParticleFasterThanHull {
        /// Ut, m/s.
        virtual_speed_m_s: f64,
        /// The hull's top speed as configured, m/s.
        u_rd_max_m_s: f64,
    },
    /// The vessel has made less than u_rd for `follow_window_s`: the
    /// particle now moves at the speed the hull makes.
    HullSlow {
        /// u_rd asked, m/s.
        asked_m_s: f64,
        /// ur measured, m/s.
        makes_m_s: f64,
        /// The particle's speed now, m/s.
        particle_m_s: f64,
    },
    /// `end_of_path: stop` and the vessel passed the last waypoint.
    RouteComplete,
    /// The current estimate became converged, held or invalid.
    Estimate {
        /// Its status now.
        status: EstimateStatus,
        /// Its uncertainty, m/s.
        uncertainty_m_s: f64,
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
                "{writers} publishers on {input}: two sources (two sims, a stale navigation stack still running, a bag beside the live feed?); guidance follows the one in use and drops the other's samples, and the current estimate is held while both speak"
            ),
            NodeEvent::ParticleFasterThanHull {
                virtual_speed_m_s,
                u_rd_max_m_s,
            } => write!(
                f,
                "virtual_speed_m_s = {virtual_speed_m_s} m/s is above the hull's u_rd_max_m_s = {u_rd_max_m_s} m/s: the particle will wait for the vessel"
            ),
            NodeEvent::HullSlow {
                asked_m_s,
                makes_m_s,
                particle_m_s,
            } => write!(
                f,
                "the hull does not make the surge asked (u_rd {asked_m_s:.2} m/s, ur {makes_m_s:.2} m/s): the particle waits for it, now at {particle_m_s:.2} m/s"
            ),
            NodeEvent::RouteComplete => write!(
                f,
                "route complete: the vessel passed the last waypoint; surge_ref 0, current estimate held"
            ),
            NodeEvent::Estimate {
                status,
                uncertainty_m_s,
            } => write!(
                f,
                "current estimate {}: uncertainty {uncertainty_m_s:.3} m/s",
                status.name()
            ),
        }
    }
}
