//! The shell: the two nodes' event loops (DDS in, node logic, DDS out),
//! their start (arguments, `--help`, console, configuration: [`cli`]) and
//! the closed-loop demo. Everything decided here is plumbing; the
//! decisions live in [`adaptive_los_logic`], the messages are converted in
//! [`convert`], the topics are listed in [`topics`].

pub mod cli;
pub mod convert;
pub mod demo;
mod fleet;
mod frame_names;
mod guidance_node;
mod input_log;
pub mod topics;
mod vessel_sim_node;

pub use cli::default_log_filter;
pub use guidance_node::{guidance_main, GUIDANCE_HELP};
pub use vessel_sim_node::{sim_main, SIM_HELP};

use std::sync::{Arc, Mutex, MutexGuard};

use thiserror::Error;

use adaptive_los_core::HullParams;
use adaptive_los_logic::NodeLogic;
use adaptive_los_params::{ParamError, ParamTable};
use adaptive_los_ros::watchdog::DdsHealth;
use adaptive_los_ros::{NodeBuilder, RosArgs, RosError, RosNode, USE_SIM_TIME};

/// Default node name of the guidance node.
pub const GUIDANCE_NODE_NAME: &str = "los_guidance";
/// Default node name of the sim node.
pub const SIM_NODE_NAME: &str = "vessel_sim";
/// Default namespace of both.
pub const NAMESPACE: &str = "/vessel";

/// Frame of published positions and vectors.
pub const FRAME_ID: &str = "ned";

