//! A Zenoh session configured as rmw_zenoh configures one (`zenoh`
//! feature):
//!
//! * `ZENOH_SESSION_CONFIG_URI`: a JSON5 session config file; unset, the
//!   essentials of rmw_zenoh's `DEFAULT_RMW_ZENOH_SESSION_CONFIG.json5`
//!   (below): a peer that connects to a router on `tcp/localhost:7447`,
//!   listens on loopback, and finds other peers through the router's
//!   gossip, not multicast.
//! * `ZENOH_CONFIG_OVERRIDE`: `key=value` JSON5 assignments, `;`-separated,
//!   applied on top (`mode="client";connect/endpoints=["tcp/10.0.0.2:7447"]`).
//! * `ZENOH_ROUTER_CHECK_ATTEMPTS`: how many times (100 ms apart) to look
//!   for a router before giving up; unset or 0: wait for one for ever; a
//!   negative number: do not look.
//! * `ROS_DOMAIN_ID`: the first component of every key expression.
//!
//! ros2-client's own defaults differ from rmw_zenoh's (no router endpoint,
//! no router check), hence this module.

use std::time::{Duration, Instant};

use zenoh::Wait;

use super::middleware::ZenohError;

/// rmw_zenoh's session defaults, the keys that matter for discovery and
/// delivery (the rest are Zenoh's defaults already).
const RMW_ZENOH_SESSION_DEFAULTS: &str = r#"{
  mode: "peer",
  connect: { endpoints: ["tcp/localhost:7447"] },
  listen: { endpoints: ["tcp/localhost:0"] },
  scouting: {
    multicast: { enabled: false },
    gossip: { enabled: true, multihop: false, autoconnect: { router: [], peer: ["router", "peer"] } },
  },
  timestamping: { enabled: { router: true, peer: true, client: false } },
  queries_default_timeout: 10000,
}"#;

/// How often the router check looks (rmw_zenoh's interval).
const ROUTER_CHECK_INTERVAL: Duration = Duration::from_millis(100);

/// The router check of `ZENOH_ROUTER_CHECK_ATTEMPTS` (`None`: unset).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RouterCheck {
    /// Look until a router answers.
    Forever,
    /// Look this many times, then fail.
    Attempts(u64),
    /// Do not look (a peer that needs no router).
    Skip,
}

impl RouterCheck {
    /// From the variable's value, as rmw_zenoh reads it, except that a
    /// value that is not an integer is an error here (rmw_zenoh's `strtol`
    /// takes it for 0).
    ///
    /// # Errors
    /// Not an integer.
    pub fn from_var(value: Option<&str>) -> Result<RouterCheck, ZenohError> {
        let Some(v) = value.map(str::trim).filter(|s| !s.is_empty()) else {
            return Ok(RouterCheck::Forever);
        };
        let n: i64 = v.parse().map_err(|_| ZenohError::BadRouterCheckAttempts {
            value: v.to_string(),
        })?;
        Ok(match n {
            0 => RouterCheck::Forever,
            n if n < 0 => RouterCheck::Skip,
            n => RouterCheck::Attempts(n.unsigned_abs()),
        })
    }
}

fn zenoh_error(what: &str, e: impl std::fmt::Display) -> ZenohError {
    ZenohError::Session(format!("{what}: {e}"))
}

/// The session config from `ZENOH_SESSION_CONFIG_URI` and
/// `ZENOH_CONFIG_OVERRIDE` (given as values; `None`: unset).
///
/// # Errors
/// The file cannot be read or parsed, or an override is malformed.
pub fn session_config(
    config_uri: Option<&str>,
    overrides: Option<&str>,
) -> Result<zenoh::Config, ZenohError> {
    let mut config = match config_uri.map(str::trim).filter(|s| !s.is_empty()) {
        Some(path) => zenoh::Config::from_file(path)
            .map_err(|e| zenoh_error(&format!("ZENOH_SESSION_CONFIG_URI={path:?}"), e))?,
        None => zenoh::Config::from_json5(RMW_ZENOH_SESSION_DEFAULTS)
            .map_err(|e| zenoh_error("rmw_zenoh's default session config", e))?,
    };
    for entry in overrides
        .unwrap_or_default()
        .split(';')
        .map(str::trim)
        .filter(|s| !s.is_empty())
    {
        let (key, value) = entry.split_once('=').ok_or_else(|| {
            ZenohError::Session(format!(
                "ZENOH_CONFIG_OVERRIDE entry {entry:?} is not key=value"
            ))
        })?;
        config
            .insert_json5(key.trim(), value.trim())
            .map_err(|e| zenoh_error(&format!("ZENOH_CONFIG_OVERRIDE {key:?}"), e))?;
    }
    Ok(config)
}

