//! The guidance node's event loop: its subscriptions and publishers, one
//! law step per position message, diagnostics once a second, and the
//! managed lifecycle (`lifecycle_msgs` services; `autostart` configures and
//! activates at start).

mod handlers;

use std::sync::{Arc, Mutex};
use std::time::Duration;

use adaptive_los_core::AnyOutput;
use adaptive_los_ros::LogLevel;
use adaptive_los_ros::{Publisher, Subscription};
use futures::StreamExt;

use super::cli::NodeHelp;
use super::frame_names::FrameNames;
use super::topics::{self, advertise, subscribe};
use super::{
    convert, fleet, lock, node_of_life, prepare, runtime, DdsLife, LifeEnd, NodeError,
    PublishTally, GUIDANCE_NODE_NAME, WATCHDOG_PERIOD,
};
use adaptive_los_logic::frames::WorldFrame;
use adaptive_los_logic::guidance::{Activation, GuidanceConfig, GuidanceLogic, PoseInput};
use adaptive_los_ros::lifecycle::{Callback, LifecycleCallback, LifecycleServices, Outcome, State};
use adaptive_los_ros::msg::{
    DiagnosticArray, DiagnosticStatus, Float64, Imu, NavSatFix, Odometry, Path as PathMsg,
    PointStamped, QuaternionStamped, Time, TwistStamped, Vector3Stamped,
};
use adaptive_los_ros::watchdog::{DdsHealth, DdsWatchdog};
use adaptive_los_ros::{shutdown, RosArgs, RosError, RosNode};
use handlers::LoopState;

use adaptive_los_ros::{MessageInfo, ReadError};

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
    let Some(start) = prepare::<GuidanceConfig, I>(argv, &GUIDANCE_HELP)? else {
        return Ok(());
    };
    let (members, is_fleet) = start.map(|args, config, contexts| {
        let logic = Arc::new(Mutex::new(GuidanceLogic::unconfigured(config.clone())?));
        Ok::<_, NodeError>(run_guidance(args, config, logic, contexts))
    })?;
    runtime()?.block_on(fleet::run(members, is_fleet))
}

