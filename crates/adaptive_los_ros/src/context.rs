//! Creating a context from the standard ROS 2 environment variables:
//! `RMW_IMPLEMENTATION` picks the middleware ([`Rmw`]); for DDS, one
//! participant configured from:
//!
//! * `ROS_DOMAIN_ID`: DDS domain, default 0, valid 0..=232 (the ports of
//!   higher domains do not fit in 16 bits).
//! * `ROS_AUTOMATIC_DISCOVERY_RANGE`: `SUBNET` (default), `LOCALHOST`,
//!   `OFF` or `SYSTEM_DEFAULT`. `LOCALHOST` restricts the participant to
//!   the loopback interface. `OFF`, as in ROS 2, means no automatic
//!   discovery at all: on loopback too, the participant sends no
//!   announcement and takes none (the patched RustDDS's
//!   `automatic_discovery(false)`), so no other participant, on this host
//!   or another, finds it. `ROS_STATIC_PEERS` is not supported (a WARN says
//!   so when it is set).
//! * `ROS_LOCALHOST_ONLY=1` (deprecated in Jazzy): the same as
//!   `LOCALHOST`, when `ROS_AUTOMATIC_DISCOVERY_RANGE` is not set.
//! * `ROS_SECURITY_ENABLE`, `ROS_SECURITY_STRATEGY`, `ROS_SECURITY_KEYSTORE`,
//!   `ROS_SECURITY_ENCLAVE_OVERRIDE` and `--enclave`: SROS2 (DDS Security,
//!   the `security` feature), after rcl's rules ([`super::security`]).
//!
//! Localhost mode uses RustDDS `DomainParticipantBuilder::with_only_networks`
//! with `127.0.0.1`: multicast joins, multicast sends and advertised unicast
//! locators are limited to loopback, and the patched RustDDS of
//! `crates/rustdds` binds its sockets to loopback too.
//!
//! On Zenoh, `ROS_DOMAIN_ID` is the first component of every key
//! expression, and the session config decides what is reached (rmw_zenoh's
//! default: the router on localhost); the discovery range variables are
//! not used, as in rmw_zenoh.

use std::net::{IpAddr, Ipv4Addr};
use std::path::{Path, PathBuf};

use rustdds::DomainParticipantBuilder;

use super::middleware::{Context, Rmw};
use super::security::{Decision, SecurityError};

/// Highest domain id whose RTPS ports fit in 16 bits (ROS allows 0..=232).
pub const MAX_DOMAIN_ID: u16 = 232;

/// A problem with the DDS context configuration or creation.
#[derive(Debug, thiserror::Error)]
pub enum ContextError {
    /// `ROS_DOMAIN_ID` is not a number in range.
    #[error("invalid ROS_DOMAIN_ID {value:?}: must be an integer from 0 to {MAX_DOMAIN_ID}")]
    BadDomainId {
        /// The variable's value.
        value: String,
    },
    /// `ROS_AUTOMATIC_DISCOVERY_RANGE` is not one of the known values.
    #[error(
        "invalid ROS_AUTOMATIC_DISCOVERY_RANGE {value:?}: expected SUBNET, LOCALHOST, OFF or SYSTEM_DEFAULT"
    )]
    BadDiscoveryRange {
        /// The variable's value.
        value: String,
    },
    /// `ROS_LOCALHOST_ONLY` is neither 0 nor 1.
    #[error("invalid ROS_LOCALHOST_ONLY {value:?}: expected 0 or 1")]
    BadLocalhostOnly {
        /// The variable's value.
        value: String,
    },
    /// RustDDS could not create the participant (sockets, ports …).
    #[error("cannot create DDS participant for domain {domain_id}: {source}")]
    Participant {
        /// The domain.
        domain_id: u16,
        /// RustDDS error.
        #[source]
        source: rustdds::dds::CreateError,
    },
    /// ros2-client could not set up its context on the participant.
    #[error("cannot create ROS 2 context for domain {domain_id}: {source}")]
    Context {
        /// The domain.
        domain_id: u16,
        /// ros2-client error.
        #[source]
        source: ros2_client::CreateError,
    },
    /// `RMW_IMPLEMENTATION` is unknown, or names a backend not built.
    #[error(transparent)]
    Rmw(#[from] super::middleware::RmwError),
    /// The Zenoh session cannot be set up.
    #[error(transparent)]
    Zenoh(#[from] super::middleware::ZenohError),
    /// SROS2 security was asked for (`ROS_SECURITY_STRATEGY=Enforce`) and
    /// cannot be used.
    #[error("SECURITY ERROR: {0}")]
    Security(#[from] SecurityError),
}

/// How far discovery reaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiscoveryRange {
    /// All network interfaces (ROS default `SUBNET`).
    Subnet,
    /// Loopback only.
    Localhost,
    /// No automatic discovery (loopback only, and no announcements sent
    /// or taken).
    Off,
}

/// Context settings, normally from the environment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ContextConfig {
    /// DDS domain id.
    pub domain_id: u16,
    /// Discovery range.
    pub range: DiscoveryRange,
}

