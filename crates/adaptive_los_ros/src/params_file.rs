//! ROS 2 parameter files (`--params-file FILE`).
//!
//! The standard format maps node names to `ros__parameters`:
//!
//! ```yaml
//! /**:                      # every node
//!   ros__parameters:
//!     use_sim_time: true
//! guidance:                 # the node /guidance (root namespace)
//!   ros__parameters:
//!     los:
//!       lookahead: 5.0      # nested maps flatten to "los.lookahead"
//! /vessel/sim:              # fully qualified: node "sim" in namespace /vessel
//!   ros__parameters:
//!     rate_hz: 50
//! /vessel:                  # namespaces may also be nested keys
//!   guidance:
//!     ros__parameters:
//!       gain: 2.0
//! ```
//!
//! As in `rcl`, a key without a leading `/` is absolute anyway (`guidance`
//! means `/guidance`, i.e. only a node in the root namespace). `*` matches
//! one name token (or part of one), `**` any number of tokens.
//!
//! Precedence, as in `rclcpp`: within a file, entries with wildcards apply
//! first and exact node names after them (so they win); a later file wins
//! over an earlier one.

use std::path::Path;

use serde_yaml_ng::Value as Yaml;

use super::param::{ParamValue, ParamValueError};

/// The key under which a node's parameters are listed.
pub const ROS_PARAMETERS_KEY: &str = "ros__parameters";

/// Why a parameter file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ParamsFileError {
    /// The file could not be read.
    #[error("cannot read parameter file {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not YAML.
    #[error("parameter file {origin}: invalid YAML: {reason}")]
    Yaml {
        /// File name (or other origin label).
        origin: String,
        /// Parser message.
        reason: String,
    },
    /// The YAML does not have the `node: ros__parameters: {...}` structure.
    #[error("parameter file {origin}: {reason}")]
    Structure {
        /// File name (or other origin label).
        origin: String,
        /// What is wrong, with the key path.
        reason: String,
    },
    /// A parameter has a value that no ROS parameter type can hold.
    #[error("parameter file {origin}: parameter {name:?}: {source}")]
    Value {
        /// File name (or other origin label).
        origin: String,
        /// Flattened parameter name.
        name: String,
        /// Value error.
        #[source]
        source: ParamValueError,
    },
}

/// The parameters that one file gives to the nodes that match one key.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamsEntry {
    /// Absolute node pattern, e.g. `/**`, `/guidance`, `/vessel/*`.
    pub node_pattern: String,
    /// Flattened `(name, value)` pairs, in file order.
    pub params: Vec<(String, ParamValue)>,
}

impl ParamsEntry {
    /// Does the pattern contain a wildcard?
    pub fn is_wildcard(&self) -> bool {
        self.node_pattern.contains('*')
    }

    /// Does this entry apply to the node with fully qualified name `fqn`?
    pub fn matches(&self, fqn: &str) -> bool {
        pattern_matches(&self.node_pattern, fqn)
    }
}

/// A parsed parameter file.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamsFile {
    /// Where it came from (file path, or a label for text).
    pub origin: String,
    /// Node entries in file order.
    pub entries: Vec<ParamsEntry>,
}

impl ParamsFile {
    /// Read and parse a file.
    pub fn load(path: &Path) -> Result<ParamsFile, ParamsFileError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ParamsFileError::Read {
            path: origin.clone(),
            source,
        })?;
        ParamsFile::parse(&text, &origin)
    }

    /// Parse YAML text; `origin` labels error messages.
    pub fn parse(text: &str, origin: &str) -> Result<ParamsFile, ParamsFileError> {
        let yaml: Yaml = serde_yaml_ng::from_str(text).map_err(|e| ParamsFileError::Yaml {
            origin: origin.to_string(),
            reason: e.to_string(),
        })?;
        let mut entries = Vec::new();
        match &yaml {
            // An empty file is allowed and gives nothing.
            Yaml::Null => {}
            Yaml::Mapping(map) => walk_nodes(map, &[], origin, &mut entries)?,
            _ => {
                return Err(structure(
                    origin,
                    "the top level must be a map of node names".to_string(),
                ))
            }
        }
        Ok(ParamsFile {
            origin: origin.to_string(),
            entries,
        })
    }

    /// The parameters of this file for node `fqn`, in application order
    /// (wildcard entries first, then exact ones; later entries win).
    pub fn params_for(&self, fqn: &str) -> Vec<(String, ParamValue)> {
        let wild = self.entries.iter().filter(|e| e.is_wildcard());
        let exact = self.entries.iter().filter(|e| !e.is_wildcard());
        wild.chain(exact)
            .filter(|e| e.matches(fqn))
            .flat_map(|e| e.params.iter().cloned())
            .collect()
    }
}

