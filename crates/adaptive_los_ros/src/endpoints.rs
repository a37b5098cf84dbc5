//! Publishers, subscriptions and servers on resolved, absolute names, on
//! either backend ([`super::middleware`]), with the DDS writer history
//! bounded.

use ros2_client::{Name, ServiceTypeName};

use super::type_description::ServiceType;

use super::error::RosError;
use super::middleware::{Context, Node, Publisher, Server, Subscription};
use super::msg::RosMessage;
use super::qos::{self, QosProfile};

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
    let create_error = |source| RosError::Create {
        what: what(),
        source,
    };
    let name = ros_name(topic)?;
    match node {
        Node::Dds(n) => {
            let t = n
                .create_topic(&name, M::type_name(), &qos)
                .map_err(create_error)?;
            n.create_subscription::<M>(&t, Some(qos))
                .map(Subscription::Dds)
                .map_err(create_error)
        }
        #[cfg(feature = "zenoh")]
        Node::Zenoh(z) => {
            register_type_hash(&M::type_name().dds_msg_type(), &M::type_hash())?;
            let t = z.node.create_topic(&name, M::type_name(), &qos);
            z.node
                .create_subscription::<M>(&t, Some(qos))
                .map(Subscription::Zenoh)
                .map_err(create_error)
        }
    }
}

/// Create a publisher on an already resolved, absolute topic name, in
/// `context` (the node's own).
///
/// On DDS the writer's history is bounded by [`qos::WRITER_MAX_SAMPLES`]:
/// RustDDS 0.15 otherwise keeps up to 8192 samples per reliable writer
/// whenever a matched reader is best-effort or no reader is matched
/// (neither ever acknowledges), whatever the keep-last depth.
/// `ros2-client`'s [`QosProfile`] cannot carry `ResourceLimits`, but the
/// writer inherits the topic's QoS, so the topic is created here with them.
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
    match (context, node) {
        (Context::Dds(c), Node::Dds(n)) => {
            // ROS 2's DDS name of a topic: "rt" + the absolute name.
            let dds_name = format!("rt{topic}");
            let t = c
                .domain_participant()
                .create_topic(
                    dds_name,
                    M::type_name().dds_msg_type(),
                    &qos::writer_policies(&qos),
                    rustdds::TopicKind::NoKey,
                )
                .map_err(|e| create_error(e.into()))?;
            n.create_publisher::<M>(&t, Some(qos))
                .map(Publisher::Dds)
                .map_err(create_error)
        }
        #[cfg(feature = "zenoh")]
        (Context::Zenoh(_), Node::Zenoh(z)) => {
            register_type_hash(&M::type_name().dds_msg_type(), &M::type_hash())?;
            let t = z.node.create_topic(&ros_name(topic)?, M::type_name(), &qos);
            z.node
                .create_publisher::<M>(&t, Some(qos))
                .map(Publisher::Zenoh)
                .map_err(create_error)
        }
        #[cfg(feature = "zenoh")]
        _ => Err(RosError::MixedBackends {
            what: topic.to_string(),
        }),
    }
}

/// Tells ros2-client's Zenoh backend the REP-2016 hash of a type (the
/// patched copy's `type-hash-registry`), for the keys and liveliness
/// tokens of the entity about to be made: a C++ rmw_zenoh peer matches
/// only the exact hash.
#[cfg(feature = "zenoh")]
fn register_type_hash(dds_type_name: &str, rihs01: &str) -> Result<(), RosError> {
    ros2_client::zenoh::register_type_hash(dds_type_name, rihs01).map_err(|e| RosError::TypeHash {
        type_name: dds_type_name.to_string(),
        reason: e.to_string(),
    })
}

/// A server of `service_type` named `service` under the node `fqn`
/// (`/vessel/los_guidance/get_state`): on DDS with the request/reply
/// mapping rclpy and rclcpp use on Fast DDS, on Zenoh a queryable under
/// the type's REP-2016 hash.
///
/// # Errors
/// The name is invalid or the entities cannot be created.
pub fn create_server<Req, Resp>(
    node: &mut Node,
    fqn: &str,
    service: &str,
    service_type: &ServiceType,
) -> Result<Server<Req, Resp>, RosError>
where
    Req: ros2_client::Message + Clone + 'static,
    Resp: ros2_client::Message + 'static,
{
    let name = Name::new(fqn, service).map_err(|e| {
        RosError::Name(super::names::NameError {
            kind: "service name",
            name: format!("{fqn}/{service}"),
            reason: e.to_string(),
        })
    })?;
    let type_name = ServiceTypeName::new(service_type.package, service_type.name);
    let create_error = |source| RosError::Create {
        what: format!("service {fqn}/{service}"),
        source,
    };
    match node {
        Node::Dds(n) => n
            .create_server(
                ros2_client::dds::ServiceMapping::Enhanced,
                &name,
                &type_name,
                qos::service(),
                qos::service(),
            )
            .map(Server::Dds)
            .map_err(create_error),
        #[cfg(feature = "zenoh")]
        Node::Zenoh(z) => {
            register_type_hash(
                &service_type.dds_type_name(),
                &service_type.description().rihs01(),
            )?;
            z.node
                .create_server(&name, &type_name)
                .map(Server::Zenoh)
                .map_err(create_error)
        }
    }
}

