//! Creating a ROS 2 node from parsed command-line arguments, with working
//! parameter services, a sim-time-aware clock and background tasks.
//!
//! ```no_run
//! # async fn demo() -> Result<(), adaptive_los::ros::RosError> {
//! use adaptive_los::ros::{msg::Float64, qos, NodeBuilder, ParamValue, RosArgs};
//!
//! let args = RosArgs::from_env("guidance", "/")?;
//! let mut node = NodeBuilder::new(args)
//!     .declare("gain", 2.0)
//!     .validator(|name, value| match (name, value.as_f64()) {
//!         ("gain", Some(g)) if g > 0.0 => Ok(()),
//!         ("gain", _) => Err("gain must be a positive number".into()),
//!         _ => Ok(()),
//!     })
//!     .build()?;
//! let publisher = node.create_publisher::<Float64>("out", qos::publisher())?;
//! let _spinner = node.spawn_background_tokio()?;
//! publisher.publish(Float64 { data: node.param_f64("gain")? }).ok();
//! # Ok(()) }
//! ```
//!
//! Parameters: each declared parameter starts at its default, then takes
//! the command-line/params-file override (an integer override of a double
//! parameter is widened; other type changes are an error). Overrides of
//! undeclared names are ignored (listed in [`RosNode::unused_overrides`])
//! unless undeclared parameters are allowed. `use_sim_time` is built in.
//!
//! The validator runs on every initial value and on every remote set
//! (`ros2 param set`, `rclpy` `set_parameters`); its `Err(reason)` is sent
//! back as `successful=False, reason`. Remote sets cannot change a
//! parameter's type (`ros2-client` rule), so setting a double parameter
//! to `5` (an integer) is rejected: use `5.0`.

use std::future::Future;

use ros2_client::{Context, Name, Node, NodeName, NodeOptions, Publisher, Subscription};

use super::args::RosArgs;
use super::clock::{run_clock_feed, NodeClock};
use super::context::context_from_env;
use super::error::RosError;
use super::msg::{Clock, RosMessage, Time};
use super::param::ParamValue;
use super::qos::{self, QosProfile};

/// Name of the built-in sim-time parameter.
pub const USE_SIM_TIME: &str = "use_sim_time";

/// A parameter validator or set action: `Err(reason)` rejects the value.
pub type ParamCallback = Box<dyn Fn(&str, &ParamValue) -> Result<(), String> + Send + Sync>;

/// Initial `(name, value)` pairs and the names of unused overrides.
type InitialParams = (Vec<(String, ParamValue)>, Vec<String>);

/// Builder for a [`RosNode`].
pub struct NodeBuilder {
    args: RosArgs,
    declared: Vec<(String, ParamValue)>,
    validator: Option<ParamCallback>,
    on_set: Option<ParamCallback>,
    allow_undeclared: bool,
    enable_rosout: Option<bool>,
    parameter_services: bool,
    context: Option<Context>,
}

impl NodeBuilder {
    /// A node named and configured by `args` (see [`RosArgs::parse`]).
    pub fn new(args: RosArgs) -> NodeBuilder {
        NodeBuilder {
            args,
            declared: Vec::new(),
            validator: None,
            on_set: None,
            allow_undeclared: false,
            enable_rosout: None,
            parameter_services: true,
            context: None,
        }
    }

    /// Declare a parameter with its default value.
    pub fn declare(mut self, name: &str, default: impl Into<ParamValue>) -> NodeBuilder {
        let default = default.into();
        match self.declared.iter_mut().find(|(n, _)| n == name) {
            Some(slot) => slot.1 = default,
            None => self.declared.push((name.to_string(), default)),
        }
        self
    }

    /// Validate parameter values (initial and remotely set ones).
    /// `use_sim_time` is checked by `ros2-client` itself (must be a bool) and
    /// never reaches the validator.
    pub fn validator(
        mut self,
        f: impl Fn(&str, &ParamValue) -> Result<(), String> + Send + Sync + 'static,
    ) -> NodeBuilder {
        self.validator = Some(Box::new(f));
        self
    }

    /// Called with each accepted value before it is stored, including the
    /// initial values at creation. An `Err` here also rejects the set, but
    /// prefer the validator for that.
    pub fn on_set(
        mut self,
        f: impl Fn(&str, &ParamValue) -> Result<(), String> + Send + Sync + 'static,
    ) -> NodeBuilder {
        self.on_set = Some(Box::new(f));
        self
    }

