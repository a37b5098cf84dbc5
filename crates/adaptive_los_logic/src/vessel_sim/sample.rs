//! One sample of the simulated vessel: what the sim publishes after a
//! tick, shared by the sim and its fault injection.

use adaptive_los_core::{VectorNed, VesselState};

/// What the sim publishes after a tick (noise included).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOutput {
    /// Simulated time of this sample, s.
    pub t_s: f64,
    /// Measured state (true state plus noise).
    pub measured: VesselState,
    /// True state.
    pub truth: VesselState,
    /// True current, NED.
    pub current_ned_m_s: VectorNed,
}
