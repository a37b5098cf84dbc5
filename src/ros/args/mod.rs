//! Standard ROS 2 command-line arguments, parsed here because `ros2-client`
//! does not.
//!
//! Everything between `--ros-args` and `--` (or the end) is ROS's; the rest
//! is kept, in order, for the program's own parser (e.g. clap):
//!
//! ```text
//! guidance_node --scenario s.yaml --ros-args -r __ns:=/vessel -p gain:=2.0 --params-file p.yaml -- --verbose
//! ```
//!
//! Supported inside `--ros-args`:
//!
//! | argument | meaning |
//! | --- | --- |
//! | `-p NAME:=VALUE`, `--param NAME:=VALUE` | parameter override, `VALUE` parsed as YAML |
//! | `--params-file FILE` | parameter file (see [`super::params_file`]) |
//! | `-r __ns:=/x`, `-r __node:=name` (`__name`) | namespace / node name |
//! | `-r FROM:=TO`, `--remap FROM:=TO` | topic remap; `node:FROM:=TO` only for that node |
//! | `--log-level [LOGGER:=]LEVEL` | kept in [`RosArgs::log_level`] |
//! | `--enable-rosout-logs`, `--disable-rosout-logs` | kept in [`RosArgs::rosout_logs`] |
//! | `--enable-stdout-logs`, `--disable-stdout-logs`, `--enable-external-lib-logs`, `--disable-external-lib-logs` | accepted, ignored |
//! | `--log-config-file F`, `--log-file-name F`, `-e`/`--enclave E` | accepted, ignored |
//!
//! Parameter precedence: all parameter files first (in command-line order;
//! within a file wildcard entries before exact ones), then every `-p`
//! override, so `-p` always wins. (`rcl` instead applies files and `-p` in
//! command-line order.)

use std::path::PathBuf;

use super::names::{self, NameError};
use super::param::{ParamValue, ParamValueError};
use super::params_file::{ParamsFile, ParamsFileError};

/// A problem with the ROS command-line arguments.
#[derive(Debug, thiserror::Error)]
pub enum ArgsError {
    /// An argument is not valid UTF-8.
    #[error("command-line argument {0:?} is not valid UTF-8")]
    NotUtf8(std::ffi::OsString),
    /// A flag that needs a value came last.
    #[error("ROS argument {flag} needs a value")]
    MissingValue {
        /// The flag.
        flag: String,
    },
    /// Something inside `--ros-args` that is not a ROS argument.
    #[error("unknown ROS argument {0:?} (put program arguments before --ros-args or after --)")]
    Unknown(String),
    /// A `-p` rule without `:=`.
    #[error("parameter override {0:?} must look like name:=value")]
    BadParamRule(String),
    /// A `-p` value that no parameter type can hold.
    #[error("parameter override {name:?}: {source}")]
    BadParamValue {
        /// Parameter name.
        name: String,
        /// Why.
        #[source]
        source: ParamValueError,
    },
    /// A `-r` rule that is malformed.
    #[error("remap rule {rule:?}: {reason}")]
    BadRemap {
        /// The rule as given.
        rule: String,
        /// Why.
        reason: String,
    },
    /// A parameter file problem.
    #[error(transparent)]
    ParamsFile(#[from] ParamsFileError),
    /// Node name, namespace or topic name invalid.
    #[error(transparent)]
    Name(#[from] NameError),
}

/// Where a parameter override came from.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamSource {
    /// A `--params-file`.
    File(PathBuf),
    /// A `-p` / `--param` argument.
    CommandLine,
}

/// One parameter override, in application order.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamOverride {
    /// Flattened parameter name (`los.lookahead`).
    pub name: String,
    /// The value.
    pub value: ParamValue,
    /// Its origin.
    pub source: ParamSource,
}

/// A topic remapping rule `from:=to`, as given (names are expanded when
/// matching, against the node's final name and namespace).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Remap {
    /// `Some(node)` for a `node:from:=to` rule that applies to one node only.
    pub node: Option<String>,
    /// Name to match.
    pub from: String,
    /// Replacement.
    pub to: String,
}

