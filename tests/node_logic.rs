//! The nodes' logic without DDS: parameter files equal the built-in
//! defaults, parameters validate as a whole, stale inputs stop references,
//! and a guidance node fed by the sim node's logic reproduces Section VI.

use adaptive_los_core::PointNed;
use adaptive_los_logic::guidance::{
    GuidanceConfig, GuidanceLogic, Input, NoStep, RelativeVelocity,
};
use adaptive_los_logic::vessel_sim::{SimConfig, VesselSimLogic};
use adaptive_los_logic::Level;
use adaptive_los_params::ParamTable;
use adaptive_los_ros::{ParamValue, RosArgs};

fn args_with_file(file: &str, node: &str) -> RosArgs {
    let path = format!("{}/msg_config/{file}", env!("CARGO_MANIFEST_DIR"));
    RosArgs::parse(
        ["x", "--ros-args", "--params-file", path.as_str()],
        node,
        "/vessel",
    )
    .expect("parameter file parses")
}

/// A committed parameter file is what the node's table generates, and
/// reading it gives the built-in defaults.
fn check_params_file<C: ParamTable + std::fmt::Debug + PartialEq>(
    file: &str,
    node: &str,
    generated: String,
    regenerate: &str,
    values: C,
) {
    let path = format!("{}/msg_config/{file}", env!("CARGO_MANIFEST_DIR"));
    let committed = std::fs::read_to_string(&path).unwrap();
    assert!(
        committed == generated,
        "msg_config/{file} is not what the parameter table generates: run `cargo run -- params-file {regenerate} > msg_config/{file}`"
    );
    let args = args_with_file(file, node);
    let mut c = C::default();
    let mut seen = 0;
    let values_are = values;
    for (name, value) in args.effective_params() {
        if name == "use_sim_time" {
            assert_eq!(value, ParamValue::Bool(false));
            continue;
        }
        c.assign(&name, &value).unwrap();
        seen += 1;
    }
    // Every parameter but the empty arrays, which the file leaves
    // commented (rcl cannot type `[]`).
    let empty_arrays = C::specs()
        .iter()
        .filter(|s| matches!(s.get(&values_are), ParamValue::DoubleArray(v) if v.is_empty()))
        .count();
    assert_eq!(seen + empty_arrays, C::specs().len());
    assert_eq!(c, values_are);
}

/// The guidance file is the paper's scenario: the defaults with its path
/// and `end_of_path: continue` (a bare node waits for a path).
#[test]
fn guidance_parameter_file_is_the_table_and_the_papers_scenario() {
    check_params_file::<GuidanceConfig>(
        "guidance_node.yaml",
        "los_guidance",
        GuidanceConfig::params_file(),
        "guidance",
        GuidanceConfig::paper(),
    );
    let bare = GuidanceConfig::default();
    let paper = GuidanceConfig::paper();
    assert!(bare.waypoints_ne.is_empty() && !bare.has_path());
    assert_eq!(paper.waypoints_ne, [0.0, 0.0, 60.0, 200.0]);
    assert_eq!(bare.law.end_of_path, adaptive_los_core::EndOfPath::Stop);
    assert_eq!(
        paper.law.end_of_path,
        adaptive_los_core::EndOfPath::Continue
    );
}

#[test]
fn sim_parameter_file_is_the_table_and_the_defaults() {
    check_params_file::<SimConfig>(
        "vessel_sim_node.yaml",
        "vessel_sim",
        SimConfig::params_file(),
        "vessel-sim",
        SimConfig::default(),
    );
}

