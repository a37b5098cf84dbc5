//! The node's parameters and the six `rcl_interfaces` parameter services,
//! served by us rather than by `ros2-client` (whose `describe_parameters`
//! answers "(description missing, not implemented)" and whose
//! `set_parameters_atomically` checks each value on its own):
//!
//! * every declared parameter carries its [`Descriptor`] (description with
//!   unit and equation, range, read-only flag);
//! * a set goes through one callback that checks the *combined*
//!   configuration and applies it or nothing (`set_parameters` does that for
//!   each parameter in order, `set_parameters_atomically` for all at once);
//! * remote sets keep a parameter's type (as `rcl` does: `5` for a double is
//!   refused) and leave read-only parameters alone;
//! * every accepted change is published on `/parameter_events`.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, MutexGuard};

use super::middleware::{Context, Node, Publisher, Server};
use futures::StreamExt;
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces::{
    DescribeParametersRequest, DescribeParametersResponse, GetParameterTypesRequest,
    GetParameterTypesResponse, GetParametersRequest, GetParametersResponse, ListParametersRequest,
    ListParametersResponse, ListParametersResult, SetParametersAtomicallyResponse,
    SetParametersRequest, SetParametersResponse,
};

use super::endpoints::{create_server, reply_or_refuse};
use super::error::RosError;
use super::msg::srv;
use super::msg::time_from_secs;
use super::qos;
use adaptive_los_params::{Descriptor, ParamError, ParamValue, Range};

/// Name of the built-in sim-time parameter.
pub const USE_SIM_TIME: &str = "use_sim_time";

/// Validates a batch of changes on the combined configuration and applies
/// it, or nothing: `Err(reason)` rejects the whole batch.
pub type ParamCallback =
    Box<dyn Fn(&[(String, ParamValue)]) -> Result<(), ParamError> + Send + Sync>;

/// The parameters of one node: values, descriptors and the set callback.
pub struct ParamStore {
    values: BTreeMap<String, ParamValue>,
    descriptors: BTreeMap<String, Descriptor>,
    on_set: Option<ParamCallback>,
}

/// Who asks for a change: a client through the services may not change a
/// type or a read-only parameter; the node itself (a new path on its topic)
/// may change any declared parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SetBy {
    /// `set_parameters` / `set_parameters_atomically`.
    Remote,
    /// The node's own code.
    Local,
}

impl ParamStore {
    /// A store with `declared` (name, value, descriptor) and `use_sim_time`.
    pub fn new(
        declared: Vec<(String, ParamValue, Descriptor)>,
        use_sim_time: bool,
        on_set: Option<ParamCallback>,
    ) -> ParamStore {
        let mut values = BTreeMap::new();
        let mut descriptors = BTreeMap::new();
        for (name, value, d) in declared {
            values.insert(name.clone(), value);
            descriptors.insert(name, d);
        }
        values.insert(USE_SIM_TIME.to_string(), ParamValue::Bool(use_sim_time));
        descriptors.insert(
            USE_SIM_TIME.to_string(),
            Descriptor {
                description: adaptive_los_params::USE_SIM_TIME_DESCRIPTION.to_string(),
                ..Descriptor::default()
            },
        );
        ParamStore {
            values,
            descriptors,
            on_set,
        }
    }

    /// The value of `name`.
    pub fn get(&self, name: &str) -> Option<&ParamValue> {
        self.values.get(name)
    }

    /// Every name, sorted.
    pub fn names(&self) -> impl Iterator<Item = &String> {
        self.values.keys()
    }

