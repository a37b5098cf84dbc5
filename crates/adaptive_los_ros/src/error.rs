//! The error type of the ROS plumbing.

use super::args::ArgsError;
use super::context::ContextError;
use super::middleware::BackendError;
use super::names::NameError;

/// Anything that can go wrong setting up or running ROS plumbing.
#[derive(Debug, thiserror::Error)]
pub enum RosError {
    /// Bad command-line arguments or parameter file.
    #[error(transparent)]
    Args(#[from] ArgsError),
    /// Bad environment or DDS participant failure.
    #[error(transparent)]
    Context(#[from] ContextError),
    /// Invalid topic, node or namespace name.
    #[error(transparent)]
    Name(#[from] NameError),
    /// `ros2-client` could not create an entity.
    #[error("cannot create {what}: {source}")]
    Create {
        /// What was being created (e.g. "publisher on /x").
        what: String,
        /// The error.
        #[source]
        source: ros2_client::CreateError,
    },
    /// `ros2-client` refused to create the node.
    #[error("cannot create node {node}: {source}")]
    Node {
        /// Fully qualified node name.
        node: String,
        /// The middleware's error.
        #[source]
        source: BackendError,
    },
    /// An entity was asked of a node on another middleware than its
    /// context's (a bug of the caller).
    #[error("{what}: the node and the context are of different middlewares")]
    MixedBackends {
        /// What was being created.
        what: String,
    },
    /// A type's REP-2016 hash was refused by ros2-client's Zenoh backend
    /// (a bug of its description).
    #[error("type hash of {type_name}: {reason}")]
    TypeHash {
        /// DDS type name.
        type_name: String,
        /// Why.
        reason: String,
    },
    /// A parameter value is unacceptable (wrong type, rejected by the
    /// validator, missing).
    #[error("parameter {name:?}: {reason}")]
    Parameter {
        /// Parameter name.
        name: String,
        /// Why.
        reason: String,
    },
    /// Background tasks need a tokio runtime and none is running.
    #[error("no tokio runtime is running (call from within a runtime, or use the thread variant)")]
    NoRuntime,
    /// Background tasks were already started for this node.
    #[error("background tasks (spinner) already started for node {0}")]
    AlreadyStarted(String),
    /// An OS-level failure (thread spawn, signal handler).
    #[error("{what}: {source}")]
    Io {
        /// What failed.
        what: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
}
