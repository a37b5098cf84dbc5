//! DDS round trips through the `ros` plumbing: two contexts (participants)
//! in one process, discovery over loopback.
//!
//! These tests send DDS traffic, so they run only inside a private network
//! namespace (`./tests/run_all.sh` creates one and sets
//! `PRIVATE_NET_INSIDE=1`); elsewhere they print why and pass trivially.

use std::time::Duration;

use adaptive_los_ros::Publisher;
use adaptive_los_ros::{
    create_context,
    msg::{Clock, Float64, Header, Point, PointStamped, Time},
    qos, ContextConfig, DiscoveryRange, NodeBuilder, NodeClock, RosArgs, RosNode,
};
use futures::StreamExt;

const TIMEOUT: Duration = Duration::from_secs(15);

fn inside_private_net(test: &str) -> bool {
    if std::env::var("PRIVATE_NET_INSIDE").as_deref() == Ok("1") {
        true
    } else {
        eprintln!(
            "SKIPPED {test}: DDS tests run only inside a private network namespace; \
             use ./tests/run_all.sh (sets PRIVATE_NET_INSIDE=1)"
        );
        false
    }
}

fn domain() -> u16 {
    std::env::var("ROS_DOMAIN_ID")
        .ok()
        .and_then(|d| d.parse().ok())
        .unwrap_or(0)
}