/// The result of parsing a command line.
#[derive(Debug, Clone, PartialEq)]
pub struct RosArgs {
    /// Node base name (`__node` remap, else the program's default).
    pub node_name: String,
    /// Normalised absolute namespace (`__ns` remap, else the default).
    pub namespace: String,
    /// Parameter overrides for this node, in application order: later ones
    /// win. See [`RosArgs::effective_params`].
    pub params: Vec<ParamOverride>,
    /// Topic remaps in command-line order (first match wins), only those
    /// that apply to this node.
    pub remaps: Vec<Remap>,
    /// `--log-level` values as given (`info`, `my_logger:=debug`).
    pub log_level: Vec<String>,
    /// `--enable-rosout-logs` (`Some(true)`) / `--disable-rosout-logs`.
    pub rosout_logs: Option<bool>,
    /// Arguments outside `--ros-args … --`, including `argv[0]`: hand these
    /// to clap (`Cli::parse_from(&args.rest)`).
    pub rest: Vec<String>,
}

/// Raw parse state before the node's identity is known.
#[derive(Default)]
struct Raw {
    files: Vec<(PathBuf, ParamsFile)>,
    cli_params: Vec<(Option<String>, String, ParamValue)>,
    remaps: Vec<Remap>,
    log_level: Vec<String>,
    rosout_logs: Option<bool>,
    rest: Vec<String>,
}

fn split_rule(rule: &str) -> Option<(&str, &str)> {
    rule.split_once(":=")
}

/// Split an optional `node:` prefix off the left side of a rule.
fn node_prefix(lhs: &str) -> (Option<&str>, &str) {
    match lhs.split_once(':') {
        Some((node, rest)) if !node.is_empty() => (Some(node), rest),
        _ => (None, lhs),
    }
}

impl RosArgs {
    /// Parse the process's own arguments (`std::env::args_os`).
    pub fn from_env(
        default_node_name: &str,
        default_namespace: &str,
    ) -> Result<RosArgs, ArgsError> {
        RosArgs::parse_os(std::env::args_os(), default_node_name, default_namespace)
    }

    /// Parse OS strings (rejecting non-UTF-8 ones).
    pub fn parse_os<I, S>(
        argv: I,
        default_node_name: &str,
        default_namespace: &str,
    ) -> Result<RosArgs, ArgsError>
    where
        I: IntoIterator<Item = S>,
        S: Into<std::ffi::OsString>,
    {
        let mut args = Vec::new();
        for a in argv {
            let a: std::ffi::OsString = a.into();
            match a.into_string() {
                Ok(s) => args.push(s),
                Err(bad) => return Err(ArgsError::NotUtf8(bad)),
            }
        }
        RosArgs::parse(args, default_node_name, default_namespace)
    }

    /// Parse `argv` (including `argv[0]`). `default_node_name` and
    /// `default_namespace` apply unless remapped by `__node` / `__ns`.
    /// Parameter files are read here.
    pub fn parse<I, S>(
        argv: I,
        default_node_name: &str,
        default_namespace: &str,
    ) -> Result<RosArgs, ArgsError>
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        let raw = parse_raw(argv.into_iter().map(Into::into))?;

        // Identity: node name and namespace (last applicable rule wins).
        names::validate_node_name(default_node_name)?;
        let mut node_name = default_node_name.to_string();
        let mut namespace = names::normalize_namespace(default_namespace)?;
        let applies = |r: &Remap| r.node.as_deref().is_none_or(|n| n == default_node_name);
        for r in raw.remaps.iter().filter(|r| applies(r)) {
            match r.from.as_str() {
                "__node" | "__name" => {
                    names::validate_node_name(&r.to)?;
                    node_name = r.to.clone();
                }
                "__ns" => namespace = names::normalize_namespace(&r.to)?,
                _ => {}
            }
        }
        let fqn = names::node_fqn(&namespace, &node_name);
        let node_matches = |n: &str| n == default_node_name || n == node_name || n == fqn;

