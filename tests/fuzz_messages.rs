//! Property tests of the message-to-core path: random and adversarial CDR
//! payloads of the guidance node's input messages (PointStamped, Float64,
//! TwistStamped, Path) through the deserialiser RustDDS uses, then whatever
//! decodes through the guidance node's `on_*_msg` handlers and path
//! parameter; and random field values and times straight into the
//! handlers. Nothing may panic and no output may be non-finite.
//!
//! `PROPTEST_CASES=100000 cargo test --release --test fuzz_messages` runs
//! longer.

use adaptive_los::shell::convert;
use adaptive_los_core::PointNed;
use adaptive_los_logic::frames::WorldFrame;
use adaptive_los_logic::guidance::{
    output_is_finite, GuidanceConfig, GuidanceLogic, Input, NoStep, RelativeVelocity, WAYPOINTS,
};
use adaptive_los_logic::NodeLogic;
use adaptive_los_ros::msg::{
    Float64, Header, Imu, NavSatFix, NavSatStatus, Odometry, Path, Point, PointStamped, Pose,
    PoseStamped, PoseWithCovariance, Quaternion, Time, Twist, TwistStamped, Vector3,
};
use adaptive_los_ros::ParamValue;
use byteorder::{BigEndian, ByteOrder, LittleEndian};
use proptest::prelude::*;
use rustdds::cdr_encoding;
use serde::{de::DeserializeOwned, Serialize};

fn encode<T: Serialize, BO: ByteOrder>(v: &T) -> Vec<u8> {
    cdr_encoding::to_vec::<T, BO>(v).expect("encodes")
}

fn decode<T: DeserializeOwned, BO: ByteOrder>(bytes: &[u8]) -> Option<T> {
    cdr_encoding::from_bytes::<T, BO>(bytes)
        .ok()
        .map(|(v, _)| v)
}

/// A node that has stepped for a while, so every handler meets live state.
fn live_node() -> GuidanceLogic {
    // With a datum, so fixes are converted too.
    let config = GuidanceConfig {
        datum_latitude_deg: 63.44,
        datum_longitude_deg: 10.4,
        ..GuidanceConfig::paper()
    };
    let mut node = GuidanceLogic::new(config).unwrap();
    for k in 0..100 {
        let t = 0.05 * k as f64;
        node.on_heading(1.2, t).unwrap();
        node.on_velocity(
            RelativeVelocity {
                ur_m_s: 5.0,
                vr_m_s: 0.1,
            },
            t,
        )
        .unwrap();
        node.on_position(t, PointNed::new(-20.0 + 1.5 * t, 10.0 + 4.8 * t), t)
            .unwrap();
    }
    node
}

/// Checks one position result: an output is finite, and so is every
/// diagnostics value that is a number.
fn check(node: &mut GuidanceLogic, r: Result<adaptive_los_core::AnyOutput, NoStep>, now: f64) {
    if let Ok(out) = r {
        assert!(output_is_finite(&out), "{out:?}");
    }
    let report = node.report(now);
    for (k, v) in &report.values {
        if let Ok(x) = v.parse::<f64>() {
            assert!(x.is_finite(), "diagnostics {k} = {v}");
        }
    }
}

/// Feeds every message type decoded from `bytes` to `node`.
fn feed_bytes<BO: ByteOrder>(node: &mut GuidanceLogic, bytes: &[u8], now: f64) {
    if let Some(m) = decode::<Float64, BO>(bytes) {
        let _ = convert::feed_heading(node, &m, now);
    }
    if let Some(m) = decode::<TwistStamped, BO>(bytes) {
        let _ = convert::feed_velocity(node, &m, now);
    }
    if let Some(m) = decode::<Path, BO>(bytes) {
        // As the event loop does: through the parameter (validated whole).
        let _ = node.set_param(
            WAYPOINTS,
            &ParamValue::DoubleArray(convert::path_waypoints(&m, WorldFrame::Ned)),
        );
    }
    if let Some(m) = decode::<Imu, BO>(bytes) {
        let _ = convert::feed_imu(node, &m, now);
    }
    if let Some(m) = decode::<PointStamped, BO>(bytes) {
        let r = convert::feed_position(node, &m, now);
        check(node, r, now);
    }
    if let Some(m) = decode::<Odometry, BO>(bytes) {
        let r = convert::feed_odometry(node, &m, now);
        check(node, r, now);
    }
    if let Some(m) = decode::<NavSatFix, BO>(bytes) {
        let r = convert::feed_fix(node, &m, now);
        check(node, r, now);
    }
}

/// Doubles a sensor may send: ordinary, huge, tiny, signed zero, NaN, inf.
fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -100.0..100.0f64,
        2 => -2e6..2e6f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(f64::MAX),
        1 => Just(f64::MIN_POSITIVE),
        1 => Just(-0.0),
        1 => Just(5e-324),
        1 => any::<f64>(),
    ]
}