/// A Zenoh context for `domain_id` from the environment, and the router
/// check to make on it.
///
/// # Errors
/// A bad variable, or a session that cannot open.
pub fn open_from_env(
    domain_id: u16,
) -> Result<(ros2_client::zenoh::Context, RouterCheck), ZenohError> {
    let var = |k: &str| std::env::var(k).ok();
    let check = RouterCheck::from_var(var("ZENOH_ROUTER_CHECK_ATTEMPTS").as_deref())?;
    let config = session_config(
        var("ZENOH_SESSION_CONFIG_URI").as_deref(),
        var("ZENOH_CONFIG_OVERRIDE").as_deref(),
    )?;
    let options = ros2_client::zenoh::ContextOptions::new()
        .domain_id(domain_id)
        .zenoh_config(config);
    let context = ros2_client::zenoh::Context::with_options(options)
        .map_err(|e| zenoh_error("cannot open the Zenoh session", e))?;
    Ok((context, check))
}

/// [`open_from_env`], then the router check, blocking the thread.
///
/// # Errors
/// As [`open_from_env`], or no router in time.
pub fn context_from_env(domain_id: u16) -> Result<ros2_client::zenoh::Context, ZenohError> {
    let (context, check) = open_from_env(domain_id)?;
    let mut wait = RouterWait::new(check);
    while !wait.found(context.session())? {
        std::thread::sleep(ROUTER_CHECK_INTERVAL);
    }
    Ok(context)
}

/// [`context_from_env`] without blocking the thread: a node waiting for
/// its router still answers SIGINT and SIGTERM.
///
/// # Errors
/// As [`context_from_env`].
pub async fn context_from_env_async(
    domain_id: u16,
) -> Result<ros2_client::zenoh::Context, ZenohError> {
    let (context, check) = open_from_env(domain_id)?;
    let mut wait = RouterWait::new(check);
    while !wait.found(context.session())? {
        tokio::time::sleep(ROUTER_CHECK_INTERVAL).await;
    }
    Ok(context)
}

/// rmw_zenoh's router check, one look at a time: is a router connected to
/// this session?
struct RouterWait {
    limit: Option<u64>,
    looks: u64,
    start: Instant,
    next_warning: Duration,
}

impl RouterWait {
    fn new(check: RouterCheck) -> RouterWait {
        RouterWait {
            limit: match check {
                RouterCheck::Skip => Some(0),
                RouterCheck::Forever => None,
                RouterCheck::Attempts(n) => Some(n),
            },
            looks: 0,
            start: Instant::now(),
            next_warning: Duration::from_secs(1),
        }
    }

