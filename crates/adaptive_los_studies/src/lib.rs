//! Studies built on the simulator: every law on one scenario
//! ([`compare`]), the Monte Carlo map of where the law converges
//! ([`montecarlo`]), the ablation of eq. (15)'s sideslip term
//! ([`sideslip`]) and gains proposed for a hull and checked on it
//! ([`tune`]). Pure: statistics in memory, files written by
//! `adaptive_los_report`.
//!
//! A layer of the workspace; the map of all of them is the repository's
//! `docs/ARCHITECTURE.md`.

// No panics on input or config paths: `?` and typed errors instead (tests
// may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod compare;
pub mod montecarlo;
pub mod sideslip;
pub mod tune;
