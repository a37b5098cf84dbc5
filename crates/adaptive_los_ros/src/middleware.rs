//! The seam between the nodes and the middleware. ros2-client 0.12 has two
//! backends with parallel APIs: DDS (RustDDS, always built) and Zenoh
//! (rmw_zenoh's wire protocol, the `zenoh` cargo feature). The run-time
//! choice is rcl's: `RMW_IMPLEMENTATION=rmw_zenoh_cpp` for Zenoh, DDS for
//! the DDS implementations or when unset.
//!
//! Each type here is an enum over the two backends' entities; the rest of
//! the crate sees only these, so ROS arguments, parameters, sim time and
//! the lifecycle are one code path on both.

use futures::stream::FusedStream;
use futures::StreamExt;
use ros2_client::{RmwRequestId, WriteError};

/// A middleware error, kept as the source whichever backend raised it (DDS
/// and Zenoh have their own error types).
pub type BackendError = Box<dyn std::error::Error + Send + Sync>;

/// What a receive says about its sample (writer, sequence number, source
/// time), on either backend.
pub type MessageInfo = ros2_client::MessageInfo;

/// Why a receive failed, on either backend.
pub type ReadError = ros2_client::ReadError;

/// A `/rosout` severity.
pub type LogLevel = ros2_client::ros2::LogLevel;

/// ROS's name for a middleware, as `RMW_IMPLEMENTATION` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rmw {
    /// Any DDS implementation: RustDDS speaks the same RTPS.
    Dds,
    /// `rmw_zenoh_cpp`.
    Zenoh,
}

/// The DDS implementations an `RMW_IMPLEMENTATION` may name; RustDDS
/// interoperates with all of them on the wire.
const DDS_RMWS: [&str; 5] = [
    "rmw_fastrtps_cpp",
    "rmw_fastrtps_dynamic_cpp",
    "rmw_cyclonedds_cpp",
    "rmw_connextdds",
    "rmw_gurumdds_cpp",
];

/// The `RMW_IMPLEMENTATION` of the Zenoh backend.
pub const RMW_ZENOH: &str = "rmw_zenoh_cpp";

/// `RMW_IMPLEMENTATION` names no middleware we know, or one this build
/// lacks.
#[derive(Debug, thiserror::Error)]
pub enum RmwError {
    /// Not a DDS implementation nor rmw_zenoh.
    #[error(
        "RMW_IMPLEMENTATION={0:?} is not supported: use {RMW_ZENOH} or a DDS implementation (rmw_fastrtps_cpp, rmw_cyclonedds_cpp, ...), or leave it unset for DDS"
    )]
    Unknown(String),
    /// rmw_zenoh asked for, without the `zenoh` feature.
    #[error(
        "RMW_IMPLEMENTATION={RMW_ZENOH}, but this build has no Zenoh backend: rebuild with `cargo build --release --features zenoh`"
    )]
    ZenohNotBuilt,
}

impl Rmw {
    /// From `RMW_IMPLEMENTATION`.
    ///
    /// # Errors
    /// An unknown name.
    pub fn from_env() -> Result<Rmw, RmwError> {
        Rmw::from_var(std::env::var("RMW_IMPLEMENTATION").ok().as_deref())
    }

    /// From a value of `RMW_IMPLEMENTATION` (`None` or empty: unset).
    ///
    /// # Errors
    /// An unknown name.
    pub fn from_var(value: Option<&str>) -> Result<Rmw, RmwError> {
        match value.map(str::trim).filter(|s| !s.is_empty()) {
            None => Ok(Rmw::Dds),
            Some(RMW_ZENOH) => Ok(Rmw::Zenoh),
            Some(v) if DDS_RMWS.contains(&v) => Ok(Rmw::Dds),
            Some(v) => Err(RmwError::Unknown(v.to_string())),
        }
    }

    /// Is its backend in this build?
    pub const fn built(self) -> bool {
        match self {
            Rmw::Dds => true,
            Rmw::Zenoh => cfg!(feature = "zenoh"),
        }
    }
}

/// The tokio runtime for a node on the middleware `RMW_IMPLEMENTATION`
/// names: one thread on DDS (RustDDS has its own threads; the nodes' work
/// is one event loop), and on Zenoh a multi-thread runtime with one worker,
/// since Zenoh's blocking calls (`wait()`) refuse a current-thread runtime.
/// An unknown name gets the DDS runtime; creating the context reports it.
///
/// # Errors
/// The runtime cannot start (threads, epoll).
pub fn tokio_runtime() -> std::io::Result<tokio::runtime::Runtime> {
    match Rmw::from_env() {
        Ok(Rmw::Zenoh) => tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .enable_all()
            .build(),
        _ => tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build(),
    }
}