        // Parameters: files first, then -p.
        let mut params = Vec::new();
        for (path, file) in &raw.files {
            for (name, value) in file.params_for(&fqn) {
                params.push(ParamOverride {
                    name,
                    value,
                    source: ParamSource::File(path.clone()),
                });
            }
        }
        for (node, name, value) in raw.cli_params {
            if node.as_deref().is_none_or(node_matches) {
                params.push(ParamOverride {
                    name,
                    value,
                    source: ParamSource::CommandLine,
                });
            }
        }

        // Topic remaps that apply to this node, checked now so errors show early.
        let mut remaps = Vec::new();
        for r in raw.remaps {
            if r.from.starts_with("__") || !r.node.as_deref().is_none_or(node_matches) {
                continue;
            }
            for side in [&r.from, &r.to] {
                names::expand_topic_name(side, &node_name, &namespace).map_err(|e| {
                    ArgsError::BadRemap {
                        rule: format!("{}:={}", r.from, r.to),
                        reason: e.to_string(),
                    }
                })?;
            }
            remaps.push(r);
        }

        Ok(RosArgs {
            node_name,
            namespace,
            params,
            remaps,
            log_level: raw.log_level,
            rosout_logs: raw.rosout_logs,
            rest: raw.rest,
        })
    }

    /// The node's fully qualified name, e.g. `/vessel/guidance`.
    pub fn fully_qualified_name(&self) -> String {
        names::node_fqn(&self.namespace, &self.node_name)
    }

    /// The final value of a parameter override (`None` when not overridden).
    pub fn param(&self, name: &str) -> Option<&ParamValue> {
        self.params
            .iter()
            .rev()
            .find(|p| p.name == name)
            .map(|p| &p.value)
    }

    /// The overrides with later ones applied over earlier ones, in order of
    /// first appearance.
    pub fn effective_params(&self) -> Vec<(String, ParamValue)> {
        let mut out: Vec<(String, ParamValue)> = Vec::new();
        for p in &self.params {
            match out.iter_mut().find(|(n, _)| *n == p.name) {
                Some(slot) => slot.1 = p.value.clone(),
                None => out.push((p.name.clone(), p.value.clone())),
            }
        }
        out
    }

    /// Resolve a topic name for this node: expand it to an absolute name
    /// (relative names go under the namespace, `~` is the node's private
    /// namespace), then apply the first matching remap rule.
    pub fn resolve_topic(&self, name: &str) -> Result<String, NameError> {
        let expanded = names::expand_topic_name(name, &self.node_name, &self.namespace)?;
        for r in &self.remaps {
            let from = names::expand_topic_name(&r.from, &self.node_name, &self.namespace)?;
            if from == expanded {
                return names::expand_topic_name(&r.to, &self.node_name, &self.namespace);
            }
        }
        Ok(expanded)
    }
}

