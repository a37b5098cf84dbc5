//! Robustness of the nodes' logic under bad input and faults, without DDS:
//! every bad message is dropped, counted and reported with the observer
//! state untouched; stale inputs, gaps and restarts; degenerate motion
//! (Ur = 0, far off the path, current faster than the vessel, u_rd
//! limited); and the closed loop of the sim node's and the guidance node's
//! logic with the sim node's fault injection.
//!
//! Times are the node clock in seconds, passed in (the sim's stamps here).

use adaptive_los::node::guidance::{
    output_is_finite, DropReason, GuidanceConfig, GuidanceNode, NoStep, NodeEvent, RelativeVelocity,
};
use adaptive_los::node::vessel_sim::faults::{DelayLine, FaultConfig, StuckSensor};
use adaptive_los::node::vessel_sim::{SimConfig, SimNode, SimOutput};
use adaptive_los::node::{Level, Report};
use adaptive_los::ros::ParamValue;
use adaptive_los::sim::CurrentSpec;
use adaptive_los_core::Measurement;
use adaptive_los_core::{
    AdaptiveLos, AdaptiveLosParams, AnyLaw, AnyOutput, GuidanceLaw, LawKind, LawParams, PointNed,
    WaypointPath,
};

const DT: f64 = 0.05;

fn value<'a>(r: &'a Report, key: &str) -> &'a str {
    r.values
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
        .unwrap_or_else(|| panic!("no diagnostics key {key} in {:?}", r.values))
}

fn vel(ur: f64, vr: f64) -> RelativeVelocity {
    RelativeVelocity {
        ur_m_s: ur,
        vr_m_s: vr,
    }
}

/// Heading, velocity and position for time `t` (stamp = node time).
fn feed(node: &mut GuidanceNode, t: f64, p: PointNed) -> Result<AnyOutput, NoStep> {
    node.on_heading(0.0, t).unwrap();
    node.on_velocity(vel(5.0, 0.0), t).unwrap();
    node.on_position(t, p, t)
}

/// A node that has run 10 s near the path, so its observers hold state.
fn warmed_up() -> (GuidanceNode, f64) {
    let mut node = GuidanceNode::new(GuidanceConfig::default()).unwrap();
    let mut t = 0.0;
    for k in 0..200 {
        t = k as f64 * DT;
        feed(&mut node, t, PointNed::new(-3.0 + 4.0 * t, 2.0 + 4.0 * t)).unwrap();
    }
    (node, t)
}

/// The closed loop of the two nodes' logic, as over DDS: each tick's sample
/// set goes through the sim's faults and a delay line (simulated seconds),
/// reaches the guidance node when due, and its references reach the sim on
/// the next tick. Every output is checked finite.
struct Loop {
    sim: SimNode,
    guidance: GuidanceNode,
    line: DelayLine<SimOutput>,
    started: bool,
    /// The first sample beyond the last `run_until`, not yet published.
    pending: Option<SimOutput>,
    outputs: u64,
}

impl Loop {
    fn new(sim: SimConfig, guidance: GuidanceConfig) -> Self {
        Self {
            sim: SimNode::new(sim).unwrap(),
            guidance: GuidanceNode::new(guidance).unwrap(),
            line: DelayLine::new(),
            started: false,
            pending: None,
            outputs: 0,
        }
    }

    fn deliver(&mut self, s: &SimOutput, now: f64) -> Option<AnyOutput> {
        let m = &s.measured;
        let g = &mut self.guidance;
        let _ = g.on_heading(m.heading_rad, now);
        let _ = g.on_velocity(vel(m.ur_m_s, m.vr_m_s), now);
        g.on_position(s.t_s, m.position_ned, now).ok()
    }

    /// Runs until the sim's time reaches `until_s`; `each` sees every output.
    fn run_until(&mut self, until_s: f64, mut each: impl FnMut(f64, &AnyOutput)) {
        let tick = self.sim.config().tick_s();
        loop {
            let s = match self.pending.take() {
                Some(s) => s,
                None if self.started => self.sim.tick(),
                None => {
                    self.started = true;
                    self.sim.sample()
                }
            };
            if s.t_s > until_s + 1e-9 {
                self.pending = Some(s);
                break;
            }
            if let Some(d) = self.sim.through_faults(&s) {
                self.line.push(s.t_s, d.delay_s, d.sample);
            }
            // Everything due before the next tick arrives now.
            while let Some(due) = self.line.next_due() {
                if due >= s.t_s + tick - 1e-9 {
                    break;
                }
                let d = self.line.pop_due(due).unwrap();
                if let Some(out) = self.deliver(&d, due) {
                    assert!(output_is_finite(&out), "{out:?}");
                    self.outputs += 1;
                    self.sim.on_heading_ref(out.psi_d_rad);
                    self.sim.on_surge_ref(out.u_rd_m_s);
                    each(due, &out);
                }
            }
        }
    }

