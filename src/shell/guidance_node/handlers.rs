//! The guidance loop's handlers, one per input and timer: each converts
//! what arrived, hands it to the node logic, and publishes or logs what the
//! logic answered. The loop itself ([`super::guidance_loop`]) only waits.

use std::sync::Mutex;
use std::time::Instant;

use adaptive_los_core::{AnyOutput, EstimateStatus};
use adaptive_los_ros::LogLevel;

use super::super::frame_names::FrameNames;
use super::super::input_log::{log_input, ros_level, LogKey};
use super::super::{convert, lock, now_s, topics};
use super::{GuidanceIo, MessageInfo, ReadError, DROP_LOG_PERIOD_S};
use adaptive_los_logic::guidance::{GuidanceLogic, Input, Mission, NoStep, NodeEvent};
use adaptive_los_logic::rate_limit::{RateLimiter, Verdict};
use adaptive_los_logic::Level;
use adaptive_los_ros::msg::{Float64, Imu, NavSatFix, Odometry, Path as PathMsg, PointStamped};
use adaptive_los_ros::msg::{Time, TwistStamped};
use adaptive_los_ros::{RosError, RosNode, Subscription};

/// A received message, or why the middleware could not deliver one.
type Received<M> = Result<(M, MessageInfo), ReadError>;

/// A position handed to the logic: its answer (a step, or why none), the
/// position's stamp, and the wall time its age was judged at.
pub(super) struct Stepped {
    result: Result<AnyOutput, NoStep>,
    stamp: Time,
    judged_s: f64,
}

/// What one life of the guidance loop keeps between messages.
pub(super) struct LoopState<'a> {
    pub(super) node: &'a mut RosNode,
    logic: &'a Mutex<GuidanceLogic>,
    io: &'a GuidanceIo,
    fqn: String,
    diag_name: String,
    /// Rate limits run on the wall clock: they protect the log, whatever
    /// the time scale of the node clock.
    limiter: RateLimiter<LogKey>,
    started: Instant,
    names: FrameNames,
    last_level: Level,
    estimate_said: Option<EstimateStatus>,
}

impl<'a> LoopState<'a> {
    /// A new life's state; says on `path_status` what the node starts with.
    pub(super) fn start(
        node: &'a mut RosNode,
        logic: &'a Mutex<GuidanceLogic>,
        io: &'a GuidanceIo,
    ) -> Self {
        let fqn = node.fully_qualified_name();
        let start_status = {
            let g = lock(logic);
            match g.mission() {
                Mission::Waiting => convert::PathState::Waiting,
                _ => convert::PathState::Accepted(g.config().path_ne().map_or(0, |p| p.len() / 2)),
            }
        };
        io.tally.check(
            "path_status",
            io.path_status
                .publish(convert::path_status(&fqn, None, &start_status)),
        );
        Self {
            node,
            logic,
            io,
            diag_name: format!("{fqn}: adaptive LOS guidance"),
            fqn,
            limiter: RateLimiter::new(DROP_LOG_PERIOD_S),
            started: Instant::now(),
            names: FrameNames::default(),
            last_level: Level::Ok,
            estimate_said: None,
        }
    }

    fn wall_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// The log lines of the logic's answer to one input (rate limited).
    fn log_answer<T>(&mut self, result: &Result<T, NoStep>, events: Vec<NodeEvent>) {
        let wall_s = self.wall_s();
        log_input(self.node, &mut self.limiter, wall_s, result, events);
    }

    /// A position handed to the logic through `feed`, with its stamp and
    /// the wall time its age is judged at.
    fn step<M>(
        &mut self,
        msg: M,
        stamp: Time,
        feed: impl FnOnce(&mut GuidanceLogic, &M, f64) -> Result<AnyOutput, NoStep>,
    ) -> Stepped {
        let (now, judged_s) = (now_s(self.node), self.wall_s());
        let result = feed(&mut lock(self.logic), &msg, now);
        Stepped {
            result,
            stamp,
            judged_s,
        }
    }

    pub(super) fn on_position(&mut self, msg: Received<PointStamped>) -> Option<Stepped> {
        let msg = self.received(Input::Position, msg)?;
        self.names.saw_world(&msg.header.frame_id);
        let stamp = msg.header.stamp;
        Some(self.step(msg, stamp, convert::feed_position))
    }

    pub(super) fn on_odometry(&mut self, msg: Received<Odometry>) -> Option<Stepped> {
        let msg = self.received(Input::Position, msg)?;
        self.names.saw_world(&msg.header.frame_id);
        let stamp = msg.header.stamp;
        Some(self.step(msg, stamp, convert::feed_odometry))
    }

