//! A monitor node for the SROS2 tests (`tests/python/test_security.py`) and
//! the security benchmark: what a participant holding some enclave's
//! credentials (or none, or a foreign CA's) can read, and whether it may
//! write.
//!
//! * subscribes `guidance/current/speed`, `guidance/current/direction`
//!   (`std_msgs/Float64`), `guidance/tracking_error` and `nav/position`
//!   (`PointStamped`), and `guidance/path_status` where the grant allows,
//!   and prints one line per sample on stdout: `speed V`, `direction RAD`,
//!   `tracking_error T XE YE`, `position T N E`, `path_status LEVEL MSG`;
//! * with `--publish-position`, also tries to publish a false
//!   `nav/position` (1 km off the path) at 20 Hz, and prints
//!   `WRITER nav/position created` or `WRITER nav/position refused: ...`;
//! * with `--latency N` (the security benchmark, `bench/security.py`),
//!   instead: it is the vessel's sensors, publishing `nav/heading`,
//!   `nav/relative_velocity` then `nav/position` at 20 Hz on the Section VI
//!   path (2 m to starboard), and times each `guidance/heading_ref` answer
//!   from just before the position's publish; after N answers it prints
//!   `LATENCY {"lat_us": [...], "lost": L}` and exits. Needs an enclave that
//!   may publish the inputs (`ROS_SECURITY_ENCLAVE_OVERRIDE=/vessel/vessel_sim`).
//! * with `--publish-path volatile|latched`, instead: it is a mission
//!   planner (enclave `/vessel/planner`). Once the guidance node's path
//!   subscription is matched (and 2 s more, for the key exchange), it
//!   publishes one `nav_msgs/Path` on `guidance/path` with that durability
//!   (`latched` matches both of the node's path readers, `volatile` one),
//!   prints `PATH sent STAMP MATCHED`, then one line per
//!   `guidance/path_status` it reads: `PATH_STATUS LEVEL STAMP MESSAGE`.
//!
//! Security comes from the environment and `--enclave`, as in the nodes
//! (`ROS_SECURITY_ENABLE=true`, `ROS_SECURITY_KEYSTORE`, ...); default node
//! `/vessel/monitor`, the read-only enclave of `msg_config/security/policy.xml`:
//!
//! ```text
//! cargo run --release --features security --example sros2_probe -- \
//!     --ros-args --enclave /vessel/monitor -- --publish-position
//! ```
//!
//! Prints `READY <node>` once set up; exits 0 on SIGINT/SIGTERM (with
//! `--latency`, after its N answers).

// No panics on input or config paths: `?` and typed errors instead (tests
// may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

use std::io::Write;
use std::time::Duration;

use adaptive_los_ros::{
    msg::{
        time_from_secs, time_to_secs, DiagnosticStatus, Float64, Header, Path, Point, PointStamped,
        PoseStamped, TwistStamped, Vector3Stamped,
    },
    qos, Finished, NodeBuilder, RosArgs, RosError, ShutdownSignals,
};
use futures::{FutureExt, StreamExt};

fn say(line: &str) {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{line}").ok();
    out.flush().ok();
}

