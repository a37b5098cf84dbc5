//! msg_config/foxglove/adaptive_los.json is a Foxglove layout (the shape
//! Foxglove exports: configById, a mosaic `layout` tree of panel ids,
//! userNodes) whose every message path names a topic the nodes publish
//! under /vessel, or the output of one of its own user scripts, which read
//! only those topics: so it opens a live run (foxglove_bridge) and a file
//! of `simulate --mcap` alike.

use std::collections::BTreeSet;

use adaptive_los_bag::{Topic, DEFAULT_NAMESPACE};
use serde_json::Value;

const LAYOUT: &str = include_str!("../../../msg_config/foxglove/adaptive_los.json");

/// The panel ids at the leaves of a mosaic tree.
fn leaves(node: &Value, out: &mut Vec<String>) {
    match node {
        Value::String(id) => out.push(id.clone()),
        Value::Object(split) => {
            assert!(
                matches!(split["direction"].as_str(), Some("row" | "column")),
                "{split:?}"
            );
            let pct = split["splitPercentage"].as_f64().unwrap();
            assert!(pct > 0.0 && pct < 100.0);
            leaves(&split["first"], out);
            leaves(&split["second"], out);
        }
        other => panic!("not a mosaic node: {other}"),
    }
}

/// The string values of `export const NAME = ...` in a user script: one
/// string or an array of them.
fn exported(source: &str, name: &str) -> Vec<String> {
    let start = source
        .find(&format!("export const {name} = "))
        .unwrap_or_else(|| panic!("no `export const {name}`"));
    let rest = &source[start..];
    let end = rest.find(';').unwrap();
    rest[..end]
        .split('"')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

#[test]
fn the_layout_names_only_the_nodes_topics() {
    let layout: Value = serde_json::from_str(LAYOUT).unwrap();
    let live: BTreeSet<String> = Topic::ALL
        .iter()
        .map(|t| t.full_name(DEFAULT_NAMESPACE))
        .collect();
    let mut scripts = BTreeSet::new();
    for node in layout["userNodes"].as_object().unwrap().values() {
        let source = node["sourceCode"].as_str().unwrap();
        for input in exported(source, "inputs") {
            assert!(live.contains(&input), "script input {input}");
        }
        let output = exported(source, "output");
        assert!(output.len() == 1 && output[0].starts_with("/studio_script/"));
        scripts.insert(output[0].clone());
        assert!(source.contains("export default function script("));
    }
    let panels = layout["configById"].as_object().unwrap();
    let mut ids = Vec::new();
    leaves(&layout["layout"], &mut ids);
    assert_eq!(
        ids.iter().collect::<BTreeSet<_>>(),
        panels.keys().collect::<BTreeSet<_>>(),
        "every panel in the tree, once"
    );
    assert_eq!(ids.len(), panels.len());
    let mut topics = BTreeSet::new();
    for (id, config) in panels {
        match id.split('!').next() {
            Some("Plot") => {
                let paths = config["paths"].as_array().unwrap();
                assert!(!paths.is_empty(), "{id}");
                let x = config.get("xAxisPath").map(|p| &p["value"]);
                for value in paths.iter().map(|p| &p["value"]).chain(x) {
                    let value = value.as_str().unwrap();
                    let (topic, field) = value.split_once('.').unwrap();
                    assert!(!field.is_empty(), "{value}");
                    assert!(
                        live.contains(topic) || scripts.contains(topic),
                        "{id}: {topic} is neither a node topic nor a script's"
                    );
                    topics.insert(topic.to_string());
                }
                for p in paths {
                    assert_eq!(p["timestampMethod"], "receiveTime", "{id}");
                }
            }
            Some("3D") => {
                assert_eq!(config["followTf"], "ned");
                for topic in config["topics"].as_object().unwrap().keys() {
                    assert!(live.contains(topic), "{id}: {topic}");
                }
            }
            other => panic!("unexpected panel type {other:?}"),
        }
    }
    // The brief's four comparisons are all there.
    for needed in [
        "/vessel/guidance/tracking_error",
        "/vessel/guidance/surge_ref",
        "/vessel/nav/relative_velocity",
        "/vessel/guidance/current/speed",
        "/studio_script/current_truth",
        "/studio_script/degrees",
    ] {
        assert!(topics.contains(needed), "{needed} not plotted");
    }
}
