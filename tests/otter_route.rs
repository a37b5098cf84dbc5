//! The Otter offline (pure, no DDS): the shipped hull file equals the
//! built-in Otter, bad hull files are refused by name, and the paper's law
//! on the Otter route tracks and estimates the current.

use adaptive_los::adaptive_los_core::vessel::hull::otter::otter;
use adaptive_los_offline::{
    hull_from_yaml, Scenario, SimError, VesselKind, OTTER_HULL_YAML, OTTER_SCENARIO_YAML,
};

#[test]
fn the_hull_file_is_the_built_in_otter() {
    assert_eq!(hull_from_yaml(OTTER_HULL_YAML).expect("hull file"), otter());
}

#[test]
fn bad_hull_files_are_refused_with_the_field_named() {
    let unknown = OTTER_HULL_YAML.replace("beam_m:", "bream_m:");
    let e = hull_from_yaml(&unknown).unwrap_err();
    assert!(
        matches!(e, SimError::InvalidHull(_)) && e.to_string().contains("bream_m"),
        "{e}"
    );
    let massless = OTTER_HULL_YAML.replace("mass_kg: 80.0", "mass_kg: -1.0");
    let e = hull_from_yaml(&massless).unwrap_err().to_string();
    assert!(e.contains("mass_kg") && e.contains("> 0"), "{e}");
    let nan = OTTER_HULL_YAML.replace("draft_m: 0.1951", "draft_m: .nan");
    assert!(hull_from_yaml(&nan)
        .unwrap_err()
        .to_string()
        .contains("cross_flow.draft_m"));
    let no_thrusters = format!(
        "{}thrusters: []\n",
        &OTTER_HULL_YAML[..OTTER_HULL_YAML.find("thrusters:").expect("thrusters")]
    );
    let e = hull_from_yaml(&no_thrusters).unwrap_err().to_string();
    assert!(e.contains("thrusters"), "{e}");
}

#[test]
fn the_paper_law_on_the_otter_route_tracks_and_finds_the_current() {
    let scenario = Scenario::from_yaml(OTTER_SCENARIO_YAML).expect("scenario");
    assert_eq!(scenario.vessel, VesselKind::Otter);
    let samples = adaptive_los_offline::run(&scenario).expect("run");
    let max_vr = samples
        .iter()
        .map(|s| s.vessel.vr_m_s.abs())
        .fold(0.0, f64::max);
    let max_ur = samples.iter().map(|s| s.vessel.ur_m_s).fold(0.0, f64::max);
    // The last 60 s are on the straight final leg.
    let end_s = scenario.duration_s - 60.0;
    let max_vr_straight = samples
        .iter()
        .filter(|s| s.t_s > end_s)
        .map(|s| s.vessel.vr_m_s.abs())
        .fold(0.0, f64::max);
    let last = samples.last().expect("samples");
    let a = last.out.adaptive().expect("adaptive law");
    let (xe, ye) = (last.out.errors.xe_m, last.out.errors.ye_m);
    let truth = scenario.current;
    let speed = a.current.speed_m_s;
    let dir = a.current.direction_rad.to_degrees();
    let dir_err = (dir - truth.direction_deg + 540.0).rem_euclid(360.0) - 180.0;
    println!(
        "Otter route: xe = {xe:.2e} m, ye = {ye:.2e} m, Uc_hat = {speed:.4} m/s, \
         beta_c_hat = {dir:.3} deg, max |vr| = {max_vr:.3} m/s ({max_vr_straight:.4} m/s in the \
         last 60 s), max ur = {max_ur:.3} m/s"
    );
    assert!(xe.abs() < 0.1 && ye.abs() < 0.1, "xe {xe}, ye {ye}");
    assert!(
        (speed - truth.speed_m_s).abs() < 0.01 * truth.speed_m_s,
        "{speed}"
    );
    assert!(dir_err.abs() < 1.0, "{dir}");
    // The turns make the hull sway; on the straight end it has died out.
    assert!(
        max_vr > 0.3 && max_vr_straight < 0.01,
        "{max_vr} {max_vr_straight}"
    );
    assert!(max_ur < 3.09);
}