fn structure(origin: &str, reason: String) -> ParamsFileError {
    ParamsFileError::Structure {
        origin: origin.to_string(),
        reason,
    }
}

fn key_str<'a>(key: &'a Yaml, origin: &str, at: &str) -> Result<&'a str, ParamsFileError> {
    key.as_str()
        .ok_or_else(|| structure(origin, format!("non-string key {key:?} under {at:?}")))
}

fn path_label(tokens: &[String]) -> String {
    format!("/{}", tokens.join("/"))
}

/// Walk node/namespace keys until `ros__parameters`.
fn walk_nodes(
    map: &serde_yaml_ng::Mapping,
    prefix: &[String],
    origin: &str,
    out: &mut Vec<ParamsEntry>,
) -> Result<(), ParamsFileError> {
    for (key, value) in map {
        let key = key_str(key, origin, &path_label(prefix))?;
        if key == ROS_PARAMETERS_KEY {
            if prefix.is_empty() {
                return Err(structure(
                    origin,
                    format!("{ROS_PARAMETERS_KEY} must be under a node name"),
                ));
            }
            let pattern = path_label(prefix);
            let mut params = Vec::new();
            match value {
                Yaml::Mapping(pmap) => flatten_params(pmap, "", origin, &mut params)?,
                Yaml::Null => {}
                _ => {
                    return Err(structure(
                        origin,
                        format!("{pattern}: {ROS_PARAMETERS_KEY} must be a map"),
                    ))
                }
            }
            out.push(ParamsEntry {
                node_pattern: pattern,
                params,
            });
            continue;
        }
        let mut tokens = prefix.to_vec();
        let parts: Vec<&str> = key.trim_matches('/').split('/').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(structure(origin, format!("bad node name key {key:?}")));
        }
        tokens.extend(parts.iter().map(|s| s.to_string()));
        match value {
            Yaml::Mapping(sub) => walk_nodes(sub, &tokens, origin, out)?,
            _ => {
                return Err(structure(
                    origin,
                    format!(
                        "{}: expected a map containing {ROS_PARAMETERS_KEY}",
                        path_label(&tokens)
                    ),
                ))
            }
        }
    }
    Ok(())
}

/// Flatten nested parameter maps into dotted names.
fn flatten_params(
    map: &serde_yaml_ng::Mapping,
    prefix: &str,
    origin: &str,
    out: &mut Vec<(String, ParamValue)>,
) -> Result<(), ParamsFileError> {
    for (key, value) in map {
        let key = match key {
            Yaml::String(s) => s.clone(),
            // `1: x` is a valid YAML key; rcl does not accept it, neither do we.
            other => {
                return Err(structure(
                    origin,
                    format!("parameter key {other:?} under {prefix:?} is not a string"),
                ))
            }
        };
        let name = if prefix.is_empty() {
            key
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            Yaml::Mapping(sub) => flatten_params(sub, &name, origin, out)?,
            other => {
                let v = ParamValue::from_yaml(other).map_err(|source| ParamsFileError::Value {
                    origin: origin.to_string(),
                    name: name.clone(),
                    source,
                })?;
                out.push((name, v));
            }
        }
    }
    Ok(())
}

/// Match an absolute node pattern (`/**`, `/a/*`, `/a/node_*`) against an
/// absolute node name.
pub fn pattern_matches(pattern: &str, fqn: &str) -> bool {
    let pat: Vec<&str> = pattern.trim_matches('/').split('/').collect();
    let name: Vec<&str> = fqn.trim_matches('/').split('/').collect();
    tokens_match(&pat, &name)
}

fn tokens_match(pat: &[&str], name: &[&str]) -> bool {
    match pat.split_first() {
        None => name.is_empty(),
        Some((&"**", rest)) => (0..=name.len()).any(|skip| tokens_match(rest, &name[skip..])),
        Some((p, rest)) => match name.split_first() {
            Some((n, name_rest)) => glob(p, n) && tokens_match(rest, name_rest),
            None => false,
        },
    }
}

