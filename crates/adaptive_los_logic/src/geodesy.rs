//! Geodetic positions (WGS84 latitude, longitude) to the local NED plane
//! of a datum, and back.
//!
//! The plane is the azimuthal equidistant projection about the datum
//! (GeographicLib's `AzimuthalEquidistant`), computed with the geodesic
//! solutions of `geographiclib-rs` (Karney 2013, accurate to nanometres):
//! a point at geodesic distance s and azimuth alpha from the datum maps to
//! (s cos alpha, s sin alpha). Distances and bearings from the datum are
//! exact; between two other points the plane's distance differs from the
//! geodesic by less than 1 mm over 10 km (see the tests), far below any
//! fix's error, and the map has no singularity short of the antipode.

use adaptive_los_core::PointNed;
use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};

/// A latitude or longitude that is not a place on WGS84.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum GeodesyError {
    /// Not finite, or outside [-90, 90].
    #[error("latitude {0} deg is not in [-90, 90]")]
    Latitude(f64),
    /// Not finite, or outside [-180, 180].
    #[error("longitude {0} deg is not in [-180, 180]")]
    Longitude(f64),
}

/// The origin of the local NED plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Datum {
    /// Latitude, degrees North (WGS84).
    pub latitude_deg: f64,
    /// Longitude, degrees East (WGS84).
    pub longitude_deg: f64,
}

impl Datum {
    /// A datum, if the angles are finite and in range.
    ///
    /// # Errors
    /// See [`check_lat_lon`].
    pub fn new(latitude_deg: f64, longitude_deg: f64) -> Result<Datum, GeodesyError> {
        check_lat_lon(latitude_deg, longitude_deg)?;
        Ok(Datum {
            latitude_deg,
            longitude_deg,
        })
    }

    /// A geodetic position in the datum's NED plane, metres. Positions
    /// must be checked with [`check_lat_lon`] first.
    pub fn to_ned(&self, latitude_deg: f64, longitude_deg: f64) -> PointNed {
        let (s12_m, azi1_deg, _azi2, _a12): (f64, f64, f64, f64) = Geodesic::wgs84().inverse(
            self.latitude_deg,
            self.longitude_deg,
            latitude_deg,
            longitude_deg,
        );
        let (s, c) = azi1_deg.to_radians().sin_cos();
        PointNed::new(s12_m * c, s12_m * s)
    }

    /// The geodetic position (latitude, longitude, degrees) of a point of
    /// the datum's NED plane.
    pub fn to_geodetic(&self, p: PointNed) -> (f64, f64) {
        let s12_m = p.x.hypot(p.y);
        let azi1_deg = p.y.atan2(p.x).to_degrees();
        Geodesic::wgs84().direct(self.latitude_deg, self.longitude_deg, azi1_deg, s12_m)
    }
}

