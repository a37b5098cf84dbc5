//! [`RosNode`]: a node of either middleware ([`super::middleware`]) with
//! its arguments, a sim-time-aware clock, parameters, `/rosout` and its
//! background tasks. Built by [`NodeBuilder`](super::NodeBuilder).

use std::future::Future;

use super::middleware::{Context, Node, Publisher, Rmw, Subscription};

use super::args::RosArgs;
use super::clock::{run_clock_feed, NodeClock};
use super::endpoints::{create_publisher, create_subscription};
use super::error::RosError;
use super::msg::{Clock, RosMessage, Time};
use super::param_server::{ParamServices, ParamStore, Parameters, SetBy};
use super::qos::{self, QosProfile};
use adaptive_los_params::{ParamError, ParamValue};

pub use super::param_server::USE_SIM_TIME;

/// A node with its arguments, clock and `/clock` feed.
pub struct RosNode {
    node: Node,
    context: Context,
    args: RosArgs,
    clock: NodeClock,
    /// The `/clock` subscription, until [`RosNode::background`] takes it.
    clock_subscription: Option<Subscription<Clock>>,
    /// A `/clock` subscription exists (made at start or later).
    follows_clock: bool,
    /// The feed of a subscription made after start-up.
    late_clock_feed: Option<tokio::task::JoinHandle<()>>,
    background_taken: bool,
    unused_overrides: Vec<String>,
    params: Parameters,
    /// The parameter services, until [`RosNode::background`] takes them.
    param_services: Option<ParamServices>,
    logger_name: String,
    /// Per topic, the discovery generation at which a look for a latched
    /// writer found none ([`RosNode::latched_writer_seen`]).
    latched_looks: std::sync::Mutex<std::collections::BTreeMap<String, u64>>,
}

impl RosNode {
    pub(super) fn new(
        mut node: Node,
        context: Context,
        args: RosArgs,
        use_sim_time: bool,
        unused_overrides: Vec<String>,
        store: ParamStore,
        parameter_services: bool,
    ) -> Result<RosNode, RosError> {
        let clock = NodeClock::new(use_sim_time);
        let fqn = args.fully_qualified_name();
        let args_logger = args.logger_name();
        let params = Parameters::new(&mut node, &context, &fqn, store)?;
        let param_services = if parameter_services {
            Some(ParamServices::new(
                &mut node,
                params.clone(),
                clock.clone(),
            )?)
        } else {
            None
        };
        Ok(RosNode {
            node,
            context,
            args,
            clock,
            clock_subscription: None,
            follows_clock: false,
            late_clock_feed: None,
            background_taken: false,
            unused_overrides,
            params,
            param_services,
            logger_name: args_logger,
            latched_looks: Default::default(),
        })
    }

    /// The `/clock` subscription of a node started with `use_sim_time`,
    /// fed by [`RosNode::background`].
    pub(super) fn subscribe_clock_at_start(&mut self) -> Result<(), RosError> {
        self.clock_subscription = Some(self.subscribe_clock()?);
        Ok(())
    }

    /// The underlying node.
    pub fn node(&self) -> &Node {
        &self.node
    }

    /// The underlying node, mutably (to create services, actions, …).
    pub fn node_mut(&mut self) -> &mut Node {
        &mut self.node
    }

    /// The context (DDS participant or Zenoh session) of this node.
    pub fn context(&self) -> &Context {
        &self.context
    }

    /// The middleware this node runs on.
    pub fn rmw(&self) -> Rmw {
        self.context.rmw()
    }

    /// The parsed arguments.
    pub fn args(&self) -> &RosArgs {
        &self.args
    }

    /// Node base name.
    pub fn name(&self) -> &str {
        &self.args.node_name
    }

    /// Node namespace.
    pub fn namespace(&self) -> &str {
        &self.args.namespace
    }

    /// Fully qualified node name.
    pub fn fully_qualified_name(&self) -> String {
        self.args.fully_qualified_name()
    }

