//! The main job: the paper's Section VI closed loop over real DDS, with the
//! sim node and the guidance node as separate processes in localhost-only
//! discovery, watched by a third participant that prints progress and the
//! final estimates against the paper's values. With [`DemoVessel::Otter`]:
//! the Otter route instead (`msg_config/scenarios/otter.yaml`, the 3-DOF
//! hull in the sim node, `msg_config/guidance_otter.yaml` in the guidance
//! node), its estimates against the true current.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use futures::StreamExt;

use adaptive_los_core::angle::wrap_to_pi;

use super::NodeError;
use adaptive_los_offline::{Scenario, OTTER_SCENARIO_YAML};
use adaptive_los_ros::msg::{time_to_secs, Float64, Vector3Stamped};
use adaptive_los_ros::{qos, NodeBuilder, RosArgs};

/// What the demo measured at the end.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DemoResult {
    /// Simulated time of the last sample, s.
    pub t_s: f64,
    /// Last surge reference u_rd, m/s.
    pub u_rd_m_s: f64,
    /// Last heading reported by the vessel, rad.
    pub psi_rad: f64,
    /// Last along/cross-track errors, m.
    pub xe_m: f64,
    /// Last cross-track error, m.
    pub ye_m: f64,
    /// Last current speed estimate, m/s.
    pub current_speed_m_s: f64,
    /// Last current direction estimate, rad.
    pub current_direction_rad: f64,
}

/// The guidance node's parameters for the Otter (the Otter scenario's law).
pub const GUIDANCE_OTTER_YAML: &str = include_str!("../../msg_config/guidance_otter.yaml");

/// The paper's Section VI for the guidance node (its path; a bare node
/// has none).
pub const GUIDANCE_PAPER_YAML: &str = include_str!("../../msg_config/guidance_node.yaml");

/// Which closed loop the demo runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum DemoVessel {
    /// Section VI: the paper's path and current, the autopilot vessel.
    #[default]
    Autopilot,
    /// The Otter route (msg_config/scenarios/otter.yaml) with the 3-DOF
    /// Otter hull and the Otter gains.
    Otter,
}

impl DemoVessel {
    /// Simulated seconds the demo runs unless told otherwise.
    pub fn default_duration_s(self) -> f64 {
        match self {
            DemoVessel::Autopilot => 250.0,
            DemoVessel::Otter => 300.0,
        }
    }
}

/// Options of `adaptive_los demo`.
#[derive(Debug, Clone)]
pub struct DemoOptions {
    /// The executable that has the `guidance-node` and `vessel-sim-node`
    /// subcommands (normally the running one).
    pub exe: PathBuf,
    /// Simulated seconds to run.
    pub duration_s: f64,
    /// Simulated seconds per wall second.
    pub time_scale: f64,
    /// Where the nodes' logs go.
    pub log_dir: PathBuf,
    /// Print progress lines.
    pub progress: bool,
    /// Which closed loop.
    pub vessel: DemoVessel,
}

struct Children(Vec<Child>);

impl Drop for Children {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let pid = rustix::process::Pid::from_raw(c.id() as i32);
            if let Some(pid) = pid {
                // Err: it has already ended (ESRCH), which is what we want.
                let _ = rustix::process::kill_process(pid, rustix::process::Signal::TERM);
            }
        }
        let deadline = Instant::now() + Duration::from_secs(3);
        for c in &mut self.0 {
            while Instant::now() < deadline {
                if let Ok(Some(_)) = c.try_wait() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            if let Ok(None) = c.try_wait() {
                // Best effort in a destructor: nothing is left to tell.
                let _ = c.kill();
                let _ = c.wait();
            }
        }
    }
}

fn spawn(exe: &Path, sub: &str, args: &[String], log: &Path) -> Result<Child, NodeError> {
    let file = std::fs::File::create(log)?;
    let err = file.try_clone()?;
    Ok(Command::new(exe)
        .arg(sub)
        .args(args)
        .stdin(Stdio::null())
        .stdout(file)
        .stderr(err)
        .spawn()?)
}