/// Latitude in [-90, 90] and longitude in [-180, 180] degrees, both finite.
///
/// # Errors
/// The first of the two that is not.
pub fn check_lat_lon(latitude_deg: f64, longitude_deg: f64) -> Result<(), GeodesyError> {
    if !(latitude_deg.is_finite() && latitude_deg.abs() <= 90.0) {
        return Err(GeodesyError::Latitude(latitude_deg));
    }
    if !(longitude_deg.is_finite() && longitude_deg.abs() <= 180.0) {
        return Err(GeodesyError::Longitude(longitude_deg));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Published lengths of one degree on WGS84 (a = 6378137 m,
    /// 1/f = 298.257223563; NGA's "length of a degree" tables): along the
    /// equator a pi/180 = 111 319.4908 m; of meridian at the equator
    /// 110 574.2758 m = a (1 - e^2) pi/180 and at the pole 111 693.9796 m
    /// = a / sqrt(1 - e^2) pi/180 (local values, so
    /// measured over a 0.001 deg span).
    #[test]
    fn degree_lengths_match_published_values() {
        let e = Datum::new(0.0, 0.0).unwrap().to_ned(0.0, 1.0);
        assert!(
            e.x.abs() < 1e-6 && (e.y - 111_319.490_8).abs() < 1e-4,
            "{e:?}"
        );
        let m = Datum::new(-0.0005, 10.0).unwrap().to_ned(0.0005, 10.0);
        assert!(
            (1e3 * m.x - 110_574.275_8).abs() < 1e-3 && m.y.abs() < 1e-9,
            "{m:?}"
        );
        let p = Datum::new(89.998, 0.0).unwrap().to_ned(89.999, 0.0);
        assert!((1e3 * p.x - 111_693.979_6).abs() < 1e-3, "{p:?}");
    }

    /// GeographicLib's documented inverse example, Wellington to Salamanca:
    /// s12 = 19 959 679.267353 m, azi1 = 161.067669986 deg.
    #[test]
    fn karney_inverse_example() {
        let d = Datum::new(-41.32, 174.81).unwrap();
        let p = d.to_ned(40.96, -5.50);
        let s = p.x.hypot(p.y);
        assert!((s - 19_959_679.267_353).abs() < 1e-5, "{s}");
        assert!((p.y.atan2(p.x).to_degrees() - 161.067_669_986).abs() < 1e-8);
    }

    #[test]
    fn round_trip_and_local_error_over_10_km() {
        let datum = Datum::new(63.4305, 10.3951).unwrap(); // Trondheim harbour
        let mut worst_m: f64 = 0.0;
        for k in 0..36 {
            let a = f64::from(k) * 10f64.to_radians();
            let p = PointNed::new(10_000.0 * a.cos(), 10_000.0 * a.sin());
            let (lat, lon) = datum.to_geodetic(p);
            let back = datum.to_ned(lat, lon);
            assert!((back - p).norm() < 1e-6, "{p:?} -> {back:?}");
            // The plane between two points 10 km out and 10 deg apart
            // against the geodesic between them.
            let b = f64::from(k + 1) * 10f64.to_radians();
            let q = PointNed::new(10_000.0 * b.cos(), 10_000.0 * b.sin());
            let (lat2, lon2) = datum.to_geodetic(q);
            let geodesic_m: f64 = Geodesic::wgs84().inverse(lat, lon, lat2, lon2);
            worst_m = worst_m.max(((q - p).norm() - geodesic_m).abs());
        }
        // Printed for the README's figure (cargo test -- --nocapture).
        println!("azimuthal equidistant plane vs geodesic, 10 km out: {worst_m:.2e} m");
        assert!(worst_m < 1e-3, "plane vs geodesic: {worst_m} m");
    }

    /// What a "flat earth" would cost: the plate carree (north = M dlat,
    /// east = N cos(lat0) dlon with the datum's radii of curvature), used
    /// by many hand-written conversions, against this map, 10 km out.
    #[test]
    fn a_plate_carree_is_metres_off_over_10_km() {
        let (a, f) = (6_378_137.0_f64, 1.0 / 298.257_223_563);
        let e2 = f * (2.0 - f);
        let mut worst = [0.0_f64; 2];
        for (i, lat0) in [0.0_f64, 63.44].into_iter().enumerate() {
            let datum = Datum::new(lat0, 10.4).unwrap();
            let s2 = lat0.to_radians().sin().powi(2);
            let m = a * (1.0 - e2) / (1.0 - e2 * s2).powf(1.5);
            let n = a / (1.0 - e2 * s2).sqrt();
            for k in 0..72 {
                let b = f64::from(k) * 5f64.to_radians();
                let p = PointNed::new(10_000.0 * b.cos(), 10_000.0 * b.sin());
                let (lat, lon) = datum.to_geodetic(p);
                let flat = PointNed::new(
                    m * (lat - lat0).to_radians(),
                    n * lat0.to_radians().cos() * (lon - 10.4).to_radians(),
                );
                worst[i] = worst[i].max((flat - p).norm());
            }
        }
        println!(
            "plate carree vs azimuthal equidistant, 10 km out: {:.2} m at 0 deg, {:.2} m at 63.44 deg",
            worst[0], worst[1]
        );
        // The meridians converge: d^2 tan(lat) / (2 N) = 15.7 m due East,
        // 18 m at the worst bearing, 63.44 deg North.
        assert!(worst[1] > 10.0 && worst[1] < 25.0, "{worst:?}");
    }

    #[test]
    fn bad_angles_are_refused() {
        assert!(Datum::new(91.0, 0.0).is_err());
        assert!(Datum::new(0.0, f64::NAN).is_err());
        assert!(Datum::new(0.0, -180.5).is_err());
        assert!(check_lat_lon(-90.0, 180.0).is_ok());
    }
}