/// The lifecycle callbacks: each transition of rcl's machine on the logic.
fn lifecycle_callback(logic: Arc<Mutex<GuidanceLogic>>) -> LifecycleCallback {
    Box::new(move |cb| {
        let mut g = lock(&logic);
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
    logic: Arc<Mutex<GuidanceLogic>>,
    contexts: fleet::ContextSource,
) -> Result<(), NodeError> {
    let tally = PublishTally::new(args.fully_qualified_name());
    super::run_lives(
        &args,
        config,
        &logic,
        "law state",
        |g| g.config().clone(),
        GuidanceLogic::note_dds_rebuild,
        async |life, config, signals| {
            run_dds_life(life, config, &logic, &contexts, &tally, signals).await
        },
    )
    .await
}

/// The lifecycle state of the node's activation.
fn lifecycle_state(a: Activation) -> State {
    match a {
        Activation::Unconfigured => State::Unconfigured,
        Activation::Inactive => State::Inactive,
        Activation::Active => State::Active,
    }
}

async fn run_dds_life(
    life: &DdsLife,
    config: &GuidanceConfig,
    logic: &Arc<Mutex<GuidanceLogic>>,
    contexts: &fleet::ContextSource,
    tally: &Arc<PublishTally>,
    signals: &mut shutdown::ShutdownSignals,
) -> Result<LifeEnd, NodeError> {
    let Some(mut node) = node_of_life(life, config, logic, contexts, signals).await? else {
        return Ok(LifeEnd::Exit);
    };

    let io = GuidanceIo::new(&mut node, config.pose_input, tally.clone())?;
    let mut lifecycle = LifecycleServices::new(&mut node)?;
    let spinner = node.spawn_background_tokio()?;
    let watchdog = DdsWatchdog::arm();
    let mut callback = lifecycle_callback(logic.clone());
    match life {
        DdsLife::First(_) if config.autostart => {
            for t in ["configure", "activate"] {
                if !lifecycle.trigger(t, &mut callback) {
                    node.log(LogLevel::Error, &format!("autostart: {t} failed"));
                }
            }
        }
        DdsLife::First(_) => {}
        DdsLife::Rebuilt(_) => lifecycle.restore(lifecycle_state(lock(logic).activation())),
    }
    log::info!(
        "{} up: {} law, {}, waypoints {:?}",
        node.fully_qualified_name(),
        config.law_kind,
        lifecycle.state().label(),
        config.path_ne().unwrap_or_default()
    );
    let (finalized_tx, finalized) = tokio::sync::oneshot::channel();
    let services = tokio::spawn(lifecycle.serve(callback, move || {
        // Err: the loop has already ended and waits for nothing.
        let _ = finalized_tx.send(());
    }));
    let result = guidance_loop(&mut node, logic, &io, signals, finalized, &watchdog).await;
    io.close().await;
    // Publishers, subscriptions and services are gone now; stop the
    // spinner, then the participant, so nothing is torn down under a
    // running event loop.
    services.abort();
    adaptive_los_ros::shutdown::reap(services, "the lifecycle services").await;
    node.shutdown(spinner).await;
    result
}

/// The subscriptions of one `pose_input` mode (the others are not created,
/// so a topic of another mode never steers).
enum PoseSubscriptions {
    Split {
        position: Subscription<PointStamped>,
        heading: Subscription<Float64>,
    },
    Odometry(Subscription<Odometry>),
    NavSatFix {
        fix: Subscription<NavSatFix>,
        imu: Subscription<Imu>,
    },
}

/// Publishers and subscriptions of the guidance node.
struct GuidanceIo {
    pose: PoseSubscriptions,
    velocity: Subscription<TwistStamped>,
    /// `guidance/path`, reliable volatile: rclpy's default publisher.
    path: Subscription<PathMsg>,
    /// `guidance/path`, reliable transient-local: a latched path published
    /// before this node started. Made once a transient-local writer of the
    /// path is discovered ([`RosNode::latched_writer_seen`]), so a default
    /// rclpy publisher never meets a reader it cannot serve.
    path_latched: std::sync::OnceLock<Subscription<PathMsg>>,
    heading_ref: Publisher<Float64>,
    surge_ref: Publisher<Float64>,
    heading_ref_stamped: Publisher<QuaternionStamped>,
    surge_ref_stamped: Publisher<TwistStamped>,
    current_speed: Publisher<Float64>,
    current_direction: Publisher<Float64>,
    current_velocity: Publisher<Vector3Stamped>,
    current_status: Publisher<DiagnosticStatus>,
    tracking_error: Publisher<Vector3Stamped>,
    path_status: Publisher<DiagnosticStatus>,
    diagnostics: Publisher<DiagnosticArray>,
    /// This node's failed publishes.
    tally: Arc<PublishTally>,
}

impl GuidanceIo {
    fn new(
        node: &mut RosNode,
        pose_input: PoseInput,
        tally: Arc<PublishTally>,
    ) -> Result<Self, RosError> {
        let pose = match pose_input {
            PoseInput::Split => PoseSubscriptions::Split {
                position: subscribe(node, topics::POSITION)?,
                heading: subscribe(node, topics::HEADING)?,
            },
            PoseInput::Odometry => PoseSubscriptions::Odometry(subscribe(node, topics::ODOMETRY)?),
            PoseInput::NavSatFix => PoseSubscriptions::NavSatFix {
                fix: subscribe(node, topics::FIX)?,
                imu: subscribe(node, topics::IMU)?,
            },
        };
        Ok(Self {
            pose,
            velocity: subscribe(node, topics::RELATIVE_VELOCITY)?,
            path: subscribe(node, topics::PATH)?,
            path_latched: std::sync::OnceLock::new(),
            heading_ref: advertise(node, topics::HEADING_REF)?,
            surge_ref: advertise(node, topics::SURGE_REF)?,
            heading_ref_stamped: advertise(node, topics::HEADING_REF_STAMPED)?,
            surge_ref_stamped: advertise(node, topics::SURGE_REF_STAMPED)?,
            current_speed: advertise(node, topics::CURRENT_SPEED)?,
            current_direction: advertise(node, topics::CURRENT_DIRECTION)?,
            current_velocity: advertise(node, topics::CURRENT_VELOCITY)?,
            current_status: advertise(node, topics::CURRENT_STATUS)?,
            tracking_error: advertise(node, topics::TRACKING_ERROR)?,
            path_status: advertise(node, topics::PATH_STATUS)?,
            diagnostics: advertise(node, topics::DIAGNOSTICS)?,
            tally,
        })
    }

    /// Every entity dropped, gently (see [`shutdown::drop_entities`]).
    async fn close(self) {
        let pose: Vec<Box<dyn Send>> = match self.pose {
            PoseSubscriptions::Split { position, heading } => {
                vec![Box::new(position), Box::new(heading)]
            }
            PoseSubscriptions::Odometry(o) => vec![Box::new(o)],
            PoseSubscriptions::NavSatFix { fix, imu } => vec![Box::new(fix), Box::new(imu)],
        };
        let rest: Vec<Box<dyn Send>> = vec![
            Box::new(self.velocity),
            Box::new(self.path),
            Box::new(self.heading_ref),
            Box::new(self.surge_ref),
            Box::new(self.heading_ref_stamped),
            Box::new(self.surge_ref_stamped),
            Box::new(self.current_speed),
            Box::new(self.current_direction),
            Box::new(self.current_velocity),
            Box::new(self.current_status),
            Box::new(self.tracking_error),
            Box::new(self.path_status),
            Box::new(self.diagnostics),
        ];
        let latched = self
            .path_latched
            .into_inner()
            .map(|s| Box::new(s) as Box<dyn Send>);
        shutdown::drop_entities(pose.into_iter().chain(rest).chain(latched).collect()).await;
    }

    fn publish(&self, out: &AnyOutput, stamp: Time, frame: WorldFrame, names: &FrameNames) {
        let m = convert::output_messages(
            out,
            frame,
            stamp,
            names.world_id(frame),
            names.body_id(frame),
        );
        // The heading reference leaves at once; the other eight together,
        // one wake of the DDS event loop instead of eight (each of which
        // could preempt this thread).
        self.tally
            .check("heading_ref", self.heading_ref.publish(m.heading_ref));
        adaptive_los_ros::publish_together(|| {
            self.tally
                .check("surge_ref", self.surge_ref.publish(m.surge_ref));
            self.tally.check(
                "heading_ref_stamped",
                self.heading_ref_stamped.publish(m.heading_ref_stamped),
            );
            self.tally.check(
                "surge_ref_stamped",
                self.surge_ref_stamped.publish(m.surge_ref_stamped),
            );
            if let Some((speed, direction, velocity)) = m.current {
                self.tally
                    .check("current/speed", self.current_speed.publish(speed));
                self.tally.check(
                    "current/direction",
                    self.current_direction.publish(direction),
                );
                self.tally
                    .check("current/velocity", self.current_velocity.publish(velocity));
            }
            self.tally.check(
                "tracking_error",
                self.tracking_error.publish(m.tracking_error),
            );
        });
    }
}

/// The next item of an optional stream; never, for a stream not created.
async fn next_of<S: futures::Stream + Unpin>(s: &mut Option<S>) -> Option<S::Item> {
    match s {
        Some(s) => s.next().await,
        None => std::future::pending().await,
    }
}

/// How often the node looks for a latched writer of the path until it
/// finds one.
const LATCHED_CHECK_PERIOD: Duration = Duration::from_millis(250);

/// How long the node lingers after the lifecycle's `shutdown` before it
/// exits.
const FINAL_LINGER: Duration = Duration::from_millis(200);

/// Seconds between two `/rosout` lines of one kind of dropped message.
pub const DROP_LOG_PERIOD_S: f64 = 5.0;

async fn guidance_loop(
    node: &mut RosNode,
    logic: &Mutex<GuidanceLogic>,
    io: &GuidanceIo,
    signals: &mut shutdown::ShutdownSignals,
    mut finalized: tokio::sync::oneshot::Receiver<()>,
    watchdog: &DdsWatchdog,
) -> Result<LifeEnd, NodeError> {
    let (
        mut position_stream,
        mut heading_stream,
        mut odometry_stream,
        mut fix_stream,
        mut imu_stream,
    ) = (None, None, None, None, None);
    match &io.pose {
        PoseSubscriptions::Split { position, heading } => {
            position_stream = Some(Box::pin(position.async_stream()));
            heading_stream = Some(Box::pin(heading.async_stream()));
        }
        PoseSubscriptions::Odometry(odometry) => {
            odometry_stream = Some(Box::pin(odometry.async_stream()));
        }
        PoseSubscriptions::NavSatFix { fix, imu } => {
            fix_stream = Some(Box::pin(fix.async_stream()));
            imu_stream = Some(Box::pin(imu.async_stream()));
        }
    }
    let mut velocity_stream = Box::pin(io.velocity.async_stream());
    let mut path_stream = Box::pin(io.path.async_stream());
    let mut latched_stream = None;
    let mut latched_check = tokio::time::interval(LATCHED_CHECK_PERIOD);
    let mut look_for_latched = true;
    let mut diag_timer = tokio::time::interval(Duration::from_secs(1));
    let mut watchdog_timer = tokio::time::interval(WATCHDOG_PERIOD);
    let mut st = LoopState::start(node, logic, io);
    let mut watched = std::time::Instant::now();
    loop {
        // Also here, not only on the timer: a backlog of inputs, each step
        // publishing into a dead event loop (every write blocking to its
        // timeout), would otherwise win select! over the timer for seconds.
        if watched.elapsed() >= WATCHDOG_PERIOD {
            watched = std::time::Instant::now();
            if let health @ DdsHealth::Dead { .. } = watchdog.check() {
                return Ok(LifeEnd::DdsDied(health));
            }
        }
        // One guidance step (or none) from the pose input of this mode.
        // Biased, in this order: the stop and the timers first (cheap to
        // poll, and a flood of inputs cannot starve them), then heading,
        // velocity and path before the pose that steps, so a step uses the
        // heading that arrived with its position rather than the one before
        // (select! otherwise picks a ready branch at random).
        let stepped = tokio::select! {
            biased;
            sig = signals.recv() => {
                log::info!("{}: {sig:?}: shutting down", st.node.fully_qualified_name());
                return Ok(LifeEnd::Exit);
            }
            Ok(()) = &mut finalized => {
                st.node.log(LogLevel::Info, "lifecycle shutdown: finalized, exiting");
                // Time for the change_state reply, the transition events and
                // this line to be acknowledged before the participant goes.
                tokio::time::sleep(FINAL_LINGER).await;
                return Ok(LifeEnd::Exit);
            }
            _ = watchdog_timer.tick() => match watchdog.check() {
                health @ DdsHealth::Dead { .. } => return Ok(LifeEnd::DdsDied(health)),
                DdsHealth::Alive | DdsHealth::Unknown => None,
            },
            _ = diag_timer.tick() => { st.on_diagnostics_tick(); None }
            _ = latched_check.tick(), if look_for_latched => {
                match st.latched_path_reader() {
                    Ok(None) => {}
                    Ok(Some(sub)) => {
                        look_for_latched = false;
                        latched_stream = Some(Box::pin(sub.async_stream()));
                    }
                    Err(e) => {
                        look_for_latched = false;
                        st.node.log(LogLevel::Error, &format!("no latched path will be taken: {e}"));
                    }
                }
                None
            }
            Some(msg) = next_of(&mut heading_stream) => { st.on_heading(msg); None }
            Some(msg) = next_of(&mut imu_stream) => { st.on_imu(msg); None }
            Some(msg) = velocity_stream.next() => { st.on_velocity(msg); None }
            Some(msg) = path_stream.next() => { st.on_path(msg); None }
            Some(msg) = next_of(&mut latched_stream) => { st.on_path(msg); None }
            Some(msg) = next_of(&mut position_stream) => st.on_position(msg),
            Some(msg) = next_of(&mut odometry_stream) => st.on_odometry(msg),
            Some(msg) = next_of(&mut fix_stream) => st.on_fix(msg),
        };
        if let Some(stepped) = stepped {
            st.answer(stepped);
        }
    }
}