    pub(super) fn on_fix(&mut self, msg: Received<NavSatFix>) -> Option<Stepped> {
        let msg = self.received(Input::Position, msg)?;
        let stamp = msg.header.stamp;
        Some(self.step(msg, stamp, convert::feed_fix))
    }

    pub(super) fn on_heading(&mut self, msg: Received<Float64>) {
        let Some(msg) = self.received(Input::Heading, msg) else {
            return;
        };
        let result = convert::feed_heading(&mut lock(self.logic), &msg, now_s(self.node));
        self.log_answer(&result, Vec::new());
    }

    pub(super) fn on_imu(&mut self, msg: Received<Imu>) {
        let Some(msg) = self.received(Input::Heading, msg) else {
            return;
        };
        let result = convert::feed_imu(&mut lock(self.logic), &msg, now_s(self.node));
        self.log_answer(&result, Vec::new());
    }

    pub(super) fn on_velocity(&mut self, msg: Received<TwistStamped>) {
        let Some(msg) = self.received(Input::RelativeVelocity, msg) else {
            return;
        };
        self.names.saw_body(&msg.header.frame_id);
        let result = convert::feed_velocity(&mut lock(self.logic), &msg, now_s(self.node));
        self.log_answer(&result, Vec::new());
    }

    /// A `guidance/path` message, from either subscription: handed to the
    /// node logic, set through the parameters (so that `waypoints` always
    /// shows the path in force), acknowledged on `path_status`. A path is
    /// taken in every lifecycle state: it is configuration.
    pub(super) fn on_path(&mut self, msg: Received<PathMsg>) {
        let Some(msg) = self.received(Input::Path, msg) else {
            return;
        };
        let change = {
            let mut g = lock(self.logic);
            let world = g.config().default_world_frame;
            g.path_change(
                msg.header.stamp.to_nanos() as f64 * 1e-9,
                convert::path_waypoints(&msg, world),
            )
        };
        let applied =
            change.and_then(|c| c.map_or(Ok(None), |c| self.node.set_params(&c).map(Some)));
        let state = match applied {
            Ok(None) => return,
            Ok(Some(())) => {
                self.node.log(
                    LogLevel::Info,
                    &format!(
                        "new path with {} waypoints: the particle restarts at the first",
                        msg.poses.len()
                    ),
                );
                convert::PathState::Accepted(msg.poses.len())
            }
            Err(e) => {
                self.node.log(
                    LogLevel::Warn,
                    &format!("rejected path: {e}; keeping the old one"),
                );
                convert::PathState::Rejected(e.to_string())
            }
        };
        self.io.tally.check(
            "path_status",
            self.io
                .path_status
                .publish(convert::path_status(&self.fqn, Some(&msg), &state)),
        );
    }