    /// Allow parameters that were not declared (from overrides or remote
    /// sets); they may then also change type. Default `false`.
    pub fn allow_undeclared(mut self, allow: bool) -> NodeBuilder {
        self.allow_undeclared = allow;
        self
    }

    /// Publish log messages on `/rosout` (default: on, unless
    /// `--disable-rosout-logs`).
    pub fn enable_rosout(mut self, enable: bool) -> NodeBuilder {
        self.enable_rosout = Some(enable);
        self
    }

    /// Offer the standard parameter services (default on). They are served
    /// by the spinner, so start one ([`RosNode::spawn_background_tokio`]).
    pub fn parameter_services(mut self, enable: bool) -> NodeBuilder {
        self.parameter_services = enable;
        self
    }

    /// Use this context instead of one from the environment (e.g. several
    /// nodes in one participant).
    pub fn context(mut self, context: Context) -> NodeBuilder {
        self.context = Some(context);
        self
    }

    /// The initial parameter values (defaults with overrides applied) and
    /// the names of ignored overrides.
    fn initial_params(&self) -> Result<InitialParams, RosError> {
        let mut params = self.declared.clone();
        let mut unused = Vec::new();
        for (name, value) in self.args.effective_params() {
            if name == USE_SIM_TIME && value.as_bool().is_none() {
                return Err(RosError::Parameter {
                    name,
                    reason: format!("must be a bool, got {} {value}", value.type_name()),
                });
            }
            match params.iter_mut().find(|(n, _)| *n == name) {
                Some((_, current)) => {
                    let value = value.coerce_like(current);
                    if !value.same_type(current) && *current != ParamValue::NotSet {
                        return Err(RosError::Parameter {
                            name,
                            reason: format!(
                                "expected a value of type {}, got {} {value}",
                                current.type_name(),
                                value.type_name()
                            ),
                        });
                    }
                    *current = value;
                }
                None if name == USE_SIM_TIME || self.allow_undeclared => params.push((name, value)),
                None => unused.push(name),
            }
        }
        Ok((params, unused))
    }

    /// Create the node (and a context from the environment, unless one was
    /// given). With `use_sim_time` also subscribes `/clock` (see
    /// [`RosNode::follow_clock_if_needed`] for a later switch).
    pub fn build(self) -> Result<RosNode, RosError> {
        let fqn = self.args.fully_qualified_name();
        let (params, unused) = self.initial_params()?;
        for name in &unused {
            log::warn!("{fqn}: ignoring override of undeclared parameter {name:?}");
        }
        if let Some(validate) = &self.validator {
            for (name, value) in &params {
                if name != USE_SIM_TIME {
                    validate(name, value).map_err(|reason| RosError::Parameter {
                        name: name.clone(),
                        reason,
                    })?;
                }
            }
        }
        let use_sim_time = params
            .iter()
            .find(|(n, _)| n == USE_SIM_TIME)
            .and_then(|(_, v)| v.as_bool())
            .unwrap_or(false);

        let enable_rosout = self.enable_rosout.or(self.args.rosout_logs).unwrap_or(true);
        let mut options = NodeOptions::new()
            .enable_rosout(enable_rosout)
            .start_parameter_services(self.parameter_services)
            .allow_undeclared_parameters(self.allow_undeclared);
        for (name, value) in &params {
            options = options.declare_parameter(name, value.clone().into());
        }
        if let Some(validate) = self.validator {
            options = options.parameter_validator(Box::new(move |name, value| {
                validate(name, &ParamValue::from(value))
            }));
        }
        if let Some(action) = self.on_set {
            options = options.parameter_set_action(Box::new(move |name, value| {
                action(name, &ParamValue::from(value))
            }));
        }

        let context = match self.context {
            Some(c) => c,
            None => context_from_env()?,
        };
        let node_name = NodeName::new(&self.args.namespace, &self.args.node_name).map_err(|e| {
            RosError::Node {
                node: fqn.clone(),
                reason: e.to_string(),
            }
        })?;
        let node = context.new_node(node_name, options).map_err(|e| match e {
            ros2_client::NodeCreateError::BadParameter(reason) => RosError::Node {
                node: fqn.clone(),
                reason: format!("parameter rejected: {reason}"),
            },
            other => RosError::Node {
                node: fqn.clone(),
                reason: other.to_string(),
            },
        })?;

        let mut ros_node = RosNode {
            node,
            context,
            args: self.args,
            clock: NodeClock::new(use_sim_time),
            clock_subscription: None,
            follows_clock: false,
            late_clock_feed: None,
            background_taken: false,
            unused_overrides: unused,
        };
        if use_sim_time {
            ros_node.clock_subscription = Some(ros_node.subscribe_clock()?);
        }
        Ok(ros_node)
    }
}

