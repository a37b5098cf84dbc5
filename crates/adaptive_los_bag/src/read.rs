//! Reading a rosbag2 recording of the nodes' topics: which files, which
//! channels are which topic, and the decoded messages in the one convention
//! inside (local NED, radians, body FRD), converted by each message's
//! `frame_id` with the nodes' frame rule (topics.yaml `frames.rule`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use adaptive_los_core::angle::wrap_to_pi;
use serde::Deserialize;

use crate::cdr::{
    decode, Float64, Header, Path as PathMsg, PointStamped, TwistStamped, Vector3Stamped,
};
use crate::topics::Topic;
use crate::BagError;

/// One decoded message: when it was logged, its header stamp when it has
/// one, and its value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timed<T> {
    /// Log time (the recorder's receive time, or simulated time in files
    /// `simulate --mcap` writes), ns.
    pub log_ns: u64,
    /// Header stamp, s; `None` for a message without a header.
    pub stamp_s: Option<f64>,
    /// The value.
    pub value: T,
}

/// A topic of the recording and what the reader made of it.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicUse {
    /// Full topic name.
    pub name: String,
    /// Its type, `package/msg/Type`.
    pub type_name: String,
    /// Messages recorded on it.
    pub messages: u64,
    /// What it was read as; `None` when it was not used.
    pub used_as: Option<Topic>,
    /// Why it was not used, or what went wrong decoding it.
    pub note: Option<String>,
}

/// A recording, decoded. Series are in log-time order; positions and
/// vectors are (North, East), headings and directions NED radians, body
/// velocities (ur, vr) FRD, tracking errors (xe, ye) with ye to starboard.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recording {
    /// The path given.
    pub path: PathBuf,
    /// The MCAP files read.
    pub files: Vec<PathBuf>,
    /// Every topic in the files.
    pub topics: Vec<TopicUse>,
    /// What could not be used, one sentence each.
    pub warnings: Vec<String>,
    /// Messages in the files (all topics).
    pub messages: u64,
    /// First and last log time, ns.
    pub log_span_ns: (u64, u64),
    /// The guidance outputs were in ENU (`output_frame:=enu`, frame `map`)
    /// and were converted.
    pub outputs_enu: bool,
    /// nav/position.
    pub position: Vec<Timed<[f64; 2]>>,
    /// nav/heading.
    pub heading: Vec<Timed<f64>>,
    /// nav/relative_velocity.
    pub relative_velocity: Vec<Timed<[f64; 2]>>,
    /// guidance/heading_ref.
    pub heading_ref: Vec<Timed<f64>>,
    /// guidance/surge_ref.
    pub surge_ref: Vec<Timed<f64>>,
    /// guidance/tracking_error.
    pub tracking_error: Vec<Timed<[f64; 2]>>,
    /// guidance/current/speed.
    pub current_speed: Vec<Timed<f64>>,
    /// guidance/current/direction.
    pub current_direction: Vec<Timed<f64>>,
    /// guidance/current/velocity.
    pub current_velocity: Vec<Timed<[f64; 2]>>,
    /// sim/current_truth.
    pub current_truth: Vec<Timed<[f64; 2]>>,
    /// The waypoints (North, East) of the last guidance/path.
    pub path_ne: Option<Vec<[f64; 2]>>,
}

#[derive(Deserialize)]
struct MetadataFile {
    rosbag2_bagfile_information: BagInfo,
}

