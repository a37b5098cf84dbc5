//! The files of `simulate`, `compare`, `sideslip` and `montecarlo`: valid
//! PNG / SVG of the documented size, CSV columns as documented, and the
//! Monte Carlo study's determinism and its convergence where the theory
//! guarantees it (kinematic vessel and Otter hull).

use std::path::Path;

use adaptive_los_core::LawKind;
use adaptive_los_offline::{Scenario, SummaryBuilder};
use adaptive_los_report::plot::{self, FigureRecorder, COMPARISON_SIZE, FIGURE_SIZE, MAP_SIZE};
use adaptive_los_report::tables::{COMPARISON_HEADER, RUNS_HEADER};
use adaptive_los_report::{write_comparison, write_mc_runs, write_mc_summary, TRAJECTORY_HEADER};
use adaptive_los_studies::compare;
use adaptive_los_studies::montecarlo::{self, McConfig, McRanges};

/// Decodes a PNG completely and checks its size; returns the pixels.
fn assert_png(path: &Path, size: (u32, u32)) -> image::RgbImage {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{}: PNG signature",
        path.display()
    );
    let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    assert_eq!(img.dimensions(), size, "{}", path.display());
    // A real drawing: mostly white paper, plenty of ink.
    let ink = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    let total = (size.0 * size.1) as usize;
    assert!(
        ink > total / 100 && ink < total / 2,
        "{}: {ink} of {total} pixels inked",
        path.display()
    );
    img
}

/// Parses an SVG as XML and checks the root element and its size; returns
/// every text it shows.
fn assert_svg(path: &Path, size: (u32, u32)) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let doc =
        roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(root.attribute("width"), Some(size.0.to_string().as_str()));
    assert_eq!(root.attribute("height"), Some(size.1.to_string().as_str()));
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text().map(|t| t.trim().to_string()))
        .collect()
}

