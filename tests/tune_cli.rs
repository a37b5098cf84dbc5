//! `adaptive_los tune` as a user runs it: on the built-in Otter it writes
//! a parameter file the node reads, the check's figure and its summary;
//! on the Viknes 830 the check finds a longer lookahead; where nothing
//! passes it says so (exit 1, files kept for inspection); a current the
//! hull cannot outrun is refused.

use std::path::Path;
use std::process::{Command, Output};

use adaptive_los_logic::guidance::GuidanceConfig;
use adaptive_los_params::ParamTable;
use adaptive_los_ros::RosArgs;

fn tune(args: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_adaptive_los"))
        .arg("tune")
        .args(args)
        .arg("--out")
        .arg(out)
        .env("RUST_BACKTRACE", "0")
        .output()
        .unwrap()
}

/// stdout of a run that must exit 0 (else both streams in the failure).
fn succeeded(o: &Output) -> String {
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    stdout
}

fn png_size(path: &Path) -> (u32, u32) {
    let img = image::open(path).unwrap();
    (img.width(), img.height())
}

#[test]
fn the_otters_proposal_is_a_params_file_the_node_reads_and_the_check_passes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("otter");
    let o = tune(&["--max-current", "0.5", "--runs", "8"], &out);
    let stdout = succeeded(&o);
    assert!(
        stdout.contains("8 runs (seed 1): 100.0 % converged"),
        "{stdout}"
    );
    let yaml = out.join("guidance_node.yaml");
    let args = RosArgs::parse(
        ["x", "--ros-args", "--params-file", yaml.to_str().unwrap()],
        "los_guidance",
        "/vessel",
    )
    .unwrap();
    let mut c = GuidanceConfig::default();
    for (name, value) in args.effective_params() {
        if name != "use_sim_time" {
            c.assign(&name, &value).unwrap();
        }
    }
    c.validate().unwrap();
    assert!(!c.has_path());
    assert_eq!(
        (
            c.law.lookahead_m,
            c.law.virtual_speed_m_s,
            c.law.u_rd_max_m_s
        ),
        (8.0, 1.5, Some(2.8))
    );
    let text = std::fs::read_to_string(&yaml).unwrap();
    assert!(text.contains("# Checked on that hull by a Monte Carlo of 8 runs"));
    assert!(!text.contains("THE CHECK FAILED"));
    assert_eq!(
        png_size(&out.join("tune.png")),
        adaptive_los_report::plot::MAP_SIZE
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("verification.json")).unwrap())
            .unwrap();
    assert_eq!(summary["convergence_rate"], 1.0);
    assert!(out.join("scenario.yaml").is_file());
}

/// The Viknes 830: the rules' 33 m lookahead fails the check, and the
/// search finds the one that holds (250 m, 30 lengths).
#[test]
fn the_check_searches_a_longer_lookahead_for_the_viknes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("viknes");
    let hull = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/msg_config/vessels/viknes830.yaml"
    );
    let o = tune(
        &["--vessel-file", hull, "--max-current", "1.0", "--runs", "8"],
        &out,
    );
    let stdout = succeeded(&o);
    assert!(
        stdout.contains("the check failed with 33 m: 0 %, 50 m: 0 %"),
        "{stdout}"
    );
    assert!(stdout.contains("(the check's search): 250"), "{stdout}");
    assert!(
        stdout.contains("8 runs (seed 1): 100.0 % converged"),
        "{stdout}"
    );
}

/// A hull no lookahead saves (the Viknes with a 40 N rudder): exit 1, the
/// files written and marked.
#[test]
fn a_hull_the_check_fails_on_exits_1_with_the_files_for_inspection() {
    let dir = tempfile::tempdir().unwrap();
    let viknes = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/msg_config/vessels/viknes830.yaml"
    ))
    .unwrap();
    let weak = viknes
        .replace("max_forward_n: 645.0", "max_forward_n: 40.0")
        .replace("max_astern_n: 645.0", "max_astern_n: 40.0");
    assert_ne!(weak, viknes);
    let hull = dir.path().join("weak_rudder.yaml");
    std::fs::write(&hull, weak).unwrap();
    let out = dir.path().join("weak");
    let o = tune(
        &[
            "--vessel-file",
            hull.to_str().unwrap(),
            "--max-current",
            "1.0",
            "--runs",
            "4",
        ],
        &out,
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("the check failed: 25.0 % of 4 runs converged"),
        "{stderr}"
    );
    let text = std::fs::read_to_string(out.join("guidance_node.yaml")).unwrap();
    assert!(text.contains("THE CHECK FAILED"), "{text}");
}

#[test]
fn a_current_the_hull_cannot_outrun_is_refused_with_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let o = tune(&["--max-current", "1.5"], &dir.path().join("x"));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        stderr.contains("a 1.5 m/s current is too strong for a hull that makes 2.80 m/s")
            && stderr.contains("= 1.12 m/s"),
        "{stderr}"
    );
    let bad = tune(
        &["--max-current", "0.5", "--vessel-file", "/nonexistent.yaml"],
        &dir.path().join("y"),
    );
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--vessel-file /nonexistent.yaml"));
}
