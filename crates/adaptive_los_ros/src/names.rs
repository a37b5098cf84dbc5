//! ROS 2 name validation and expansion (topic, namespace and node names).
//!
//! The rules follow the ROS 2 "Topic and Service name" design article, and
//! are a little stricter where `ros2-client` is stricter (it rejects repeated
//! underscores `__` in topic names).
//!
//! Always hand *absolute* names to `ros2-client`: it prefixes relative names
//! with the node namespace itself, and in the root namespace that yields a
//! malformed DDS topic name (`rt//name`). [`expand_topic_name`] produces
//! absolute names.

/// What is wrong with a name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("invalid {kind} {name:?}: {reason}")]
pub struct NameError {
    /// What kind of name ("topic name", "namespace", "node name").
    pub kind: &'static str,
    /// The offending name.
    pub name: String,
    /// Why it is invalid.
    pub reason: String,
}

fn err(kind: &'static str, name: &str, reason: impl Into<String>) -> NameError {
    NameError {
        kind,
        name: name.to_string(),
        reason: reason.into(),
    }
}

/// Check one `/`-separated token of a topic name or namespace.
fn check_token(kind: &'static str, whole: &str, tok: &str) -> Result<(), NameError> {
    if tok.is_empty() {
        return Err(err(kind, whole, "empty token (repeated or trailing '/')"));
    }
    if let Some(c) = tok
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '_'))
    {
        return Err(err(
            kind,
            whole,
            format!("character {c:?} not allowed (only A-Z a-z 0-9 _ and /)"),
        ));
    }
    if tok.starts_with(|c: char| c.is_ascii_digit()) {
        return Err(err(
            kind,
            whole,
            format!("token {tok:?} starts with a digit"),
        ));
    }
    if tok.contains("__") {
        return Err(err(
            kind,
            whole,
            "repeated underscores '__' are not allowed",
        ));
    }
    Ok(())
}

/// Validate a node base name (`[A-Za-z_][A-Za-z0-9_]*`).
pub fn validate_node_name(name: &str) -> Result<(), NameError> {
    const KIND: &str = "node name";
    let Some(first) = name.chars().next() else {
        return Err(err(KIND, name, "empty"));
    };
    if !(first.is_ascii_alphabetic() || first == '_') {
        return Err(err(KIND, name, "must start with a letter or '_'"));
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '_'))
    {
        return Err(err(KIND, name, format!("character {c:?} not allowed")));
    }
    Ok(())
}

/// Validate and normalise a namespace: a relative one gets a leading `/`, a
/// trailing `/` is removed (except for the root namespace `/`).
pub fn normalize_namespace(ns: &str) -> Result<String, NameError> {
    const KIND: &str = "namespace";
    let trimmed = ns.trim_end_matches('/');
    let body = trimmed.strip_prefix('/').unwrap_or(trimmed);
    if body.is_empty() {
        return Ok("/".to_string());
    }
    for tok in body.split('/') {
        check_token(KIND, ns, tok)?;
    }
    Ok(format!("/{body}"))
}

/// Validate a fully qualified (absolute) topic name such as `/a/b`.
pub fn validate_absolute_topic(name: &str) -> Result<(), NameError> {
    const KIND: &str = "topic name";
    let Some(body) = name.strip_prefix('/') else {
        return Err(err(KIND, name, "not absolute (must start with '/')"));
    };
    if body.is_empty() {
        return Err(err(KIND, name, "empty"));
    }
    for tok in body.split('/') {
        check_token(KIND, name, tok)?;
    }
    Ok(())
}

/// The fully qualified name of a node: `/ns/node`, or `/node` in the root
/// namespace. `namespace` must be normalised.
pub fn node_fqn(namespace: &str, node_name: &str) -> String {
    if namespace == "/" {
        format!("/{node_name}")
    } else {
        format!("{namespace}/{node_name}")
    }
}

