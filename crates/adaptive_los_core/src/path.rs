//! Waypoint path in NED, the virtual particle on it, and the path-frame
//! errors of eqs. (5)-(10) of docs/EQUATIONS.md.

use crate::error::GuidanceError;
use crate::frames::{unit_ned, PointNed, VectorNed};

/// Consecutive waypoints closer than this are treated as coincident: the
/// segment would have no defined direction gamma_p.
pub const MIN_SEGMENT_LENGTH_M: f64 = 1e-3;

/// A polyline of straight segments in NED, along which the virtual
/// particle moves at constant speed.
#[derive(Debug, Clone, PartialEq)]
pub struct WaypointPath {
    waypoints_ned: Vec<PointNed>,
    /// Arc length from the first waypoint to waypoint k, metres.
    arc_length_m: Vec<f64>,
    /// Path-tangential angle of segment k (eq. 5), radians from North.
    gamma_p_rad: Vec<f64>,
    /// (cos gamma_p, sin gamma_p) of segment k, computed once: the unit
    /// tangent, used every step by the particle and the errors.
    tangent_ned: Vec<VectorNed>,
}

/// Along- and cross-track errors of eqs. (8)-(10), in the frame of one segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathErrors {
    /// Along-track error xe, metres (positive ahead of the particle).
    pub xe_m: f64,
    /// Cross-track error ye, metres (positive to starboard of the path).
    pub ye_m: f64,
}

impl WaypointPath {
    /// Builds a path from at least two waypoints in NED.
    ///
    /// # Errors
    /// Fewer than two waypoints, a non-finite coordinate, or two consecutive
    /// waypoints closer than [`MIN_SEGMENT_LENGTH_M`].
    pub fn new(waypoints_ned: Vec<PointNed>) -> Result<Self, GuidanceError> {
        if waypoints_ned.len() < 2 {
            return Err(GuidanceError::InvalidPath(format!(
                "needs at least 2 waypoints, got {}",
                waypoints_ned.len()
            )));
        }
        if let Some((k, p)) = waypoints_ned
            .iter()
            .enumerate()
            .find(|(_, p)| !(p.x.is_finite() && p.y.is_finite()))
        {
            return Err(GuidanceError::InvalidPath(format!(
                "waypoint {k} ({}, {}) is not finite",
                p.x, p.y
            )));
        }
        let mut arc_length_m = Vec::with_capacity(waypoints_ned.len());
        let mut gamma_p_rad = Vec::with_capacity(waypoints_ned.len() - 1);
        arc_length_m.push(0.0);
        for (k, pair) in waypoints_ned.windows(2).enumerate() {
            let d = pair[1] - pair[0];
            let len = d.norm();
            if len < MIN_SEGMENT_LENGTH_M {
                return Err(GuidanceError::InvalidPath(format!(
                    "waypoints {k} and {} coincide ({len:.2e} m apart)",
                    k + 1
                )));
            }
            arc_length_m.push(arc_length_m[k] + len);
            // eq. (5)
            gamma_p_rad.push(d.y.atan2(d.x));
        }
        let tangent_ned = gamma_p_rad.iter().map(|g| unit_ned(*g)).collect();
        Ok(Self {
            waypoints_ned,
            arc_length_m,
            gamma_p_rad,
            tangent_ned,
        })
    }

    /// Builds a path from a flat `[n0, e0, n1, e1, ...]` list, the layout of
    /// the ROS `waypoints` parameter.
    ///
    /// # Errors
    /// An odd number of values, or any error of [`WaypointPath::new`].
    pub fn from_flat(flat_ne: &[f64]) -> Result<Self, GuidanceError> {
        if !flat_ne.len().is_multiple_of(2) {
            return Err(GuidanceError::InvalidPath(format!(
                "flat waypoint list needs pairs [n0, e0, n1, e1, ...], got {} values",
                flat_ne.len()
            )));
        }
        Self::new(
            flat_ne
                .chunks_exact(2)
                .map(|c| PointNed::new(c[0], c[1]))
                .collect(),
        )
    }

    /// The waypoints, NED.
    pub fn waypoints_ned(&self) -> &[PointNed] {
        &self.waypoints_ned
    }

    /// Number of straight segments.
    pub fn segment_count(&self) -> usize {
        self.gamma_p_rad.len()
    }

    /// Path-tangential angle gamma_p of a segment (eq. 5), radians.
    pub fn gamma_p_rad(&self, segment: usize) -> f64 {
        self.gamma_p_rad[segment.min(self.gamma_p_rad.len() - 1)]
    }

    /// Unit tangent (cos gamma_p, sin gamma_p) of a segment, NED.
    pub fn tangent_ned(&self, segment: usize) -> VectorNed {
        self.tangent_ned[segment.min(self.tangent_ned.len() - 1)]
    }

    /// Eqs. (8)-(10) for `segment`: as [`path_errors`], with the segment's
    /// precomputed tangent.
    pub fn errors_on(
        &self,
        position_ned: PointNed,
        particle_ned: PointNed,
        segment: usize,
    ) -> PathErrors {
        errors_along(position_ned, particle_ned, self.tangent_ned(segment))
    }

    /// Total length of the polyline, metres.
    pub fn length_m(&self) -> f64 {
        self.arc_length_m[self.arc_length_m.len() - 1]
    }

