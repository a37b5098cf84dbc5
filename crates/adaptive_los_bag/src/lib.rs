//! rosbag2 recordings (MCAP storage) of the nodes' topics, both ways:
//!
//! - [`McapRecorder`] writes an offline run ([`adaptive_los_offline`]'s
//!   samples) as the MCAP file `ros2 bag record` would have written of the
//!   same run over DDS: profile `ros2`, CDR messages, `ros2msg` schemas with
//!   the full definition text ([`msgdef`]), the live topics' names and types
//!   under `/vessel` ([`topics`]), the live nodes' `frame_id`s, log time =
//!   simulated time. Foxglove, `ros2 bag play` and any MCAP reader open it.
//! - [`read_recording`] reads a rosbag2 recording (a folder with
//!   `metadata.yaml` and `.mcap` files, or one `.mcap` file): it finds the
//!   nodes' topics by type and name, decodes them (CDR either byte order) and
//!   converts them to the one convention inside (local NED, radians, body
//!   FRD) by each message's `frame_id`; [`figure_data`] turns that into the
//!   report's [`FigureData`](adaptive_los_report::plot::FigureData), the
//!   same figure page `adaptive_los simulate` draws.
//!
//! No middleware: recordings are files, so this layer knows neither
//! ros2-client nor RustDDS (`tests/architecture.rs` checks it), and its
//! message types are plain serde structs of the ROS definitions ([`cdr`]).
//! Above the report layer; the map of all layers is the repository's
//! `docs/ARCHITECTURE.md`.

// No panics on input paths: a bad recording is an error, never a crash
// (tests may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod cdr;
mod figure;
pub mod msgdef;
mod read;
pub mod topics;
mod write;

use std::path::PathBuf;

use thiserror::Error;

pub use figure::{figure_data, figure_notes, figure_title, summary_line};
pub use read::{bag_files, read_recording, Recording, Timed, TopicUse};
pub use topics::{Topic, DEFAULT_NAMESPACE};
pub use write::{McapRecorder, McapSummary};

/// What can go wrong writing or reading a recording. Every message names
/// the file and says what is wrong in one sentence (the CLI prints it on one
/// line).
#[derive(Debug, Error)]
pub enum BagError {
    /// A file or folder could not be read, created or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP container is damaged, truncated or not MCAP at all.
    #[error("{path}: not a readable MCAP file ({source})")]
    Mcap {
        /// The file.
        path: PathBuf,
        /// The MCAP library's error.
        #[source]
        source: mcap::McapError,
    },
    /// The MCAP writer failed (disk full, ...).
    #[error("{path}: cannot write the MCAP file ({source})")]
    McapWrite {
        /// The file.
        path: PathBuf,
        /// The MCAP library's error.
        #[source]
        source: mcap::McapError,
    },
    /// A rosbag2 folder whose `metadata.yaml` cannot be used.
    #[error("{path}: {reason}")]
    Metadata {
        /// The `metadata.yaml`.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// The path is neither a rosbag2 folder nor an `.mcap` file.
    #[error("{path}: {reason}")]
    NotABag {
        /// The path given.
        path: PathBuf,
        /// Why it is not a recording this reads.
        reason: String,
    },
    /// One message could not be encoded or decoded as CDR.
    #[error("CDR: {0}")]
    Cdr(String),
    /// The recording has none of the topics a figure needs.
    #[error("{path}: nothing to plot: {reason}")]
    NothingToPlot {
        /// The recording.
        path: PathBuf,
        /// What was missing, and what was there.
        reason: String,
    },
    /// A message type this crate has no definition of (a bug: every
    /// [`Topic`] has one).
    #[error("no message definition of {0}")]
    UnknownType(String),
}
