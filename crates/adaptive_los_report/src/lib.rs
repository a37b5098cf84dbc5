//! Everything the offline tools write: the CSV and JSON files
//! ([`files`], in the formats of [`tables`]) and the figures ([`plot`]).
//! The only library layer that touches the file system; above the
//! offline loop and the studies, which it reads from.
//!
//! A layer of the workspace; the map of all of them is the repository's
//! `docs/ARCHITECTURE.md`.

// No panics on input or config paths: `?` and typed errors instead (tests
// may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod files;
pub mod plot;
pub mod tables;

pub use files::{
    write_comparison, write_mc_runs, write_mc_summary, write_sideslip, write_summary, OutputError,
    TrajectoryWriter, TRAJECTORY_HEADER,
};