    /// `rcl_interfaces/ParameterDescriptor` of `name` (type `NOT_SET` and
    /// "unknown parameter" for an undeclared name).
    pub fn describe(&self, name: &str) -> raw::ParameterDescriptor {
        let Some(value) = self.values.get(name) else {
            return raw::ParameterDescriptor {
                name: name.to_string(),
                r#type: 0,
                description: "unknown parameter".to_string(),
                additional_constraints: String::new(),
                read_only: true,
                dynamic_typing: false,
                floating_point_range: vec![],
                integer_range: vec![],
            };
        };
        let d = self.descriptors.get(name).cloned().unwrap_or_default();
        let (floating_point_range, integer_range) = match d.range {
            Range::None => (vec![], vec![]),
            Range::Float { from, to } => (
                vec![raw::FloatingPointRange {
                    from_value: from,
                    to_value: to,
                    step: 0.0,
                }],
                vec![],
            ),
            Range::Integer { from, to } => (
                vec![],
                vec![raw::IntegerRange {
                    from_value: from,
                    to_value: to,
                    step: 0,
                }],
            ),
        };
        raw::ParameterDescriptor {
            name: name.to_string(),
            r#type: value.type_code(),
            description: d.description,
            additional_constraints: d.constraints,
            read_only: d.read_only,
            dynamic_typing: false,
            floating_point_range,
            integer_range,
        }
    }

    /// Takes `changes` all together or not at all. `use_sim_time` is
    /// handled here; the rest goes to the set callback as one batch.
    ///
    /// # Errors
    /// An undeclared name, a type change or a read-only parameter
    /// ([`SetBy::Remote`]), or the callback's reason.
    pub fn set(&mut self, changes: &[(String, ParamValue)], by: SetBy) -> Result<(), ParamError> {
        for (name, value) in changes {
            let current = self
                .values
                .get(name)
                .ok_or_else(|| ParamError::Unknown(name.clone()))?;
            if by == SetBy::Remote && !value.same_type(current) {
                return Err(ParamError::wrong_type(
                    name,
                    format!(
                        "of type {} (wrong parameter type: got {})",
                        current.type_name(),
                        value.type_name()
                    ),
                ));
            }
            let read_only = self.descriptors.get(name).is_some_and(|d| d.read_only);
            if by == SetBy::Remote && read_only && value != current {
                return Err(ParamError::Invalid(format!(
                    "parameter {name} is read-only: set it at start-up"
                )));
            }
            if name == USE_SIM_TIME && value.as_bool().is_none() {
                return Err(ParamError::wrong_type(name, "a bool"));
            }
        }
        let own: Vec<(String, ParamValue)> = changes
            .iter()
            .filter(|(n, _)| n != USE_SIM_TIME)
            .cloned()
            .collect();
        if let (Some(apply), false) = (&self.on_set, own.is_empty()) {
            apply(&own)?;
        }
        for (name, value) in changes {
            self.values.insert(name.clone(), value.clone());
        }
        Ok(())
    }
}

/// A locked store, whatever a panicking holder left behind (every mutation
/// is a whole-value assignment).
pub(crate) fn lock(store: &Mutex<ParamStore>) -> MutexGuard<'_, ParamStore> {
    store.lock().unwrap_or_else(|e| e.into_inner())
}

/// The parameter event of `changes` made to `node`.
fn event(node: &str, changes: &[(String, ParamValue)], stamp_s: f64) -> raw::ParameterEvent {
    raw::ParameterEvent {
        stamp: time_from_secs(stamp_s),
        node: node.to_string(),
        new_parameters: vec![],
        changed_parameters: changes
            .iter()
            .map(|(name, value)| raw::Parameter {
                name: name.clone(),
                value: crate::param::to_ros(value.clone()).into(),
            })
            .collect(),
        deleted_parameters: vec![],
    }
}

/// The store, and where its changes are announced.
#[derive(Clone)]
pub struct Parameters {
    store: Arc<Mutex<ParamStore>>,
    events: Arc<Publisher<raw::ParameterEvent>>,
    node: String,
}

impl Parameters {
    fn raw_values(&self, names: &[String]) -> Vec<raw::ParameterValue> {
        let store = lock(&self.store);
        names
            .iter()
            .map(|n| crate::param::to_ros(store.get(n).cloned().unwrap_or_default()).into())
            .collect()
    }

    fn type_codes(&self, names: &[String]) -> Vec<u8> {
        let store = lock(&self.store);
        names
            .iter()
            .map(|n| store.get(n).map_or(0, ParamValue::type_code))
            .collect()
    }

