//! Error-system properties of the law: Lyapunov decrease (21), the parameter
//! projection of (18), segment switching, and robustness to any finite input.

use adaptive_los_core::closed_loop;
use adaptive_los_core::math::project;
use adaptive_los_core::section_vi;
use adaptive_los_core::vessel::{Vessel, VesselMode, VesselState};
use adaptive_los_core::{
    AdaptiveLos, AdaptiveLosParams, AdaptiveOutput, GuidanceError, Measurement, PointNed,
    VectorNed, WaypointPath,
};
use proptest::prelude::*;

/// The paper's law and vessel (Section VI) on `path`, for `duration_s` in
/// steps of `dt_s`: `each(t_s, output)` at every step.
fn paper_loop(
    path: WaypointPath,
    dt_s: f64,
    duration_s: f64,
    mut each: impl FnMut(f64, &AdaptiveOutput),
) {
    let mut law = AdaptiveLos::new(section_vi::params(), path).unwrap();
    let mut vessel = section_vi::vessel();
    let steps = (duration_s / dt_s).round() as usize;
    closed_loop::run(&mut law, &mut vessel, dt_s, steps, |t_s, _, o| {
        each(t_s, &o)
    })
    .unwrap();
}

/// V3 = ye_tilde^2 / 2 + theta_y_tilde^2 / (2 k2), eq. (21), is
/// non-increasing along the closed loop while the projection is inactive.
#[test]
fn lyapunov_v3_never_increases_on_section_vi() {
    let params = section_vi::params();
    let k2 = params.k2;
    let bound = params.theta_y_bound_m_s;
    let gamma_p = section_vi::path().unwrap().gamma_p_rad(0);
    let theta_y = 1.0 * ((-40f64).to_radians() - gamma_p).sin();
    let mut prev: Option<f64> = None;
    let mut v0 = None;
    let mut worst_rise: f64 = 0.0;
    let mut samples = 0;
    paper_loop(section_vi::path().unwrap(), 0.001, 100.0, |_, out| {
        let o = out.detail.observer;
        assert!(o.theta_y_hat_m_s.abs() < bound, "projection became active");
        let ye_tilde = out.errors.ye_m - o.ye_hat_m;
        let th_tilde = theta_y - o.theta_y_hat_m_s;
        let v3 = 0.5 * ye_tilde * ye_tilde + th_tilde * th_tilde / (2.0 * k2);
        if let Some(p) = prev {
            worst_rise = worst_rise.max(v3 - p);
        }
        v0.get_or_insert(v3);
        prev = Some(v3);
        samples += 1;
    });
    let v0 = v0.unwrap();
    let v_end = prev.unwrap();
    // Starts at ye(0)^2 / 2 + theta_y^2 / (2 k2) and decays to (almost) zero.
    assert!(v0 > 200.0, "V3(0) = {v0}");
    assert!(v_end < 1e-6 * v0, "V3(end) = {v_end}");
    eprintln!("V3(0) = {v0}, V3(end) = {v_end}, worst rise = {worst_rise}");
    // Any rise between samples is at integration-error level.
    assert!(
        worst_rise <= 1e-9 * v0,
        "V3 rose by {worst_rise} (V3(0) = {v0})"
    );
    assert_eq!(samples, 100_001);
}

/// Adversarial drive: vessel far off the path, huge sway, currents beyond
/// the vessel's speed. |theta_y_hat| never leaves the bound M_theta.
#[test]
fn projection_bounds_theta_y_hat_under_adversarial_inputs() {
    let params = AdaptiveLosParams {
        theta_y_bound_m_s: 1.5,
        ..AdaptiveLosParams::default()
    };
    let path = WaypointPath::from_flat(&[0.0, 0.0, 1000.0, 0.0]).unwrap();
    let mut law = AdaptiveLos::new(params, path).unwrap();
    let mut hit_bound = false;
    for k in 0..20_000 {
        let side = if (k / 3000) % 2 == 0 { 1.0 } else { -1.0 };
        let meas = Measurement {
            position_ned: PointNed::new(0.01 * k as f64, side * 5000.0),
            heading_rad: 0.3 * k as f64,
            ur_m_s: 0.1 * side,
            vr_m_s: -3.0 * side,
        };
        let out = law.step(&meas, 0.05).unwrap();
        let th = out.detail.observer.theta_y_hat_m_s;
        assert!(th.abs() <= 1.5 + 1e-12, "theta_y_hat = {th} at step {k}");
        hit_bound |= th.abs() > 1.5 - 1e-9;
        assert!(out.psi_d_rad.is_finite() && out.u_rd_m_s.is_finite());
    }
    assert!(hit_bound, "the test never pushed the estimate to its bound");
}

