//! The guidance laws: the paper's adaptive LOS ([`adaptive`]) and the
//! three *path-following* laws it is compared with, which share
//! [`following`]:
//!
//! - [`los`]: conventional LOS, eq. (14) of Lekkas & Fossen (2014).
//! - [`ilos`]: integral LOS, Borhaug, Pavlov & Pettersen (2008).
//! - [`alos`]: adaptive LOS with crab-angle estimation, Fossen, Pettersen &
//!   Galeazzi (2015).
//!
//! Pure: no I/O, no clock reads, no allocation per step.

pub mod adaptive;
pub mod alos;
pub mod following;
pub mod ilos;
pub mod los;

pub use adaptive::{
    AdaptiveDetail, AdaptiveLos, AdaptiveLosParams, AdaptiveOutput, EndOfPath, EstimateQuality,
    EstimateStatus, Following, ObserverState,
};
pub use alos::{Alos, AlosDetail, AlosParams};
pub use following::{FollowingParams, HeadingLaw, PathFollowing};
pub use ilos::{Ilos, IlosDetail, IlosParams};
pub use los::{los_steady_cross_track_m, Los, LosParams};
