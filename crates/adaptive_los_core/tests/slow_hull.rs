//! The rules of docs/EQUATIONS.md section 10.1 on a hull slower than the
//! particle: the particle waits (xe bounded), adaptation is held while a
//! shortfall is unconfirmed and resumes once (38) holds again, the route
//! ends with `end_of_path: stop`, and none of it acts while the vessel
//! follows (the paper's law to the bit).

use adaptive_los_core::{
    AdaptiveLos, AdaptiveLosParams, AdaptiveOutput, EndOfPath, EstimateStatus, IdealSurgeLoop,
    Measurement, PointNed, VectorNed, WaypointPath,
};

const DT_S: f64 = 0.05;

/// A small boat: Ut = 3 m/s, Delta = 20 m, the paper's gains.
fn small_boat(u_rd_max_m_s: Option<f64>, end_of_path: EndOfPath) -> AdaptiveLosParams {
    AdaptiveLosParams {
        lookahead_m: 20.0,
        virtual_speed_m_s: 3.0,
        theta_y_bound_m_s: 1.0,
        u_rd_min_m_s: Some(0.0),
        u_rd_max_m_s,
        end_of_path,
        ..AdaptiveLosParams::default()
    }
}

/// 0.5 m/s toward 120 deg, NED.
fn current() -> VectorNed {
    let beta = 120f64.to_radians();
    0.5 * VectorNed::new(beta.cos(), beta.sin())
}

/// A kinematic boat whose heading follows psi_d at once and whose surge
/// through the water is min(u_rd, top speed): the law's assumptions
/// broken in surge only, as by a hull at full throttle.
struct Boat {
    position_ned: PointNed,
    heading_rad: f64,
    ur_m_s: f64,
    top_speed_m_s: f64,
}

impl Boat {
    fn measurement(&self) -> Measurement {
        Measurement {
            position_ned: self.position_ned,
            heading_rad: self.heading_rad,
            ur_m_s: self.ur_m_s,
            vr_m_s: 0.0,
        }
    }

    fn follow(&mut self, out: &AdaptiveOutput, current_ned: VectorNed) {
        self.heading_rad = out.psi_d_rad;
        self.ur_m_s = out.u_rd_m_s.min(self.top_speed_m_s);
        let (s, c) = self.heading_rad.sin_cos();
        self.position_ned += DT_S * (self.ur_m_s * VectorNed::new(c, s) + current_ned);
    }
}

/// Runs `seconds` on a straight line North and returns every output.
fn run(params: AdaptiveLosParams, top_speed_m_s: f64, seconds: f64) -> Vec<AdaptiveOutput> {
    let path = WaypointPath::from_flat(&[0.0, 0.0, 2000.0, 0.0]).unwrap();
    let mut law = AdaptiveLos::new(params, path).unwrap();
    let mut boat = Boat {
        position_ned: PointNed::new(0.0, 5.0),
        heading_rad: 0.0,
        ur_m_s: 0.0,
        top_speed_m_s,
    };
    let mut outs = Vec::new();
    for _ in 0..=(seconds / DT_S).round() as usize {
        let out = law.step(&boat.measurement(), DT_S).unwrap();
        boat.follow(&out, current());
        outs.push(out);
    }
    outs
}

fn current_error(out: &AdaptiveOutput) -> (f64, f64) {
    let c = out.detail.current;
    let truth = current();
    let speed = (c.velocity_ned_m_s - truth).norm();
    let dir_deg = (c.direction_rad - truth.y.atan2(truth.x))
        .to_degrees()
        .abs();
    (speed, dir_deg)
}

