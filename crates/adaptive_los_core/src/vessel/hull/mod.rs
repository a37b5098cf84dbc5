//! A 3-DOF (surge, sway, yaw) hull in a constant irrotational current,
//! with thrusters and a heading and speed autopilot: the vessel mode that
//! sways, so the relative sideslip beta_r = atan2(vr, ur) of eq. (15) is
//! exercised. Equations (H1)-(H3) and sources in docs/HULL.md.
//!
//! - [`params`]: the hull description (what a hull file holds) and its checks;
//! - [`model`]: M nu_r' + C(nu_r) nu_r + D(nu_r) nu_r = tau and the kinematics;
//! - [`otter`]: the Otter USV, the default hull;
//! - [`autopilot`]: reference model, PID / PI with feed-forward, allocation;
//! - [`sim`]: hull and autopilot integrated together as a vessel mode.

pub mod autopilot;
pub mod model;
pub mod otter;
pub mod params;
pub mod sim;

pub use autopilot::HullAutopilotParams;
pub use model::{HullModel, HullState, HULL_STEP_S};
pub use params::{
    AddedMass, CrossFlow, HullError, HullParams, LinearDamping, QuadraticDamping, ThrusterParams,
    MAX_THRUSTERS,
};
pub use sim::HullSim;