/// A node in its own participant, localhost-only.
fn node(name: &str, ros_args: &[&str]) -> RosNode {
    let context = create_context(&ContextConfig {
        domain_id: domain(),
        range: DiscoveryRange::Localhost,
    })
    .expect("context");
    let mut argv = vec!["test".to_string(), "--ros-args".to_string()];
    argv.extend(ros_args.iter().map(|s| s.to_string()));
    let args = RosArgs::parse(argv, name, "/plumbing").expect("args");
    NodeBuilder::new(args)
        .context(context)
        .enable_rosout(false)
        .build()
        .expect("node")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn float64_reliable_publisher_to_best_effort_subscription() {
    if !inside_private_net("float64_reliable_publisher_to_best_effort_subscription") {
        return;
    }
    let mut a = node("talker", &[]);
    let mut b = node("listener", &[]);
    // Relative name under the namespace on one side, absolute on the other.
    let publisher = a
        .create_publisher::<Float64>("float", qos::publisher())
        .unwrap();
    let subscription = b
        .create_subscription::<Float64>("/plumbing/float", qos::subscription())
        .unwrap();
    a.spawn_background_tokio().unwrap();
    b.spawn_background_tokio().unwrap();

    let send = async {
        let mut i = 0.0;
        loop {
            i += 1.0;
            publisher.publish(Float64 { data: 1000.0 + i }).ok();
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    };
    let receive = async {
        let stream = subscription.async_stream();
        futures::pin_mut!(stream);
        loop {
            if let Some(Ok((msg, _))) = stream.next().await {
                return msg;
            }
        }
    };
    let got = tokio::time::timeout(TIMEOUT, async {
        tokio::select! {
            _ = send => unreachable!(),
            m = receive => m,
        }
    })
    .await
    .expect("no Float64 received within the timeout");
    assert!(got.data > 1000.0, "{got:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn point_stamped_round_trip_with_remap() {
    if !inside_private_net("point_stamped_round_trip_with_remap") {
        return;
    }
    // The echo node reads "in" (remapped to /plumbing/points) and writes
    // "~/out" = /plumbing/echo/out.
    let mut client = node("client", &[]);
    let mut echo = node("echo", &["-r", "in:=/plumbing/points"]);
    let to_echo = client
        .create_publisher::<PointStamped>("points", qos::publisher())
        .unwrap();
    let from_echo = client
        .create_subscription::<PointStamped>("/plumbing/echo/out", qos::subscription())
        .unwrap();
    let echo_in = echo
        .create_subscription::<PointStamped>("in", qos::subscription())
        .unwrap();
    let echo_out = echo
        .create_publisher::<PointStamped>("~/out", qos::publisher())
        .unwrap();
    client.spawn_background_tokio().unwrap();
    echo.spawn_background_tokio().unwrap();

    tokio::spawn(async move {
        let stream = echo_in.async_stream();
        futures::pin_mut!(stream);
        while let Some(item) = stream.next().await {
            if let Ok((mut m, _)) = item {
                m.point.x *= 2.0;
                m.header.frame_id.push_str("_echo");
                echo_out.publish(m).ok();
            }
        }
    });

    let sent = PointStamped {
        header: Header::new(Time::new(12, 345), "odom"),
        point: Point {
            x: 1.5,
            y: -2.0,
            z: 0.25,
        },
    };
    let send = async {
        loop {
            to_echo.publish(sent.clone()).ok();
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    };
    let receive = async {
        let stream = from_echo.async_stream();
        futures::pin_mut!(stream);
        loop {
            if let Some(Ok((msg, _))) = stream.next().await {
                return msg;
            }
        }
    };
    let got = tokio::time::timeout(TIMEOUT, async {
        tokio::select! {
            _ = send => unreachable!(),
            m = receive => m,
        }
    })
    .await
    .expect("no PointStamped echoed within the timeout");
    assert_eq!(got.header.stamp, Time::new(12, 345));
    assert_eq!(got.header.frame_id, "odom_echo");
    assert_eq!(
        got.point,
        Point {
            x: 3.0,
            y: -2.0,
            z: 0.25
        }
    );
}

/// Publishes `/clock` every 50 ms, from `start_s` up in 1 s steps, until
/// `clock` has started; `Err` after [`TIMEOUT`].
async fn publish_clock_until_started(
    clock_pub: &Publisher<Clock>,
    clock: &NodeClock,
    start_s: i32,
) -> Result<(), tokio::time::error::Elapsed> {
    let send = async {
        let mut t = start_s;
        loop {
            clock_pub
                .publish(Clock {
                    clock: Time::new(t, 0),
                })
                .ok();
            t += 1;
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    };
    tokio::time::timeout(TIMEOUT, async {
        tokio::select! {
            _ = send => unreachable!(),
            _ = clock.wait_started() => {}
        }
    })
    .await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sim_time_from_rosgraph_clock() {
    if !inside_private_net("sim_time_from_rosgraph_clock") {
        return;
    }
    let mut sim = node("clock_source", &[]);
    let mut user = node("clock_user", &["-p", "use_sim_time:=true"]);
    assert!(user.use_sim_time());
    let clock_pub = sim
        .create_publisher::<Clock>("/clock", qos::publisher())
        .unwrap();
    sim.spawn_background_tokio().unwrap();
    // The thread variant of the background tasks (spinner + /clock feed).
    let background = user.spawn_background_thread().unwrap();
    assert!(
        user.spawn_background_tokio().is_err(),
        "second start must fail"
    );
    let clock = user.clock();
    assert_eq!(user.now(), None, "sim clock must not run before /clock");

    publish_clock_until_started(&clock_pub, &clock, 100)
        .await
        .expect("sim clock did not start within the timeout");
    let now = user.now().expect("started");
    assert!(
        now >= Time::new(100, 0) && now < Time::new(1000, 0),
        "{now:?}"
    );

    // Switching use_sim_time off gives wall time again.
    user.set_param("use_sim_time", false).unwrap();
    assert!(user.now().unwrap() > Time::new(1_600_000_000, 0));

    // Dropping the node stops the spinner thread.
    drop(user);
    let joined = tokio::task::spawn_blocking(move || background.join());
    tokio::time::timeout(TIMEOUT, joined)
        .await
        .expect("spinner thread did not stop after the node was dropped")
        .unwrap()
        .unwrap();
}

/// A node without `use_sim_time` has no `/clock` reader (none to match on
/// a shared domain); switched on later, it subscribes and follows the
/// clock, like rclpy's time source. `/clock` is remapped here so that the
/// test above, running at the same time, cannot interfere.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn clock_subscribed_only_once_sim_time_is_on() {
    if !inside_private_net("clock_subscribed_only_once_sim_time_is_on") {
        return;
    }
    const CLOCK: &str = "/plumbing/late_clock";
    let mut sim = node("late_clock_source", &[]);
    let mut user = node("late_clock_user", &["-r", "/clock:=/plumbing/late_clock"]);
    assert!(!user.use_sim_time());
    let clock_pub = sim
        .create_publisher::<Clock>(CLOCK, qos::publisher())
        .unwrap();
    // Another pair between the same participants shows discovery is done.
    let alive_pub = user
        .create_publisher::<Float64>("/plumbing/late_alive", qos::publisher())
        .unwrap();
    let alive_sub = sim
        .create_subscription::<Float64>("/plumbing/late_alive", qos::subscription())
        .unwrap();
    let sim_bg = sim.spawn_background_tokio().unwrap();
    let user_bg = user.spawn_background_tokio().unwrap();
    tokio::time::timeout(TIMEOUT, async {
        while alive_sub.get_publisher_count(sim.node()) == 0 {
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    })
    .await
    .expect("participants did not discover each other");
    // Let any /clock reader of `user` be discovered too, if there were one.
    tokio::time::sleep(Duration::from_millis(500)).await;
    assert_eq!(clock_pub.get_subscription_count(sim.node()), 0);
    user.follow_clock_if_needed().unwrap();
    assert!(
        user.now().unwrap() > Time::new(1_600_000_000, 0),
        "wall time"
    );

    user.set_param("use_sim_time", true).unwrap();
    user.follow_clock_if_needed().unwrap();
    let clock = user.clock();
    assert_eq!(user.now(), None, "sim clock must not run before /clock");
    publish_clock_until_started(&clock_pub, &clock, 500)
        .await
        .expect("late /clock subscription did not start the sim clock");
    let now = user.now().expect("started");
    assert!(
        now >= Time::new(500, 0) && now < Time::new(5000, 0),
        "{now:?}"
    );
    assert_eq!(clock_pub.get_subscription_count(sim.node()), 1);

    drop((clock_pub, alive_pub, alive_sub));
    tokio::time::timeout(TIMEOUT, async {
        user.shutdown(user_bg).await;
        sim.shutdown(sim_bg).await;
    })
    .await
    .expect("shutdown with a late clock feed");
}