    /// Segment holding arc length `s_m`, searching forward from `hint`
    /// (the particle only moves forward, so this is O(1) per tick). Past the
    /// last waypoint the last segment continues as its own extension.
    pub fn segment_at(&self, s_m: f64, hint: usize) -> usize {
        let last = self.segment_count() - 1;
        let mut k = hint.min(last);
        while k > 0 && s_m < self.arc_length_m[k] {
            k -= 1;
        }
        while k < last && s_m >= self.arc_length_m[k + 1] {
            k += 1;
        }
        k
    }

    /// The point of the path nearest `position_ned`: its arc length from
    /// the first waypoint (m) and its segment. The path is the polyline
    /// from the first waypoint on, continued along the last segment beyond
    /// the last waypoint (as the particle moves); a tie goes to the earlier
    /// segment.
    pub fn nearest(&self, position_ned: PointNed) -> (f64, usize) {
        let last = self.segment_count() - 1;
        let mut best = (f64::INFINITY, 0.0, 0);
        for k in 0..=last {
            let along = (position_ned - self.waypoints_ned[k]).dot(&self.tangent_ned[k]);
            let len = self.arc_length_m[k + 1] - self.arc_length_m[k];
            let along = if k == last {
                along.max(0.0)
            } else {
                along.clamp(0.0, len)
            };
            let d = (position_ned - (self.waypoints_ned[k] + along * self.tangent_ned[k])).norm();
            if d < best.0 {
                best = (d, self.arc_length_m[k] + along, k);
            }
        }
        (best.1, best.2)
    }

    /// Position of the virtual particle (xt, yt) at arc length `s_m` on `segment`
    /// (eqs. 6-7 integrated).
    pub fn point_at(&self, s_m: f64, segment: usize) -> PointNed {
        let k = segment.min(self.segment_count() - 1);
        self.waypoints_ned[k] + (s_m - self.arc_length_m[k]) * self.tangent_ned[k]
    }
}

/// Eqs. (8)-(10): errors of `position_ned` relative to the particle at
/// `particle_ned`, rotated into the path frame of angle `gamma_p_rad`.
pub fn path_errors(position_ned: PointNed, particle_ned: PointNed, gamma_p_rad: f64) -> PathErrors {
    let (s, c) = gamma_p_rad.sin_cos();
    errors_along(position_ned, particle_ned, VectorNed::new(c, s))
}

/// Eqs. (8)-(10) with the unit tangent (cos gamma_p, sin gamma_p) given.
fn errors_along(
    position_ned: PointNed,
    particle_ned: PointNed,
    tangent_ned: VectorNed,
) -> PathErrors {
    let d = position_ned - particle_ned;
    let (c, s) = (tangent_ned.x, tangent_ned.y);
    PathErrors {
        xe_m: d.x * c + d.y * s,
        ye_m: -d.x * s + d.y * c,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn section_vi_path_angle() {
        let p = WaypointPath::from_flat(&[0.0, 0.0, 60.0, 200.0]).unwrap();
        assert!((p.gamma_p_rad(0).to_degrees() - 73.3007).abs() < 1e-3);
        assert!((p.length_m() - 208.806_13).abs() < 1e-4);
    }

    #[test]
    fn particle_walks_segments_and_extends_the_last() {
        let p = WaypointPath::from_flat(&[0.0, 0.0, 100.0, 0.0, 100.0, 50.0]).unwrap();
        assert_eq!(p.segment_at(50.0, 0), 0);
        assert_eq!(p.segment_at(120.0, 0), 1);
        assert_eq!(p.segment_at(500.0, 0), 1);
        assert_eq!(p.segment_at(10.0, 1), 0);
        let q = p.point_at(500.0, 1);
        assert!((q - PointNed::new(100.0, 400.0)).norm() < 1e-9);
    }

    #[test]
    fn nearest_point_walks_the_polyline_and_its_extension() {
        let p = WaypointPath::from_flat(&[0.0, 0.0, 100.0, 0.0, 100.0, 50.0]).unwrap();
        // Beside the first leg, 30 m along it.
        assert_eq!(p.nearest(PointNed::new(30.0, -7.0)), (30.0, 0));
        // Beside the second leg, 20 m into it.
        let (s, k) = p.nearest(PointNed::new(104.0, 20.0));
        assert!((s - 120.0).abs() < 1e-12 && k == 1, "{s} {k}");
        // Past the last waypoint: on its extension.
        let (s, k) = p.nearest(PointNed::new(100.0, 90.0));
        assert!((s - 190.0).abs() < 1e-12 && k == 1);
        // Behind the start: the first waypoint.
        assert_eq!(p.nearest(PointNed::new(-50.0, 3.0)), (0.0, 0));
    }

    #[test]
    fn errors_are_in_the_segment_frame() {
        // Path pointing East: ahead is +East, starboard is South.
        let e = path_errors(
            PointNed::new(-2.0, 3.0),
            PointNed::origin(),
            std::f64::consts::FRAC_PI_2,
        );
        assert!((e.xe_m - 3.0).abs() < 1e-12);
        assert!((e.ye_m - 2.0).abs() < 1e-12);
    }

    #[test]
    fn rejects_degenerate_paths() {
        assert!(WaypointPath::from_flat(&[0.0, 0.0]).is_err());
        assert!(WaypointPath::from_flat(&[0.0, 0.0, 1.0]).is_err());
        assert!(WaypointPath::from_flat(&[0.0, 0.0, 0.0, 0.0]).is_err());
        assert!(WaypointPath::from_flat(&[0.0, 0.0, f64::INFINITY, 1.0]).is_err());
    }
}
