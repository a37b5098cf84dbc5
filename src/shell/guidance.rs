//! The guidance node's event loop: its subscriptions and publishers, one
//! law step per position message, diagnostics once a second, and the
//! managed lifecycle (`lifecycle_msgs` services; `autostart` configures and
//! activates at start).

use std::sync::{Arc, Mutex};
use std::time::Duration;

use adaptive_los_core::AnyOutput;
use futures::StreamExt;
use ros2_client::ros2::LogLevel;
use ros2_client::{Publisher, Subscription};

use super::cli::NodeHelp;
use super::topics::{self, advertise, subscribe};
use super::{
    build_node, convert, lock, now_s, prepare, published, runtime, NodeError, FRAME_ID,
    GUIDANCE_NODE_NAME,
};
use crate::node::guidance::{
    DropReason, GuidanceConfig, GuidanceNode, Input, NoStep, NodeEvent, WAYPOINTS,
};
use crate::node::rate_limit::{RateLimiter, Verdict};
use crate::node::Level;
use crate::param::ParamValue;
use crate::ros::lifecycle::{Callback, LifecycleCallback, LifecycleServices, Outcome};
use crate::ros::msg::{
    DiagnosticArray, Float64, Header, Path as PathMsg, PointStamped, Time, TwistStamped, Vector3,
    Vector3Stamped,
};
use crate::ros::{shutdown, RosArgs, RosError, RosNode};

/// What a failed receive reports (ros2-client's error type).
type ReadError = ros2_client::ReadError;

/// What `guidance_node --help` says.
pub const GUIDANCE_HELP: NodeHelp = NodeHelp {
    binary: "guidance_node",
    node: GUIDANCE_NODE_NAME,
    about: "adaptive LOS guidance with ocean current estimation (Lekkas & Fossen 2014): \
            one law step per position message; heading and relative surge speed references, \
            the estimated current. A managed (lifecycle) node; with autostart (default) it \
            configures and activates itself.",
    topics: topics::GUIDANCE,
    services: "~/get_state, ~/change_state, ~/get_available_states, \
               ~/get_available_transitions, ~/get_transition_graph (lifecycle_msgs)",
};

/// Runs the guidance node until SIGINT/SIGTERM or the lifecycle's
/// `shutdown` transition.
///
/// # Errors
/// Invalid arguments or parameters, or the middleware failing to start.
pub fn guidance_main<I: IntoIterator<Item = String>>(argv: I) -> Result<(), NodeError> {
    let Some((args, config)) = prepare::<GuidanceConfig, I>(argv, &GUIDANCE_HELP)? else {
        return Ok(());
    };
    let core = Arc::new(Mutex::new(GuidanceNode::unconfigured(config.clone())?));
    runtime()?.block_on(run_guidance(args, config, core))
}

/// The lifecycle callbacks: each transition of rcl's machine on the logic.
fn lifecycle_callback(core: Arc<Mutex<GuidanceNode>>) -> LifecycleCallback {
    Box::new(move |cb| {
        let mut g = lock(&core);
        match cb {
            Callback::Configure => g.configure(),
            Callback::Activate => g.activate(),
            Callback::Deactivate => g.deactivate(),
            // Shutting down from any state, or recovering from an error:
            // stop steering and forget the law state.
            Callback::Cleanup | Callback::Shutdown | Callback::Error => g.cleanup(),
        }
        Outcome::Success
    })
}

async fn run_guidance(
    args: RosArgs,
    config: GuidanceConfig,
    core: Arc<Mutex<GuidanceNode>>,
) -> Result<(), NodeError> {
    let signals = shutdown::ShutdownSignals::install()?;
    let mut node = build_node(args, &config, &core)?;

    let io = GuidanceIo::new(&mut node)?;
    let mut lifecycle = LifecycleServices::new(&mut node)?;
    let spinner = node.spawn_background_tokio()?;
    let mut callback = lifecycle_callback(core.clone());
    if config.autostart {
        for t in ["configure", "activate"] {
            if !lifecycle.trigger(t, &mut callback) {
                node.log(LogLevel::Error, &format!("autostart: {t} failed"));
            }
        }
    }
    log::info!(
        "{} up: {} law, {}, waypoints {:?}",
        node.fully_qualified_name(),
        config.law_kind,
        lifecycle.state().label(),
        config.waypoints_ne
    );
    let (finalized_tx, finalized) = tokio::sync::oneshot::channel();
    let services = tokio::spawn(lifecycle.serve(callback, move || {
        let _ = finalized_tx.send(());
    }));
    let result = guidance_loop(&mut node, &core, io, signals, finalized).await;
    // Publishers, subscriptions and services are gone now; stop the
    // spinner, then the participant, so nothing is torn down under a
    // running event loop.
    services.abort();
    let _ = services.await;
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
        Ok(Self {
            position: subscribe(node, topics::POSITION)?,
            heading: subscribe(node, topics::HEADING)?,
            velocity: subscribe(node, topics::RELATIVE_VELOCITY)?,
            path: subscribe(node, topics::PATH)?,
            heading_ref: advertise(node, topics::HEADING_REF)?,
            surge_ref: advertise(node, topics::SURGE_REF)?,
            current_speed: advertise(node, topics::CURRENT_SPEED)?,
            current_direction: advertise(node, topics::CURRENT_DIRECTION)?,
            current_velocity: advertise(node, topics::CURRENT_VELOCITY)?,
            tracking_error: advertise(node, topics::TRACKING_ERROR)?,
            diagnostics: advertise(node, topics::DIAGNOSTICS)?,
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

/// How long the node lingers after the lifecycle's `shutdown` before it
/// exits.
const FINAL_LINGER: Duration = Duration::from_millis(200);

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
        NodeEvent::Resumed { .. } => 3,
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
            NodeEvent::Resumed { .. } => LogLevel::Info,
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
    mut finalized: tokio::sync::oneshot::Receiver<()>,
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
            Ok(()) = &mut finalized => {
                node.log(LogLevel::Info, "lifecycle shutdown: finalized, exiting");
                // Time for the change_state reply, the transition events and
                // this line to be acknowledged before the participant goes.
                tokio::time::sleep(FINAL_LINGER).await;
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
                // (A path is taken in every lifecycle state: it is configuration.)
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
                    // Waiting for sensors that never spoke yet is how every start begins.
                    let level = if report.only_waiting { LogLevel::Info } else { ros_level(report.level) };
                    node.log(level, &format!("status {:?}: {}", report.level, report.message));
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