/// Setting up a Zenoh session went wrong (`zenoh` feature).
#[derive(Debug, thiserror::Error)]
pub enum ZenohError {
    /// `ZENOH_ROUTER_CHECK_ATTEMPTS` is not an integer.
    #[error("invalid ZENOH_ROUTER_CHECK_ATTEMPTS {value:?}: expected an integer (0: wait for a router for ever, negative: do not check)")]
    BadRouterCheckAttempts {
        /// The variable's value.
        value: String,
    },
    /// The session config is bad or the session cannot open.
    #[error("Zenoh: {0}")]
    Session(String),
    /// No router answered within `ZENOH_ROUTER_CHECK_ATTEMPTS`.
    #[error("no Zenoh router after {attempts} checks 100 ms apart (ZENOH_ROUTER_CHECK_ATTEMPTS): start one (docs/ZENOH.md), or point ZENOH_CONFIG_OVERRIDE at yours")]
    NoRouter {
        /// Checks made.
        attempts: u64,
    },
}

/// One ROS context: a DDS participant, or a Zenoh session.
#[derive(Clone)]
pub enum Context {
    /// ros2-client's DDS context.
    Dds(ros2_client::dds::Context),
    /// ros2-client's Zenoh context.
    #[cfg(feature = "zenoh")]
    Zenoh(ros2_client::zenoh::Context),
}

impl From<ros2_client::dds::Context> for Context {
    fn from(c: ros2_client::dds::Context) -> Context {
        Context::Dds(c)
    }
}

impl Context {
    /// The middleware of this context.
    pub fn rmw(&self) -> Rmw {
        match self {
            Context::Dds(_) => Rmw::Dds,
            #[cfg(feature = "zenoh")]
            Context::Zenoh(_) => Rmw::Zenoh,
        }
    }

    /// A number that changes with every change of the discovered writers
    /// (the patched RustDDS's `discovery-query`); `None` on Zenoh.
    pub fn discovered_writers_generation(&self) -> Option<u64> {
        match self {
            Context::Dds(c) => Some(c.domain_participant().discovered_writers_generation()),
            #[cfg(feature = "zenoh")]
            Context::Zenoh(_) => None,
        }
    }

    /// Whether a transient-local writer of `topic` (absolute) is in the
    /// participant's discovery data (see [`super::RosNode::latched_writer_seen`]);
    /// always on Zenoh, where durability cannot mismatch.
    pub fn latched_writer_seen(&self, topic: &str) -> bool {
        match self {
            Context::Dds(c) => {
                let dds_name = format!("rt{topic}");
                // In place (the patched RustDDS's `discovery-query`): a
                // copy of every writer in the domain per call cost a
                // fleet's container most of a core.
                c.domain_participant().any_discovered_writer(|w| {
                    let t = &w.publication_topic_data;
                    t.topic_name == dds_name
                        && t.durability == Some(rustdds::policy::Durability::TransientLocal)
                })
            }
            #[cfg(feature = "zenoh")]
            Context::Zenoh(_) => true,
        }
    }
}

/// A node of either backend.
// One per entity, made at start and never moved on a hot path; boxing the
// DDS variant would put an indirection in every DDS call instead.
#[allow(clippy::large_enum_variant)]
pub enum Node {
    /// ros2-client's DDS node.
    Dds(ros2_client::dds::Node),
    /// ros2-client's Zenoh node, and what the DDS node has built in.
    #[cfg(feature = "zenoh")]
    Zenoh(Box<ZenohNode>),
}

/// A Zenoh node with the parts the DDS node has on its own: a `/rosout`
/// writer that takes our logger name and clock, and an end for its
/// background task.
#[cfg(feature = "zenoh")]
pub struct ZenohNode {
    pub(crate) node: ros2_client::zenoh::Node,
    pub(crate) rosout: Option<ros2_client::zenoh::Publisher<ros2_client::Log>>,
    /// Held, never sent on: dropped with the node, it ends the node's
    /// background task, as the DDS spinner ends.
    pub(crate) _alive: tokio::sync::oneshot::Sender<()>,
    pub(crate) ended: Option<tokio::sync::oneshot::Receiver<()>>,
}

impl Node {
    /// Writers of `topic` (absolute) in the graph as discovered so far.
    pub fn publisher_count(&self, topic: &str) -> usize {
        match self {
            Node::Dds(n) => n.publisher_count(topic),
            #[cfg(feature = "zenoh")]
            Node::Zenoh(z) => z.node.publisher_count(topic),
        }
    }