/// Why a node could not start or stopped.
#[derive(Debug, Error)]
pub enum NodeError {
    /// A program argument the node does not know (exit code 2).
    #[error("{0}")]
    Usage(String),
    /// A parameter given at start-up that cannot be taken (exit code 2).
    #[error("invalid parameter: {name}: {source}")]
    Assign {
        /// The parameter.
        name: String,
        /// Why.
        #[source]
        source: ParamError,
    },
    /// Invalid configuration at start-up (exit code 2).
    #[error("invalid parameter: {0}")]
    Param(#[from] ParamError),
    /// The hull file `vessel_file` names (exit code 2).
    #[error("invalid parameter: vessel_file {path}: {source}")]
    VesselFile {
        /// The file.
        path: String,
        /// Why it cannot be used.
        #[source]
        source: HullFileError,
    },
    /// A built-in scenario that does not load (exit code 2).
    #[error("the built-in Otter scenario: {0}")]
    Scenario(#[source] adaptive_los_offline::SimError),
    /// The demo's monitor did not reach the end in its wall-time budget.
    #[error(
        "demo: {} after {waited_s:.0} s of wall time (simulated time reached {sim_t_s:.1} s); see the logs in {}",
        if *got_data { "too slow" } else { "no data from the guidance node" },
        log_dir.display()
    )]
    DemoTimeout {
        /// Whether any output of the guidance node arrived.
        got_data: bool,
        /// The budget, s of wall time.
        waited_s: f64,
        /// How far the simulation got, s.
        sim_t_s: f64,
        /// Where the nodes' logs are.
        log_dir: std::path::PathBuf,
    },
    /// ROS argument parsing.
    #[error(transparent)]
    Args(#[from] adaptive_los_ros::ArgsError),
    /// Middleware.
    #[error(transparent)]
    Ros(#[from] RosError),
    /// Runtime creation.
    #[error("cannot start the runtime: {0}")]
    Runtime(#[from] std::io::Error),
    /// A fleet member's task panicked (a bug; the other members ran on).
    #[error("{node} panicked: {what}")]
    Panicked {
        /// The member's fully qualified name.
        node: String,
        /// The panic's message.
        what: String,
    },
}

impl NodeError {
    /// Process exit code: 2 for usage and configuration errors, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            NodeError::Usage(_)
            | NodeError::Assign { .. }
            | NodeError::Param(_)
            | NodeError::VesselFile { .. }
            | NodeError::Scenario(_)
            | NodeError::Args(_) => 2,
            NodeError::Ros(RosError::Parameter { .. }) => 2,
            _ => 1,
        }
    }
}

/// A hull file that cannot be used.
#[derive(Debug, Error)]
pub enum HullFileError {
    /// It cannot be read.
    #[error(transparent)]
    Read(#[from] std::io::Error),
    /// It is not a valid hull.
    #[error(transparent)]
    Invalid(#[from] adaptive_los_offline::SimError),
}

/// The hull in a hull file (`msg_config/vessels/otter.yaml` is one).
///
/// # Errors
/// The file cannot be read, or is not a valid hull.
pub fn read_hull_file(path: impl AsRef<std::path::Path>) -> Result<HullParams, HullFileError> {
    Ok(adaptive_los_offline::hull_from_yaml(
        &std::fs::read_to_string(path)?,
    )?)
}

/// An error's text on one line (a YAML error's may span several).
pub fn one_line(e: &impl std::fmt::Display) -> String {
    e.to_string()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// Runs a node binary's main and ends the process with its exit code: 0,
/// or the error on one line of stderr and 2 (usage, configuration) or 1.
pub fn exit_with(binary: &str, result: Result<(), NodeError>) -> ! {
    match result {
        Ok(()) => std::process::exit(0),
        Err(e) => {
            eprintln!("{binary}: {}", one_line(&e));
            std::process::exit(e.exit_code());
        }
    }
}

pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panic while holding the lock is a bug elsewhere; the data is still
    // consistent (every mutation is a whole-value assignment).
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// What a node binary was asked to start, before any DDS: one node of its
/// own, or a fleet (`--fleet`), each with its arguments and checked
/// configuration.
struct Start<C> {
    members: Vec<(RosArgs, C)>,
    fleet: bool,
}

impl<C> Start<C> {
    /// Each member, named by its fully qualified name, as `member` makes
    /// it from its arguments, configuration and source of contexts (its
    /// own, or the fleet's shared one); whether it is a fleet.
    ///
    /// # Errors
    /// The first error of `member`.
    fn map<T, E>(
        self,
        mut member: impl FnMut(RosArgs, C, fleet::ContextSource) -> Result<T, E>,
    ) -> Result<(Vec<(String, T)>, bool), E> {
        let shared = self.fleet.then(|| {
            fleet::SharedContext::new(self.members.first().and_then(|(a, _)| a.enclave.clone()))
        });
        let members = self
            .members
            .into_iter()
            .map(|(args, config)| {
                let contexts = match &shared {
                    Some(shared) => shared.source(),
                    None => fleet::ContextSource::own(args.enclave.clone()),
                };
                let name = args.fully_qualified_name();
                member(args, config, contexts).map(|m| (name, m))
            })
            .collect::<Result<Vec<_>, E>>()?;
        Ok((members, self.fleet))
    }
}

/// The start of a node binary, before any DDS: the command line (`--help`
/// and `--version` end it here), the console with `--log-level`, and the
/// configuration `C` of each node from the defaults and every override,
/// checked as a whole (one bad member refuses the whole fleet, as nothing
/// has started yet). `None`: help or version was printed.
///
/// # Errors
/// Bad arguments, an unknown parameter value, or an invalid configuration.
fn prepare<C: ParamTable + std::fmt::Debug, I: IntoIterator<Item = String>>(
    argv: I,
    help: &cli::NodeHelp,
) -> Result<Option<Start<C>>, NodeError> {
    limit_malloc_arenas();
    let (members, fleet) = match cli::parse::<C, I>(argv, help, NAMESPACE)? {
        cli::Start::Printed => return Ok(None),
        cli::Start::Run(args) => (vec![args], false),
        cli::Start::Fleet(members) => (members, true),
    };
    let mut levels = cli::LogLevels::default();
    for args in &members {
        levels.merge(cli::log_levels(&args.log_level, &args.logger_name())?);
    }
    cli::init_logging(&levels);
    let members = members
        .into_iter()
        .map(|args| {
            let config = configuration::<C>(&args)?;
            Ok((args, config))
        })
        .collect::<Result<Vec<_>, NodeError>>()?;
    Ok(Some(Start { members, fleet }))
}

/// One node's configuration from the defaults and its overrides.
fn configuration<C: ParamTable + std::fmt::Debug>(args: &RosArgs) -> Result<C, NodeError> {
    let mut config = C::default();
    for (name, value) in args.effective_params() {
        if name == USE_SIM_TIME {
            // The node builder checks it too; here it stops the node before
            // any participant exists (whose threads would log as it ends).
            if value.as_bool().is_none() {
                let reason = format!("must be a bool, got {} {value}", value.type_name());
                return Err(NodeError::Assign {
                    name,
                    source: ParamError::Invalid(reason),
                });
            }
            continue;
        }
        match config.assign(&name, &value) {
            // The node builder warns about overrides of undeclared names.
            Err(ParamError::Unknown(_)) => {}
            r => r.map_err(|source| NodeError::Assign { name, source })?,
        }
    }
    config.validate()?;
    log::debug!("{}: configuration {config:?}", args.fully_qualified_name());
    Ok(config)
}

/// A node whose parameters are the table of `config`, with their
/// descriptors, served by `logic`: a set is checked on the combined
/// configuration and applied whole, or refused.
fn build_node<T: NodeLogic + Send + 'static>(
    args: RosArgs,
    config: &T::Config,
    logic: &Arc<Mutex<T>>,
    context: adaptive_los_ros::Context,
) -> Result<RosNode, RosError> {
    let mut builder = NodeBuilder::new(args).context(context);
    for spec in T::Config::specs() {
        builder = builder.declare_with(spec.name, spec.get(config), spec.descriptor());
    }
    let setter = logic.clone();
    builder
        .on_set(move |changes| {
            let r = lock(&setter).set_params(changes);
            if r.is_ok() {
                log::debug!("parameters set: {changes:?}");
            }
            r
        })
        .build()
}

/// A new life's node: the context (from `contexts`: from the environment
/// and `--enclave`, or the fleet's) and the node on it with its parameters
/// ([`build_node`]); `None` if a signal came first.
async fn node_of_life<T: NodeLogic + Send + 'static>(
    life: &DdsLife,
    config: &T::Config,
    logic: &Arc<Mutex<T>>,
    contexts: &fleet::ContextSource,
    signals: &mut adaptive_los_ros::ShutdownSignals,
) -> Result<Option<RosNode>, NodeError> {
    let Some(context) = contexts.next(signals).await? else {
        return Ok(None);
    };
    Ok(Some(build_node(life.args(), config, logic, context)?))
}

/// The lives of a node's DDS side, until one exits: `life` runs one, the
/// first on `config` and the command line, each later one on what the
/// node holds now (`config_of`: parameters as set at run time; the
/// lifecycle state and the node's own state never leave `logic`). A life
/// whose DDS side died (a RustDDS thread left its loop) is logged with
/// what was `kept`, told to the node (`on_died`), and followed by another.
pub(crate) async fn run_lives<N, C: Clone>(
    args: &RosArgs,
    config: C,
    logic: &Mutex<N>,
    kept: &str,
    config_of: impl Fn(&N) -> C,
    on_died: impl Fn(&mut N),
    mut life: impl AsyncFnMut(
        &DdsLife,
        &C,
        &mut adaptive_los_ros::shutdown::ShutdownSignals,
    ) -> Result<LifeEnd, NodeError>,
) -> Result<(), NodeError> {
    let mut signals = adaptive_los_ros::shutdown::ShutdownSignals::install()?;
    let mut this = DdsLife::First(args.clone());
    loop {
        let config_now = match this {
            DdsLife::First(_) => config.clone(),
            DdsLife::Rebuilt(_) => config_of(&lock(logic)),
        };
        match life(&this, &config_now, &mut signals).await? {
            LifeEnd::Exit => return Ok(()),
            LifeEnd::DdsDied(health) => {
                log::error!(
                    "DDS stopped ({health:?}: a RustDDS thread left its loop: a poll error or a panic); rebuilding the DDS side, {kept} kept"
                );
                on_died(&mut lock(logic));
                this = DdsLife::rebuilt(args);
            }
        }
    }
}

/// Which DDS side a life builds.
pub(crate) enum DdsLife {
    /// The start: autostart applies.
    First(RosArgs),
    /// After the DDS side died: the lifecycle state is restored, not
    /// re-entered (configure would forget the law state).
    Rebuilt(RosArgs),
}

/// How one life of the DDS side ended.
pub(crate) enum LifeEnd {
    /// A signal, or the lifecycle reached `finalized`.
    Exit,
    /// The watchdog found RustDDS's threads gone.
    DdsDied(DdsHealth),
}

impl DdsLife {
    /// The life after `args`' DDS side died: the node takes its parameters
    /// from its configuration as it is now, not from the command line
    /// (which would undo every set made at run time).
    pub(crate) fn rebuilt(args: &RosArgs) -> DdsLife {
        let mut again = args.clone();
        again.params.retain(|p| p.name == USE_SIM_TIME);
        DdsLife::Rebuilt(again)
    }