/// `msg_config/guidance_otter.yaml` is a valid guidance configuration with
/// exactly the Otter scenario's route and law parameters.
#[test]
fn otter_guidance_file_has_the_otter_scenarios_law() {
    use adaptive_los_offline::{Scenario, OTTER_SCENARIO_YAML};
    let scenario = Scenario::from_yaml(OTTER_SCENARIO_YAML).expect("the Otter scenario");
    let args = args_with_file("guidance_otter.yaml", "los_guidance");
    let mut c = GuidanceConfig::paper();
    let mut seen = Vec::new();
    for (name, value) in args.effective_params() {
        if name != "use_sim_time" {
            c.assign(&name, &value)
                .unwrap_or_else(|e| panic!("guidance_otter.yaml: {name}: {e}"));
            seen.push(name);
        }
    }
    c.validate()
        .expect("guidance_otter.yaml is valid as a whole");
    // The same keys as guidance_node.yaml.
    let node_file = args_with_file("guidance_node.yaml", "los_guidance");
    let mut keys: Vec<String> = node_file
        .effective_params()
        .into_iter()
        .map(|(n, _)| n)
        .filter(|n| n != "use_sim_time")
        .collect();
    keys.sort();
    seen.sort();
    assert_eq!(seen, keys);
    assert_eq!(c.law_kind, scenario.law);
    assert_eq!(c.law, scenario.guidance);
    let flat: Vec<f64> = scenario.waypoints_ned.iter().flatten().copied().collect();
    assert_eq!(c.waypoints_ne, flat);
    c.build_law().expect("the law builds on the route");
}