/// Runs the demo; the nodes inherit this process's ROS environment, with
/// localhost-only discovery unless the caller chose a discovery range.
///
/// # Errors
/// The nodes fail to start, or no data arrives in time.
pub fn run_demo(opts: &DemoOptions) -> Result<DemoResult, NodeError> {
    if std::env::var_os("ROS_AUTOMATIC_DISCOVERY_RANGE").is_none()
        && std::env::var_os("ROS_LOCALHOST_ONLY").is_none()
    {
        // Before any thread exists: nothing else reads the environment yet.
        std::env::set_var("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST");
    }
    std::fs::create_dir_all(&opts.log_dir)?;
    let guidance_log = opts.log_dir.join("guidance_node.log");
    let sim_log = opts.log_dir.join("vessel_sim_node.log");
    let ros = |kv: &[&str]| -> Vec<String> {
        std::iter::once("--ros-args".to_string())
            .chain(kv.iter().flat_map(|p| ["-p".to_string(), p.to_string()]))
            .collect()
    };
    let scale = format!("time_scale:={:?}", opts.time_scale);
    let mut guidance_args = ros(&[]);
    let mut sim_args = ros(&[&scale]);
    let (name, params) = match opts.vessel {
        DemoVessel::Otter => ("guidance_otter.yaml", GUIDANCE_OTTER_YAML),
        _ => ("guidance_node.yaml", GUIDANCE_PAPER_YAML),
    };
    let file = opts.log_dir.join(name);
    std::fs::write(&file, params)?;
    // The file first: a later `-p` overrides it (the file says
    // use_sim_time: false).
    guidance_args.extend(["--params-file".to_string(), file.display().to_string()]);
    guidance_args.extend(["-p".to_string(), "use_sim_time:=true".to_string()]);
    if opts.vessel == DemoVessel::Otter {
        let s = otter_scenario()?;
        let p = |name: &str, v: f64| ["-p".to_string(), format!("{name}:={v:?}")];
        sim_args.extend(["-p".to_string(), "vessel_mode:=otter".to_string()]);
        sim_args.extend(p("current_speed_m_s", s.current.speed_m_s));
        sim_args.extend(p("current_direction_deg", s.current.direction_deg));
        sim_args.extend(p("start_north_m", s.start.north_m));
        sim_args.extend(p("start_east_m", s.start.east_m));
        sim_args.extend(p("start_heading_deg", s.start.heading_deg));
        if let Some(u) = s.start.surge_m_s {
            sim_args.extend(p("start_surge_m_s", u));
        }
        // The scenario's hull autopilot, as offline.
        let ap = &s.hull_autopilot;
        for (name, v) in [
            (
                "hull_heading_ref_natural_freq_rad_s",
                ap.heading_ref_natural_freq_rad_s,
            ),
            ("hull_yaw_rate_max_rad_s", ap.yaw_rate_max_rad_s),
            (
                "hull_heading_natural_freq_rad_s",
                ap.heading_natural_freq_rad_s,
            ),
            ("hull_heading_damping", ap.heading_damping),
            ("hull_surge_time_constant_s", ap.surge_time_constant_s),
            ("hull_surge_accel_max_m_s2", ap.surge_accel_max_m_s2),
            ("hull_surge_natural_freq_rad_s", ap.surge_natural_freq_rad_s),
            ("hull_surge_min_m_s", ap.surge_min_m_s),
            ("hull_surge_max_m_s", ap.surge_max_m_s),
        ] {
            sim_args.extend(p(name, v));
        }
    }
    let _children = Children(vec![
        spawn(&opts.exe, "guidance-node", &guidance_args, &guidance_log)?,
        spawn(&opts.exe, "vessel-sim-node", &sim_args, &sim_log)?,
    ]);
    let rt = adaptive_los_ros::middleware::tokio_runtime()?;
    rt.block_on(watch(opts))
}

/// The shipped Otter scenario (its current and start go to the sim node).
fn otter_scenario() -> Result<Scenario, NodeError> {
    Scenario::from_yaml(OTTER_SCENARIO_YAML).map_err(NodeError::Scenario)
}

