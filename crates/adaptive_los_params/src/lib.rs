//! Parameters as the nodes see them, without any middleware: the value
//! type ([`ParamValue`], `rcl_interfaces/msg/ParameterValue`), the table
//! that describes a node's parameters ([`ParamTable`], [`ParamSpec`]) and
//! the error of a parameter that cannot be taken ([`ParamError`]). Both the
//! node logic and the ROS plumbing use this crate; it uses neither.
//!
//! A layer of the workspace; the map of all of them is the repository's
//! `docs/ARCHITECTURE.md`.

// No panics on input or config paths: `?` and typed errors instead (tests
// may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

mod spec;
mod value;

pub use spec::{
    render_help, render_params_file, render_params_file_of, wrap_text, Descriptor, ParamSpec,
    ParamTable, Range, Slot, USE_SIM_TIME_DESCRIPTION,
};
pub use value::{ParamValue, ParamValueError};

/// Why a parameter (at start-up, from a file, or set at run time) is not
/// taken. The message is sent back to the client that set it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// No parameter of this name.
    #[error("parameter '{0}' cannot be set because it was not declared")]
    Unknown(String),
    /// The value has the wrong type; `expected` says what it must be.
    #[error("{name} must be {expected}")]
    WrongType {
        /// Parameter name.
        name: String,
        /// What it must be, e.g. "a double, got string".
        expected: String,
    },
    /// The value (or the configuration with it) is invalid; the reason
    /// names the rule.
    #[error("{0}")]
    Invalid(String),
    /// The law's parameters refused it (the core's error, kept whole).
    #[error(transparent)]
    Law(#[from] adaptive_los_core::GuidanceError),
}

impl ParamError {
    /// A [`ParamError::WrongType`] for `name`.
    pub fn wrong_type(name: &str, expected: impl Into<String>) -> Self {
        ParamError::WrongType {
            name: name.to_string(),
            expected: expected.into(),
        }
    }

    /// A double parameter was given another type.
    pub fn not_a_double(name: &str, got: &ParamValue) -> Self {
        Self::wrong_type(name, format!("a double, got {}", got.type_name()))
    }
}

impl From<&str> for ParamError {
    fn from(reason: &str) -> Self {
        ParamError::Invalid(reason.to_string())
    }
}

impl From<String> for ParamError {
    fn from(reason: String) -> Self {
        ParamError::Invalid(reason)
    }
}
