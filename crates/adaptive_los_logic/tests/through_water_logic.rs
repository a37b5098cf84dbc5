//! The through-water check on the closed loop of the sim's and the
//! guidance node's logic (no DDS): silent over the whole Section VI run
//! with a true feed and sensor noise, on both vessel modes; an over-ground
//! feed (what Odometry's twist is) is named within 90 s (a full 30 s
//! window, then 30 s of it).

use adaptive_los_logic::guidance::{GuidanceConfig, GuidanceLogic, RelativeVelocity, WaterFinding};
use adaptive_los_logic::vessel_sim::{SimConfig, VesselSimLogic};
use adaptive_los_logic::Level;

/// Section VI (250 s at 20 Hz); `over_ground` feeds the ground velocity
/// in body axes as the "relative" one. Returns the first finding and its
/// time, the largest window residual after 150 s, and the final report.
fn run(
    sim_config: SimConfig,
    over_ground: bool,
) -> (Option<(f64, WaterFinding)>, f64, adaptive_los_logic::Report) {
    run_with(sim_config, over_ground, GuidanceConfig::paper())
}

fn run_with(
    sim_config: SimConfig,
    over_ground: bool,
    config: GuidanceConfig,
) -> (Option<(f64, WaterFinding)>, f64, adaptive_los_logic::Report) {
    let mut sim = VesselSimLogic::new(sim_config).unwrap();
    let mut guidance = GuidanceLogic::new(config).unwrap();
    let mut s = sim.sample();
    let mut first = None;
    let mut worst_late: f64 = 0.0;
    for _ in 0..(250 * 20) {
        let m = s.measured;
        let (ur, vr) = if over_ground {
            // R(psi)^T (R(psi) v_r + Vc): the velocity over ground, body axes.
            let g = s.truth.ground_velocity_ned(s.current_ned_m_s);
            let (sn, c) = m.heading_rad.sin_cos();
            (g.x * c + g.y * sn, -g.x * sn + g.y * c)
        } else {
            (m.ur_m_s, m.vr_m_s)
        };
        guidance.on_heading(m.heading_rad, s.t_s).unwrap();
        let _ = guidance.on_velocity(
            RelativeVelocity {
                ur_m_s: ur,
                vr_m_s: vr,
            },
            s.t_s,
        );
        if let Ok(out) = guidance.on_position(s.t_s, m.position_ned, s.t_s) {
            sim.on_heading_ref(out.psi_d_rad);
            sim.on_surge_ref(out.u_rd_m_s);
        }
        if first.is_none() {
            first = guidance.water_finding().map(|f| (s.t_s, f));
        }
        if s.t_s > 150.0 {
            let r = guidance.report(s.t_s);
            if let Some(v) = r
                .values
                .iter()
                .find(|(k, _)| k == "through_water_residual_m_s")
            {
                worst_late = worst_late.max(v.1.parse().unwrap());
            }
        }
        s = sim.tick();
    }
    let report = guidance.report(s.t_s);
    (first, worst_late, report)
}

fn noisy(mode: &str) -> SimConfig {
    SimConfig {
        noise_std: [0.5, 0.02, 0.05],
        vessel_mode: mode.to_string(),
        ..SimConfig::default()
    }
}

#[test]
fn a_true_feed_with_noise_never_warns() {
    for mode in ["ideal", "autopilot"] {
        let (first, worst_late, report) = run(noisy(mode), false);
        assert_eq!(first, None, "{mode:?}");
        println!("{mode:?}: largest residual after 150 s {worst_late:.3} m/s");
        assert!(worst_late < 0.1, "{mode:?}: {worst_late}");
        assert!(
            !report.message.contains("through-water"),
            "{}",
            report.message
        );
    }
}

/// An over-ground feed on a vessel whose autopilot makes u_rd through the
/// water: the fed ur falls short of u_rd by the along-path current. By
/// default the follow check takes the speed log at its word: the hull
/// reads as slow, the particle waits (docs/EQUATIONS.md 10.1), the
/// current it cannot see is lost, and the diagnostics say the hull is
/// slow. Where the vessel is known to make u_rd (the follow check's surge
/// tolerance opened wide, the paper's assumption), the shortfall is
/// current again and the feed is named.
#[test]
fn an_over_ground_feed_is_named() {
    let (_, _, report) = run(noisy("autopilot"), true);
    let v = |k: &str| {
        report
            .values
            .iter()
            .find(|(kk, _)| kk == k)
            .unwrap()
            .1
            .clone()
    };
    assert_eq!(v("hull_slow"), "true");
    assert!(v("particle_lag_m").parse::<f64>().unwrap() > 50.0);
    let mut trusting = GuidanceConfig::paper();
    trusting.law.follow_surge_tol_m_s = 10.0;
    let (first, _, report) = run_with(noisy("autopilot"), true, trusting);
    let (t, finding) = first.expect("the over-ground feed is found");
    println!("over-ground feed named at t = {t:.1} s: {finding}");
    assert!(
        matches!(finding, WaterFinding::OverGround { .. }),
        "{finding:?}"
    );
    assert!(t < 90.0, "{t}");
    assert_eq!(report.level, Level::Warn);
    assert!(report.message.contains("over ground"), "{}", report.message);
}
