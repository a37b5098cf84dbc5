//! The header stamps of the inputs used beside each position (issue 13,
//! "check every input's stamp"): a relative velocity or an IMU heading
//! whose stamps are unset or far from the positions' is reported, and
//! still used (it is fresh on arrival). Fed through the shell's message
//! conversion, as the event loop does.

// The node logic tests' helpers, shared with the logic crate's own tests.
#[path = "../crates/adaptive_los_logic/tests/logic_support/mod.rs"]
mod logic_support;

use adaptive_los::shell::convert;
use adaptive_los_logic::guidance::{GuidanceConfig, GuidanceLogic};
use adaptive_los_logic::Level;
use adaptive_los_ros::msg::{
    time_from_secs, Float64, Header, Imu, PointStamped, Quaternion, TwistStamped,
};
use logic_support::{value, DT};

fn header(stamp_s: f64) -> Header {
    Header {
        stamp: time_from_secs(stamp_s),
        frame_id: String::new(),
    }
}

fn velocity(stamp_s: f64) -> TwistStamped {
    let mut m = TwistStamped {
        header: header(stamp_s),
        ..TwistStamped::default()
    };
    m.twist.linear.x = 5.0;
    m
}

fn position(t: f64) -> PointStamped {
    let mut m = PointStamped {
        header: header(t),
        ..PointStamped::default()
    };
    m.point.x = -3.0 + 4.0 * t;
    m.point.y = 2.0 + 4.0 * t;
    m
}

/// 10 s of steps at 20 Hz: heading as `std_msgs/Float64` (no stamp), the
/// velocity stamped `velocity_stamp(t)`. Returns the steps made.
fn run(node: &mut GuidanceLogic, from_s: f64, velocity_stamp: impl Fn(f64) -> f64) -> usize {
    let mut steps = 0;
    for k in 0..200 {
        let t = from_s + k as f64 * DT;
        convert::feed_heading(node, &Float64 { data: 0.0 }, t).unwrap();
        convert::feed_velocity(node, &velocity(velocity_stamp(t)), t).unwrap();
        steps += convert::feed_position(node, &position(t), t).is_ok() as usize;
    }
    steps
}

#[test]
fn stamps_that_agree_with_the_positions_say_nothing() {
    let mut node = GuidanceLogic::new(GuidanceConfig::paper()).unwrap();
    // A velocity log stamped 0.2 s before each position: within
    // input_timeout_s (1 s).
    assert_eq!(run(&mut node, 5.0, |t| t - 0.2), 200);
    let r = node.report(15.0);
    assert!(!r.message.contains("stamp"), "{}", r.message);
    assert_eq!(value(&r, "stamps_unset_relative_velocity"), "0");
    assert_eq!(value(&r, "stamps_skewed_relative_velocity"), "0");
    assert_eq!(value(&r, "stamp_lag_relative_velocity_s"), "0.200");
    // Float64 has no header: nothing to check.
    assert_eq!(value(&r, "stamp_lag_heading_s"), "-");
}

#[test]
fn a_simulation_that_starts_at_zero_is_not_unset() {
    let mut node = GuidanceLogic::new(GuidanceConfig::paper()).unwrap();
    // Sim time from 0: the first velocity and position are both stamped 0.
    assert_eq!(run(&mut node, 0.0, |t| t), 200);
    let r = node.report(10.0);
    assert!(!r.message.contains("stamp"), "{}", r.message);
    assert_eq!(value(&r, "stamps_unset_relative_velocity"), "0");
    assert_eq!(value(&r, "stamps_skewed_relative_velocity"), "0");
}

#[test]
fn unset_velocity_stamps_are_reported_and_the_velocity_still_used() {
    let mut node = GuidanceLogic::new(GuidanceConfig::paper()).unwrap();
    assert_eq!(run(&mut node, 5.0, |_| 0.0), 200);
    let r = node.report(15.0);
    assert_eq!(r.level, Level::Warn, "{}", r.message);
    assert!(
        r.message.contains(
            "relative_velocity header stamps are unset (0) in 200 steps since the last report"
        ),
        "{}",
        r.message
    );
    assert_eq!(value(&r, "stamps_unset_relative_velocity"), "200");
    // Fixed at the source: the next report is clean, the total stays.
    run(&mut node, 15.0, |t| t);
    let r = node.report(25.0);
    assert!(!r.message.contains("stamp"), "{}", r.message);
    assert_eq!(value(&r, "stamps_unset_relative_velocity"), "200");
    assert_eq!(value(&r, "stamp_lag_relative_velocity_s"), "0.000");
}

#[test]
fn a_velocity_stamped_seconds_from_the_positions_is_reported() {
    let mut node = GuidanceLogic::new(GuidanceConfig::paper()).unwrap();
    // A replayed log 3 s behind the live positions.
    assert_eq!(run(&mut node, 5.0, |t| t - 3.0), 200);
    let r = node.report(15.0);
    assert_eq!(r.level, Level::Warn, "{}", r.message);
    assert!(
        r.message.contains("relative_velocity stamped 3.0 s before the position it was used with (more than input_timeout_s in 200 steps"),
        "{}",
        r.message
    );
    assert_eq!(value(&r, "stamps_skewed_relative_velocity"), "200");
    assert_eq!(value(&r, "stamp_lag_relative_velocity_s"), "3.000");
    // And ahead of them.
    run(&mut node, 15.0, |t| t + 1.5);
    let r = node.report(25.0);
    assert!(r.message.contains("stamped 1.5 s after"), "{}", r.message);
    assert_eq!(value(&r, "stamps_skewed_relative_velocity"), "400");
}

#[test]
fn an_imu_heading_stamp_is_checked_and_a_float64_heading_clears_it() {
    let mut node = GuidanceLogic::new(GuidanceConfig::paper()).unwrap();
    let imu = |stamp_s: f64| Imu {
        header: Header {
            stamp: time_from_secs(stamp_s),
            frame_id: "base_link_frd".to_string(),
        },
        orientation: Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        },
        ..Imu::default()
    };
    for k in 0..100 {
        let t = 5.0 + k as f64 * DT;
        convert::feed_imu(&mut node, &imu(0.0), t).unwrap();
        convert::feed_velocity(&mut node, &velocity(t), t).unwrap();
        convert::feed_position(&mut node, &position(t), t).unwrap();
    }
    let r = node.report(10.0);
    assert!(
        r.message
            .contains("heading header stamps are unset (0) in 100 steps"),
        "{}",
        r.message
    );
    // Back to an unstamped compass: no stamp to judge.
    run(&mut node, 10.0, |t| t);
    let r = node.report(20.0);
    assert!(!r.message.contains("stamp"), "{}", r.message);
    assert_eq!(value(&r, "stamps_unset_heading"), "100");
}