    /// Overrides for parameters this node did not declare (ignored).
    pub fn unused_overrides(&self) -> &[String] {
        &self.unused_overrides
    }

    /// Resolve a topic name (namespace, `~`, remaps) to an absolute name.
    pub fn resolve_topic(&self, name: &str) -> Result<String, RosError> {
        Ok(self.args.resolve_topic(name)?)
    }

    /// Publisher on `topic` (resolved with [`RosNode::resolve_topic`]).
    pub fn create_publisher<M: RosMessage>(
        &mut self,
        topic: &str,
        qos: QosProfile,
    ) -> Result<Publisher<M>, RosError> {
        let topic = self.resolve_topic(topic)?;
        create_publisher(&self.context, &mut self.node, &topic, qos)
    }

    /// Subscription on `topic` (resolved with [`RosNode::resolve_topic`]).
    pub fn create_subscription<M: RosMessage>(
        &mut self,
        topic: &str,
        qos: QosProfile,
    ) -> Result<Subscription<M>, RosError> {
        let topic = self.resolve_topic(topic)?;
        create_subscription(&mut self.node, &topic, qos)
    }

    /// Whether a transient-local ("latched") writer of `topic` has been
    /// discovered. A transient-local reader is best made only then: Fast
    /// DDS logs an "incompatible QoS ... DURABILITY" WARN on the side of a
    /// volatile writer (rclpy's default) for every transient-local reader
    /// it meets. On Zenoh durability never mismatches, so the answer is
    /// always yes.
    ///
    /// Cheap to poll: while nothing in the participant's discovery data
    /// changed since a look that found none, no look is made (a fleet's
    /// container polls for each of its nodes).
    pub fn latched_writer_seen(&self, topic: &str) -> Result<bool, RosError> {
        let topic = self.resolve_topic(topic)?;
        let generation = self.context.discovered_writers_generation();
        let mut looks = self.latched_looks.lock().unwrap_or_else(|e| e.into_inner());
        if generation.is_some() && looks.get(&topic).copied() == generation {
            return Ok(false);
        }
        let seen = self.context.latched_writer_seen(&topic);
        match generation {
            Some(g) if !seen => {
                looks.insert(topic, g);
            }
            _ => {
                looks.remove(&topic);
            }
        }
        Ok(seen)
    }

    /// Current value of a parameter.
    pub fn param(&self, name: &str) -> Option<ParamValue> {
        self.params.get(name)
    }

    fn typed<T>(
        &self,
        name: &str,
        what: &str,
        f: impl Fn(&ParamValue) -> Option<T>,
    ) -> Result<T, RosError> {
        let value = self.param(name).ok_or_else(|| RosError::Parameter {
            name: name.to_string(),
            reason: "not declared".to_string(),
        })?;
        f(&value).ok_or_else(|| RosError::Parameter {
            name: name.to_string(),
            reason: format!("expected {what}, found {} {value}", value.type_name()),
        })
    }

    /// A double parameter (integers are widened).
    pub fn param_f64(&self, name: &str) -> Result<f64, RosError> {
        self.typed(name, "a double", ParamValue::as_f64)
    }

    /// An integer parameter.
    pub fn param_i64(&self, name: &str) -> Result<i64, RosError> {
        self.typed(name, "an integer", ParamValue::as_i64)
    }

    /// A bool parameter.
    pub fn param_bool(&self, name: &str) -> Result<bool, RosError> {
        self.typed(name, "a bool", ParamValue::as_bool)
    }

    /// A string parameter.
    pub fn param_string(&self, name: &str) -> Result<String, RosError> {
        self.typed(name, "a string", |v| v.as_str().map(str::to_string))
    }

    /// A double-array parameter (integer arrays are widened).
    pub fn param_f64_array(&self, name: &str) -> Result<Vec<f64>, RosError> {
        self.typed(name, "a double array", ParamValue::as_f64_array)
    }

