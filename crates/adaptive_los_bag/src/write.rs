//! An offline run as the MCAP file a `ros2 bag record` of the live nodes
//! would be: every step's messages on the live topics, with the live
//! nodes' frames and the stamps they would carry (simulated time), log
//! time = simulated time.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use adaptive_los_core::VectorNed;
use adaptive_los_offline::{Sample, Scenario};
use mcap::{records::MessageHeader, Compression, WriteOptions, Writer};

use crate::cdr::{
    encode, Float64, Header, Path as PathMsg, PointStamped, Pose, PoseStamped, Twist, TwistStamped,
    Vector3, Vector3Stamped,
};
use crate::topics::{Topic, BODY_FRAME, DEFAULT_NAMESPACE, WORLD_FRAME};
use crate::{msgdef, BagError};

/// What a finished recording holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct McapSummary {
    /// Messages written.
    pub messages: u64,
    /// Channels (topics) written.
    pub topics: usize,
    /// Simulated time of the last message, s.
    pub end_s: f64,
}

/// Writes the samples of an offline run, one [`McapRecorder::write`] per
/// step, to an MCAP file (zstd chunks, as `ros2 bag record` writes).
pub struct McapRecorder {
    writer: Writer<BufWriter<File>>,
    path: PathBuf,
    /// Channel id of each topic, in [`Topic::ALL`] order.
    channels: BTreeMap<Topic, u16>,
    truth: VectorNed,
    waypoints: Vec<[f64; 2]>,
    path_written: bool,
    messages: u64,
    end_s: f64,
}

/// Nanoseconds of a simulated time (log and publish time; runs start at 0).
fn log_time_ns(t_s: f64) -> u64 {
    let ns = (t_s * 1e9).round();
    if ns.is_finite() && ns > 0.0 {
        ns as u64
    } else {
        0
    }
}

impl McapRecorder {
    /// A recording of a run of `scenario` under the default namespace.
    ///
    /// # Errors
    /// The file cannot be created.
    pub fn create(path: &Path, scenario: &Scenario) -> Result<Self, BagError> {
        Self::create_in(path, scenario, DEFAULT_NAMESPACE)
    }