fn any_time() -> impl Strategy<Value = Time> {
    prop_oneof![
        3 => (0i32..100, 0u32..1_000_000_000).prop_map(|(s, n)| Time::new(s, n)),
        1 => (any::<i32>(), any::<u32>()).prop_map(|(s, n)| Time::new(s, n)),
    ]
}

fn any_header() -> impl Strategy<Value = Header> {
    (any_time(), "[a-z_]{0,12}").prop_map(|(t, f)| Header::new(t, f))
}

fn point_stamped() -> impl Strategy<Value = PointStamped> {
    (any_header(), any_f64(), any_f64(), any_f64()).prop_map(|(header, x, y, z)| PointStamped {
        header,
        point: Point { x, y, z },
    })
}

fn twist_stamped() -> impl Strategy<Value = TwistStamped> {
    (any_header(), any_f64(), any_f64(), any_f64()).prop_map(|(header, x, y, r)| TwistStamped {
        header,
        twist: Twist {
            linear: Vector3 { x, y, z: 0.0 },
            angular: Vector3 {
                x: 0.0,
                y: 0.0,
                z: r,
            },
        },
    })
}

fn path() -> impl Strategy<Value = Path> {
    (
        any_header(),
        prop::collection::vec((any_f64(), any_f64()), 0..6),
    )
        .prop_map(|(header, pts)| Path {
            header: header.clone(),
            poses: pts
                .into_iter()
                .map(|(x, y)| PoseStamped {
                    header: header.clone(),
                    pose: Pose {
                        position: Point { x, y, z: 0.0 },
                        orientation: Quaternion::default(),
                    },
                })
                .collect(),
        })
}

fn odometry() -> impl Strategy<Value = Odometry> {
    (
        any_header(),
        (any_f64(), any_f64()),
        (any_f64(), any_f64(), any_f64(), any_f64()),
    )
        .prop_map(|(header, (x, y), (qx, qy, qz, qw))| Odometry {
            header,
            child_frame_id: "base_link".to_string(),
            pose: PoseWithCovariance {
                pose: Pose {
                    position: Point { x, y, z: 0.0 },
                    orientation: Quaternion {
                        x: qx,
                        y: qy,
                        z: qz,
                        w: qw,
                    },
                },
                ..PoseWithCovariance::default()
            },
            ..Odometry::default()
        })
}

fn nav_sat_fix() -> impl Strategy<Value = NavSatFix> {
    (any_header(), -2i8..3, any_f64(), any_f64(), any_f64()).prop_map(
        |(header, status, latitude, longitude, c)| NavSatFix {
            header,
            status: NavSatStatus { status, service: 1 },
            latitude,
            longitude,
            altitude: 0.0,
            position_covariance: [c, 0.0, 0.0, 0.0, c, 0.0, 0.0, 0.0, c],
            position_covariance_type: 2,
        },
    )
}

/// One valid encoding of a random message of any input type.
fn valid_payload() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        // Boxed: the unboxed strategy types overflow a test thread's stack
        // in debug builds.
        point_stamped()
            .prop_map(|m| encode::<_, LittleEndian>(&m))
            .boxed(),
        any_f64()
            .prop_map(|data| encode::<_, LittleEndian>(&Float64 { data }))
            .boxed(),
        twist_stamped()
            .prop_map(|m| encode::<_, LittleEndian>(&m))
            .boxed(),
        path().prop_map(|m| encode::<_, LittleEndian>(&m)).boxed(),
        odometry()
            .prop_map(|m| encode::<_, LittleEndian>(&m))
            .boxed(),
        nav_sat_fix()
            .prop_map(|m| encode::<_, LittleEndian>(&m))
            .boxed(),
    ]
}

/// A mutation of a valid payload: flipped bytes, truncation, a length
/// prefix set to a huge value, random bytes appended.
#[derive(Debug, Clone)]
enum Mutation {
    Flip(usize, u8),
    Truncate(usize),
    HugeLength(usize),
    Append(Vec<u8>),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1u8..=255).prop_map(|(i, b)| Mutation::Flip(i, b)),
        any::<usize>().prop_map(Mutation::Truncate),
        any::<usize>().prop_map(Mutation::HugeLength),
        prop::collection::vec(any::<u8>(), 0..32).prop_map(Mutation::Append),
    ]
}

