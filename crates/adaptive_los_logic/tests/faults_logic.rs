//! Robustness of the guidance node's logic under bad input, without DDS:
//! every bad message is dropped, counted and reported with the observer
//! state untouched; restarts and stamp glitches; stale inputs and gaps.
//! Degenerate motion and the closed loop with faults are in
//! `faults_logic_motion.rs`.
//!
//! Times are the node clock in seconds, passed in.

mod logic_support;

use adaptive_los_core::Measurement;
use adaptive_los_core::{
    AdaptiveLos, AdaptiveLosParams, AnyLaw, GuidanceLaw, LawKind, LawParams, PointNed, WaypointPath,
};
use adaptive_los_logic::guidance::{
    output_is_finite, DropReason, GuidanceConfig, GuidanceLogic, Input, NoStep, NodeEvent,
};
use adaptive_los_logic::Level;
use adaptive_los_logic::NodeLogic;
use adaptive_los_params::ParamValue;
use logic_support::*;

// ------------------------------------------------------------ bad messages

/// Every kind of bad message is dropped, counted under its reason, makes
/// the next report WARN with the count, and leaves the observers exactly as
/// they were: a twin that never saw it produces bit-identical outputs.
#[test]
fn bad_messages_are_dropped_counted_and_leave_the_observers_untouched() {
    let (mut node, t) = warmed_up();
    let twin = node.clone();
    let p = PointNed::new(36.0, 42.0);
    type Bad<'a> = Box<dyn Fn(&mut GuidanceLogic) -> Result<(), NoStep> + 'a>;
    let cases: Vec<(DropReason, Bad)> = vec![
        (
            DropReason::NonFinite,
            Box::new(|n| n.on_heading(f64::NAN, t)),
        ),
        (
            DropReason::NonFinite,
            Box::new(|n| n.on_heading(f64::INFINITY, t)),
        ),
        (
            DropReason::NonFinite,
            Box::new(|n| n.on_velocity(vel(f64::NAN, 0.0), t)),
        ),
        (
            DropReason::NonFinite,
            Box::new(|n| n.on_velocity(vel(5.0, f64::NEG_INFINITY), t)),
        ),
        (
            DropReason::NonFinite,
            Box::new(|n| {
                n.on_position(t + DT, PointNed::new(f64::NAN, 0.0), t)
                    .map(|_| ())
            }),
        ),
        (
            DropReason::NonFinite,
            Box::new(|n| n.on_position(f64::NAN, p, t).map(|_| ())),
        ),
        (
            DropReason::PositionOutOfRange,
            Box::new(|n| {
                n.on_position(t + DT, PointNed::new(2e6, 0.0), t)
                    .map(|_| ())
            }),
        ),
        (
            DropReason::PositionOutOfRange,
            Box::new(|n| {
                n.on_position(t + DT, PointNed::new(8e5, -8e5), t)
                    .map(|_| ())
            }),
        ),
        (
            DropReason::SpeedOutOfRange,
            Box::new(|n| n.on_velocity(vel(31.0, 0.0), t)),
        ),
        (
            DropReason::SpeedOutOfRange,
            Box::new(|n| n.on_velocity(vel(5.0, -40.0), t)),
        ),
        (
            DropReason::StampBackwards,
            Box::new(|n| n.on_position(t, p, t).map(|_| ())),
        ),
        (
            DropReason::StampBackwards,
            Box::new(|n| n.on_position(t - 0.5, p, t).map(|_| ())),
        ),
        (
            DropReason::StampJumpAhead,
            Box::new(|n| n.on_position(t + 100.0, p, t + DT).map(|_| ())),
        ),
    ];
    let mut expected = [0u64; 5];
    for (k, (reason, bad)) in cases.iter().enumerate() {
        match bad(&mut node) {
            Err(NoStep::Rejected(d)) => assert_eq!(d.reason, *reason, "case {k}: {d}"),
            other => panic!("case {k}: expected a drop for {reason:?}, got {other:?}"),
        }
        expected[DropReason::ALL.iter().position(|r| r == reason).unwrap()] += 1;
    }
    let report = node.report(t + DT);
    assert_eq!(report.level, Level::Warn, "{}", report.message);
    assert!(
        report.message.contains("dropped 13 input messages"),
        "{}",
        report.message
    );
    assert_eq!(value(&report, "rejected_messages"), "13");
    assert_eq!(value(&report, "dropped_since_last_report"), "13");
    for (r, n) in DropReason::ALL.iter().zip(expected) {
        assert_eq!(
            value(&report, &format!("dropped_{}", r.key())),
            n.to_string()
        );
        assert_eq!(node.dropped(*r), n);
    }
    // The next good message gives exactly what the twin gives.
    let mut twin = twin;
    let a = feed(&mut node, t + DT, p).unwrap();
    let b = feed(&mut twin, t + DT, p).unwrap();
    assert_eq!(a, b);
    // No drop since the previous report: the WARN is gone.
    let report = node.report(t + 2.0 * DT);
    assert!(report.level <= Level::Warn);
    assert!(!report.message.contains("dropped"), "{}", report.message);
    assert_eq!(value(&report, "dropped_since_last_report"), "0");
    assert_eq!(value(&report, "rejected_messages"), "13");
}