fn ros_name(topic: &str) -> Result<Name, RosError> {
    Name::parse(topic).map_err(|e| {
        RosError::Name(super::names::NameError {
            kind: "topic name",
            name: topic.to_string(),
            reason: e.to_string(),
        })
    })
}

/// Create a subscription on an already resolved, absolute topic name.
pub fn create_subscription<M: RosMessage>(
    node: &mut Node,
    topic: &str,
    qos: QosProfile,
) -> Result<Subscription<M>, RosError> {
    let what = || format!("subscription on {topic} ({})", M::ros_type_string());
    let t = node
        .create_topic(&ros_name(topic)?, M::type_name(), &qos)
        .map_err(|source| RosError::Create {
            what: what(),
            source,
        })?;
    node.create_subscription::<M>(&t, Some(qos))
        .map_err(|source| RosError::Create {
            what: what(),
            source,
        })
}

/// Create a publisher on an already resolved, absolute topic name, in
/// `context` (the node's own).
///
/// The writer's history is bounded by [`qos::WRITER_MAX_SAMPLES`]: RustDDS
/// 0.15 otherwise keeps up to 8192 samples per reliable writer whenever a
/// matched reader is best-effort or no reader is matched (neither ever
/// acknowledges), whatever the keep-last depth. `ros2-client`'s
/// [`QosProfile`] cannot carry `ResourceLimits`, but the writer inherits the
/// topic's QoS, so the topic is created here with them.
pub fn create_publisher<M: RosMessage>(
    context: &Context,
    node: &mut Node,
    topic: &str,
    qos: QosProfile,
) -> Result<Publisher<M>, RosError> {
    let what = || format!("publisher on {topic} ({})", M::ros_type_string());
    let create_error = |source: ros2_client::CreateError| RosError::Create {
        what: what(),
        source,
    };
    ros_name(topic)?;
    if !topic.starts_with('/') {
        return Err(RosError::Name(super::names::NameError {
            kind: "topic name",
            name: topic.to_string(),
            reason: "must be absolute (resolve it first)".to_string(),
        }));
    }
    // ROS 2's DDS name of a topic: "rt" + the absolute name.
    let dds_name = format!("rt{topic}");
    let t = context
        .domain_participant()
        .create_topic(
            dds_name,
            M::type_name().dds_msg_type(),
            &qos::writer_policies(&qos),
            rustdds::TopicKind::NoKey,
        )
        .map_err(|e| create_error(e.into()))?;
    node.create_publisher::<M>(&t, Some(qos))
        .map_err(create_error)
}

/// A `ros2_client::Node` with its arguments, clock and `/clock` feed.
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
}

impl RosNode {
    /// The underlying node.
    pub fn node(&self) -> &Node {
        &self.node
    }

    /// The underlying node, mutably (to create services, actions, …).
    pub fn node_mut(&mut self) -> &mut Node {
        &mut self.node
    }

