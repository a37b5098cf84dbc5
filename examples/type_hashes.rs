//! Prints the REP-2016 type hash of every message and service type the
//! nodes use, one JSON object per line: `{"type": "nav_msgs/msg/Odometry",
//! "hash": "RIHS01_…", "hashed": "<the JSON that was hashed>"}`.
//! `tests/python/test_type_hashes.py` checks them against the hashes the
//! ROS wheels install.
//!
//! `cargo run --example type_hashes`

use adaptive_los_ros::msg::{all_descriptions, srv};

fn main() {
    let services = srv::ALL.iter().map(|s| (s.ros_name(), s.description()));
    for (name, description) in all_descriptions().into_iter().chain(services) {
        let line = serde_json::json!({
            "type": name,
            "hash": description.rihs01(),
            "hashed": description.hashable_json(),
        });
        println!("{line}");
    }
}
