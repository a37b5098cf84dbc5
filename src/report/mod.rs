//! Everything the offline tools write: the CSV and JSON files
//! ([`files`], in the formats of [`tables`]) and the figures ([`plot`]).
//! The only layer of the library that touches the file system; above the
//! simulator and the analyses, which it reads from.

pub mod files;
pub mod plot;
pub mod tables;

pub use files::{
    write_comparison, write_mc_runs, write_mc_summary, write_sideslip, write_summary, OutputError,
    TrajectoryWriter, TRAJECTORY_HEADER,
};