    /// As [`McapRecorder::create`], with the topics under `namespace`.
    ///
    /// # Errors
    /// The file cannot be created.
    pub fn create_in(path: &Path, scenario: &Scenario, namespace: &str) -> Result<Self, BagError> {
        let io = |source| BagError::Io {
            path: path.to_path_buf(),
            source,
        };
        let mcap = |source| BagError::McapWrite {
            path: path.to_path_buf(),
            source,
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let file = File::create(path).map_err(io)?;
        let mut writer = WriteOptions::new()
            .profile("ros2")
            .library(concat!("adaptive_los ", env!("CARGO_PKG_VERSION")))
            .compression(Some(Compression::Zstd))
            .create(BufWriter::new(file))
            .map_err(mcap)?;
        let mut schemas = BTreeMap::new();
        let mut channels = BTreeMap::new();
        for topic in Topic::ALL {
            let type_name = topic.type_name();
            let schema = match schemas.get(type_name) {
                Some(&id) => id,
                None => {
                    let text = msgdef::full_text(type_name)
                        .ok_or_else(|| BagError::UnknownType(type_name.to_string()))?;
                    let id = writer
                        .add_schema(type_name, "ros2msg", text.as_bytes())
                        .map_err(mcap)?;
                    schemas.insert(type_name, id);
                    id
                }
            };
            let metadata = BTreeMap::from([
                (
                    "offered_qos_profiles".to_string(),
                    topic.offered_qos_profiles(),
                ),
                ("topic_type_hash".to_string(), topic.type_hash().to_string()),
            ]);
            let id = writer
                .add_channel(schema, &topic.full_name(namespace), "cdr", &metadata)
                .map_err(mcap)?;
            channels.insert(topic, id);
        }
        Ok(Self {
            writer,
            path: path.to_path_buf(),
            channels,
            truth: scenario.current.velocity_ned_m_s(),
            waypoints: scenario.waypoints_ned.clone(),
            path_written: false,
            messages: 0,
            end_s: 0.0,
        })
    }

    fn put(&mut self, topic: Topic, t_s: f64, data: &[u8]) -> Result<(), BagError> {
        let Some(&channel_id) = self.channels.get(&topic) else {
            return Err(BagError::UnknownType(topic.type_name().to_string()));
        };
        let t = log_time_ns(t_s);
        let header = MessageHeader {
            channel_id,
            sequence: u32::try_from(self.messages).unwrap_or(u32::MAX),
            log_time: t,
            publish_time: t,
        };
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(|source| BagError::McapWrite {
                path: self.path.clone(),
                source,
            })?;
        self.messages += 1;
        self.end_s = self.end_s.max(t_s);
        Ok(())
    }

    /// Writes one step: the path once (before the first step, at its
    /// time), then the messages the sim and the guidance node send for it.
    ///
    /// # Errors
    /// Writing fails.
    pub fn write(&mut self, s: &Sample) -> Result<(), BagError> {
        if !self.path_written {
            self.path_written = true;
            let path = path_message(&self.waypoints, s.t_s);
            self.put(Topic::Path, s.t_s, &encode(&path)?)?;
        }
        for (topic, data) in step_messages(s, self.truth)? {
            self.put(topic, s.t_s, &data)?;
        }
        Ok(())
    }

    /// Writes the summary and closes the file.
    ///
    /// # Errors
    /// Writing fails.
    pub fn finish(mut self) -> Result<McapSummary, BagError> {
        self.writer.finish().map_err(|source| BagError::McapWrite {
            path: self.path.clone(),
            source,
        })?;
        Ok(McapSummary {
            messages: self.messages,
            topics: self.channels.len(),
            end_s: self.end_s,
        })
    }
}

/// The path as the guidance node takes it: waypoints (North, East) as
/// poses in `ned`, stamped `t_s`.
fn path_message(waypoints_ne: &[[f64; 2]], t_s: f64) -> PathMsg {
    PathMsg {
        header: Header::new(t_s, WORLD_FRAME),
        poses: waypoints_ne
            .iter()
            .map(|w| PoseStamped {
                header: Header::new(t_s, WORLD_FRAME),
                pose: Pose {
                    position: Vector3 {
                        x: w[0],
                        y: w[1],
                        z: 0.0,
                    },
                    ..Pose::default()
                },
            })
            .collect(),
    }
}

/// The serialized messages of one step, in the live nodes' order: the
/// sim's truth, heading, relative velocity and position (last: it triggers
/// the guidance step), then the guidance node's outputs, which carry the
/// position's stamp. The current estimate only for a law that has one (as
/// the node).
fn step_messages(s: &Sample, truth: VectorNed) -> Result<Vec<(Topic, Vec<u8>)>, BagError> {
    let t = s.t_s;
    let v = &s.vessel;
    let o = &s.out;
    let world = || Header::new(t, WORLD_FRAME);
    let planar = |x: f64, y: f64| Vector3 { x, y, z: 0.0 };
    let float = |data: f64| encode(&Float64 { data });
    let mut out = vec![
        (
            Topic::CurrentTruth,
            encode(&Vector3Stamped {
                header: world(),
                vector: planar(truth.x, truth.y),
            })?,
        ),
        (Topic::Heading, float(v.heading_rad)?),
        (
            Topic::RelativeVelocity,
            encode(&TwistStamped {
                header: Header::new(t, BODY_FRAME),
                twist: Twist {
                    linear: planar(v.ur_m_s, v.vr_m_s),
                    angular: Vector3 {
                        z: v.yaw_rate_rad_s,
                        ..Vector3::default()
                    },
                },
            })?,
        ),
        (
            Topic::Position,
            encode(&PointStamped {
                header: world(),
                point: planar(v.position_ned.x, v.position_ned.y),
            })?,
        ),
        (Topic::HeadingRef, float(o.psi_d_rad)?),
        (Topic::SurgeRef, float(o.u_rd_m_s)?),
    ];
    if let Some(c) = o.current() {
        out.push((Topic::CurrentSpeed, float(c.speed_m_s)?));
        out.push((Topic::CurrentDirection, float(c.direction_rad)?));
        out.push((
            Topic::CurrentVelocity,
            encode(&Vector3Stamped {
                header: world(),
                vector: planar(c.velocity_ned_m_s.x, c.velocity_ned_m_s.y),
            })?,
        ));
    }
    out.push((
        Topic::TrackingError,
        encode(&Vector3Stamped {
            header: world(),
            vector: planar(o.errors.xe_m, o.errors.ye_m),
        })?,
    ));
    Ok(out)
}
