//! The architecture of docs/ARCHITECTURE.md, checked where cargo does not
//! check it: which workspace crate may depend on which (cargo only rejects
//! cycles), which external crates each layer may pull in through any path
//! (`cargo metadata`), no import cycle between sibling modules inside a
//! crate, only the middleware seam naming a backend, and no Rust file over
//! 700 lines.
//!
//! The cycle check reads the source as text: every `crate::a::b` and
//! `super::a` path in a file (comments and the trailing `#[cfg(test)]`
//! module left out) is an edge from the file's module to the module it
//! names.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use regex::Regex;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Longest Rust file allowed, lines.
const MAX_LINES: usize = 700;

/// The layers, bottom up: each workspace crate and the workspace crates
/// it may depend on (normal dependencies). `adaptive_los_params` is the
/// shared bottom of the node logic and the ROS plumbing, which do not know
/// each other; only the product joins them.
const LAYERS: &[(&str, &[&str])] = &[
    ("adaptive_los_core", &[]),
    ("adaptive_los_params", &["adaptive_los_core"]),
    ("adaptive_los_offline", &["adaptive_los_core"]),
    (
        "adaptive_los_studies",
        &["adaptive_los_core", "adaptive_los_offline"],
    ),
    (
        "adaptive_los_report",
        &[
            "adaptive_los_core",
            "adaptive_los_offline",
            "adaptive_los_studies",
        ],
    ),
    (
        "adaptive_los_bag",
        &[
            "adaptive_los_core",
            "adaptive_los_offline",
            "adaptive_los_studies",
            "adaptive_los_report",
        ],
    ),
    (
        "adaptive_los_logic",
        &[
            "adaptive_los_core",
            "adaptive_los_params",
            "adaptive_los_offline",
        ],
    ),
    ("adaptive_los_ros", &["adaptive_los_params"]),
    (
        "adaptive_los",
        &[
            "adaptive_los_core",
            "adaptive_los_params",
            "adaptive_los_offline",
            "adaptive_los_studies",
            "adaptive_los_report",
            "adaptive_los_bag",
            "adaptive_los_logic",
            "adaptive_los_ros",
        ],
    ),
];

/// External packages that only the ROS plumbing and the product may pull
/// in, by any path: the middleware, its runtime and its transports.
const MIDDLEWARE_PACKAGES: &[&str] = &["ros2-client", "rustdds", "tokio", "zenoh", "mio"];
/// Crates allowed [`MIDDLEWARE_PACKAGES`].
const MIDDLEWARE_CRATES: &[&str] = &["adaptive_los_ros", "adaptive_los"];
/// The middleware itself: the product reaches it only through the ROS
/// plumbing's seam, never as a direct dependency.
const SEAM_ONLY: &[&str] = &["ros2-client", "rustdds", "zenoh"];
/// Plotting: only the report layer, the recordings above it (which draw
/// through it) and the product.
const PLOTTING_CRATES: &[&str] = &["adaptive_los_report", "adaptive_los_bag", "adaptive_los"];