    /// Set a parameter locally, through the same callback as a remote set
    /// (types may widen and read-only parameters change: it is the node's
    /// own decision); publishes a parameter event.
    ///
    /// # Errors
    /// The reason the value is refused; nothing changes then.
    pub fn set_param(&self, name: &str, value: impl Into<ParamValue>) -> Result<(), ParamError> {
        let now = self.clock().now_secs().unwrap_or(0.0);
        self.params
            .set(&[(name.to_string(), value.into())], SetBy::Local, now)
    }

    /// Sets several parameters as one change (all or none), as
    /// `set_parameters_atomically` would.
    ///
    /// # Errors
    /// The reason the change is refused; nothing changes then.
    pub fn set_params(&self, changes: &[(String, ParamValue)]) -> Result<(), ParamError> {
        let now = self.clock().now_secs().unwrap_or(0.0);
        self.params.set(changes, SetBy::Local, now)
    }

    /// Does the node use sim time (`use_sim_time` parameter, read now)?
    pub fn use_sim_time(&self) -> bool {
        self.param(USE_SIM_TIME)
            .and_then(|v| v.as_bool())
            .unwrap_or(false)
    }

    /// The node's clock handle, with its mode synchronised from the current
    /// `use_sim_time` parameter. Clones keep the mode they last saw until
    /// this (or [`RosNode::now`]) is called again.
    pub fn clock(&self) -> NodeClock {
        self.clock.set_use_sim_time(self.use_sim_time());
        self.clock.clone()
    }

    /// The current node time (`None` while waiting for `/clock` in sim time).
    pub fn now(&self) -> Option<Time> {
        self.clock().now()
    }

    /// Log to the console and `/rosout` (if enabled), under the node's
    /// logger name (`vessel.los_guidance`), if the node's log level lets
    /// `level` through (`--log-level`, `RUST_LOG`), as rcl does for both.
    pub fn log(&self, level: ros2_client::ros2::LogLevel, message: &str) {
        use ros2_client::ros2::LogLevel;
        let lvl = match level {
            LogLevel::Fatal | LogLevel::Error => log::Level::Error,
            LogLevel::Warn => log::Level::Warn,
            LogLevel::Info => log::Level::Info,
            LogLevel::Debug => log::Level::Debug,
        };
        if !log::log_enabled!(lvl) {
            return;
        }
        log::log!(lvl, "[{}] {message}", self.logger_name);
        self.node.rosout(
            self.now_or_wall(),
            level,
            &self.logger_name,
            message,
            file!(),
            line!(),
        );
    }

    /// The node's logger name (`vessel.los_guidance`).
    pub fn logger_name(&self) -> &str {
        &self.logger_name
    }

    /// [`RosNode::now`], or zero time before the sim clock started.
    pub fn now_or_zero(&self) -> Time {
        self.clock().now_or_zero()
    }

    fn now_or_wall(&self) -> Time {
        self.now().unwrap_or_else(Time::now)
    }

    fn subscribe_clock(&mut self) -> Result<Subscription<Clock>, RosError> {
        let topic = self.args.resolve_topic("/clock")?;
        let sub = create_subscription::<Clock>(&mut self.node, &topic, qos::clock_subscription())?;
        self.follows_clock = true;
        Ok(sub)
    }

    /// Subscribes `/clock` if `use_sim_time` was switched on after start-up
    /// and no subscription exists yet, and feeds the clock from it on the
    /// current tokio runtime. Cheap otherwise; call it now and then (the
    /// nodes do, once a second).
    ///
    /// Like rclpy's time source, a node subscribes `/clock` only while it
    /// needs it: on a shared domain every `/clock` reader is matched with
    /// every `/clock` writer, and that meta-traffic grows with the square
    /// of the fleet (BENCHMARKS.md, "Fleet").
    ///
    /// # Errors
    /// The subscription cannot be created, or no tokio runtime is running.
    pub fn follow_clock_if_needed(&mut self) -> Result<(), RosError> {
        if self.follows_clock || !self.use_sim_time() {
            return Ok(());
        }
        let handle = tokio::runtime::Handle::try_current().map_err(|_| RosError::NoRuntime)?;
        let sub = self.subscribe_clock()?;
        log::info!(
            "{}: use_sim_time on: following /clock",
            self.fully_qualified_name()
        );
        self.late_clock_feed = Some(handle.spawn(run_clock_feed(sub, self.clock.clone())));
        Ok(())
    }

