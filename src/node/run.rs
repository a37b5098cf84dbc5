//! The two nodes' event loops: DDS in, core logic, DDS out. Everything
//! decided here is plumbing; the decisions live in [`super::guidance`] and
//! [`super::sim`].

use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use futures::StreamExt;
use thiserror::Error;

use crate::guidance::GuidanceOutput;
use crate::ros::msg::{
    time_from_secs, time_to_secs, Clock, DiagnosticArray, DiagnosticStatus, Float64, Header,
    KeyValue, Path as PathMsg, Point, PointStamped, Time, Twist, TwistStamped, Vector3,
    Vector3Stamped,
};
use crate::ros::{
    qos, shutdown, NodeBuilder, ParamValue, RosArgs, RosError, RosNode, USE_SIM_TIME,
};
use ros2_client::ros2::LogLevel;
use ros2_client::{Publisher, Subscription};

use super::faults::DelayLine;
use super::guidance::{DropReason, GuidanceConfig, GuidanceNode, NoStep, NodeEvent};
use super::rate_limit::{RateLimiter, Verdict};
use super::sim::{SimConfig, SimNode, SimOutput};
use super::{Level, Report};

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
            NodeError::Config(_) | NodeError::Args(_) => 2,
            NodeError::Ros(RosError::Parameter { .. }) => 2,
            _ => 1,
        }
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panic while holding the lock is a bug elsewhere; the data is still
    // consistent (every mutation is a whole-value assignment).
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Start-up overrides applied together, then checked once.
fn apply_overrides(
    args: &RosArgs,
    mut assign: impl FnMut(&str, &ParamValue) -> Result<(), String>,
) -> Result<(), NodeError> {
    for (name, value) in args.effective_params() {
        if name == USE_SIM_TIME {
            continue;
        }
        match assign(&name, &value) {
            // The node builder warns about overrides of undeclared names.
            Err(e) if e.starts_with("unknown parameter") => {}
            r => r.map_err(|e| NodeError::Config(format!("{name}: {e}")))?,
        }
    }
    Ok(())
}

/// What the parameter services need from a node's logic.
trait ParamTarget: Send + 'static {
    /// Would this value be accepted? `Err` is the reason sent back.
    fn check(&self, name: &str, value: &ParamValue) -> Result<(), String>;
    /// Takes the value (already checked).
    fn apply(&mut self, name: &str, value: &ParamValue) -> Result<(), String>;
}

impl ParamTarget for GuidanceNode {
    fn check(&self, name: &str, value: &ParamValue) -> Result<(), String> {
        self.config().with(name, value).map(|_| ())
    }
    fn apply(&mut self, name: &str, value: &ParamValue) -> Result<(), String> {
        self.set_param(name, value)
    }
}

