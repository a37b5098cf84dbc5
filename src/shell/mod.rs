//! The shell: the two nodes' event loops (DDS in, node logic, DDS out) and
//! the closed-loop demo. Everything decided here is plumbing; the decisions
//! live in [`crate::node`], the messages are converted in [`convert`].

pub mod convert;
pub mod demo;
mod guidance;
mod vessel_sim;

pub use guidance::guidance_main;
pub use vessel_sim::sim_main;

use std::sync::{Arc, Mutex, MutexGuard};

use thiserror::Error;

use crate::node::guidance::GuidanceNode;
use crate::node::vessel_sim::SimNode;
use crate::param::{ParamError, ParamValue};
use crate::ros::{NodeBuilder, RosArgs, RosError, RosNode, USE_SIM_TIME};

/// Default node name of the guidance node.
pub const GUIDANCE_NODE_NAME: &str = "los_guidance";
/// Default node name of the sim node.
pub const SIM_NODE_NAME: &str = "vessel_sim";
/// Default namespace of both.
pub const NAMESPACE: &str = "/vessel";
/// Default `RUST_LOG` filter of the nodes: our events at INFO, the
/// middleware's only when something is wrong.
pub const DEFAULT_LOG_FILTER: &str = "info,rustdds=error,ros2_client=warn";

/// Frame of published positions and vectors.
pub const FRAME_ID: &str = "ned";

/// Why a node could not start or stopped.
#[derive(Debug, Error)]
pub enum NodeError {
    /// Invalid parameter at start-up (exit code 2).
    #[error("invalid parameter: {0}")]
    Config(String),
    /// Invalid parameter value at start-up (exit code 2).
    #[error("invalid parameter: {0}")]
    Param(#[from] ParamError),
    /// ROS argument parsing.
    #[error(transparent)]
    Args(#[from] crate::ros::ArgsError),
    /// Middleware.
    #[error(transparent)]
    Ros(#[from] RosError),
    /// Runtime creation.
    #[error("cannot start the runtime: {0}")]
    Runtime(#[from] std::io::Error),
}

impl NodeError {
    /// Process exit code: 2 for configuration errors, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            NodeError::Config(_) | NodeError::Param(_) | NodeError::Args(_) => 2,
            NodeError::Ros(RosError::Parameter { .. }) => 2,
            _ => 1,
        }
    }
}

pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panic while holding the lock is a bug elsewhere; the data is still
    // consistent (every mutation is a whole-value assignment).
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Start-up overrides applied together, then checked once.
fn apply_overrides(
    args: &RosArgs,
    mut assign: impl FnMut(&str, &ParamValue) -> Result<(), ParamError>,
) -> Result<(), NodeError> {
    for (name, value) in args.effective_params() {
        if name == USE_SIM_TIME {
            continue;
        }
        match assign(&name, &value) {
            // The node builder warns about overrides of undeclared names.
            Err(ParamError::Unknown(_)) => {}
            r => r.map_err(|e| NodeError::Config(format!("{name}: {e}")))?,
        }
    }
    Ok(())
}

/// What the parameter services need from a node's logic.
trait ParamTarget: Send + 'static {
    /// Would this value be accepted? `Err` is the reason sent back.
    fn check(&self, name: &str, value: &ParamValue) -> Result<(), ParamError>;
    /// Takes the value (already checked).
    fn apply(&mut self, name: &str, value: &ParamValue) -> Result<(), ParamError>;
}

impl ParamTarget for GuidanceNode {
    fn check(&self, name: &str, value: &ParamValue) -> Result<(), ParamError> {
        self.config().with(name, value).map(|_| ())
    }
    fn apply(&mut self, name: &str, value: &ParamValue) -> Result<(), ParamError> {
        self.set_param(name, value)
    }
}

impl ParamTarget for SimNode {
    fn check(&self, name: &str, value: &ParamValue) -> Result<(), ParamError> {
        self.config().with(name, value).map(|_| ())
    }
    fn apply(&mut self, name: &str, value: &ParamValue) -> Result<(), ParamError> {
        self.set_param(name, value)
    }
}

/// A node whose declared parameters are served by `core`: remote sets are
/// checked against the whole configuration, then applied.
fn build_node<T: ParamTarget>(
    args: RosArgs,
    declarations: Vec<(&'static str, ParamValue)>,
    core: &Arc<Mutex<T>>,
) -> Result<RosNode, RosError> {
    let mut builder = NodeBuilder::new(args);
    for (name, value) in declarations {
        builder = builder.declare(name, value);
    }
    let (checker, setter) = (core.clone(), core.clone());
    builder
        .validator(move |n, v| lock(&checker).check(n, v))
        .on_set(move |n, v| {
            let r = lock(&setter).apply(n, v);
            if r.is_ok() {
                log::debug!("parameter {n} = {v}");
            }
            r
        })
        .build()
}

/// The node's time in seconds: wall time, or `/clock` time with
/// `use_sim_time` (zero until the first clock message, so input ages never
/// mix the two time bases).
fn now_s(node: &RosNode) -> f64 {
    crate::ros::msg::time_to_secs(&node.now_or_zero())
}

fn runtime() -> Result<tokio::runtime::Runtime, NodeError> {
    Ok(tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?)
}

/// Logs a publish failure; publishing never stops the loop.
fn published<E: std::fmt::Display>(topic: &str, r: Result<(), E>) {
    if let Err(e) = r {
        log::warn!("publish on {topic} failed: {e}");
    }
}

/// glibc malloc arenas a node process uses at most, unless the
/// environment sets `MALLOC_ARENA_MAX`.
///
/// glibc gives every thread that allocates its own arena (the tokio
/// thread, RustDDS's event loop and discovery threads), each holding freed
/// memory of its own: 4 MiB of a node's 15 MiB resident. One arena serves a
/// node's few allocations per message with no measurable contention (see
/// BENCHMARKS.md, "Footprint").
pub const MALLOC_ARENAS: i32 = 1;

/// Applies [`MALLOC_ARENAS`] to arenas created from now on (so call it
/// before threads start). A no-op off glibc. The node mains call it.
pub fn limit_malloc_arenas() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    if std::env::var_os("MALLOC_ARENA_MAX").is_none() {
        // SAFETY: mallopt sets a malloc tunable under glibc's own lock; no
        // memory is passed, and M_ARENA_MAX takes any positive value.
        let ok = unsafe { libc::mallopt(libc::M_ARENA_MAX, MALLOC_ARENAS) };
        if ok != 1 {
            log::debug!("mallopt(M_ARENA_MAX, {MALLOC_ARENAS}) refused");
        }
    }
}
