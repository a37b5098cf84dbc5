//! The console as `--log-level` sets it, as rcl reads it: a global level,
//! and `<namespace>.<node>:=LEVEL` for the node's own logger. Only inside
//! the private network namespace (the nodes run).

mod common;

use std::time::Duration;

use common::{guidance_exe, inside_private_net, paper_params, serial, NodeProc};

/// The node's output over `seconds` of running with `ros_args`.
fn output_of(ros_args: &[&str], domain: u16, seconds: f64) -> String {
    let mut args = vec!["--ros-args", "--params-file", paper_params()];
    args.extend_from_slice(ros_args);
    let mut g = NodeProc::spawn("guidance_node", guidance_exe(), &args, domain);
    std::thread::sleep(Duration::from_secs_f64(seconds));
    g.stop();
    g.output()
}

fn lines_at<'a>(out: &'a str, level: &str) -> Vec<&'a str> {
    out.lines()
        .filter(|l| l.contains(&format!(" {level} ")))
        .collect()
}

#[test]
fn log_level_is_honoured_globally_and_per_logger() {
    if !inside_private_net() {
        return;
    }
    let _one = serial();
    // Default: INFO, and no warning on a normal start.
    let out = output_of(&[], 81, 2.5);
    assert!(out.contains(" up: "), "{out}");
    assert!(lines_at(&out, "DEBUG").is_empty(), "{out}");
    assert!(lines_at(&out, "WARN").is_empty(), "{out}");
    // `--log-level warn`: the INFO lines are gone.
    let out = output_of(&["--log-level", "warn"], 82, 2.5);
    assert!(lines_at(&out, "INFO").is_empty(), "{out}");
    // The node's own logger at DEBUG: its configuration is printed, and
    // the middleware stays quiet (it is another logger).
    let out = output_of(&["--log-level", "vessel.los_guidance:=debug"], 83, 2.5);
    let debug = lines_at(&out, "DEBUG");
    assert!(
        debug.iter().any(
            |l| l.contains("adaptive_los") && l.contains("/vessel/los_guidance: configuration")
        ),
        "{out}"
    );
    assert!(debug.iter().all(|l| !l.contains(" rustdds")), "{out}");
    // Under another namespace the logger name follows it.
    let out = output_of(
        &[
            "-r",
            "__ns:=/boat7",
            "--log-level",
            "boat7.los_guidance:=debug",
        ],
        84,
        2.5,
    );
    assert!(out.contains("/boat7/los_guidance: configuration"), "{out}");
}