/// Ut = 3 m/s on a hull that makes 2.0 m/s through the water, in a
/// 0.5 m/s current at 120 deg (theta_x = -0.25, theta_y = 0.433 m/s on a
/// path North). The hull's speed along the path is
/// 2.0 cos(asin(0.433 / 2.0)) - 0.25 = 1.70 m/s, so a particle at Ut
/// would leave it 1.3 m/s x 300 s = 390 m behind and the along-track
/// observer would take the 1.3 m/s for current. Both with the hull's limit
/// given (u_rd_max = 2) and without it (the follow check finds it):
/// |xe| stays small, the particle settles at the hull's 1.70 m/s, and the
/// estimate ends within 0.05 m/s and 3 deg of the truth, converged.
#[test]
fn the_particle_waits_for_a_slow_hull_and_the_estimate_stays_true() {
    for (limit, name) in [(Some(2.0), "limit set"), (None, "no limit")] {
        let outs = run(small_boat(limit, EndOfPath::Continue), 2.0, 300.0);
        let last = outs.last().unwrap();
        let max_abs_xe = outs.iter().map(|o| o.errors.xe_m.abs()).fold(0.0, f64::max);
        // The bound of section 10.1: |xe| <= |xe(0)| + the drift while a
        // shortfall is being confirmed, (u_rd - ur) x t_confirm, plus
        // |theta_x - theta_x_hat| / kx. Here xe(0) = 0, the first u_rd is
        // 3.25 m/s against 2.0 (1.25 m/s for 1.8 s without a limit, none
        // with it) and |theta_x_tilde| <= 0.25 + 1.25: 2.3 + 3.0 = 5.3 m.
        assert!(max_abs_xe < 5.3, "{name}: max |xe| {max_abs_xe:.2} m");
        assert!(
            last.errors.xe_m.abs() < 0.05,
            "{name}: xe {}",
            last.errors.xe_m
        );
        assert!(
            last.errors.ye_m.abs() < 0.05,
            "{name}: ye {}",
            last.errors.ye_m
        );
        let expected_speed = 2.0 * (0.433_012_7f64 / 2.0).asin().cos() - 0.25;
        assert!(
            (last.detail.particle_speed_m_s - expected_speed).abs() < 0.01,
            "{name}: particle at {} m/s, hull along the path {expected_speed}",
            last.detail.particle_speed_m_s
        );
        let (speed_err, dir_err) = current_error(last);
        assert!(
            speed_err < 0.05 && dir_err < 3.0,
            "{name}: {speed_err} m/s, {dir_err} deg"
        );
        assert_eq!(
            last.detail.estimate.status,
            EstimateStatus::Converged,
            "{name}"
        );
        assert!(last.detail.estimate.uncertainty_m_s < 0.05, "{name}");
        assert_eq!(last.detail.following.hull_slow, limit.is_none(), "{name}");
        assert!(last.detail.u_rd_limited == limit.is_some(), "{name}");
    }
}

/// While a shortfall is not yet confirmed, theta_x_hat does not move: no
/// wind-up from the hull's first seconds at full throttle.
#[test]
fn an_unconfirmed_shortfall_holds_theta_x() {
    let outs = run(small_boat(None, EndOfPath::Continue), 2.0, 10.0);
    let held: Vec<_> = outs
        .windows(2)
        .filter(|w| w[1].detail.following.surge_short && !w[1].detail.following.hull_slow)
        .collect();
    // Held from the low-passed shortfall above 0.15 m/s to the hull found
    // slow above 0.3 m/s (9 steps of 50 ms here).
    assert!(held.len() >= 5, "{} held steps", held.len());
    for w in held {
        assert_eq!(
            w[0].detail.observer.theta_x_hat_m_s, w[1].detail.observer.theta_x_hat_m_s,
            "theta_x_hat moved while held at t = {}",
            w[1].time_s
        );
        assert_eq!(w[1].detail.estimate.status, EstimateStatus::Held);
    }
    // Confirmed within 1.8 s of the start: 1 - exp(-t / 5) = 0.3 / 1.25.
    let confirmed = outs
        .iter()
        .position(|o| o.detail.following.hull_slow)
        .unwrap();
    assert!(
        (confirmed as f64 * DT_S) < 1.8,
        "confirmed at {} s",
        confirmed as f64 * DT_S
    );
}