impl Default for ContextConfig {
    fn default() -> Self {
        ContextConfig {
            domain_id: 0,
            range: DiscoveryRange::Subnet,
        }
    }
}

impl ContextConfig {
    /// Read `ROS_DOMAIN_ID`, `ROS_AUTOMATIC_DISCOVERY_RANGE` and
    /// `ROS_LOCALHOST_ONLY`.
    pub fn from_env() -> Result<ContextConfig, ContextError> {
        let var = |k: &str| std::env::var(k).ok();
        if var("ROS_STATIC_PEERS").is_some_and(|v| !v.trim().is_empty()) {
            log::warn!("ROS_STATIC_PEERS is not supported by these nodes and is ignored");
        }
        ContextConfig::from_vars(
            var("ROS_DOMAIN_ID").as_deref(),
            var("ROS_AUTOMATIC_DISCOVERY_RANGE").as_deref(),
            var("ROS_LOCALHOST_ONLY").as_deref(),
        )
    }

    /// The same as [`ContextConfig::from_env`], from given values (`None` =
    /// unset). Empty values count as unset, as in `rcl`.
    pub fn from_vars(
        domain_id: Option<&str>,
        discovery_range: Option<&str>,
        localhost_only: Option<&str>,
    ) -> Result<ContextConfig, ContextError> {
        fn nonempty(v: Option<&str>) -> Option<&str> {
            v.map(str::trim).filter(|s| !s.is_empty())
        }
        let domain_id = match nonempty(domain_id) {
            None => 0,
            Some(s) => s
                .parse::<u16>()
                .ok()
                .filter(|d| *d <= MAX_DOMAIN_ID)
                .ok_or_else(|| ContextError::BadDomainId {
                    value: s.to_string(),
                })?,
        };
        let localhost_only = match nonempty(localhost_only) {
            None | Some("0") => false,
            Some("1") => true,
            Some(other) => {
                return Err(ContextError::BadLocalhostOnly {
                    value: other.to_string(),
                })
            }
        };
        let range = match nonempty(discovery_range)
            .map(str::to_ascii_uppercase)
            .as_deref()
        {
            None => {
                if localhost_only {
                    DiscoveryRange::Localhost
                } else {
                    DiscoveryRange::Subnet
                }
            }
            Some("SUBNET") | Some("SYSTEM_DEFAULT") => DiscoveryRange::Subnet,
            Some("LOCALHOST") => DiscoveryRange::Localhost,
            Some("OFF") => DiscoveryRange::Off,
            Some(_) => {
                return Err(ContextError::BadDiscoveryRange {
                    value: nonempty(discovery_range).unwrap_or_default().to_string(),
                })
            }
        };
        Ok(ContextConfig { domain_id, range })
    }

    /// Loopback only?
    pub fn localhost_only(&self) -> bool {
        matches!(self.range, DiscoveryRange::Localhost | DiscoveryRange::Off)
    }
}

/// Has every reader and writer announce its type's REP-2016 hash in its
/// USER_DATA as rmw_fastrtps does (`typehash=RIHS01_...;`; the patched
/// RustDDS's `endpoint-user-data`): `ros2 topic info --verbose` and
/// rclpy's endpoint info show it. A service's request and reply endpoints
/// carry the service's hash.
fn announce_type_hashes() {
    let announce = |dds_type: &str, hash: &str| {
        rustdds::discovery::set_type_user_data(dds_type, format!("typehash={hash};").as_bytes());
    };
    for (ros_type, description) in super::msg::all_descriptions() {
        announce(&dds_type_name(&ros_type, ""), &description.rihs01());
    }
    for srv in super::msg::srv::ALL {
        let hash = srv.description().rihs01();
        for part in ["_Request", "_Response"] {
            announce(&dds_type_name(&srv.ros_name(), part), &hash);
        }
    }
}