    fn describe(&self, names: &[String]) -> Vec<raw::ParameterDescriptor> {
        let store = lock(&self.store);
        names.iter().map(|n| store.describe(n)).collect()
    }

    fn list(&self, prefixes: &[String], depth: u64) -> ListParametersResult {
        list_names(lock(&self.store).names(), prefixes, depth)
    }

    /// The value of `name`.
    pub fn get(&self, name: &str) -> Option<ParamValue> {
        lock(&self.store).get(name).cloned()
    }

    /// Sets `changes` (see [`ParamStore::set`]) and announces them on
    /// `/parameter_events`, stamped `stamp_s`.
    ///
    /// # Errors
    /// As [`ParamStore::set`].
    pub fn set(
        &self,
        changes: &[(String, ParamValue)],
        by: SetBy,
        stamp_s: f64,
    ) -> Result<(), ParamError> {
        lock(&self.store).set(changes, by)?;
        if let Err(e) = self.events.publish(event(&self.node, changes, stamp_s)) {
            log::warn!("{}: cannot publish /parameter_events: {e}", self.node);
        }
        Ok(())
    }
}

/// The six services, created on the node and served by
/// [`ParamServices::serve`].
pub struct ParamServices {
    params: Parameters,
    get: Server<GetParametersRequest, GetParametersResponse>,
    get_types: Server<GetParameterTypesRequest, GetParameterTypesResponse>,
    set: Server<SetParametersRequest, SetParametersResponse>,
    set_atomically: Server<SetParametersRequest, SetParametersAtomicallyResponse>,
    list: Server<ListParametersRequest, ListParametersResponse>,
    describe: Server<DescribeParametersRequest, DescribeParametersResponse>,
    clock: super::clock::NodeClock,
}

impl Parameters {
    /// The store of node `fqn`, announcing its changes on
    /// `/parameter_events` from `node`.
    ///
    /// # Errors
    /// The publisher cannot be created.
    pub fn new(
        node: &mut Node,
        context: &Context,
        fqn: &str,
        store: ParamStore,
    ) -> Result<Parameters, RosError> {
        let events = super::endpoints::create_publisher::<raw::ParameterEvent>(
            context,
            node,
            "/parameter_events",
            qos::parameter_events(),
        )?;
        Ok(Parameters {
            store: Arc::new(Mutex::new(store)),
            events: Arc::new(events),
            node: fqn.to_string(),
        })
    }
}

impl ParamServices {
    /// The services of `params` on `node`.
    ///
    /// # Errors
    /// A server cannot be created.
    pub fn new(
        node: &mut Node,
        params: Parameters,
        clock: super::clock::NodeClock,
    ) -> Result<ParamServices, RosError> {
        let fqn = params.node.clone();
        let fqn = fqn.as_str();
        Ok(ParamServices {
            params,
            get: create_server(node, fqn, "get_parameters", &srv::GET_PARAMETERS)?,
            get_types: create_server(node, fqn, "get_parameter_types", &srv::GET_PARAMETER_TYPES)?,
            set: create_server(node, fqn, "set_parameters", &srv::SET_PARAMETERS)?,
            set_atomically: create_server(
                node,
                fqn,
                "set_parameters_atomically",
                &srv::SET_PARAMETERS_ATOMICALLY,
            )?,
            list: create_server(node, fqn, "list_parameters", &srv::LIST_PARAMETERS)?,
            describe: create_server(node, fqn, "describe_parameters", &srv::DESCRIBE_PARAMETERS)?,
            clock,
        })
    }