/// Remark 1's ideal vessel on the paper's Section VI: no rule acts, the
/// particle is the paper's at every step (speed Ut, no lag, bit for bit),
/// and the estimate ends converged with an uncertainty under 1e-6 m/s.
#[test]
fn nothing_acts_while_the_vessel_follows() {
    let path = WaypointPath::from_flat(&[0.0, 0.0, 60.0, 200.0]).unwrap();
    let mut law = AdaptiveLos::new(AdaptiveLosParams::default(), path).unwrap();
    let beta = (-40f64).to_radians();
    let current_ned = VectorNed::new(beta.cos(), beta.sin());
    let mut meas = Measurement {
        position_ned: PointNed::new(-20.0, 10.0),
        heading_rad: 0.0,
        ur_m_s: 0.0,
        vr_m_s: 0.0,
    };
    let mut surge = IdealSurgeLoop::new(0.0);
    let mut last = None;
    for _ in 0..=5000 {
        let out = law.step_ideal(&meas, DT_S, &mut surge).unwrap();
        assert_eq!(out.detail.particle_speed_m_s, 5.0);
        assert_eq!(out.detail.particle_lag_m, 0.0);
        assert!(!out.detail.route_complete);
        let (s, c) = out.psi_d_rad.sin_cos();
        meas.heading_rad = out.psi_d_rad;
        meas.position_ned += DT_S * (out.u_rd_m_s * VectorNed::new(c, s) + current_ned);
        last = Some(out);
    }
    let last = last.unwrap();
    assert_eq!(last.detail.estimate.status, EstimateStatus::Converged);
    assert!(
        last.detail.estimate.uncertainty_m_s < 1e-6,
        "{:?}",
        last.detail.estimate
    );
    assert!((last.detail.current.speed_m_s - 1.0).abs() < 1e-6);
}

/// `end_of_path: stop`: the particle parks at the last waypoint (200 m),
/// the route completes once the boat has passed it, u_rd is 0 from then
/// on, heading along the last segment, and the estimate is held.
#[test]
fn a_route_that_stops_ends_with_u_rd_zero_and_the_estimate_held() {
    let path = WaypointPath::from_flat(&[0.0, 0.0, 200.0, 0.0]).unwrap();
    let mut law = AdaptiveLos::new(small_boat(Some(3.0), EndOfPath::Stop), path).unwrap();
    let mut boat = Boat {
        position_ned: PointNed::new(0.0, 5.0),
        heading_rad: 0.0,
        ur_m_s: 0.0,
        top_speed_m_s: 3.0,
    };
    let mut complete_at = None;
    let mut held = None;
    for k in 0..=(200.0 / DT_S) as usize {
        let out = law.step(&boat.measurement(), DT_S).unwrap();
        assert!(out.particle_ned.x <= 200.0);
        match (complete_at, out.detail.route_complete) {
            (None, true) => {
                // Passed: at or beyond the last waypoint.
                assert!(boat.position_ned.x >= 200.0 - 1e-9);
                complete_at = Some(k);
                held = Some(out.detail.current);
            }
            (Some(_), c) => {
                assert!(c, "completion is kept");
                assert_eq!(out.u_rd_m_s, 0.0);
                assert_eq!(out.psi_d_rad, 0.0);
                assert_eq!(Some(out.detail.current), held);
                assert_eq!(out.detail.estimate.status, EstimateStatus::Held);
            }
            (None, false) => {}
        }
        boat.follow(&out, current());
    }
    let t = complete_at.expect("the route never completed") as f64 * DT_S;
    // 200 m at the boat's ~2.75 m/s along the path, and a little for the
    // start: about 73 s.
    assert!((60.0..90.0).contains(&t), "complete at {t} s");
}
