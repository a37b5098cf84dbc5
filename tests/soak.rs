//! Soak test, not part of the default run: one hour of simulated time of
//! the Section VI closed loop over DDS at high time scale with the sim's
//! faults on, then checks on memory (VmRSS growth of both nodes) and on the
//! outputs (all finite, converged, drops counted).
//!
//!     ./tests/soak.sh
//!
//! (builds in release, enters a private network namespace and runs
//! `cargo test --release --test soak -- --ignored --nocapture`).
//! `SOAK_SIM_S` (default 3600) and `SOAK_TIME_SCALE` (default 100) change
//! the run.

mod common;

use std::time::{Duration, Instant};

use common::*;

fn env_f64(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
#[ignore = "one hour of simulated time; run with ./tests/soak.sh"]
fn soak_one_hour_of_simulated_time_with_faults() {
    if !inside_private_net() {
        return;
    }
    let sim_s = env_f64("SOAK_SIM_S", 3600.0);
    let scale = env_f64("SOAK_TIME_SCALE", 100.0);
    let domain = 71;
    runtime().block_on(async {
        let mon = Monitor::new(domain);
        let mut guidance = NodeProc::spawn(
            "guidance_node",
            guidance_exe(),
            &[
                "--ros-args",
                "--params-file",
                paper_params(),
                "-p",
                "use_sim_time:=true",
            ],
            domain,
        );
        guidance.wait_for_line(UP, Duration::from_secs(20)).await;
        let scale_arg = format!("time_scale:={scale:?}");
        let faults = [
            "drop_probability:=0.1",
            "latency_s:=0.02",
            "jitter_s:=0.05",
            "nan_burst_period_s:=120.0",
            "nan_burst_length:=10",
            "heading_step_rad:=0.5",
            "heading_step_at_s:=1800.0",
            "heading_step_duration_s:=5.0",
        ];
        let mut args = vec!["--ros-args", "-p", scale_arg.as_str()];
        for f in &faults {
            args.extend(["-p", f]);
        }
        let mut sim = NodeProc::spawn("vessel_sim_node", sim_exe(), &args, domain);
        sim.wait_for_line(UP, Duration::from_secs(20)).await;

        // Memory every 2 s of wall time: (sim time, guidance kB, sim kB).
        let started = Instant::now();
        let mut rss: Vec<(f64, u64, u64)> = Vec::new();
        let budget = Duration::from_secs_f64(sim_s / scale * 4.0 + 60.0);
        loop {
            let t = mon.obs().sim_time();
            if let (Some(g), Some(s)) = (guidance.rss_kb(), sim.rss_kb()) {
                rss.push((t, g, s));
            }
            if t >= sim_s {
                break;
            }
            assert!(
                started.elapsed() < budget,
                "too slow: sim time {t:.0} s after {:?}",
                started.elapsed()
            );
            tokio::time::sleep(Duration::from_secs(2)).await;
        }
        let wall = started.elapsed();
        let threads = (guidance.threads(), sim.threads());
        mon.wait_for("a last report", Duration::from_secs(3), |o| !o.diagnostics.is_empty())
            .await;
        sim.stop();
        guidance.stop();

        let o = mon.obs();
        let (speed, dir, xe, ye) = o.finals();
        let d = o.last_diag().unwrap().clone();
        let warn_lines = o.rosout.iter().filter(|(l, _, _)| *l >= 30).count();
        // RustDDS's caches fill over the first ~25 minutes of simulated time
        // at x100 (the fill depends on the message rate in wall time), then
        // stay: measure the growth over the second half of the run.
        let half = rss
            .iter()
            .find(|r| r.0 >= 0.5 * sim_s)
            .copied()
            .unwrap_or(rss[0]);
        let last = *rss.last().unwrap();
        let peak = rss
            .iter()
            .fold((0, 0), |(g, s), r| (g.max(r.1), s.max(r.2)));
        println!("soak: {sim_s:.0} s simulated at x{scale} in {wall:.1?} wall; threads at the end {threads:?}");
        println!(
            "  VmRSS guidance: start {} kB, at half time {} kB, end {} kB, peak {} kB",
            rss[0].1, half.1, last.1, peak.0
        );
        println!(
            "  VmRSS sim:      start {} kB, at half time {} kB, end {} kB, peak {} kB",
            rss[0].2, half.2, last.2, peak.1
        );
        println!(
            "  {} positions seen, {} steps answered; Uc_hat = {speed:.4} m/s, beta_c_hat = {:.3} deg, xe = {xe:.4} m, ye = {ye:.4} m",
            o.positions,
            o.tracking.len(),
            dir.to_degrees()
        );
        println!(
            "  guidance dropped: non_finite {}, stamp_backwards {}, stamp_jump_ahead {}, gap_resumes {}, restarts {}; {warn_lines} warning lines on /rosout; non-finite outputs seen: {}",
            d.get("dropped_non_finite"),
            d.get("dropped_stamp_backwards"),
            d.get("dropped_stamp_jump_ahead"),
            d.get("gap_resumes"),
            d.get("source_restarts"),
            o.non_finite.len()
        );
        for r in rss.iter().step_by((rss.len() / 12).max(1)) {
            println!("    t = {:7.0} s  guidance {:6} kB  sim {:6} kB", r.0, r.1, r.2);
        }

        assert!(o.non_finite.is_empty(), "{:?}", &o.non_finite[..o.non_finite.len().min(5)]);
        assert!((speed - 1.0).abs() < 0.05, "Uc_hat = {speed}");
        assert!(angle_diff_deg(dir.to_degrees(), -40.0).abs() < 3.0);
        assert!(xe.abs() < 0.3 && ye.abs() < 0.3, "xe = {xe}, ye = {ye}");
        // Every burst's NaN messages were dropped and counted, nothing else.
        let bursts = (sim_s / 120.0).floor();
        assert!(d.num("dropped_non_finite") >= 0.5 * bursts * 10.0 * 3.0);
        // Order is kept (the sim's delay line, DDS per writer), and the sim
        // never restarted.
        assert_eq!(d.get("dropped_stamp_backwards"), "0");
        assert_eq!(d.get("source_restarts"), "0");
        // At x100 on a loaded machine the node clock (/clock) can lag the
        // stamps by seconds of simulated time while keep-last queues drop
        // positions: a few positions are then held for stamp glitches
        // until the clock catches up, and resume as a gap. Rare.
        let steps = o.tracking.len() as f64;
        assert!(d.num("dropped_stamp_jump_ahead") < 1e-3 * steps);
        assert!(d.num("gap_resumes") < 1e-4 * steps + 1.0);
        // Steady memory: over the second half, growth below 4 MB per node.
        for (who, a, b, p) in [
            ("guidance", half.1, last.1, peak.0),
            ("sim", half.2, last.2, peak.1),
        ] {
            assert!(b <= a + 4 * 1024, "{who}: VmRSS grew from {a} kB to {b} kB");
            assert!(p < 64 * 1024, "{who}: VmRSS peaked at {p} kB");
        }
    });
}