    /// Answers requests until the node is dropped.
    pub async fn serve(self) {
        let p = &self.params;
        let now = || self.clock.now_secs().unwrap_or(0.0);
        let mut get = self.get.requests();
        let mut get_types = self.get_types.requests();
        let mut set = self.set.requests();
        let mut set_atomically = self.set_atomically.requests();
        let mut list = self.list.requests();
        let mut describe = self.describe.requests();
        let fqn = p.node.clone();
        let warn = |what: &str, e: &dyn std::fmt::Display| {
            log::warn!("{fqn}: {what}: {e}");
        };
        loop {
            futures::select! {
                r = get.select_next_some() => match r {
                    Ok((id, req)) => {
                        let values = p.raw_values(&req.names);
                        reply_or_refuse(&self.get, id, GetParametersResponse { values }, || GetParametersResponse { values: vec![] }, &fqn, "get_parameters").await;
                    }
                    Err(e) => warn("get_parameters request", &e),
                },
                r = get_types.select_next_some() => match r {
                    Ok((id, req)) => {
                        let values = p.type_codes(&req.names);
                        reply_or_refuse(&self.get_types, id, GetParameterTypesResponse { values }, || GetParameterTypesResponse { values: vec![] }, &fqn, "get_parameter_types").await;
                    }
                    Err(e) => warn("get_parameter_types request", &e),
                },
                r = set.select_next_some() => match r {
                    Ok((id, req)) => {
                        // Each parameter on its own, in order (rcl semantics).
                        let results = req.parameter.into_iter().map(|raw_p| {
                            let change = [(raw_p.name.clone(), crate::param::from_ros(ros2_client::ParameterValue::from(raw_p.value)))];
                            result(p.set(&change, SetBy::Remote, now()))
                        }).collect();
                        reply_or_refuse(&self.set, id, SetParametersResponse { results }, || SetParametersResponse { results: vec![] }, &fqn, "set_parameters").await;
                    }
                    Err(e) => warn("set_parameters request", &e),
                },
                r = set_atomically.select_next_some() => match r {
                    Ok((id, req)) => {
                        let changes: Vec<(String, ParamValue)> = req.parameter.into_iter()
                            .map(|raw_p| (raw_p.name, crate::param::from_ros(ros2_client::ParameterValue::from(raw_p.value))))
                            .collect();
                        let r = result(p.set(&changes, SetBy::Remote, now()));
                        reply_or_refuse(&self.set_atomically, id, SetParametersAtomicallyResponse { result: r }, || SetParametersAtomicallyResponse { result: result(Err(ParamError::Invalid("the reply is too large for DDS".into()))) }, &fqn, "set_parameters_atomically").await;
                    }
                    Err(e) => warn("set_parameters_atomically request", &e),
                },
                r = list.select_next_some() => match r {
                    Ok((id, req)) => {
                        let result = p.list(&req.prefixes, req.depth);
                        reply_or_refuse(&self.list, id, ListParametersResponse { result }, || ListParametersResponse { result: ros2_client::rcl_interfaces::ListParametersResult { names: vec![], prefixes: vec![] } }, &fqn, "list_parameters").await;
                    }
                    Err(e) => warn("list_parameters request", &e),
                },
                r = describe.select_next_some() => match r {
                    Ok((id, req)) => {
                        let values = p.describe(&req.names);
                        reply_or_refuse(&self.describe, id, DescribeParametersResponse { values }, || DescribeParametersResponse { values: vec![] }, &fqn, "describe_parameters").await;
                    }
                    Err(e) => warn("describe_parameters request", &e),
                },
                complete => break,
            }
        }
    }
}

fn result(r: Result<(), ParamError>) -> raw::SetParametersResult {
    match r {
        Ok(()) => raw::SetParametersResult {
            successful: true,
            reason: String::new(),
        },
        Err(e) => raw::SetParametersResult {
            successful: false,
            reason: e.to_string(),
        },
    }
}

