//! The architecture of docs/ARCHITECTURE.md, checked: the core crate's
//! dependencies, the root crate's layers, no import cycle between sibling
//! modules anywhere, and no Rust file over 700 lines.
//!
//! Reads the source as text: every `crate::a::b` and `super::a` path in a
//! file (comments and the trailing `#[cfg(test)]` module left out) is an
//! edge from the file's module to the module it names.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use regex::Regex;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Longest Rust file allowed, lines.
const MAX_LINES: usize = 700;

/// The root crate's top-level modules and the ones each may use. The core
/// crate is below all of them; `param` is the shared bottom of the
/// node logic and the ROS plumbing, which do not know each other.
const ROOT_LAYERS: &[(&str, &[&str])] = &[
    ("param", &[]),
    ("sim", &[]),
    ("analysis", &["sim"]),
    ("report", &["sim", "analysis"]),
    ("node", &["param", "sim"]),
    ("ros", &["param"]),
    ("shell", &["param", "sim", "node", "ros"]),
];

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
    for src in ["src", "crates/adaptive_los_core/src"] {
        let graph = module_graph(&Path::new(ROOT).join(src));
        assert!(
            graph.len() > 10,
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

#[test]
fn the_root_crate_keeps_its_layers() {
    let graph = module_graph(&Path::new(ROOT).join("src"));
    let allowed: BTreeMap<&str, &[&str]> = ROOT_LAYERS.iter().copied().collect();
    let mut problems = Vec::new();
    for (from, tos) in &graph {
        let Some(top) = from.first() else { continue };
        let ok = allowed
            .get(top.as_str())
            .unwrap_or_else(|| panic!("module `{top}` is in no layer of ROOT_LAYERS"));
        for to in tos {
            match to.first() {
                Some(t) if t != top && !ok.contains(&t.as_str()) => problems.push(format!(
                    "{} uses {} (a `{top}` module may use {ok:?})",
                    from.join("::"),
                    to.join("::")
                )),
                _ => {}
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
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

#[test]
fn no_rust_file_is_longer_than_700_lines() {
    let mut files = Vec::new();
    for dir in ["src", "crates", "tests", "benches", "examples"] {
        rust_files(&Path::new(ROOT).join(dir), &mut files);
    }
    // The patched RustDDS is upstream's code, in upstream's layout.
    files.retain(|f| !f.starts_with(Path::new(ROOT).join("crates/rustdds")));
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
/// the seam of `src/ros/middleware.rs` and what creates entities under it.
/// Everything else uses `ros::{Context, Publisher, Subscription, Server}`,
/// so each feature works on both backends. (A path in a string, a log
/// target, is no use of a type.)
const BACKEND_FILES: &[&str] = &[
    "src/ros/middleware.rs",
    "src/ros/endpoints.rs",
    "src/ros/context.rs",
    "src/ros/builder.rs",
    "src/ros/qos.rs",
    "src/ros/zenoh_session.rs",
];

#[test]
fn only_the_middleware_seam_names_a_backend() {
    let backend =
        Regex::new(r#"(^|[^"\w:])(ros2_client::(dds|zenoh)\b|rustdds::|zenoh::)"#).unwrap();
    let mut files = Vec::new();
    rust_files(&Path::new(ROOT).join("src"), &mut files);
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
