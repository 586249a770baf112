//! How far a path strays from what its keyframes describe: the promise a
//! keyframe path makes to the person who placed the keyframes.
//!
//! - **elevation excess**: how far the camera's elevation
//!   `asin(y/|p|)` leaves the range of the keyframes' elevations;
//! - **azimuth overshoot**: how far its azimuth about +Y, unwrapped along
//!   the path, leaves the range the keyframes span when each is reached from
//!   the one before the short way round (going round the object the other
//!   way counts as overshoot);
//! - **length ratio**: the path's length over the spherical polyline's,
//!   whose leg from `P₀` to `P₁` (angle θ between them, distances `r₀, r₁`)
//!   is the log spiral `r = r₀^(1−u) r₁^u` over θ, of length
//!   `|r₁ − r₀| √(ln²(r₁/r₀) + θ²) / |ln(r₁/r₀)|` (`r₀θ` when `r₀ = r₁`).

use super::CameraPath;
use super::plan::{azimuth_elevation, unwrapped_azimuths};
use crate::math::wrap;
use glam::DVec3;

/// Samples per segment: the measures are smooth with a few extrema in each.
const SAMPLES_PER_SEGMENT: usize = 64;

/// How far a path strays from its keyframes (angles in degrees).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Excursion {
    /// The most the elevation leaves the keyframes' range.
    pub elevation_excess_deg: f64,
    /// Where (path parameter).
    pub elevation_excess_t: f64,
    /// The most the azimuth leaves the range the keyframes span.
    pub azimuth_overshoot_deg: f64,
    /// Where (path parameter).
    pub azimuth_overshoot_t: f64,
    /// The path's length over the spherical polyline's through the keyframes.
    pub length_ratio: f64,
}

/// The length of the spherical polyline through `keys` (see the module).
pub fn polyline_length(keys: &[DVec3]) -> f64 {
    keys.windows(2)
        .map(|w| {
            let (r0, r1) = (w[0].length(), w[1].length());
            let theta = w[0].angle_between(w[1]);
            let l = (r1 / r0).ln();
            if l.abs() < 1e-12 {
                r0 * theta
            } else {
                (r1 - r0).abs() * (l * l + theta * theta).sqrt() / l.abs()
            }
        })
        .sum()
}

impl CameraPath {
    /// The keyframes' positions, as the path meets them.
    pub fn keyframe_positions(&self) -> Vec<DVec3> {
        self.keyframe_params().iter().map(|&t| self.position(t)).collect()
    }

    /// How far the path strays from its keyframes.
    pub fn excursion(&self) -> Excursion {
        let keys = self.keyframe_positions();
        let directions: Vec<DVec3> = keys.iter().map(|k| k.normalize()).collect();
        let azimuths = unwrapped_azimuths(&directions);
        let elevations: Vec<f64> = directions.iter().map(|d| azimuth_elevation(*d).1).collect();
        let range = |v: &[f64]| {
            v.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)))
        };
        let (e_lo, e_hi) = range(&elevations);
        let (a_lo, a_hi) = range(&azimuths);
        let n = self.segments.len() * SAMPLES_PER_SEGMENT;
        let mut out = Excursion {
            elevation_excess_deg: 0.0,
            elevation_excess_t: 0.0,
            azimuth_overshoot_deg: 0.0,
            azimuth_overshoot_t: 0.0,
            length_ratio: self.length() / polyline_length(&keys),
        };
        let mut azimuth = azimuths[0];
        let mut previous = directions[0];
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let d = self.position(t).normalize();
            let (a, e) = azimuth_elevation(d);
            // Unwrapped along the path; on the vertical axis azimuth stands still.
            if d.x.hypot(d.z) > 1e-9 && previous.x.hypot(previous.z) > 1e-9 {
                azimuth += wrap(a - azimuth_elevation(previous).0);
            }
            previous = d;
            let e_out = (e - e_hi).max(e_lo - e).max(0.0).to_degrees();
            if e_out > out.elevation_excess_deg {
                out.elevation_excess_deg = e_out;
                out.elevation_excess_t = t;
            }
            let a_out = (azimuth - a_hi).max(a_lo - azimuth).max(0.0).to_degrees();
            if a_out > out.azimuth_overshoot_deg {
                out.azimuth_overshoot_deg = a_out;
                out.azimuth_overshoot_t = t;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_polyline_is_an_arc_or_a_log_spiral() {
        let a = DVec3::new(0.0, 0.0, 2.0);
        let b = DVec3::new(2.0, 0.0, 0.0);
        assert!((polyline_length(&[a, b]) - std::f64::consts::PI).abs() < 1e-12);
        // Radial: the spiral is the straight line.
        assert!((polyline_length(&[a, a * 3.0]) - 4.0).abs() < 1e-9);
    }
}
