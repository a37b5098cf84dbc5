//! What this crate knows of the middleware's loggers: their targets, the
//! levels a node starts them at, and the upstream messages that are normal
//! for this product. The shell's console uses it; nothing above knows
//! RustDDS's or Zenoh's module paths.

/// The middleware's top-level log targets (`--log-level rustdds:=warn`).
pub const MIDDLEWARE: &[&str] = &["rustdds", "ros2_client", "zenoh"];

/// The middleware's part of a node's default `RUST_LOG` filter: heard only
/// when something is wrong.
pub const MIDDLEWARE_DEFAULT: &str = "rustdds=error,ros2_client=warn,zenoh=warn";

/// The target of the log records `tracing` makes of span lifecycles when
/// its `log` feature is on. The `zenoh` feature turns it on (quinn asks for
/// `tracing/log`), and ros2-client opens an ERROR-level span
/// (`rosout_raw`) for every rosout line, so without this filter each of
/// our log lines came with an `ERROR tracing::span rosout_raw;` line.
/// A span's creation is no event: these records carry nothing.
pub const SPAN_NOTICES: &str = "tracing::span";

/// Upstream messages that are normal for this product and demoted to
/// DEBUG: (target, text the message contains). Each is explained in the
/// product's README ("A quiet console").
pub const HARMLESS: &[(&str, &str)] = &[
    // ros2-client compares ROS_DISTRO with the distribution it was built
    // for; a pure-Rust build has no ROS install, so nothing sets it.
    ("ros2_client::distributions", "ROS_DISTRO is not set"),
    // ros2-client's spinner reads /clock typed builtin_interfaces/Time,
    // which no ROS publisher uses; our rosgraph_msgs/Clock endpoints on the
    // same topic make RustDDS report the two local definitions. The bytes
    // are the same (a Clock is one Time), and we read /clock ourselves.
    (
        "rustdds::discovery::discovery_db",
        "Inconsistent topic update",
    ),
    // Dropping the entities of a participant whose event loops have died
    // (the watchdog found them gone and the node says so at ERROR; see
    // `watchdog`): each removal finds the loop's channel closed.
    ("rustdds::dds::pubsub", "TrySendError::Disconnected"),
    // A Zenoh session that opens before its router is up (the node waits
    // for one and says so itself).
    (
        "zenoh::net::runtime::orchestrator",
        "Scouting delay elapsed before start conditions are met",
    ),
];

/// Whether a record is one of [`HARMLESS`].
pub fn is_harmless(target: &str, message: &str) -> bool {
    HARMLESS.iter().any(|(t, text)| {
        target.starts_with(t)
            && message.contains(text)
            && (!text.starts_with("Inconsistent")
                || message.contains("Time_") && message.contains("Clock_"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_known_messages_are_demoted() {
        assert!(is_harmless(
            "ros2_client::distributions",
            "ROS_DISTRO is not set; ros2-client was built for 'jazzy'."
        ));
        assert!(is_harmless(
            "rustdds::discovery::discovery_db",
            "Inconsistent topic update from GUID: type was: \"builtin_interfaces::msg::dds_::Time_\" new type: \"rosgraph_msgs::msg::dds_::Clock_\""
        ));
        // Any other inconsistency is still an error on the console.
        assert!(!is_harmless(
            "rustdds::discovery::discovery_db",
            "Inconsistent topic update from GUID: type was: \"std_msgs::msg::dds_::Float64_\" new type: \"std_msgs::msg::dds_::String_\""
        ));
        assert!(!is_harmless("adaptive_los::shell", "ROS_DISTRO is not set"));
    }
}