/// `--vessel-file` with a bad hull: one line on stderr, exit code 2, no run.
#[test]
fn a_bad_vessel_file_is_one_line_and_exit_2() {
    let dir = std::env::temp_dir().join(format!("otter_route_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let bad = dir.join("bad.yaml");
    std::fs::write(
        &bad,
        OTTER_HULL_YAML.replace("mass_kg: 80.0", "mass_kg: 0.0"),
    )
    .expect("write");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_adaptive_los"))
        .args(["simulate", "--vessel-file"])
        .arg(&bad)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .expect("run adaptive_los");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("mass_kg") && stderr.contains("bad.yaml"),
        "{stderr}"
    );
    assert!(!dir.join("out").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The 45 deg zigzag of the sideslip study in docs/STUDIES.md, N,E metres.
const ZIGZAG_45: [[f64; 2]; 6] = [
    [0.0, 0.0],
    [60.0, 0.0],
    [102.0, 42.0],
    [144.0, 0.0],
    [186.0, 42.0],
    [246.0, 42.0],
];

/// Does the sideslip term of eq. (15) earn its place? The hull sways in
/// every turn (|vr| near 0.5 m/s, |beta_r| above 12 deg). In 45 deg turns,
/// which the hull can follow, dropping beta_r costs cross-track error; in
/// the Otter route's 90 deg turns the hull's yaw-rate limit dominates and
/// the two are within a few per cent (the table in docs/STUDIES.md).
#[test]
fn dropping_beta_r_from_eq_15_costs_cross_track_error_in_turns() {
    use adaptive_los_report::tables::sideslip_markdown_table as markdown_table;
    use adaptive_los_studies::sideslip::ablation;
    let otter = Scenario::from_yaml(OTTER_SCENARIO_YAML).expect("scenario");
    let zigzag = Scenario {
        waypoints_ned: ZIGZAG_45.to_vec(),
        ..otter.clone()
    };
    for (name, scenario) in [("otter route", &otter), ("45 deg zigzag", &zigzag)] {
        let runs = ablation(scenario).expect("ablation");
        println!("{name}\n{}", markdown_table(&runs));
        let [paper, without] = [&runs[0].stats, &runs[1].stats];
        // The hull sways in the turns, both ways.
        assert!(paper.max_vr_m_s > 0.4 && without.max_vr_m_s > 0.4);
        assert!(paper.max_beta_r_deg > 12.0, "{paper:?}");
        // Both track by the end (the straight last leg has no sway), and
        // the paper's law has learned the current.
        assert!(
            paper.final_xe_m < 0.01 && paper.final_ye_m < 0.01,
            "{paper:?}"
        );
        assert!(without.final_ye_m < 0.01, "{without:?}");
        assert!(paper.current_speed_error_m_s < 0.01 * scenario.current.speed_m_s);
        assert!(paper.current_direction_error_deg.abs() < 1.0);
        let rms_ratio = without.rms_ye_in_turns_m / paper.rms_ye_in_turns_m;
        if std::ptr::eq(scenario, &zigzag) {
            assert!(rms_ratio > 1.1, "{paper:?}\n{without:?}");
            assert!(without.max_ye_in_turns_m > 1.1 * paper.max_ye_in_turns_m);
        } else {
            assert!((rms_ratio - 1.0).abs() < 0.05, "{paper:?}\n{without:?}");
        }
    }
}

/// The paper's Section VI on the Otter (issue 22): Ut = 5 m/s against a
/// hull whose top speed is 3.09 m/s. The particle waits for the hull
/// (docs/EQUATIONS.md 10.1): the run ends on the line with the estimate on
/// the truth (1.0 m/s toward -40 deg), and stderr and summary.json say
/// the hull could not make u_rd and how far the particle waited, instead
/// of a silent summary (once: xe = -779 m, Uc_hat = 4.30 m/s toward
/// -94 deg, exit 0).
#[test]
fn the_papers_scenario_on_the_otter_is_waited_for_and_said() {
    let dir = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_adaptive_los"))
        .args(["simulate", "--vessel", "otter", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("note: the vessel could not make u_rd")
            && stderr.contains("the particle waited"),
        "{stderr}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    let f = &summary["final"];
    let speed = f["current_speed_hat"].as_f64().unwrap();
    let direction = f["current_direction_hat_deg"].as_f64().unwrap();
    assert!((speed - 1.0).abs() < 0.01, "Uc_hat {speed}");
    assert!((direction + 40.0).abs() < 1.0, "beta_c_hat {direction}");
    assert!(f["xe"].as_f64().unwrap().abs() < 0.1 && f["ye"].as_f64().unwrap().abs() < 0.1);
    let feasibility = &summary["feasibility"];
    assert!(
        feasibility["hull_slow_s"].as_f64().unwrap() > 200.0,
        "{feasibility}"
    );
    assert!(
        feasibility["particle_waited_m"].as_f64().unwrap() > 500.0,
        "{feasibility}"
    );
    assert_eq!(feasibility["estimate_status"], "converged", "{feasibility}");
}