    /// The background work of this node as one future: `ros2-client`'s
    /// spinner (DDS discovery; nothing on Zenoh), our parameter services
    /// and, with `use_sim_time` at start, the `/clock` feed. It ends when the node is dropped. Can be
    /// taken only once.
    pub fn background(&mut self) -> Result<impl Future<Output = ()> + Send + 'static, RosError> {
        let fqn = self.fully_qualified_name();
        if self.background_taken {
            return Err(RosError::AlreadyStarted(fqn));
        }
        self.background_taken = true;
        let clock_subscription = self.clock_subscription.take();
        let services = self.param_services.take();
        let spin = self
            .node
            .background(&fqn)
            .map_err(|source| RosError::Create {
                what: format!("spinner for {fqn}"),
                source,
            })?;
        let clock = self.clock.clone();
        Ok(async move {
            let feed = async move {
                match clock_subscription {
                    Some(sub) => run_clock_feed(sub, clock).await,
                    None => futures::future::pending().await,
                }
            };
            let serve = async move {
                match services {
                    Some(s) => s.serve().await,
                    None => futures::future::pending().await,
                }
            };
            futures::pin_mut!(spin, feed, serve);
            // The spinner ends when the node is dropped; the feed and the
            // services with it.
            futures::future::select(spin, futures::future::select(feed, serve)).await;
        })
    }

    /// Run [`RosNode::background`] as a task on the current tokio runtime.
    pub fn spawn_background_tokio(&mut self) -> Result<tokio::task::JoinHandle<()>, RosError> {
        let handle = tokio::runtime::Handle::try_current().map_err(|_| RosError::NoRuntime)?;
        let fut = self.background()?;
        Ok(handle.spawn(fut))
    }

    /// Orderly shutdown: drop the node (which tells the spinner to stop),
    /// wait up to 2 s for the background task from
    /// [`RosNode::spawn_background_tokio`] to end, then drop the context.
    ///
    /// Drop your publishers and subscriptions *before* calling this: RustDDS
    /// logs errors for entities removed after their participant stopped,
    /// which is also what happens when a runtime drops a still-running
    /// spinner at exit.
    pub async fn shutdown(self, background: tokio::task::JoinHandle<()>) {
        let fqn = self.fully_qualified_name();
        let RosNode {
            node,
            context,
            late_clock_feed,
            clock_subscription,
            params,
            param_services,
            ..
        } = self;
        if let Some(feed) = late_clock_feed {
            // Its subscription goes before the participant.
            feed.abort();
            super::shutdown::reap(feed, "the late /clock feed").await;
        }
        // Every entity goes before the participant (fields left to the end
        // of this function would outlive `context`).
        drop((clock_subscription, params, param_services));
        drop(node);
        if tokio::time::timeout(std::time::Duration::from_secs(2), background)
            .await
            .is_err()
        {
            log::warn!("{fqn}: spinner did not stop within 2 s");
        }
        drop(context);
    }

    /// Run [`RosNode::background`] on a new OS thread.
    pub fn spawn_background_thread(&mut self) -> Result<std::thread::JoinHandle<()>, RosError> {
        let fut = self.background()?;
        std::thread::Builder::new()
            .name(format!(
                "spin{}",
                self.fully_qualified_name().replace('/', "_")
            ))
            .spawn(move || futures::executor::block_on(fut))
            .map_err(|source| RosError::Io {
                what: "cannot start spinner thread".to_string(),
                source,
            })
    }
}
