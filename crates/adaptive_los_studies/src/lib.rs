//! Studies built on the simulator: every law on one scenario
//! ([`compare`]), the Monte Carlo map of where the law converges
//! ([`montecarlo`]) and the ablation of eq. (15)'s sideslip term
//! ([`sideslip`]). Pure: statistics in memory, files written by
//! `adaptive_los_report`.
//!
//! A layer of the workspace; the map of all of them is the repository's
//! `docs/ARCHITECTURE.md`.

pub mod compare;
pub mod montecarlo;
pub mod sideslip;
