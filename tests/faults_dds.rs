//! The nodes over real DDS under faults: the closed loop with dropped and
//! jittered sensor messages, every bad-input case with its documented
//! diagnostics and `/rosout` warnings, stale inputs and gaps, a rejected
//! `nav_msgs/Path`, restarts of either node, and clean shutdown on SIGINT
//! and SIGTERM. A monitor participant checks that no output topic ever
//! carries a non-finite number.
//!
//! Only inside the private network namespace that `tests/run_all.sh`
//! creates; one test at a time.

mod common;

use std::time::{Duration, Instant};

use common::*;
use serde::{Deserialize, Serialize};

const S: Duration = Duration::from_secs(1);
const GAMMA_P_RAD: f64 = 1.2793395323170296; // atan2(200, 60)

/// The path's unit tangent times `s` metres.
fn on_path(s: f64) -> (f64, f64) {
    (s * GAMMA_P_RAD.cos(), s * GAMMA_P_RAD.sin())
}

/// Drives a guidance node (wall clock, no sim time) with a vessel sailing
/// exactly along the path at 5 m/s in still water, 20 Hz, stamps on a clock
/// that starts at 1000 s.
struct Feed {
    start: Instant,
    last_stamp: f64,
}

impl Feed {
    fn new() -> Self {
        Self {
            start: Instant::now(),
            last_stamp: 0.0,
        }
    }

    fn stamp(&self) -> f64 {
        1000.0 + self.start.elapsed().as_secs_f64()
    }

