//! The ROS 2 product around the guidance core `adaptive_los_core`
//! (Lekkas & Fossen 2014, adaptive LOS with ocean current estimation; the
//! law is restated in the repository's `docs/EQUATIONS.md`): the
//! offline simulator, the analyses and their report files, the nodes'
//! logic and the ROS 2 plumbing they run on.
//!
//! Layers, each using only those below it (`docs/ARCHITECTURE.md`):
//!
//! | layer | modules |
//! |---|---|
//! | event loops, demo | [`shell`] |
//! | ROS 2 plumbing (ros2-client, RustDDS) | [`ros`] |
//! | node logic, no DDS | [`node`] |
//! | report files, figures | [`report`] |
//! | studies | [`analysis`] |
//! | offline closed loop, scenarios | [`sim`] |
//! | parameter values | [`param`] |
//! | the law, observers, paths, vessels | `adaptive_los_core` |
//!
//! [`ros`] and [`node`] are side by side: the ROS plumbing knows no node
//! logic, the node logic no DDS; only [`shell`] joins them.

pub mod analysis;
pub mod node;
pub mod param;
pub mod report;
pub mod ros;
pub mod shell;
pub mod sim;

/// The guidance core, re-exported so users get the same version.
pub use adaptive_los_core;