#[derive(Deserialize)]
struct BagInfo {
    #[serde(default)]
    storage_identifier: String,
    #[serde(default)]
    relative_file_paths: Vec<String>,
    #[serde(default)]
    compression_mode: String,
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> BagError + '_ {
    move |source| BagError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The MCAP files of a recording: those `metadata.yaml` lists for a
/// rosbag2 folder (every `.mcap` in it, in name order, when it has none),
/// or the file itself.
///
/// # Errors
/// The path cannot be read, its metadata says another storage (sqlite3) or
/// file/message compression, or a listed file is missing.
pub fn bag_files(path: &Path) -> Result<Vec<PathBuf>, BagError> {
    let not_a_bag = |reason: String| BagError::NotABag {
        path: path.to_path_buf(),
        reason,
    };
    if !std::fs::metadata(path).map_err(io_err(path))?.is_dir() {
        return Ok(vec![path.to_path_buf()]);
    }
    let yaml = path.join("metadata.yaml");
    let listed = match std::fs::read_to_string(&yaml) {
        Ok(text) => {
            let meta = |reason: String| BagError::Metadata {
                path: yaml.clone(),
                reason,
            };
            let info = serde_yaml_ng::from_str::<MetadataFile>(&text)
                .map_err(|e| meta(format!("not rosbag2 metadata: {e}")))?
                .rosbag2_bagfile_information;
            if !info.storage_identifier.is_empty() && info.storage_identifier != "mcap" {
                return Err(meta(format!(
                    "storage `{}`: only MCAP recordings are read (record with `-s mcap`, \
                     the default since Iron, or `ros2 bag convert`)",
                    info.storage_identifier
                )));
            }
            if !info.compression_mode.is_empty()
                && !info.compression_mode.eq_ignore_ascii_case("none")
            {
                return Err(meta(format!(
                    "compression mode `{}` is not read: `ros2 bag convert` it to uncompressed MCAP, or record with \
                     MCAP's own chunk compression (the default)",
                    info.compression_mode
                )));
            }
            info.relative_file_paths
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(io_err(&yaml)(e)),
    };
    let files: Vec<PathBuf> = if listed.is_empty() {
        let mut found: Vec<PathBuf> = std::fs::read_dir(path)
            .map_err(io_err(path))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
            .collect();
        found.sort();
        found
    } else {
        listed.iter().map(|f| path.join(f)).collect()
    };
    if files.is_empty() {
        return Err(not_a_bag(
            "a folder with neither metadata.yaml listing files nor an .mcap file".to_string(),
        ));
    }
    if let Some(missing) = files.iter().find(|f| !f.is_file()) {
        return Err(not_a_bag(format!(
            "metadata.yaml lists {}, which is not there",
            missing.display()
        )));
    }
    Ok(files)
}

/// The messages of one channel, still serialized.
#[derive(Default)]
struct RawChannel {
    encoding: String,
    /// Messages recorded (kept or not).
    count: u64,
    /// (log time, data), for a type of ours only: a camera's images in an
    /// `ros2 bag record -a` are counted, not kept.
    messages: Vec<(u64, Vec<u8>)>,
}

/// `package/Type` as `package/msg/Type` (schema names in older MCAP
/// writers may lack the `msg`).
fn normalized_type(name: &str) -> String {
    match name.split('/').collect::<Vec<_>>().as_slice() {
        [package, t] => format!("{package}/msg/{t}"),
        _ => name.to_string(),
    }
}

/// Which topic each channel `(name, type, messages)` is: by type and name
/// suffix (any namespace); for a type only one of our topics has, by type
/// alone when exactly one channel of it is left. Where several channels
/// are one topic, the one with the most messages.
pub(crate) fn classify(channels: &[(String, String, u64)]) -> Vec<Result<Topic, String>> {
    let mut out: Vec<Result<Topic, String>> = channels
        .iter()
        .map(|(name, ty, _)| {
            Topic::ALL
                .into_iter()
                .find(|t| t.type_name() == ty && t.named(name))
                .ok_or_else(|| match Topic::ALL.iter().find(|t| t.type_name() == ty) {
                    Some(_) => format!("a {ty} whose name is none of the nodes' topics"),
                    None => "not a type the figures use".to_string(),
                })
        })
        .collect();
    for topic in Topic::ALL.into_iter().filter(|t| t.unique_type()) {
        let claimed = out.iter().any(|c| c.as_ref() == Ok(&topic));
        let free: Vec<usize> = (0..channels.len())
            .filter(|&i| out[i].is_err() && channels[i].1 == topic.type_name())
            .collect();
        if let (false, [only]) = (claimed, free.as_slice()) {
            out[*only] = Ok(topic);
        }
    }
    for topic in Topic::ALL {
        let mut claims: Vec<usize> = (0..channels.len())
            .filter(|&i| out[i].as_ref() == Ok(&topic))
            .collect();
        claims.sort_by_key(|&i| std::cmp::Reverse(channels[i].2));
        if let [kept, rest @ ..] = claims.as_slice() {
            for &i in rest {
                out[i] = Err(format!(
                    "{} was read from {} instead",
                    topic.name(),
                    channels[*kept].0
                ));
            }
        }
    }
    out
}

fn is_ned(frame_id: &str) -> bool {
    let id = frame_id.trim_start_matches('/');
    // Empty: the nodes' default_world_frame, ned.
    id.is_empty() || id == "ned" || id.ends_with("_ned")
}

fn is_frd(frame_id: &str) -> bool {
    let id = frame_id.trim_start_matches('/');
    id.is_empty() || id.ends_with("_frd")
}

/// (North, East) of a world-frame (x, y) in `frame_id`.
fn ne(frame_id: &str, x: f64, y: f64) -> [f64; 2] {
    if is_ned(frame_id) {
        [x, y]
    } else {
        [y, x]
    }
}

/// Decodes one channel's messages with `f` (value and header stamp of a
/// message), in log-time order; failures are counted into `note`.
fn decoded<M: serde::de::DeserializeOwned, T>(
    raw: &RawChannel,
    note: &mut Option<String>,
    mut f: impl FnMut(M) -> (Option<f64>, T),
) -> Vec<Timed<T>> {
    let mut out = Vec::with_capacity(raw.messages.len());
    let mut failed = 0usize;
    let mut first = None;
    for (log_ns, data) in &raw.messages {
        match decode::<M>(data) {
            Ok(m) => {
                let (stamp_s, value) = f(m);
                out.push(Timed {
                    log_ns: *log_ns,
                    stamp_s,
                    value,
                });
            }
            Err(e) => {
                failed += 1;
                first.get_or_insert(e.to_string());
            }
        }
    }
    if let Some(e) = first {
        *note = Some(format!(
            "{failed} of {} messages could not be decoded (first: {e})",
            raw.messages.len()
        ));
    }
    out.sort_by_key(|m| m.log_ns);
    out
}

fn stamp(h: &Header) -> Option<f64> {
    Some(h.stamp.as_secs())
}

/// Reads a recording: every file of [`bag_files`], every message. Each
/// file is read into memory whole (the MCAP reader works on a slice); of
/// the messages, only those of the nodes' types are kept.
///
/// # Errors
/// A file cannot be read, is not MCAP, or is damaged or truncated.
pub fn read_recording(path: &Path) -> Result<Recording, BagError> {
    let files = bag_files(path)?;
    let mut raw: BTreeMap<(String, String), RawChannel> = BTreeMap::new();
    let mut rec = Recording {
        path: path.to_path_buf(),
        log_span_ns: (u64::MAX, 0),
        ..Recording::default()
    };
    for file in &files {
        let bytes = std::fs::read(file).map_err(io_err(file))?;
        let mcap = |source| BagError::Mcap {
            path: file.clone(),
            source,
        };
        for m in mcap::MessageStream::new(&bytes).map_err(mcap)? {
            let m = m.map_err(mcap)?;
            let ty = m
                .channel
                .schema
                .as_ref()
                .map_or_else(String::new, |s| normalized_type(&s.name));
            let ours = Topic::ALL.iter().any(|t| t.type_name() == ty);
            let entry = raw.entry((m.channel.topic.clone(), ty)).or_default();
            entry.encoding.clone_from(&m.channel.message_encoding);
            entry.count += 1;
            if ours {
                entry.messages.push((m.log_time, m.data.into_owned()));
            }
            rec.messages += 1;
            rec.log_span_ns = (
                rec.log_span_ns.0.min(m.log_time),
                rec.log_span_ns.1.max(m.log_time),
            );
        }
    }
    if rec.messages == 0 {
        rec.log_span_ns = (0, 0);
    }
    rec.files = files;
    let keys: Vec<(String, String, u64)> = raw
        .iter()
        .map(|((name, ty), r)| (name.clone(), ty.clone(), r.count))
        .collect();
    let roles = classify(&keys);
    // The guidance outputs' frame: that of their stamped messages.
    let output_frame = keys
        .iter()
        .zip(&roles)
        .filter(|(_, r)| matches!(r, Ok(Topic::TrackingError | Topic::CurrentVelocity)))
        .find_map(|((name, ty, _), _)| {
            let r = &raw[&(name.clone(), ty.clone())];
            r.messages
                .first()
                .and_then(|(_, d)| decode::<Vector3Stamped>(d).ok())
        })
        .map(|m| m.header.frame_id);
    let enu = output_frame.as_deref().is_some_and(|f| !is_ned(f));
    rec.outputs_enu = enu;
    // ENU outputs: yaws are counter-clockwise from East (psi = pi/2 - yaw).
    let heading_of = move |a: f64| {
        if enu {
            wrap_to_pi(std::f64::consts::FRAC_PI_2 - a)
        } else {
            a
        }
    };
    for ((key, r), role) in raw.iter().zip(roles) {
        let mut note = None;
        let used_as = match role {
            Ok(_) if r.encoding != "cdr" => {
                note = Some(format!("message encoding `{}`, not cdr", r.encoding));
                None
            }
            Ok(topic) => {
                read_topic(&mut rec, topic, r, &mut note, heading_of);
                Some(topic)
            }
            Err(why) => {
                note = Some(why);
                None
            }
        };
        rec.topics.push(TopicUse {
            name: key.0.clone(),
            type_name: key.1.clone(),
            messages: r.count,
            used_as,
            note,
        });
    }
    for t in &rec.topics {
        match (&t.used_as, &t.note) {
            (None, Some(n)) => rec.warnings.push(format!(
                "{} ({}, {} messages) not used: {n}",
                t.name, t.type_name, t.messages
            )),
            (Some(_), Some(n)) => rec.warnings.push(format!("{}: {n}", t.name)),
            _ => {}
        }
    }
    let back = rec
        .tracking_error
        .windows(2)
        .filter(|w| matches!((w[0].stamp_s, w[1].stamp_s), (Some(a), Some(b)) if b < a))
        .count();
    if back > 0 {
        rec.warnings.push(format!(
            "tracking_error stamps go back {back} times: more than one run in the recording? The figures show them over one another"
        ));
    }
    Ok(rec)
}

/// Decodes the channel `r` as `topic` into `rec`; `heading_of` turns an
/// output angle (heading_ref, current direction) into a NED heading.
fn read_topic(
    rec: &mut Recording,
    topic: Topic,
    r: &RawChannel,
    note: &mut Option<String>,
    heading_of: impl Fn(f64) -> f64,
) {
    let float = |note: &mut Option<String>, f: &dyn Fn(f64) -> f64| {
        decoded(r, note, |m: Float64| (None, f(m.data)))
    };
    let world_vector = |note: &mut Option<String>| {
        decoded(r, note, |m: Vector3Stamped| {
            (
                stamp(&m.header),
                ne(&m.header.frame_id, m.vector.x, m.vector.y),
            )
        })
    };
    match topic {
        Topic::Position => {
            rec.position = decoded(r, note, |m: PointStamped| {
                (
                    stamp(&m.header),
                    ne(&m.header.frame_id, m.point.x, m.point.y),
                )
            });
        }
        Topic::Heading => rec.heading = float(note, &|a| a),
        Topic::RelativeVelocity => {
            rec.relative_velocity = decoded(r, note, |m: TwistStamped| {
                let (u, v) = (m.twist.linear.x, m.twist.linear.y);
                // FLU's y is to port.
                let v = if is_frd(&m.header.frame_id) { v } else { -v };
                (stamp(&m.header), [u, v])
            });
        }
        Topic::HeadingRef => rec.heading_ref = float(note, &heading_of),
        Topic::SurgeRef => rec.surge_ref = float(note, &|u| u),
        Topic::CurrentSpeed => rec.current_speed = float(note, &|u| u),
        Topic::CurrentDirection => rec.current_direction = float(note, &heading_of),
        Topic::TrackingError => {
            rec.tracking_error = decoded(r, note, |m: Vector3Stamped| {
                // The path frame's y follows the world's handedness: ye is
                // to port in ENU.
                let ye = if is_ned(&m.header.frame_id) {
                    m.vector.y
                } else {
                    -m.vector.y
                };
                (stamp(&m.header), [m.vector.x, ye])
            });
        }
        Topic::CurrentVelocity => rec.current_velocity = world_vector(note),
        Topic::CurrentTruth => rec.current_truth = world_vector(note),
        Topic::Path => {
            let paths = decoded(r, note, |m: PathMsg| {
                let pts: Vec<[f64; 2]> = m
                    .poses
                    .iter()
                    .map(|p| {
                        // A pose's own frame, else the path's.
                        let id = if p.header.frame_id.is_empty() {
                            &m.header.frame_id
                        } else {
                            &p.header.frame_id
                        };
                        ne(id, p.pose.position.x, p.pose.position.y)
                    })
                    .collect();
                (stamp(&m.header), pts)
            });
            rec.path_ne = paths.into_iter().map(|p| p.value).rfind(|p| !p.is_empty());
        }
    }
}