impl ParamTarget for SimNode {
    fn check(&self, name: &str, value: &ParamValue) -> Result<(), String> {
        self.config().with(name, value).map(|_| ())
    }
    fn apply(&mut self, name: &str, value: &ParamValue) -> Result<(), String> {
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
    time_to_secs(&node.now_or_zero())
}

fn diagnostic_array(name: &str, report: &Report, stamp: Time) -> DiagnosticArray {
    DiagnosticArray {
        header: Header::new(stamp, ""),
        status: vec![DiagnosticStatus {
            level: report.level as u8,
            name: name.to_string(),
            message: report.message.clone(),
            hardware_id: String::new(),
            values: report
                .values
                .iter()
                .map(|(k, v)| KeyValue::new(k.clone(), v))
                .collect(),
        }],
    }
}

fn runtime() -> Result<tokio::runtime::Runtime, NodeError> {
    Ok(tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?)
}

/// Logs a publish failure once per call site kind; publishing never stops the loop.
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

/// Runs the guidance node until SIGINT/SIGTERM.
///
/// # Errors
/// Invalid arguments or parameters, or the middleware failing to start.
pub fn guidance_main<I: IntoIterator<Item = String>>(argv: I) -> Result<(), NodeError> {
    limit_malloc_arenas();
    let args = RosArgs::parse(argv, GUIDANCE_NODE_NAME, NAMESPACE)?;
    let mut config = GuidanceConfig::default();
    apply_overrides(&args, |n, v| config.assign(n, v))?;
    config.validate().map_err(NodeError::Config)?;
    let core = Arc::new(Mutex::new(
        GuidanceNode::new(config.clone()).map_err(|e| NodeError::Config(e.to_string()))?,
    ));
    runtime()?.block_on(run_guidance(args, config, core))
}

async fn run_guidance(
    args: RosArgs,
    config: GuidanceConfig,
    core: Arc<Mutex<GuidanceNode>>,
) -> Result<(), NodeError> {
    let signals = shutdown::ShutdownSignals::install()?;
    let mut node = build_node(args, config.declarations(), &core)?;

    let io = GuidanceIo::new(&mut node)?;
    let spinner = node.spawn_background_tokio()?;
    log::info!(
        "{} up: adaptive LOS, waypoints {:?}",
        node.fully_qualified_name(),
        config.waypoints_ne
    );
    let result = guidance_loop(&mut node, &core, io, signals).await;
    // Publishers and subscriptions are gone now; stop the spinner, then the
    // participant, so nothing is torn down under a running event loop.
    node.shutdown(spinner).await;
    result
}

/// Publishers and subscriptions of the guidance node.
struct GuidanceIo {
    position: Subscription<PointStamped>,
    heading: Subscription<Float64>,
    velocity: Subscription<TwistStamped>,
    path: Subscription<PathMsg>,
    heading_ref: Publisher<Float64>,
    surge_ref: Publisher<Float64>,
    current_speed: Publisher<Float64>,
    current_direction: Publisher<Float64>,
    current_velocity: Publisher<Vector3Stamped>,
    tracking_error: Publisher<Vector3Stamped>,
    diagnostics: Publisher<DiagnosticArray>,
}

impl GuidanceIo {
    fn new(node: &mut RosNode) -> Result<Self, RosError> {
        let sub = qos::subscription();
        let reliable = qos::publisher();
        let latched = qos::latched_publisher();
        Ok(Self {
            position: node.create_subscription("nav/position", sub.clone())?,
            heading: node.create_subscription("nav/heading", sub.clone())?,
            velocity: node.create_subscription("nav/relative_velocity", sub.clone())?,
            path: node.create_subscription("guidance/path", sub)?,
            heading_ref: node.create_publisher("guidance/heading_ref", reliable.clone())?,
            surge_ref: node.create_publisher("guidance/surge_ref", reliable.clone())?,
            current_speed: node.create_publisher("guidance/current/speed", latched.clone())?,
            current_direction: node
                .create_publisher("guidance/current/direction", latched.clone())?,
            current_velocity: node.create_publisher("guidance/current/velocity", latched)?,
            tracking_error: node.create_publisher("guidance/tracking_error", reliable.clone())?,
            diagnostics: node.create_publisher("/diagnostics", reliable)?,
        })
    }