    fn last(&self) -> AnyOutput {
        *self.guidance.last_output().expect("an output")
    }
}

fn current_error(out: &AnyOutput, speed: f64, direction_deg: f64) -> (f64, f64) {
    let c = out
        .current()
        .expect("the adaptive law estimates the current");
    let d = (c.direction_rad.to_degrees() - direction_deg + 540.0).rem_euclid(360.0) - 180.0;
    ((c.speed_m_s - speed).abs(), d.abs())
}

// ------------------------------------------------------------ bad messages

/// Every kind of bad message is dropped, counted under its reason, makes
/// the next report WARN with the count, and leaves the observers exactly as
/// they were: a twin that never saw it produces bit-identical outputs.
#[test]
fn bad_messages_are_dropped_counted_and_leave_the_observers_untouched() {
    let (mut node, t) = warmed_up();
    let twin = node.clone();
    let p = PointNed::new(36.0, 42.0);
    type Bad<'a> = Box<dyn Fn(&mut GuidanceNode) -> Result<(), NoStep> + 'a>;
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

#[test]
fn waypoints_beyond_max_position_are_rejected() {
    let mut node = GuidanceNode::new(GuidanceConfig::default()).unwrap();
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
    assert_eq!(*node.config(), GuidanceConfig::default());
}

// ---------------------------------------------------- restarts and stamps

#[test]
fn a_stamp_far_back_means_the_source_restarted_and_guidance_restarts() {
    let (mut node, t) = warmed_up();
    assert!(node.last_output().unwrap().time_s > 9.0);
    let _ = node.take_events();
    // The sim restarted: time back to 0 (more than input_timeout_s back).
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
        "0",
        "a restart is not a drop"
    );
    // And it steps on from there.
    feed(&mut node, DT, PointNed::new(-19.8, 10.0)).unwrap();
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
    assert!(
        (now - (t + DT) - 5.0).abs() < 0.06,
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
    assert!(
        node.take_events().is_empty(),
        "no gap reset below reset_after_s"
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
    // The step after integrates normally again.
    let next = feed(&mut node, t1 + DT, PointNed::new(70.2, 60.2)).unwrap();
    assert_ne!(
        next.adaptive().unwrap().observer.theta_x_hat_m_s,
        out.adaptive().unwrap().observer.theta_x_hat_m_s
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
    let mut node = GuidanceNode::new(GuidanceConfig::default()).unwrap();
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

// ------------------------------------------------------ degenerate motion

/// Ur = 0 and Ur just above zero (below epsilon, where sigma of eq. 28
/// keeps eq. 26 finite): every output finite, alpha_y within its
/// saturation, and the diagnostics say the assumption |theta_y| < Ur fails.
#[test]
fn zero_and_tiny_relative_speed_give_finite_bounded_outputs() {
    let (mut node, mut t) = warmed_up();
    let theta_y = node
        .last_output()
        .unwrap()
        .adaptive()
        .unwrap()
        .observer
        .theta_y_hat_m_s;
    assert!(theta_y.abs() > 1e-3);
    let mut exceeded = 0;
    for (k, (ur, vr)) in [
        (0.0, 0.0),
        (1e-12, 0.0),
        (0.0, -1e-9),
        (5e-4, 5e-4),
        (-1e-300, 0.0),
    ]
    .into_iter()
    .cycle()
    .take(2000)
    .enumerate()
    {
        t += DT;
        node.on_heading(0.3, t).unwrap();
        node.on_velocity(vel(ur, vr), t).unwrap();
        let p = PointNed::new(40.0 + (k % 7) as f64, 30.0 - (k % 11) as f64);
        let out = node.on_position(t, p, t).unwrap();
        assert!(output_is_finite(&out), "{out:?}");
        assert!(
            out.adaptive().unwrap().alpha_y_m.abs() <= 50.0 * 1.0 + 1e-9,
            "{}",
            out.adaptive().unwrap().alpha_y_m
        );
        assert!(out.adaptive().unwrap().observer.theta_y_hat_m_s.abs() <= 2.5);
        exceeded += out.current_exceeds_speed() as u32;
    }
    assert!(exceeded > 1900, "{exceeded} of 2000");
    let r = node.report(t);
    assert_eq!(r.level, Level::Warn);
    assert!(
        r.message.contains("|theta_y| < Ur is violated"),
        "{}",
        r.message
    );
    assert_eq!(value(&r, "current_exceeds_speed"), "true");
}

/// 2 km off the path (a vessel limited to 8 m/s, more than 1 km off for
/// over 100 s, u_rd limited for the first 200 s): the saturations
/// (alpha_y, zeta_t, u_rd) are active; theta_y_hat stays inside the
/// projection bound, theta_x_hat does not wind up (frozen while u_rd is
/// limited), and once the vessel is back the estimate converges.
#[test]
fn far_off_the_path_no_wind_up_and_the_estimate_recovers() {
    // 2 km to starboard of the first waypoint, normal to the path.
    let gamma_p = 200f64.atan2(60.0);
    let sim = SimConfig {
        start: [-2000.0 * gamma_p.sin(), 2000.0 * gamma_p.cos(), 0.0, 5.0],
        ..SimConfig::default()
    };
    // A vessel that does at most 8 m/s, so it stays far off for minutes.
    let mut g = GuidanceConfig::default();
    g.law.u_rd_max_m_s = Some(8.0);
    let mut l = Loop::new(sim, g);
    let (mut max_ty, mut max_tx, mut far_s, mut limited_s) = (0.0f64, 0.0f64, 0.0, 0.0);
    l.run_until(200.0, |_, o| {
        assert!(
            o.adaptive().unwrap().alpha_y_m.abs() <= 50.0 + 1e-9,
            "alpha_y saturates at Delta"
        );
        max_ty = max_ty.max(o.adaptive().unwrap().observer.theta_y_hat_m_s.abs());
        max_tx = max_tx.max(o.adaptive().unwrap().observer.theta_x_hat_m_s.abs());
        if o.errors.ye_m.abs() > 1000.0 {
            far_s += DT;
        }
        if o.u_rd_limited() {
            limited_s += DT;
        }
    });
    let mid = l.last();
    println!(
        "after 200 s: ye = {:.1} m, xe = {:.1} m, theta_x_hat = {:.3}, theta_y_hat = {:.3} (max |.| {max_tx:.3}, {max_ty:.3}), {far_s:.0} s beyond 1 km, u_rd limited {limited_s:.0} s",
        mid.errors.ye_m, mid.errors.xe_m, mid.adaptive().unwrap().observer.theta_x_hat_m_s, mid.adaptive().unwrap().observer.theta_y_hat_m_s
    );
    assert!(far_s >= 100.0, "{far_s}");
    assert!(limited_s >= 190.0, "{limited_s}");
    assert!(max_ty <= 2.5, "projection bound");
    assert!(max_tx < 3.0, "no wind-up of theta_x_hat: {max_tx}");
    let mut back_at = None;
    l.run_until(1500.0, |t, o| {
        if back_at.is_none() && o.errors.ye_m.abs() < 1.0 {
            back_at = Some(t);
        }
    });
    let out = l.last();
    let (de, dd) = current_error(&out, 1.0, -40.0);
    println!(
        "back on the path at {back_at:?} s; at 1500 s: Uc error {de:.4} m/s, direction error {dd:.3} deg, xe {:.4} m, ye {:.4} m",
        out.errors.xe_m, out.errors.ye_m
    );
    assert!(back_at.is_some());
    assert!(de < 0.02 && dd < 1.0, "{de} {dd}");
    assert!(out.errors.ye_m.abs() < 0.1 && out.errors.xe_m.abs() < 0.1);
}

/// A current faster than the vessel can go: the estimate is held by the
/// projection, every output is finite, and the diagnostics say the paper's
/// assumption |theta_y| < Ur is violated.
#[test]
fn current_faster_than_the_vessel_stays_bounded_and_is_reported() {
    let sim = SimConfig {
        // Across the path (gamma_p = 73.3 deg): theta_y = 6 m/s.
        current: CurrentSpec {
            speed_m_s: 6.0,
            direction_deg: 73.3 - 90.0,
        },
        ..SimConfig::default()
    };
    let mut g = GuidanceConfig::default();
    g.law.theta_y_bound_m_s = 5.0;
    g.law.u_rd_max_m_s = Some(4.0);
    let mut l = Loop::new(sim, g);
    let mut max_ty = 0.0f64;
    let mut exceeded = 0;
    l.run_until(300.0, |_, o| {
        max_ty = max_ty.max(o.adaptive().unwrap().observer.theta_y_hat_m_s.abs());
        exceeded += o.current_exceeds_speed() as u32;
    });
    let r = l.guidance.report(300.0);
    println!(
        "max |theta_y_hat| = {max_ty:.3}, exceeded in {exceeded} steps; {}",
        r.message
    );
    assert!(max_ty <= 5.0 + 1e-12);
    assert!(exceeded > 0);
    assert_eq!(r.level, Level::Warn);
    assert!(
        r.message.contains("|theta_y| < Ur is violated") || r.message.contains("projection bound"),
        "{}",
        r.message
    );
}

/// u_rd held at the top of the vessel's speed range: theta_x_hat is frozen
/// for the whole stretch (bit-identical before and after), and the loop
/// converges again once the limit is lifted.
#[test]
fn theta_x_hat_is_frozen_while_u_rd_is_limited() {
    let mut l = Loop::new(SimConfig::default(), GuidanceConfig::default());
    l.run_until(150.0, |_, _| {});
    let converged = l.last();
    let (de, _) = current_error(&converged, 1.0, -40.0);
    assert!(de < 0.01 && !converged.u_rd_limited());
    // The vessel can do only 5.2 m/s; the steady state needs 5.47 m/s.
    l.guidance
        .set_param("u_rd_max_m_s", &ParamValue::Double(5.2))
        .unwrap();
    let mut limited = Vec::new();
    l.run_until(250.0, |_, o| {
        limited.push((
            o.u_rd_limited(),
            o.adaptive().unwrap().observer.theta_x_hat_m_s,
        ))
    });
    let first = limited.iter().position(|(lim, _)| *lim).unwrap();
    let stretch = &limited[first + 1..];
    assert!(stretch.iter().all(|(lim, _)| *lim), "limited throughout");
    let tx0 = limited[first].1;
    assert!(
        stretch.iter().all(|(_, tx)| *tx == tx0),
        "theta_x_hat frozen"
    );
    let during = l.last();
    println!(
        "limited for {:.0} s: xe grew to {:.1} m, theta_x_hat {:.6} -> {:.6}",
        stretch.len() as f64 * DT,
        during.errors.xe_m,
        converged.adaptive().unwrap().observer.theta_x_hat_m_s,
        during.adaptive().unwrap().observer.theta_x_hat_m_s
    );
    assert!(
        during.errors.xe_m < -10.0,
        "the vessel fell behind: {}",
        during.errors.xe_m
    );
    assert!(
        (during.adaptive().unwrap().observer.theta_x_hat_m_s
            - converged.adaptive().unwrap().observer.theta_x_hat_m_s)
            .abs()
            < 0.01
    );
    l.guidance
        .set_param("u_rd_max_m_s", &ParamValue::Double(20.0))
        .unwrap();
    l.run_until(450.0, |_, _| {});
    let out = l.last();
    let (de, dd) = current_error(&out, 1.0, -40.0);
    assert!(
        de < 0.01 && dd < 0.5 && out.errors.xe_m.abs() < 0.1,
        "{de} {dd} {}",
        out.errors.xe_m
    );
}

// ------------------------------------------------- closed loop with faults

/// The loop of the two nodes' logic with 20 % of the sample sets dropped
/// and 50 ms of jitter on top of 20 ms latency converges: at 250 s the
/// current estimate within 0.05 m/s and 3 deg, |ye| < 0.3 m.
#[test]
fn closed_loop_converges_with_drops_and_jitter() {
    let sim = SimConfig {
        faults: FaultConfig {
            drop_probability: 0.2,
            latency_s: 0.02,
            jitter_s: 0.05,
            ..FaultConfig::default()
        },
        ..SimConfig::default()
    };
    let mut l = Loop::new(sim, GuidanceConfig::default());
    l.run_until(250.0, |_, _| {});
    let out = l.last();
    let (de, dd) = current_error(&out, 1.0, -40.0);
    let counts = l.sim.fault_counts();
    println!(
        "250 s, {} of 5001 sample sets dropped, {} outputs: Uc error {de:.5} m/s, direction error {dd:.4} deg, xe {:.4} m, ye {:.4} m",
        counts.dropped, l.outputs, out.errors.xe_m, out.errors.ye_m
    );
    assert!((900..1100).contains(&counts.dropped));
    assert!(de < 0.05 && dd < 3.0, "{de} {dd}");
    assert!(out.errors.ye_m.abs() < 0.3 && out.errors.xe_m.abs() < 0.3);
}

/// NaN bursts and a compass glitch: every NaN message is dropped and
/// counted as non_finite, no output is ever non-finite, bursts longer than
/// input_timeout_s make the node STALE, and the loop still converges.
#[test]
fn nan_bursts_and_a_compass_glitch_are_survived() {
    let sim = SimConfig {
        faults: FaultConfig {
            nan_burst_period_s: 30.0,
            nan_burst_length: 30, // 1.5 s: longer than input_timeout_s
            heading_step_rad: 1.0,
            heading_step_at_s: 100.0,
            heading_step_duration_s: 2.0,
            ..FaultConfig::default()
        },
        ..SimConfig::default()
    };
    let mut l = Loop::new(sim, GuidanceConfig::default());
    let mut stale_seen = 0;
    for k in 1..=300 {
        let t = k as f64;
        l.run_until(t, |_, _| {});
        let r = l.guidance.report(t);
        if r.level == Level::Stale {
            assert!(r.message.contains("stale position"), "{}", r.message);
            stale_seen += 1;
        }
    }
    assert!(
        stale_seen >= 5,
        "a 1.5 s NaN burst makes the inputs stale: {stale_seen}"
    );
    let counts = l.sim.fault_counts();
    let nan_dropped = l.guidance.dropped(DropReason::NonFinite);
    // Each NaN sample set carries three NaN messages.
    assert_eq!(nan_dropped, 3 * counts.nan, "{counts:?}");
    assert_eq!(counts.heading_step, 40);
    let out = l.last();
    let (de, dd) = current_error(&out, 1.0, -40.0);
    println!("NaN sets {}, dropped {nan_dropped}; Uc error {de:.5}, direction error {dd:.4} deg, ye {:.4}", counts.nan, out.errors.ye_m);
    assert!(de < 0.01 && dd < 1.0 && out.errors.ye_m.abs() < 0.1);
}

/// A frozen position sensor while the vessel moves is flagged.
#[test]
fn a_stuck_position_sensor_is_flagged() {
    let sim = SimConfig {
        faults: FaultConfig {
            stuck_sensor: StuckSensor::Position,
            stuck_after_s: 100.0,
            ..FaultConfig::default()
        },
        ..SimConfig::default()
    };
    let mut l = Loop::new(sim, GuidanceConfig::default());
    l.run_until(99.0, |_, _| {});
    assert!(!l.guidance.report(99.0).message.contains("frozen"));
    l.run_until(103.0, |_, _| {});
    let r = l.guidance.report(103.0);
    assert_eq!(r.level, Level::Warn);
    assert!(
        r.message.contains("frozen position sensor"),
        "{}",
        r.message
    );
}

/// The guidance node restarted mid-run (a new one, all state lost, while
/// the vessel is 100 s down the path) re-converges.
#[test]
fn guidance_restarted_mid_run_reconverges() {
    let mut l = Loop::new(SimConfig::default(), GuidanceConfig::default());
    l.run_until(100.0, |_, _| {});
    l.guidance = GuidanceNode::new(GuidanceConfig::default()).unwrap();
    let mut conv_at = None;
    l.run_until(600.0, |t, o| {
        let ok = o.errors.xe_m.abs() < 0.1 && o.errors.ye_m.abs() < 0.1;
        if ok && conv_at.is_none() {
            conv_at = Some(t);
        } else if !ok {
            conv_at = None;
        }
    });
    let out = l.last();
    let (de, dd) = current_error(&out, 1.0, -40.0);
    println!("restarted at 100 s: |xe|,|ye| < 0.1 m from {conv_at:?} s on; Uc error {de:.5}, direction error {dd:.4} deg");
    assert!(conv_at.is_some_and(|t| t < 550.0));
    assert!(de < 0.01 && dd < 1.0);
}

/// The sim node restarted (its time back to 0, the vessel at the start):
/// detected from the stamps, guidance restarts and re-converges.
#[test]
fn sim_restarted_is_detected_and_guidance_reconverges() {
    let mut l = Loop::new(SimConfig::default(), GuidanceConfig::default());
    l.run_until(150.0, |_, _| {});
    l.sim = SimNode::new(SimConfig::default()).unwrap();
    l.started = false;
    l.pending = None;
    l.run_until(250.0, |_, _| {});
    let r = l.guidance.report(250.0);
    assert_eq!(value(&r, "source_restarts"), "1");
    let out = l.last();
    let (de, dd) = current_error(&out, 1.0, -40.0);
    assert!(de < 0.01 && dd < 1.0, "{de} {dd}");
    assert!(out.errors.ye_m.abs() < 0.1 && out.errors.xe_m.abs() < 0.1);
    assert!((out.time_s - 250.0).abs() < 1e-6);
}
