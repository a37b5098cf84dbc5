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

/// What a node's parameter services need from its logic: the
/// configuration's parameter table, and a batch of changes taken whole or
/// refused.
pub trait NodeLogic {
    /// The configuration and its parameter table.
    type Config: adaptive_los_params::ParamTable;
    /// Takes a batch of changes whole or refuses it.
    ///
    /// # Errors
    /// The first change that cannot be taken, or the combined
    /// configuration's rule it breaks; nothing is applied then.
    fn set_params(
        &mut self,
        changes: &[(String, adaptive_los_params::ParamValue)],
    ) -> Result<(), adaptive_los_params::ParamError>;
}
