//! Recordings not written by this crate: bad files give an error (never a
//! panic), ENU outputs and FLU twists are converted, topics are found under
//! any namespace and by type where the name is not ours, and what cannot be
//! used is said.

use std::collections::BTreeMap;
use std::path::Path;

use adaptive_los_bag::cdr::{
    encode, Float64, Header, PointStamped, TwistStamped, Vector3, Vector3Stamped,
};
use adaptive_los_bag::{figure_data, msgdef, read_recording, BagError, McapRecorder, Topic};
use adaptive_los_offline::{run_with, Scenario};

/// One channel of a test file: topic, type, messages (log ns, data).
type Channel<'a> = (&'a str, &'a str, Vec<(u64, Vec<u8>)>);

/// A small MCAP of `channels`, lz4 chunks (Foxglove's choice).
fn write_mcap(path: &Path, channels: &[Channel<'_>]) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .compression(Some(mcap::Compression::Lz4))
        .create(file)
        .unwrap();
    for (topic, ty, messages) in channels {
        let text = msgdef::full_text(ty).unwrap_or_default();
        let schema = w.add_schema(ty, "ros2msg", text.as_bytes()).unwrap();
        let id = w
            .add_channel(schema, topic, "cdr", &BTreeMap::new())
            .unwrap();
        for (seq, (t, data)) in messages.iter().enumerate() {
            let header = mcap::records::MessageHeader {
                channel_id: id,
                sequence: seq as u32,
                log_time: *t,
                publish_time: *t,
            };
            w.write_to_known_channel(&header, data).unwrap();
        }
    }
    w.finish().unwrap();
}

fn vector(t: f64, frame: &str, x: f64, y: f64) -> Vec<u8> {
    encode(&Vector3Stamped {
        header: Header::new(t, frame),
        vector: Vector3 { x, y, z: 0.0 },
    })
    .unwrap()
}

fn float(data: f64) -> Vec<u8> {
    encode(&Float64 { data }).unwrap()
}

#[test]
fn damaged_files_are_errors_not_panics() {
    let dir = tempfile::tempdir().unwrap();
    let s = Scenario {
        duration_s: 1.0,
        ..Scenario::section_vi()
    };
    let good = dir.path().join("good.mcap");
    let mut rec = McapRecorder::create(&good, &s).unwrap();
    run_with(&s, |sample| rec.write(sample).unwrap()).unwrap();
    rec.finish().unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let cut = dir.path().join("cut.mcap");
    for len in [
        0,
        7,
        8,
        100,
        bytes.len() / 2,
        bytes.len() - 9,
        bytes.len() - 1,
    ] {
        std::fs::write(&cut, &bytes[..len]).unwrap();
        match read_recording(&cut) {
            Err(e @ BagError::Mcap { .. }) => {
                assert!(
                    e.to_string().contains("cut.mcap: not a readable MCAP file"),
                    "{e}"
                );
            }
            other => panic!("{len} of {} bytes: {other:?}", bytes.len()),
        }
    }
    let garbage = dir.path().join("garbage.mcap");
    std::fs::write(&garbage, b"\x89MCAP0\r\n this is not a recording at all").unwrap();
    assert!(matches!(
        read_recording(&garbage),
        Err(BagError::Mcap { .. })
    ));
    std::fs::write(&garbage, vec![0xab; 4096]).unwrap();
    assert!(matches!(
        read_recording(&garbage),
        Err(BagError::Mcap { .. })
    ));
    // A flipped byte in the middle of a chunk: an error or a message that
    // does not decode, never a panic.
    let mut flipped = bytes.clone();
    for i in (64..bytes.len() - 64).step_by(997) {
        flipped[i] ^= 0x5a;
    }
    std::fs::write(&garbage, &flipped).unwrap();
    let _ = read_recording(&garbage);

    let missing = dir.path().join("nowhere.mcap");
    let e = read_recording(&missing).unwrap_err();
    assert!(matches!(e, BagError::Io { .. }) && e.to_string().contains("nowhere.mcap"));
    let empty = dir.path().join("empty_bag");
    std::fs::create_dir(&empty).unwrap();
    assert!(matches!(
        read_recording(&empty),
        Err(BagError::NotABag { .. })
    ));
    std::fs::write(
        empty.join("metadata.yaml"),
        "rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n  relative_file_paths: [x_0.db3]\n",
    )
    .unwrap();
    let e = read_recording(&empty).unwrap_err();
    assert!(e.to_string().contains("storage `sqlite3`"), "{e}");
    std::fs::write(
        empty.join("metadata.yaml"),
        "rosbag2_bagfile_information:\n  storage_identifier: mcap\n  relative_file_paths: [x_0.mcap]\n",
    )
    .unwrap();
    let e = read_recording(&empty).unwrap_err();
    assert!(
        e.to_string().contains("x_0.mcap, which is not there"),
        "{e}"
    );
    std::fs::write(empty.join("metadata.yaml"), "just: [a, list").unwrap();
    assert!(matches!(
        read_recording(&empty),
        Err(BagError::Metadata { .. })
    ));
}

#[test]
fn enu_outputs_and_flu_twists_are_converted_to_ned() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("enu.mcap");
    let (yaw, psi) = (0.3f64, std::f64::consts::FRAC_PI_2 - 0.3);
    let twist = encode(&TwistStamped {
        header: Header::new(1.0, "base_link"),
        twist: adaptive_los_bag::cdr::Twist {
            linear: Vector3 {
                x: 2.0,
                y: 0.5,
                z: 0.0,
            },
            ..Default::default()
        },
    })
    .unwrap();
    let position = encode(&PointStamped {
        header: Header::new(1.0, "map"),
        point: Vector3 {
            x: 10.0,
            y: 20.0,
            z: 0.0,
        },
    })
    .unwrap();
    // Under another namespace; the position remapped to a name of its own
    // (found by its type); a second Vector3Stamped nobody knows.
    write_mcap(
        &path,
        &[
            (
                "/boat2/nav/relative_velocity",
                Topic::RelativeVelocity.type_name(),
                vec![(5, twist)],
            ),
            (
                "/gps/point",
                Topic::Position.type_name(),
                vec![(6, position)],
            ),
            (
                "/boat2/guidance/heading_ref",
                "std_msgs/msg/Float64",
                vec![(7, float(yaw))],
            ),
            (
                "/boat2/guidance/current/direction",
                "std_msgs/msg/Float64",
                vec![(7, float(yaw))],
            ),
            (
                "/boat2/guidance/tracking_error",
                "geometry_msgs/msg/Vector3Stamped",
                vec![(8, vector(1.0, "map", 1.5, -2.0))],
            ),
            (
                "/boat2/guidance/current/velocity",
                "geometry_msgs/msg/Vector3Stamped",
                vec![(8, vector(1.0, "map", 0.3, 0.4))],
            ),
            (
                "/elsewhere/wind",
                "geometry_msgs/msg/Vector3Stamped",
                vec![(9, vector(1.0, "ned", 0.0, 0.0))],
            ),
            (
                "/rosout",
                "rcl_interfaces/msg/Log",
                vec![(9, vec![0, 1, 0, 0])],
            ),
        ],
    );
    let rec = read_recording(&path).unwrap();
    assert!(rec.outputs_enu);
    assert_eq!(
        rec.position[0].value,
        [20.0, 10.0],
        "map (E, N) is NED (N, E)"
    );
    assert_eq!(
        rec.relative_velocity[0].value,
        [2.0, -0.5],
        "FLU y is to port"
    );
    assert!((rec.heading_ref[0].value - psi).abs() < 1e-12);
    assert!((rec.current_direction[0].value - psi).abs() < 1e-12);
    assert_eq!(rec.tracking_error[0].value, [1.5, 2.0], "ENU ye is to port");
    assert_eq!(rec.current_velocity[0].value, [0.4, 0.3]);
    let unused: Vec<&str> = rec.warnings.iter().map(String::as_str).collect();
    assert_eq!(unused.len(), 2, "{unused:?}");
    assert!(unused[0]
        .starts_with("/elsewhere/wind (geometry_msgs/msg/Vector3Stamped, 1 messages) not used"));
    assert!(unused[1].starts_with(
        "/rosout (rcl_interfaces/msg/Log, 1 messages) not used: not a type the figures use"
    ));
    // The Float64s take the stamp of the stamped message logged nearest.
    let d = figure_data(&rec).unwrap();
    assert_eq!(d.t, [1.0]);
    assert!((d.psi_d_deg[0] - psi.to_degrees()).abs() < 1e-9);
    assert!(d.uc[0].is_nan() && d.particle_north[0].is_nan());
}

