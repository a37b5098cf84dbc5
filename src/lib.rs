//! The ROS 2 product around the guidance core `adaptive_los_core`
//! (Lekkas & Fossen 2014, adaptive LOS with ocean current estimation; the
//! law is restated in the repository's `docs/EQUATIONS.md`): the shell that
//! runs the nodes' logic on the ROS 2 plumbing, and the binaries.
//!
//! The layers below are crates of this workspace, each depending only on
//! those below it; their map is in `docs/ARCHITECTURE.md`.

// No panics on input or config paths: `?` and typed errors instead (tests
// may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod shell;

/// The guidance core, re-exported so users get the same version.
pub use adaptive_los_core;
