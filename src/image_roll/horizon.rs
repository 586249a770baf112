//! The horizon's tilt from a frame's depth: the ground is the plane that
//! holds the most of the frame's points and has none of them beyond it.
//!
//! Each pixel with depth `Z` is the point `X = Z K⁻¹ (x, y, 1)ᵀ`. A plane
//! `n·X = d` (`|n| = 1`, `n` towards the camera) is found by RANSAC over
//! three-point samples (Fischler & Bolles 1981), drawn in a fixed sequence
//! so the answer is the same every run, then fitted to its inliers by
//! least squares (the smallest eigenvector of their scatter). A plane on
//! which the scene stands has every other visible point on the camera's
//! side; a flat face of the object does not (the ground, or the rest of
//! the object, lies beyond it), so such a plane is not taken for the
//! ground. The ground's normal is world up seen from the camera, so the
//! tilt is `atan2(up_x, up_y)` in flyby's camera axes, the same angle as
//! [`crate::roll::tilt`] of a pose.

use super::direct::DepthMap;
use super::motion::Pinhole;
use glam::DVec3;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Every this many pixels, in both directions, a point is taken.
const STRIDE: usize = 3;
/// A point is on a plane when it is within this share of its distance
/// from the camera: the depths are exact to a few parts in 10⁴ (16-bit
/// PNG levels of 1 mm at some metres).
const ON_PLANE_REL: f64 = 2e-3;
/// The ground must hold at least this share of the points.
const MIN_SHARE: f64 = 0.2;
/// At most this share of the points may lie beyond the ground (mixed
/// depths at the object's outline, where they are neither).
const MAX_BEYOND_SHARE: f64 = 0.002;
/// RANSAC samples.
const SAMPLES: usize = 300;

/// World up in the camera's axes (flyby's: +X right, +Y up, looking along
/// −Z), from the ground plane the depth shows; `None` where it shows none.
pub fn ground_up(depth: &DepthMap, camera: &Pinhole) -> Option<DVec3> {
    let points: Vec<DVec3> = (0..depth.height)
        .step_by(STRIDE)
        .flat_map(|y| (0..depth.width).step_by(STRIDE).map(move |x| (x, y)))
        .filter_map(|(x, y)| {
            let z = f64::from(depth.depth[y * depth.width + x]);
            (z.is_finite() && z > 0.0).then(|| {
                DVec3::new(
                    (x as f64 - camera.cx) / camera.focal_px * z,
                    (y as f64 - camera.cy) / camera.focal_px * z,
                    z,
                )
            })
        })
        .collect();
    if points.len() < 100 {
        return None;
    }
    let on = |n: DVec3, d: f64, p: &DVec3| (n.dot(*p) - d).abs() <= ON_PLANE_REL * p.length();
    // Beyond the plane: on the side away from the camera.
    let beyond = |n: DVec3, d: f64| {
        points
            .iter()
            .filter(|p| n.dot(**p) - d < -ON_PLANE_REL * p.length())
            .count()
    };
    let m = points.len() as f64;
    let supports = |n: DVec3, d: f64| beyond(n, d) as f64 <= MAX_BEYOND_SHARE * m;
    let mut best: Option<(usize, DVec3, f64)> = None;
    // Points drawn by Weyl sequences of the golden ratio's powers: spread
    // over the list, the same every run.
    for k in 0..SAMPLES {
        let pick = |a: f64| ((k as f64 * a).fract() * m) as usize;
        let (a, b, c) = (
            points[pick(0.618_033_988_75)],
            points[pick(0.754_877_666_25)],
            points[pick(0.569_840_290_99)],
        );
        let n = (b - a).cross(c - a);
        if n.length() < 1e-12 {
            continue;
        }
        let mut n = n.normalize();
        // Towards the camera (the origin): n·0 − d > 0.
        let mut d = n.dot(a);
        if d > 0.0 {
            n = -n;
            d = -d;
        }
        let count = points.iter().filter(|p| on(n, d, p)).count();
        // Of the planes the scene stands on, the one that holds the most.
        if best.is_none_or(|(c, _, _)| count > c) && supports(n, d) {
            best = Some((count, n, d));
        }
    }
    let (_, n, d) = best?;
    let (n, d) = refit(points.iter().filter(|p| on(n, d, p)))?;
    let count = points.iter().filter(|p| on(n, d, p)).count();
    if (count as f64) < MIN_SHARE * m || !supports(n, d) {
        return None;
    }
    // OpenCV axes (y down, z forward) to flyby's.
    Some(DVec3::new(n.x, -n.y, -n.z))
}

