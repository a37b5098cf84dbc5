//! The topics a recording of the two nodes carries, with the names, types
//! and QoS of `msg_config/topics.yaml`: what the writer writes and what the
//! reader looks for.

/// The nodes' default namespace (topics.yaml: relative names resolve under
/// it).
pub const DEFAULT_NAMESPACE: &str = "/vessel";

/// `frame_id` of the world-frame messages the sim and the guidance node
/// send (NED by the frame rule: `ned` or `*_ned`).
pub const WORLD_FRAME: &str = "ned";

/// `frame_id` of the sim's body velocity (FRD content, an FRD name).
pub const BODY_FRAME: &str = "base_link_frd";

/// One topic of the recording, by what it carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Topic {
    /// `nav/position`: the sim's position, guidance input.
    Position,
    /// `nav/heading`: psi, rad, NED.
    Heading,
    /// `nav/relative_velocity`: ur, vr through the water.
    RelativeVelocity,
    /// `guidance/heading_ref`: psi_d (NED heading, or ENU yaw).
    HeadingRef,
    /// `guidance/surge_ref`: u_rd, m/s.
    SurgeRef,
    /// `guidance/tracking_error`: x = xe, y = ye, m.
    TrackingError,
    /// `guidance/current/speed`: Uc_hat, m/s.
    CurrentSpeed,
    /// `guidance/current/direction`: beta_c_hat, rad, flowing toward.
    CurrentDirection,
    /// `guidance/current/velocity`: the estimate as a vector.
    CurrentVelocity,
    /// `sim/current_truth`: the sim's true current, NED.
    CurrentTruth,
    /// `guidance/path`: the waypoints.
    Path,
}

impl Topic {
    /// Every topic, in the order the live nodes publish one step's
    /// messages (the sim's, position last, then the guidance node's).
    pub const ALL: [Topic; 11] = [
        Topic::Path,
        Topic::CurrentTruth,
        Topic::Heading,
        Topic::RelativeVelocity,
        Topic::Position,
        Topic::HeadingRef,
        Topic::SurgeRef,
        Topic::CurrentSpeed,
        Topic::CurrentDirection,
        Topic::CurrentVelocity,
        Topic::TrackingError,
    ];