/// The largest DDS reply we send, in bytes of CDR (its 4-byte encapsulation
/// header included). The patched RustDDS sends a service sample as one DATA
/// up to 65343 bytes of payload, whatever the path MTU, because Fast DDS's
/// readers never take a fragmented sample that has inline QoS, as every
/// reply has (crates/rustdds/PATCHES.md, `unfragmented-replies`). A larger
/// reply would stall every client of the service, so it is refused.
pub const MAX_DDS_REPLY_BYTES: usize = 65_000;

/// CDR size of `value` with its encapsulation header, as a DDS sample.
pub fn cdr_size<T: serde::Serialize>(value: &T) -> Option<usize> {
    struct Count(usize);
    impl std::io::Write for Count {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.0 += buf.len();
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let mut count = Count(0);
    rustdds::cdr_encoding::to_writer::<_, byteorder::LittleEndian, _>(&mut count, value).ok()?;
    Some(4 + count.0)
}

/// [`reply`], for a service whose reply grows with its request (the
/// parameter services: one value per name asked): over DDS, a reply above
/// [`MAX_DDS_REPLY_BYTES`] is replaced by `refusal()` (an empty list, or a
/// failed result that says why), with a WARN naming both sizes.
pub async fn reply_or_refuse<Req, Resp>(
    server: &Server<Req, Resp>,
    id: ros2_client::RmwRequestId,
    response: Resp,
    refusal: impl FnOnce() -> Resp,
    fqn: &str,
    what: &str,
) where
    Req: ros2_client::Message + Clone + 'static,
    Resp: ros2_client::Message + 'static,
{
    let too_large = match server {
        Server::Dds(_) => cdr_size(&response).filter(|n| *n > MAX_DDS_REPLY_BYTES),
        #[cfg(feature = "zenoh")]
        Server::Zenoh(_) => None,
    };
    let response = match too_large {
        Some(n) => {
            log::warn!(
                "{fqn}: {what}: the reply would be {n} bytes, over the {MAX_DDS_REPLY_BYTES} \
                 a DDS reply can carry to every ROS 2 client; refused with an empty reply \
                 (ask for fewer names per request)"
            );
            refusal()
        }
        None => response,
    };
    reply(server, id, response, fqn, what).await;
}

/// Sends `response` to request `id` of `server`; a failure is logged (the
/// client times out and may retry), never fatal. `what` names the service
/// in the log line, under node `fqn`.
pub async fn reply<Req, Resp>(
    server: &Server<Req, Resp>,
    id: ros2_client::RmwRequestId,
    response: Resp,
    fqn: &str,
    what: &str,
) where
    Req: ros2_client::Message + Clone + 'static,
    Resp: ros2_client::Message + 'static,
{
    if let Err(e) = server.respond(id, response).await {
        log::warn!("{fqn}: {what} reply: {e}");
    }
}

/// Runs `f`, whose publications leave together when it returns: on DDS the
/// event loop is woken once, not at each write (RustDDS
/// `PATCH(batched-writes)`). A node publishing nine topics per step was
/// otherwise preempted by the event loop at each of them on a busy CPU
/// (BENCHMARKS.md, "The DDS hop"). Samples are queued as they are
/// published; only their transmission waits. Zenoh sends at each publish.
pub fn publish_together<R>(f: impl FnOnce() -> R) -> R {
    rustdds::batched_writes(f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ros2_client::parameters::raw::ParameterValue;
    use ros2_client::rcl_interfaces::GetParametersResponse;

    fn double(v: f64) -> ParameterValue {
        ParameterValue {
            ptype: 3,
            boolean_value: false,
            int_value: 0,
            double_value: v,
            string_value: String::new(),
            byte_array: vec![],
            bool_array: vec![],
            int_array: vec![],
            double_array: vec![],
            string_array: vec![],
        }
    }

    /// A double ParameterValue is 48 bytes of CDR (type and bool, padding to
    /// 8, int64, double, empty string, five empty sequences, padding); a
    /// reply adds the encapsulation header and the sequence length. The
    /// measured limit falls between 1300 values (delivered, 62 kB) and 1400
    /// (refused, 67208 bytes: the node's WARN said so).
    #[test]
    fn reply_sizes_are_counted_as_the_wire_has_them() {
        let reply = |n: usize| GetParametersResponse {
            values: vec![double(0.5); n],
        };
        assert_eq!(cdr_size(&reply(0)), Some(8));
        assert_eq!(cdr_size(&reply(2000)), Some(8 + 48 * 2000)); // 96008, as captured
        assert!(cdr_size(&reply(1300)).is_some_and(|n| n <= MAX_DDS_REPLY_BYTES));
        assert_eq!(cdr_size(&reply(1400)), Some(67_208));
        const { assert!(67_208 > MAX_DDS_REPLY_BYTES) };
    }
}