fn parse_raw(argv: impl Iterator<Item = String>) -> Result<Raw, ArgsError> {
    let mut raw = Raw::default();
    let mut in_ros = false;
    let mut it = argv.peekable();
    while let Some(arg) = it.next() {
        if !in_ros {
            if arg == "--ros-args" {
                in_ros = true;
            } else {
                raw.rest.push(arg);
            }
            continue;
        }
        let mut value = |flag: &str| {
            it.next().ok_or_else(|| ArgsError::MissingValue {
                flag: flag.to_string(),
            })
        };
        match arg.as_str() {
            "--" => in_ros = false,
            "--ros-args" => {}
            "-p" | "--param" => {
                let rule = value(&arg)?;
                let (lhs, text) =
                    split_rule(&rule).ok_or_else(|| ArgsError::BadParamRule(rule.clone()))?;
                let (node, name) = node_prefix(lhs);
                if name.is_empty() {
                    return Err(ArgsError::BadParamRule(rule.clone()));
                }
                let v =
                    ParamValue::parse_yaml(text).map_err(|source| ArgsError::BadParamValue {
                        name: name.to_string(),
                        source,
                    })?;
                raw.cli_params
                    .push((node.map(str::to_string), name.to_string(), v));
            }
            "-r" | "--remap" => {
                let rule = value(&arg)?;
                let bad = |reason: &str| ArgsError::BadRemap {
                    rule: rule.clone(),
                    reason: reason.to_string(),
                };
                let (lhs, to) = split_rule(&rule).ok_or_else(|| bad("must look like from:=to"))?;
                let (node, from) = node_prefix(lhs);
                if from.is_empty() || to.is_empty() {
                    return Err(bad("empty side"));
                }
                if from.starts_with("__") && !matches!(from, "__ns" | "__node" | "__name") {
                    return Err(bad("unknown special name (only __ns, __node, __name)"));
                }
                raw.remaps.push(Remap {
                    node: node.map(str::to_string),
                    from: from.to_string(),
                    to: to.to_string(),
                });
            }
            "--params-file" => {
                let path = PathBuf::from(value(&arg)?);
                let file = ParamsFile::load(&path)?;
                raw.files.push((path, file));
            }
            "--log-level" => {
                let level = value(&arg)?;
                raw.log_level.push(level);
            }
            "--log-config-file" | "--log-file-name" | "-e" | "--enclave" => {
                value(&arg)?;
            }
            "--enable-rosout-logs" => raw.rosout_logs = Some(true),
            "--disable-rosout-logs" => raw.rosout_logs = Some(false),
            "--enable-stdout-logs"
            | "--disable-stdout-logs"
            | "--enable-external-lib-logs"
            | "--disable-external-lib-logs" => {}
            _ => return Err(ArgsError::Unknown(arg)),
        }
    }
    Ok(raw)
}

#[cfg(test)]
mod tests {
    use std::io::Write;

    use super::*;

    fn parse(args: &[&str]) -> RosArgs {
        RosArgs::parse(args.iter().copied(), "guidance", "/").unwrap()
    }

    fn parse_err(args: &[&str]) -> ArgsError {
        RosArgs::parse(args.iter().copied(), "guidance", "/").unwrap_err()
    }

    fn temp_yaml(text: &str) -> tempfile::NamedTempFile {
        let mut f = tempfile::NamedTempFile::new().unwrap();
        f.write_all(text.as_bytes()).unwrap();
        f
    }

    #[test]
    fn no_ros_args() {
        let a = parse(&["prog", "--scenario", "x.yaml"]);
        assert_eq!(a.node_name, "guidance");
        assert_eq!(a.namespace, "/");
        assert_eq!(a.fully_qualified_name(), "/guidance");
        assert_eq!(a.rest, ["prog", "--scenario", "x.yaml"]);
        assert!(a.params.is_empty() && a.remaps.is_empty());
    }

    #[test]
    fn splits_program_and_ros_args() {
        let a = parse(&[
            "prog",
            "--a",
            "--ros-args",
            "-p",
            "gain:=2.0",
            "--param",
            "n:=3",
            "--",
            "--b",
            "--",
            "--c",
        ]);
        assert_eq!(a.rest, ["prog", "--a", "--b", "--", "--c"]);
        assert_eq!(a.param("gain"), Some(&ParamValue::Double(2.0)));
        assert_eq!(a.param("n"), Some(&ParamValue::Integer(3)));
    }

    #[test]
    fn parameter_values_are_yaml() {
        let a = parse(&[
            "p",
            "--ros-args",
            "-p",
            "b:=true",
            "-p",
            "s:=hello",
            "-p",
            "q:='5'",
            "-p",
            "arr:=[1.0, 2.0]",
            "-p",
            "ia:=[1,2]",
            "-p",
            "e:=",
            "-p",
            "los.lookahead:=4.5",
        ]);
        assert_eq!(a.param("b"), Some(&ParamValue::Bool(true)));
        assert_eq!(a.param("s"), Some(&ParamValue::String("hello".into())));
        assert_eq!(a.param("q"), Some(&ParamValue::String("5".into())));
        assert_eq!(
            a.param("arr"),
            Some(&ParamValue::DoubleArray(vec![1.0, 2.0]))
        );
        assert_eq!(a.param("ia"), Some(&ParamValue::IntegerArray(vec![1, 2])));
        assert_eq!(a.param("e"), Some(&ParamValue::String(String::new())));
        assert_eq!(a.param("los.lookahead"), Some(&ParamValue::Double(4.5)));
    }

