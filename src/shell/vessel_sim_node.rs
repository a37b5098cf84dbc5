//! The simulated vessel's event loop: references in, one tick of the
//! vessel per period, sensors out (through the fault injection), `/clock`
//! and the current truth.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use adaptive_los_core::HullParams;
use adaptive_los_ros::LogLevel;
use adaptive_los_ros::{Publisher, Subscription};
use futures::StreamExt;

use super::cli::NodeHelp;
use super::topics::{self, advertise, subscribe};
use super::{
    fleet, lock, node_of_life, prepare, runtime, DdsLife, LifeEnd, NodeError, PublishTally,
    FRAME_ID, SIM_NODE_NAME, WATCHDOG_PERIOD,
};
use adaptive_los_logic::frames::{quaternion_of_heading, WorldFrame};
use adaptive_los_logic::rate_limit::{RateLimiter, Verdict};
use adaptive_los_logic::vessel_sim::faults::DelayLine;
use adaptive_los_logic::vessel_sim::{SimConfig, SimOutput, VesselSimLogic};
use adaptive_los_ros::msg::{
    time_from_secs, Clock, Float64, Header, Odometry, Point, PointStamped, Pose,
    PoseWithCovariance, Quaternion, Twist, TwistStamped, TwistWithCovariance, Vector3,
    Vector3Stamped,
};
use adaptive_los_ros::watchdog::{DdsHealth, DdsWatchdog};
use adaptive_los_ros::{shutdown, RosArgs, RosError, RosNode};

/// What `vessel_sim_node --help` says.
pub const SIM_HELP: NodeHelp = NodeHelp {
    binary: "vessel_sim_node",
    node: SIM_NODE_NAME,
    about: "a simulated vessel for closing the loop with guidance_node over ROS 2: \
            the references in, a vessel in a constant current (kinematic, or a 3-DOF \
            hull with thrusters: vessel_mode otter, vessel_file), its sensors out \
            (with optional noise and injected faults), /clock when time is scaled.",
    topics: topics::VESSEL_SIM,
    services: "none besides the parameter services (not a managed node)",
};

/// Runs the simulated-vessel node until SIGINT/SIGTERM.
///
/// # Errors
/// Invalid arguments or parameters, or the middleware failing to start.
pub fn sim_main<I: IntoIterator<Item = String>>(argv: I) -> Result<(), NodeError> {
    let Some(start) = prepare::<SimConfig, I>(argv, &SIM_HELP)? else {
        return Ok(());
    };
    let (members, is_fleet) = start.map(|args, mut config, contexts| {
        config.hull = load_vessel_file(&config.vessel_file)?;
        let logic = Arc::new(Mutex::new(VesselSimLogic::new(config.clone())?));
        Ok::<_, NodeError>(run_sim(args, config, logic, contexts))
    })?;
    runtime()?.block_on(fleet::run(members, is_fleet))
}

/// The hull in `vessel_file`: `None` for an empty name (the built-in
/// Otter); an unreadable or invalid file is one line of error (exit 2).
fn load_vessel_file(path: &str) -> Result<Option<HullParams>, NodeError> {
    if path.is_empty() {
        return Ok(None);
    }
    super::read_hull_file(path)
        .map(Some)
        .map_err(|source| NodeError::VesselFile {
            path: path.to_string(),
            source,
        })
}

async fn run_sim(
    args: RosArgs,
    config: SimConfig,
    logic: Arc<Mutex<VesselSimLogic>>,
    contexts: fleet::ContextSource,
) -> Result<(), NodeError> {
    let tally = PublishTally::new(args.fully_qualified_name());
    // The vessel, its clock and the parameters set at run time stay.
    super::run_lives(
        &args,
        config,
        &logic,
        "the vessel",
        |n| n.config().clone(),
        |_| {},
        async |life, config, signals| {
            run_dds_life(life, config, &logic, &contexts, &tally, signals).await
        },
    )
    .await
}