#[test]
fn projection_stops_only_outward_updates() {
    assert_eq!(project(1.0, 0.3, 1.0), 0.0);
    assert_eq!(project(1.0, -0.3, 1.0), -0.3);
    assert_eq!(project(-1.0, -0.3, 1.0), 0.0);
    assert_eq!(project(0.2, 0.3, 1.0), 0.3);
}

#[test]
fn non_hurwitz_gains_are_rejected_at_construction_and_at_runtime() {
    let path = WaypointPath::from_flat(&[0.0, 0.0, 100.0, 0.0]).unwrap();
    let bad = AdaptiveLosParams {
        k4: -0.5,
        ..AdaptiveLosParams::default()
    };
    assert!(matches!(
        AdaptiveLos::new(bad, path.clone()),
        Err(GuidanceError::NotHurwitz { .. })
    ));
    let mut law = AdaptiveLos::new(AdaptiveLosParams::default(), path).unwrap();
    let also_bad = AdaptiveLosParams {
        kx: 0.5,
        k3: -2.0,
        ..AdaptiveLosParams::default()
    };
    assert!(law.set_params(also_bad).is_err());
    assert_eq!(*law.params(), AdaptiveLosParams::default());
}

/// A zig-zag path with four corners in a constant current: the learned
/// current is carried across each switch (continuous in NED), and stays right
/// on every later segment.
#[test]
fn segment_switching_keeps_the_current_estimate_continuous() {
    let path = WaypointPath::new(
        [
            (0.0, 0.0),
            (300.0, 1000.0),
            (700.0, 1000.0),
            (700.0, 1500.0),
            (200.0, 1800.0),
            (0.0, 1800.0),
        ]
        .iter()
        .map(|&(n, e)| PointNed::new(n, e))
        .collect(),
    )
    .unwrap();
    let mut prev: Option<AdaptiveOutput> = None;
    let mut switches = 0;
    let mut settled_on_segment = [false; 5];
    // 2727 m of path at Ut = 5 m/s, plus 40 s on the extension of the last leg.
    paper_loop(path, section_vi::DT_S, 585.0, |t_s, o| {
        let c = o.detail.current;
        if let Some(p) = prev {
            if o.segment != p.segment {
                switches += 1;
                let d_speed = (c.speed_m_s - p.detail.current.speed_m_s).abs();
                let d_dir = (c.direction_rad - p.detail.current.direction_rad)
                    .to_degrees()
                    .abs();
                // One 10 ms step of observer motion, no jump.
                assert!(d_speed < 2e-3, "speed jumped by {d_speed} at t = {t_s}");
                assert!(d_dir < 0.2, "direction jumped by {d_dir} deg at t = {t_s}");
            }
        }
        if (c.speed_m_s - 1.0).abs() < 5e-3 && (c.direction_rad.to_degrees() + 40.0).abs() < 0.5 {
            settled_on_segment[o.segment] = true;
        }
        prev = Some(*o);
    });
    assert_eq!(switches, 4);
    assert!(
        settled_on_segment.iter().all(|&x| x),
        "{settled_on_segment:?}"
    );
    let last = prev.unwrap();
    assert!(last.errors.ye_m.abs() < 0.01 && last.errors.xe_m.abs() < 0.01);
}

/// The corrected eq. (35): with a vessel that keeps a sway speed vr != 0
/// (here 0.8 m/s), the loop still converges to zero error and to the true
/// current. With the printed sign, xi_t has the wrong sign and the
/// along-track estimate would absorb the difference.
#[test]
fn sway_does_not_bias_the_current_estimate() {
    let mut law = AdaptiveLos::new(section_vi::params(), section_vi::path().unwrap()).unwrap();
    let current = section_vi::current_ned_m_s();
    let mut state = section_vi::vessel().state;
    state.vr_m_s = 0.8;
    let dt = 0.01;
    let mut out = None;
    for _ in 0..=30_000 {
        // Perfect tracking of psi_d and u_rd with constant sway; resolve ur = u_rd.
        let mut meas = state.measurement();
        for _ in 0..50 {
            let o = law.preview(&meas, dt).unwrap();
            meas.ur_m_s = o.u_rd_m_s;
        }
        let o = law.step(&meas, dt).unwrap();
        state.heading_rad = o.psi_d_rad;
        state.ur_m_s = o.u_rd_m_s;
        state.position_ned += dt * state.ground_velocity_ned(current);
        // u_rd matches eq. (37) with xi_t from the corrected eq. (35).
        let (ur, vr, delta) = (meas.ur_m_s, meas.vr_m_s, 50.0);
        let e = o.errors.ye_m + o.detail.alpha_y_m;
        let xi = (vr * delta + ur * e) / (ur * delta - vr * e);
        let u37 =
            -vr * xi + (1.0 + xi * xi).sqrt() * (5.0 + o.detail.alpha_x_m_s - 0.5 * o.errors.xe_m);
        assert!((o.u_rd_m_s - u37).abs() < 1e-9 * u37.abs().max(1.0));
        out = Some(o);
    }
    let o = out.unwrap();
    assert!(
        o.errors.xe_m.abs() < 1e-3 && o.errors.ye_m.abs() < 1e-3,
        "{:?}",
        o.errors
    );
    assert!(
        (o.detail.current.speed_m_s - 1.0).abs() < 1e-3,
        "Uc_hat = {}",
        o.detail.current.speed_m_s
    );
    assert!((o.detail.current.direction_rad.to_degrees() + 40.0).abs() < 0.05);
}

