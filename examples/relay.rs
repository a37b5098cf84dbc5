//! A bare ros2-client relay, the middleware floor of the latency benchmark
//! (`bench/latency.sh`, BENCHMARKS.md): the guidance node's inputs in, one
//! message out, no computation.
//!
//! * subscribes `nav/position` (`geometry_msgs/PointStamped`),
//!   `nav/heading` (`std_msgs/Float64`) and `nav/relative_velocity`
//!   (`geometry_msgs/TwistStamped`) with the guidance node's QoS
//!   (best-effort, keep-last 10); heading and velocity are only drained;
//! * on every position publishes `guidance/tracking_error`
//!   (`geometry_msgs/Vector3Stamped`, reliable keep-last 10) with the
//!   position's header and point, so a subscriber can match it by stamp
//!   exactly as it matches the guidance node's answer.
//!
//! Same plumbing as `guidance_node` (`adaptive_los_ros`: `RosArgs`,
//! `NodeBuilder`, `qos`; one current-thread tokio runtime; the spinner as a
//! task on it), default namespace `/vessel`:
//!
//! ```text
//! cargo run --release --example relay -- --ros-args -r __ns:=/vessel
//! ```
//!
//! Prints `READY <node>` once set up; exits 0 on SIGINT/SIGTERM.

// No panics on input or config paths: `?` and typed errors instead (tests
// may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

use std::io::Write;

use adaptive_los_ros::{
    msg::{Float64, PointStamped, TwistStamped, Vector3, Vector3Stamped},
    qos, Finished, NodeBuilder, RosArgs, RosError, ShutdownSignals,
};
use futures::StreamExt;

async fn run() -> Result<(), RosError> {
    let args = RosArgs::from_env("relay", "/vessel")?;
    let mut node = NodeBuilder::new(args).build()?;
    let position = node.create_subscription::<PointStamped>("nav/position", qos::subscription())?;
    let heading = node.create_subscription::<Float64>("nav/heading", qos::subscription())?;
    let velocity =
        node.create_subscription::<TwistStamped>("nav/relative_velocity", qos::subscription())?;
    let out =
        node.create_publisher::<Vector3Stamped>("guidance/tracking_error", qos::publisher())?;
    let background = node.spawn_background_tokio()?;
    let signals = ShutdownSignals::install()?;
    println!("READY {}", node.fully_qualified_name());
    std::io::stdout().flush().ok();

    let work = async {
        let positions = position.async_stream();
        let headings = heading.async_stream();
        let velocities = velocity.async_stream();
        futures::pin_mut!(positions, headings, velocities);
        loop {
            tokio::select! {
                Some(item) = positions.next() => {
                    if let Ok((m, _)) = item {
                        let p = m.point;
                        out.publish(Vector3Stamped {
                            header: m.header,
                            vector: Vector3 { x: p.x, y: p.y, z: p.z },
                        })
                        .ok();
                    }
                }
                Some(_) = headings.next() => {}
                Some(_) = velocities.next() => {}
            }
        }
    };
    match signals.run_until(work).await {
        Finished::Signalled(sig) => log::info!("stopping on {sig:?}"),
        Finished::Completed(()) => {}
    }
    drop((position, heading, velocity, out));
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
            eprintln!("relay: tokio runtime: {e}");
            std::process::exit(2);
        }
    };
    if let Err(e) = rt.block_on(run()) {
        eprintln!("relay: {e}");
        std::process::exit(2);
    }
}