/// `msg_config/guidance_boat.yaml` (the README's boat recipe) is what
/// `adaptive_los tune --max-current 0.5` proposes for the built-in Otter:
/// the proposal's law, every other parameter at the node's default, no
/// path; and the same parameter section the proposal renders.
#[test]
fn boat_guidance_file_is_the_tuners_proposal_for_the_otter() {
    use adaptive_los_core::vessel::hull::otter::otter;
    use adaptive_los_offline::{Scenario, OTTER_SCENARIO_YAML};
    use adaptive_los_studies::tune::{autopilot_for, propose, HullLimits};
    let base = Scenario::from_yaml(OTTER_SCENARIO_YAML)
        .unwrap()
        .hull_autopilot;
    let limits = HullLimits::of(&otter(), &autopilot_for(&otter(), base));
    let proposal = propose(&limits, 0.5).unwrap();
    let args = args_with_file("guidance_boat.yaml", "los_guidance");
    let mut c = GuidanceConfig::default();
    for (name, value) in args.effective_params() {
        if name != "use_sim_time" {
            c.assign(&name, &value)
                .unwrap_or_else(|e| panic!("guidance_boat.yaml: {name}: {e}"));
        }
    }
    c.validate()
        .expect("guidance_boat.yaml is valid as a whole");
    assert!(!c.has_path(), "the recipe's file carries no mission");
    let want = GuidanceConfig {
        law: proposal.params,
        ..GuidanceConfig::default()
    };
    assert_eq!(c, want);
    let section = |text: &str| {
        let at = text.find("/**/los_guidance:").expect("a node section");
        text[at..].to_string()
    };
    let file = std::fs::read_to_string(format!(
        "{}/msg_config/guidance_boat.yaml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    assert_eq!(section(&file), section(&want.params_file_of("")));
}

/// `msg_config/guidance_viknes830.yaml` is the tuner's proposal for the
/// Viknes 830 after its lookahead search (five tries: 1.5^5 the rules'
/// lookahead; docs/TUNING.md).
#[test]
fn viknes_guidance_file_is_the_tuners_proposal_after_the_search() {
    use adaptive_los_offline::{hull_from_yaml, Scenario, OTTER_SCENARIO_YAML};
    use adaptive_los_studies::tune::{
        autopilot_for, propose_with_lookahead_scale, HullLimits, LOOKAHEAD_SEARCH_FACTOR,
    };
    let dir = env!("CARGO_MANIFEST_DIR");
    let hull = hull_from_yaml(
        &std::fs::read_to_string(format!("{dir}/msg_config/vessels/viknes830.yaml")).unwrap(),
    )
    .unwrap();
    let base = Scenario::from_yaml(OTTER_SCENARIO_YAML)
        .unwrap()
        .hull_autopilot;
    let limits = HullLimits::of(&hull, &autopilot_for(&hull, base));
    let scale = LOOKAHEAD_SEARCH_FACTOR.powi(5);
    let proposal = propose_with_lookahead_scale(&limits, 1.0, scale).unwrap();
    assert_eq!(proposal.params.lookahead_m, 250.0);
    let args = args_with_file("guidance_viknes830.yaml", "los_guidance");
    let mut c = GuidanceConfig::default();
    for (name, value) in args.effective_params() {
        if name != "use_sim_time" {
            c.assign(&name, &value).unwrap();
        }
    }
    assert_eq!(
        c,
        GuidanceConfig {
            law: proposal.params,
            ..GuidanceConfig::default()
        }
    );
}

#[test]
fn invalid_sets_are_rejected_with_a_reason_and_the_old_value_kept() {
    let mut node = GuidanceLogic::new(GuidanceConfig::paper()).unwrap();
    // Out of its own range, and inside it but not Hurwitz with kx = 0.5, eq. (41).
    let err = node.set_param("k4", &ParamValue::Double(-1.0)).unwrap_err();
    assert_eq!(err.to_string(), "k4 = -1.0 must lie in [1e-6, 1e6] 1/s^2");
    let err = node.set_param("k3", &ParamValue::Double(-0.6)).unwrap_err();
    assert!(err.to_string().contains("Hurwitz"), "{err}");
    let err = node
        .set_param("lookahead_m", &ParamValue::Double(-5.0))
        .unwrap_err();
    assert!(err.to_string().contains("lookahead_m"), "{err}");
    let err = node
        .set_param(
            "waypoints",
            &ParamValue::DoubleArray(vec![0.0, 0.0, 0.0, 0.0]),
        )
        .unwrap_err();
    assert!(err.to_string().contains("coincide"), "{err}");
    let err = node
        .set_param("kx", &ParamValue::String("fast".into()))
        .unwrap_err();
    assert!(err.to_string().contains("double"), "{err}");
    assert_eq!(*node.config(), GuidanceConfig::paper());
}

fn feed(
    node: &mut GuidanceLogic,
    t: f64,
    p: PointNed,
) -> Result<adaptive_los_core::AnyOutput, NoStep> {
    node.on_heading(0.0, t).unwrap();
    node.on_velocity(
        RelativeVelocity {
            ur_m_s: 5.0,
            vr_m_s: 0.0,
        },
        t,
    )
    .unwrap();
    node.on_position(t, p, t)
}

#[test]
fn a_gain_change_shows_in_the_next_reference() {
    let mut node = GuidanceLogic::new(GuidanceConfig::paper()).unwrap();
    // Just behind the particle, so u_rd stays inside [0, 20] m/s for both gains.
    let p = PointNed::new(-1.0, -1.0);
    let before = feed(&mut node, 0.0, p).unwrap();
    let mut twin = node.clone();
    node.set_param("kx", &ParamValue::Double(2.0)).unwrap();
    let a = feed(&mut node, 0.05, p).unwrap();
    let b = feed(&mut twin, 0.05, p).unwrap();
    // eq. (37) with vr = 0 (xi_t = e / Delta): u_rd moves by
    // sqrt(1 + xi^2) * (d alpha_x - (2.0 - 0.5) xe).
    let xi = (b.errors.ye_m + b.adaptive().unwrap().alpha_y_m) / 50.0;
    let expected = (1.0 + xi * xi).sqrt()
        * (a.adaptive().unwrap().alpha_x_m_s
            - b.adaptive().unwrap().alpha_x_m_s
            - 1.5 * a.errors.xe_m);
    assert!(
        expected.abs() > 0.5,
        "the change must be visible: {expected}"
    );
    // (alpha_y differs in the 9th digit: the RK4 sub-step count depends on kx.)
    assert!(((a.u_rd_m_s - b.u_rd_m_s) - expected).abs() < 1e-6);
    assert!(before.u_rd_m_s.is_finite());
}

#[test]
fn stale_inputs_stop_references_and_fresh_ones_resume_them() {
    let mut node = GuidanceLogic::new(GuidanceConfig::paper()).unwrap();
    let p = PointNed::new(0.0, 0.0);
    assert_eq!(
        node.on_position(0.0, p, 0.0),
        Err(NoStep::Waiting(Input::Heading))
    );
    feed(&mut node, 0.0, p).unwrap();
    // Heading and velocity stop; positions keep coming.
    let r = node.on_position(2.0, p, 2.0);
    assert!(
        matches!(
            r,
            Err(NoStep::Stale {
                input: Input::Heading,
                ..
            })
        ),
        "{r:?}"
    );
    let report = node.report(2.0);
    assert_eq!(report.level, Level::Stale);
    assert!(report.message.contains("heading"), "{}", report.message);
    feed(&mut node, 2.05, p).unwrap();
    assert!(node.report(2.1).level <= Level::Warn);
}

#[test]
fn non_finite_and_backward_inputs_are_dropped_and_counted() {
    let mut node = GuidanceLogic::new(GuidanceConfig::paper()).unwrap();
    let p = PointNed::new(0.0, 0.0);
    feed(&mut node, 1.0, p).unwrap();
    assert!(matches!(
        node.on_heading(f64::NAN, 1.0),
        Err(NoStep::Rejected(_))
    ));
    assert!(matches!(
        node.on_position(1.1, PointNed::new(f64::INFINITY, 0.0), 1.1),
        Err(NoStep::Rejected(_))
    ));
    assert!(matches!(
        node.on_position(0.9, p, 1.1),
        Err(NoStep::Rejected(_))
    ));
    let report = node.report(1.1);
    assert_eq!(report.level, Level::Warn);
    let rejected = report
        .values
        .iter()
        .find(|(k, _)| k == "rejected_messages")
        .unwrap();
    assert_eq!(rejected.1, "3");
}

#[test]
fn diagnostics_carry_every_internal_state() {
    let mut node = GuidanceLogic::new(GuidanceConfig::paper()).unwrap();
    feed(&mut node, 0.0, PointNed::new(-20.0, 10.0)).unwrap();
    let report = node.report(0.5);
    for key in [
        "theta_x_hat_m_s",
        "theta_y_hat_m_s",
        "xe_hat_m",
        "ye_hat_m",
        "alpha_x_m_s",
        "alpha_y_m",
        "active_segment",
        "position_age_s",
        "heading_age_s",
        "relative_velocity_age_s",
        "step_rate_hz",
        "converged",
    ] {
        assert!(report.values.iter().any(|(k, _)| k == key), "missing {key}");
    }
}

/// The sim node's logic and the guidance node's logic, wired by hand with a
/// one-tick delay on the references (as over DDS): Section VI converges.
#[test]
fn sim_and_guidance_logic_close_the_loop() {
    let mut sim = VesselSimLogic::new(SimConfig::default()).unwrap();
    let mut guidance = GuidanceLogic::new(GuidanceConfig::paper()).unwrap();
    let mut s = sim.sample();
    for _ in 0..(250 * 20) {
        let m = s.measured;
        guidance.on_heading(m.heading_rad, s.t_s).unwrap();
        guidance
            .on_velocity(
                RelativeVelocity {
                    ur_m_s: m.ur_m_s,
                    vr_m_s: m.vr_m_s,
                },
                s.t_s,
            )
            .unwrap();
        let out = guidance.on_position(s.t_s, m.position_ned, s.t_s).unwrap();
        s = sim.tick();
        sim.on_heading_ref(out.psi_d_rad);
        sim.on_surge_ref(out.u_rd_m_s);
    }
    let out = guidance.last_output().unwrap();
    let c = out.current().expect("adaptive law estimates the current");
    assert!((c.speed_m_s - 1.0).abs() < 0.005, "{}", c.speed_m_s);
    assert!((c.direction_rad.to_degrees() + 40.0).abs() < 0.5);
    assert!(out.errors.ye_m.abs() < 0.01 && out.errors.xe_m.abs() < 0.01);
    assert_eq!(guidance.report(250.0).level, Level::Ok);
}