/// (header, rows split on commas).
fn read_csv(path: &Path) -> (String, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

#[test]
fn figure_page_is_a_valid_png_and_svg_with_every_panel() {
    let dir = tempfile::tempdir().unwrap();
    let mut scenario = Scenario::section_vi();
    scenario.dt_s = 0.05;
    let mut rec = FigureRecorder::new(&scenario);
    let mut summary = SummaryBuilder::new(&scenario);
    adaptive_los_offline::run_with(&scenario, |s| {
        rec.push(s);
        summary.push(s);
    })
    .unwrap();
    let data = rec.finish();
    assert!(data.t.len() <= plot::FIGURE_POINTS + 2 && data.t.len() > 1000);
    assert_eq!(*data.t.last().unwrap(), 250.0);
    // The true values are the known current in the path frame.
    let gamma_p = scenario.path().unwrap().gamma_p_rad(0);
    let (tx, ty) = scenario.current.in_path_frame(gamma_p);
    assert!(data.theta_x.iter().all(|&v| v == tx) && data.theta_y.iter().all(|&v| v == ty));
    assert!((data.theta_y_hat.last().unwrap() - ty).abs() < 1e-3);
    let notes = plot::figure_notes(&scenario, &summary.finish().unwrap());
    let (png, svg) = (dir.path().join("f.png"), dir.path().join("f.svg"));
    let drawing = plot::write_figures(&png, &svg, &data, "test page", &notes).unwrap();
    assert!(drawing.shows_everything(), "{:?}", drawing.clipped);
    assert_png(&png, FIGURE_SIZE);
    let texts = assert_svg(&svg, FIGURE_SIZE);
    for want in [
        "Along-track error",
        "Along-path current θx",
        "Cross-track error",
        "Cross-path current θy",
        "Surge speed",
        "Heading",
        "Current speed",
        "Current direction",
        "Sideslip",
        "αx = -θx est.",
        "αy (eq. 26)",
        "θy est. / Ur",
        "North-East trajectory (East right, North up)",
        "test page",
    ] {
        assert!(
            texts.iter().any(|t| t == want),
            "no panel `{want}` in {texts:?}"
        );
    }
}

#[test]
fn figure_page_of_a_law_without_estimates_still_draws() {
    let dir = tempfile::tempdir().unwrap();
    let mut scenario = Scenario::section_vi().with_law(LawKind::Alos);
    scenario.dt_s = 0.1;
    scenario.duration_s = 60.0;
    let mut rec = FigureRecorder::new(&scenario);
    adaptive_los_offline::run_with(&scenario, |s| rec.push(s)).unwrap();
    let data = rec.finish();
    assert!(data.uc_hat.iter().all(|v| v.is_nan()));
    assert!(data.beta_hat_deg.iter().all(|v| v.is_finite()));
    let (png, svg) = (dir.path().join("a.png"), dir.path().join("a.svg"));
    let drawing = plot::write_figures(&png, &svg, &data, "ALOS", &[]).unwrap();
    assert!(drawing.shows_everything(), "{:?}", drawing.clipped);
    assert_png(&png, FIGURE_SIZE);
    assert_svg(&svg, FIGURE_SIZE);
}

#[test]
fn comparison_files_have_the_documented_columns() {
    let dir = tempfile::tempdir().unwrap();
    let mut scenario = Scenario::section_vi();
    scenario.dt_s = 0.05;
    let runs = compare::compare(&scenario).unwrap();
    let stats: Vec<_> = runs.iter().map(|r| r.stats).collect();
    let csv = dir.path().join("comparison.csv");
    write_comparison(&csv, &stats).unwrap();
    let (header, rows) = read_csv(&csv);
    assert_eq!(header, COMPARISON_HEADER);
    assert_eq!(
        header,
        "law,final_xe,final_ye,rms_ye,time_ye_0p1m,current_speed_error"
    );
    let laws: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(laws, ["adaptive", "los", "ilos", "alos"]);
    for row in &rows {
        assert_eq!(row.len(), 6, "{row:?}");
        for cell in &row[1..4] {
            cell.parse::<f64>().unwrap();
        }
        // Only the paper's law has a current estimate; LOS never settles.
        assert_eq!(row[5].is_empty(), row[0] != "adaptive", "{row:?}");
        assert_eq!(row[4].is_empty(), row[0] == "los", "{row:?}");
    }
    let png = dir.path().join("comparison.png");
    let drawing = plot::write_comparison_png(&png, &runs, &scenario, "comparison").unwrap();
    assert!(drawing.shows_everything(), "{:?}", drawing.clipped);
    assert_png(&png, COMPARISON_SIZE);
}

fn small_study(runs: usize, seed: u64) -> McConfig {
    let mut base = Scenario::section_vi();
    base.dt_s = 0.05;
    montecarlo::default_surge_limits(&mut base);
    McConfig {
        runs,
        seed,
        base,
        ranges: McRanges {
            // Where the theory holds with the default design constants:
            // |theta_y| <= Uc <= 2 m/s < M_theta = 2.5 m/s, and
            // |theta_y| < Ut - theta_x (alpha_y unsaturated, Ur >= 3 m/s).
            min_current_fraction: 0.0,
            max_current_fraction: 0.4,
            max_offset_m: 50.0,
            max_heading_error_deg: 180.0,
            hold_s: 25.0,
        },
    }
}

/// Uc <= 0.4 Ut in any direction, start anywhere within 50 m with any
/// heading: every run converges within the 250 s, and its current estimate
/// is right.
#[test]
fn monte_carlo_converges_everywhere_the_theory_guarantees_it() {
    let cfg = small_study(16, 2024);
    let runs = montecarlo::run_all(&cfg, &|| {}).unwrap();
    assert_eq!(runs.len(), 16);
    for r in &runs {
        assert!(r.input.current_speed_m_s <= 2.0 && r.input.theta_y_m_s.abs() < 2.5);
        assert!(
            r.outcome.converged,
            "run {}: {:?} {:?}",
            r.index, r.input, r.outcome
        );
        assert!(
            r.outcome.current_velocity_error_m_s.unwrap() < 0.01,
            "{r:?}"
        );
    }
    let summary = montecarlo::summarize(&cfg, &runs);
    assert_eq!(summary.convergence_rate, 1.0);
    assert_eq!(summary.converged, 16);
    let p = summary.convergence_time_s;
    assert!(p.p50.unwrap() <= p.p90.unwrap() && p.p90.unwrap() <= p.max.unwrap());
    assert!(p.max.unwrap() <= 250.0 - 25.0);
    assert!(summary.failed_runs.is_empty());
    // A cross-path current beyond M_theta cannot be cancelled.
    let mut beyond = cfg.clone();
    beyond.runs = 1;
    let input = montecarlo::McInput {
        current_speed_m_s: 3.5,
        current_direction_deg: (adaptive_los_offline::Scenario::section_vi()
            .path()
            .unwrap()
            .gamma_p_rad(0)
            + std::f64::consts::FRAC_PI_2)
            .to_degrees(),
        direction_rel_path_deg: 90.0,
        theta_x_m_s: 0.0,
        theta_y_m_s: 3.5,
        start_north_m: 0.0,
        start_east_m: 0.0,
        start_heading_deg: 0.0,
    };
    let s = montecarlo::scenario_for(&beyond, &input);
    let mut last = None;
    adaptive_los_offline::run_with(&s, |x| last = Some(x.out)).unwrap();
    let o = last.unwrap();
    assert!(
        (o.adaptive().unwrap().observer.theta_y_hat_m_s - 2.5).abs() < 1e-9,
        "{o:?}"
    );
    assert!(o.errors.ye_m.abs() > 1.0);
}

#[test]
fn monte_carlo_is_deterministic_for_a_seed_and_writes_its_files() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = small_study(6, 99);
    cfg.base.dt_s = 0.1;
    cfg.base.duration_s = 40.0;
    cfg.ranges.max_current_fraction = 0.9;
    cfg.ranges.hold_s = 5.0;
    let write = |name: &str, cfg: &McConfig| {
        let runs = montecarlo::run_all(cfg, &|| {}).unwrap();
        let path = dir.path().join(name);
        write_mc_runs(&path, &runs).unwrap();
        (std::fs::read_to_string(&path).unwrap(), runs)
    };
    let (a, runs) = write("a.csv", &cfg);
    let (b, _) = write("b.csv", &cfg);
    assert_eq!(a, b, "same seed, same runs.csv");
    let mut other = cfg.clone();
    other.seed = 100;
    let (c, _) = write("c.csv", &other);
    assert_ne!(a, c, "another seed draws other runs");
    // The progress callback fires once per run.
    let count = std::sync::atomic::AtomicUsize::new(0);
    montecarlo::run_all(&cfg, &|| {
        count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(count.into_inner(), 6);

    let (header, rows) = read_csv(&dir.path().join("a.csv"));
    assert_eq!(header, RUNS_HEADER);
    let columns = header.split(',').count();
    assert_eq!(rows.len(), 6);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), columns, "{row:?}");
        assert_eq!(row[0], i.to_string(), "index order");
    }
    let summary = montecarlo::summarize(&cfg, &runs);
    let json_path = dir.path().join("summary.json");
    write_mc_summary(&json_path, &summary).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    for key in [
        "convergence_rate",
        "convergence_time_s",
        "worst_final_position_error_m",
        "worst_current_velocity_error_m_s",
        "failures",
    ] {
        assert!(json.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(json["runs"], 6);
    let png = dir.path().join("map.png");
    let drawing = plot::write_map_png(&png, &runs, &summary).unwrap();
    assert!(drawing.shows_everything(), "{:?}", drawing.clipped);
    assert_png(&png, MAP_SIZE);
}

/// The command line end to end: `simulate --out` writes the CSV, the summary
/// and both figure files.
#[test]
fn simulate_command_writes_trajectory_summary_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_adaptive_los"))
        .args(["simulate", "--dt", "0.05", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let (header, rows) = read_csv(&out.join("trajectory.csv"));
    assert_eq!(header, TRAJECTORY_HEADER);
    assert_eq!(rows.len(), 5001);
    assert!(rows.iter().all(|r| r.len() == header.split(',').count()));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["law"], "adaptive");
    assert_png(&out.join("figures.png"), FIGURE_SIZE);
    assert_svg(&out.join("figures.svg"), FIGURE_SIZE);

    // --law selects another law; its estimate columns stay empty.
    let out2 = dir.path().join("los");
    let ok = std::process::Command::new(env!("CARGO_BIN_EXE_adaptive_los"))
        .args([
            "simulate",
            "--law",
            "los",
            "--duration",
            "20",
            "--dt",
            "0.1",
            "--out",
        ])
        .arg(&out2)
        .status()
        .unwrap();
    assert!(ok.success());
    let (_, rows) = read_csv(&out2.join("trajectory.csv"));
    assert!(rows.iter().all(|r| r[8..14].iter().all(String::is_empty)));
}

/// Offline runs limit u_rd as the guidance node does unless told not to:
/// a route with a turn that the paper's unlimited law once drove astern
/// beyond any vessel's speed (issue 12) runs to the end with the default
/// limits. With `--no-surge-limits` it now runs to the end too: the
/// autopilot cannot make u_rd out of the turn, the particle waits for it
/// (docs/EQUATIONS.md 10.1), and u_rd stays within -2.2 and 16.1 m/s
/// instead of running away; the stderr note says so.
#[test]
fn simulate_limits_the_surge_reference_by_default() {
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &[&str], name: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_adaptive_los"))
            .args(["simulate", "--waypoints", "0,0;100,0;100,100"])
            .args(["--vessel", "autopilot", "--current-speed", "0.5"])
            .args(["--current-direction-deg", "90", "--dt", "0.05"])
            .args(extra)
            .arg("--out")
            .arg(dir.path().join(name))
            .output()
            .unwrap()
    };
    let limited = run(&[], "limited");
    assert!(
        limited.status.success(),
        "{}",
        String::from_utf8_lossy(&limited.stderr)
    );
    let (header, rows) = read_csv(&dir.path().join("limited").join("trajectory.csv"));
    let col = header
        .split(',')
        .position(|c| c == "u_rd")
        .expect("u_rd column");
    let u_rd: Vec<f64> = rows.iter().map(|r| r[col].parse().unwrap()).collect();
    assert!(u_rd.iter().all(|u| (0.0..=20.0).contains(u)));
    let unlimited = run(&["--no-surge-limits"], "unlimited");
    let stderr = String::from_utf8_lossy(&unlimited.stderr);
    assert!(unlimited.status.success(), "{stderr}");
    assert!(stderr.contains("the particle waited"), "{stderr}");
    let (_, rows) = read_csv(&dir.path().join("unlimited").join("trajectory.csv"));
    let u_rd: Vec<f64> = rows.iter().map(|r| r[col].parse().unwrap()).collect();
    assert!(
        u_rd.iter().all(|u| (-5.0..=20.0).contains(u)),
        "{:?}",
        u_rd.iter()
            .copied()
            .fold((f64::MAX, f64::MIN), |(a, b), u| (a.min(u), b.max(u)))
    );
}