/// `ListParameters` as rclcpp answers it: without prefixes every name with
/// fewer than `depth` dots (0: any), else the names equal to or under a
/// prefix; `prefixes` are the namespaces (up to the last dot) of the names.
fn list_names<'a>(
    names: impl Iterator<Item = &'a String>,
    prefixes: &[String],
    depth: u64,
) -> ListParametersResult {
    let within = |s: &str| depth == 0 || (s.matches('.').count() as u64) < depth;
    let mut out = ListParametersResult {
        names: vec![],
        prefixes: vec![],
    };
    for name in names {
        let listed = if prefixes.is_empty() {
            within(name)
        } else {
            prefixes.iter().any(|p| {
                name == p
                    || name
                        .strip_prefix(p.as_str())
                        .and_then(|rest| rest.strip_prefix('.'))
                        .is_some_and(|rest| within(&format!(".{rest}")))
            })
        };
        if listed {
            out.names.push(name.clone());
            if let Some((ns, _)) = name.rsplit_once('.') {
                if !out.prefixes.iter().any(|p| p == ns) {
                    out.prefixes.push(ns.to_string());
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every batch the node's callback was given.
    type Applied = Arc<Mutex<Vec<Vec<(String, ParamValue)>>>>;

    fn store() -> (ParamStore, Applied) {
        let applied = Arc::new(Mutex::new(Vec::new()));
        let seen = applied.clone();
        let s = ParamStore::new(
            vec![
                (
                    "gain".to_string(),
                    ParamValue::Double(2.0),
                    Descriptor {
                        description: "A gain.".into(),
                        range: Range::float(0.0, 10.0),
                        ..Descriptor::default()
                    },
                ),
                (
                    "seed".to_string(),
                    ParamValue::Integer(1),
                    Descriptor {
                        read_only: true,
                        ..Descriptor::default()
                    },
                ),
            ],
            false,
            Some(Box::new(move |changes| {
                if changes.iter().any(|(_, v)| v.as_f64() == Some(9.0)) {
                    return Err("nine is refused".into());
                }
                seen.lock().unwrap().push(changes.to_vec());
                Ok(())
            })),
        );
        (s, applied)
    }

    #[test]
    fn sets_are_typed_read_only_aware_and_all_or_nothing() {
        let (mut s, applied) = store();
        let gain = |v: f64| ("gain".to_string(), ParamValue::Double(v));
        s.set(&[gain(3.0)], SetBy::Remote).unwrap();
        assert_eq!(s.get("gain"), Some(&ParamValue::Double(3.0)));
        let e = s
            .set(&[("gain".into(), ParamValue::Integer(4))], SetBy::Remote)
            .unwrap_err();
        assert!(e.to_string().contains("wrong parameter type"), "{e}");
        let e = s
            .set(&[("seed".into(), ParamValue::Integer(2))], SetBy::Remote)
            .unwrap_err();
        assert!(e.to_string().contains("read-only"), "{e}");
        s.set(&[("seed".into(), ParamValue::Integer(2))], SetBy::Local)
            .unwrap();
        // The callback refuses the batch: nothing is stored.
        assert!(s.set(&[gain(5.0), gain(9.0)], SetBy::Remote).is_err());
        assert_eq!(s.get("gain"), Some(&ParamValue::Double(3.0)));
        assert!(matches!(
            s.set(&[("nope".into(), ParamValue::Bool(true))], SetBy::Remote),
            Err(ParamError::Unknown(_))
        ));
        s.set(
            &[(USE_SIM_TIME.into(), ParamValue::Bool(true))],
            SetBy::Remote,
        )
        .unwrap();
        assert_eq!(
            applied.lock().unwrap().len(),
            2,
            "use_sim_time is ours, not the callback's"
        );
    }

    #[test]
    fn descriptors_carry_description_range_and_type() {
        let (s, _) = store();
        let d = s.describe("gain");
        assert_eq!((d.r#type, d.description.as_str()), (3, "A gain."));
        assert_eq!(d.floating_point_range.len(), 1);
        assert_eq!(d.floating_point_range[0].to_value, 10.0);
        assert!(s.describe("seed").read_only);
        assert_eq!(s.describe("nope").r#type, 0);
    }

    #[test]
    fn lists_like_rclcpp() {
        let names: Vec<String> = ["a", "b.c", "b.d.e"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(list_names(names.iter(), &[], 0).names.len(), 3);
        assert_eq!(list_names(names.iter(), &[], 1).names, vec!["a"]);
        // As rclcpp counts: the separator after the prefix is one level.
        assert!(list_names(names.iter(), &["b".to_string()], 1)
            .names
            .is_empty());
        let r = list_names(names.iter(), &["b".to_string()], 2);
        assert_eq!(r.names, vec!["b.c"]);
        assert_eq!(r.prefixes, vec!["b"]);
    }
}
