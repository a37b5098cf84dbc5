//! Shared harness of the DDS integration tests: node processes with their
//! output collected, and a monitor participant that publishes the guidance
//! node's inputs and records every output topic, `/diagnostics` and
//! `/rosout`, checking each number for finiteness.
//!
//! Everything here speaks DDS: callers must run only inside the private
//! network namespace (see [`inside_private_net`]).

#![allow(dead_code)]

use std::collections::HashMap;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use adaptive_los_ros::context::{create_context, ContextConfig, DiscoveryRange};
use adaptive_los_ros::msg::{
    time_from_secs, time_to_secs, DiagnosticArray, Float64, Header, Path, Point, PointStamped,
    Pose, PoseStamped, Quaternion, Time, Twist, TwistStamped, Vector3, Vector3Stamped,
};
use adaptive_los_ros::{qos, NodeBuilder, RosArgs, RosMessage, RosNode};
use adaptive_los_ros::{Publisher, Subscription};
use futures::StreamExt;

/// True inside `tests/run_all.sh`'s (or `private-net`'s) namespace; prints
/// why a test is skipped otherwise.
pub fn inside_private_net() -> bool {
    if std::env::var("PRIVATE_NET_INSIDE").as_deref() == Ok("1") {
        return true;
    }
    eprintln!("skipped: DDS tests run only inside tests/run_all.sh's private network namespace");
    false
}

/// One DDS test at a time in a test binary: the machine has few cores and
/// the closed loops run at 10-20x real time.
pub fn serial() -> MutexGuard<'static, ()> {
    static LOCK: Mutex<()> = Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

// --------------------------------------------------------------- processes

/// A node process whose stdout and stderr lines are collected.
pub struct NodeProc {
    pub name: String,
    child: Option<Child>,
    lines: Arc<Mutex<Vec<String>>>,
}

impl NodeProc {
    /// Starts `exe` with `args` in DDS domain `domain`, loopback discovery.
    pub fn spawn(name: &str, exe: &str, args: &[&str], domain: u16) -> NodeProc {
        let mut child = Command::new(exe)
            .args(args)
            .env("ROS_DOMAIN_ID", domain.to_string())
            .env("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
            .env_remove("ROS_LOCALHOST_ONLY")
            .env_remove("RUST_LOG")
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {exe}: {e}"));
        let lines = Arc::new(Mutex::new(Vec::new()));
        let out = child.stdout.take().unwrap();
        let err = child.stderr.take().unwrap();
        for pipe in [
            Box::new(out) as Box<dyn std::io::Read + Send>,
            Box::new(err),
        ] {
            let lines = lines.clone();
            std::thread::spawn(move || {
                for line in BufReader::new(pipe).lines().map_while(Result::ok) {
                    lines.lock().unwrap().push(line);
                }
            });
        }
        NodeProc {
            name: name.to_string(),
            child: Some(child),
            lines,
        }
    }

    /// Everything printed so far.
    pub fn output(&self) -> String {
        self.lines.lock().unwrap().join("\n")
    }

    /// Waits until a line contains `needle`.
    pub async fn wait_for_line(&mut self, needle: &str, timeout: Duration) {
        let deadline = Instant::now() + timeout;
        loop {
            if self
                .lines
                .lock()
                .unwrap()
                .iter()
                .any(|l| l.contains(needle))
            {
                return;
            }
            if let Some(st) = self
                .child
                .as_mut()
                .and_then(|c| c.try_wait().ok().flatten())
            {
                std::thread::sleep(Duration::from_millis(100));
                panic!("{} exited with {st}:\n{}", self.name, self.output());
            }
            assert!(
                Instant::now() < deadline,
                "{}: no line with {needle:?} within {timeout:?}; output:\n{}",
                self.name,
                self.output()
            );
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    pub fn pid(&self) -> i32 {
        self.child.as_ref().map_or(0, |c| c.id() as i32)
    }

    /// Sends `sig` and waits (polling) for the exit; returns the status and
    /// the time from the signal to the exit. Kills it after 10 s.
    pub fn stop_with(&mut self, sig: rustix::process::Signal) -> (ExitStatus, Duration) {
        let mut child = self.child.take().expect("running");
        let pid = rustix::process::Pid::from_raw(child.id() as i32).unwrap();
        let t0 = Instant::now();
        rustix::process::kill_process(pid, sig).expect("signal delivered");
        loop {
            if let Some(st) = child.try_wait().unwrap() {
                return (st, t0.elapsed());
            }
            if t0.elapsed() > Duration::from_secs(10) {
                let _ = child.kill();
                let st = child.wait().unwrap();
                return (st, t0.elapsed());
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    /// SIGTERM, and the exit status must be 0.
    pub fn stop(&mut self) {
        let (st, _) = self.stop_with(rustix::process::Signal::TERM);
        assert!(
            st.success(),
            "{} exited with {st}:\n{}",
            self.name,
            self.output()
        );
    }

    /// Resident memory (VmRSS) in kB, from /proc.
    pub fn rss_kb(&self) -> Option<u64> {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.pid())).ok()?;
        status
            .lines()
            .find_map(|l| l.strip_prefix("VmRSS:"))
            .and_then(|v| v.split_whitespace().next())
            .and_then(|v| v.parse().ok())
    }

    /// Threads of the process, from /proc.
    pub fn threads(&self) -> Option<u64> {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.pid())).ok()?;
        status
            .lines()
            .find_map(|l| l.strip_prefix("Threads:"))
            .and_then(|v| v.trim().parse().ok())
    }
}

impl Drop for NodeProc {
    fn drop(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

pub fn guidance_exe() -> &'static str {
    env!("CARGO_BIN_EXE_guidance_node")
}

/// `msg_config/guidance_node.yaml`: the paper's Section VI path and law (a
/// bare node has no path and steers nothing).
pub fn paper_params() -> &'static str {
    concat!(env!("CARGO_MANIFEST_DIR"), "/msg_config/guidance_node.yaml")
}

pub fn sim_exe() -> &'static str {
    env!("CARGO_BIN_EXE_vessel_sim_node")
}

/// Both node binaries print "<fqn> up: " once they are ready.
pub const UP: &str = " up: ";

// ----------------------------------------------------------------- monitor

pub use adaptive_los_ros::msg::RosoutLog;

/// One `/diagnostics` status of the guidance node.
#[derive(Debug, Clone)]
pub struct Diag {
    pub level: u8,
    pub message: String,
    pub values: HashMap<String, String>,
}

impl Diag {
    pub fn get(&self, key: &str) -> &str {
        self.values.get(key).map_or("", |v| v.as_str())
    }