    /// Readers of `topic` (absolute) in the graph as discovered so far.
    pub fn subscription_count(&self, topic: &str) -> usize {
        match self {
            Node::Dds(n) => n.subscription_count(topic),
            #[cfg(feature = "zenoh")]
            Node::Zenoh(z) => z.node.subscription_count(topic),
        }
    }

    /// Publish a `/rosout` record (if the node has a rosout writer).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn rosout(
        &self,
        stamp: ros2_client::builtin_interfaces::Time,
        level: ros2_client::ros2::LogLevel,
        logger_name: &str,
        message: &str,
        file: &str,
        line: u32,
    ) {
        match self {
            Node::Dds(n) => {
                use ros2_client::dds::RosoutRaw;
                n.rosout_raw(stamp, level, logger_name, message, file, "", line);
            }
            #[cfg(feature = "zenoh")]
            Node::Zenoh(z) => {
                if let Some(w) = &z.rosout {
                    let record = ros2_client::Log {
                        stamp,
                        level: level as u8,
                        name: logger_name.to_string(),
                        msg: message.to_string(),
                        file: file.to_string(),
                        function: String::new(),
                        line,
                    };
                    // Never log a failure to log: that loops.
                    let _ = w.publish(record);
                }
            }
        }
    }

    /// The node's background work: the DDS spinner (discovery, graph), or
    /// on Zenoh nothing but waiting for the node's end (Zenoh runs its own
    /// tasks). Either ends when the node is dropped.
    pub(crate) fn background(
        &mut self,
        fqn: &str,
    ) -> Result<futures::future::BoxFuture<'static, ()>, ros2_client::CreateError> {
        match self {
            Node::Dds(n) => {
                let spinner = n.spinner()?;
                let fqn = fqn.to_string();
                Ok(Box::pin(async move {
                    if let Err(e) = spinner.spin().await {
                        log::error!("{fqn}: spinner failed: {e}");
                    }
                }))
            }
            #[cfg(feature = "zenoh")]
            Node::Zenoh(z) => {
                let ended = z.ended.take();
                Ok(Box::pin(async move {
                    match ended {
                        // Err: the sender went with the node.
                        Some(ended) => drop(ended.await),
                        // Taken before (RosNode takes it once).
                        None => futures::future::pending().await,
                    }
                }))
            }
        }
    }
}

/// A publisher of either backend.
// One per entity, made at start and never moved on a hot path; boxing the
// DDS variant (larger with the `security` feature) would put an
// indirection in every publish instead.
#[allow(clippy::large_enum_variant)]
pub enum Publisher<M: serde::Serialize> {
    /// On DDS.
    Dds(ros2_client::dds::Publisher<M>),
    /// On Zenoh.
    #[cfg(feature = "zenoh")]
    Zenoh(ros2_client::zenoh::Publisher<M>),
}

impl<M: serde::Serialize + 'static> Publisher<M> {
    /// Publish `message` (a DDS write may block up to the reliable
    /// writer's timeout; a Zenoh put does not block).
    ///
    /// # Errors
    /// The middleware's, with the message back.
    pub fn publish(&self, message: M) -> Result<(), WriteError<M>> {
        match self {
            Publisher::Dds(p) => p.publish(message),
            #[cfg(feature = "zenoh")]
            Publisher::Zenoh(p) => p.publish(message),
        }
    }

    /// Readers matched with this writer (`node`: the one that made it).
    pub fn get_subscription_count(&self, node: &Node) -> usize {
        match (self, node) {
            (Publisher::Dds(p), Node::Dds(n)) => p.get_subscription_count(n),
            #[cfg(feature = "zenoh")]
            (Publisher::Zenoh(p), Node::Zenoh(z)) => p.get_subscription_count(&z.node),
            #[cfg(feature = "zenoh")]
            _ => 0,
        }
    }
}

/// A subscription of either backend.
// One per entity, made at start and never moved on a hot path; boxing the
// DDS variant would put an indirection in every DDS call instead.
#[allow(clippy::large_enum_variant)]
pub enum Subscription<M> {
    /// On DDS.
    Dds(ros2_client::dds::Subscription<M>),
    /// On Zenoh.
    #[cfg(feature = "zenoh")]
    Zenoh(ros2_client::zenoh::Subscription<M>),
}

/// What a subscription's stream yields.
pub type Received<M> = Result<(M, MessageInfo), ReadError>;