    /// Good sample sets for `secs` of wall time.
    async fn good(&mut self, mon: &Monitor, secs: f64) {
        let until = Instant::now() + Duration::from_secs_f64(secs);
        while Instant::now() < until {
            let t = self.stamp();
            let (n, e) = on_path(5.0 * (t - 1000.0));
            mon.send(t, n, e, GAMMA_P_RAD, 5.0, 0.0);
            self.last_stamp = t;
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }

    /// Only heading and velocity (no position) for `secs`.
    async fn without_position(&mut self, mon: &Monitor, secs: f64) {
        let until = Instant::now() + Duration::from_secs_f64(secs);
        while Instant::now() < until {
            mon.send_heading(GAMMA_P_RAD);
            mon.send_velocity(self.stamp(), 5.0, 0.0);
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }

    /// Only positions for `secs`.
    async fn only_position(&mut self, mon: &Monitor, secs: f64) {
        let until = Instant::now() + Duration::from_secs_f64(secs);
        while Instant::now() < until {
            let t = self.stamp();
            let (n, e) = on_path(5.0 * (t - 1000.0));
            mon.send_position(t, n, e);
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }
}

async fn start_guidance(domain: u16, args: &[&str]) -> NodeProc {
    let mut a = vec!["--ros-args", "--params-file", paper_params()];
    a.extend_from_slice(args);
    let mut g = NodeProc::spawn("guidance_node", guidance_exe(), &a, domain);
    g.wait_for_line(UP, 20 * S).await;
    g
}

async fn start_sim(domain: u16, args: &[&str]) -> NodeProc {
    let mut a = vec!["--ros-args"];
    a.extend_from_slice(args);
    let mut s = NodeProc::spawn("vessel_sim_node", sim_exe(), &a, domain);
    s.wait_for_line(UP, 20 * S).await;
    s
}

/// Sends three copies (best-effort transport: one may be lost).
async fn thrice(f: impl Fn()) {
    for _ in 0..3 {
        f();
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

fn assert_all_finite(mon: &Monitor) {
    let o = mon.obs();
    assert!(
        o.non_finite.is_empty(),
        "non-finite outputs: {:?}",
        o.non_finite
    );
}

/// The Section VI closed loop with 20 % of the sim's sample sets dropped
/// and a uniform 0-50 ms delay (simulated time) on the rest, at 10x: at
/// t = 250 s the current estimate is within 0.05 m/s and 3 deg of the
/// truth, |xe| and |ye| below 0.3 m; nothing non-finite was published.
#[test]
fn closed_loop_converges_with_20_percent_drops_and_50_ms_jitter() {
    if !inside_private_net() {
        return;
    }
    let _one = serial();
    let domain = 61;
    runtime().block_on(async {
        let mon = Monitor::new(domain);
        let mut guidance = start_guidance(domain, &["-p", "use_sim_time:=true"]).await;
        let mut sim = start_sim(
            domain,
            &[
                "-p",
                "time_scale:=10.0",
                "-p",
                "drop_probability:=0.2",
                "-p",
                "jitter_s:=0.05",
            ],
        )
        .await;
        mon.wait_for("sim time 250 s", 150 * S, |o| o.sim_time() >= 250.0)
            .await;
        sim.stop();
        guidance.stop();
        let o = mon.obs();
        let (speed, dir, xe, ye) = o.finals();
        let answered = o.tracking.len();
        println!(
            "drops + jitter over DDS: {} positions seen, {answered} steps answered of 5001 ticks; Uc_hat = {speed:.4} m/s, beta_c_hat = {:.3} deg, xe = {xe:.4} m, ye = {ye:.4} m; last diagnostics: {:?}",
            o.positions,
            dir.to_degrees(),
            o.last_diag().map(|d| (&d.level, &d.message))
        );
        assert!((speed - 1.0).abs() < 0.05, "Uc_hat = {speed}");
        assert!(angle_diff_deg(dir.to_degrees(), -40.0).abs() < 3.0, "beta_c_hat = {}", dir.to_degrees());
        assert!(xe.abs() < 0.3 && ye.abs() < 0.3, "xe = {xe}, ye = {ye}");
        // 20 % dropped at the source (best effort may lose a few more).
        assert!((3500..=4300).contains(&answered), "{answered}");
        // The loop stamps never went backwards: order kept under jitter.
        assert!(o.tracking.windows(2).all(|w| w[1].0 > w[0].0));
        drop(o);
        assert_all_finite(&mon);
    });
}

/// Every bad-input case over DDS: dropped, counted per reason in the
/// diagnostics, WARN while drops happen, a rate-limited warning on
/// `/rosout`, and no non-finite number on any output topic.
#[test]
fn bad_inputs_are_dropped_with_diagnostics_and_rate_limited_rosout_warnings() {
    if !inside_private_net() {
        return;
    }
    let _one = serial();
    let domain = 62;
    runtime().block_on(async {
        let mon = Monitor::new(domain);
        let mut guidance = start_guidance(domain, &[]).await;
        mon.wait_inputs_matched(20 * S).await;
        let mut feed = Feed::new();
        feed.good(&mon, 3.0).await;
        mon.wait_for("tracking, no drops", 5 * S, |o| {
            o.last_diag()
                .is_some_and(|d| d.level == 0 && d.get("rejected_messages") == "0")
        })
        .await;

        // (reason key, rosout needle, what to send)
        type Send = Box<dyn Fn(&Monitor, f64)>;
        let cases: Vec<(&str, &str, Send)> = vec![
            (
                "non_finite",
                "dropped position message (non_finite)",
                Box::new(|m, t| {
                    m.send_heading(GAMMA_P_RAD);
                    m.send_velocity(t, 5.0, 0.0);
                    m.send_position(t, f64::NAN, 3.0);
                }),
            ),
            (
                "non_finite",
                "dropped heading message (non_finite)",
                Box::new(|m, _| m.send_heading(f64::INFINITY)),
            ),
            (
                "non_finite",
                "dropped relative_velocity message (non_finite)",
                Box::new(|m, t| m.send_velocity(t, f64::NAN, 0.0)),
            ),
            (
                "position_out_of_range",
                "dropped position message (position_out_of_range)",
                Box::new(|m, t| m.send_position(t, 3e6, 0.0)),
            ),
            (
                "speed_out_of_range",
                "dropped relative_velocity message (speed_out_of_range)",
                Box::new(|m, t| m.send_velocity(t, 45.0, 0.0)),
            ),
            (
                "stamp_backwards",
                "dropped position message (stamp_backwards)",
                Box::new(|m, t| {
                    let (n, e) = on_path(5.0 * (t - 1000.0));
                    m.send_position(t - 0.5, n, e);
                }),
            ),
            (
                "stamp_jump_ahead",
                "dropped position message (stamp_jump_ahead)",
                Box::new(|m, t| {
                    let (n, e) = on_path(5.0 * (t - 1000.0));
                    m.send_position(t + 100.0, n, e);
                }),
            ),
        ];
        for (key, needle, send) in &cases {
            let t = feed.last_stamp;
            thrice(|| send(&mon, t)).await;
            feed.good(&mon, 0.3).await;
            let k = format!("dropped_{key}");
            mon.wait_for(&format!("WARN with {k}"), 4 * S, |o| {
                o.last_diag().is_some_and(|d| {
                    d.level == 1 && d.message.contains("dropped") && d.num(&k) >= 1.0
                })
            })
            .await;
            mon.wait_for(&format!("/rosout {needle}"), 3 * S, |o| {
                !o.rosout_with(needle).is_empty()
            })
            .await;
        }
        // The WARN goes once nothing is dropped for a report period.
        feed.good(&mon, 2.5).await;
        mon.wait_for("OK again", 3 * S, |o| {
            o.last_diag()
                .is_some_and(|d| d.level == 0 && d.get("dropped_since_last_report") == "0")
        })
        .await;

        // A burst: 100 NaN headings in about a second give at most one
        // line on /rosout (the last heading line was less than 5 s ago:
        // none), then one "N more suppressed" summary.
        let needle = "dropped heading message (non_finite)";
        let summary = "more heading messages (non_finite)";
        let before = mon.obs().rosout_with(needle).len();
        let summaries_before = mon.obs().rosout_with(summary).len();
        for _ in 0..100 {
            mon.send_heading(f64::NAN);
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
        feed.good(&mon, 0.5).await;
        let during = mon.obs().rosout_with(needle).len() - before;
        assert!(during <= 1, "{during} lines for one burst");
        // "dropped N more heading messages (non_finite) in the last 5 s",
        // with N the whole burst (less what best effort lost).
        let burst_summary = |o: &common::Observed| {
            o.rosout_with(summary)
                .get(summaries_before)
                .and_then(|m| m.split_whitespace().nth(1))
                .and_then(|n| n.parse::<u64>().ok())
        };
        mon.wait_for("a summary of the burst on /rosout", 8 * S, |o| {
            burst_summary(o).is_some()
        })
        .await;
        let n = burst_summary(&mon.obs()).unwrap();
        assert!((60..=100).contains(&n), "summary of {n} suppressed lines");
        let diag = mon
            .obs()
            .diagnostics
            .iter()
            .rev()
            .find(|d| d.num("dropped_non_finite") >= 50.0)
            .cloned();
        assert!(diag.is_some(), "the diagnostics count the burst");
        feed.good(&mon, 1.0).await;
        guidance.stop();
        assert_all_finite(&mon);
        let o = mon.obs();
        println!(
            "rosout warnings: {:?}",
            o.rosout
                .iter()
                .filter(|(l, _, _)| *l >= 30)
                .map(|(_, _, m)| m)
                .collect::<Vec<_>>()
        );
        assert!(!o.heading_ref.is_empty());
    });
}

/// Stale inputs over DDS: positions without heading and velocity publish
/// no references and report STALE naming them; no position at all reports
/// position stale; fresh data resumes by itself, and after a gap longer
/// than reset_after_s the observers are re-initialised (logged).
#[test]
fn stale_inputs_stop_references_and_a_long_gap_reinitialises() {
    if !inside_private_net() {
        return;
    }
    let _one = serial();
    let domain = 63;
    runtime().block_on(async {
        let mon = Monitor::new(domain);
        let mut guidance = start_guidance(domain, &[]).await;
        mon.wait_inputs_matched(20 * S).await;
        let mut feed = Feed::new();
        feed.good(&mon, 2.0).await;
        mon.wait_for("references", 3 * S, |o| o.heading_ref.len() > 10)
            .await;

        feed.only_position(&mon, 1.3).await;
        let refs = mon.obs().heading_ref.len();
        feed.only_position(&mon, 1.5).await;
        assert_eq!(
            mon.obs().heading_ref.len(),
            refs,
            "no references while stale"
        );
        mon.wait_for("STALE naming heading and relative_velocity", 3 * S, |o| {
            o.last_diag().is_some_and(|d| {
                d.level == 3
                    && d.message.contains("stale heading")
                    && d.message.contains("relative_velocity")
            })
        })
        .await;
        feed.good(&mon, 1.5).await;
        assert!(mon.obs().heading_ref.len() > refs + 10, "references resume");

        // Nothing at all for 3 s: position stale, reported without any message.
        tokio::time::sleep(3 * S).await;
        mon.wait_for("STALE naming position", 2 * S, |o| {
            o.last_diag()
                .is_some_and(|d| d.level == 3 && d.message.contains("stale position"))
        })
        .await;
        // Heading and velocity back, positions not: still STALE for position.
        feed.without_position(&mon, 2.5).await;
        mon.wait_for("STALE naming only position", 2 * S, |o| {
            o.last_diag().is_some_and(|d| {
                d.level == 3
                    && d.message.contains("stale position")
                    && !d.message.contains("heading")
            })
        })
        .await;
        // Everything back after 5.5 s without a step (> reset_after_s):
        // observers re-initialised.
        feed.good(&mon, 1.5).await;
        mon.wait_for("/rosout 'resumed after'", 3 * S, |o| {
            !o.rosout_with("resumed after").is_empty()
        })
        .await;
        mon.wait_for("diagnostics count the gap", 3 * S, |o| {
            o.diagnostics.iter().any(|d| d.get("gap_resumes") == "1")
        })
        .await;
        feed.good(&mon, 1.2).await;
        mon.wait_for("tracking again", 3 * S, |o| {
            o.last_diag().is_some_and(|d| d.level <= 1)
        })
        .await;
        guidance.stop();
        assert_all_finite(&mon);
    });
}

/// An invalid nav_msgs/Path is rejected with its reason on /rosout and the
/// old path kept (gamma_p in the diagnostics); a valid one takes over.
#[test]
fn an_invalid_path_is_rejected_and_the_old_one_kept() {
    if !inside_private_net() {
        return;
    }
    let _one = serial();
    let domain = 64;
    runtime().block_on(async {
        let mon = Monitor::new(domain);
        let mut guidance = start_guidance(domain, &[]).await;
        mon.wait_inputs_matched(20 * S).await;
        let mut feed = Feed::new();
        feed.good(&mon, 2.0).await;
        let gamma = |o: &common::Observed| o.last_diag().map_or(f64::NAN, |d| d.num("gamma_p_rad"));
        mon.wait_for("gamma_p of Section VI", 3 * S, |o| {
            (gamma(o) - GAMMA_P_RAD).abs() < 1e-5
        })
        .await;
        for (bad, reason) in [
            (vec![(0.0, 0.0), (0.0, 0.0)], "coincide"),
            (vec![(0.0, 0.0)], "at least 2 waypoints"),
            (vec![(0.0, 0.0), (f64::NAN, 10.0)], "not finite"),
            (vec![(0.0, 0.0), (5e6, 0.0)], "max_position_m"),
        ] {
            thrice(|| mon.send_path(&bad)).await;
            mon.wait_for(&format!("rejected path: {reason}"), 3 * S, |o| {
                o.rosout_with("rejected path")
                    .iter()
                    .any(|m| m.contains(reason))
            })
            .await;
        }
        feed.good(&mon, 1.5).await;
        assert!(
            (gamma(&mon.obs()) - GAMMA_P_RAD).abs() < 1e-5,
            "old path kept"
        );
        thrice(|| mon.send_path(&[(0.0, 0.0), (100.0, 0.0)])).await;
        mon.wait_for("new path logged", 3 * S, |o| {
            !o.rosout_with("new path with 2 waypoints").is_empty()
        })
        .await;
        feed.good(&mon, 1.5).await;
        mon.wait_for("gamma_p of the new path", 3 * S, |o| gamma(o).abs() < 1e-9)
            .await;
        guidance.stop();
        assert_all_finite(&mon);
    });
}

/// A sample the guidance node cannot decode (a one-byte payload under the
/// name `std_msgs/Float64` on `nav/heading`): not dropped in silence, but
/// counted in `/diagnostics` with a WARN that names the input, and the node
/// keeps steering on the next good heading.
#[test]
fn an_undecodable_input_is_counted_and_reported() {
    if !inside_private_net() {
        return;
    }
    let _one = serial();
    let domain = 66;
    runtime().block_on(async {
        let mut mon = Monitor::new(domain);
        let mut guidance = start_guidance(domain, &[]).await;
        let bogus = mon.publisher::<TruncatedFloat64>("nav/heading");
        mon.wait_inputs_matched(20 * S).await;
        let mut feed = Feed::new();
        feed.good(&mon, 2.0).await;
        thrice(|| {
            let _ = bogus.publish(TruncatedFloat64 { byte: 7 });
        })
        .await;
        mon.wait_for("receive errors in the diagnostics", 4 * S, |o| {
            o.last_diag().is_some_and(|d| {
                d.num("receive_errors_heading") >= 1.0
                    && d.level == 1
                    && d.message.contains("could not be received")
            })
        })
        .await;
        mon.wait_for("a rosout warning naming the input", 3 * S, |o| {
            !o.rosout_with("cannot receive a heading message").is_empty()
        })
        .await;
        let steps = mon.obs().last_diag().map_or(0.0, |d| d.num("steps"));
        feed.good(&mon, 1.0).await;
        mon.wait_for("still stepping", 3 * S, |o| {
            o.last_diag().is_some_and(|d| d.num("steps") > steps)
        })
        .await;
        drop(bogus);
        guidance.stop();
        assert_all_finite(&mon);
    });
}

/// One byte where a `std_msgs/Float64` has eight: its CDR does not decode.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct TruncatedFloat64 {
    byte: u8,
}

impl adaptive_los_ros::RosMessage for TruncatedFloat64 {
    const PACKAGE: &'static str = "std_msgs";
    const NAME: &'static str = "Float64";
}
impl ros2_client::Message for TruncatedFloat64 {}
/// What it really is (its type hash matters on Zenoh only).
impl adaptive_los_ros::type_description::Described for TruncatedFloat64 {
    const TYPE_NAME: &'static str = "std_msgs/msg/Float64";
    fn fields() -> Vec<adaptive_los_ros::type_description::Field> {
        adaptive_los_ros::fields![byte: adaptive_los_ros::type_description::type_id::UINT8]
    }
}

/// Restarts over DDS (Section VI at 20x): a new guidance node started
/// mid-run re-converges; a restarted sim (time back to 0) is detected
/// (/rosout, diagnostics), the observers reset, and the loop converges.
#[test]
fn restarted_guidance_reconverges_and_a_restarted_sim_is_detected() {
    if !inside_private_net() {
        return;
    }
    let _one = serial();
    let domain = 65;
    runtime().block_on(async {
        let mon = Monitor::new(domain);
        let sim_args = ["-p", "time_scale:=20.0"];
        let mut guidance = start_guidance(domain, &["-p", "use_sim_time:=true"]).await;
        let mut sim = start_sim(domain, &sim_args).await;
        mon.wait_for("sim time 60 s", 60 * S, |o| o.sim_time() >= 60.0).await;

        // Guidance restarted: all its state lost.
        guidance.stop();
        guidance = start_guidance(domain, &["-p", "use_sim_time:=true"]).await;
        let t_restart = mon.obs().sim_time();
        mon.wait_for("sim time 350 s", 60 * S, |o| o.sim_time() >= 350.0).await;
        let (speed, dir, xe, ye) = mon.obs().finals();
        println!(
            "guidance restarted at {t_restart:.1} s: at 350 s Uc_hat = {speed:.4}, beta_c_hat = {:.2} deg, xe = {xe:.4}, ye = {ye:.4}",
            dir.to_degrees()
        );
        assert!((speed - 1.0).abs() < 0.02 && angle_diff_deg(dir.to_degrees(), -40.0).abs() < 1.0);
        assert!(xe.abs() < 0.1 && ye.abs() < 0.1, "xe = {xe}, ye = {ye}");

        // Sim restarted: its time starts again at 0.
        sim.stop();
        mon.obs().tracking.clear();
        sim = start_sim(domain, &sim_args).await;
        mon.wait_for("/rosout: source restarted", 20 * S, |o| {
            !o.rosout_with("source restarted").is_empty()
        })
        .await;
        mon.wait_for("restarted sim at 250 s", 60 * S, |o| o.sim_time() >= 250.0).await;
        let (speed, dir, xe, ye) = mon.obs().finals();
        println!(
            "sim restarted: at 250 s Uc_hat = {speed:.4}, beta_c_hat = {:.2} deg, xe = {xe:.4}, ye = {ye:.4}",
            dir.to_degrees()
        );
        assert!((speed - 1.0).abs() < 0.02 && angle_diff_deg(dir.to_degrees(), -40.0).abs() < 1.0);
        assert!(xe.abs() < 0.1 && ye.abs() < 0.1);
        mon.wait_for("diagnostics count the restart", 3 * S, |o| {
            o.diagnostics.iter().any(|d| d.get("source_restarts") == "1")
        })
        .await;
        sim.stop();
        guidance.stop();
        assert_all_finite(&mon);
    });
}

/// SIGINT and SIGTERM stop either node within 1 s with exit code 0, while
/// the closed loop runs (so every task and the DDS threads are busy).
#[test]
fn both_nodes_shut_down_cleanly_within_one_second() {
    if !inside_private_net() {
        return;
    }
    let _one = serial();
    use rustix::process::Signal;
    runtime().block_on(async {
        for (domain, first_is_guidance, first_sig, second_sig) in [
            (66, true, Signal::INT, Signal::TERM),
            (67, false, Signal::INT, Signal::TERM),
            (68, true, Signal::TERM, Signal::INT),
        ] {
            let mon = Monitor::new(domain);
            let mut guidance = start_guidance(domain, &["-p", "use_sim_time:=true"]).await;
            let mut sim = start_sim(domain, &["-p", "time_scale:=10.0"]).await;
            mon.wait_for("loop running", 20 * S, |o| o.sim_time() >= 5.0)
                .await;
            let threads = (guidance.threads(), sim.threads());
            let (a, b) = if first_is_guidance {
                (&mut guidance, &mut sim)
            } else {
                (&mut sim, &mut guidance)
            };
            for (p, sig) in [(a, first_sig), (b, second_sig)] {
                let (status, took) = p.stop_with(sig);
                println!(
                    "{} {sig:?}: exit {status} after {took:?} (threads before: {threads:?})",
                    p.name
                );
                assert!(
                    status.success(),
                    "{} {sig:?}: {status}\n{}",
                    p.name,
                    p.output()
                );
                assert!(
                    took < Duration::from_secs(1),
                    "{} {sig:?} took {took:?}",
                    p.name
                );
                assert!(p.output().contains("shutting down"), "{}", p.output());
            }
        }
    });
}