/// Monte Carlo with the Otter hull in the loop: with Uc <= 0.4 Ut (below
/// M_theta = 1 m/s, so the theory holds on every leg), any start within
/// 30 m and any heading, every run converges with a right current.
#[test]
fn monte_carlo_on_the_otter_hull_converges_where_the_theory_holds() {
    let mut base = Scenario::from_yaml(adaptive_los_offline::OTTER_SCENARIO_YAML).unwrap();
    montecarlo::default_surge_limits(&mut base);
    let cfg = McConfig {
        runs: 8,
        seed: 12,
        base,
        ranges: McRanges {
            min_current_fraction: 0.0,
            max_current_fraction: 0.4,
            max_offset_m: 30.0,
            max_heading_error_deg: 180.0,
            hold_s: 25.0,
        },
    };
    let runs = montecarlo::run_all(&cfg, &|| {}).unwrap();
    for r in &runs {
        assert!(
            r.outcome.converged,
            "run {}: {:?} {:?}",
            r.index, r.input, r.outcome
        );
        assert!(
            r.outcome.current_velocity_error_m_s.unwrap() < 0.01,
            "{r:?}"
        );
    }
    assert_eq!(montecarlo::summarize(&cfg, &runs).converged, 8);
}

/// A run that does not converge says which assumption it broke: a current
/// along the path at 0.85 Ut leaves the vessel 0.75 m/s through the water,
/// `low_relative_speed`; a cross current of 3.5 m/s > M_theta is
/// `theta_y_hat_at_bound`. A hull whose top speed (2.8 m/s) is below
/// Ut = 3.5 m/s is found slow, and converges all the same: the particle
/// waits for it (docs/EQUATIONS.md 10.1).
#[test]
fn monte_carlo_says_why_a_run_did_not_converge() {
    use montecarlo::{FailureCause, McInput};
    let along = |cfg: &McConfig, fraction_of_ut: f64, rel_deg: f64| {
        let gamma = cfg.base.path().unwrap().gamma_p_rad(0).to_degrees();
        let uc = fraction_of_ut * cfg.base.law_params().virtual_speed_m_s();
        McInput {
            current_speed_m_s: uc,
            current_direction_deg: gamma + rel_deg,
            direction_rel_path_deg: rel_deg,
            theta_x_m_s: uc * rel_deg.to_radians().cos(),
            theta_y_m_s: uc * rel_deg.to_radians().sin(),
            start_north_m: cfg.base.start.north_m,
            start_east_m: cfg.base.start.east_m,
            start_heading_deg: cfg.base.start.heading_deg,
        }
    };
    // The Otter asked for more than it makes.
    let mut otter = Scenario::from_yaml(adaptive_los_offline::OTTER_SCENARIO_YAML).unwrap();
    otter.guidance.virtual_speed_m_s = 3.5;
    otter.guidance.u_rd_max_m_s = None;
    let cfg = McConfig {
        runs: 1,
        seed: 0,
        base: otter,
        ranges: small_study(1, 0).ranges,
    };
    let o = montecarlo::outcome_of(&cfg, &along(&cfg, 0.1, 180.0));
    println!("Otter at Ut 3.5 m/s: {o:?}");
    assert!(o.converged && o.hull_slow_late, "{o:?}");
    assert!(o.current_velocity_error_m_s.unwrap() < 1e-3, "{o:?}");
    // The paper's vessel with a strong following current, 100 s.
    let mut cfg = small_study(1, 0);
    cfg.base.duration_s = 100.0;
    let o = montecarlo::outcome_of(&cfg, &along(&cfg, 0.85, 10.0));
    println!("following current 0.85 Ut: {o:?}");
    assert!(!o.converged && o.low_relative_speed, "{o:?}");
    assert_eq!(o.failure(), Some(FailureCause::LowRelativeSpeed));
    // Across the path, beyond M_theta = 2.5 m/s.
    let o = montecarlo::outcome_of(&cfg, &along(&cfg, 0.7, 90.0));
    assert_eq!(o.failure(), Some(FailureCause::ThetaYHatAtBound), "{o:?}");
}