/// Expand a topic name to an absolute one, as `rcl` does:
///
/// * `{node}` and `{ns}` / `{namespace}` substitutions,
/// * `~` / `~/x`: the node's private namespace (`/ns/node`, `/ns/node/x`),
/// * relative `x/y`: under the namespace (`/ns/x/y`),
/// * absolute `/x/y`: unchanged.
///
/// The result is validated. `namespace` must be normalised (see
/// [`normalize_namespace`]).
pub fn expand_topic_name(
    name: &str,
    node_name: &str,
    namespace: &str,
) -> Result<String, NameError> {
    const KIND: &str = "topic name";
    if name.is_empty() {
        return Err(err(KIND, name, "empty"));
    }
    let substituted = name
        .replace("{node}", node_name)
        .replace("{namespace}", namespace)
        .replace("{ns}", namespace);
    if substituted.contains('{') || substituted.contains('}') {
        return Err(err(
            KIND,
            name,
            "unknown substitution (only {node}, {ns}, {namespace})",
        ));
    }
    let private = node_fqn(namespace, node_name);
    let expanded = if substituted == "~" {
        private
    } else if let Some(rest) = substituted.strip_prefix("~/") {
        format!("{private}/{rest}")
    } else if substituted.starts_with('~') {
        return Err(err(KIND, name, "'~' must be followed by '/'"));
    } else if substituted.starts_with('/') {
        // Substituting "{ns}" = "/" at the front may produce "//x".
        let mut s = substituted.clone();
        while s.starts_with("//") {
            s.remove(0);
        }
        s
    } else {
        node_fqn(namespace, &substituted)
    };
    if expanded.ends_with('/') && expanded != "/" {
        return Err(err(KIND, name, "must not end with '/'"));
    }
    validate_absolute_topic(&expanded).map_err(|e| NameError {
        name: name.to_string(),
        reason: format!("expands to {expanded:?}: {}", e.reason),
        ..e
    })?;
    Ok(expanded)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn namespaces_are_normalised() {
        assert_eq!(normalize_namespace("/").unwrap(), "/");
        assert_eq!(normalize_namespace("").unwrap(), "/");
        assert_eq!(normalize_namespace("/a/b/").unwrap(), "/a/b");
        assert_eq!(normalize_namespace("a").unwrap(), "/a");
        assert!(normalize_namespace("/a//b").is_err());
        assert!(normalize_namespace("/1a").is_err());
        assert!(normalize_namespace("/a-b").is_err());
    }

    #[test]
    fn node_names() {
        assert!(validate_node_name("guidance_node").is_ok());
        assert!(validate_node_name("_x1").is_ok());
        assert!(validate_node_name("").is_err());
        assert!(validate_node_name("1x").is_err());
        assert!(validate_node_name("a/b").is_err());
    }

    #[test]
    fn expansion() {
        let e = |n: &str, ns: &str| expand_topic_name(n, "node", ns);
        assert_eq!(e("chatter", "/").unwrap(), "/chatter");
        assert_eq!(e("chatter", "/vessel").unwrap(), "/vessel/chatter");
        assert_eq!(e("a/b", "/vessel").unwrap(), "/vessel/a/b");
        assert_eq!(e("/abs", "/vessel").unwrap(), "/abs");
        assert_eq!(e("~", "/").unwrap(), "/node");
        assert_eq!(e("~/state", "/").unwrap(), "/node/state");
        assert_eq!(e("~/state", "/v").unwrap(), "/v/node/state");
        assert_eq!(e("{node}/x", "/v").unwrap(), "/v/node/x");
        assert_eq!(e("{ns}/x", "/").unwrap(), "/x");
        assert_eq!(e("{ns}/x", "/v").unwrap(), "/v/x");
        assert!(e("", "/").is_err());
        assert!(e("~x", "/").is_err());
        assert!(e("a//b", "/").is_err());
        assert!(e("a/", "/").is_err());
        assert!(e("9a", "/").is_err());
        assert!(e("a__b", "/").is_err());
        assert!(e("{foo}/a", "/").is_err());
        assert!(e("a b", "/").is_err());
    }

    #[test]
    fn fqn() {
        assert_eq!(node_fqn("/", "n"), "/n");
        assert_eq!(node_fqn("/a/b", "n"), "/a/b/n");
    }
}
