//! What a node binary does before DDS: `--help` and `--version` print and
//! exit 0, an unknown argument or a bad configuration prints one line
//! naming the problem on stderr and exits 2, all before any socket exists.
//!
//! These runs should never reach DDS, but a case that were accidentally
//! valid would start a node; so they too run only inside the private
//! network namespace (`tests/run_all.sh`), and are killed after 10 s.

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn inside_private_net() -> bool {
    if std::env::var("PRIVATE_NET_INSIDE").as_deref() == Ok("1") {
        return true;
    }
    eprintln!(
        "skipped: node binaries run only inside tests/run_all.sh's private network namespace"
    );
    false
}

/// Runs `exe args` and returns (exit code, stderr lines, stdout).
fn run(exe: &str, args: &[&str]) -> (i32, Vec<String>, String) {
    let mut child = Command::new(exe)
        .args(args)
        .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        .env("ROS_DOMAIN_ID", "77")
        .env_remove("RUST_LOG")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(10) {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr)
        .lines()
        .map(str::to_string)
        .collect();
    (
        out.status.code().unwrap_or(-1),
        stderr,
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

fn params_file(body: &str) -> tempfile::NamedTempFile {
    let mut f = tempfile::Builder::new().suffix(".yaml").tempfile().unwrap();
    f.write_all(body.as_bytes()).unwrap();
    f
}

fn expect_one_line_and_code_2(exe: &str, prog: &str, args: &[&str], needles: &[&str]) {
    let (code, stderr, stdout) = run(exe, args);
    assert_eq!(
        code, 2,
        "{prog} {args:?}: exit code {code}, stderr {stderr:?}, stdout {stdout:?}"
    );
    assert_eq!(stderr.len(), 1, "{prog} {args:?}: one line, got {stderr:?}");
    let line = &stderr[0];
    assert!(line.starts_with(&format!("{prog}: ")), "{line}");
    for n in needles {
        assert!(line.contains(n), "{prog} {args:?}: {line:?} lacks {n:?}");
    }
    assert!(!stdout.contains(" up: ") && !line.contains(" up: "));
}

#[test]
fn guidance_node_rejects_bad_configuration_with_one_line_and_exit_code_2() {
    if !inside_private_net() {
        return;
    }
    let exe = env!("CARGO_BIN_EXE_guidance_node");
    let g = |args: &[&str], needles: &[&str]| {
        let mut a = vec!["--ros-args"];
        a.extend_from_slice(args);
        expect_one_line_and_code_2(exe, "guidance_node", &a, needles);
    };
    g(&["-p", "kx:=fast"], &["kx", "double"]);
    g(&["-p", "waypoints:=[0.0,0.0,0.0,0.0]"], &["coincide"]);
    g(&["-p", "waypoints:=[0.0,0.0]"], &["at least 2 waypoints"]);
    g(&["-p", "k4:=-1.0"], &["k4", "[1e-6, 1e6]"]);
    g(&["-p", "k3:=-0.6"], &["Hurwitz"]);
    g(&["-p", "lookahead_m:=-5.0"], &["lookahead_m", "[0.1, 1e4]"]);
    g(&["-p", "input_timeout_s:=0.0"], &["input_timeout_s"]);
    g(
        &["-p", "reset_after_s:=10.0"],
        &["reset_after_s", "max_step_s"],
    );
    g(&["-p", "max_position_m:=-1.0"], &["max_position_m"]);
    g(&["-p", "law:=pid"], &["pid"]);
    g(&["-p", "use_sim_time:=1"], &["use_sim_time"]);
    g(&["-p", "pose_input:=gps"], &["pose_input", "navsatfix"]);
    g(&["-p", "pose_input:=navsatfix"], &["navsatfix", "datum"]);
    g(
        &["-p", "waypoints_geo:=[63.0, 10.0, 95.0, 10.0]"],
        &["waypoints_geo", "latitude 95"],
    );
    g(
        &["-p", "waypoints_geo:=[63.0, 10.0, 63.1]"],
        &["waypoints_geo", "pairs"],
    );
    g(&["-p", "output_frame:=ecef"], &["output_frame", "enu"]);
    g(
        &["-p", "datum_latitude_deg:=91.0"],
        &["datum_latitude_deg", "[-90, 90]"],
    );
    let f = params_file("/**:\n  ros__parameters:\n    lookahead_m: fifty\n");
    g(
        &["--params-file", f.path().to_str().unwrap()],
        &["lookahead_m", "double"],
    );
    let f = params_file("/**:\n  ros__parameters:\n    kx: [1\n");
    g(&["--params-file", f.path().to_str().unwrap()], &["YAML"]);
    let f = params_file("/**:\n  ros__parameters:\n    k3: -2.0\n");
    g(&["--params-file", f.path().to_str().unwrap()], &["Hurwitz"]);
    g(
        &["--params-file", "/nonexistent/guidance.yaml"],
        &["/nonexistent/guidance.yaml"],
    );
}

#[test]
fn vessel_sim_node_rejects_bad_configuration_with_one_line_and_exit_code_2() {
    if !inside_private_net() {
        return;
    }
    let exe = env!("CARGO_BIN_EXE_vessel_sim_node");
    let s = |args: &[&str], needles: &[&str]| {
        let mut a = vec!["--ros-args"];
        a.extend_from_slice(args);
        expect_one_line_and_code_2(exe, "vessel_sim_node", &a, needles);
    };
    s(&["-p", "rate_hz:=-1.0"], &["rate_hz"]);
    s(&["-p", "drop_probability:=1.5"], &["drop_probability"]);
    s(&["-p", "jitter_s:=fast"], &["jitter_s", "double"]);
    s(&["-p", "latency_s:=-0.1"], &["latency_s"]);
    s(&["-p", "stuck_sensor:=gps"], &["stuck_sensor", "gps"]);
    s(&["-p", "nan_burst_length:=0"], &["nan_burst_length"]);
    s(
        &["-p", "heading_step_duration_s:=0.0"],
        &["heading_step_duration_s"],
    );
    s(&["-p", "vessel_mode:=boat"], &["vessel_mode"]);
    // A hull file that is missing, not YAML of a hull, or an invalid hull.
    s(
        &[
            "-p",
            "vessel_mode:=otter",
            "-p",
            "vessel_file:=/nonexistent/hull.yaml",
        ],
        &["vessel_file", "/nonexistent/hull.yaml"],
    );
    let otter = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/msg_config/vessels/otter.yaml"
    ))
    .unwrap();
    let unknown = params_file(&format!("{otter}\nkeel_m: 1.0\n"));
    let arg = format!("vessel_file:={}", unknown.path().display());
    s(
        &["-p", "vessel_mode:=otter", "-p", &arg],
        &["vessel_file", "keel_m"],
    );
    let negative = params_file(&otter.replacen("mass_kg:", "mass_kg: -1.0 #", 1));
    let arg = format!("vessel_file:={}", negative.path().display());
    s(
        &["-p", "vessel_mode:=otter", "-p", &arg],
        &["vessel_file", "mass_kg"],
    );
    let f = params_file("/**:\n  ros__parameters:\n    time_scale: 0.0\n");
    s(
        &["--params-file", f.path().to_str().unwrap()],
        &["time_scale"],
    );
}

