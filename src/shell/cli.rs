//! What a node binary does before it touches DDS: the ROS arguments, its
//! own `--help` and `--version` (which print and exit before any socket
//! exists), and the console: `RUST_LOG`, `--log-level` as `rcl` reads it,
//! and two harmless upstream messages demoted to DEBUG.

use std::collections::HashMap;
use std::io::Write as _;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use log::{Level, LevelFilter, Log, Metadata, Record};

use super::topics::{self, TopicSpec};
use super::NodeError;
use adaptive_los_params::{render_help, wrap_text, ParamTable, USE_SIM_TIME_DESCRIPTION};
use adaptive_los_ros::log_targets::{self, is_harmless};
use adaptive_los_ros::RosArgs;

/// Default `RUST_LOG` filter of the nodes: our events at INFO, the
/// middleware's only when something is wrong
/// ([`log_targets::MIDDLEWARE_DEFAULT`]).
pub fn default_log_filter() -> String {
    format!("info,{}", log_targets::MIDDLEWARE_DEFAULT)
}

/// What a node binary says about itself in `--help`.
pub struct NodeHelp {
    /// Binary name.
    pub binary: &'static str,
    /// Default node name.
    pub node: &'static str,
    /// One paragraph on what it does.
    pub about: &'static str,
    /// Its topics.
    pub topics: &'static [TopicSpec],
    /// Its services, one per line (besides the parameter services).
    pub services: &'static str,
}

/// What the command line asks for.
pub enum Start {
    /// Help or version was printed: exit 0.
    Printed,
    /// Run the node.
    Run(RosArgs),
    /// Run one node per `--fleet` name in this process, each with its own
    /// arguments ([`RosArgs::parse_member`]), in the given order.
    Fleet(Vec<RosArgs>),
}

/// Most nodes one `--fleet` hosts: a typo such as a pasted file must not
/// start thousands of nodes.
pub const MAX_FLEET: usize = 1000;

/// The names of `--fleet a,b,c`: each one namespace token (checked when
/// parsed as a member), none twice, at least one.
fn fleet_names(list: &str) -> Result<Vec<String>, NodeError> {
    let names: Vec<String> = list.split(',').map(|n| n.trim().to_string()).collect();
    if names.iter().any(String::is_empty) {
        return Err(NodeError::Usage(format!(
            "--fleet {list:?}: an empty name (give NAME,NAME,... without blanks between commas)"
        )));
    }
    if names.len() > MAX_FLEET {
        return Err(NodeError::Usage(format!(
            "--fleet: {} names, at most {MAX_FLEET} nodes in one process",
            names.len()
        )));
    }
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(NodeError::Usage(format!("--fleet: {n:?} is named twice")));
        }
    }
    Ok(names)
}

const ROS_ARGS_HELP: &str = "\
ROS arguments (after --ros-args, up to --):
  -p, --param NAME:=VALUE        set a parameter (VALUE is YAML: 5.0, true, [1.0, 2.0], text)
  --params-file FILE             parameters from a file (`node: ros__parameters:`, /** wildcards)
  -r, --remap FROM:=TO           remap a topic name; -r __ns:=/boat7 sets the namespace,
                                 -r __node:=NAME the node name
  --log-level [LOGGER:=]LEVEL    debug, info, warn, error or fatal; LOGGER is the node's
                                 (NAMESPACE.NODE, e.g. vessel.los_guidance), rustdds or ros2_client
  --enable-rosout-logs, --disable-rosout-logs
  -e, --enclave NAME             SROS2 enclave (default /; ROS_SECURITY_ENCLAVE_OVERRIDE wins)
  accepted and ignored: --enable-/--disable-stdout-logs, --enable-/--disable-external-lib-logs,
  --log-config-file FILE, --log-file-name NAME

Environment: ROS_DOMAIN_ID (default 0), ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST or
ROS_LOCALHOST_ONLY=1 (loopback only), ROS_AUTOMATIC_DISCOVERY_RANGE=OFF (no discovery at
all), RUST_LOG (console filter); RMW_IMPLEMENTATION
(rmw_zenoh_cpp for Zenoh, `zenoh` feature); ROS_SECURITY_ENABLE=true, ROS_SECURITY_KEYSTORE,
ROS_SECURITY_STRATEGY=Enforce|Permissive (SROS2, `security` feature).
";

/// The full `--help` text of a node whose configuration is `C`.
pub fn help_text<C: ParamTable>(h: &NodeHelp) -> String {
    let paragraph = |text: &str| wrap_text(text, 88).join("\n");
    format!(
        "{about}\n\n\
         Usage: {binary} [-h | --help] [-V | --version] [--fleet NAME,NAME,...] [--ros-args ROS_ARGUMENTS...]\n\n\
         {fleet}\n\n\
         {ROS_ARGS_HELP}\n\
         Topics (relative names resolve under the namespace, /vessel by default; node {node}):\n\
         {topics}\n\
         {services}\n\n\
         Parameters (every one also in `describe_parameters`):\n{params}\
         \x20 use_sim_time (bool; default false)\n      {USE_SIM_TIME_DESCRIPTION}\n",
        about = paragraph(&format!(
            "{} {}: {}",
            h.binary,
            env!("CARGO_PKG_VERSION"),
            h.about
        )),
        binary = h.binary,
        node = h.node,
        fleet = paragraph(&format!(
            "--fleet NAME,NAME,...: one {node} node per name in this process, as a component \
             container hosts them, sharing one participant: node NAME/{node} in namespace /NAME \
             (under the -r __ns:= namespace if one is given), each with its own parameters \
             (a params file's /**/{node} section for all, /NAME/{node} for one), remaps \
             (/NAME/{node}:FROM:=TO), services and diagnostics; one node that fails or panics \
             stops alone. At most {MAX_FLEET} names.",
            node = h.node
        )),
        topics = topics::help(h.topics),
        services = paragraph(&format!("Services (under the node's name): {}", h.services)),
        params = render_help::<C>(),
    )
}

