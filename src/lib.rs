//! Trajectory tracking and ocean current estimation for marine underactuated
//! vehicles: the adaptive LOS guidance law and observers of
//! A. M. Lekkas and T. I. Fossen, IEEE CCA 2014, with the sign corrections of
//! `shared/paper/EQUATIONS.md`.
//!
//! Conventions everywhere inside: local NED (x North, y East), heading
//! clockwise from North, body x forward / y starboard, SI units, radians.
//!
//! The core ([`path`], [`params`], [`guidance`], [`law`], [`laws`],
//! [`vessel`], [`sim`], [`compare`], [`montecarlo`]) is pure: no I/O, no
//! clock reads, no ROS types. Files are written by [`output`] and [`plot`].

pub mod angle;
pub mod compare;
pub mod error;
pub mod guidance;
pub mod law;
pub mod laws;
pub mod montecarlo;
pub mod node;
pub mod output;
pub mod params;
pub mod path;
pub mod plot;
pub mod sim;
pub mod vessel;

pub use error::GuidanceError;
pub use guidance::{AdaptiveLos, CurrentEstimate, GuidanceOutput, Measurement, ObserverState};
pub use law::{AnyLaw, GuidanceLaw, IdealSurgeLoop, LawDetail, LawKind, LawParams};
pub use laws::{Alos, AlosParams, Ilos, IlosParams, Los, LosParams};
pub use params::AdaptiveLosParams;
pub use path::{Path, PathErrors, PointNed};
pub mod ros;