const GUIDANCE: &str = env!("CARGO_BIN_EXE_guidance_node");
const SIM: &str = env!("CARGO_BIN_EXE_vessel_sim_node");

/// `--help` names every ROS argument form, topic (with its type) and
/// parameter (with its default and range), prints nothing on stderr, and
/// exits 0 at once; `-h` is the same text.
#[test]
fn help_lists_ros_arguments_topics_and_parameters_and_exits_0() {
    use adaptive_los::shell::topics;
    use adaptive_los_logic::guidance::GuidanceConfig;
    use adaptive_los_logic::vessel_sim::SimConfig;
    use adaptive_los_params::ParamTable;
    if !inside_private_net() {
        return;
    }
    fn check<C: ParamTable>(exe: &str, topics: &[topics::TopicSpec]) {
        let t0 = Instant::now();
        let (code, stderr, help) = run(exe, &["--help"]);
        assert_eq!((code, stderr.len()), (0, 0), "{exe}: {stderr:?}");
        assert!(t0.elapsed() < Duration::from_secs(5));
        assert_eq!(run(exe, &["-h"]).2, help);
        for needle in [
            "Usage:",
            "--ros-args",
            "--params-file",
            "-r, --remap",
            "__ns:=",
            "--log-level",
            "ROS_DOMAIN_ID",
        ] {
            assert!(
                help.contains(needle),
                "{exe} --help lacks {needle:?}:\n{help}"
            );
        }
        for t in topics {
            let line = help
                .lines()
                .find(|l| l.contains(t.name) && l.contains(t.type_name));
            assert!(
                line.is_some(),
                "{exe} --help lacks topic {} {}",
                t.name,
                t.type_name
            );
        }
        let defaults = C::default();
        for p in C::specs() {
            let head = format!("  {} (", p.name);
            let line = help.lines().find(|l| l.starts_with(&head));
            let line = line.unwrap_or_else(|| panic!("{exe} --help lacks parameter {}", p.name));
            assert!(
                line.contains(&format!("default {}", p.get(&defaults))),
                "{line}"
            );
            if p.range != adaptive_los_params::Range::None {
                assert!(line.contains(&p.range.text()), "{line}");
            }
        }
    }
    check::<GuidanceConfig>(GUIDANCE, topics::GUIDANCE);
    check::<SimConfig>(SIM, topics::VESSEL_SIM);
    // The hidden subcommand of the main binary is the same node.
    let (code, _, help) = run(
        env!("CARGO_BIN_EXE_adaptive_los"),
        &["guidance-node", "--help"],
    );
    assert_eq!(code, 0);
    assert_eq!(help, run(GUIDANCE, &["--help"]).2);
}