async fn run() -> anyhow::Result<()> {
    let planning = std::env::args().any(|a| a == "--publish-path");
    let args = RosArgs::from_env(if planning { "planner" } else { "monitor" }, "/vessel")?;
    let publish_position = args.rest.iter().any(|a| a == "--publish-position");
    let latency_rounds = match args.rest.iter().position(|a| a == "--latency") {
        Some(i) => Some(
            args.rest
                .get(i + 1)
                .and_then(|n| n.parse::<usize>().ok())
                .ok_or_else(|| anyhow::anyhow!("--latency needs a number of answers"))?,
        ),
        None => None,
    };
    if let Some(rounds) = latency_rounds {
        return Ok(latency(args, rounds).await?);
    }
    if let Some(i) = args.rest.iter().position(|a| a == "--publish-path") {
        let latched = match args.rest.get(i + 1).map(String::as_str) {
            Some("latched") => true,
            Some("volatile") => false,
            _ => {
                anyhow::bail!("--publish-path needs volatile or latched")
            }
        };
        return Ok(planner(args, latched).await?);
    }
    let mut node = NodeBuilder::new(args).parameter_services(false).build()?;
    let sub = qos::subscription;
    let speed = node.create_subscription::<Float64>("guidance/current/speed", sub())?;
    let direction = node.create_subscription::<Float64>("guidance/current/direction", sub())?;
    let errors = node.create_subscription::<Vector3Stamped>("guidance/tracking_error", sub())?;
    let positions = node.create_subscription::<PointStamped>("nav/position", sub())?;
    // Optional: a narrower grant (the foreign CA's) has no path_status.
    let statuses = node
        .create_subscription::<DiagnosticStatus>(
            "guidance/path_status",
            qos::latched_subscription(),
        )
        .map_err(|e| say(&format!("READER guidance/path_status refused: {e}")))
        .ok();
    let writer = if publish_position {
        match node.create_publisher::<PointStamped>("nav/position", qos::publisher()) {
            Ok(w) => {
                say("WRITER nav/position created");
                Some(w)
            }
            Err(e) => {
                say(&format!("WRITER nav/position refused: {e}"));
                None
            }
        }
    } else {
        None
    };
    let background = node.spawn_background_tokio()?;
    let signals = ShutdownSignals::install()?;
    say(&format!("READY {}", node.fully_qualified_name()));

    let work = async {
        let s = speed.async_stream();
        let d = direction.async_stream();
        let e = errors.async_stream();
        let p = positions.async_stream();
        let st = match &statuses {
            Some(sub) => sub.async_stream().left_stream(),
            None => futures::stream::pending().right_stream(),
        };
        futures::pin_mut!(s, d, e, p, st);
        let mut tick = tokio::time::interval(Duration::from_millis(50));
        let mut k = 0u32;
        loop {
            tokio::select! {
                Some(Ok((m, _))) = s.next() => say(&format!("speed {}", m.data)),
                Some(Ok((m, _))) = d.next() => say(&format!("direction {}", m.data)),
                Some(Ok((m, _))) = e.next() => say(&format!(
                    "tracking_error {} {} {}",
                    time_to_secs(&m.header.stamp),
                    m.vector.x,
                    m.vector.y
                )),
                Some(Ok((m, _))) = st.next() => say(&format!("path_status {} {}", m.level, m.message)),
                Some(Ok((m, _))) = p.next() => say(&format!(
                    "position {} {} {}",
                    time_to_secs(&m.header.stamp),
                    m.point.x,
                    m.point.y
                )),
                _ = tick.tick() => {
                    if let Some(w) = &writer {
                        k += 1;
                        let header = Header::new(node.now_or_zero(), "ned");
                        let point = Point { x: 1000.0 + f64::from(k), y: -1000.0, z: 0.0 };
                        w.publish(PointStamped { header, point }).ok();
                    }
                }
            }
        }
    };
    match signals.run_until(work).await {
        Finished::Signalled(sig) => log::info!("stopping on {sig:?}"),
        Finished::Completed(()) => {}
    }
    drop((speed, direction, errors, positions, statuses, writer));
    node.shutdown(background).await;
    Ok(())
}