/// The least-squares plane through `points`, its normal towards the camera.
fn refit<'a>(points: impl Iterator<Item = &'a DVec3>) -> Option<(DVec3, f64)> {
    let pts: Vec<DVec3> = points.copied().collect();
    if pts.len() < 3 {
        return None;
    }
    let mean = pts.iter().copied().sum::<DVec3>() / pts.len() as f64;
    let mut scatter = Matrix3::<f64>::zeros();
    for p in &pts {
        let q = *p - mean;
        let v = Vector3::new(q.x, q.y, q.z);
        scatter += v * v.transpose();
    }
    let eig = SymmetricEigen::new(scatter);
    let k = eig.eigenvalues.imin();
    let e = eig.eigenvectors.column(k);
    let mut n = DVec3::new(e[0], e[1], e[2]).normalize();
    let mut d = n.dot(mean);
    if d > 0.0 {
        n = -n;
        d = -d;
    }
    Some((n, d))
}

/// Up is this close to the view axis (the sine of their angle) when the
/// camera looks straight down or up, where no horizon is defined.
const MIN_UP_IN_PLANE: f64 = 0.05;

/// The horizon's tilt of a camera that sees world up as `up` (its axes),
/// radians; `None` when it looks too nearly straight down or up to have one.
pub fn tilt(up: DVec3) -> Option<f64> {
    (up.x.hypot(up.y) >= MIN_UP_IN_PLANE).then(|| up.x.atan2(up.y))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DMat3;

    /// The depth map of a camera above a ground plane (world y = −1) with a
    /// ball on it, looking down at it, tilted by `tilt` about its view axis.
    fn depth_of(tilt: f64, ground: bool) -> (DepthMap, Pinhole) {
        let (w, h) = (240, 135);
        let camera = Pinhole::from_fov_y(36f64.to_radians(), w, h);
        // World from camera (OpenCV axes): look down 20°, then tilt.
        let r = DMat3::from_rotation_x(-20f64.to_radians()) * DMat3::from_rotation_z(tilt);
        let eye = DVec3::new(0.0, -0.5, -4.0);
        let mut depth = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let ray_cam = DVec3::new(
                    (x as f64 - camera.cx) / camera.focal_px,
                    (y as f64 - camera.cy) / camera.focal_px,
                    1.0,
                );
                let ray = r * ray_cam;
                // In these axes y points down: the ground is y = +1.
                let mut s = f64::INFINITY;
                if ground && ray.y > 0.0 {
                    s = (1.0 - eye.y) / ray.y;
                }
                // The ball of radius 0.7 at (0, 0.3, 0).
                let c = DVec3::new(0.0, 0.3, 0.0);
                let (b, q) = (ray.dot(eye - c), (eye - c).length_squared() - 0.49);
                let disc = b * b - ray.length_squared() * q;
                if disc > 0.0 {
                    s = s.min((-b - disc.sqrt()) / ray.length_squared());
                }
                depth.push((s * ray_cam.z) as f32);
            }
        }
        (
            DepthMap {
                width: w,
                height: h,
                depth,
            },
            camera,
        )
    }

    #[test]
    fn the_ground_gives_the_horizons_tilt() {
        for tilt_deg in [0.0, 0.3, -4.0] {
            let (d, camera) = depth_of(f64::to_radians(tilt_deg), true);
            let up = ground_up(&d, &camera).expect("a ground");
            // The camera turned by +tilt about its view axis (OpenCV z,
            // flyby's −Z) sees the horizon turned the other way.
            let measured = tilt(up).expect("a horizon").to_degrees();
            assert!(
                (measured + tilt_deg).abs() < 1e-3,
                "tilt {tilt_deg}°: measured {measured}°"
            );
        }
    }

    #[test]
    fn no_ground_no_tilt() {
        let (d, camera) = depth_of(0.0, false);
        assert_eq!(ground_up(&d, &camera), None);
    }
}
