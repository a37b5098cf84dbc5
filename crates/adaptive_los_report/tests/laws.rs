//! The comparison laws (LOS, ILOS, ALOS) against what physics says on the
//! paper's Section VI scenario, and the common `GuidanceLaw` interface.
//! Here, in the report crate, because it runs the comparison study and
//! checks its table; it builds no middleware.

use adaptive_los_core::laws::alos::AlosDetail;
use adaptive_los_core::laws::ilos::IlosDetail;
use adaptive_los_core::laws::los_steady_cross_track_m;
use adaptive_los_core::{
    AdaptiveLos, AlosParams, AnyLaw, GuidanceError, GuidanceLaw, IlosParams, LawDetail, LawKind,
    LawParams, LosParams, Measurement, PointNed, WaypointPath,
};
use adaptive_los_offline::Scenario;
use adaptive_los_report::tables::markdown_table;
use adaptive_los_studies::compare::{self, LawRun};

/// (theta_x, theta_y) of the Section VI current on its path, eq. (13).
fn section_vi_theta() -> (f64, f64) {
    let s = Scenario::section_vi();
    s.current.in_path_frame(s.path().unwrap().gamma_p_rad(0))
}

/// Along-track drift rate of a path-following law with ur = Ut once the
/// course holds the line: Ut cos(crab) + theta_x - Ut with the crab angle
/// asin(theta_y / Ut) (the same for LOS, whose heading is offset by the
/// same angle, as for ILOS and ALOS).
fn analytic_drift_m_s(ut: f64, theta_x: f64, theta_y: f64) -> f64 {
    ut * (theta_y / ut).asin().cos() + theta_x - ut
}

fn run(law: LawKind) -> LawRun {
    compare::run_law(&Scenario::section_vi().with_law(law)).expect("runs")
}

/// xe drift rate over the last `window_s` of a trace.
fn late_xe_rate(r: &LawRun, window_s: f64) -> f64 {
    let t = &r.trace.t_s;
    let end = t.len() - 1;
    let start = t.iter().position(|&x| x >= t[end] - window_s).unwrap();
    (r.trace.xe_m[end] - r.trace.xe_m[start]) / (t[end] - t[start])
}

#[test]
fn los_keeps_the_analytic_cross_track_offset_and_drifts_along_track() {
    let (theta_x, theta_y) = section_vi_theta();
    let s = Scenario::section_vi();
    let (delta, ut) = (s.guidance.lookahead_m, s.guidance.virtual_speed_m_s);
    // ye' = Ut sin(atan(-ye/Delta)) + theta_y = 0  =>  ye = Delta tan(asin(theta_y/Ut)).
    let ye_ss = los_steady_cross_track_m(delta, ut, theta_y).unwrap();
    assert!((ye_ss - delta * (theta_y / ut).asin().tan()).abs() < 1e-12);
    assert!((ye_ss + 9.34).abs() < 0.01, "analytic offset {ye_ss}");
    let r = run(LawKind::Los);
    assert!(
        (r.stats.final_ye_m - ye_ss).abs() < 1e-3,
        "LOS ye = {} vs analytic {ye_ss}",
        r.stats.final_ye_m
    );
    assert_eq!(r.stats.time_ye_0p1m_s, None);
    assert_eq!(r.stats.current_speed_error_m_s, None);
    let drift = analytic_drift_m_s(ut, theta_x, theta_y);
    assert!((drift + 0.4806).abs() < 1e-3, "analytic drift {drift}");
    let rate = late_xe_rate(&r, 50.0);
    assert!((rate - drift).abs() < 1e-3, "LOS xe rate {rate} vs {drift}");
    assert!(r.stats.final_xe_m < -100.0, "xe = {}", r.stats.final_xe_m);
}

#[test]
fn ilos_removes_the_cross_track_error_slowly_and_still_drifts() {
    let (theta_x, theta_y) = section_vi_theta();
    let adaptive = run(LawKind::Adaptive);
    let r = run(LawKind::Ilos);
    assert!(
        r.stats.final_ye_m.abs() < 0.01,
        "ILOS ye = {}",
        r.stats.final_ye_m
    );
    let t_ilos = r.stats.time_ye_0p1m_s.expect("ILOS settles");
    let t_adaptive = adaptive.stats.time_ye_0p1m_s.expect("adaptive settles");
    assert!(
        t_ilos > t_adaptive,
        "ILOS {t_ilos} s vs adaptive {t_adaptive} s"
    );
    let rate = late_xe_rate(&r, 50.0);
    let drift = analytic_drift_m_s(5.0, theta_x, theta_y);
    assert!(
        (rate - drift).abs() < 1e-3,
        "ILOS xe rate {rate} vs {drift}"
    );
    // At steady state sigma y_int cancels the LOS offset: sigma y_int = Delta tan(asin(theta_y / Ut)).
    let mut last = None;
    adaptive_los_offline::run_with(&Scenario::section_vi().with_law(LawKind::Ilos), |s| {
        last = Some(s.out)
    })
    .unwrap();
    let LawDetail::Ilos(IlosDetail { y_int_s }) = last.unwrap().detail else {
        panic!("not ILOS");
    };
    let sigma = IlosParams::default().sigma;
    let want = los_steady_cross_track_m(50.0, 5.0, theta_y).unwrap();
    assert!(
        (sigma * y_int_s - want).abs() < 0.01,
        "sigma y_int = {}",
        sigma * y_int_s
    );
}