    fn publish(&self, out: &GuidanceOutput, stamp: Time) {
        let header = Header::new(stamp, FRAME_ID);
        let planar = |x: f64, y: f64| Vector3 { x, y, z: 0.0 };
        published(
            "heading_ref",
            self.heading_ref.publish(Float64 {
                data: out.psi_d_rad,
            }),
        );
        published(
            "surge_ref",
            self.surge_ref.publish(Float64 { data: out.u_rd_m_s }),
        );
        if let Some(c) = &out.current {
            published(
                "current/speed",
                self.current_speed.publish(Float64 { data: c.speed_m_s }),
            );
            published(
                "current/direction",
                self.current_direction.publish(Float64 {
                    data: c.direction_rad,
                }),
            );
            published(
                "current/velocity",
                self.current_velocity.publish(Vector3Stamped {
                    header: header.clone(),
                    vector: planar(c.velocity_ned_m_s.x, c.velocity_ned_m_s.y),
                }),
            );
        }
        published(
            "tracking_error",
            self.tracking_error.publish(Vector3Stamped {
                header,
                vector: planar(out.errors.xe_m, out.errors.ye_m),
            }),
        );
    }
}

/// Seconds between two `/rosout` lines of one kind of dropped message.
pub const DROP_LOG_PERIOD_S: f64 = 5.0;

/// What a `/rosout` line of the guidance node is about, for rate limiting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum LogKey {
    Dropped(&'static str, DropReason),
    Event(u8),
}

fn event_key(e: &NodeEvent) -> LogKey {
    LogKey::Event(match e {
        NodeEvent::SourceRestarted { .. } => 0,
        NodeEvent::ResumedAfterGap { .. } => 1,
        NodeEvent::Internal(_) => 2,
    })
}

fn ros_level(level: Level) -> LogLevel {
    match level {
        Level::Ok => LogLevel::Info,
        Level::Warn | Level::Stale => LogLevel::Warn,
        Level::Error => LogLevel::Error,
    }
}

/// Logs what one input message did: a rate-limited warning for a dropped
/// message, and the node's own events (restart, gap, internal error).
fn log_input<T>(
    node: &RosNode,
    limiter: &mut RateLimiter<LogKey>,
    wall_s: f64,
    result: &Result<T, NoStep>,
    events: Vec<NodeEvent>,
) {
    if let Err(NoStep::Rejected(d)) = result {
        let v = limiter.check(LogKey::Dropped(d.input, d.reason), wall_s);
        if v != Verdict::Suppress {
            node.log(LogLevel::Warn, &format!("{d}{}", v.suffix()));
        }
    }
    for e in events {
        let level = match e {
            NodeEvent::Internal(_) => LogLevel::Error,
            _ => LogLevel::Warn,
        };
        let v = limiter.check(event_key(&e), wall_s);
        if v != Verdict::Suppress {
            node.log(level, &format!("{e}{}", v.suffix()));
        }
    }
}

async fn guidance_loop(
    node: &mut RosNode,
    core: &Mutex<GuidanceNode>,
    io: GuidanceIo,
    mut signals: shutdown::ShutdownSignals,
) -> Result<(), NodeError> {
    let diag_name = format!("{}: adaptive LOS guidance", node.fully_qualified_name());
    let mut position_stream = Box::pin(io.position.async_stream());
    let mut heading_stream = Box::pin(io.heading.async_stream());
    let mut velocity_stream = Box::pin(io.velocity.async_stream());
    let mut path_stream = Box::pin(io.path.async_stream());
    let mut diag_timer = tokio::time::interval(Duration::from_secs(1));
    let mut last_level = Level::Ok;
    // Rate limits run on the wall clock: they protect the log, whatever
    // the time scale of the node clock.
    let started = std::time::Instant::now();
    let wall_s = || started.elapsed().as_secs_f64();
    let mut limiter = RateLimiter::new(DROP_LOG_PERIOD_S);
    loop {
        tokio::select! {
            sig = signals.recv() => {
                log::info!("{sig:?}: shutting down");
                return Ok(());
            }
            Some(msg) = position_stream.next() => {
                let Ok((msg, _)) = msg else { continue };
                let now = now_s(node);
                let (result, events) = {
                    let mut g = lock(core);
                    let r = g.on_position_msg(&msg, now);
                    (r, g.take_events())
                };
                if let Ok(out) = &result {
                    io.publish(out, msg.header.stamp);
                } else if let Err(n @ (NoStep::Waiting(_) | NoStep::Stale { .. })) = &result {
                    log::debug!("no step: {n:?}");
                }
                log_input(node, &mut limiter, wall_s(), &result, events);
            }
            Some(msg) = heading_stream.next() => {
                let Ok((msg, _)) = msg else { continue };
                let now = now_s(node);
                let result = lock(core).on_heading_msg(&msg, now);
                log_input(node, &mut limiter, wall_s(), &result, Vec::new());
            }
            Some(msg) = velocity_stream.next() => {
                let Ok((msg, _)) = msg else { continue };
                let now = now_s(node);
                let result = lock(core).on_velocity_msg(&msg, now);
                log_input(node, &mut limiter, wall_s(), &result, Vec::new());
            }
            Some(msg) = path_stream.next() => {
                let Ok((msg, _)) = msg else { continue };
                let flat = super::guidance::path_msg_to_flat(&msg);
                // Through the parameter, so that `waypoints` always shows the path in force.
                match node.set_param(super::guidance::WAYPOINTS, ParamValue::DoubleArray(flat)) {
                    Ok(()) => node.log(LogLevel::Info, &format!("new path with {} waypoints: the particle restarts at the first", msg.poses.len())),
                    Err(e) => node.log(LogLevel::Warn, &format!("rejected path: {e}; keeping the old one")),
                }
            }
            _ = diag_timer.tick() => {
                if let Err(e) = node.follow_clock_if_needed() {
                    node.log(LogLevel::Error, &format!("use_sim_time: cannot follow /clock: {e}"));
                }
                let now = now_s(node);
                let report = lock(core).report(now);
                if report.level != last_level {
                    node.log(ros_level(report.level), &format!("status {:?}: {}", report.level, report.message));
                    last_level = report.level;
                }
                for (key, n) in limiter.flush(wall_s()) {
                    if let LogKey::Dropped(input, reason) = key {
                        node.log(LogLevel::Warn, &format!("dropped {n} more {input} messages ({}) in the last {DROP_LOG_PERIOD_S} s", reason.key()));
                    }
                }
                published("/diagnostics", io.diagnostics.publish(diagnostic_array(&diag_name, &report, node.now_or_zero())));
            }
        }
    }
}

/// Runs the simulated-vessel node until SIGINT/SIGTERM.
///
/// # Errors
/// Invalid arguments or parameters, or the middleware failing to start.
pub fn sim_main<I: IntoIterator<Item = String>>(argv: I) -> Result<(), NodeError> {
    limit_malloc_arenas();
    let args = RosArgs::parse(argv, SIM_NODE_NAME, NAMESPACE)?;
    let mut config = SimConfig::default();
    apply_overrides(&args, |n, v| config.assign(n, v))?;
    config.validate().map_err(NodeError::Config)?;
    let core = Arc::new(Mutex::new(
        SimNode::new(config.clone()).map_err(NodeError::Config)?,
    ));
    runtime()?.block_on(run_sim(args, config, core))
}

async fn run_sim(
    args: RosArgs,
    config: SimConfig,
    core: Arc<Mutex<SimNode>>,
) -> Result<(), NodeError> {
    let signals = shutdown::ShutdownSignals::install()?;
    let mut node = build_node(args, config.declarations(), &core)?;

    let io = SimIo::new(&mut node)?;
    let spinner = node.spawn_background_tokio()?;
    log::info!(
        "{} up: {} Hz, time scale {}, current {} m/s toward {} deg",
        node.fully_qualified_name(),
        config.rate_hz,
        config.time_scale,
        config.current.speed_m_s,
        config.current.direction_deg
    );
    if config.faults.any() {
        node.log(
            LogLevel::Warn,
            &format!("sensor fault injection on: {:?}", config.faults),
        );
    }
    let result = sim_loop(&mut node, &core, &config, io, signals).await;
    let counts = lock(&core).fault_counts();
    if counts != Default::default() {
        log::info!("faults injected: {counts:?}");
    }
    node.shutdown(spinner).await;
    result
}

/// Publishers and subscriptions of the sim node.
struct SimIo {
    heading_ref: Subscription<Float64>,
    surge_ref: Subscription<Float64>,
    position: Publisher<PointStamped>,
    heading: Publisher<Float64>,
    velocity: Publisher<TwistStamped>,
    truth: Publisher<Vector3Stamped>,
}

impl SimIo {
    fn new(node: &mut RosNode) -> Result<Self, RosError> {
        let sub = qos::subscription();
        let reliable = qos::publisher();
        Ok(Self {
            heading_ref: node.create_subscription("guidance/heading_ref", sub.clone())?,
            surge_ref: node.create_subscription("guidance/surge_ref", sub)?,
            position: node.create_publisher("nav/position", reliable.clone())?,
            heading: node.create_publisher("nav/heading", reliable.clone())?,
            velocity: node.create_publisher("nav/relative_velocity", reliable)?,
            truth: node.create_publisher("sim/current_truth", qos::latched_publisher())?,
        })
    }