/// `pkg::msg::dds_::Name_` of `pkg/msg/Name` (`part`: `_Request` ...).
fn dds_type_name(ros_type: &str, part: &str) -> String {
    let (prefix, name) = ros_type.rsplit_once('/').unwrap_or(("", ros_type));
    format!("{}::dds_::{name}{part}_", prefix.replace('/', "::"))
}

/// Create a context with these settings, without security.
pub fn create_context(config: &ContextConfig) -> Result<ros2_client::dds::Context, ContextError> {
    create_context_secured(config, None)
}

/// Create a context with these settings; with `security`, DDS Security on
/// the enclave files in that directory ([`super::security`]).
pub fn create_context_secured(
    config: &ContextConfig,
    security: Option<&Path>,
) -> Result<ros2_client::dds::Context, ContextError> {
    let mut builder = DomainParticipantBuilder::new(config.domain_id);
    if config.localhost_only() {
        builder = builder.with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)]);
    }
    if config.range == DiscoveryRange::Off {
        builder = builder.automatic_discovery(false);
    }
    if let Some(dir) = security {
        builder = with_security(builder, dir)?;
    }
    announce_type_hashes();
    let participant = builder
        .build()
        .map_err(|source| ContextError::Participant {
            domain_id: config.domain_id,
            source,
        })?;
    ros2_client::dds::Context::from_domain_participant(participant).map_err(|source| {
        ContextError::Context {
            domain_id: config.domain_id,
            source,
        }
    })
}

/// RustDDS's builtin plugins (PKI-DH, permissions, AES-GCM) on the
/// enclave's files; SROS2 keys are not encrypted, so no password.
#[cfg(feature = "security")]
fn with_security(
    builder: DomainParticipantBuilder,
    dir: &Path,
) -> Result<DomainParticipantBuilder, ContextError> {
    use rustdds::DomainParticipantSecurityConfigFiles as Files;
    Ok(builder.builtin_security(Files::with_ros_default_names(dir, String::new())))
}

#[cfg(not(feature = "security"))]
fn with_security(
    _: DomainParticipantBuilder,
    _: &Path,
) -> Result<DomainParticipantBuilder, ContextError> {
    Err(SecurityError::NotBuilt.into())
}

/// The security directory a DDS participant uses, after rcl's rules
/// ([`super::security::decide`]); warns when running unsecured although
/// asked for.
fn security_dir(enclave: Option<&str>, rmw: Rmw) -> Result<Option<PathBuf>, ContextError> {
    match super::security::decide_from_env(enclave, rmw)? {
        Decision::Off => Ok(None),
        Decision::Unsecured(why) => {
            log::warn!("running WITHOUT security (ROS_SECURITY_STRATEGY is not Enforce): {why}");
            Ok(None)
        }
        Decision::Secure { enclave, dir } => {
            log::info!("DDS Security on, enclave {enclave} ({})", dir.display());
            Ok(Some(dir))
        }
    }
}

/// Create a context configured from the environment, on the middleware
/// `RMW_IMPLEMENTATION` names ([`Rmw`]): a DDS participant (with SROS2
/// security when the `ROS_SECURITY_*` variables ask for it; `enclave` is
/// `--ros-args --enclave`), or a Zenoh session (`zenoh` feature;
/// [`super::zenoh_session`]).
pub fn context_from_env(enclave: Option<&str>) -> Result<Context, ContextError> {
    match prepare_from_env(enclave)? {
        Prepared::Ready(context) => Ok(context),
        #[cfg(feature = "zenoh")]
        Prepared::Zenoh { domain_id } => Ok(Context::Zenoh(
            super::zenoh_session::context_from_env(domain_id)?,
        )),
    }
}

/// [`context_from_env`] for a node's event loop: on Zenoh the wait for a
/// router does not block the thread, so a signal can end it.
pub async fn context_from_env_async(enclave: Option<&str>) -> Result<Context, ContextError> {
    match prepare_from_env(enclave)? {
        Prepared::Ready(context) => Ok(context),
        #[cfg(feature = "zenoh")]
        Prepared::Zenoh { domain_id } => Ok(Context::Zenoh(
            super::zenoh_session::context_from_env_async(domain_id).await?,
        )),
    }
}