/// `*` matches any run of characters within one token.
fn glob(pat: &str, s: &str) -> bool {
    match pat.split_once('*') {
        None => pat == s,
        Some((head, tail)) => {
            let Some(after) = s.strip_prefix(head) else {
                return false;
            };
            (0..=after.len())
                .filter(|i| after.is_char_boundary(*i))
                .any(|i| glob(tail, &after[i..]))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = r#"
/**:
  ros__parameters:
    use_sim_time: true
    gain: 1.0
guidance:
  ros__parameters:
    gain: 2.5
    los:
      lookahead: 5.0
      radius: 10
    waypoints_x: [0.0, 100.0, 200.0]
    frame: "map"
    enabled: false
/vessel/sim:
  ros__parameters:
    rate_hz: 50
    names: [a, b]
/vessel:
  guidance:
    ros__parameters:
      gain: 3.0
/vessel/*:
  ros__parameters:
    in_vessel: true
"#;

    fn get<'a>(ps: &'a [(String, ParamValue)], name: &str) -> Option<&'a ParamValue> {
        ps.iter().rev().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    #[test]
    fn parses_standard_format() {
        let f = ParamsFile::parse(EXAMPLE, "example.yaml").unwrap();
        let patterns: Vec<&str> = f.entries.iter().map(|e| e.node_pattern.as_str()).collect();
        assert_eq!(
            patterns,
            [
                "/**",
                "/guidance",
                "/vessel/sim",
                "/vessel/guidance",
                "/vessel/*"
            ]
        );
        let g = &f.entries[1].params;
        assert_eq!(get(g, "los.lookahead"), Some(&ParamValue::Double(5.0)));
        assert_eq!(get(g, "los.radius"), Some(&ParamValue::Integer(10)));
        assert_eq!(
            get(g, "waypoints_x"),
            Some(&ParamValue::DoubleArray(vec![0.0, 100.0, 200.0]))
        );
        assert_eq!(get(g, "frame"), Some(&ParamValue::String("map".into())));
        assert_eq!(get(g, "enabled"), Some(&ParamValue::Bool(false)));
    }

    #[test]
    fn selects_and_orders_for_node() {
        let f = ParamsFile::parse(EXAMPLE, "example.yaml").unwrap();

        let root = f.params_for("/guidance");
        assert_eq!(get(&root, "use_sim_time"), Some(&ParamValue::Bool(true)));
        // The exact entry wins over the wildcard one.
        assert_eq!(get(&root, "gain"), Some(&ParamValue::Double(2.5)));
        assert_eq!(get(&root, "in_vessel"), None);

        let ns = f.params_for("/vessel/guidance");
        assert_eq!(get(&ns, "gain"), Some(&ParamValue::Double(3.0)));
        assert_eq!(get(&ns, "in_vessel"), Some(&ParamValue::Bool(true)));
        assert_eq!(get(&ns, "los.lookahead"), None);

        let sim = f.params_for("/vessel/sim");
        assert_eq!(get(&sim, "rate_hz"), Some(&ParamValue::Integer(50)));
        assert_eq!(get(&sim, "gain"), Some(&ParamValue::Double(1.0)));

        let other = f.params_for("/elsewhere/node");
        assert_eq!(other.len(), 2); // only the /** entry
    }

    #[test]
    fn wildcards() {
        assert!(pattern_matches("/**", "/a"));
        assert!(pattern_matches("/**", "/a/b/c"));
        assert!(pattern_matches("/**/c", "/c"));
        assert!(pattern_matches("/**/c", "/a/b/c"));
        assert!(!pattern_matches("/**/c", "/a/b/d"));
        assert!(pattern_matches("/*", "/a"));
        assert!(!pattern_matches("/*", "/a/b"));
        assert!(pattern_matches("/a/*", "/a/b"));
        assert!(pattern_matches("/a/node_*", "/a/node_1"));
        assert!(!pattern_matches("/a/node_*", "/a/other"));
        assert!(pattern_matches("/guidance", "/guidance"));
        assert!(!pattern_matches("/guidance", "/v/guidance"));
    }

    #[test]
    fn empty_and_null_sections() {
        assert!(ParamsFile::parse("", "e").unwrap().entries.is_empty());
        let f = ParamsFile::parse("n:\n  ros__parameters:\n", "e").unwrap();
        assert_eq!(f.entries.len(), 1);
        assert!(f.entries[0].params.is_empty());
    }

    #[test]
    fn structural_errors_are_reported() {
        let bad = [
            "ros__parameters: {a: 1}",
            "- a\n- b",
            "node: 3",
            "node:\n  ros__parameters: [1, 2]",
            "node:\n  ros__parameters:\n    a: [1, x]",
            "node:\n  ros__parameters:\n    a: ~",
            "node:\n  ros__parameters:\n    a: [",
        ];
        for text in bad {
            assert!(
                ParamsFile::parse(text, "bad.yaml").is_err(),
                "accepted: {text}"
            );
        }
        let e = ParamsFile::parse("node:\n  ros__parameters:\n    a: ~", "bad.yaml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.yaml") && e.contains("\"a\""), "{e}");
    }

    #[test]
    fn missing_file_is_an_error() {
        let e = ParamsFile::load(Path::new("/nonexistent/params.yaml")).unwrap_err();
        assert!(matches!(e, ParamsFileError::Read { .. }));
    }
}
