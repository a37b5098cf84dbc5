//! Observer of the fleet benchmark (`bench/fleet.py`): a ros2-client
//! participant, like the nodes it watches, so that watching 40 RustDDS
//! participants does not depend on Fast DDS interoperating with all of them
//! under load (an rclpy observer, `bench/monitor.py`, missed the
//! diagnostics of 2 to 6 of 20 pairs; see BENCHMARKS.md).
//!
//! * `/diagnostics`: every status with its arrival time and key/values;
//! * `<prefix>1 .. <prefix>N` `/guidance/heading_ref`: the arrival of the
//!   first message of each namespace only.
//!
//! Times are seconds since the Unix epoch (wall clock), for comparison with
//! the launcher's `time.time()`. On SIGINT/SIGTERM (or after `--duration`
//! seconds) it writes the same JSON as `bench/monitor.py` to `--out`.
//!
//! ```text
//! target/release/examples/fleet_observer --count 20 --prefix /vessel_ --out obs.json
//! ```
//!
//! Prints `READY` once its subscriptions exist.

// No panics on input or config paths: `?` and typed errors instead (tests
// may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

use std::collections::BTreeMap;
use std::io::Write;
use std::pin::Pin;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use adaptive_los_ros::{
    msg::{DiagnosticArray, Float64},
    qos, Finished, NodeBuilder, RosArgs, RosError, ShutdownSignals,
};
use futures::{Stream, StreamExt};
use serde_json::{json, Value};

fn now() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

struct Options {
    count: usize,
    prefix: String,
    out: String,
    duration_s: f64,
}

fn options(rest: &[String]) -> Result<Options, String> {
    let mut o = Options {
        count: 0,
        prefix: "/vessel_".into(),
        out: String::new(),
        duration_s: 3600.0,
    };
    let mut it = rest.iter().skip(1);
    while let Some(a) = it.next() {
        let mut val = || it.next().cloned().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--count" => o.count = val()?.parse().map_err(|e| format!("--count: {e}"))?,
            "--prefix" => o.prefix = val()?,
            "--out" => o.out = val()?,
            "--duration" => {
                o.duration_s = val()?.parse().map_err(|e| format!("--duration: {e}"))?
            }
            other => return Err(format!("unknown argument {other}")),
        }
    }
    if o.out.is_empty() {
        return Err("--out FILE is required".into());
    }
    Ok(o)
}

type Item = (Option<usize>, Option<DiagnosticArray>);

async fn run() -> Result<(), String> {
    let args = RosArgs::from_env("fleet_observer", "/").map_err(|e| e.to_string())?;
    let o = options(&args.rest)?;
    let mut node = NodeBuilder::new(args)
        .build()
        .map_err(|e: RosError| e.to_string())?;
    let diag = node
        .create_subscription::<DiagnosticArray>("/diagnostics", qos::subscription())
        .map_err(|e| e.to_string())?;
    let mut refs = Vec::with_capacity(o.count);
    for k in 1..=o.count {
        let topic = format!("{}{k}/guidance/heading_ref", o.prefix);
        refs.push(
            node.create_subscription::<Float64>(&topic, qos::subscription())
                .map_err(|e| e.to_string())?,
        );
    }
    let background = node.spawn_background_tokio().map_err(|e| e.to_string())?;
    let signals = ShutdownSignals::install().map_err(|e| e.to_string())?;
    let started = now();
    println!("READY fleet_observer");
    std::io::stdout().flush().ok();

    let mut first: BTreeMap<String, f64> = BTreeMap::new();
    let mut records: Vec<Value> = Vec::new();
    {
        let mut streams: Vec<Pin<Box<dyn Stream<Item = Item> + '_>>> = Vec::new();
        streams.push(Box::pin(
            diag.async_stream().map(|r| (None, r.ok().map(|(m, _)| m))),
        ));
        for (i, s) in refs.iter().enumerate() {
            // Only the first sample of each matters, but every one is read:
            // on Zenoh an unread subscription blocks its whole session once
            // 256 samples wait (ros2-client 0.12.1 uses Zenoh's bounded
            // FIFO handler, not the QoS depth; docs/ZENOH.md).
            streams.push(Box::pin(s.async_stream().map(move |_| (Some(i), None))));
        }
        let mut all = futures::stream::select_all(streams);
        let work = async {
            while let Some((k, d)) = all.next().await {
                let t = now();
                if let Some(i) = k {
                    first.entry(format!("{}{}", o.prefix, i + 1)).or_insert(t);
                }
                if let Some(arr) = d {
                    for s in arr.status {
                        let values: serde_json::Map<String, Value> = s
                            .values
                            .into_iter()
                            .map(|kv| (kv.key, Value::String(kv.value)))
                            .collect();
                        records.push(json!({
                            "t": t, "name": s.name, "level": s.level,
                            "message": s.message, "values": values,
                        }));
                    }
                }
            }
        };
        let limited = tokio::time::timeout(Duration::from_secs_f64(o.duration_s), work);
        match signals.run_until(limited).await {
            Finished::Signalled(_) | Finished::Completed(_) => {}
        }
    }
    let doc = json!({
        "clock": "unix",
        "started": started,
        "first_reference": first,
        "diagnostics": records,
    });
    std::fs::write(&o.out, doc.to_string()).map_err(|e| format!("{}: {e}", o.out))?;
    drop((diag, refs));
    node.shutdown(background).await;
    Ok(())
}

fn main() {
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("warn,rustdds=error,ros2_client=error"),
    )
    .init();
    let rt = match adaptive_los_ros::middleware::tokio_runtime() {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("fleet_observer: tokio runtime: {e}");
            std::process::exit(2);
        }
    };
    if let Err(e) = rt.block_on(run()) {
        eprintln!("fleet_observer: {e}");
        std::process::exit(2);
    }
}
