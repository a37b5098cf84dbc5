//! The nodes' logic in hard motion and in a faulty loop, without DDS:
//! degenerate motion (Ur = 0, far off the path, current faster than the
//! vessel, u_rd limited) and the closed loop of the sim node's and the
//! guidance node's logic with the sim node's fault injection (drops,
//! jitter, NaN bursts, a compass glitch, a stuck sensor, restarts).
//!
//! Times are the node clock in seconds, passed in (the sim's stamps here).

mod logic_support;

use adaptive_los_core::PointNed;
use adaptive_los_logic::guidance::{output_is_finite, DropReason, GuidanceConfig, GuidanceLogic};
use adaptive_los_logic::vessel_sim::faults::{FaultConfig, StuckSensor};
use adaptive_los_logic::vessel_sim::SimConfig;
use adaptive_los_logic::Level;
use adaptive_los_offline::CurrentSpec;
use adaptive_los_params::ParamValue;
use logic_support::*;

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
    let mut g = GuidanceConfig::paper();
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
    let mut g = GuidanceConfig::paper();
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

/// u_rd held at the top of the vessel's speed range (5.2 m/s, where the
/// steady state needs 5.47): the particle waits for the vessel
/// (docs/EQUATIONS.md 10.1), so xe stays within a metre (a particle at Ut
/// would leave it about 0.3 m/s x 100 s = 30 m behind; measured 0.18 m),
/// (38) holds and theta_x_hat does not wind up (0.037 m/s off while the
/// autopilot slows to the new limit, 1e-5 at the end), and the loop
/// converges again once the limit is lifted.
#[test]
fn the_particle_waits_while_u_rd_is_limited_and_theta_x_hat_does_not_wind_up() {
    let mut l = Loop::new(SimConfig::default(), GuidanceConfig::paper());
    l.run_until(150.0, |_, _| {});
    let converged = l.last();
    let (de, _) = current_error(&converged, 1.0, -40.0);
    assert!(de < 0.01 && !converged.u_rd_limited());
    let tx_converged = converged.adaptive().unwrap().observer.theta_x_hat_m_s;
    l.guidance
        .set_param("u_rd_max_m_s", &ParamValue::Double(5.2))
        .unwrap();
    let mut limited = Vec::new();
    l.run_until(250.0, |_, o| {
        let a = o.adaptive().unwrap();
        limited.push((
            o.u_rd_limited(),
            a.observer.theta_x_hat_m_s,
            o.errors.xe_m,
            a.particle_speed_m_s,
        ))
    });
    let first = limited.iter().position(|(lim, ..)| *lim).unwrap();
    let stretch = &limited[first + 1..];
    assert!(stretch.iter().all(|(lim, ..)| *lim), "limited throughout");
    let worst_tx = stretch
        .iter()
        .map(|(_, tx, ..)| (tx - tx_converged).abs())
        .fold(0.0, f64::max);
    let worst_xe = stretch
        .iter()
        .map(|(_, _, xe, _)| xe.abs())
        .fold(0.0, f64::max);
    let (_, tx_end, _, speed) = stretch[stretch.len() - 1];
    let end_tx = (tx_end - tx_converged).abs();
    println!("theta_x_hat drift worst {worst_tx:.2e} m/s, at the end {end_tx:.2e}; worst |xe| {worst_xe:.3} m, particle at {speed:.3} m/s");
    // The autopilot takes a few seconds to slow to the new limit, which
    // the particle's rule takes as made at once: a transient, then back.
    assert!(worst_tx < 0.05, "theta_x_hat wound up by {worst_tx}");
    assert!(end_tx < 0.005, "theta_x_hat ends {end_tx} off");
    assert!(worst_xe < 1.0, "the vessel fell behind: {worst_xe} m");
    assert!(speed < 5.0 - 0.1, "the particle waits: {speed} m/s");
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
    let mut l = Loop::new(sim, GuidanceConfig::paper());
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
    let mut l = Loop::new(sim, GuidanceConfig::paper());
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
    let mut l = Loop::new(sim, GuidanceConfig::paper());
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
    let mut l = Loop::new(SimConfig::default(), GuidanceConfig::paper());
    l.run_until(100.0, |_, _| {});
    l.guidance = GuidanceLogic::new(GuidanceConfig::paper()).unwrap();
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
    let mut l = Loop::new(SimConfig::default(), GuidanceConfig::paper());
    l.run_until(150.0, |_, _| {});
    l.restart_sim(SimConfig::default());
    l.run_until(250.0, |_, _| {});
    let r = l.guidance.report(250.0);
    assert_eq!(value(&r, "source_restarts"), "1");
    let out = l.last();
    let (de, dd) = current_error(&out, 1.0, -40.0);
    assert!(de < 0.01 && dd < 1.0, "{de} {dd}");
    assert!(out.errors.ye_m.abs() < 0.1 && out.errors.xe_m.abs() < 0.1);
    // The restart is believed on the third position from the new start
    // (two held), where the particle starts again.
    let tick = SimConfig::default().tick_s();
    assert!(
        (out.time_s - (250.0 - 2.0 * tick)).abs() < 1e-6,
        "{}",
        out.time_s
    );
}
