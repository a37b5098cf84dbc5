//! The guidance node's event loop: its subscriptions and publishers, one
//! law step per position message, diagnostics once a second.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use adaptive_los_core::AnyOutput;
use futures::StreamExt;
use ros2_client::ros2::LogLevel;
use ros2_client::{Publisher, Subscription};

use super::{
    apply_overrides, build_node, convert, limit_malloc_arenas, lock, now_s, published, runtime,
    NodeError, FRAME_ID, GUIDANCE_NODE_NAME, NAMESPACE,
};
use crate::node::guidance::{
    DropReason, GuidanceConfig, GuidanceNode, Input, NoStep, NodeEvent, WAYPOINTS,
};
use crate::node::rate_limit::{RateLimiter, Verdict};
use crate::node::Level;
use crate::param::ParamValue;
use crate::ros::msg::{
    DiagnosticArray, Float64, Header, Path as PathMsg, PointStamped, Time, TwistStamped, Vector3,
    Vector3Stamped,
};
use crate::ros::{qos, shutdown, RosArgs, RosError, RosNode};

/// What a failed receive reports (ros2-client's error type).
type ReadError = ros2_client::ReadError;

/// Runs the guidance node until SIGINT/SIGTERM.
///
/// # Errors
/// Invalid arguments or parameters, or the middleware failing to start.
pub fn guidance_main<I: IntoIterator<Item = String>>(argv: I) -> Result<(), NodeError> {
    limit_malloc_arenas();
    let args = RosArgs::parse(argv, GUIDANCE_NODE_NAME, NAMESPACE)?;
    let mut config = GuidanceConfig::default();
    apply_overrides(&args, |n, v| config.assign(n, v))?;
    config.validate()?;
    let core = Arc::new(Mutex::new(GuidanceNode::new(config.clone())?));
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

    fn publish(&self, out: &AnyOutput, stamp: Time) {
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
        if let Some(c) = &out.current() {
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
    Dropped(Input, DropReason),
    ReceiveError(Input),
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
                let Some(msg) = received(node, core, &mut limiter, wall_s(), Input::Position, msg) else { continue };
                let now = now_s(node);
                let (result, events) = {
                    let mut g = lock(core);
                    let r = convert::feed_position(&mut g, &msg, now);
                    (r, g.take_events())
                };
                match &result {
                    Ok(out) => io.publish(out, msg.header.stamp),
                    Err(n) => log::trace!("no step: {n:?}"),
                }
                log_input(node, &mut limiter, wall_s(), &result, events);
            }
            Some(msg) = heading_stream.next() => {
                let Some(msg) = received(node, core, &mut limiter, wall_s(), Input::Heading, msg) else { continue };
                let now = now_s(node);
                let result = convert::feed_heading(&mut lock(core), &msg, now);
                log_input(node, &mut limiter, wall_s(), &result, Vec::new());
            }
            Some(msg) = velocity_stream.next() => {
                let Some(msg) = received(node, core, &mut limiter, wall_s(), Input::RelativeVelocity, msg) else { continue };
                let now = now_s(node);
                let result = convert::feed_velocity(&mut lock(core), &msg, now);
                log_input(node, &mut limiter, wall_s(), &result, Vec::new());
            }
            Some(msg) = path_stream.next() => {
                let Some(msg) = received(node, core, &mut limiter, wall_s(), Input::Path, msg) else { continue };
                let flat = convert::path_waypoints(&msg);
                // Through the parameter, so that `waypoints` always shows the path in force.
                match node.set_param(WAYPOINTS, ParamValue::DoubleArray(flat)) {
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
                    match key {
                        LogKey::Dropped(input, reason) => node.log(LogLevel::Warn, &format!("dropped {n} more {input} messages ({}) in the last {DROP_LOG_PERIOD_S} s", reason.key())),
                        LogKey::ReceiveError(input) => node.log(LogLevel::Warn, &format!("{n} more {input} messages could not be received in the last {DROP_LOG_PERIOD_S} s")),
                        LogKey::Event(_) => {}
                    }
                }
                published("/diagnostics", io.diagnostics.publish(convert::diagnostic_array(&diag_name, &report, node.now_or_zero())));
            }
        }
    }
}

/// The message of one receive, or `None` when the middleware failed to
/// deliver it: counted in the diagnostics and logged (rate limited), never
/// dropped in silence.
fn received<M, I>(
    node: &RosNode,
    core: &Mutex<GuidanceNode>,
    limiter: &mut RateLimiter<LogKey>,
    wall_s: f64,
    input: Input,
    msg: Result<(M, I), ReadError>,
) -> Option<M> {
    match msg {
        Ok((m, _)) => Some(m),
        Err(e) => {
            lock(core).on_receive_error(input);
            let v = limiter.check(LogKey::ReceiveError(input), wall_s);
            if v != Verdict::Suppress {
                node.log(
                    LogLevel::Warn,
                    &format!("cannot receive a {input} message: {e}{}", v.suffix()),
                );
            }
            None
        }
    }
}