/// Parses the command line. `-h`/`--help` and `-V`/`--version` print and
/// end the start (nothing else is created); any other program argument is
/// an error.
///
/// # Errors
/// Malformed ROS arguments, or an unknown program argument (exit code 2).
pub fn parse<C: ParamTable, I: IntoIterator<Item = String>>(
    argv: I,
    help: &NodeHelp,
    namespace: &str,
) -> Result<Start, NodeError> {
    let argv: Vec<String> = argv.into_iter().collect();
    let args = RosArgs::parse(argv.iter().cloned(), help.node, namespace)?;
    // The first program argument decides: help, version, a fleet, or an
    // error.
    let fleet = match args.rest.get(1).map(String::as_str) {
        None => return Ok(Start::Run(args)),
        Some("-h" | "--help") => {
            print_stdout(&help_text::<C>(help));
            return Ok(Start::Printed);
        }
        Some("-V" | "--version") => {
            print_stdout(&format!("{} {}\n", help.binary, env!("CARGO_PKG_VERSION")));
            return Ok(Start::Printed);
        }
        Some("--fleet") => match args.rest.get(2) {
            Some(list) => (list.clone(), 3),
            None => return Err(NodeError::Usage("--fleet needs NAME,NAME,...".to_string())),
        },
        Some(a) if a.starts_with("--fleet=") => (a["--fleet=".len()..].to_string(), 2),
        Some(other) => {
            return Err(NodeError::Usage(format!(
                "unknown argument `{other}` (ROS arguments go after --ros-args; see --help)"
            )))
        }
    };
    let (list, used) = fleet;
    if let Some(other) = args.rest.get(used) {
        return Err(NodeError::Usage(format!(
            "unknown argument `{other}` after --fleet (ROS arguments go after --ros-args; see --help)"
        )));
    }
    let members = fleet_names(&list)?
        .iter()
        .map(|name| RosArgs::parse_member(argv.iter().cloned(), help.node, name))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Start::Fleet(members))
}

fn print_stdout(text: &str) {
    // A closed pipe (`--help | head`) is not an error worth reporting.
    let _ = std::io::stdout().write_all(text.as_bytes());
}

/// The log levels `--log-level` asked for.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LogLevels {
    /// The node's own level (`--log-level LEVEL` or `NODE_LOGGER:=LEVEL`):
    /// the console filter of this program and what reaches `/rosout`.
    pub node: Option<LevelFilter>,
    /// Levels of the middleware's loggers (`rustdds`, `ros2_client`).
    pub middleware: Vec<(&'static str, LevelFilter)>,
}

impl LogLevels {
    /// Adds the levels of another node of this process (a fleet member):
    /// the console is the process's, so the most verbose level asked for
    /// any node is the level of all.
    pub fn merge(&mut self, other: LogLevels) {
        self.node = match (self.node, other.node) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
        for m in other.middleware {
            if !self.middleware.contains(&m) {
                self.middleware.push(m);
            }
        }
    }
}

