//! A small ROS 2 node that exercises the `adaptive_los_ros` plumbing; the
//! Python smoke tests (`tests/python/test_smoke.py`) talk to it from rclpy.
//!
//! * `/smoke/in` (`std_msgs/Float64`) → `/smoke/out`: `data * gain`.
//! * `/smoke/point_in` (`geometry_msgs/PointStamped`) → `/smoke/point_out`:
//!   `x * gain`, stamped with the node clock (sim time with
//!   `use_sim_time:=true`; zero before `/clock` starts).
//! * `/smoke/diagnostics` (`diagnostic_msgs/DiagnosticArray`), 2 Hz.
//! * `/smoke/path` (`nav_msgs/Path`), latched (transient local).
//!
//! Parameters: `gain` (double, default 2.0, must be positive and finite),
//! `label` (string, default "echo"; goes into the diagnostics name).
//!
//! Prints `READY <fully qualified node name>` on stdout once set up, and
//! exits 0 on SIGINT/SIGTERM.
//!
//! ```text
//! cargo run --example ros_echo -- --ros-args -r __node:=echo -p gain:=3.0
//! ```

// No panics on input or config paths: `?` and typed errors instead (tests
// may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

use std::io::Write;
use std::time::Duration;

use adaptive_los_ros::{
    msg::{
        DiagnosticArray, DiagnosticStatus, Float64, Header, KeyValue, Path, Point, PointStamped,
        Pose, PoseStamped, Quaternion,
    },
    qos, Finished, NodeBuilder, ParamError, ParamValue, RosArgs, RosError, RosNode,
    ShutdownSignals,
};
use futures::StreamExt;

fn validate(name: &str, value: &ParamValue) -> Result<(), ParamError> {
    match name {
        "gain" => match value.as_f64() {
            Some(g) if g.is_finite() && g > 0.0 => Ok(()),
            _ => Err(ParamError::Invalid(format!(
                "gain must be a positive finite number, got {value}"
            ))),
        },
        _ => Ok(()),
    }
}

fn example_path(node: &RosNode) -> Path {
    let header = Header::new(node.now_or_zero(), "map");
    let poses = [(0.0, 0.0), (100.0, 0.0), (100.0, 100.0)]
        .iter()
        .map(|&(x, y)| PoseStamped {
            header: header.clone(),
            pose: Pose {
                position: Point { x, y, z: 0.0 },
                orientation: Quaternion::from_yaw(0.0),
            },
        })
        .collect();
    Path { header, poses }
}

async fn run() -> Result<(), RosError> {
    let args = RosArgs::from_env("ros_echo", "/")?;
    if args.rest.len() > 1 {
        log::warn!("ignoring program arguments {:?}", &args.rest[1..]);
    }
    let mut node = NodeBuilder::new(args)
        .declare("gain", 2.0)
        .declare("label", "echo")
        .validator(validate)
        .build()?;

    let float_in = node.create_subscription::<Float64>("/smoke/in", qos::subscription())?;
    let float_out = node.create_publisher::<Float64>("/smoke/out", qos::publisher())?;
    let point_in =
        node.create_subscription::<PointStamped>("/smoke/point_in", qos::subscription())?;
    let point_out = node.create_publisher::<PointStamped>("/smoke/point_out", qos::publisher())?;
    let diagnostics =
        node.create_publisher::<DiagnosticArray>("/smoke/diagnostics", qos::publisher())?;
    let path_out = node.create_publisher::<Path>("/smoke/path", qos::latched_publisher())?;
    let background = node.spawn_background_tokio()?;
    path_out.publish(example_path(&node)).ok();

    // Handlers first, so a signal right after READY is handled.
    let signals = ShutdownSignals::install()?;
    println!("READY {}", node.fully_qualified_name());
    std::io::stdout().flush().ok();

    let gain = |node: &RosNode| node.param_f64("gain").unwrap_or(2.0);
    let work = async {
        let floats = float_in.async_stream();
        let points = point_in.async_stream();
        futures::pin_mut!(floats, points);
        let mut tick = tokio::time::interval(Duration::from_millis(500));
        loop {
            tokio::select! {
                Some(item) = floats.next() => match item {
                    Ok((m, _)) => {
                        float_out.publish(Float64 { data: m.data * gain(&node) }).ok();
                    }
                    Err(e) => log::warn!("/smoke/in: {e:?}"),
                },
                Some(item) = points.next() => match item {
                    Ok((mut m, _)) => {
                        m.point.x *= gain(&node);
                        m.header.stamp = node.now_or_zero();
                        point_out.publish(m).ok();
                    }
                    Err(e) => log::warn!("/smoke/point_in: {e:?}"),
                },
                _ = tick.tick() => {
                    let label = node.param_string("label").unwrap_or_default();
                    let status = DiagnosticStatus {
                        level: DiagnosticStatus::WARN,
                        name: format!("{}: {label}", node.name()),
                        message: "smoke test".to_string(),
                        hardware_id: "none".to_string(),
                        values: vec![KeyValue::new("gain", gain(&node))],
                    };
                    diagnostics
                        .publish(DiagnosticArray {
                            header: Header::new(node.now_or_zero(), ""),
                            status: vec![status],
                        })
                        .ok();
                }
            }
        }
    };
    match signals.run_until(work).await {
        Finished::Signalled(sig) => log::info!("stopping on {sig:?}"),
        Finished::Completed(()) => {}
    }
    drop((
        float_in,
        float_out,
        point_in,
        point_out,
        diagnostics,
        path_out,
    ));
    node.shutdown(background).await;
    Ok(())
}

#[tokio::main]
async fn main() {
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("warn,rustdds=error"),
    )
    .init();
    if let Err(e) = run().await {
        eprintln!("ros_echo: {e}");
        std::process::exit(2);
    }
}