/// The WARN covers every report period with a drop in it, not only when the
/// very last message was bad.
#[test]
fn diagnostics_warn_when_any_message_was_dropped_since_the_previous_report() {
    let (mut node, mut t) = warmed_up();
    let _ = node.report(t);
    node.on_heading(f64::NAN, t).unwrap_err();
    for _ in 0..5 {
        t += DT;
        feed(&mut node, t, PointNed::new(40.0, 42.0)).unwrap();
    }
    let r = node.report(t);
    assert_eq!(r.level, Level::Warn, "{}", r.message);
    assert!(
        r.message.contains("dropped 1 input messages"),
        "{}",
        r.message
    );
    assert!(r.message.contains("non_finite 1"), "{}", r.message);
    let r = node.report(t + 0.5);
    assert!(!r.message.contains("dropped"), "{}", r.message);
    assert_eq!(value(&r, "dropped_since_last_report"), "0");
}

/// A message the middleware could not deliver is counted per input, makes
/// the next report WARN with the counts, and changes nothing else: the
/// report after it is clean again and the next step equals a twin's.
#[test]
fn receive_errors_are_counted_and_reported() {
    let (mut node, t) = warmed_up();
    let mut twin = node.clone();
    node.report(t);
    node.on_receive_error(Input::Heading);
    node.on_receive_error(Input::Heading);
    node.on_receive_error(Input::Path);
    let r = node.report(t + 0.5);
    assert_eq!(r.level, Level::Warn, "{}", r.message);
    assert!(
        r.message.contains(
            "3 input messages could not be received since the last report (heading 2, path 1)"
        ),
        "{}",
        r.message
    );
    assert_eq!(value(&r, "receive_errors_heading"), "2");
    assert_eq!(value(&r, "receive_errors_path"), "1");
    assert_eq!(value(&r, "receive_errors_position"), "0");
    assert_eq!(node.receive_errors(Input::Heading), 2);
    let p = PointNed::new(-3.0 + 4.0 * (t + DT), 2.0 + 4.0 * (t + DT));
    assert_eq!(feed(&mut node, t + DT, p), feed(&mut twin, t + DT, p));
    let r = node.report(t + 1.0);
    assert!(
        !r.message.contains("could not be received"),
        "{}",
        r.message
    );
    assert_eq!(value(&r, "receive_errors_heading"), "2");
}

#[test]
fn waypoints_beyond_max_position_are_rejected() {
    let mut node = GuidanceLogic::new(GuidanceConfig::paper()).unwrap();
    let err = node
        .set_param(
            "waypoints",
            &ParamValue::DoubleArray(vec![0.0, 0.0, 2e6, 0.0]),
        )
        .unwrap_err();
    assert!(err.to_string().contains("max_position_m"), "{err}");
    let err = node
        .set_param("max_position_m", &ParamValue::Double(-1.0))
        .unwrap_err();
    assert!(err.to_string().contains("max_position_m"), "{err}");
    assert_eq!(*node.config(), GuidanceConfig::paper());
}

// ---------------------------------------------------- restarts and stamps