#[test]
fn alos_learns_the_crab_angle_and_still_drifts() {
    let (theta_x, theta_y) = section_vi_theta();
    let scenario = Scenario::section_vi().with_law(LawKind::Alos);
    let mut last = None;
    adaptive_los_offline::run_with(&scenario, |s| last = Some(*s)).unwrap();
    let s = last.unwrap();
    let LawDetail::Alos(AlosDetail { beta_hat_rad }) = s.out.detail else {
        panic!("not ALOS");
    };
    // Holding the line with ur = Ut needs the crab angle asin(theta_y / Ut),
    // which is also the vessel's absolute sideslip course - heading.
    let crab = (theta_y / 5.0).asin();
    assert!(
        (beta_hat_rad - crab).abs() < 1e-4,
        "beta_hat = {beta_hat_rad}, crab = {crab}"
    );
    let beta =
        adaptive_los_offline::absolute_sideslip_rad(&s.vessel, scenario.current.velocity_ned_m_s());
    assert!((beta - crab).abs() < 1e-4);
    assert!(s.out.errors.ye_m.abs() < 0.01);
    let r = run(LawKind::Alos);
    let rate = late_xe_rate(&r, 50.0);
    assert!((rate - analytic_drift_m_s(5.0, theta_x, theta_y)).abs() < 1e-3);
}

/// The comparison table of `adaptive_los compare` on Section VI: only the
/// paper's law drives both errors to zero and estimates the current.
#[test]
fn comparison_on_section_vi_shows_what_physics_says() {
    let runs = compare::compare(&Scenario::section_vi()).unwrap();
    let kinds: Vec<LawKind> = runs.iter().map(|r| r.stats.law).collect();
    assert_eq!(kinds, LawKind::ALL.to_vec());
    let (_, theta_y) = section_vi_theta();
    let ye_los = los_steady_cross_track_m(50.0, 5.0, theta_y).unwrap();
    for r in &runs {
        let s = &r.stats;
        match s.law {
            LawKind::Adaptive => {
                assert!(
                    s.final_xe_m.abs() < 0.01 && s.final_ye_m.abs() < 0.01,
                    "{s:?}"
                );
                assert!(s.current_speed_error_m_s.unwrap() < 0.002);
                assert!(s.current_direction_error_deg.unwrap().abs() < 0.1);
            }
            LawKind::Los => {
                assert!((s.final_ye_m - ye_los).abs() < 1e-3, "{s:?}");
                assert!(s.final_xe_m < -100.0);
                assert!(s.time_ye_0p1m_s.is_none());
            }
            LawKind::Ilos | LawKind::Alos => {
                assert!(s.final_ye_m.abs() < 0.01, "{s:?}");
                assert!(s.final_xe_m < -100.0, "{s:?}");
            }
        }
        if s.law != LawKind::Adaptive {
            assert_eq!(s.current_speed_error_m_s, None);
        }
    }
    let table = markdown_table(&runs.iter().map(|r| r.stats).collect::<Vec<_>>());
    assert_eq!(table.lines().count(), 2 + 4);
    assert!(table.lines().nth(3).unwrap().starts_with("| los | "));
    // LOS row: |ye| to three decimals is the analytic offset.
    assert!(
        table.contains(&format!("| {:.3} |", ye_los.abs())),
        "{table}"
    );
}

#[test]
fn every_law_validates_its_parameters() {
    let path = WaypointPath::from_flat(&[0.0, 0.0, 100.0, 0.0]).unwrap();
    let bad = [
        LawParams::Los(LosParams {
            lookahead_m: 0.0,
            ..LosParams::default()
        }),
        LawParams::Ilos(IlosParams {
            sigma: -1.0,
            ..IlosParams::default()
        }),
        LawParams::Alos(AlosParams {
            gamma: f64::NAN,
            ..AlosParams::default()
        }),
        LawParams::Alos(AlosParams {
            beta_hat_bound_rad: 2.0,
            ..AlosParams::default()
        }),
    ];
    for p in bad {
        assert!(
            matches!(
                AnyLaw::new(p, path.clone()),
                Err(GuidanceError::InvalidParameter { .. })
            ),
            "{p:?}"
        );
    }
    for k in LawKind::ALL {
        let p = LawParams::matching(k, &Default::default());
        p.validate().unwrap();
        assert_eq!((p.lookahead_m(), p.virtual_speed_m_s()), (50.0, 5.0));
    }
}