    /// The `/clock` publisher, created only while the sim publishes clock:
    /// every `/clock` writer on a domain is matched by every node's
    /// `/clock` reader (BENCHMARKS.md, "Fleet").
    fn clock_publisher(node: &mut RosNode) -> Result<Publisher<Clock>, RosError> {
        node.create_publisher("/clock", qos::publisher())
    }

    /// Whether a guidance node is there both ways: a reader of
    /// `topics.position` and writers of both references, as DDS discovery
    /// sees them. (Counting matches of our own endpoints instead makes
    /// ros2-client log an ERROR at every poll before the first match.)
    fn guidance_matched(node: &RosNode, topics: &[String; 3]) -> bool {
        let n = node.node();
        let [position, heading_ref, surge_ref] = topics;
        n.subscription_count(position) > 0
            && n.publisher_count(heading_ref) > 0
            && n.publisher_count(surge_ref) > 0
    }

    /// `/clock` and the current truth: not sensors, never delayed.
    fn publish_clock_and_truth(&self, s: &SimOutput, clock: Option<&Publisher<Clock>>) {
        let stamp = time_from_secs(s.t_s);
        if let Some(clock) = clock {
            published("/clock", clock.publish(Clock { clock: stamp }));
        }
        published(
            "sim/current_truth",
            self.truth.publish(Vector3Stamped {
                header: Header::new(stamp, FRAME_ID),
                vector: Vector3 {
                    x: s.current_ned_m_s.x,
                    y: s.current_ned_m_s.y,
                    z: 0.0,
                },
            }),
        );
    }