    /// The context (DDS participant) of this node.
    pub fn context(&self) -> &Context {
        &self.context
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

    /// Current value of a parameter.
    pub fn param(&self, name: &str) -> Option<ParamValue> {
        self.node.get_parameter(name).map(ParamValue::from)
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

    /// Set a parameter locally, through the same rules and validator as a
    /// remote set; publishes a parameter event.
    pub fn set_param(&self, name: &str, value: impl Into<ParamValue>) -> Result<(), RosError> {
        self.node
            .set_parameter(name, value.into().into())
            .map_err(|reason| RosError::Parameter {
                name: name.to_string(),
                reason,
            })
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

    /// Log to `/rosout` (if enabled) and to the `log` crate.
    pub fn log(&self, level: ros2_client::ros2::LogLevel, message: &str) {
        use ros2_client::ros2::LogLevel;
        use ros2_client::RosoutRaw;
        let lvl = match level {
            LogLevel::Fatal | LogLevel::Error => log::Level::Error,
            LogLevel::Warn => log::Level::Warn,
            LogLevel::Info => log::Level::Info,
            LogLevel::Debug => log::Level::Debug,
        };
        log::log!(lvl, "[{}] {message}", self.fully_qualified_name());
        self.node.rosout_raw(
            self.now_or_wall(),
            level,
            self.name(),
            message,
            file!(),
            "",
            line!(),
        );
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
    /// spinner (discovery, parameter services) and, with `use_sim_time` at
    /// start, the `/clock` feed. It ends when the node is dropped. Can be
    /// taken only once.
    pub fn background(&mut self) -> Result<impl Future<Output = ()> + Send + 'static, RosError> {
        let fqn = self.fully_qualified_name();
        if self.background_taken {
            return Err(RosError::AlreadyStarted(fqn));
        }
        self.background_taken = true;
        let clock_subscription = self.clock_subscription.take();
        let spinner = self.node.spinner().map_err(|source| RosError::Create {
            what: format!("spinner for {fqn}"),
            source,
        })?;
        let clock = self.clock.clone();
        Ok(async move {
            let spin = async move {
                if let Err(e) = spinner.spin().await {
                    log::error!("{fqn}: spinner failed: {e}");
                }
            };
            match clock_subscription {
                Some(sub) => {
                    let feed = run_clock_feed(sub, clock);
                    futures::pin_mut!(spin, feed);
                    // The spinner ends when the node is dropped; stop the feed then.
                    futures::future::select(spin, feed).await;
                }
                None => spin.await,
            }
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
            ..
        } = self;
        if let Some(feed) = late_clock_feed {
            // Its subscription goes before the participant.
            feed.abort();
            let _ = feed.await;
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn builder(args: &[&str]) -> NodeBuilder {
        let mut argv = vec!["prog"];
        argv.extend_from_slice(args);
        NodeBuilder::new(RosArgs::parse(argv, "n", "/").unwrap())
    }

    #[test]
    fn initial_params_apply_overrides_with_widening() {
        let b = builder(&[
            "--ros-args",
            "-p",
            "gain:=3",
            "-p",
            "typo:=1",
            "-p",
            "use_sim_time:=true",
        ])
        .declare("gain", 2.0)
        .declare("name", "x");
        let (params, unused) = b.initial_params().unwrap();
        assert_eq!(
            params,
            vec![
                ("gain".to_string(), ParamValue::Double(3.0)),
                ("name".to_string(), ParamValue::String("x".into())),
                ("use_sim_time".to_string(), ParamValue::Bool(true)),
            ]
        );
        assert_eq!(unused, ["typo"]);
    }

    #[test]
    fn initial_params_reject_type_mismatch() {
        let b = builder(&["--ros-args", "-p", "gain:=abc"]).declare("gain", 2.0);
        let e = b.initial_params().unwrap_err().to_string();
        assert!(e.contains("gain") && e.contains("double"), "{e}");
        let b = builder(&["--ros-args", "-p", "use_sim_time:=1"]);
        assert!(b.initial_params().is_err());
    }

    #[test]
    fn undeclared_allowed() {
        let b = builder(&["--ros-args", "-p", "extra:=1"]).allow_undeclared(true);
        let (params, unused) = b.initial_params().unwrap();
        assert_eq!(params, vec![("extra".to_string(), ParamValue::Integer(1))]);
        assert!(unused.is_empty());
    }

    #[test]
    fn validator_rejects_initial_value_before_any_dds() {
        // Fails before a context would be created.
        let r = builder(&["--ros-args", "-p", "gain:=-1.0"])
            .declare("gain", 2.0)
            .validator(|_, v| {
                if v.as_f64().is_some_and(|g| g > 0.0) {
                    Ok(())
                } else {
                    Err("gain must be positive".into())
                }
            })
            .build();
        match r {
            Err(RosError::Parameter { name, reason }) => {
                assert_eq!(name, "gain");
                assert_eq!(reason, "gain must be positive");
            }
            Err(other) => panic!("unexpected error {other}"),
            Ok(_) => panic!("accepted an invalid value"),
        }
    }
}
