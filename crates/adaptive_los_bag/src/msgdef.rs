//! The `ros2msg` schema text of a message type, byte for byte as `ros2 bag
//! record` writes it into an MCAP schema record, so that readers that build
//! their decoder from the schema (Foxglove, `mcap-ros2-support`, rosbags)
//! decode our files as they decode a live recording.
//!
//! rosbag2 (rosbag2_cpp's `LocalMessageDefinitionSource::get_full_text`)
//! takes the type's `.msg` file as installed, then for each type its fields
//! name (the first word of a line, primitives left out, in sorted order,
//! depth first, each type once) appends a newline, a line of 80 `=`, a line
//! `MSG: <the name as the field wrote it>` and that type's `.msg` file. The
//! files are in `msg/` beside this crate (see its README).

use std::collections::BTreeSet;

/// The installed `.msg` files, by `package/Type` (rosbag2's `MSG:` name).
const MSG_FILES: &[(&str, &str)] = &[
    (
        "builtin_interfaces/Time",
        include_str!("../msg/builtin_interfaces/msg/Time.msg"),
    ),
    (
        "geometry_msgs/Point",
        include_str!("../msg/geometry_msgs/msg/Point.msg"),
    ),
    (
        "geometry_msgs/PointStamped",
        include_str!("../msg/geometry_msgs/msg/PointStamped.msg"),
    ),
    (
        "geometry_msgs/Pose",
        include_str!("../msg/geometry_msgs/msg/Pose.msg"),
    ),
    (
        "geometry_msgs/PoseStamped",
        include_str!("../msg/geometry_msgs/msg/PoseStamped.msg"),
    ),
    (
        "geometry_msgs/Quaternion",
        include_str!("../msg/geometry_msgs/msg/Quaternion.msg"),
    ),
    (
        "geometry_msgs/Twist",
        include_str!("../msg/geometry_msgs/msg/Twist.msg"),
    ),
    (
        "geometry_msgs/TwistStamped",
        include_str!("../msg/geometry_msgs/msg/TwistStamped.msg"),
    ),
    (
        "geometry_msgs/Vector3",
        include_str!("../msg/geometry_msgs/msg/Vector3.msg"),
    ),
    (
        "geometry_msgs/Vector3Stamped",
        include_str!("../msg/geometry_msgs/msg/Vector3Stamped.msg"),
    ),
    (
        "nav_msgs/Path",
        include_str!("../msg/nav_msgs/msg/Path.msg"),
    ),
    (
        "std_msgs/Float64",
        include_str!("../msg/std_msgs/msg/Float64.msg"),
    ),
    (
        "std_msgs/Header",
        include_str!("../msg/std_msgs/msg/Header.msg"),
    ),
];

/// rosbag2's delimiter line before each dependent definition.
pub const DELIMITER: &str =
    "================================================================================";

/// The field types rosbag2 does not look up.
const PRIMITIVES: &[&str] = &[
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
    "uint32", "int64", "uint64", "string",
];

/// The `.msg` text of `type_name`, `package/msg/Type` or `package/Type`.
fn msg_file(type_name: &str) -> Option<&'static str> {
    let key = match type_name.split('/').collect::<Vec<_>>().as_slice() {
        [package, "msg", name] | [package, name] => format!("{package}/{name}"),
        _ => return None,
    };
    MSG_FILES.iter().find(|(k, _)| *k == key).map(|(_, t)| *t)
}

/// The types the fields of a `.msg` text name, as rosbag2 finds them: the
/// first word of each line when an array suffix or white space follows it,
/// qualified with `package` when it has no `/`, primitives left out; sorted
/// (rosbag2 keeps them in a `std::set`).
fn dependencies(text: &str, package: &str) -> BTreeSet<String> {
    let mut deps = BTreeSet::new();
    for line in text.split_inclusive('\n') {
        let line = line.trim_start();
        let end = line
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '/'))
            .unwrap_or(line.len());
        let (word, rest) = line.split_at(end);
        let rest = match rest.strip_prefix('[') {
            Some(r) => r.split_once(']').map_or("", |(_, after)| after),
            None => rest,
        };
        let followed_by_space = rest.starts_with(|c: char| c.is_whitespace());
        if word.is_empty() || !followed_by_space || PRIMITIVES.contains(&word) {
            continue;
        }
        deps.insert(if word.contains('/') {
            word.to_string()
        } else {
            format!("{package}/{word}")
        });
    }
    deps
}

/// The complete `ros2msg` definition of `type_name` (e.g.
/// `geometry_msgs/msg/PointStamped`) as `ros2 bag record` stores it;
/// `None` for a type whose `.msg` file this crate does not carry.
pub fn full_text(type_name: &str) -> Option<String> {
    fn append(name: &str, seen: &mut BTreeSet<String>) -> Option<String> {
        let text = msg_file(name)?;
        let package = name.split('/').next().unwrap_or_default();
        let mut out = text.to_string();
        for dep in dependencies(text, package) {
            if seen.insert(dep.clone()) {
                out.push('\n');
                out.push_str(DELIMITER);
                out.push_str("\nMSG: ");
                out.push_str(&dep);
                out.push('\n');
                out.push_str(&append(&dep, seen)?);
            }
        }
        Some(out)
    }
    append(type_name, &mut BTreeSet::new())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_stamped_is_rosbag2s_text() {
        let text = full_text("geometry_msgs/msg/PointStamped").unwrap();
        // The root first, then its dependencies in sorted order, depth first.
        let names: Vec<&str> = text
            .lines()
            .filter_map(|l| l.strip_prefix("MSG: "))
            .collect();
        assert_eq!(
            names,
            [
                "geometry_msgs/Point",
                "std_msgs/Header",
                "builtin_interfaces/Time"
            ]
        );
        assert!(text.starts_with(msg_file("geometry_msgs/PointStamped").unwrap()));
        // The installed file ends in a newline, so a blank line precedes
        // each delimiter, as in rosbag2's output.
        assert!(text.contains(&format!(
            "Point point\n\n{DELIMITER}\nMSG: geometry_msgs/Point\n"
        )));
        assert!(text.ends_with("uint32 nanosec\n"));
    }

    #[test]
    fn path_names_each_type_once() {
        let text = full_text("nav_msgs/msg/Path").unwrap();
        let names: Vec<&str> = text
            .lines()
            .filter_map(|l| l.strip_prefix("MSG: "))
            .collect();
        assert_eq!(
            names,
            [
                "geometry_msgs/PoseStamped",
                "geometry_msgs/Pose",
                "geometry_msgs/Point",
                "geometry_msgs/Quaternion",
                "std_msgs/Header",
                "builtin_interfaces/Time"
            ]
        );
    }

    #[test]
    fn dependencies_follow_rosbag2s_rule() {
        let deps = dependencies(
            "# a comment naming Foo\nstd_msgs/Header header\nPoint[] pts\nPoint[<=3] few\nfloat64 x 0\nstring<=5 s\nuint8 K=1\n",
            "geometry_msgs",
        );
        assert_eq!(
            deps.into_iter().collect::<Vec<_>>(),
            ["geometry_msgs/Point", "std_msgs/Header"]
        );
        assert!(full_text("sensor_msgs/msg/Imu").is_none());
        assert!(full_text("std_msgs/Float64").is_some());
    }
}
