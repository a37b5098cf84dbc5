//! QoS profiles for the project's topics.
//!
//! Matching rule to remember: a *reliable* subscription does not match a
//! *best-effort* publisher, while a *best-effort* subscription matches both.
//! So we publish reliably (what `rclpy` subscribers expect by default:
//! reliable, volatile, keep-last 10) and subscribe best-effort, which
//! receives from reliable `rclpy` publishers as well as best-effort sensor
//! publishers.
//!
//! Note that `ros2-client`'s own defaults differ: its
//! `DEFAULT_SUBSCRIPTION_QOS` is best-effort depth 1 and its
//! `DEFAULT_PUBLISHER_QOS` reliable depth 1.

use std::time::Duration;

pub use ros2_client::qos::{Durability, History, Reliability, WhenFull};
pub use ros2_client::QosProfile;

/// History depth of our default profiles (the `rclpy` default).
pub const DEFAULT_DEPTH: usize = 10;

/// How long a reliable `publish` may wait for room in a full send window.
pub const PUBLISH_MAX_BLOCK: Duration = Duration::from_millis(100);

/// Most samples a writer of ours keeps for repair (DDS `ResourceLimits`
/// `max_samples`, set on every publisher by
/// [`create_publisher`](super::node::create_publisher)). It is also the
/// reliable send window: a publish waits once this many samples are
/// unacknowledged by a reliable reader. 256 is 1.3 s of samples at 200 Hz,
/// ten times the interval of RustDDS's fast heartbeat (100 ms) at which a
/// reader that is behind is asked to acknowledge, and bounds a writer's
/// history to some tens of kB instead of RustDDS's 8192 samples.
pub const WRITER_MAX_SAMPLES: i32 = 256;

/// The DDS QoS of a writer created with `profile`: the profile plus
/// `ResourceLimits { max_samples: WRITER_MAX_SAMPLES }`.
pub fn writer_policies(profile: &QosProfile) -> rustdds::QosPolicies {
    let limits = rustdds::QosPolicyBuilder::new()
        .resource_limits(rustdds::policy::ResourceLimits {
            max_samples: WRITER_MAX_SAMPLES,
            max_instances: 1,
            max_samples_per_instance: WRITER_MAX_SAMPLES,
        })
        .build();
    rustdds::QosPolicies::from(profile).modify_by(&limits)
}

/// Reliable, volatile, keep-last 10: the default for our publishers.
pub const fn publisher() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(PUBLISH_MAX_BLOCK))
        .durability(Durability::Volatile)
        .history(History::KeepLast {
            depth: DEFAULT_DEPTH,
        })
}

/// Reliable, volatile, keep-last 10: services (requests and replies), as
/// `rmw_qos_profile_services_default`.
pub const fn service() -> QosProfile {
    publisher()
}

/// Reliable, volatile, keep-last 1000: `/parameter_events`, as rclcpp's
/// `ParameterEventsQoS`.
pub const fn parameter_events() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(PUBLISH_MAX_BLOCK))
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 1000 })
}

/// Reliable, transient-local, keep-last 1: a "latched" publisher whose last
/// sample is delivered to subscriptions that join later (for slowly changing
/// estimates, paths, …). Late joiners receive it only if they subscribe with
/// transient-local durability too (see [`latched_subscription`]); volatile
/// subscriptions still match and get new samples.
pub const fn latched_publisher() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(PUBLISH_MAX_BLOCK))
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

/// Reliable, transient-local, keep-last 1000, 10 s lifespan: `/rosout`,
/// as rcl's `rcl_qos_profile_rosout_default`.
pub const fn rosout() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(PUBLISH_MAX_BLOCK))
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1000 })
        .lifespan(Some(std::time::Duration::from_secs(10)))
}

/// Best-effort, volatile, keep-last 10: the default for our subscriptions;
/// matches reliable and best-effort publishers.
pub const fn subscription() -> QosProfile {
    QosProfile::subscription_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast {
            depth: DEFAULT_DEPTH,
        })
}

/// Reliable, transient-local, keep-last 1: receives the last sample of a
/// latched publisher on joining. Matches only *reliable transient-local*
/// publishers, so use it only where the publisher is known to be latched.
pub const fn latched_subscription() -> QosProfile {
    QosProfile::subscription_default()
        .reliability_reliable(WhenFull::Wait(PUBLISH_MAX_BLOCK))
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

/// For `/clock`: best-effort keep-last 1, so it matches any clock publisher
/// and only the newest time is kept.
pub const fn clock_subscription() -> QosProfile {
    QosProfile::subscription_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 1 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles() {
        assert!(matches!(
            publisher().reliability,
            Reliability::Reliable { .. }
        ));
        assert_eq!(publisher().history, History::KeepLast { depth: 10 });
        assert_eq!(publisher().durability, Durability::Volatile);
        assert_eq!(subscription().reliability, Reliability::BestEffort);
        assert_eq!(subscription().history, History::KeepLast { depth: 10 });
        assert_eq!(latched_publisher().durability, Durability::TransientLocal);
        assert!(matches!(
            latched_subscription().reliability,
            Reliability::Reliable { .. }
        ));
        assert_eq!(clock_subscription().reliability, Reliability::BestEffort);
    }
}
