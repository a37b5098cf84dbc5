//! ROS 2 plumbing on top of `ros2-client` (pure Rust: RustDDS, or Zenoh
//! with the `zenoh` feature; [`middleware`]): command-line arguments,
//! parameters, the context from the environment,
//! QoS profiles, message types, a sim-time clock and node helpers. It
//! knows no node logic.
//!
//! A layer of the workspace; the map of all of them is the repository's
//! `docs/ARCHITECTURE.md`.
//!
//! Typical node start-up:
//!
//! ```no_run
//! # async fn demo() -> Result<(), adaptive_los_ros::RosError> {
//! use adaptive_los_ros::{msg, qos, NodeBuilder, RosArgs};
//!
//! let args = RosArgs::from_env("guidance", "/")?; // parses --ros-args …
//! // args.rest: the program's own arguments, for clap.
//! let mut node = NodeBuilder::new(args).declare("lookahead", 5.0).build()?;
//! let sub = node.create_subscription::<msg::PoseStamped>("pose", qos::subscription())?;
//! let publ = node.create_publisher::<msg::Float64>("~/cross_track_error", qos::publisher())?;
//! node.spawn_background_tokio()?; // spinner: parameter services, discovery, /clock
//! adaptive_los_ros::run_until_shutdown(async move {
//!     // ... read `sub.async_stream()`, publish with `publ.publish(...)` ...
//! }).await?;
//! # drop((sub, publ)); Ok(()) }
//! ```
//!
//! Facts worth knowing about `ros2-client` 0.12 / RustDDS 0.15:
//!
//! * Give it absolute topic names: relative ones in the root namespace
//!   become the malformed DDS name `rt//x`. [`RosNode`] resolves names first.
//! * Its default subscription QoS is best-effort depth 1; see [`qos`].
//! * Its sim time listens to `/clock` as `builtin_interfaces/Time`, which
//!   matches no real ROS publisher; [`clock`] subscribes `rosgraph_msgs/Clock`.
//! * It does not parse `--ros-args`; [`args`] does.

// No panics on input or config paths: `?` and typed errors instead (tests
// may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod args;
pub mod builder;
pub mod clock;
pub mod context;
pub mod endpoints;
pub mod error;
pub mod lifecycle;
pub mod log_targets;
pub mod middleware;
pub mod msg;
pub mod names;
pub mod node;
pub mod param;
pub mod param_server;
pub mod params_file;
pub mod qos;
pub mod security;
pub mod shutdown;
pub mod type_description;
pub mod watchdog;
#[cfg(feature = "zenoh")]
pub mod zenoh_session;

pub use adaptive_los_params::ParamError;
pub use args::{ArgsError, ParamOverride, ParamSource, Remap, RosArgs};
pub use builder::{NodeBuilder, ParamCheck};
pub use clock::{ClockMode, NodeClock, SimClock};
pub use context::{
    context_from_env, create_context, create_context_secured, ContextConfig, ContextError,
    DiscoveryRange,
};
pub use endpoints::publish_together;
pub use error::RosError;
pub use middleware::{
    BackendError, Context, LogLevel, MessageInfo, Publisher, ReadError, Rmw, Server, Subscription,
};
pub use msg::RosMessage;
pub use node::RosNode;
pub use param::{ParamValue, ParamValueError};
pub use param_server::USE_SIM_TIME;
pub use param_server::{ParamCallback, ParamStore, Parameters, SetBy};
pub use params_file::{ParamsFile, ParamsFileError};
pub use shutdown::{
    run_until_shutdown, wait_for_shutdown_signal, Finished, ShutdownSignal, ShutdownSignals,
};

/// `ros2-client`, re-exported so users get the same version.
pub use ros2_client;