    pub fn num(&self, key: &str) -> f64 {
        self.get(key).parse().unwrap_or(f64::NAN)
    }
}

/// Everything the monitor saw.
#[derive(Debug, Default)]
pub struct Observed {
    pub heading_ref: Vec<f64>,
    pub surge_ref: Vec<f64>,
    pub current_speed: Vec<f64>,
    pub current_direction: Vec<f64>,
    /// (stamp s, Vx, Vy)
    pub current_velocity: Vec<(f64, f64, f64)>,
    /// (stamp s, xe, ye)
    pub tracking: Vec<(f64, f64, f64)>,
    pub diagnostics: Vec<Diag>,
    /// (level, logger name, message)
    pub rosout: Vec<(u8, String, String)>,
    /// Every non-finite number seen on an output topic.
    pub non_finite: Vec<String>,
    /// Samples of `nav/position` seen (from the sim).
    pub positions: u64,
}

impl Observed {
    /// Simulated time: the latest tracking-error stamp.
    pub fn sim_time(&self) -> f64 {
        self.tracking.last().map_or(-1.0, |t| t.0)
    }

    pub fn last_diag(&self) -> Option<&Diag> {
        self.diagnostics.last()
    }

    /// `/rosout` lines of logger `name` containing `needle`.
    pub fn rosout_with(&self, needle: &str) -> Vec<&str> {
        self.rosout
            .iter()
            .filter(|(_, _, m)| m.contains(needle))
            .map(|(_, _, m)| m.as_str())
            .collect()
    }

