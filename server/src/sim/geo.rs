//! Positions: the session's local north/east plane and geodetic latitude and longitude.
//!
//! The physics works in metres north (x) and east (y) of the session origin. Clients and
//! chart displays want latitude and longitude, so positions are mapped through a local
//! tangent plane at the origin, scaled by the WGS-84 meridian and prime-vertical radii of
//! curvature at the origin latitude. Over the few tens of kilometres of a bridge exercise
//! this is accurate to well under a metre, and it is exactly invertible.

/// WGS-84 semi-major axis, metres.
const WGS84_A_M: f64 = 6_378_137.0;
/// WGS-84 flattening.
const WGS84_F: f64 = 1.0 / 298.257_223_563;

/// The tangent plane at a session origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalTangentPlane {
    origin_lat_deg: f64,
    origin_lon_deg: f64,
    /// Metres per radian of latitude: the meridian radius of curvature M.
    north_m_per_rad: f64,
    /// Metres per radian of longitude: N cos φ₀, N the prime-vertical radius.
    east_m_per_rad: f64,
}

impl LocalTangentPlane {
    /// The plane at `origin_lat_deg`, `origin_lon_deg`. The latitude must be away from the
    /// poles (|φ| ≤ 89°), where a plane of constant east scale degenerates.
    pub fn new(origin_lat_deg: f64, origin_lon_deg: f64) -> Self {
        let e2 = WGS84_F * (2.0 - WGS84_F);
        let phi = origin_lat_deg.to_radians();
        let w2 = 1.0 - e2 * phi.sin().powi(2);
        let meridian = WGS84_A_M * (1.0 - e2) / (w2 * w2.sqrt());
        let prime_vertical = WGS84_A_M / w2.sqrt();
        LocalTangentPlane {
            origin_lat_deg,
            origin_lon_deg,
            north_m_per_rad: meridian,
            east_m_per_rad: prime_vertical * phi.cos(),
        }
    }

    pub fn origin(&self) -> (f64, f64) {
        (self.origin_lat_deg, self.origin_lon_deg)
    }

    /// Latitude and longitude (degrees, longitude in [-180, 180)) of a local position.
    pub fn to_geodetic(&self, north_m: f64, east_m: f64) -> (f64, f64) {
        let lat = self.origin_lat_deg + (north_m / self.north_m_per_rad).to_degrees();
        let lon = self.origin_lon_deg + (east_m / self.east_m_per_rad).to_degrees();
        (lat, wrap_lon(lon))
    }

    /// The local position (metres north, metres east) of a latitude and longitude. The
    /// longitude difference is taken the short way round, across the antimeridian if
    /// need be.
    pub fn to_local(&self, lat_deg: f64, lon_deg: f64) -> (f64, f64) {
        let north = (lat_deg - self.origin_lat_deg).to_radians() * self.north_m_per_rad;
        let east = wrap_lon(lon_deg - self.origin_lon_deg).to_radians() * self.east_m_per_rad;
        (north, east)
    }
}

/// Longitude wrapped to [-180, 180).
fn wrap_lon(lon_deg: f64) -> f64 {
    (lon_deg + 180.0).rem_euclid(360.0) - 180.0
}

/// An angle wrapped to [0, 360).
pub fn wrap_360(deg: f64) -> f64 {
    let w = deg.rem_euclid(360.0);
    // rem_euclid of a tiny negative angle rounds to 360 itself.
    if w >= 360.0 {
        0.0
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn one_degree_at_the_equator() {
        let p = LocalTangentPlane::new(0.0, 0.0);
        // Published WGS-84 lengths of a degree at the equator: 110 574.3 m of latitude,
        // 111 319.5 m of longitude.
        let (n, _) = p.to_local(1.0, 0.0);
        assert!(close(n, 110_574.3, 0.1), "{n}");
        let (_, e) = p.to_local(0.0, 1.0);
        assert!(close(e, 111_319.5, 0.1), "{e}");
    }

    #[test]
    fn one_degree_at_45_north() {
        let p = LocalTangentPlane::new(45.0, 10.0);
        // The usual series for the length of a degree at latitude φ:
        // 111 132.92 − 559.82 cos 2φ + 1.175 cos 4φ of latitude (111 131.75 m at 45°),
        // 111 412.84 cos φ − 93.5 cos 3φ + 0.118 cos 5φ of longitude (78 846.3 m).
        let (n, _) = p.to_local(46.0, 10.0);
        assert!(close(n, 111_131.75, 0.1), "{n}");
        let (_, e) = p.to_local(45.0, 11.0);
        assert!(close(e, 78_846.3, 1.0), "{e}");
    }

    #[test]
    fn round_trip() {
        let p = LocalTangentPlane::new(35.40, 139.80);
        for (n, e) in [(0.0, 0.0), (1234.5, -678.9), (-20_000.0, 35_000.0)] {
            let (lat, lon) = p.to_geodetic(n, e);
            let (n2, e2) = p.to_local(lat, lon);
            assert!(
                close(n, n2, 1e-6) && close(e, e2, 1e-6),
                "{n},{e} -> {n2},{e2}"
            );
        }
        assert_eq!(p.to_geodetic(0.0, 0.0), (35.40, 139.80));
    }

    #[test]
    fn across_the_antimeridian() {
        let p = LocalTangentPlane::new(0.0, 179.99);
        let (_, e) = p.to_local(0.0, -179.99);
        assert!(close(e, 0.02 * 111_319.49, 0.1), "{e}");
        let (_, lon) = p.to_geodetic(0.0, e);
        assert!(close(lon, -179.99, 1e-9), "{lon}");
    }

    #[test]
    fn wrapping() {
        assert_eq!(wrap_360(0.0), 0.0);
        assert_eq!(wrap_360(360.0), 0.0);
        assert_eq!(wrap_360(-90.0), 270.0);
        assert_eq!(wrap_360(725.0), 5.0);
        assert_eq!(wrap_360(-1e-17), 0.0);
        assert_eq!(wrap_lon(180.0), -180.0);
        assert_eq!(wrap_lon(-181.0), 179.0);
    }
}