async fn run_dds_life(
    life: &DdsLife,
    config: &SimConfig,
    logic: &Arc<Mutex<VesselSimLogic>>,
    contexts: &fleet::ContextSource,
    tally: &Arc<PublishTally>,
    signals: &mut shutdown::ShutdownSignals,
) -> Result<LifeEnd, NodeError> {
    let Some(mut node) = node_of_life(life, config, logic, contexts, signals).await? else {
        return Ok(LifeEnd::Exit);
    };

    let io = SimIo::new(&mut node, config, tally.clone())?;
    let spinner = node.spawn_background_tokio()?;
    let watchdog = DdsWatchdog::arm();
    log::info!(
        "{} up: vessel {}{}, {} Hz, time scale {}, current {} m/s toward {} deg",
        node.fully_qualified_name(),
        config.vessel_mode,
        if config.vessel_file.is_empty() {
            String::new()
        } else {
            format!(" ({})", config.vessel_file)
        },
        config.rate_hz,
        config.time_scale,
        config.current.speed_m_s,
        config.current.direction_deg
    );
    let first = matches!(life, DdsLife::First(_));
    if config.faults.any() && first {
        node.log(
            LogLevel::Warn,
            &format!("sensor fault injection on: {:?}", config.faults),
        );
    }
    let result = sim_loop(&mut node, logic, config, &io, signals, first, &watchdog).await;
    io.close().await;
    if matches!(result, Ok(LifeEnd::Exit)) {
        let counts = lock(logic).fault_counts();
        if counts != Default::default() {
            log::info!(
                "{}: faults injected: {counts:?}",
                node.fully_qualified_name()
            );
        }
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
    odometry: Option<Publisher<Odometry>>,
    truth: Publisher<Vector3Stamped>,
    /// This node's failed publishes.
    tally: Arc<PublishTally>,
}

impl SimIo {
    fn new(
        node: &mut RosNode,
        config: &SimConfig,
        tally: Arc<PublishTally>,
    ) -> Result<Self, RosError> {
        Ok(Self {
            heading_ref: subscribe(node, topics::SIM_HEADING_REF)?,
            surge_ref: subscribe(node, topics::SIM_SURGE_REF)?,
            position: advertise(node, topics::SIM_POSITION)?,
            heading: advertise(node, topics::SIM_HEADING)?,
            velocity: advertise(node, topics::SIM_RELATIVE_VELOCITY)?,
            odometry: if config.publish_odometry {
                Some(advertise(node, topics::SIM_ODOMETRY)?)
            } else {
                None
            },
            truth: advertise(node, topics::CURRENT_TRUTH)?,
            tally,
        })
    }

    /// Every entity dropped, gently (see [`shutdown::drop_entities`]).
    async fn close(self) {
        let mut entities: Vec<Box<dyn Send>> = vec![
            Box::new(self.heading_ref),
            Box::new(self.surge_ref),
            Box::new(self.position),
            Box::new(self.heading),
            Box::new(self.velocity),
            Box::new(self.truth),
        ];
        if let Some(o) = self.odometry {
            entities.push(Box::new(o));
        }
        shutdown::drop_entities(entities).await;
    }

    /// The `/clock` publisher, created only while the sim publishes clock:
    /// every `/clock` writer on a domain is matched by every node's
    /// `/clock` reader (BENCHMARKS.md, "Fleet").
    fn clock_publisher(node: &mut RosNode) -> Result<Publisher<Clock>, RosError> {
        advertise(node, topics::CLOCK_OUT)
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
            self.tally
                .check("/clock", clock.publish(Clock { clock: stamp }));
        }
        self.tally.check(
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

    /// The sensor messages of one sample set, stamped with its time. They
    /// leave together: one wake of the DDS event loop per sample set.
    fn publish_nav(&self, s: &SimOutput) {
        adaptive_los_ros::publish_together(|| self.publish_nav_now(s));
    }

    fn publish_nav_now(&self, s: &SimOutput) {
        let stamp = time_from_secs(s.t_s);
        let planar = |x: f64, y: f64| Vector3 { x, y, z: 0.0 };
        let m = &s.measured;
        self.tally.check(
            "nav/heading",
            self.heading.publish(Float64 {
                data: m.heading_rad,
            }),
        );
        self.tally.check(
            "nav/relative_velocity",
            self.velocity.publish(TwistStamped {
                // FRD content, so an FRD name (REP 103 reserves base_link for FLU).
                header: Header::new(stamp, "base_link_frd"),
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
        if let Some(odometry) = &self.odometry {
            self.tally
                .check("nav/odometry", odometry.publish(rep105_odometry(s)));
        }
        // Position last: it triggers the guidance step, which then already
        // has this tick's heading and velocity.
        self.tally.check(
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

/// The measured state as a REP 105 `nav_msgs/Odometry`: pose in ENU
/// `map`, twist over ground (what a navigation filter reports, not the
/// velocity through the water) in FLU `base_link`.
fn rep105_odometry(s: &SimOutput) -> Odometry {
    let m = &s.measured;
    let [x, y, z, w] = quaternion_of_heading(WorldFrame::Enu, m.heading_rad);
    let ground = m.ground_velocity_ned(s.current_ned_m_s);
    let (sn, c) = m.heading_rad.sin_cos();
    // Ground velocity in FRD body axes, then FLU (y and z flip).
    let (u_g, v_g) = (ground.x * c + ground.y * sn, -ground.x * sn + ground.y * c);
    let stamp = time_from_secs(s.t_s);
    Odometry {
        header: Header::new(stamp, "map"),
        child_frame_id: "base_link".to_string(),
        pose: PoseWithCovariance {
            pose: Pose {
                position: Point {
                    x: m.position_ned.y,
                    y: m.position_ned.x,
                    z: 0.0,
                },
                orientation: Quaternion { x, y, z, w },
            },
            ..PoseWithCovariance::default()
        },
        twist: TwistWithCovariance {
            twist: Twist {
                linear: Vector3 {
                    x: u_g,
                    y: -v_g,
                    z: 0.0,
                },
                angular: Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: -m.yaw_rate_rad_s,
                },
            },
            ..TwistWithCovariance::default()
        },
    }
}

async fn sim_loop(
    node: &mut RosNode,
    logic: &Mutex<VesselSimLogic>,
    config: &SimConfig,
    io: &SimIo,
    signals: &mut shutdown::ShutdownSignals,
    first_life: bool,
    watchdog: &DdsWatchdog,
) -> Result<LifeEnd, NodeError> {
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
        node.resolve_topic(topics::SIM_POSITION.name)?,
        node.resolve_topic(topics::SIM_HEADING_REF.name)?,
        node.resolve_topic(topics::SIM_SURGE_REF.name)?,
    ];
    // (Once: a rebuilt DDS side finds the vessel under way.)
    if first_life {
        let matched = async {
            while !SimIo::guidance_matched(node, &topics) {
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
        };
        tokio::select! {
            sig = signals.recv() => {
                log::info!("{}: {sig:?}: shutting down", node.fully_qualified_name());
                return Ok(LifeEnd::Exit);
            }
            r = tokio::time::timeout(wait, matched) => if r.is_err() {
                log::warn!("{}: no guidance matched within {:.1} s: starting anyway", node.fully_qualified_name(), wait.as_secs_f64());
            }
        }
    }
    let wall_period = Duration::from_secs_f64(config.tick_s() / config.time_scale);
    let mut ticker = tokio::time::interval(wall_period);
    ticker.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut heading_stream = Box::pin(io.heading_ref.async_stream());
    let mut surge_stream = Box::pin(io.surge_ref.async_stream());
    let mut first = first_life;
    let mut watchdog_timer = tokio::time::interval(WATCHDOG_PERIOD);
    // Delayed sample sets (latency_s, jitter_s), served by their own timer
    // so the delays are honoured whatever the tick period. Wall seconds
    // since `started`.
    let started = tokio::time::Instant::now();
    let wall_s = |t: tokio::time::Instant| t.duration_since(started).as_secs_f64();
    let mut delayed: DelayLine<SimOutput> = DelayLine::new();
    let mut limiter = RateLimiter::new(RECEIVE_LOG_PERIOD_S);
    let mut watched = std::time::Instant::now();
    loop {
        // As in the guidance loop: ready inputs must not starve the timer.
        if watched.elapsed() >= WATCHDOG_PERIOD {
            watched = std::time::Instant::now();
            if let health @ DdsHealth::Dead { .. } = watchdog.check() {
                return Ok(LifeEnd::DdsDied(health));
            }
        }
        let next_due = delayed
            .next_due()
            .map(|d| started + Duration::from_secs_f64(d.max(0.0)));
        tokio::select! {
            sig = signals.recv() => {
                log::info!("{}: {sig:?}: shutting down", node.fully_qualified_name());
                return Ok(LifeEnd::Exit);
            }
            _ = watchdog_timer.tick() => {
                if let health @ DdsHealth::Dead { .. } = watchdog.check() {
                    return Ok(LifeEnd::DdsDied(health));
                }
            }
            Some(msg) = heading_stream.next() => match msg {
                Ok((m, _)) => lock(logic).on_heading_ref(m.data),
                Err(e) => receive_error(node, &mut limiter, wall_s(tokio::time::Instant::now()), "heading_ref", &e),
            },
            Some(msg) = surge_stream.next() => match msg {
                Ok((m, _)) => lock(logic).on_surge_ref(m.data),
                Err(e) => receive_error(node, &mut limiter, wall_s(tokio::time::Instant::now()), "surge_ref", &e),
            },
            _ = tokio::time::sleep_until(next_due.unwrap_or_else(tokio::time::Instant::now)), if next_due.is_some() => {
                let now = wall_s(tokio::time::Instant::now());
                while let Some(s) = delayed.pop_due(now) {
                    io.publish_nav(&s);
                }
            }
            _ = ticker.tick() => {
                let (s, publish_clock, faulty) = {
                    let mut sim = lock(logic);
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

/// Seconds between two log lines about references that could not be
/// received.
const RECEIVE_LOG_PERIOD_S: f64 = 5.0;

/// A reference the middleware could not deliver: logged (rate limited),
/// never dropped in silence. The vessel keeps the last good reference.
fn receive_error(
    node: &RosNode,
    limiter: &mut RateLimiter<&'static str>,
    wall_s: f64,
    topic: &'static str,
    e: &adaptive_los_ros::ReadError,
) {
    let v = limiter.check(topic, wall_s);
    if v != Verdict::Suppress {
        node.log(
            LogLevel::Warn,
            &format!("cannot receive a {topic} message: {e}{}", v.suffix()),
        );
    }
}