#[test]
fn undecodable_messages_are_counted_and_a_bag_without_steps_is_nothing_to_plot() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.mcap");
    write_mcap(
        &path,
        &[
            (
                "/vessel/guidance/surge_ref",
                "std_msgs/msg/Float64",
                vec![
                    (1, float(1.0)),
                    (2, vec![0, 1, 0]),
                    (3, vec![0, 9, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8]),
                ],
            ),
            (
                "/vessel/nav/heading",
                "std_msgs/Float64",
                vec![(1, float(0.5))],
            ),
        ],
    );
    let rec = read_recording(&path).unwrap();
    assert_eq!(rec.surge_ref.len(), 1);
    assert_eq!(
        rec.heading.len(),
        1,
        "a schema name without /msg/ is the same type"
    );
    assert_eq!(rec.warnings.len(), 1, "{:?}", rec.warnings);
    assert!(rec.warnings[0]
        .starts_with("/vessel/guidance/surge_ref: 2 of 3 messages could not be decoded"));
    let e = figure_data(&rec).unwrap_err();
    assert!(
        e.to_string()
            .contains("nothing to plot: no guidance/tracking_error nor nav/position topic"),
        "{e}"
    );
}

#[test]
fn the_guidance_outputs_alone_still_draw_a_page() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("outputs.mcap");
    let steps = |f: &dyn Fn(f64) -> Vec<u8>| -> Vec<(u64, Vec<u8>)> {
        (0..50)
            .map(|k| (1_000 + 10 * k, f(0.05 * k as f64)))
            .collect()
    };
    write_mcap(
        &path,
        &[
            (
                "/vessel/guidance/surge_ref",
                "std_msgs/msg/Float64",
                steps(&|t| float(5.0 - t)),
            ),
            (
                "/vessel/guidance/tracking_error",
                "geometry_msgs/msg/Vector3Stamped",
                steps(&|t| vector(t, "ned", 1.0, -t)),
            ),
        ],
    );
    let rec = read_recording(&path).unwrap();
    let d = figure_data(&rec).unwrap();
    assert_eq!(d.t.len(), 50);
    assert!((d.ye[49] + 2.45).abs() < 1e-12 && (d.u_rd[49] - 2.55).abs() < 1e-12);
    assert!(d.north.iter().all(|v| v.is_nan()));
    // No position, no path: an empty trajectory panel, not a panic.
    let drawing = adaptive_los_report::plot::write_figures(
        &dir.path().join("f.png"),
        &dir.path().join("f.svg"),
        &d,
        "outputs only",
        &adaptive_los_bag::figure_notes(&rec, &d),
    )
    .unwrap();
    assert!(drawing.clipped.is_empty(), "{:?}", drawing.clipped);
}
