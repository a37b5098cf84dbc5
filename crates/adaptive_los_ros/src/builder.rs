//! Creating a ROS 2 node from parsed command-line arguments, with working
//! parameter services, a sim-time-aware clock and background tasks.
//!
//! ```no_run
//! # async fn demo() -> Result<(), adaptive_los_ros::RosError> {
//! use adaptive_los_ros::{msg::Float64, qos, NodeBuilder, ParamValue, RosArgs};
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
//! The validator runs on every initial value and on every value of a set
//! (`ros2 param set`, `rclpy` `set_parameters`); its `Err(reason)` is sent
//! back as `successful=False, reason`. `on_set` then gets the whole batch
//! (one parameter for `set_parameters`, all of them for
//! `set_parameters_atomically`) and may refuse it as a whole. Remote sets
//! cannot change a parameter's type (as in `rcl`), so setting a double
//! parameter to `5` (an integer) is rejected: use `5.0`. The services are
//! ours ([`super::param_server`]), not `ros2-client`'s.

use ros2_client::{NodeName, NodeOptions};

use super::args::RosArgs;
use super::context::context_from_env;
use super::error::RosError;
use super::middleware::{BackendError, Context, Node};
use super::node::RosNode;
use super::param_server::{ParamCallback, ParamStore, USE_SIM_TIME};
use adaptive_los_params::{Descriptor, ParamError, ParamValue};

/// A check of one value: `Err(reason)` rejects it.
pub type ParamCheck = Box<dyn Fn(&str, &ParamValue) -> Result<(), ParamError> + Send + Sync>;

/// Initial `(name, value)` pairs and the names of unused overrides.
type InitialParams = (Vec<(String, ParamValue)>, Vec<String>);

/// Builder for a [`RosNode`].
pub struct NodeBuilder {
    args: RosArgs,
    declared: Vec<(String, ParamValue, Descriptor)>,
    validator: Option<ParamCheck>,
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
    pub fn declare(self, name: &str, default: impl Into<ParamValue>) -> NodeBuilder {
        self.declare_with(name, default, Descriptor::default())
    }

    /// Declare a parameter with its default value and what
    /// `describe_parameters` tells of it.
    pub fn declare_with(
        mut self,
        name: &str,
        default: impl Into<ParamValue>,
        descriptor: Descriptor,
    ) -> NodeBuilder {
        let default = default.into();
        match self.declared.iter_mut().find(|(n, _, _)| n == name) {
            Some(slot) => *slot = (name.to_string(), default, descriptor),
            None => self.declared.push((name.to_string(), default, descriptor)),
        }
        self
    }

    /// Validate each value (initial and set ones). `use_sim_time` is
    /// checked by the store itself (must be a bool) and never reaches it.
    pub fn validator(
        mut self,
        f: impl Fn(&str, &ParamValue) -> Result<(), ParamError> + Send + Sync + 'static,
    ) -> NodeBuilder {
        self.validator = Some(Box::new(f));
        self
    }

    /// Called with each set (after the validator passed every value), as
    /// one batch to take whole or refuse; not called for the initial
    /// values, which the caller read from the same arguments.
    pub fn on_set(
        mut self,
        f: impl Fn(&[(String, ParamValue)]) -> Result<(), ParamError> + Send + Sync + 'static,
    ) -> NodeBuilder {
        self.on_set = Some(Box::new(f));
        self
    }

    /// Allow parameters that were not declared (from overrides); they are
    /// declared with the override's value. Default `false`.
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
    /// by the node's background task ([`RosNode::spawn_background_tokio`]).
    pub fn parameter_services(mut self, enable: bool) -> NodeBuilder {
        self.parameter_services = enable;
        self
    }

    /// Use this context instead of one from the environment (e.g. several
    /// nodes in one participant).
    pub fn context(mut self, context: impl Into<Context>) -> NodeBuilder {
        self.context = Some(context.into());
        self
    }