impl<M: serde::de::DeserializeOwned + 'static> Subscription<M> {
    /// The samples as they come; never ends while the node lives.
    #[cfg(not(feature = "zenoh"))]
    pub fn async_stream(&self) -> impl FusedStream<Item = Received<M>> + '_ {
        let Subscription::Dds(s) = self;
        s.async_stream()
    }

    /// The samples as they come; never ends while the node lives.
    #[cfg(feature = "zenoh")]
    pub fn async_stream(&self) -> impl FusedStream<Item = Received<M>> + '_ {
        use futures::future::Either;
        match self {
            Subscription::Dds(s) => Either::Left(s.async_stream()),
            Subscription::Zenoh(s) => Either::Right(s.async_stream()),
        }
    }

    /// Writers matched with this reader (`node`: the one that made it).
    pub fn get_publisher_count(&self, node: &Node) -> usize {
        match (self, node) {
            (Subscription::Dds(s), Node::Dds(n)) => s.get_publisher_count(n),
            #[cfg(feature = "zenoh")]
            (Subscription::Zenoh(s), Node::Zenoh(z)) => s.get_publisher_count(&z.node),
            #[cfg(feature = "zenoh")]
            _ => 0,
        }
    }
}

/// A request that could not be taken, from either backend.
#[derive(Debug, thiserror::Error)]
pub enum RequestError {
    /// From DDS.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// From Zenoh.
    #[error(transparent)]
    Service(#[from] ros2_client::ServiceError),
}

/// What a server's request stream yields.
pub type Request<Req> = Result<(RmwRequestId, Req), RequestError>;

/// A service server of either backend.
// One per entity, made at start and never moved on a hot path; boxing the
// DDS variant would put an indirection in every DDS call instead.
#[allow(clippy::large_enum_variant)]
pub enum Server<Req: ros2_client::Message, Resp: ros2_client::Message> {
    /// On DDS (rclpy's request/reply mapping on Fast DDS).
    Dds(ros2_client::dds::Server<Req, Resp>),
    /// On Zenoh (a queryable).
    #[cfg(feature = "zenoh")]
    Zenoh(ros2_client::zenoh::Server<Req, Resp>),
}

impl<Req, Resp> Server<Req, Resp>
where
    Req: ros2_client::Message + Clone + 'static,
    Resp: ros2_client::Message + 'static,
{
    /// The requests as they come.
    #[cfg(not(feature = "zenoh"))]
    pub fn requests(&self) -> impl FusedStream<Item = Request<Req>> + '_ {
        let Server::Dds(s) = self;
        s.receive_request_stream()
            .map(|r| r.map_err(RequestError::from))
    }

    /// The requests as they come; a Zenoh stream ends with its queryable.
    #[cfg(feature = "zenoh")]
    pub fn requests(&self) -> impl FusedStream<Item = Request<Req>> + '_ {
        use futures::future::Either;
        match self {
            Server::Dds(s) => Either::Left(
                s.receive_request_stream()
                    .map(|r| r.map_err(RequestError::from)),
            ),
            Server::Zenoh(s) => Either::Right(
                futures::stream::unfold(s, |s| async move {
                    match s.async_receive_request().await {
                        // The queryable is closed: no more requests.
                        Err(ros2_client::ServiceError::NoReply) => None,
                        r => Some((r.map_err(RequestError::from), s)),
                    }
                })
                .boxed()
                .fuse(),
            ),
        }
    }

    /// Send `response` to request `id`.
    ///
    /// # Errors
    /// The middleware's (the caller logs it).
    pub async fn respond(&self, id: RmwRequestId, response: Resp) -> Result<(), BackendError> {
        match self {
            Server::Dds(s) => s
                .async_send_response(id, response)
                .await
                .map_err(BackendError::from),
            #[cfg(feature = "zenoh")]
            Server::Zenoh(s) => s.send_response(id, response).map_err(BackendError::from),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rmw_from_env_value() {
        assert_eq!(Rmw::from_var(None).unwrap(), Rmw::Dds);
        assert_eq!(Rmw::from_var(Some(" ")).unwrap(), Rmw::Dds);
        for dds in DDS_RMWS {
            assert_eq!(Rmw::from_var(Some(dds)).unwrap(), Rmw::Dds, "{dds}");
        }
        assert_eq!(Rmw::from_var(Some("rmw_zenoh_cpp")).unwrap(), Rmw::Zenoh);
        let e = Rmw::from_var(Some("rmw_zenohd")).unwrap_err().to_string();
        assert!(
            e.contains("rmw_zenohd") && e.contains("rmw_zenoh_cpp"),
            "{e}"
        );
        assert!(Rmw::Dds.built());
        assert_eq!(Rmw::Zenoh.built(), cfg!(feature = "zenoh"));
    }
}