    /// The transient-local path reader, once a latched writer of the path
    /// is discovered: `Ok(None)` while there is none.
    ///
    /// # Errors
    /// The discovery lookup or the reader failed.
    pub(super) fn latched_path_reader(
        &mut self,
    ) -> Result<Option<&'a Subscription<PathMsg>>, RosError> {
        if !self.node.latched_writer_seen(topics::PATH.name)? {
            return Ok(None);
        }
        let sub = self.node.create_subscription(
            topics::PATH.name,
            adaptive_los_ros::qos::latched_subscription(),
        )?;
        Ok(Some(self.io.path_latched.get_or_init(|| sub)))
    }

    /// Once a second: the clock checks, the diagnostics, the status line on
    /// a change of level, the counts of suppressed lines, `current/status`.
    pub(super) fn on_diagnostics_tick(&mut self) {
        if let Err(e) = self.node.follow_clock_if_needed() {
            self.node.log(
                LogLevel::Error,
                &format!("use_sim_time: cannot follow /clock: {e}"),
            );
        }
        let node = &*self.node;
        let now = now_s(node);
        let wall_s = self.wall_s();
        let mut report = {
            let mut g = lock(self.logic);
            g.on_clock(node.use_sim_time(), node.clock().sim_updates(), wall_s);
            g.report(now)
        };
        report.values.push((
            "publish_failures".to_string(),
            self.io.tally.failures().to_string(),
        ));
        report.values.push((
            "upstream_log_lines_suppressed".to_string(),
            super::super::cli::UPSTREAM_SUPPRESSED
                .load(std::sync::atomic::Ordering::Relaxed)
                .to_string(),
        ));
        if report.level != self.last_level {
            // Waiting for sensors that never spoke yet is how every start begins.
            let level = if report.only_waiting {
                LogLevel::Info
            } else {
                ros_level(report.level)
            };
            node.log(
                level,
                &format!("status {:?}: {}", report.level, report.message),
            );
            self.last_level = report.level;
        }
        for (key, n) in self.limiter.flush(wall_s) {
            match key {
                LogKey::Dropped(input, reason) => node.log(
                    LogLevel::Warn,
                    &format!(
                        "dropped {n} more {input} messages ({}) in the last {DROP_LOG_PERIOD_S} s",
                        reason.key()
                    ),
                ),
                LogKey::ReceiveError(input) => node.log(
                    LogLevel::Warn,
                    &format!(
                        "{n} more {input} messages could not be received in the last {DROP_LOG_PERIOD_S} s"
                    ),
                ),
                LogKey::Event(_) => {}
            }
        }
        self.io.tally.check(
            "/diagnostics",
            self.io.diagnostics.publish(convert::diagnostic_array(
                &self.diag_name,
                &report,
                node.now_or_zero(),
            )),
        );
        self.publish_estimate();
    }

    /// Publishes a step's references (unless the node stopped between the
    /// judgement and now: they would answer a position as old as the
    /// stop), `current/status` on a change of the estimate's status,
    /// `path_status` at the end of the route, and the step's log lines.
    pub(super) fn answer(&mut self, stepped: Stepped) {
        let Stepped {
            mut result,
            stamp,
            judged_s,
        } = stepped;
        let (events, frame) = {
            let mut g = lock(self.logic);
            if result.is_ok() {
                if let Err(late) = g.check_answer_delay(self.wall_s() - judged_s) {
                    result = Err(late);
                }
            }
            (g.take_events(), g.config().output_frame)
        };
        match &result {
            Ok(out) => {
                self.io.publish(out, stamp, frame, &self.names);
                // current/status on a change of the law's status here, and
                // once a second with the diagnostics: not a string per step.
                let status = out.adaptive().map(|a| a.estimate.status);
                if status != self.estimate_said {
                    self.estimate_said = status;
                    self.publish_estimate();
                }
            }
            Err(n) => log::trace!("no step: {n:?}"),
        }
        if events.contains(&NodeEvent::RouteComplete) {
            self.io.tally.check(
                "path_status",
                self.io.path_status.publish(convert::path_status(
                    &self.fqn,
                    None,
                    &convert::PathState::Complete,
                )),
            );
        }
        self.log_answer(&result, events);
    }

    /// `guidance/current/status` as the node logic reports it now, if
    /// there is an estimate.
    fn publish_estimate(&self) {
        let (report, frame) = {
            let g = lock(self.logic);
            (g.estimate_report(now_s(self.node)), g.config().output_frame)
        };
        if let Some(e) = report {
            self.io.tally.check(
                "current/status",
                self.io
                    .current_status
                    .publish(convert::estimate_status(&self.fqn, &e, frame)),
            );
        }
    }

    /// The message of one receive, or `None` when the middleware failed to
    /// deliver it: counted in the diagnostics and logged (rate limited), never
    /// dropped in silence.
    fn received<M>(&mut self, input: Input, msg: Received<M>) -> Option<M> {
        let wall_s = self.wall_s();
        let (node, logic, limiter) = (&*self.node, self.logic, &mut self.limiter);
        match msg {
            Ok((m, info)) => {
                let now = now_s(node);
                let mut g = lock(logic);
                g.on_clock(node.use_sim_time(), node.clock().sim_updates(), wall_s);
                let ours = g.on_source(
                    input,
                    info.publisher_gid().to_bytes16(),
                    info.sequence_number(),
                    now,
                );
                // How long the sample was on its way, on the two wall clocks
                // (not every middleware gives a source timestamp).
                let delay_s = info.source_timestamp().and_then(|sent| {
                    let now_ns = std::time::SystemTime::now()
                        .duration_since(std::time::UNIX_EPOCH)
                        .ok()?
                        .as_nanos();
                    Some((i128::try_from(now_ns).ok()? - i128::from(sent.to_nanos())) as f64 * 1e-9)
                });
                match delay_s {
                    Some(d) if ours && input == Input::Position => {
                        match g.check_queued(d, wall_s, now) {
                            Ok(()) => Some(m),
                            Err(no) => {
                                drop(g);
                                log_input(node, limiter, wall_s, &Err::<(), _>(no), Vec::new());
                                None
                            }
                        }
                    }
                    _ => ours.then_some(m),
                }
            }
            Err(e) => {
                lock(logic).on_receive_error(input);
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
}