#[test]
fn version_is_one_line_and_unknown_arguments_exit_2() {
    if !inside_private_net() {
        return;
    }
    let version = env!("CARGO_PKG_VERSION");
    for (exe, prog) in [(GUIDANCE, "guidance_node"), (SIM, "vessel_sim_node")] {
        for flag in ["--version", "-V"] {
            let (code, stderr, out) = run(exe, &[flag]);
            assert_eq!((code, stderr.len()), (0, 0), "{stderr:?}");
            assert_eq!(out, format!("{prog} {version}\n"));
        }
        expect_one_line_and_code_2(exe, prog, &["--verbose"], &["--verbose", "--ros-args"]);
        expect_one_line_and_code_2(exe, prog, &["boat7"], &["boat7"]);
        // A ROS argument outside --ros-args is not one.
        expect_one_line_and_code_2(exe, prog, &["-p", "kx:=1.0"], &["-p"]);
        expect_one_line_and_code_2(exe, prog, &["--ros-args", "--log-level", "loud"], &["loud"]);
    }
}

/// Sockets this process holds (its descriptors that are sockets).
fn open_sockets() -> usize {
    std::fs::read_dir("/proc/self/fd")
        .unwrap()
        .filter_map(|e| std::fs::read_link(e.ok()?.path()).ok())
        .filter(|l| l.to_string_lossy().starts_with("socket:"))
        .count()
}

/// In this process, so a DDS participant could not hide in a child: the
/// node mains return from `--help` and `--version` having opened no
/// socket.
#[test]
fn help_and_version_open_no_socket() {
    use adaptive_los::shell::{guidance_main, sim_main};
    if !inside_private_net() {
        return;
    }
    let before = open_sockets();
    for flag in ["--version", "--help"] {
        guidance_main(["guidance_node".to_string(), flag.to_string()]).unwrap();
        sim_main(["vessel_sim_node".to_string(), flag.to_string()]).unwrap();
    }
    assert_eq!(open_sockets(), before);
}