fn mutate(mut bytes: Vec<u8>, ms: &[Mutation]) -> Vec<u8> {
    for m in ms {
        let n = bytes.len();
        match m {
            Mutation::Flip(i, b) if n > 0 => bytes[i % n] ^= b,
            Mutation::Truncate(i) if n > 0 => bytes.truncate(i % n),
            // Aligned 4-byte words are where CDR keeps string and sequence
            // lengths.
            Mutation::HugeLength(i) if n >= 4 => {
                let at = (i % (n / 4)) * 4;
                bytes[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
            }
            Mutation::Append(extra) => bytes.extend_from_slice(extra),
            _ => {}
        }
    }
    bytes
}

/// Operations on the node, with node-clock times that may go back.
#[derive(Debug, Clone)]
enum Op {
    Heading(f64),
    Velocity(f64, f64),
    Position(f64, f64, f64),
    Path(Path),
    Report,
    Advance(f64),
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        3 => any_f64().prop_map(Op::Heading),
        3 => (any_f64(), any_f64()).prop_map(|(u, v)| Op::Velocity(u, v)),
        5 => (any_f64(), any_f64(), any_f64()).prop_map(|(s, x, y)| Op::Position(s, x, y)),
        1 => path().prop_map(Op::Path),
        1 => Just(Op::Report),
        3 => prop_oneof![0.0..0.2f64, -300.0..300.0f64].prop_map(Op::Advance),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(512)
    ))]

    /// Random bytes: whatever decodes is handled without a panic.
    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        let mut node = live_node();
        feed_bytes::<LittleEndian>(&mut node, &bytes, 5.0);
        feed_bytes::<BigEndian>(&mut node, &bytes, 5.05);
    }

    /// Valid payloads with adversarial field values, then mutated.
    #[test]
    fn adversarial_payloads_never_panic_nor_give_non_finite_outputs(
        payload in valid_payload(),
        mutations in prop::collection::vec(mutation(), 0..4),
        now in 4.9..6.0f64,
    ) {
        let mut node = live_node();
        let bytes = mutate(payload, &mutations);
        feed_bytes::<LittleEndian>(&mut node, &bytes, now);
    }

    /// Valid messages with random field values, decoded and handled, and
    /// random sequences of field values and clock jumps straight into the
    /// handlers: no panic, every output finite, and a node that sees one
    /// good sample set afterwards still steps.
    #[test]
    fn random_field_values_and_times_never_give_non_finite_outputs(
        ops in prop::collection::vec(op(), 1..60),
    ) {
        let mut node = live_node();
        let mut now = 5.0;
        for op in ops {
            match op {
                Op::Heading(h) => {
                    let m: Float64 = decode::<_, LittleEndian>(&encode::<_, LittleEndian>(&Float64 { data: h })).unwrap();
                    let _ = convert::feed_heading(&mut node, &m, now);
                }
                Op::Velocity(u, v) => {
                    let _ = node.on_velocity(RelativeVelocity { ur_m_s: u, vr_m_s: v }, now);
                }
                Op::Position(s, x, y) => {
                    let r = node.on_position(s, PointNed::new(x, y), now);
                    check(&mut node, r, now);
                }
                Op::Path(p) => {
                    // As the shell takes a nav_msgs/Path.
                    let stamp = p.header.stamp.to_nanos() as f64 * 1e-9;
                    if let Ok(Some(change)) = node.path_change(stamp, convert::path_waypoints(&p, WorldFrame::Ned)) {
                        let _ = node.set_params(&change);
                    }
                }
                Op::Report => check(&mut node, Err(NoStep::Waiting(Input::Position)), now),
                Op::Advance(dt) => now += dt,
            }
        }
        // Good inputs, stamped well after anything seen: references again
        // (possibly after a restart or a gap), finite.
        let mut stepped = false;
        for k in 0..200 {
            now += 0.05;
            let stamp = 1e5 + 0.05 * k as f64;
            node.on_heading(0.0, now).unwrap();
            node.on_velocity(RelativeVelocity { ur_m_s: 5.0, vr_m_s: 0.0 }, now).unwrap();
            let r = node.on_position(stamp, PointNed::new(10.0, 10.0), now);
            stepped |= r.is_ok();
            check(&mut node, r, now);
        }
        prop_assert!(stepped, "the node recovers on good data");
    }
}

/// The handlers see exactly what the wire carried: a round trip through
/// CDR of a PointStamped steps the node like a direct call.
#[test]
fn decoded_messages_reach_the_core_unchanged() {
    let msg = PointStamped {
        header: Header::new(Time::new(5, 50_000_000), "ned"),
        point: Point {
            x: -12.5,
            y: 33.25,
            z: 0.0,
        },
    };
    let back: PointStamped = decode::<_, LittleEndian>(&encode::<_, LittleEndian>(&msg)).unwrap();
    let mut a = live_node();
    let mut b = a.clone();
    let ra = convert::feed_position(&mut a, &back, 5.05).unwrap();
    let stamp = adaptive_los_ros::msg::time_to_secs(&msg.header.stamp);
    let rb = b
        .on_position(stamp, PointNed::new(-12.5, 33.25), 5.05)
        .unwrap();
    assert_eq!(ra, rb);
    // A truncated payload does not decode (and so never reaches the core).
    let bytes = encode::<_, LittleEndian>(&msg);
    assert!(decode::<PointStamped, LittleEndian>(&bytes[..bytes.len() - 1]).is_none());
}