/// What the two constructors share: a DDS context is made at once; a
/// Zenoh session is left to the caller, which may wait for its router.
enum Prepared {
    Ready(Context),
    #[cfg(feature = "zenoh")]
    Zenoh {
        domain_id: u16,
    },
}

fn prepare_from_env(enclave: Option<&str>) -> Result<Prepared, ContextError> {
    let config = ContextConfig::from_env()?;
    let rmw = Rmw::from_env()?;
    let security = security_dir(enclave, rmw)?;
    match rmw {
        Rmw::Dds => Ok(Prepared::Ready(Context::Dds(create_context_secured(
            &config,
            security.as_deref(),
        )?))),
        #[cfg(feature = "zenoh")]
        Rmw::Zenoh => Ok(Prepared::Zenoh {
            domain_id: config.domain_id,
        }),
        #[cfg(not(feature = "zenoh"))]
        Rmw::Zenoh => Err(super::middleware::RmwError::ZenohNotBuilt.into()),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn dds_type_names_as_rmw_names_them() {
        assert_eq!(
            super::dds_type_name("std_msgs/msg/Float64", ""),
            "std_msgs::msg::dds_::Float64_"
        );
        assert_eq!(
            super::dds_type_name("lifecycle_msgs/srv/GetState", "_Request"),
            "lifecycle_msgs::srv::dds_::GetState_Request_"
        );
    }

    use super::*;

    #[test]
    fn defaults() {
        let c = ContextConfig::from_vars(None, None, None).unwrap();
        assert_eq!(c, ContextConfig::default());
        let c = ContextConfig::from_vars(Some(""), Some(""), Some("")).unwrap();
        assert_eq!(c, ContextConfig::default());
    }

    #[test]
    fn domain_id() {
        assert_eq!(
            ContextConfig::from_vars(Some("42"), None, None)
                .unwrap()
                .domain_id,
            42
        );
        assert_eq!(
            ContextConfig::from_vars(Some(" 7 "), None, None)
                .unwrap()
                .domain_id,
            7
        );
        assert_eq!(
            ContextConfig::from_vars(Some("232"), None, None)
                .unwrap()
                .domain_id,
            232
        );
        for bad in ["233", "-1", "abc", "1.5", "70000"] {
            let e = ContextConfig::from_vars(Some(bad), None, None).unwrap_err();
            assert!(matches!(e, ContextError::BadDomainId { .. }), "{bad}");
            assert!(e.to_string().contains("ROS_DOMAIN_ID"));
        }
    }

    #[test]
    fn discovery_range() {
        let r = |range: Option<&str>, lo: Option<&str>| {
            ContextConfig::from_vars(None, range, lo).map(|c| c.range)
        };
        assert_eq!(
            r(Some("LOCALHOST"), None).unwrap(),
            DiscoveryRange::Localhost
        );
        assert_eq!(
            r(Some("localhost"), None).unwrap(),
            DiscoveryRange::Localhost
        );
        assert_eq!(r(Some("OFF"), None).unwrap(), DiscoveryRange::Off);
        assert_eq!(r(Some("off"), Some("1")).unwrap(), DiscoveryRange::Off);
        assert_eq!(r(Some("SUBNET"), None).unwrap(), DiscoveryRange::Subnet);
        assert_eq!(
            r(Some("SYSTEM_DEFAULT"), None).unwrap(),
            DiscoveryRange::Subnet
        );
        assert_eq!(r(None, Some("1")).unwrap(), DiscoveryRange::Localhost);
        assert_eq!(r(None, Some("0")).unwrap(), DiscoveryRange::Subnet);
        // The new variable wins over the deprecated one.
        assert_eq!(
            r(Some("SUBNET"), Some("1")).unwrap(),
            DiscoveryRange::Subnet
        );
        assert!(matches!(
            r(Some("LAN"), None),
            Err(ContextError::BadDiscoveryRange { .. })
        ));
        assert!(matches!(
            r(None, Some("yes")),
            Err(ContextError::BadLocalhostOnly { .. })
        ));
    }
}