/// Normal dependencies the core crate may have.
const CORE_DEPENDENCIES: &[&str] = &["nalgebra", "thiserror", "serde"];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a source file below `src`: `a/b.rs` and `a/b/mod.rs`
/// are `[a, b]`, `lib.rs` is `[]`. `None` for binaries.
fn module_of(src: &Path, file: &Path) -> Option<Vec<String>> {
    let rel = file.strip_prefix(src).ok()?;
    let mut parts: Vec<String> = rel
        .iter()
        .map(|c| c.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop()?;
    if parts.first().is_some_and(|p| p == "bin") || last == "main.rs" {
        return None;
    }
    match last.as_str() {
        "lib.rs" | "mod.rs" => {}
        name => parts.push(name.trim_end_matches(".rs").to_string()),
    }
    Some(parts)
}

/// The code of a file without comments and without its trailing test module.
fn code(text: &str) -> String {
    let text = match text.find("#[cfg(test)]") {
        Some(i) => &text[..i],
        None => text,
    };
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every module path a file's code names through `crate::` or `super::`,
/// braces expanded (`crate::a::{b, c::d}` names `a::b` and `a::c::d`).
fn referenced_paths(module: &[String], code: &str) -> Vec<Vec<String>> {
    let re = Regex::new(r"\b(crate|super)((?:::\w+)*)(::\{[^;]*?\})?").expect("regex");
    let mut out = Vec::new();
    for c in re.captures_iter(code) {
        let mut base: Vec<String> = if &c[1] == "crate" {
            Vec::new()
        } else {
            // A module's (a file's or a directory's `mod.rs`) parent.
            let mut m = module.to_vec();
            m.pop();
            m
        };
        base.extend(
            c[2].split("::")
                .filter(|s| !s.is_empty() && *s != "self")
                .map(str::to_string),
        );
        match c.get(3) {
            Some(group) => {
                let inner = group
                    .as_str()
                    .trim_start_matches("::{")
                    .trim_end_matches('}');
                for item in inner.split(',') {
                    let mut p = base.clone();
                    p.extend(
                        item.trim()
                            .split("::")
                            .map(|s| s.trim_matches(|c: char| c == '{' || c == '}' || c == ' '))
                            .filter(|s| !s.is_empty() && *s != "self")
                            .map(str::to_string),
                    );
                    out.push(p);
                }
            }
            None => out.push(base),
        }
    }
    out
}

/// Module -> the modules it references, for the crate whose sources are in `src`.
fn module_graph(src: &Path) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let modules: BTreeSet<Vec<String>> = files.iter().filter_map(|f| module_of(src, f)).collect();
    let resolve = |p: &[String]| -> Vec<String> {
        (0..=p.len())
            .rev()
            .map(|n| p[..n].to_vec())
            .find(|m| modules.contains(m))
            .unwrap_or_default()
    };
    let mut graph = BTreeMap::new();
    for f in &files {
        let Some(m) = module_of(src, f) else { continue };
        let text = std::fs::read_to_string(f).expect("readable source");
        let refs: BTreeSet<Vec<String>> = referenced_paths(&m, &code(&text))
            .iter()
            .map(|p| resolve(p))
            .filter(|r| *r != m)
            .collect();
        graph.insert(m, refs);
    }
    graph
}

/// Cycles among the children of every module: child a -> child b when
/// anything in a's subtree references anything in b's subtree.
fn sibling_cycles(graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<String> {
    let mut problems = Vec::new();
    let parents: BTreeSet<Vec<String>> = graph.keys().cloned().collect();
    for parent in &parents {
        let n = parent.len();
        let child_of = |m: &Vec<String>| -> Option<String> {
            (m.len() > n && m[..n] == parent[..]).then(|| m[n].clone())
        };
        let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for (from, tos) in graph {
            let Some(a) = child_of(from) else { continue };
            for to in tos {
                if let Some(b) = child_of(to) {
                    if a != b {
                        edges.entry(a.clone()).or_default().insert(b);
                    }
                }
            }
        }
        // Depth-first search for a back edge.
        fn visit(
            node: &str,
            edges: &BTreeMap<String, BTreeSet<String>>,
            state: &mut BTreeMap<String, u8>,
            stack: &mut Vec<String>,
            found: &mut Vec<String>,
        ) {
            state.insert(node.to_string(), 1);
            stack.push(node.to_string());
            for next in edges.get(node).into_iter().flatten() {
                match state.get(next.as_str()).copied().unwrap_or(0) {
                    0 => visit(next, edges, state, stack, found),
                    1 => {
                        let start = stack.iter().position(|s| s == next).unwrap_or(0);
                        found.push(format!("{} -> {next}", stack[start..].join(" -> ")));
                    }
                    _ => {}
                }
            }
            stack.pop();
            state.insert(node.to_string(), 2);
        }
        let mut state = BTreeMap::new();
        let mut found = Vec::new();
        for a in edges.keys() {
            if !state.contains_key(a.as_str()) {
                visit(a, &edges, &mut state, &mut Vec::new(), &mut found);
            }
        }
        for cycle in found {
            problems.push(format!("in `{}`: {cycle}", parent.join("::")));
        }
    }
    problems
}

#[test]
fn no_import_cycle_between_sibling_modules() {
    for (krate, _) in LAYERS {
        let src = match *krate {
            "adaptive_los" => "src".to_string(),
            c => format!("crates/{c}/src"),
        };
        let graph = module_graph(&Path::new(ROOT).join(&src));
        assert!(
            graph.len() >= 3,
            "{src}: only {} modules found",
            graph.len()
        );
        let cycles = sibling_cycles(&graph);
        assert!(
            cycles.is_empty(),
            "{src}: import cycles:\n{}",
            cycles.join("\n")
        );
    }
}

/// `cargo metadata` of the workspace: package id -> name, and each
/// package's normal dependencies (ids), with every feature the tests build.
fn dependency_graph() -> (BTreeMap<String, String>, BTreeMap<String, Vec<String>>) {
    let out = std::process::Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1", "--offline", "--locked"])
        .args(["--features", "zenoh,security"])
        .current_dir(ROOT)
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).expect("metadata is JSON");
    let names = meta["packages"]
        .as_array()
        .expect("packages")
        .iter()
        .map(|p| {
            (
                p["id"].as_str().unwrap().to_string(),
                p["name"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let deps = meta["resolve"]["nodes"]
        .as_array()
        .expect("a resolve graph")
        .iter()
        .map(|n| {
            let normal = n["deps"]
                .as_array()
                .into_iter()
                .flatten()
                .filter(|d| {
                    d["dep_kinds"]
                        .as_array()
                        .into_iter()
                        .flatten()
                        .any(|k| k["kind"].is_null())
                })
                .map(|d| d["pkg"].as_str().unwrap().to_string())
                .collect();
            (n["id"].as_str().unwrap().to_string(), normal)
        })
        .collect();
    (names, deps)
}

#[test]
fn each_crate_depends_only_on_the_layers_below_it() {
    let (names, deps) = dependency_graph();
    let id_of = |name: &str| {
        names
            .iter()
            .find(|(_, n)| *n == name)
            .map(|(id, _)| id.clone())
            .unwrap_or_else(|| panic!("no package `{name}` in the workspace"))
    };
    let ours: BTreeSet<&str> = LAYERS.iter().map(|(c, _)| *c).collect();
    let mut problems = Vec::new();
    for (krate, allowed) in LAYERS {
        let id = id_of(krate);
        // Direct workspace dependencies.
        for d in &deps[&id] {
            let n = names[d].as_str();
            if ours.contains(n) && !allowed.contains(&n) {
                problems.push(format!("{krate} depends on {n} (may: {allowed:?})"));
            }
            if *krate == "adaptive_los" && SEAM_ONLY.contains(&n) {
                problems.push(format!(
                    "{krate} depends on {n} directly, not through adaptive_los_ros"
                ));
            }
        }
        // Everything it pulls in, by any path.
        let mut seen = BTreeSet::new();
        let mut todo = vec![id];
        while let Some(i) = todo.pop() {
            if seen.insert(i.clone()) {
                todo.extend(deps[&i].iter().cloned());
            }
        }
        for i in &seen {
            let n = names[i].as_str();
            if MIDDLEWARE_PACKAGES.contains(&n) && !MIDDLEWARE_CRATES.contains(krate) {
                problems.push(format!("{krate} pulls in {n}"));
            }
            if n == "plotters" && !PLOTTING_CRATES.contains(krate) {
                problems.push(format!("{krate} pulls in {n}"));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    // Every workspace member is in the table.
    for (id, n) in &names {
        if n.starts_with("adaptive_los") && deps.contains_key(id) {
            assert!(
                ours.contains(n.as_str()),
                "crate `{n}` is in no layer of LAYERS"
            );
        }
    }
}

#[test]
fn the_core_crate_depends_on_math_only() {
    let manifest =
        std::fs::read_to_string(Path::new(ROOT).join("crates/adaptive_los_core/Cargo.toml"))
            .expect("core manifest");
    let deps = manifest
        .split("[dependencies]")
        .nth(1)
        .expect("a [dependencies] table")
        .split("\n[")
        .next()
        .unwrap_or("");
    let names: Vec<&str> = deps
        .lines()
        .filter_map(|l| l.split('=').next())
        .map(str::trim)
        .filter(|n| !n.is_empty() && !n.starts_with('#'))
        .collect();
    assert!(names.contains(&"nalgebra"), "{names:?}");
    for n in &names {
        assert!(
            CORE_DEPENDENCIES.contains(n),
            "the core crate depends on `{n}`; allowed: {CORE_DEPENDENCIES:?}"
        );
    }
    // No ROS, async, CLI or plotting crate by any other name either.
    for f in [
        "ros2",
        "rustdds",
        "tokio",
        "clap",
        "plotters",
        "rayon",
        "indicatif",
    ] {
        assert!(!deps.contains(f), "core dependencies mention {f}");
    }
}

/// In a patched copy of a dependency (`crates/rustdds`, `crates/ros2-client`).
fn is_upstream(f: &Path) -> bool {
    ["crates/rustdds", "crates/ros2-client"]
        .iter()
        .any(|d| f.starts_with(Path::new(ROOT).join(d)))
}

#[test]
fn no_rust_file_is_longer_than_700_lines() {
    let mut files = Vec::new();
    for dir in ["src", "crates", "tests", "benches", "examples"] {
        rust_files(&Path::new(ROOT).join(dir), &mut files);
    }
    // The patched RustDDS and ros2-client are upstream's code, in
    // upstream's layout.
    files.retain(|f| !is_upstream(f));
    assert!(files.len() > 40);
    let long: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let n = std::fs::read_to_string(f).ok()?.lines().count();
            (n > MAX_LINES).then(|| format!("{}: {n} lines", f.display()))
        })
        .collect();
    assert!(
        long.is_empty(),
        "files over {MAX_LINES} lines:\n{}",
        long.join("\n")
    );
}

/// Files that may name a middleware backend's own types
/// (`ros2_client::dds::...`, `ros2_client::zenoh::...`, `rustdds`, `zenoh`):
/// the seam of the ROS plumbing's `middleware.rs` and what creates entities
/// under it. Everything else uses `adaptive_los_ros::{Context, Publisher,
/// Subscription, Server}`,
/// so each feature works on both backends. (A path in a string, a log
/// target, is no use of a type.)
const BACKEND_FILES: &[&str] = &[
    "crates/adaptive_los_ros/src/middleware.rs",
    "crates/adaptive_los_ros/src/endpoints.rs",
    "crates/adaptive_los_ros/src/context.rs",
    "crates/adaptive_los_ros/src/builder.rs",
    "crates/adaptive_los_ros/src/qos.rs",
    "crates/adaptive_los_ros/src/zenoh_session.rs",
];

#[test]
fn only_the_middleware_seam_names_a_backend() {
    let backend =
        Regex::new(r#"(^|[^"\w:])(ros2_client::(dds|zenoh)\b|rustdds::|zenoh::)"#).unwrap();
    let mut files = Vec::new();
    rust_files(&Path::new(ROOT).join("src"), &mut files);
    rust_files(&Path::new(ROOT).join("crates"), &mut files);
    files.retain(|f| !is_upstream(f));
    let mut problems = Vec::new();
    for f in &files {
        let rel = f
            .strip_prefix(ROOT)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if BACKEND_FILES.contains(&rel.as_str()) {
            continue;
        }
        let text = code(&std::fs::read_to_string(f).unwrap());
        for (i, line) in text.lines().enumerate() {
            if backend.is_match(line) {
                problems.push(format!("{rel}:{}: {}", i + 1, line.trim()));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "backend types outside the seam:\n{}",
        problems.join("\n")
    );
}

/// The checker finds what it must: a cycle planted in a tiny tree.
#[test]
fn the_cycle_check_sees_a_cycle() {
    let m = |s: &str| s.split("::").map(str::to_string).collect::<Vec<_>>();
    let mut graph = BTreeMap::new();
    graph.insert(m("a::x"), BTreeSet::from([m("a::y")]));
    graph.insert(m("a::y"), BTreeSet::from([m("a::z")]));
    graph.insert(m("a::z"), BTreeSet::from([m("a::x")]));
    graph.insert(m("a"), BTreeSet::new());
    let cycles = sibling_cycles(&graph);
    assert_eq!(cycles.len(), 1, "{cycles:?}");
    let refs = referenced_paths(&m("a::x"), "use super::{y, z::w};\nuse crate::b::c;");
    assert_eq!(refs, vec![m("a::y"), m("a::z::w"), m("b::c")]);
}
