//! The node's logic on inputs that are valid one by one but must not
//! steer (issue 22): a backlog after a stop. Without DDS; times are the
//! node clock in seconds, passed in.

mod logic_support;

use adaptive_los_core::PointNed;
use adaptive_los_logic::guidance::{DropReason, GuidanceLogic, NoStep};
use logic_support::*;

/// A node on sim time (10x) stopped for 3 s of wall time: on the resume
/// it takes the positions queued from before the stop, some before and
/// some after the new /clock. None of them is answered: before the new
/// /clock the node's clock is as old as the stop, after it they are 30 s
/// old. The next fresh position is.
#[test]
fn a_backlog_after_a_stop_is_not_answered_on_sim_time() {
    let mut node = GuidanceLogic::new(open_loop_config()).unwrap();
    let p = |t: f64| PointNed::new(-3.0 + 4.0 * t, 2.0 + 4.0 * t);
    let mut updates = 0;
    let mut t = 0.0;
    // 20 Hz of sim time at 10x: 5 ms of wall time per position.
    for k in 0..200 {
        t = k as f64 * DT;
        updates += 1;
        node.on_clock(true, updates, 10.0 + t / 10.0);
        feed(&mut node, t, p(t)).unwrap();
    }
    let wall_stop = 10.0 + t / 10.0;
    // Resumed 3 s later: two queued positions before the new /clock ...
    for k in 1..=2 {
        let stamp = t + k as f64 * DT;
        node.on_clock(true, updates, wall_stop + 3.0 + 0.001 * k as f64);
        let r = feed_at(&mut node, stamp, p(stamp), t);
        assert!(
            matches!(r, Err(NoStep::Rejected(ref d)) if d.reason == DropReason::Late),
            "{r:?}"
        );
    }
    // ... and one after it: 30 s of sim time later.
    updates += 1;
    let now = t + 30.0;
    node.on_clock(true, updates, wall_stop + 3.01);
    let stamp = t + 3.0 * DT;
    let r = feed_at(&mut node, stamp, p(stamp), now);
    assert!(
        matches!(r, Err(NoStep::Rejected(ref d)) if d.reason == DropReason::Late),
        "{r:?}"
    );
    // A fresh one is answered.
    node.on_clock(true, updates, wall_stop + 3.02);
    assert!(feed_at(&mut node, now, p(now), now).is_ok());
    assert_eq!(node.dropped(DropReason::Late), 3);
}

/// `feed` with the node clock at `now` (not the stamp).
fn feed_at(
    node: &mut GuidanceLogic,
    stamp: f64,
    position: PointNed,
    now: f64,
) -> Result<adaptive_los_core::AnyOutput, NoStep> {
    node.on_heading(0.0, now).unwrap();
    node.on_velocity(vel(5.0, 0.0), now).unwrap();
    node.on_position(stamp, position, now)
}

/// A stop between the judgement and the publish (the process frozen
/// mid-step): a step whose references are ready more than input_timeout_s
/// of wall time after its position was judged fresh is not published, and
/// counted late; within the timeout it goes out.
#[test]
fn references_delayed_past_the_timeout_are_not_published() {
    let mut node = GuidanceLogic::new(open_loop_config()).unwrap();
    let timeout = node.config().input_timeout_s;
    assert!(node.check_answer_delay(0.9 * timeout).is_ok());
    let r = node.check_answer_delay(3.0);
    assert!(
        matches!(r, Err(NoStep::Rejected(ref d)) if d.reason == DropReason::Late && d.detail.contains("not published")),
        "{r:?}"
    );
    assert_eq!(node.dropped(DropReason::Late), 1);
}
