//! The orbit preset: keyframes on a circle (or a rising spiral) about the
//! object at a fixed distance, chained into a path.
//!
//! Azimuth λ is measured about +Y by the right-hand rule from +Z (λ = 90° is
//! +X); elevation is the angle above the horizontal plane. A keyframe at
//! `(λ, e)` sits at `r·(cos e sin λ, sin e, cos e cos λ)`.

use super::{CameraPath, Keyframe, Orientation};
use glam::DVec3;
use std::f64::consts::TAU;

/// An orbit, angles in radians.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Orbit {
    /// Distance from the object.
    pub radius: f64,
    /// Elevation above the horizontal plane at the start, radians.
    pub start_elevation: f64,
    /// The same at the end.
    pub end_elevation: f64,
    /// Azimuth about world +Y at the start, radians (0 on +Z, towards +X).
    pub start_azimuth: f64,
    /// Signed: positive turns right-handed about +Y.
    pub sweep: f64,
    /// Keyframe positions: for a closed orbit (|sweep| = 360°) the distinct
    /// ones (the loop returns to the first), otherwise both ends included.
    pub keyframes: usize,
}

/// How far a path strays from its intended orbit.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct OrbitDeviation {
    /// Largest angle, seen from the object, between the camera and the
    /// intended orbit at the same azimuth (degrees).
    pub max_angle_deg: f64,
    /// The same as a length: `radius · angle`.
    pub max_distance: f64,
}

/// Relative tolerance for "the sweep is a whole turn".
const WHOLE_TURN_TOL: f64 = 1e-12;
/// Samples per segment when measuring the deviation: the deviation is a
/// smooth function with a few extrema per segment.
const DEVIATION_SAMPLES: usize = 256;

impl Orbit {
    /// Whether the orbit is a closed loop (a sweep of ±360° at one elevation).
    pub fn is_closed(&self) -> bool {
        (self.sweep.abs() - TAU).abs() <= WHOLE_TURN_TOL * TAU && self.start_elevation == self.end_elevation
    }

    /// The intended camera position at fraction `u ∈ [0, 1]` of the sweep.
    pub fn at(&self, u: f64) -> DVec3 {
        let (lambda, e) = (
            self.start_azimuth + self.sweep * u,
            self.start_elevation + (self.end_elevation - self.start_elevation) * u,
        );
        DVec3::new(e.cos() * lambda.sin(), e.sin(), e.cos() * lambda.cos()) * self.radius
    }

    /// The chain's keyframes: the first level, the others free (the RMDF
    /// carries the frame on). A closed orbit's last keyframe is its first.
    pub fn keyframes(&self) -> Vec<Keyframe> {
        let segments = if self.is_closed() {
            self.keyframes
        } else {
            self.keyframes - 1
        };
        (0..=segments)
            .map(|i| Keyframe {
                position: if i == segments && self.is_closed() {
                    self.at(0.0)
                } else {
                    self.at(i as f64 / segments as f64)
                },
                orientation: if i == 0 { Orientation::LEVEL } else { Orientation::Free },
            })
            .collect()
    }

    /// The deviation of `path` from this orbit, over a dense sampling.
    pub fn deviation(&self, path: &CameraPath) -> OrbitDeviation {
        let n = path.segments.len() * DEVIATION_SAMPLES;
        let start = self.at(0.0);
        let mut azimuth = 0.0;
        let mut previous = start;
        let mut max: f64 = 0.0;
        for i in 0..=n {
            let p = path.position(i as f64 / n as f64);
            // Unwrapped azimuth travelled, in the sweep's sense.
            let step = horizontal_angle(previous, p);
            azimuth += step;
            previous = p;
            let u = if self.sweep == 0.0 {
                0.0
            } else {
                (azimuth / self.sweep).clamp(0.0, 1.0)
            };
            let e = self.start_elevation + (self.end_elevation - self.start_elevation) * u;
            let elevation = (p.y / p.length()).clamp(-1.0, 1.0).asin();
            max = max.max((elevation - e).abs());
        }
        OrbitDeviation {
            max_angle_deg: max.to_degrees(),
            max_distance: max * self.radius,
        }
    }
}

/// The signed angle about +Y (right-handed) from `a` to `b`, seen from above.
fn horizontal_angle(a: DVec3, b: DVec3) -> f64 {
    let (la, lb) = (a.x.atan2(a.z), b.x.atan2(b.z));
    crate::math::wrap(lb - la)
}
