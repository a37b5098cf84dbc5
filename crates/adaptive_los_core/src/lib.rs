//! Trajectory tracking and ocean current estimation for marine
//! underactuated vehicles: the adaptive LOS guidance law and observers of
//! A. M. Lekkas and T. I. Fossen, IEEE CCA 2014, restated with three
//! corrected signs in the repository's `docs/EQUATIONS.md`, the LOS, ILOS
//! and ALOS laws it is compared with, waypoint paths, kinematic vessel
//! models and a 3-DOF hull (the Otter USV) with its autopilot.
//!
//! Plain Rust that the compiler keeps pure: no I/O, no clock reads, no
//! middleware, no allocation per step; its only dependencies are
//! `nalgebra` and `thiserror` (and `serde` behind the `serde` feature).
//! State in, time step in, outputs out:
//!
//! ```
//! use adaptive_los_core::{AdaptiveLos, AdaptiveLosParams, Measurement, PointNed, WaypointPath};
//!
//! let path = WaypointPath::from_flat(&[0.0, 0.0, 60.0, 200.0])?;
//! let mut law = AdaptiveLos::new(AdaptiveLosParams::default(), path)?;
//! let meas = Measurement {
//!     position_ned: PointNed::new(-20.0, 10.0),
//!     heading_rad: 0.0,
//!     ur_m_s: 5.0,
//!     vr_m_s: 0.0,
//! };
//! let out = law.step(&meas, 0.05)?;
//! assert!(out.psi_d_rad.is_finite() && out.u_rd_m_s > 0.0);
//! println!("current estimate {:.3} m/s", out.detail.current.speed_m_s);
//! # Ok::<(), adaptive_los_core::GuidanceError>(())
//! ```
//!
//! Conventions everywhere inside: local NED (x North, y East), heading
//! clockwise from North, body x forward / y starboard, SI units, radians.
//!
//! Layers, each using only those above it in this list: [`angle`],
//! [`frames`], [`math`], [`error`], [`current`] -> [`path`] -> [`interface`] (the
//! trait and the types every law shares) -> [`laws`] -> [`registry`] (all
//! laws by name); [`vessel`] beside the laws.

// No panics on input or config paths: `?` and typed errors instead (tests
// may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod angle;
pub mod closed_loop;
pub mod current;
pub mod error;
pub mod frames;
pub mod interface;
pub mod laws;
pub mod math;
pub mod path;
pub mod registry;
pub mod section_vi;
pub mod vessel;

pub use current::CurrentEstimate;
pub use error::GuidanceError;
pub use frames::{PointNed, VectorNed};
pub use interface::{GuidanceLaw, GuidanceOutput, IdealSurgeLoop, Measurement};
pub use laws::{
    AdaptiveDetail, AdaptiveLos, AdaptiveLosParams, AdaptiveOutput, Alos, AlosParams, EndOfPath,
    EstimateQuality, EstimateStatus, Following, FollowingParams, Ilos, IlosParams, Los, LosParams,
    ObserverState,
};
pub use path::{PathErrors, WaypointPath};
pub use registry::{AnyLaw, AnyOutput, LawDetail, LawKind, LawParams};
pub use vessel::{
    AutopilotParams, HullAutopilotParams, HullError, HullParams, HullSim, Vessel, VesselMode,
    VesselState,
};