#[test]
fn a_stamp_far_back_means_the_source_restarted_and_guidance_restarts() {
    let (mut node, t) = warmed_up();
    assert!(node.last_output().unwrap().time_s > 9.0);
    let _ = node.take_events();
    // The sim restarted: time back to 0 (more than input_timeout_s back),
    // and on from there. The first two are held; the third confirms.
    for k in 0..2 {
        let r = feed(
            &mut node,
            -2.0 * DT + k as f64 * DT,
            PointNed::new(-20.0, 10.0),
        );
        assert!(
            matches!(&r, Err(NoStep::Rejected(d)) if d.reason == DropReason::StampBackwards),
            "{r:?}"
        );
    }
    let out = feed(&mut node, 0.0, PointNed::new(-20.0, 10.0)).unwrap();
    assert_eq!(
        out.time_s, 0.0,
        "the particle restarted at the first waypoint"
    );
    assert_eq!(out.adaptive().unwrap().observer.theta_x_hat_m_s, 0.0);
    assert_eq!(out.adaptive().unwrap().observer.theta_y_hat_m_s, 0.0);
    assert_eq!(
        node.take_events(),
        vec![NodeEvent::SourceRestarted {
            from_s: t,
            to_s: 0.0
        }]
    );
    let r = node.report(0.0);
    assert_eq!(value(&r, "source_restarts"), "1");
    assert!(r.message.contains("source restarted"), "{}", r.message);
    assert_eq!(
        value(&r, "rejected_messages"),
        "2",
        "the two held positions"
    );
    // And it steps on from there.
    feed(&mut node, DT, PointNed::new(-19.8, 10.0)).unwrap();
}