    /// The initial parameter values (defaults with overrides applied) and
    /// the names of ignored overrides.
    fn initial_params(&self) -> Result<InitialParams, RosError> {
        let mut params: Vec<(String, ParamValue)> = self
            .declared
            .iter()
            .map(|(n, v, _)| (n.clone(), v.clone()))
            .collect();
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
                    validate(name, value).map_err(|e| RosError::Parameter {
                        name: name.clone(),
                        reason: e.to_string(),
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

        let context = match self.context {
            Some(c) => c,
            None => context_from_env(self.args.enclave.as_deref())?,
        };
        let node_name = NodeName::new(&self.args.namespace, &self.args.node_name).map_err(|e| {
            RosError::Node {
                node: fqn.clone(),
                source: e.into(),
            }
        })?;
        let node =
            new_node(&context, node_name, enable_rosout).map_err(|source| RosError::Node {
                node: fqn.clone(),
                source,
            })?;

        let descriptors: std::collections::BTreeMap<String, Descriptor> =
            self.declared.into_iter().map(|(n, _, d)| (n, d)).collect();
        let declared = params
            .into_iter()
            .filter(|(n, _)| n != USE_SIM_TIME)
            .map(|(n, v)| {
                let d = descriptors.get(&n).cloned().unwrap_or_default();
                (n, v, d)
            })
            .collect();
        let callback = combine(self.validator, self.on_set);
        let store = ParamStore::new(declared, use_sim_time, callback);
        let mut ros_node = RosNode::new(
            node,
            context,
            self.args,
            use_sim_time,
            unused,
            store,
            self.parameter_services,
        )?;
        if use_sim_time {
            ros_node.subscribe_clock_at_start()?;
        }
        Ok(ros_node)
    }
}

/// A node on `context`: our own parameter services replace ros2-client's
/// on both backends; on Zenoh our own `/rosout` writer too (ros2-client's
/// names records by the base name and stamps them with the wall clock; rcl
/// uses `namespace.name` and the node's clock).
fn new_node(context: &Context, name: NodeName, enable_rosout: bool) -> Result<Node, BackendError> {
    let options = NodeOptions::new().start_parameter_services(false);
    match context {
        Context::Dds(c) => c
            .new_node(name, options.enable_rosout(enable_rosout))
            .map(Node::Dds)
            .map_err(BackendError::from),
        #[cfg(feature = "zenoh")]
        Context::Zenoh(c) => {
            let node = c
                .new_node(name, options.enable_rosout(false))
                .map_err(BackendError::from)?;
            let rosout = if enable_rosout {
                let qos = super::qos::rosout();
                let name = ros2_client::Name::parse("/rosout").map_err(BackendError::from)?;
                use super::msg::{RosMessage, RosoutLog};
                ros2_client::zenoh::register_type_hash(
                    &RosoutLog::type_name().dds_msg_type(),
                    &RosoutLog::type_hash(),
                )
                .map_err(|e| RosError::TypeHash {
                    type_name: RosoutLog::ros_type_string(),
                    reason: e.to_string(),
                })?;
                let topic = node.create_topic(&name, RosoutLog::type_name(), &qos);
                Some(node.create_publisher(&topic, Some(qos)).map_err(|source| {
                    RosError::Create {
                        what: "/rosout writer".to_string(),
                        source,
                    }
                })?)
            } else {
                None
            };
            let (alive, ended) = tokio::sync::oneshot::channel();
            Ok(Node::Zenoh(Box::new(super::middleware::ZenohNode {
                node,
                rosout,
                _alive: alive,
                ended: Some(ended),
            })))
        }
    }
}

/// The store's set callback: every value through the validator, then the
/// batch through `on_set`.
fn combine(validator: Option<ParamCheck>, on_set: Option<ParamCallback>) -> Option<ParamCallback> {
    if validator.is_none() && on_set.is_none() {
        return None;
    }
    Some(Box::new(move |changes: &[(String, ParamValue)]| {
        if let Some(v) = &validator {
            for (name, value) in changes {
                v(name, value)?;
            }
        }
        match &on_set {
            Some(f) => f(changes),
            None => Ok(()),
        }
    }))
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