    /// The sensor messages of one sample set, stamped with its time.
    fn publish_nav(&self, s: &SimOutput) {
        let stamp = time_from_secs(s.t_s);
        let planar = |x: f64, y: f64| Vector3 { x, y, z: 0.0 };
        let m = &s.measured;
        published(
            "nav/heading",
            self.heading.publish(Float64 {
                data: m.heading_rad,
            }),
        );
        published(
            "nav/relative_velocity",
            self.velocity.publish(TwistStamped {
                header: Header::new(stamp, "base_link"),
                twist: Twist {
                    linear: planar(m.ur_m_s, m.vr_m_s),
                    angular: Vector3 {
                        x: 0.0,
                        y: 0.0,
                        z: m.yaw_rate_rad_s,
                    },
                },
            }),
        );
        // Position last: it triggers the guidance step, which then already
        // has this tick's heading and velocity.
        published(
            "nav/position",
            self.position.publish(PointStamped {
                header: Header::new(stamp, FRAME_ID),
                point: Point {
                    x: m.position_ned.x,
                    y: m.position_ned.y,
                    z: 0.0,
                },
            }),
        );
    }
}

async fn sim_loop(
    node: &mut RosNode,
    core: &Mutex<SimNode>,
    config: &SimConfig,
    io: SimIo,
    mut signals: shutdown::ShutdownSignals,
) -> Result<(), NodeError> {
    // Hold simulated time at zero until a guidance node is matched both
    // ways (or `wait_for_guidance_s` of wall time passed), so the run starts
    // from the configured initial conditions instead of drifting during
    // discovery.
    let mut clock = if config.clock_published() {
        Some(SimIo::clock_publisher(node)?)
    } else {
        None
    };
    let mut clock_failed = false;
    let wait = Duration::from_secs_f64(config.wait_for_guidance_s);
    let topics = [
        node.resolve_topic("nav/position")?,
        node.resolve_topic("guidance/heading_ref")?,
        node.resolve_topic("guidance/surge_ref")?,
    ];
    let matched = async {
        while !SimIo::guidance_matched(node, &topics) {
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    };
    tokio::select! {
        sig = signals.recv() => {
            log::info!("{sig:?}: shutting down");
            return Ok(());
        }
        r = tokio::time::timeout(wait, matched) => if r.is_err() {
            log::warn!("no guidance matched within {:.1} s: starting anyway", wait.as_secs_f64());
        }
    }
    let wall_period = Duration::from_secs_f64(config.tick_s() / config.time_scale);
    let mut ticker = tokio::time::interval(wall_period);
    ticker.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut heading_stream = Box::pin(io.heading_ref.async_stream());
    let mut surge_stream = Box::pin(io.surge_ref.async_stream());
    let mut first = true;
    // Delayed sample sets (latency_s, jitter_s), served by their own timer
    // so the delays are honoured whatever the tick period. Wall seconds
    // since `started`.
    let started = tokio::time::Instant::now();
    let wall_s = |t: tokio::time::Instant| t.duration_since(started).as_secs_f64();
    let mut delayed: DelayLine<SimOutput> = DelayLine::new();
    loop {
        let next_due = delayed
            .next_due()
            .map(|d| started + Duration::from_secs_f64(d.max(0.0)));
        tokio::select! {
            sig = signals.recv() => {
                log::info!("{sig:?}: shutting down");
                return Ok(());
            }
            Some(msg) = heading_stream.next() => {
                if let Ok((m, _)) = msg { lock(core).on_heading_ref(m.data); }
            }
            Some(msg) = surge_stream.next() => {
                if let Ok((m, _)) = msg { lock(core).on_surge_ref(m.data); }
            }
            _ = tokio::time::sleep_until(next_due.unwrap_or_else(tokio::time::Instant::now)), if next_due.is_some() => {
                let now = wall_s(tokio::time::Instant::now());
                while let Some(s) = delayed.pop_due(now) {
                    io.publish_nav(&s);
                }
            }
            _ = ticker.tick() => {
                let (s, publish_clock, faulty) = {
                    let mut sim = lock(core);
                    let s = if first { sim.sample() } else { sim.tick() };
                    let faulty = sim.through_faults(&s);
                    (s, sim.config().clock_published(), faulty)
                };
                first = false;
                if publish_clock && clock.is_none() && !clock_failed {
                    // publish_clock switched on by a parameter set.
                    match SimIo::clock_publisher(node) {
                        Ok(p) => clock = Some(p),
                        Err(e) => {
                            node.log(LogLevel::Error, &format!("cannot publish /clock: {e}"));
                            clock_failed = true;
                        }
                    }
                }
                io.publish_clock_and_truth(&s, clock.as_ref().filter(|_| publish_clock));
                match faulty {
                    Some(d) if d.delay_s <= 0.0 && delayed.is_empty() => io.publish_nav(&d.sample),
                    Some(d) => {
                        let now = wall_s(tokio::time::Instant::now());
                        // Simulated seconds to wall seconds at the ticker's scale.
                        if let Some(old) = delayed.push(now, d.delay_s / config.time_scale, d.sample) {
                            io.publish_nav(&old);
                        }
                    }
                    None => {}
                }
            }
        }
    }
}