#[test]
fn bad_time_steps_and_inputs_are_errors_and_leave_state_untouched() {
    let path = WaypointPath::from_flat(&[0.0, 0.0, 100.0, 0.0]).unwrap();
    let mut law = AdaptiveLos::new(AdaptiveLosParams::default(), path).unwrap();
    let good = Measurement {
        position_ned: PointNed::new(1.0, 5.0),
        heading_rad: 0.0,
        ur_m_s: 2.0,
        vr_m_s: 0.0,
    };
    law.step(&good, 0.1).unwrap();
    law.step(&good, 0.1).unwrap();
    let before = law.observer();
    for dt in [0.0, -0.1, f64::NAN, f64::INFINITY, 1e9] {
        assert!(matches!(
            law.step(&good, dt),
            Err(GuidanceError::InvalidTimeStep { .. })
        ));
    }
    let mut nan = good;
    nan.vr_m_s = f64::NAN;
    assert!(matches!(
        law.step(&nan, 0.1),
        Err(GuidanceError::NonFiniteInput {
            field: "vr_m_s",
            ..
        })
    ));
    assert_eq!(law.observer(), before);
    let next = law.step(&good, 0.1).unwrap();
    assert!((next.time_s - 0.2).abs() < 1e-12);
}

#[test]
fn ideal_vessel_helper_matches_kinematics() {
    let mut v = Vessel {
        state: VesselState {
            position_ned: PointNed::origin(),
            heading_rad: 0.0,
            yaw_rate_rad_s: 0.0,
            ur_m_s: 0.0,
            vr_m_s: 0.0,
        },
        current_ned_m_s: VectorNed::new(1.0, 0.0),
        mode: VesselMode::Ideal,
    };
    v.advance(0.0, 2.0, 1.0);
    assert!((v.state.position_ned.x - 3.0).abs() < 1e-12);
}

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e6..1e6f64,
        -10.0..10.0f64,
        -30.0..30.0f64,
        Just(0.0),
        Just(1e-300),
        Just(-1e-300),
        Just(1e12),
        Just(-1e12),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]
    /// No finite input, however absurd, produces a non-finite output.
    #[test]
    fn finite_inputs_give_finite_outputs(
        n in finite(), e in finite(), psi in finite(), ur in finite(), vr in finite(),
        n2 in finite(), e2 in finite(), ur2 in finite(), vr2 in finite(),
        dt in 1e-6..5.0f64, lookahead in 0.1..500.0f64, bound in 0.01..10.0f64,
    ) {
        let params = AdaptiveLosParams {
            lookahead_m: lookahead,
            theta_y_bound_m_s: bound,
            ..AdaptiveLosParams::default()
        };
        let path = WaypointPath::from_flat(&[0.0, 0.0, 100.0, 30.0, 100.0, 200.0]).unwrap();
        let mut law = AdaptiveLos::new(params, path).unwrap();
        for (n, e, ur, vr) in [(n, e, ur, vr), (n2, e2, ur2, vr2), (n, e2, ur, vr2)] {
            let meas = Measurement { position_ned: PointNed::new(n, e), heading_rad: psi, ur_m_s: ur, vr_m_s: vr };
            let o = match law.step(&meas, dt) {
                Ok(o) => o,
                Err(GuidanceError::SpeedOutOfRange { .. }) => {
                    prop_assert!(ur.abs() > 30.0 || vr.abs() > 30.0);
                    continue;
                }
                Err(e) => return Err(TestCaseError::fail(e.to_string())),
            };
            let values = [
                o.psi_d_rad, o.u_rd_m_s, o.detail.alpha_x_m_s, o.detail.alpha_y_m,
                o.detail.observer.xe_hat_m, o.detail.observer.ye_hat_m,
                o.detail.observer.theta_x_hat_m_s, o.detail.observer.theta_y_hat_m_s,
                o.detail.current.speed_m_s, o.detail.current.direction_rad,
                o.detail.current.velocity_ned_m_s.x, o.detail.current.velocity_ned_m_s.y,
            ];
            prop_assert!(values.iter().all(|v| v.is_finite()), "{:?}", o);
            prop_assert!(o.detail.observer.theta_y_hat_m_s.abs() <= bound);
        }
    }
}