    /// `Ok(true)`: a router is there (or no check is asked for);
    /// `Ok(false)`: look again after [`ROUTER_CHECK_INTERVAL`].
    fn found(&mut self, session: &zenoh::Session) -> Result<bool, ZenohError> {
        if self.limit == Some(0) {
            return Ok(true);
        }
        if session.info().routers_zid().wait().count() > 0 {
            log::info!(
                "connected to a Zenoh router after {:.1} s",
                self.start.elapsed().as_secs_f64()
            );
            return Ok(true);
        }
        self.looks += 1;
        if self.limit.is_some_and(|n| self.looks >= n) {
            return Err(ZenohError::NoRouter {
                attempts: self.looks,
            });
        }
        if self.start.elapsed() >= self.next_warning {
            log::warn!(
                "no Zenoh router yet after {:.0} s (start one: see docs/ZENOH.md; ZENOH_ROUTER_CHECK_ATTEMPTS bounds the wait)",
                self.start.elapsed().as_secs_f64()
            );
            self.next_warning *= 4;
        }
        Ok(false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn router_check_attempts_as_rmw_zenoh_reads_them() {
        let r = |v| RouterCheck::from_var(v).unwrap();
        assert_eq!(r(None), RouterCheck::Forever);
        assert_eq!(r(Some("")), RouterCheck::Forever);
        assert_eq!(r(Some("0")), RouterCheck::Forever);
        assert_eq!(r(Some("-1")), RouterCheck::Skip);
        assert_eq!(r(Some(" 20 ")), RouterCheck::Attempts(20));
        let e = RouterCheck::from_var(Some("ten")).unwrap_err().to_string();
        assert!(
            e.contains("ZENOH_ROUTER_CHECK_ATTEMPTS") && e.contains("ten"),
            "{e}"
        );
    }

    #[test]
    fn default_session_is_a_peer_of_the_local_router() {
        let c = session_config(None, None).unwrap();
        assert_eq!(c.get_json("mode").unwrap(), r#""peer""#);
        assert_eq!(
            c.get_json("connect/endpoints").unwrap(),
            r#"["tcp/localhost:7447"]"#
        );
        assert_eq!(c.get_json("scouting/multicast/enabled").unwrap(), "false");
        assert_eq!(c.get_json("scouting/gossip/enabled").unwrap(), "true");
    }

    #[test]
    fn overrides_apply_on_top_and_bad_ones_are_refused() {
        let c = session_config(
            None,
            Some(r#"mode="client"; connect/endpoints=["tcp/10.0.0.2:7447"]"#),
        )
        .unwrap();
        assert_eq!(c.get_json("mode").unwrap(), r#""client""#);
        assert_eq!(
            c.get_json("connect/endpoints").unwrap(),
            r#"["tcp/10.0.0.2:7447"]"#
        );
        let e = session_config(None, Some("mode")).unwrap_err().to_string();
        assert!(e.contains("not key=value"), "{e}");
        let e = session_config(None, Some("no/such/key=1"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("ZENOH_CONFIG_OVERRIDE"), "{e}");
        let e = session_config(Some("/nonexistent.json5"), None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("ZENOH_SESSION_CONFIG_URI"), "{e}");
    }

    /// Two sessions on loopback, the second connected to the first (no
    /// router), each with one node. Needs a network namespace with `lo`
    /// (tests/run_all.sh runs these inside one).
    fn two_peers(port: u16) -> (ros2_client::zenoh::Node, ros2_client::zenoh::Node) {
        let peer = |overrides: String| {
            let config = session_config(None, Some(&overrides)).unwrap();
            let options = ros2_client::zenoh::ContextOptions::new()
                .domain_id(77)
                .zenoh_config(config);
            ros2_client::zenoh::Context::with_options(options).unwrap()
        };
        let a = peer(format!(
            r#"listen/endpoints=["tcp/127.0.0.1:{port}"];connect/endpoints=[]"#
        ));
        let b = peer(format!(
            r#"listen/endpoints=[];connect/endpoints=["tcp/127.0.0.1:{port}"]"#
        ));
        let node = |c: &ros2_client::zenoh::Context, name| {
            c.new_node(
                ros2_client::NodeName::new("/", name).unwrap(),
                ros2_client::NodeOptions::new(),
            )
            .unwrap()
        };
        (node(&a, "writer"), node(&b, "reader"))
    }

    fn topic(
        node: &ros2_client::zenoh::Node,
        name: &str,
        qos: &ros2_client::QosProfile,
    ) -> ros2_client::zenoh::Topic {
        let name = ros2_client::Name::parse(name).unwrap();
        node.create_topic(&name, crate::msg::Float64::type_name(), qos)
    }

    use crate::msg::{Float64, RosMessage};
    use crate::qos;

    /// The patched ros2-client's `zenoh-durability-and-depth`: a
    /// subscription nobody reads keeps its last `depth` samples and does
    /// not hold up the session's other subscriptions (with Zenoh's default
    /// FIFO, delivery to all of them stopped after 256 samples).
    #[test]
    fn an_unread_subscription_does_not_stall_the_others() {
        let (w, r) = two_peers(17481);
        let (pq, sq) = (qos::publisher(), qos::subscription());
        let unread = r
            .create_subscription::<Float64>(&topic(&r, "/unread", &sq), Some(sq.clone()))
            .unwrap();
        let read = r
            .create_subscription::<Float64>(&topic(&r, "/read", &sq), Some(sq.clone()))
            .unwrap();
        let p_unread = w
            .create_publisher::<Float64>(&topic(&w, "/unread", &pq), Some(pq.clone()))
            .unwrap();
        let p_read = w
            .create_publisher::<Float64>(&topic(&w, "/read", &pq), Some(pq.clone()))
            .unwrap();
        // Until the peers are connected and the first sample arrives.
        let deadline = Instant::now() + Duration::from_secs(15);
        while read.try_take().unwrap().is_none() {
            assert!(Instant::now() < deadline, "no sample on /read");
            p_read.publish(Float64 { data: -1.0 }).unwrap();
            std::thread::sleep(Duration::from_millis(50));
        }
        let n = 1000;
        let mut got = Vec::new();
        for i in 0..n {
            p_unread.publish(Float64 { data: i as f64 }).unwrap();
            p_read.publish(Float64 { data: i as f64 }).unwrap();
            while let Some((m, _)) = read.try_take().unwrap() {
                got.push(m.data);
            }
            std::thread::sleep(Duration::from_micros(500));
        }
        let deadline = Instant::now() + Duration::from_secs(5);
        while got.last() != Some(&((n - 1) as f64)) && Instant::now() < deadline {
            while let Some((m, _)) = read.try_take().unwrap() {
                got.push(m.data);
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        got.retain(|&x| x >= 0.0);
        assert_eq!(got.last(), Some(&((n - 1) as f64)), "/read stalled");
        assert!(got.len() >= n * 99 / 100, "{} of {n} on /read", got.len());
        // The unread one holds the newest `depth` (10) samples.
        let mut kept = Vec::new();
        while let Some((m, _)) = unread.try_take().unwrap() {
            kept.push(m.data);
        }
        let last10: Vec<f64> = ((n - 10)..n).map(|i| i as f64).collect();
        assert_eq!(kept, last10);
    }

    /// Transient local as rmw_zenoh has it: a subscription made after the
    /// samples were published gets the publisher's last `depth` (1) of
    /// them; a volatile one gets none.
    #[test]
    fn a_late_transient_local_subscription_gets_the_latched_sample() {
        let (w, r) = two_peers(17482);
        let lq = qos::latched_publisher();
        let latched = w
            .create_publisher::<Float64>(&topic(&w, "/latched", &lq), Some(lq.clone()))
            .unwrap();
        for x in [1.0, 2.0, 3.0] {
            latched.publish(Float64 { data: x }).unwrap();
        }
        std::thread::sleep(Duration::from_millis(500));
        let sq = qos::latched_subscription();
        let late = r
            .create_subscription::<Float64>(&topic(&r, "/latched", &sq), Some(sq.clone()))
            .unwrap();
        let vq = qos::subscription();
        let volatile = r
            .create_subscription::<Float64>(&topic(&r, "/latched", &vq), Some(vq.clone()))
            .unwrap();
        let deadline = Instant::now() + Duration::from_secs(10);
        let got = loop {
            if let Some((m, _)) = late.try_take().unwrap() {
                break m.data;
            }
            assert!(Instant::now() < deadline, "no latched sample");
            std::thread::sleep(Duration::from_millis(20));
        };
        assert_eq!(got, 3.0);
        std::thread::sleep(Duration::from_millis(300));
        assert!(late.try_take().unwrap().is_none(), "depth 1: one sample");
        assert!(volatile.try_take().unwrap().is_none());
    }
}
