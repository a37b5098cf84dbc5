//! The offline simulator: scenarios, the closed loop of law and vessel, and
//! the summary of a run. Above the core crate, below the studies, the
//! report files and the node logic; no I/O but the scenario files the
//! build embeds.
//!
//! A layer of the workspace; the map of all of them is the repository's
//! `docs/ARCHITECTURE.md`.

// No panics on input or config paths: `?` and typed errors instead (tests
// may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

mod run;
mod scenario;
mod summary;

/// The core's (re-exported: the summaries and studies use them).
pub use adaptive_los_core::closed_loop::{absolute_sideslip_rad, analytic_steady_state};
pub use run::{run, run_law_with, run_with, Sample};
pub use scenario::{
    hull_from_yaml, CurrentSpec, Scenario, StartPose, VesselKind, OTTER_HULL_YAML,
    OTTER_SCENARIO_YAML, SECTION_VI_YAML,
};
pub use summary::{ConvergenceTimes, Feasibility, FinalValues, SinceTime, Summary, SummaryBuilder};

use adaptive_los_core::{GuidanceError, HullError};

/// What a simulation can refuse.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum SimError {
    /// The scenario is malformed or inconsistent.
    #[error("invalid scenario: {0}")]
    InvalidScenario(String),
    /// The law refused its parameters, its path or a step.
    #[error(transparent)]
    Guidance(#[from] GuidanceError),
    /// A hull file that is not valid YAML or has unknown or missing fields.
    #[error("invalid hull file: {0}")]
    InvalidHull(String),
    /// A hull or hull autopilot out of range.
    #[error(transparent)]
    Hull(#[from] HullError),
}