    /// Final current estimate (speed, direction rad) and errors (xe, ye).
    pub fn finals(&self) -> (f64, f64, f64, f64) {
        let (s, d) = (
            *self.current_speed.last().unwrap_or(&f64::NAN),
            *self.current_direction.last().unwrap_or(&f64::NAN),
        );
        let (_, xe, ye) = *self.tracking.last().unwrap_or(&(0.0, f64::NAN, f64::NAN));
        (s, d, xe, ye)
    }
}

/// Publishers of the guidance node's inputs and subscriptions to all its
/// outputs, in one participant of domain `domain`.
pub struct Monitor {
    node: RosNode,
    pub obs: Arc<Mutex<Observed>>,
    position: Publisher<PointStamped>,
    heading: Publisher<Float64>,
    velocity: Publisher<TwistStamped>,
    path: Publisher<Path>,
    _spinner: tokio::task::JoinHandle<()>,
}

fn check_finite(obs: &Mutex<Observed>, topic: &str, values: &[f64]) {
    if values.iter().any(|v| !v.is_finite()) {
        obs.lock()
            .unwrap()
            .non_finite
            .push(format!("{topic}: {values:?}"));
    }
}

fn spawn_reader<M: RosMessage>(
    sub: Subscription<M>,
    obs: Arc<Mutex<Observed>>,
    on: impl Fn(&Mutex<Observed>, M) + Send + 'static,
) {
    tokio::spawn(async move {
        let mut stream = Box::pin(sub.async_stream());
        while let Some(r) = stream.next().await {
            if let Ok((m, _)) = r {
                on(&obs, m);
            }
        }
    });
}

impl Monitor {
    /// Must be called inside a tokio runtime.
    pub fn new(domain: u16) -> Monitor {
        let context = create_context(&ContextConfig {
            domain_id: domain,
            range: DiscoveryRange::Localhost,
        })
        .expect("context");
        let args = RosArgs::parse(["monitor".to_string()], "fault_monitor", "/vessel").unwrap();
        let mut node = NodeBuilder::new(args)
            .parameter_services(false)
            .enable_rosout(false)
            .context(context)
            .build()
            .expect("monitor node");
        let obs = Arc::new(Mutex::new(Observed::default()));
        let q = qos::subscription();

        macro_rules! float_topic {
            ($topic:expr, $field:ident) => {{
                let sub = node
                    .create_subscription::<Float64>($topic, q.clone())
                    .unwrap();
                spawn_reader(sub, obs.clone(), |o, m: Float64| {
                    check_finite(o, $topic, &[m.data]);
                    o.lock().unwrap().$field.push(m.data);
                });
            }};
        }
        float_topic!("guidance/heading_ref", heading_ref);
        float_topic!("guidance/surge_ref", surge_ref);
        float_topic!("guidance/current/speed", current_speed);
        float_topic!("guidance/current/direction", current_direction);
        let sub = node
            .create_subscription::<Vector3Stamped>("guidance/current/velocity", q.clone())
            .unwrap();
        spawn_reader(sub, obs.clone(), |o, m: Vector3Stamped| {
            check_finite(o, "current/velocity", &[m.vector.x, m.vector.y, m.vector.z]);
            let t = time_to_secs(&m.header.stamp);
            o.lock()
                .unwrap()
                .current_velocity
                .push((t, m.vector.x, m.vector.y));
        });
        let sub = node
            .create_subscription::<Vector3Stamped>("guidance/tracking_error", q.clone())
            .unwrap();
        spawn_reader(sub, obs.clone(), |o, m: Vector3Stamped| {
            check_finite(o, "tracking_error", &[m.vector.x, m.vector.y, m.vector.z]);
            let t = time_to_secs(&m.header.stamp);
            o.lock().unwrap().tracking.push((t, m.vector.x, m.vector.y));
        });
        let sub = node
            .create_subscription::<DiagnosticArray>("/diagnostics", q.clone())
            .unwrap();
        spawn_reader(sub, obs.clone(), |o, m: DiagnosticArray| {
            for s in m.status {
                let values: HashMap<String, String> =
                    s.values.into_iter().map(|kv| (kv.key, kv.value)).collect();
                // Numbers in the diagnostics must be finite too.
                for (k, v) in &values {
                    if let Ok(x) = v.parse::<f64>() {
                        check_finite(o, &format!("/diagnostics {k}"), &[x]);
                    }
                }
                o.lock().unwrap().diagnostics.push(Diag {
                    level: s.level,
                    message: s.message,
                    values,
                });
            }
        });
        let sub = node
            .create_subscription::<RosoutLog>("/rosout", q.clone())
            .unwrap();
        spawn_reader(sub, obs.clone(), |o, m: RosoutLog| {
            o.lock().unwrap().rosout.push((m.level, m.name, m.msg));
        });
        let sub = node
            .create_subscription::<PointStamped>("nav/position", q.clone())
            .unwrap();
        spawn_reader(sub, obs.clone(), |o, _m: PointStamped| {
            o.lock().unwrap().positions += 1;
        });

        let reliable = qos::publisher();
        let position = node
            .create_publisher::<PointStamped>("nav/position", reliable.clone())
            .unwrap();
        let heading = node
            .create_publisher::<Float64>("nav/heading", reliable.clone())
            .unwrap();
        let velocity = node
            .create_publisher::<TwistStamped>("nav/relative_velocity", reliable.clone())
            .unwrap();
        let path = node
            .create_publisher::<Path>("guidance/path", reliable)
            .unwrap();
        let spinner = node.spawn_background_tokio().unwrap();
        Monitor {
            node,
            obs,
            position,
            heading,
            velocity,
            path,
            _spinner: spinner,
        }
    }