/// `simulate` with a hull adds hull.png; `sideslip` writes its table and
/// figure, paper first.
#[test]
fn hull_and_sideslip_commands_write_their_files() {
    let dir = tempfile::tempdir().unwrap();
    let exe = env!("CARGO_BIN_EXE_adaptive_los");
    let out = dir.path().join("otter");
    let ok = std::process::Command::new(exe)
        .args([
            "simulate",
            "--vessel",
            "otter",
            "--duration",
            "30",
            "--dt",
            "0.05",
        ])
        .args(["--waypoints", "0,0;60,0;60,60", "--virtual-speed", "1.5"])
        .args(["--lookahead", "8", "--current-speed", "0.3", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert_png(&out.join("hull.png"), adaptive_los_report::plot::HULL_SIZE);
    let out = dir.path().join("sideslip");
    let ok = std::process::Command::new(exe)
        .args(["sideslip", "--duration", "60", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(String::from_utf8_lossy(&ok.stdout).contains("| beta_r dropped |"));
    let (header, rows) = read_csv(&out.join("sideslip.csv"));
    assert_eq!(header, adaptive_los_report::tables::SIDESLIP_HEADER);
    assert_eq!(rows.len(), 2);
    assert_eq!(
        (rows[0][0].as_str(), rows[1][0].as_str()),
        ("paper", "without_beta_r")
    );
    assert_png(&out.join("sideslip.png"), COMPARISON_SIZE);
}