    #[test]
    fn node_and_namespace_remaps() {
        let a = parse(&[
            "p",
            "--ros-args",
            "-r",
            "__ns:=/vessel",
            "-r",
            "__node:=lead",
        ]);
        assert_eq!(a.node_name, "lead");
        assert_eq!(a.namespace, "/vessel");
        assert_eq!(a.fully_qualified_name(), "/vessel/lead");
        let b = parse(&[
            "p",
            "--ros-args",
            "--remap",
            "__name:=x",
            "-r",
            "__ns:=rel/",
        ]);
        assert_eq!(b.fully_qualified_name(), "/rel/x");
        // A node-specific rule for another node is ignored.
        let c = parse(&[
            "p",
            "--ros-args",
            "-r",
            "other:__node:=x",
            "-r",
            "guidance:__ns:=/g",
        ]);
        assert_eq!(c.fully_qualified_name(), "/g/guidance");
    }

    #[test]
    fn params_file_then_cli_overrides() {
        let f = temp_yaml(
            "/**:\n  ros__parameters:\n    gain: 1.0\n    use_sim_time: true\n\
             /vessel/guidance:\n  ros__parameters:\n    gain: 2.0\n    rate: 10\n",
        );
        let path = f.path().to_str().unwrap();
        let a = RosArgs::parse(
            [
                "p",
                "--ros-args",
                "-p",
                "gain:=3.0",
                "--params-file",
                path,
                "-r",
                "__ns:=/vessel",
            ],
            "guidance",
            "/",
        )
        .unwrap();
        // Files first (wildcard, then exact), then -p, even though -p came first.
        let names: Vec<(&str, &ParamSource)> = a
            .params
            .iter()
            .map(|p| (p.name.as_str(), &p.source))
            .collect();
        assert_eq!(names.len(), 5);
        assert_eq!(names[4], ("gain", &ParamSource::CommandLine));
        assert_eq!(a.param("gain"), Some(&ParamValue::Double(3.0)));
        assert_eq!(a.param("rate"), Some(&ParamValue::Integer(10)));
        assert_eq!(a.param("use_sim_time"), Some(&ParamValue::Bool(true)));
        assert_eq!(
            a.effective_params(),
            vec![
                ("gain".to_string(), ParamValue::Double(3.0)),
                ("use_sim_time".to_string(), ParamValue::Bool(true)),
                ("rate".to_string(), ParamValue::Integer(10)),
            ]
        );

        // In the root namespace only the wildcard entry applies.
        let b =
            RosArgs::parse(["p", "--ros-args", "--params-file", path], "guidance", "/").unwrap();
        assert_eq!(b.param("gain"), Some(&ParamValue::Double(1.0)));
        assert_eq!(b.param("rate"), None);
    }

    #[test]
    fn later_params_file_wins() {
        let f1 = temp_yaml("guidance:\n  ros__parameters:\n    a: 1\n    b: 1\n");
        let f2 = temp_yaml("/**:\n  ros__parameters:\n    a: 2\n");
        let a = RosArgs::parse(
            [
                "p",
                "--ros-args",
                "--params-file",
                f1.path().to_str().unwrap(),
                "--params-file",
                f2.path().to_str().unwrap(),
            ],
            "guidance",
            "/",
        )
        .unwrap();
        assert_eq!(a.param("a"), Some(&ParamValue::Integer(2)));
        assert_eq!(a.param("b"), Some(&ParamValue::Integer(1)));
    }

