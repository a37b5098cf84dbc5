//! Section VI of [1], the paper's simulation, as data: the path, the
//! start, the current and the law's constants. `msg_config/scenarios/
//! section_vi.yaml` says the same (a test of the offline simulator checks
//! that they agree), and the core's own tests reproduce the paper's
//! results from here.

use crate::angle::wrap_to_pi;
use crate::frames::{unit_ned, PointNed, VectorNed};
use crate::laws::AdaptiveLosParams;
use crate::path::WaypointPath;
use crate::vessel::{Vessel, VesselMode, VesselState};
use crate::GuidanceError;

/// The two waypoints, NED, m: gamma_p = atan2(200, 60) = 73.30 deg.
pub const WAYPOINTS_NED: [(f64, f64); 2] = [(0.0, 0.0), (60.0, 200.0)];
/// The start position, NED, m.
pub const START_NED: (f64, f64) = (-20.0, 10.0);
/// The start heading, rad (North).
pub const START_HEADING_RAD: f64 = 0.0;
/// Uc, m/s.
pub const CURRENT_SPEED_M_S: f64 = 1.0;
/// beta_c, the direction the current flows toward, degrees from North.
pub const CURRENT_DIRECTION_DEG: f64 = -40.0;
/// The guidance step, s.
pub const DT_S: f64 = 0.01;
/// The simulated time, s.
pub const DURATION_S: f64 = 250.0;

/// The law's constants: Delta = 50 m, Ut = 5 m/s, kx = 0.5, k1 = 10,
/// k2 = 0.8, k3 = 10, k4 = 1; the design constants the paper leaves open
/// (M_theta = 2.5 m/s, v_max = 1, s_max = 0.99, sigma = 1e-3 m/s) never
/// act in this scenario. No surge limit, the route continues. These are
/// [`AdaptiveLosParams::default`]'s, which the paper's values define.
pub fn params() -> AdaptiveLosParams {
    AdaptiveLosParams::default()
}

/// The path of [`WAYPOINTS_NED`].
///
/// # Errors
/// Never for these waypoints; the type is [`WaypointPath::new`]'s.
pub fn path() -> Result<WaypointPath, GuidanceError> {
    WaypointPath::new(
        WAYPOINTS_NED
            .iter()
            .map(|&(n, e)| PointNed::new(n, e))
            .collect(),
    )
}

/// The current, NED, m/s.
pub fn current_ned_m_s() -> VectorNed {
    CURRENT_SPEED_M_S * unit_ned(CURRENT_DIRECTION_DEG.to_radians())
}

/// The vessel at its start: ideal (Remark 1), surge at Ut.
pub fn vessel() -> Vessel {
    Vessel {
        state: VesselState {
            position_ned: PointNed::new(START_NED.0, START_NED.1),
            heading_rad: wrap_to_pi(START_HEADING_RAD),
            yaw_rate_rad_s: 0.0,
            ur_m_s: params().virtual_speed_m_s,
            vr_m_s: 0.0,
        },
        current_ned_m_s: current_ned_m_s(),
        mode: VesselMode::Ideal,
    }
}

/// The number of steps of [`DT_S`] in [`DURATION_S`].
pub fn steps() -> usize {
    (DURATION_S / DT_S).round() as usize
}