/// Behind the trait every law rejects bad input without changing state,
/// previews without committing, and restarts on reset / set_path.
#[test]
fn trait_contract_holds_for_every_law() {
    let path = WaypointPath::from_flat(&[0.0, 0.0, 500.0, 0.0]).unwrap();
    let meas = Measurement {
        position_ned: PointNed::new(3.0, 12.0),
        heading_rad: 0.1,
        ur_m_s: 4.0,
        vr_m_s: 0.2,
    };
    for k in LawKind::ALL {
        let mut law: Box<dyn GuidanceLaw<Detail = LawDetail>> = Box::new(
            AnyLaw::new(LawParams::matching(k, &Default::default()), path.clone()).unwrap(),
        );
        assert_eq!(law.name(), k.name());
        let first = law.step(&meas, 0.1).unwrap();
        assert_eq!(first.time_s, 0.0);
        assert_eq!(first.detail.kind(), k);
        assert_eq!(first.current().is_some(), k.estimates_current());
        let mut outs = Vec::new();
        for _ in 0..20 {
            outs.push(law.step(&meas, 0.1).unwrap());
        }
        let next = law.preview(&meas, 0.1).unwrap();
        assert_eq!(
            law.preview(&meas, 0.1).unwrap(),
            next,
            "{k}: preview is pure"
        );
        assert_eq!(law.step(&meas, 0.1).unwrap(), next, "{k}: step = preview");
        assert!(law.step(&meas, -1.0).is_err());
        let mut nan = meas;
        nan.position_ned.x = f64::NAN;
        assert!(law.step(&nan, 0.1).is_err());
        let after = law.step(&meas, 0.1).unwrap();
        assert!((after.time_s - 2.2).abs() < 1e-9, "{k}: {}", after.time_s);
        // Cross-track error positive to starboard; every law turns back toward the line.
        assert!(after.psi_d_rad < 0.0, "{k}: psi_d = {}", after.psi_d_rad);
        law.reset();
        assert_eq!(law.step(&meas, 0.1).unwrap().time_s, 0.0);
        let other = WaypointPath::from_flat(&[0.0, 0.0, 0.0, 500.0]).unwrap();
        law.set_path(other.clone());
        assert_eq!(law.path(), &other);
        assert_eq!(law.step(&meas, 0.1).unwrap().time_s, 0.0);
    }
}

/// `run_law_with` takes any law, including a trait object, and the ideal
/// loop gives the same result through `AnyLaw` as through the concrete law.
#[test]
fn simulator_runs_any_law_the_same_way() {
    let mut scenario = Scenario::section_vi();
    scenario.duration_s = 20.0;
    let mut direct = AdaptiveLos::new(scenario.guidance, scenario.path().unwrap()).unwrap();
    let mut a = Vec::new();
    adaptive_los_offline::run_law_with(&scenario, &mut direct, |s| a.push(*s)).unwrap();
    let mut boxed: Box<dyn GuidanceLaw<Detail = LawDetail>> =
        Box::new(scenario.build_law().unwrap());
    let mut b = Vec::new();
    adaptive_los_offline::run_law_with(&scenario, boxed.as_mut(), |s| b.push(*s)).unwrap();
    assert_eq!(a, b);
    for k in [LawKind::Los, LawKind::Ilos, LawKind::Alos] {
        let s = scenario.with_law(k);
        let mut n = 0;
        adaptive_los_offline::run_with(&s, |x| {
            assert_eq!(x.out.u_rd_m_s, 5.0, "{k}: constant surge");
            assert_eq!(x.out.detail.kind(), k);
            n += 1;
        })
        .unwrap();
        assert_eq!(n, 2001);
    }
}

#[test]
fn scenario_files_select_and_tune_laws() {
    let yaml = adaptive_los_offline::SECTION_VI_YAML.to_string()
        + "law: ilos\nilos:\n  sigma: 1.25\n  lookahead_m: 40.0\n";
    let s = Scenario::from_yaml(&yaml).unwrap();
    assert_eq!(s.law, LawKind::Ilos);
    match s.law_params() {
        LawParams::Ilos(p) => assert_eq!(
            (p.sigma, p.lookahead_m, p.virtual_speed_m_s),
            (1.25, 40.0, 5.0)
        ),
        other => panic!("{other:?}"),
    }
    // Without a section the law inherits the guidance section's lookahead and Ut.
    let mut t = Scenario::section_vi();
    t.guidance.lookahead_m = 80.0;
    assert_eq!(t.law_params_for(LawKind::Alos).lookahead_m(), 80.0);
    assert!(Scenario::from_yaml(
        &(adaptive_los_offline::SECTION_VI_YAML.to_string() + "law: pid\n")
    )
    .is_err());
}