    #[test]
    fn topic_resolution_and_remaps() {
        let a = parse(&[
            "p",
            "--ros-args",
            "-r",
            "__ns:=/v",
            "-r",
            "in:=/global_in",
            "-r",
            "/abs/x:=y",
            "-r",
            "~/priv:=/p",
            "-r",
            "other:out:=/never",
        ]);
        assert_eq!(a.resolve_topic("in").unwrap(), "/global_in");
        assert_eq!(a.resolve_topic("/v/in").unwrap(), "/global_in");
        assert_eq!(a.resolve_topic("/abs/x").unwrap(), "/v/y");
        assert_eq!(a.resolve_topic("~/priv").unwrap(), "/p");
        assert_eq!(a.resolve_topic("/v/guidance/priv").unwrap(), "/p");
        assert_eq!(a.resolve_topic("out").unwrap(), "/v/out");
        assert_eq!(a.resolve_topic("/plain").unwrap(), "/plain");
        assert!(a.resolve_topic("bad//name").is_err());

        // First matching rule wins.
        let b = parse(&["p", "--ros-args", "-r", "x:=/first", "-r", "x:=/second"]);
        assert_eq!(b.resolve_topic("x").unwrap(), "/first");
        assert_eq!(b.resolve_topic("/x").unwrap(), "/first");
    }

    #[test]
    fn ignored_and_logging_flags() {
        let a = parse(&[
            "p",
            "--ros-args",
            "--log-level",
            "debug",
            "--disable-rosout-logs",
            "--enable-stdout-logs",
            "-e",
            "/enc",
            "--log-config-file",
            "f",
        ]);
        assert_eq!(a.log_level, ["debug"]);
        assert_eq!(a.rosout_logs, Some(false));
        assert_eq!(a.rest, ["p"]);
    }

    #[test]
    fn errors() {
        assert!(matches!(
            parse_err(&["p", "--ros-args", "-p"]),
            ArgsError::MissingValue { .. }
        ));
        assert!(matches!(
            parse_err(&["p", "--ros-args", "--bogus"]),
            ArgsError::Unknown(_)
        ));
        assert!(matches!(
            parse_err(&["p", "--ros-args", "-p", "gain=2"]),
            ArgsError::BadParamRule(_)
        ));
        assert!(matches!(
            parse_err(&["p", "--ros-args", "-p", ":=2"]),
            ArgsError::BadParamRule(_)
        ));
        assert!(matches!(
            parse_err(&["p", "--ros-args", "-p", "a:=[1, x]"]),
            ArgsError::BadParamValue { .. }
        ));
        assert!(matches!(
            parse_err(&["p", "--ros-args", "-r", "a=b"]),
            ArgsError::BadRemap { .. }
        ));
        assert!(matches!(
            parse_err(&["p", "--ros-args", "-r", "__foo:=b"]),
            ArgsError::BadRemap { .. }
        ));
        assert!(matches!(
            parse_err(&["p", "--ros-args", "-r", "a:=b//c"]),
            ArgsError::BadRemap { .. }
        ));
        assert!(matches!(
            parse_err(&["p", "--ros-args", "-r", "__node:=1x"]),
            ArgsError::Name(_)
        ));
        assert!(matches!(
            parse_err(&["p", "--ros-args", "-r", "__ns:=/a-b"]),
            ArgsError::Name(_)
        ));
        assert!(matches!(
            parse_err(&["p", "--ros-args", "--params-file", "/nonexistent.yaml"]),
            ArgsError::ParamsFile(_)
        ));
        let msg = parse_err(&["p", "--ros-args", "--bogus"]).to_string();
        assert!(msg.contains("--bogus"), "{msg}");
    }

    #[test]
    fn node_specific_param() {
        let a = parse(&["p", "--ros-args", "-p", "guidance:x:=1", "-p", "sim:y:=2"]);
        assert_eq!(a.param("x"), Some(&ParamValue::Integer(1)));
        assert_eq!(a.param("y"), None);
    }

    #[test]
    fn non_utf8_is_rejected() {
        use std::os::unix::ffi::OsStringExt;
        let bad = std::ffi::OsString::from_vec(vec![0x66, 0xff]);
        let e =
            RosArgs::parse_os([std::ffi::OsString::from("p"), bad], "guidance", "/").unwrap_err();
        assert!(matches!(e, ArgsError::NotUtf8(_)));
    }
}