/// A mission planner sending one path (see the module doc).
async fn planner(args: RosArgs, latched: bool) -> Result<(), RosError> {
    let mut node = NodeBuilder::new(args).parameter_services(false).build()?;
    let profile = if latched {
        qos::latched_publisher()
    } else {
        qos::publisher()
    };
    let status = node.create_subscription::<DiagnosticStatus>(
        "guidance/path_status",
        qos::latched_subscription(),
    )?;
    let path = node.create_publisher::<Path>("guidance/path", profile)?;
    let background = node.spawn_background_tokio()?;
    let signals = ShutdownSignals::install()?;
    say(&format!("READY {}", node.fully_qualified_name()));
    let work = async {
        let statuses = status.async_stream();
        futures::pin_mut!(statuses);
        while path.get_subscription_count(node.node()) == 0 {
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        tokio::time::sleep(Duration::from_secs(2)).await;
        // Three legs in NED (m), stamped so that its status can be told
        // from the node's answer to the waypoints it started with.
        let stamp = time_from_secs(321.5);
        let poses = [(-10.0, 0.0), (-10.0, 300.0), (200.0, 300.0)]
            .into_iter()
            .map(|(n, e)| {
                let mut p = PoseStamped::default();
                p.pose.position = Point { x: n, y: e, z: 0.0 };
                p
            })
            .collect();
        let header = Header::new(stamp, "ned");
        match path.publish(Path { header, poses }) {
            Ok(()) => say(&format!(
                "PATH sent {} {}",
                time_to_secs(&stamp),
                path.get_subscription_count(node.node())
            )),
            Err(e) => say(&format!("PATH failed: {e:?}")),
        }
        while let Some(m) = statuses.next().await {
            if let Ok((s, _)) = m {
                let stamp = ["stamp_sec", "stamp_nanosec"].map(|k| {
                    s.values
                        .iter()
                        .find(|v| v.key == k)
                        .map_or("?", |v| v.value.as_str())
                        .to_owned()
                });
                say(&format!(
                    "PATH_STATUS {} {}.{} {}",
                    s.level, stamp[0], stamp[1], s.message
                ));
            }
        }
    };
    match signals.run_until(work).await {
        Finished::Signalled(sig) => log::info!("stopping on {sig:?}"),
        Finished::Completed(()) => {}
    }
    drop((path, status));
    node.shutdown(background).await;
    Ok(())
}

/// The sensors' side of the latency benchmark (see the module doc).
async fn latency(args: RosArgs, rounds: usize) -> Result<(), RosError> {
    const RATE_HZ: f64 = 20.0;
    const UT_M_S: f64 = 5.0;
    let mut node = NodeBuilder::new(args).parameter_services(false).build()?;
    let position = node.create_publisher::<PointStamped>("nav/position", qos::publisher())?;
    let heading = node.create_publisher::<Float64>("nav/heading", qos::publisher())?;
    let velocity =
        node.create_publisher::<TwistStamped>("nav/relative_velocity", qos::publisher())?;
    let answers =
        node.create_subscription::<Float64>("guidance/heading_ref", qos::subscription())?;
    let background = node.spawn_background_tokio()?;
    say(&format!("READY {}", node.fully_qualified_name()));
    let gamma_p = 200.0_f64.atan2(60.0);
    let deadline = tokio::time::Instant::now() + Duration::from_secs(60);
    while position.get_subscription_count(node.node()) == 0
        || answers.get_publisher_count(node.node()) == 0
    {
        if tokio::time::Instant::now() > deadline {
            say("LATENCY {\"error\": \"no guidance node matched within 60 s\"}");
            drop((position, heading, velocity, answers));
            node.shutdown(background).await;
            return Ok(());
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let (mut lat_us, mut lost) = (Vec::with_capacity(rounds), 0usize);
    {
        let answers_stream = answers.async_stream();
        futures::pin_mut!(answers_stream);
        let mut tick = tokio::time::interval(Duration::from_secs_f64(1.0 / RATE_HZ));
        let window = Duration::from_secs_f64(1.0 / RATE_HZ) - Duration::from_millis(5);
        // Warm-up: 2 s of steps whose answers are not counted.
        let warmup = (2.0 * RATE_HZ) as usize;
        for k in 0..warmup + rounds {
            tick.tick().await;
            let s = UT_M_S * k as f64 / RATE_HZ;
            let point = Point {
                x: s * gamma_p.cos() - 2.0 * gamma_p.sin(),
                y: s * gamma_p.sin() + 2.0 * gamma_p.cos(),
                z: 0.0,
            };
            let header = Header::new(time_from_secs(k as f64 / RATE_HZ), "ned");
            heading.publish(Float64 { data: gamma_p }).ok();
            let mut twist = TwistStamped {
                header: header.clone(),
                ..Default::default()
            };
            twist.twist.linear.x = UT_M_S;
            velocity.publish(twist).ok();
            // Answers to earlier steps that came after their window.
            while let Some(Some(_)) = answers_stream.next().now_or_never() {}
            let sent = std::time::Instant::now();
            position.publish(PointStamped { header, point }).ok();
            let answer = tokio::time::timeout(window, answers_stream.next()).await;
            if k >= warmup {
                match answer {
                    Ok(Some(Ok(_))) => lat_us.push(sent.elapsed().as_secs_f64() * 1e6),
                    _ => lost += 1,
                }
            }
        }
    }
    let list: Vec<String> = lat_us.iter().map(|v: &f64| format!("{v:.1}")).collect();
    say(&format!(
        "LATENCY {{\"lat_us\": [{}], \"lost\": {lost}}}",
        list.join(", ")
    ));
    drop((position, heading, velocity, answers));
    node.shutdown(background).await;
    Ok(())
}

fn main() {
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("warn,rustdds=error"),
    )
    .init();
    let rt = match adaptive_los_ros::middleware::tokio_runtime() {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("sros2_probe: tokio runtime: {e}");
            std::process::exit(2);
        }
    };
    if let Err(e) = rt.block_on(run()) {
        eprintln!("sros2_probe: {e}");
        std::process::exit(2);
    }
}