async fn watch(opts: &DemoOptions) -> Result<DemoResult, NodeError> {
    let args = RosArgs::parse(["demo".to_string()], "los_demo_monitor", "/vessel")?;
    let mut node = NodeBuilder::new(args).parameter_services(false).build()?;
    let q = qos::subscription();
    let err_sub =
        node.create_subscription::<Vector3Stamped>("guidance/tracking_error", q.clone())?;
    let speed_sub = node.create_subscription::<Float64>("guidance/current/speed", q.clone())?;
    let dir_sub = node.create_subscription::<Float64>("guidance/current/direction", q.clone())?;
    let surge_sub = node.create_subscription::<Float64>("guidance/surge_ref", q.clone())?;
    let heading_sub = node.create_subscription::<Float64>("nav/heading", q)?;
    let spinner = node.spawn_background_tokio()?;
    let outcome = async {
        let mut errs = Box::pin(err_sub.async_stream());
        let mut speeds = Box::pin(speed_sub.async_stream());
        let mut dirs = Box::pin(dir_sub.async_stream());
        let mut surges = Box::pin(surge_sub.async_stream());
        let mut headings = Box::pin(heading_sub.async_stream());

        let mut r = DemoResult::default();
        let mut next_report_s = 0.0;
        let wall_budget = Duration::from_secs_f64(opts.duration_s / opts.time_scale * 3.0 + 30.0);
        let deadline = tokio::time::Instant::now() + wall_budget;
        let started = Instant::now();
        let mut got_any = false;
        let mut lost = 0u64;
        while r.t_s < opts.duration_s {
            tokio::select! {
                _ = tokio::time::sleep_until(deadline) => {
                    return Err(NodeError::DemoTimeout {
                        got_data: got_any,
                        waited_s: wall_budget.as_secs_f64(),
                        sim_t_s: r.t_s,
                        log_dir: opts.log_dir.clone(),
                    });
                }
                Some(msg) = errs.next() => {
                    let Some(m) = received(msg, "tracking_error", &mut lost) else { continue };
                    got_any = true;
                    r.t_s = time_to_secs(&m.header.stamp);
                    r.xe_m = m.vector.x;
                    r.ye_m = m.vector.y;
                    if opts.progress && r.t_s >= next_report_s {
                        println!(
                            "t = {:6.1} s  (wall {:5.1} s)  xe = {:8.3} m  ye = {:8.3} m  Uc_hat = {:.3} m/s  beta_c_hat = {:7.2} deg",
                            r.t_s, started.elapsed().as_secs_f64(), r.xe_m, r.ye_m,
                            r.current_speed_m_s, r.current_direction_rad.to_degrees()
                        );
                        next_report_s += 25.0;
                    }
                }
                Some(msg) = speeds.next() => if let Some(m) = received(msg, "current/speed", &mut lost) {
                    r.current_speed_m_s = m.data;
                },
                Some(msg) = dirs.next() => if let Some(m) = received(msg, "current/direction", &mut lost) {
                    r.current_direction_rad = m.data;
                },
                Some(msg) = surges.next() => if let Some(m) = received(msg, "surge_ref", &mut lost) {
                    r.u_rd_m_s = m.data;
                },
                Some(msg) = headings.next() => if let Some(m) = received(msg, "nav/heading", &mut lost) {
                    r.psi_rad = wrap_to_pi(m.data);
                },
            }
        }
        if lost > 0 {
            log::warn!("demo monitor: {lost} messages could not be received");
        }
        Ok(r)
    }
    .await;
    // Subscriptions go before the participant (RustDDS logs an error for
    // entities removed after it stopped).
    drop((err_sub, speed_sub, dir_sub, surge_sub, heading_sub));
    node.shutdown(spinner).await;
    outcome
}

/// The message of one receive, or `None` when the middleware could not
/// deliver it: counted in `lost`, the first one logged.
fn received<M, I>(
    msg: Result<(M, I), adaptive_los_ros::ReadError>,
    topic: &str,
    lost: &mut u64,
) -> Option<M> {
    match msg {
        Ok((m, _)) => Some(m),
        Err(e) => {
            if *lost == 0 {
                log::warn!("demo monitor: cannot receive a {topic} message: {e}");
            }
            *lost += 1;
            None
        }
    }
}

/// The final table: the paper's Section VI values next to the measured
/// ones; for the Otter, the true current (there is no paper value).
pub fn final_table(r: &DemoResult, vessel: DemoVessel) -> String {
    let (reference, what, [u_rd, psi, speed, direction]) = match vessel {
        DemoVessel::Autopilot => (
            "paper, Section VI",
            "autopilot vessel",
            ["5.47", "82.96", "1.00", "-40.00"].map(str::to_string),
        ),
        DemoVessel::Otter => {
            let c = otter_scenario().map(|s| s.current).ok();
            (
                "truth",
                "3-DOF Otter hull",
                [
                    "-".to_string(),
                    "-".to_string(),
                    c.map_or("-".into(), |c| format!("{:.2}", c.speed_m_s)),
                    c.map_or("-".into(), |c| format!("{:.2}", c.direction_deg)),
                ],
            )
        }
    };
    let rows = [
        (
            "surge reference u_rd (m/s)",
            u_rd,
            format!("{:.3}", r.u_rd_m_s),
        ),
        (
            "heading psi (deg)",
            psi,
            format!("{:.2}", r.psi_rad.to_degrees()),
        ),
        (
            "current speed Uc_hat (m/s)",
            speed,
            format!("{:.3}", r.current_speed_m_s),
        ),
        (
            "current direction beta_c_hat (deg)",
            direction,
            format!("{:.2}", r.current_direction_rad.to_degrees()),
        ),
        (
            "along-track error xe (m)",
            "-> 0".into(),
            format!("{:.3}", r.xe_m),
        ),
        (
            "cross-track error ye (m)",
            "-> 0".into(),
            format!("{:.3}", r.ye_m),
        ),
    ];
    let mut s = format!(
        "\nFinal values at t = {:.1} s (closed loop over DDS, {what})\n\n",
        r.t_s
    );
    s += &format!("| quantity | {reference} | this run |\n|---|---:|---:|\n");
    for (q, reference, ours) in rows {
        s += &format!("| {q} | {reference} | {ours} |\n");
    }
    s
}
