//! The REP 105 inputs of the guidance node: satellite fixes about the
//! datum and orientations as headings. The shell reads the messages'
//! fields (and frames, [`crate::frames`]); these check and convert
//! them and feed the same steps as `nav/position` and `nav/heading`.

use adaptive_los_core::AnyOutput;

use super::inputs::{dropped, DropReason, Input};
use super::{GuidanceLogic, NoStep};
use crate::frames::{heading_of_quaternion, WorldFrame};
use crate::geodesy::check_lat_lon;

/// The fields of a `sensor_msgs/NavSatFix` the node uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeoFix {
    /// Header stamp, s.
    pub stamp_s: f64,
    /// `status.status != STATUS_NO_FIX`.
    pub has_fix: bool,
    /// Degrees North.
    pub latitude_deg: f64,
    /// Degrees East.
    pub longitude_deg: f64,
    /// Every element of `position_covariance` is finite.
    pub covariance_finite: bool,
}

impl GuidanceLogic {
    /// A satellite fix: rejected (and counted) without a fix, with a
    /// non-finite covariance or angles out of range; else converted about
    /// the datum and stepped as a position.
    ///
    /// # Errors
    /// As [`GuidanceLogic::on_position`], plus the fix checks.
    pub fn on_fix(&mut self, fix: GeoFix, now_s: f64) -> Result<AnyOutput, NoStep> {
        let reject = |reason, detail: String| dropped(Input::Position, reason, detail);
        let checked = if !fix.has_fix {
            Err(reject(DropReason::NoFix, "fix status NO_FIX".to_string()))
        } else if !fix.covariance_finite {
            Err(reject(
                DropReason::NoFix,
                "fix with a non-finite position covariance".to_string(),
            ))
        } else {
            check_lat_lon(fix.latitude_deg, fix.longitude_deg)
                .map_err(|e| reject(DropReason::NonFinite, format!("fix {e}")))
        };
        checked.map_err(|d| self.drop_input(d))?;
        let Some(datum) = self.config.datum() else {
            // The configuration check makes navsatfix need a datum.
            return Err(self.drop_input(reject(
                DropReason::NoFix,
                "no datum to place the fix (datum_latitude_deg, datum_longitude_deg)".to_string(),
            )));
        };
        let p = datum.to_ned(fix.latitude_deg, fix.longitude_deg);
        self.on_position(fix.stamp_s, p, now_s)
    }

    /// An orientation quaternion `[x, y, z, w]` in `world`, as a heading.
    ///
    /// # Errors
    /// Dropped (and counted): no heading in it.
    pub fn on_orientation(
        &mut self,
        world: WorldFrame,
        q: [f64; 4],
        now_s: f64,
    ) -> Result<(), NoStep> {
        match heading_of_quaternion(world, q) {
            Some(h) => self.on_heading(h, now_s),
            None => Err(self.drop_input(dropped(
                Input::Heading,
                DropReason::NoOrientation,
                format!("orientation {q:?} gives no heading (not a unit quaternion, or the bow vertical)"),
            ))),
        }
    }

    /// An orientation the sender says it does not have (an IMU's
    /// `orientation_covariance[0] = -1`): dropped and counted.
    pub fn on_missing_orientation(&mut self) -> NoStep {
        self.drop_input(dropped(
            Input::Heading,
            DropReason::NoOrientation,
            "the IMU reports no orientation estimate (orientation_covariance[0] = -1)".to_string(),
        ))
    }
}