    /// The arguments this life builds its node from.
    pub(crate) fn args(&self) -> RosArgs {
        match self {
            DdsLife::First(a) | DdsLife::Rebuilt(a) => a.clone(),
        }
    }
}

/// How often the DDS threads are checked: a dead DDS side is noticed
/// within this (the requirement is 2 s).
pub(crate) const WATCHDOG_PERIOD: std::time::Duration = std::time::Duration::from_millis(500);

/// The node's time in seconds: wall time, or `/clock` time with
/// `use_sim_time` (zero until the first clock message, so input ages never
/// mix the two time bases).
fn now_s(node: &RosNode) -> f64 {
    adaptive_los_ros::msg::time_to_secs(&node.now_or_zero())
}

fn runtime() -> Result<tokio::runtime::Runtime, NodeError> {
    Ok(adaptive_los_ros::middleware::tokio_runtime()?)
}

/// Seconds between two WARNs of failed publishes on one topic.
const PUBLISH_LOG_PERIOD_S: f64 = 5.0;

/// One node's failed publishes since start, every topic (the guidance
/// diagnostics report them as `publish_failures`): counted, and WARNed at
/// most once per [`PUBLISH_LOG_PERIOD_S`] per topic with the number held
/// back, as the other repeated WARNs; publishing never stops the loop.
/// One per node (not per process), so a fleet member reports its own.
pub(crate) struct PublishTally {
    node: String,
    failures: std::sync::atomic::AtomicU64,
    start: std::time::Instant,
    limiter: Mutex<adaptive_los_logic::rate_limit::RateLimiter<&'static str>>,
}

impl PublishTally {
    /// The tally of node `node` (its fully qualified name, for the WARNs).
    pub(crate) fn new(node: String) -> Arc<PublishTally> {
        Arc::new(PublishTally {
            node,
            failures: std::sync::atomic::AtomicU64::new(0),
            start: std::time::Instant::now(),
            limiter: Mutex::new(adaptive_los_logic::rate_limit::RateLimiter::new(
                PUBLISH_LOG_PERIOD_S,
            )),
        })
    }

    /// Counts and (rate limited) WARNs a failed publish on `topic`.
    pub(crate) fn check<E: std::fmt::Display>(&self, topic: &'static str, r: Result<(), E>) {
        use adaptive_los_logic::rate_limit::Verdict;
        let Err(e) = r else { return };
        self.failures
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let verdict = lock(&self.limiter).check(topic, self.start.elapsed().as_secs_f64());
        if verdict != Verdict::Suppress {
            log::warn!(
                "{}: publish on {topic} failed: {e}{}",
                self.node,
                verdict.suffix()
            );
        }
    }

    /// Failed publishes so far.
    pub(crate) fn failures(&self) -> u64 {
        self.failures.load(std::sync::atomic::Ordering::Relaxed)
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