    /// The name relative to the namespace.
    pub fn name(self) -> &'static str {
        match self {
            Topic::Position => "nav/position",
            Topic::Heading => "nav/heading",
            Topic::RelativeVelocity => "nav/relative_velocity",
            Topic::HeadingRef => "guidance/heading_ref",
            Topic::SurgeRef => "guidance/surge_ref",
            Topic::TrackingError => "guidance/tracking_error",
            Topic::CurrentSpeed => "guidance/current/speed",
            Topic::CurrentDirection => "guidance/current/direction",
            Topic::CurrentVelocity => "guidance/current/velocity",
            Topic::CurrentTruth => "sim/current_truth",
            Topic::Path => "guidance/path",
        }
    }

    /// The ROS type, `package/msg/Type`.
    pub fn type_name(self) -> &'static str {
        match self {
            Topic::Position => "geometry_msgs/msg/PointStamped",
            Topic::RelativeVelocity => "geometry_msgs/msg/TwistStamped",
            Topic::TrackingError | Topic::CurrentVelocity | Topic::CurrentTruth => {
                "geometry_msgs/msg/Vector3Stamped"
            }
            Topic::Path => "nav_msgs/msg/Path",
            Topic::Heading
            | Topic::HeadingRef
            | Topic::SurgeRef
            | Topic::CurrentSpeed
            | Topic::CurrentDirection => "std_msgs/msg/Float64",
        }
    }

    /// The type's RIHS01 hash (REP 2011), which rosbag2 records as the
    /// channel's `topic_type_hash` (the same in Jazzy and Kilted; the
    /// Python tests check them against rosbags' computation).
    pub fn type_hash(self) -> &'static str {
        match self.type_name() {
            "geometry_msgs/msg/PointStamped" => {
                "RIHS01_4c0296af86e01e562e9e0405d138a01537247580076c58ea38d7923ac1045897"
            }
            "geometry_msgs/msg/TwistStamped" => {
                "RIHS01_5f0fcd4f81d5d06ad9b4c4c63e3ea51b82d6ae4d0558f1d475229b1121db6f64"
            }
            "geometry_msgs/msg/Vector3Stamped" => {
                "RIHS01_d4829622288cbb443886e7ea94ea5671a3b1be6bab4ad04224432a65f7d7887a"
            }
            "nav_msgs/msg/Path" => {
                "RIHS01_1957a5bb3cee5da65c4e52e52b65a93df227efce4c20f8458b36e73066ca334b"
            }
            _ => "RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a",
        }
    }

    /// Published reliable + transient-local ("latched"), as topics.yaml
    /// says: the current estimate and the truth; the path too, so that a
    /// guidance node started after `ros2 bag play` still gets it (its
    /// transient-local subscription).
    pub fn latched(self) -> bool {
        matches!(
            self,
            Topic::CurrentSpeed
                | Topic::CurrentDirection
                | Topic::CurrentVelocity
                | Topic::CurrentTruth
                | Topic::Path
        )
    }

    /// The channel's `offered_qos_profiles` as rosbag2 (bag version 9)
    /// writes it: RELIABLE, KEEP_LAST 10 (1 when latched), the rest
    /// unspecified (infinite durations).
    pub fn offered_qos_profiles(self) -> String {
        let (depth, durability) = if self.latched() {
            (1, "transient_local")
        } else {
            (10, "volatile")
        };
        let infinite = "\n    sec: 9223372036\n    nsec: 854775807";
        format!(
            "- history: keep_last\n  depth: {depth}\n  reliability: reliable\n  durability: {durability}\n  \
             deadline:{infinite}\n  lifespan:{infinite}\n  liveliness: automatic\n  \
             liveliness_lease_duration:{infinite}\n  avoid_ros_namespace_conventions: false"
        )
    }

    /// Whether a topic named `topic` (any namespace) is this one by name:
    /// it is the relative name, or ends in `/` and the relative name.
    pub fn named(self, topic: &str) -> bool {
        let name = self.name();
        topic == name || topic.strip_suffix(name).is_some_and(|ns| ns.ends_with('/'))
    }

    /// The only topic of its type: found by type alone when its name is
    /// not ours (a remapped recording).
    pub fn unique_type(self) -> bool {
        Topic::ALL
            .iter()
            .filter(|t| t.type_name() == self.type_name())
            .count()
            == 1
    }

    /// The full name under `namespace`.
    pub fn full_name(self, namespace: &str) -> String {
        format!("{}/{}", namespace.trim_end_matches('/'), self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_match_under_any_namespace_only_at_a_slash() {
        assert!(Topic::TrackingError.named("/vessel/guidance/tracking_error"));
        assert!(Topic::TrackingError.named("/boat2/guidance/tracking_error"));
        assert!(!Topic::TrackingError.named("/vessel/guidance/my_tracking_error"));
        assert!(Topic::CurrentVelocity.named("/a/b/guidance/current/velocity"));
        assert!(!Topic::CurrentVelocity.named("/vessel/guidance/tracking_error"));
        assert_eq!(
            Topic::CurrentTruth.full_name(DEFAULT_NAMESPACE),
            "/vessel/sim/current_truth"
        );
        assert!(Topic::Position.unique_type() && Topic::Path.unique_type());
        assert!(!Topic::TrackingError.unique_type() && !Topic::SurgeRef.unique_type());
    }

    #[test]
    fn every_type_has_a_definition_and_latched_topics_depth_one() {
        for t in Topic::ALL {
            assert!(crate::msgdef::full_text(t.type_name()).is_some(), "{t:?}");
        }
        assert!(Topic::CurrentSpeed
            .offered_qos_profiles()
            .contains("depth: 1\n  reliability: reliable\n  durability: transient_local"));
        assert!(Topic::Position
            .offered_qos_profiles()
            .contains("depth: 10\n  reliability: reliable\n  durability: volatile"));
    }
}
