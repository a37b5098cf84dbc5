//! Studies built on the simulator: every law on one scenario
//! ([`compare`]) and the Monte Carlo map of where the law converges
//! ([`montecarlo`]). Pure: statistics in memory, files written by
//! [`crate::report`].

pub mod compare;
pub mod montecarlo;