/// Remark 1's ideal vessel under `law` for `steps` steps of `dt_s` in
/// `current`, from `state`; calls `each` with every output.
fn ideal_run(
    law: &mut AdaptiveLos,
    state: &mut VesselState,
    current: VectorNed,
    dt_s: f64,
    steps: usize,
    mut each: impl FnMut(&AdaptiveOutput),
) {
    for _ in 0..steps {
        let mut meas = state.measurement();
        for _ in 0..50 {
            meas.ur_m_s = law.preview(&meas, dt_s).unwrap().u_rd_m_s;
        }
        let o = law.step(&meas, dt_s).unwrap();
        state.heading_rad = o.psi_d_rad;
        state.ur_m_s = o.u_rd_m_s;
        state.position_ned += dt_s * state.ground_velocity_ned(current);
        each(&o);
    }
}

/// Switched off and on again (a managed node deactivated while the
/// operator took the helm): the particle restarts at the path point nearest
/// the vessel, so the vessel is not sent chasing a particle that ran on;
/// the learned current is kept, so it re-converges faster than a law that
/// restarts there with nothing learned.
#[test]
fn resume_restarts_the_particle_beside_the_vessel_and_keeps_the_current() {
    let path = section_vi::path().unwrap();
    let current = section_vi::current_ned_m_s();
    let dt = 0.01;
    let mut law = AdaptiveLos::new(section_vi::params(), path.clone()).unwrap();
    let mut state = section_vi::vessel().state;
    ideal_run(&mut law, &mut state, current, dt, 30_000, |_| {});
    let learned = law.current_estimate();
    assert!((learned.speed_m_s - 1.0).abs() < 1e-3);

    // The operator drives 150 m off to port of the track and stops 400 m
    // short of where the particle was, then hands back.
    let gamma = path.gamma_p_rad(0);
    let (along, normal) = (
        VectorNed::new(gamma.cos(), gamma.sin()),
        VectorNed::new(-gamma.sin(), gamma.cos()),
    );
    state.position_ned += -400.0 * along - 150.0 * normal;
    state.ur_m_s = 2.0;
    let meas = state.measurement();

    let mut cold = AdaptiveLos::new(section_vi::params(), path.clone()).unwrap();
    let mut after_gap = law.clone();
    let resumed = law.resume_at(&meas).unwrap();
    // The particle sits abeam the vessel: no along-track error, the whole
    // offset is cross-track (ye > 0 is starboard of the path).
    assert!(resumed.errors.xe_m.abs() < 1e-9, "{:?}", resumed.errors);
    assert!(
        (resumed.errors.ye_m + 150.0).abs() < 1e-6,
        "{:?}",
        resumed.errors
    );
    let o = law.observer();
    assert_eq!(
        (o.xe_hat_m, o.ye_hat_m),
        (resumed.errors.xe_m, resumed.errors.ye_m)
    );
    // The learned current, unchanged.
    let c = resumed.detail.current;
    assert!((c.speed_m_s - learned.speed_m_s).abs() < 1e-12);
    assert!((c.direction_rad - learned.direction_rad).abs() < 1e-12);
    // Continuing the old particle instead (a 120 s pause): it ran on.
    let gap = after_gap.step_after_gap(&meas, 120.0).unwrap();
    assert!(gap.errors.xe_m < -900.0, "{:?}", gap.errors);

    // Time until the cross-track error is within 1 m and the current
    // estimate within 1 % of the truth, and stays so.
    let settle = |law: &mut AdaptiveLos| {
        let mut s = state;
        let mut settled_at = None;
        let mut k = 0usize;
        ideal_run(law, &mut s, current, dt, 60_000, |o| {
            k += 1;
            let good = o.errors.ye_m.abs() < 1.0
                && (o.detail.current.speed_m_s - 1.0).abs() < 0.01
                && (o.detail.current.direction_rad.to_degrees() + 40.0).abs() < 0.6;
            match (good, settled_at) {
                (true, None) => settled_at = Some(k as f64 * dt),
                (false, Some(_)) => settled_at = None,
                _ => {}
            }
        });
        settled_at.expect("never settled")
    };
    let warm_s = settle(&mut law);
    // The same restart abeam the vessel, with nothing learned.
    cold.resume_at(&meas).unwrap();
    let cold_s = settle(&mut cold);
    eprintln!("settled after resume {warm_s:.1} s, after a cold restart {cold_s:.1} s");
    assert!(
        warm_s < cold_s,
        "resume {warm_s} s vs cold start {cold_s} s"
    );
}
