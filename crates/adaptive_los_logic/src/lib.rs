//! The nodes' logic, kept free of DDS so it can be tested directly:
//! parameter tables, input checks, stale-input handling, diagnostics, the
//! simulated vessel and its sensor faults. Times come in as arguments; the
//! product's shell (`adaptive_los::shell`) converts messages and runs the
//! event loops.
//!
//! A layer of the workspace; the map of all of them is the repository's
//! `docs/ARCHITECTURE.md`.

// No panics on input or config paths: `?` and typed errors instead (tests
// may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod frames;
pub mod geodesy;
pub mod guidance;
pub mod rate_limit;
pub mod vessel_sim;

/// Level of a diagnostic report, as `diagnostic_msgs/DiagnosticStatus`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    /// Everything nominal.
    Ok = 0,
    /// Working, with something to look at.
    Warn = 1,
    /// Not producing references.
    Error = 2,
    /// Inputs missing or too old.
    Stale = 3,
}

/// A diagnostic report: level, one human line, and every internal value.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Overall level.
    pub level: Level,
    /// One line for a human.
    pub message: String,
    /// Key/value pairs.
    pub values: Vec<(String, String)>,
    /// Nothing is wrong but inputs that never arrived yet: the normal
    /// state of a node that starts before its sensors (logged at INFO,
    /// not as a warning).
    pub only_waiting: bool,
}