    /// A reliable publisher of any message type on `topic` (for samples
    /// the guidance node cannot decode, say).
    pub fn publisher<M: RosMessage>(&mut self, topic: &str) -> Publisher<M> {
        self.node
            .create_publisher::<M>(topic, qos::publisher())
            .expect("publisher")
    }

    pub fn obs(&self) -> MutexGuard<'_, Observed> {
        self.obs.lock().unwrap()
    }

    /// Waits until `pred` holds; panics with `what` after `timeout`.
    pub async fn wait_for(&self, what: &str, timeout: Duration, pred: impl Fn(&Observed) -> bool) {
        let deadline = Instant::now() + timeout;
        loop {
            if pred(&self.obs()) {
                return;
            }
            if Instant::now() > deadline {
                let o = self.obs();
                panic!(
                    "{what}: not within {timeout:?}; sim time {:.2}, last diagnostics {:?}, rosout {:?}",
                    o.sim_time(),
                    o.last_diag(),
                    o.rosout.iter().rev().take(5).collect::<Vec<_>>()
                );
            }
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
    }

    /// Waits until the guidance node's input subscriptions match our
    /// publishers.
    pub async fn wait_inputs_matched(&self, timeout: Duration) {
        let deadline = Instant::now() + timeout;
        let n = self.node.node();
        while !(self.position.get_subscription_count(n) > 0
            && self.heading.get_subscription_count(n) > 0
            && self.velocity.get_subscription_count(n) > 0
            && self.path.get_subscription_count(n) > 0)
        {
            assert!(Instant::now() < deadline, "guidance inputs not matched");
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
        // Let the other direction (outputs to us) match too.
        tokio::time::sleep(Duration::from_millis(500)).await;
    }

    /// Heading, relative velocity, then position, stamped `t_s`.
    pub fn send(&self, t_s: f64, north: f64, east: f64, psi: f64, ur: f64, vr: f64) {
        self.send_heading(psi);
        self.send_velocity(t_s, ur, vr);
        self.send_position(t_s, north, east);
    }

    pub fn send_heading(&self, psi: f64) {
        self.heading.publish(Float64 { data: psi }).ok();
    }

    pub fn send_velocity(&self, t_s: f64, ur: f64, vr: f64) {
        self.velocity
            .publish(TwistStamped {
                header: Header::new(time_from_secs(t_s), "base_link_frd"),
                twist: Twist {
                    linear: Vector3 {
                        x: ur,
                        y: vr,
                        z: 0.0,
                    },
                    angular: Vector3::default(),
                },
            })
            .ok();
    }

    pub fn send_position(&self, t_s: f64, north: f64, east: f64) {
        self.position
            .publish(PointStamped {
                header: Header::new(time_from_secs(t_s), "ned"),
                point: Point {
                    x: north,
                    y: east,
                    z: 0.0,
                },
            })
            .ok();
    }

    pub fn send_path(&self, waypoints: &[(f64, f64)]) {
        let header = Header::new(Time::ZERO, "ned");
        self.path
            .publish(Path {
                header: header.clone(),
                poses: waypoints
                    .iter()
                    .map(|&(x, y)| PoseStamped {
                        header: header.clone(),
                        pose: Pose {
                            position: Point { x, y, z: 0.0 },
                            orientation: Quaternion::default(),
                        },
                    })
                    .collect(),
            })
            .ok();
    }
}

/// A tokio runtime for one test body.
pub fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap()
}

/// Wrapped difference of two angles in degrees, in (-180, 180].
pub fn angle_diff_deg(a: f64, b: f64) -> f64 {
    (a - b + 540.0).rem_euclid(360.0) - 180.0
}