/// One bad stamp among good ones, ahead (+3 s, +4.9 s, nanosec = 2^32 - 1,
/// i.e. +4.295 s) or behind (sec = 0): dropped, and the node goes on
/// exactly as if it had never come: same references, same learned current,
/// no restart (issue 13, defects 2 and 3).
#[test]
fn a_single_bad_stamp_never_restarts_guidance_nor_touches_the_estimate() {
    type Glitch = (&'static str, fn(f64) -> f64);
    let glitches: [Glitch; 4] = [
        ("+3 s", |t| t + 3.0),
        ("+4.9 s", |t| t + 4.9),
        ("nanosec 2^32-1", |t| t.floor() + 4.294_967_295),
        ("sec = 0", |t| t.fract()),
    ];
    for (name, glitch) in glitches {
        let (mut node, t0) = warmed_up();
        let (mut twin, _) = warmed_up();
        let _ = node.take_events();
        let p = |t: f64| PointNed::new(-3.0 + 4.0 * t, 2.0 + 4.0 * t);
        let bad_t = glitch(t0 + DT);
        let r = node.on_position(bad_t, p(t0 + DT), t0 + DT);
        assert!(matches!(r, Err(NoStep::Rejected(_))), "{name}: {r:?}");
        for k in 1..=40 {
            let t = t0 + k as f64 * DT;
            let a = feed(&mut node, t, p(t)).unwrap_or_else(|e| panic!("{name}: {e:?} at {t}"));
            let b = feed(&mut twin, t, p(t)).unwrap();
            assert_eq!(a, b, "{name}: at {t}");
        }
        let events = restarts_and_gaps(node.take_events());
        assert!(events.is_empty(), "{name}: no restart, no gap: {events:?}");
        let r = node.report(t0 + 2.0);
        assert_eq!(value(&r, "source_restarts"), "0", "{name}");
        assert_eq!(value(&r, "rejected_messages"), "1", "{name}");
    }
}

/// A stamp far ahead while the node clock says little time passed is a
/// glitch: dropped. A jump that persists is accepted once the node clock
/// agrees (after reset_after_s), as a gap.
#[test]
fn a_stamp_glitch_far_ahead_is_dropped_and_a_real_jump_accepted_as_a_gap() {
    let (mut node, t) = warmed_up();
    let p = PointNed::new(40.0, 42.0);
    // One glitched stamp among good ones.
    let glitch = node.on_position(t + 1000.0, p, t + 0.01);
    assert!(
        matches!(&glitch, Err(NoStep::Rejected(d)) if d.reason == DropReason::StampJumpAhead),
        "{glitch:?}"
    );
    let before = feed(&mut node, t + DT, p).unwrap();
    assert!((before.time_s - (t + DT)).abs() < 1e-9);
    // The source really jumped 100 s ahead: dropped while the node clock
    // has not caught up, accepted as a gap once it has.
    let mut now = t + DT;
    let mut dropped = 0;
    let out = loop {
        now += DT;
        node.on_heading(0.0, now).unwrap();
        node.on_velocity(vel(5.0, 0.0), now).unwrap();
        match node.on_position(now + 100.0, p, now) {
            Ok(out) => break out,
            Err(NoStep::Rejected(d)) if d.reason == DropReason::StampJumpAhead => dropped += 1,
            Err(e) => panic!("{e:?}"),
        }
    };
    // Dropped while the node clock disagrees, then held for two more
    // positions until three agree.
    assert!(
        (now - (t + DT) - 5.0 - 2.0 * DT).abs() < 0.06,
        "accepted after reset_after_s: {now}"
    );
    assert!(dropped >= 98, "{dropped}");
    assert!(
        (out.time_s - (now + 100.0)).abs() < 1e-6,
        "the particle clock ran on"
    );
    assert!(node
        .take_events()
        .iter()
        .any(|e| matches!(e, NodeEvent::ResumedAfterGap { .. })));
}

// ------------------------------------------------------------ stale inputs

/// Position staleness is reported even when no position arrives at all,
/// and the node resumes by itself on fresh data.
#[test]
fn stale_position_is_reported_without_any_message_and_fresh_data_resumes() {
    let (mut node, t) = warmed_up();
    assert!(node.report(t).level <= Level::Warn);
    // Nothing arrives for 2 s.
    let r = node.report(t + 2.0);
    assert_eq!(r.level, Level::Stale);
    assert!(r.message.contains("stale position"), "{}", r.message);
    assert!(r.message.contains("heading") && r.message.contains("relative_velocity"));
    // Heading and velocity come back; position still missing.
    node.on_heading(0.0, t + 2.5).unwrap();
    node.on_velocity(vel(5.0, 0.0), t + 2.5).unwrap();
    let r = node.report(t + 2.5);
    assert_eq!(r.level, Level::Stale);
    assert!(
        r.message.contains("stale position (2.5 s old)"),
        "{}",
        r.message
    );
    assert!(!r.message.contains("heading"), "{}", r.message);
    // A position: references again, integrated across 2.55 s (< reset_after_s).
    let out = feed(&mut node, t + 2.55, PointNed::new(48.0, 52.0)).unwrap();
    assert!((out.time_s - (t + 2.55)).abs() < 1e-9);
    assert!(node.report(t + 2.6).level <= Level::Warn);
    let events = restarts_and_gaps(node.take_events());
    assert!(
        events.is_empty(),
        "no gap reset below reset_after_s: {events:?}"
    );
}

/// A gap longer than reset_after_s: the particle's clock runs on by the gap,
/// theta_x_hat and theta_y_hat are kept, xe_hat and ye_hat are seeded with
/// the measured errors, and no observer is integrated across the gap.
#[test]
fn a_long_gap_reinitialises_the_observers_and_keeps_the_current() {
    let (mut node, t) = warmed_up();
    let before = *node.last_output().unwrap();
    assert!(before.adaptive().unwrap().observer.theta_x_hat_m_s.abs() > 1e-3);
    assert!(before.adaptive().unwrap().observer.theta_y_hat_m_s.abs() > 1e-3);
    let _ = node.take_events();
    let t1 = t + 8.0;
    let r = node.report(t1 - 0.01);
    assert_eq!(r.level, Level::Stale);
    let out = feed(&mut node, t1, PointNed::new(70.0, 60.0)).unwrap();
    assert!(
        (out.time_s - t1).abs() < 1e-9,
        "particle clock ran on by the gap"
    );
    assert_eq!(
        out.adaptive().unwrap().observer.theta_x_hat_m_s,
        before.adaptive().unwrap().observer.theta_x_hat_m_s
    );
    assert_eq!(
        out.adaptive().unwrap().observer.theta_y_hat_m_s,
        before.adaptive().unwrap().observer.theta_y_hat_m_s
    );
    assert_eq!(out.adaptive().unwrap().observer.xe_hat_m, out.errors.xe_m);
    assert_eq!(out.adaptive().unwrap().observer.ye_hat_m, out.errors.ye_m);
    match node.take_events().as_slice() {
        [NodeEvent::ResumedAfterGap { gap_s }] => assert!((gap_s - 8.0).abs() < 1e-9, "{gap_s}"),
        other => panic!("{other:?}"),
    }
    let r = node.report(t1);
    assert_eq!(value(&r, "gap_resumes"), "1");
    assert!(
        r.message.contains("observers re-initialised"),
        "{}",
        r.message
    );
    // The step after integrates normally again (theta_y_hat; theta_x_hat
    // is held: u_rd is at its 20 m/s limit 40 m behind the particle, which
    // cannot wait by more than standing still, docs/EQUATIONS.md 10.1).
    let next = feed(&mut node, t1 + DT, PointNed::new(70.2, 60.2)).unwrap();
    assert_ne!(
        next.adaptive().unwrap().observer.theta_y_hat_m_s,
        out.adaptive().unwrap().observer.theta_y_hat_m_s
    );
}

#[test]
fn step_after_gap_in_the_core_and_the_fallback_of_the_comparison_laws() {
    let path = WaypointPath::from_flat(&[0.0, 0.0, 100.0, 0.0, 100.0, 300.0]).unwrap();
    let meas = |n: f64, e: f64| Measurement {
        position_ned: PointNed::new(n, e),
        heading_rad: 0.0,
        ur_m_s: 5.0,
        vr_m_s: 0.5,
    };
    let mut law = AdaptiveLos::new(AdaptiveLosParams::default(), path.clone()).unwrap();
    for k in 0..100 {
        law.step(&meas(0.2 * k as f64, 3.0), DT).unwrap();
    }
    let before = law.observer();
    let current = law.current_estimate();
    // 30 s gap: the particle moves 150 m, past the first waypoint, onto
    // segment 1 (East): the current is re-expressed in the new frame.
    let out = law.step_after_gap(&meas(100.0, 50.0), 30.0).unwrap();
    assert_eq!(out.segment, 1);
    assert!((out.time_s - (99.0 * DT + 30.0)).abs() < 1e-9);
    let c = out.detail.current;
    assert!((c.speed_m_s - current.speed_m_s).abs() < 1e-12);
    assert!((c.direction_rad - current.direction_rad).abs() < 1e-12);
    assert_eq!(out.detail.observer.xe_hat_m, out.errors.xe_m);
    assert_eq!(out.detail.observer.ye_hat_m, out.errors.ye_m);
    assert_ne!(out.detail.observer.theta_x_hat_m_s, before.theta_x_hat_m_s);
    // Errors leave the state untouched.
    let snapshot = law.clone();
    assert!(law.step_after_gap(&meas(f64::NAN, 0.0), 10.0).is_err());
    assert!(law.step_after_gap(&meas(0.0, 0.0), 0.0).is_err());
    assert!(law.step_after_gap(&meas(0.0, 0.0), f64::INFINITY).is_err());
    assert_eq!(law.observer(), snapshot.observer());
    // The comparison laws fall back to reset(): particle at the start.
    for kind in [LawKind::Los, LawKind::Ilos, LawKind::Alos] {
        let mut l = AnyLaw::new(
            LawParams::matching(kind, &AdaptiveLosParams::default()),
            path.clone(),
        )
        .unwrap();
        for k in 0..100 {
            l.step(&meas(0.2 * k as f64, 3.0), DT).unwrap();
        }
        assert!(l.step_after_gap(&meas(f64::NAN, 0.0), 10.0).is_err());
        let out = l.step_after_gap(&meas(100.0, 50.0), 30.0).unwrap();
        assert_eq!(out.time_s, 0.0, "{kind}");
        assert!(out.time_s == 0.0 && out.segment == 0, "{kind}");
    }
}

#[test]
fn reset_after_s_must_lie_in_zero_to_max_step() {
    let mut node = GuidanceLogic::new(GuidanceConfig::paper()).unwrap();
    for v in [0.0, -1.0, 5.5, f64::NAN] {
        let err = node
            .set_param("reset_after_s", &ParamValue::Double(v))
            .unwrap_err();
        assert!(err.to_string().contains("reset_after_s"), "{err}");
    }
    // Lowering max_step_s below it is rejected too, with the reason.
    let err = node
        .set_param("max_step_s", &ParamValue::Double(2.0))
        .unwrap_err();
    assert!(err.to_string().contains("reset_after_s"), "{err}");
    node.set_param("reset_after_s", &ParamValue::Double(2.0))
        .unwrap();
    node.set_param("max_step_s", &ParamValue::Double(2.0))
        .unwrap();
}

// ------------------------------------------------ bounds and final guard

/// Gains the RK4 integrator cannot follow are refused whole (issue 13,
/// defect 9), by range and by the combined stiffness rule; the node's
/// configuration is untouched.
#[test]
fn gains_the_integrator_cannot_follow_are_refused() {
    let (mut node, _) = warmed_up();
    let before = node.config().clone();
    for (name, v) in [("k3", 1e308), ("k1", 1e308), ("lookahead_m", 1e-300)] {
        let e = node.set_param(name, &ParamValue::Double(v)).unwrap_err();
        assert!(e.to_string().contains(name), "{e}");
    }
    // Each within its range, too fast together: k1 = 1000 1/s with
    // max_step_s = 60 s needs 600 000 RK4 sub-steps.
    let e = node
        .set_params(&[
            ("k1".to_string(), ParamValue::Double(1000.0)),
            ("max_step_s".to_string(), ParamValue::Double(60.0)),
        ])
        .unwrap_err();
    assert!(e.to_string().contains("fastest observer rate"), "{e}");
    assert_eq!(*node.config(), before);
}

/// The last guard looks at the law's state as well as the references: a
/// NaN observer state is never kept.
#[test]
fn the_final_guard_checks_the_observer_state() {
    let (node, _) = warmed_up();
    let mut out = *node.last_output().unwrap();
    assert!(output_is_finite(&out));
    if let adaptive_los_core::LawDetail::Adaptive(a) = &mut out.detail {
        a.observer.xe_hat_m = f64::NAN;
    }
    assert!(!output_is_finite(&out));
}

/// A path longer than max_waypoints is refused whole, by parameter and
/// as a nav_msgs/Path (issue 13, defect 11).
#[test]
fn a_path_longer_than_max_waypoints_is_refused() {
    let (mut node, _) = warmed_up();
    let long: Vec<f64> = (0..100_000).flat_map(|k| [k as f64, 0.0]).collect();
    let e = node
        .set_param("waypoints", &ParamValue::DoubleArray(long))
        .unwrap_err();
    assert!(e.to_string().contains("max_waypoints = 2000"), "{e}");
    let ok: Vec<f64> = (0..2000).flat_map(|k| [k as f64, 0.0]).collect();
    node.set_param("waypoints", &ParamValue::DoubleArray(ok))
        .unwrap();
    let e = node
        .set_param("max_waypoints", &ParamValue::Integer(1999))
        .unwrap_err();
    assert!(e.to_string().contains("2000 waypoints"), "{e}");
}

// ------------------------------------------------------ clock and sources

/// With use_sim_time, a /clock that never came or stopped stops the
/// references with a reason (issue 13, defect 6): input ages are measured
/// on that clock, so without this check they would never go stale.
#[test]
fn a_missing_or_stopped_clock_is_stale_with_a_reason() {
    let (mut node, t) = warmed_up();
    let p = PointNed::new(40.0, 42.0);
    node.on_clock(true, 0, 100.0);
    let r = feed(&mut node, t + DT, p);
    assert!(
        matches!(r, Err(NoStep::ClockStalled { for_s: None })),
        "{r:?}"
    );
    let rep = node.report(t + DT);
    assert_eq!(rep.level, Level::Stale);
    assert!(
        rep.message.contains("no /clock has arrived"),
        "{}",
        rep.message
    );
    // /clock runs: steering again (the node did run in between: its
    // inputs came every 50 ms of wall time).
    node.on_clock(true, 0, 100.5);
    node.on_clock(true, 50, 101.0);
    feed(&mut node, t + 2.0 * DT, p).unwrap();
    // /clock stops (1.5 s of wall time without an update) while every
    // input keeps coming (a lockstep harness holding the clock): steering
    // on, inputs aged on the wall clock, a WARN.
    for wall in [101.5, 102.0, 102.5] {
        node.on_clock(true, 50, wall);
    }
    feed(&mut node, t + 3.0 * DT, p).unwrap();
    let rep = node.report(t + 3.0 * DT);
    assert_eq!(rep.level, Level::Warn, "{}", rep.message);
    assert!(
        rep.message.contains("has not advanced for 1.5 s"),
        "{}",
        rep.message
    );
    assert_eq!(value(&rep, "clock"), "stalled 1.5 s");
    // ... and heading and velocity stop too (the position goes on): they
    // are 1.2 s old on the wall clock, fresh on the frozen sim clock.
    for wall in [103.0, 103.5, 103.7] {
        node.on_clock(true, 50, wall);
    }
    let r = node.on_position(t + 4.0 * DT, p, t + 3.0 * DT);
    assert!(
        matches!(r, Err(NoStep::ClockStalled { for_s: Some(s) }) if (s - 2.7).abs() < 1e-9),
        "{r:?}"
    );
    let rep = node.report(t + 3.0 * DT);
    assert_eq!(rep.level, Level::Stale);
    assert!(
        rep.message
            .contains("inputs stopped: heading (1.2 s old on the wall clock), relative_velocity"),
        "{}",
        rep.message
    );
    // Wall time: no clock check at all.
    node.on_clock(false, 50, 200.0);
    feed(&mut node, t + 5.0 * DT, p).unwrap();
}

/// Two writers on one input are named (issue 13, defect 10) and sequence
/// gaps counted as transport losses.
#[test]
fn two_sources_are_reported_and_losses_counted() {
    let (mut node, t) = warmed_up();
    let _ = node.take_events();
    let (a, b) = ([7u8; 16], [9u8; 16]);
    for k in 1..=10 {
        node.on_source(Input::Position, a, k, t + 0.05 * k as f64);
    }
    assert!(node.take_events().is_empty());
    assert_eq!(value(&node.report(t + 0.5), "publishers_position"), "1");
    node.on_source(Input::Position, b, 1, t + 0.55);
    assert_eq!(
        node.take_events(),
        vec![NodeEvent::SeveralSources {
            input: Input::Position,
            writers: 2
        }]
    );
    let rep = node.report(t + 0.6);
    assert_eq!(rep.level, Level::Warn);
    assert!(
        rep.message.contains("2 publishers on position"),
        "{}",
        rep.message
    );
    assert_eq!(value(&rep, "publishers_position"), "2");
    // a skips 11-14.
    node.on_source(Input::Position, a, 15, t + 0.6);
    assert_eq!(
        value(&node.report(t + 0.6), "lost_in_transport_position"),
        "4"
    );
    // b stops; a second later the report is about one source again.
    node.on_source(Input::Position, a, 16, t + 1.8);
    assert_eq!(value(&node.report(t + 1.8), "publishers_position"), "1");
}

/// A 1 Hz source (a GNSS fix) is judged as fairly as a 20 Hz one: its
/// restart is believed on the third fix (2 s later), a single bad fix
/// changes nothing.
#[test]
fn a_one_hertz_source_restart_is_detected_and_a_glitch_ignored() {
    let mut node = GuidanceLogic::new(GuidanceConfig::paper()).unwrap();
    let p = |t: f64| PointNed::new(-3.0 + 4.0 * t, 2.0 + 4.0 * t);
    for k in 0..60 {
        let t = 1000.0 + k as f64;
        feed(&mut node, t, p(t - 1000.0)).unwrap();
    }
    let _ = node.take_events();
    // A glitch to sec = 0 among good fixes.
    let now = 1060.0;
    node.on_heading(0.0, now).unwrap();
    node.on_velocity(vel(5.0, 0.0), now).unwrap();
    assert!(node.on_position(0.3, p(60.0), now).is_err());
    feed(&mut node, 1061.0, p(61.0)).unwrap();
    assert!(node.take_events().is_empty());
    // The source restarts at 0 and runs on at 1 Hz, on the node clock's pace.
    for k in 0..3 {
        let now = 1062.0 + k as f64;
        node.on_heading(0.0, now).unwrap();
        node.on_velocity(vel(5.0, 0.0), now).unwrap();
        let r = node.on_position(k as f64, p(0.0), now);
        assert_eq!(r.is_ok(), k == 2, "fix {k}: {r:?}");
    }
    assert!(matches!(
        node.take_events().as_slice(),
        [NodeEvent::SourceRestarted { .. }]
    ));
}

/// The restart and gap events of `events` (the estimate's status events
/// come and go with the open-loop feed).
fn restarts_and_gaps(events: Vec<NodeEvent>) -> Vec<NodeEvent> {
    events
        .into_iter()
        .filter(|e| {
            matches!(
                e,
                NodeEvent::SourceRestarted { .. } | NodeEvent::ResumedAfterGap { .. }
            )
        })
        .collect()
}
