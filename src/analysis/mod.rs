//! Studies built on the simulator: every law on one scenario
//! ([`compare`]), the Monte Carlo map of where the law converges
//! ([`montecarlo`]) and the ablation of eq. (15)'s sideslip term
//! ([`sideslip`]). Pure: statistics in memory, files written by
//! [`crate::report`].

pub mod compare;
pub mod montecarlo;
pub mod sideslip;