/// An `rcl` severity name as a `log` filter (`fatal` is an error: `log`
/// has no higher level).
fn level(name: &str) -> Option<LevelFilter> {
    Some(match name.to_ascii_lowercase().as_str() {
        "debug" => LevelFilter::Debug,
        "info" => LevelFilter::Info,
        "warn" | "warning" => LevelFilter::Warn,
        "error" | "fatal" => LevelFilter::Error,
        _ => return None,
    })
}

/// Reads `--log-level` values (`info`, `vessel.los_guidance:=debug`,
/// `rustdds:=warn`). Loggers this program does not have are ignored, as
/// `rcl` ignores loggers that never log.
///
/// # Errors
/// A level that is not debug, info, warn, error or fatal.
pub fn log_levels(given: &[String], node_logger: &str) -> Result<LogLevels, NodeError> {
    let mut out = LogLevels::default();
    for g in given {
        let (logger, lvl) = match g.split_once(":=") {
            Some((l, v)) => (Some(l), v),
            None => (None, g.as_str()),
        };
        let lvl = level(lvl).ok_or_else(|| {
            NodeError::Usage(format!(
                "--log-level {g}: the level must be debug, info, warn, error or fatal"
            ))
        })?;
        match logger {
            None => out.node = Some(lvl),
            Some(l) if l == node_logger => out.node = Some(lvl),
            Some(l) => {
                if let Some(m) = log_targets::MIDDLEWARE.iter().find(|m| **m == l) {
                    out.middleware.push((m, lvl));
                }
            }
        }
    }
    Ok(out)
}

/// The console filter: `RUST_LOG` or [`default_log_filter`], then what
/// `--log-level` asked for.
pub fn filter_spec(levels: &LogLevels) -> String {
    let mut spec = std::env::var("RUST_LOG").unwrap_or_else(|_| default_log_filter());
    if let Some(l) = levels.node {
        for target in ["adaptive_los", "adaptive_los_core"] {
            spec.push_str(&format!(",{target}={l}"));
        }
    }
    for (target, l) in &levels.middleware {
        spec.push_str(&format!(",{target}={l}"));
    }
    // Span notices are never wanted, whatever RUST_LOG says, unless it
    // names them itself.
    if !spec.contains(log_targets::SPAN_NOTICES) {
        spec.push_str(&format!(",{}=off", log_targets::SPAN_NOTICES));
    }
    spec
}

/// Upstream WARN and ERROR lines from one call site are printed at most
/// once per this many seconds: ros2-client warns once per message about a
/// stamp with nanosec >= 10^9, 1000 lines a second at 1 kHz.
pub const UPSTREAM_LOG_PERIOD_S: f64 = 5.0;

/// Upstream log lines suppressed so far (the guidance node's diagnostics
/// show it as `upstream_log_lines_suppressed`).
pub static UPSTREAM_SUPPRESSED: AtomicU64 = AtomicU64::new(0);

/// Per call site: when its window began and how many lines it suppressed.
#[derive(Debug, Default)]
pub struct FloodLimiter {
    sites: HashMap<(String, u32), (f64, u64)>,
}

impl FloodLimiter {
    /// Whether a line from `site` at `now_s` is printed, and how many
    /// lines of that site were suppressed since the last printed one.
    pub fn admit(&mut self, site: (&str, u32), now_s: f64) -> Option<u64> {
        match self.sites.get_mut(&(site.0.to_string(), site.1)) {
            Some((start, suppressed)) if now_s - *start < UPSTREAM_LOG_PERIOD_S => {
                *suppressed += 1;
                None
            }
            Some(window) => {
                let n = window.1;
                *window = (now_s, 0);
                Some(n)
            }
            None => {
                self.sites.insert((site.0.to_string(), site.1), (now_s, 0));
                Some(0)
            }
        }
    }
}

/// The console logger: `env_logger` with the middleware's harmless messages
/// ([`is_harmless`]) demoted and
/// upstream floods limited ([`FloodLimiter`]).
struct Quiet {
    inner: env_logger::Logger,
    flood: Mutex<FloodLimiter>,
    started: std::time::Instant,
}

