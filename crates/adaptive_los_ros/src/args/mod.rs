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
//! | `-e`/`--enclave E` | the SROS2 enclave ([`RosArgs::enclave`]; `ROS_SECURITY_ENCLAVE_OVERRIDE` wins) |
//! | `--log-config-file F`, `--log-file-name F` | accepted, ignored |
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
    /// A `--fleet` member name that is not one namespace token.
    #[error("fleet member {name:?}: {source}")]
    FleetMember {
        /// The name as given.
        name: String,
        /// Why.
        #[source]
        source: NameError,
    },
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
    /// `--enclave`: the SROS2 enclave (the last one given), checked when
    /// the context is made ([`super::security`]).
    pub enclave: Option<String>,
    /// Arguments outside `--ros-args … --`, including `argv[0]`: hand these
    /// to clap (`Cli::parse_from(&args.rest)`).
    pub rest: Vec<String>,
}

/// Where a node's namespace comes from when no `__ns` remap names it.
#[derive(Clone, Copy)]
enum Namespace<'a> {
    /// The program's default, replaced by `__ns`.
    Default(&'a str),
    /// A fleet member's name, under `__ns` (or `/`).
    Member(&'a str),
}

/// Raw parse state before the node's identity is known.
#[derive(Default)]
struct Raw {
    files: Vec<(PathBuf, ParamsFile)>,
    cli_params: Vec<(Option<String>, String, ParamValue)>,
    remaps: Vec<Remap>,
    log_level: Vec<String>,
    rosout_logs: Option<bool>,
    enclave: Option<String>,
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
        RosArgs::parse_as(
            argv,
            default_node_name,
            Namespace::Default(default_namespace),
        )
    }

    /// [`RosArgs::parse`] for one node of several in a process (a fleet,
    /// as a component container hosts them): its namespace is `member`
    /// under the namespace `-r __ns:=` gives, or under the root namespace
    /// without one (`/boat2`, or `/fleet/boat2` with `-r __ns:=/fleet`).
    /// Parameter files, `-p`, remaps and `--log-level` then select the
    /// node by that name, as for a node of its own.
    ///
    /// # Errors
    /// As [`RosArgs::parse`], and a `member` that is not one namespace
    /// token (letters, digits, `_`; not starting with a digit).
    pub fn parse_member<I, S>(
        argv: I,
        default_node_name: &str,
        member: &str,
    ) -> Result<RosArgs, ArgsError>
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        names::validate_node_name(member).map_err(|source| ArgsError::FleetMember {
            name: member.to_string(),
            source,
        })?;
        RosArgs::parse_as(argv, default_node_name, Namespace::Member(member))
    }

    fn parse_as<I, S>(
        argv: I,
        default_node_name: &str,
        default_namespace: Namespace<'_>,
    ) -> Result<RosArgs, ArgsError>
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        let raw = parse_raw(argv.into_iter().map(Into::into))?;

        // Identity: node name and namespace (last applicable rule wins).
        names::validate_node_name(default_node_name)?;
        let mut node_name = default_node_name.to_string();
        let mut namespace = names::normalize_namespace(match default_namespace {
            Namespace::Default(ns) => ns,
            Namespace::Member(_) => "/",
        })?;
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
        if let Namespace::Member(member) = default_namespace {
            namespace = names::normalize_namespace(&names::node_fqn(&namespace, member))?;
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
            enclave: raw.enclave,
            rest: raw.rest,
        })
    }

    /// The node's logger name as `rcl` forms it: the namespace's segments
    /// and the node name joined by dots (`vessel.los_guidance`; in the root
    /// namespace just the node name). `/rosout` carries it, and
    /// `--log-level NAME:=LEVEL` selects it.
    pub fn logger_name(&self) -> String {
        self.namespace
            .split('/')
            .filter(|s| !s.is_empty())
            .chain(std::iter::once(self.node_name.as_str()))
            .collect::<Vec<_>>()
            .join(".")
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
            "-e" | "--enclave" => raw.enclave = Some(value(&arg)?),
            "--log-config-file" | "--log-file-name" => {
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
mod tests;