impl Quiet {
    /// Prints `record`, or counts it if its upstream call site is flooding.
    fn log_limited(&self, record: &Record<'_>) {
        let upstream = !record.target().starts_with("adaptive_los");
        if !upstream || record.level() > Level::Warn {
            self.inner.log(record);
            return;
        }
        let site = (
            record.file().unwrap_or(record.target()),
            record.line().unwrap_or(0),
        );
        let now_s = self.started.elapsed().as_secs_f64();
        let admitted = self
            .flood
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .admit(site, now_s);
        match admitted {
            None => {
                UPSTREAM_SUPPRESSED.fetch_add(1, Ordering::Relaxed);
            }
            Some(0) => self.inner.log(record),
            Some(n) => self.inner.log(
                &Record::builder()
                    .metadata(record.metadata().clone())
                    .args(format_args!(
                        "{} ({n} more like this suppressed in the last {UPSTREAM_LOG_PERIOD_S} s)",
                        record.args()
                    ))
                    .module_path(record.module_path())
                    .file(record.file())
                    .line(record.line())
                    .build(),
            ),
        }
    }
}

impl Log for Quiet {
    fn enabled(&self, metadata: &Metadata<'_>) -> bool {
        self.inner.enabled(metadata)
    }

    fn log(&self, record: &Record<'_>) {
        if record.level() <= Level::Info {
            let text = record.args().to_string();
            if is_harmless(record.target(), &text) {
                let demoted = Metadata::builder()
                    .level(Level::Debug)
                    .target(record.target())
                    .build();
                if self.inner.enabled(&demoted) {
                    self.inner.log(
                        &Record::builder()
                            .metadata(demoted)
                            .args(format_args!("{text}"))
                            .module_path(record.module_path())
                            .file(record.file())
                            .line(record.line())
                            .build(),
                    );
                }
                return;
            }
        }
        self.log_limited(record);
    }

    fn flush(&self) {
        self.inner.flush();
    }
}

/// Installs the console logger (once; later calls keep the first).
pub fn init_logging(levels: &LogLevels) {
    let logger = env_logger::Builder::new()
        .parse_filters(&filter_spec(levels))
        .build();
    let max = logger.filter();
    let quiet = Quiet {
        inner: logger,
        flood: Mutex::new(FloodLimiter::default()),
        started: std::time::Instant::now(),
    };
    if log::set_boxed_logger(Box::new(quiet)).is_ok() {
        log::set_max_level(max);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_upstream_flood_prints_one_line_per_period_with_the_count() {
        let mut f = FloodLimiter::default();
        let site = ("builtin_interfaces.rs", 99);
        assert_eq!(f.admit(site, 0.0), Some(0));
        // 1 kHz for 12 s: one line at 0, 5 and 10 s.
        let printed: Vec<u64> = (1..12_000)
            .filter_map(|k| f.admit(site, k as f64 * 1e-3))
            .collect();
        assert_eq!(printed, vec![4999, 4999]);
        // Another site is not held back by the first.
        assert_eq!(f.admit(("other.rs", 1), 11.0), Some(0));
    }

    /// The zenoh feature makes `tracing` log every span: ros2-client's
    /// `rosout_raw` span came out as an ERROR line per log line.
    #[test]
    fn span_notices_are_off_by_default_and_the_rest_is_not() {
        let levels = LogLevels {
            node: Some(LevelFilter::Debug),
            middleware: Vec::new(),
        };
        let spec = filter_spec(&levels);
        let logger = env_logger::Builder::new().parse_filters(&spec).build();
        let at = |target: &str, level: Level| {
            logger.enabled(&Metadata::builder().target(target).level(level).build())
        };
        assert!(!at("tracing::span", Level::Error), "{spec}");
        assert!(at("rustdds::dds", Level::Error), "{spec}");
        assert!(at("adaptive_los::shell", Level::Debug), "{spec}");
    }

    #[test]
    fn log_levels_as_rcl_reads_them() {
        let l = log_levels(
            &[
                "warn".into(),
                "vessel.los_guidance:=DEBUG".into(),
                "rustdds:=info".into(),
                "someone_else:=debug".into(),
            ],
            "vessel.los_guidance",
        )
        .unwrap();
        assert_eq!(l.node, Some(LevelFilter::Debug));
        assert_eq!(l.middleware, vec![("rustdds", LevelFilter::Info)]);
        assert!(log_levels(&["loud".into()], "n").is_err());
        assert_eq!(
            log_levels(&["fatal".into()], "n").unwrap().node,
            Some(LevelFilter::Error)
        );
    }
}
