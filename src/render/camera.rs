//! The pinhole camera: where f64 camera math meets f32 ray tracing.

use super::accel::LANES;
use super::sampler::SAMPLE_REACH;
use crate::path::CameraPose;
use glam::{DVec3, Vec3A};

/// How far above zero a pixel's least unnormalised direction `y` must be
/// for [`PinholeCamera::pixel_rays_rise`]: the f32 directions' rounding is
/// about 1e-7 of their length (≤ 3 for any field of view under 140°).
const RISE_MARGIN: f64 = 1e-5;

/// The pinhole model of a `width × height` image with vertical field of view
/// `fov_y`, in the terms other tools use: focal lengths and principal point
/// in pixels, for the image coordinates in which pixel `(i, j)` covers
/// `[i, i+1) × [j, j+1)` (its centre is `(i + ½, j + ½)`; OpenCV puts pixel
/// centres on whole numbers, so its `cx, cy` are these minus ½). Pixels are
/// square: `fx = fy = (height / 2) / tan(fov_y / 2)`, `cx = width / 2`,
/// `cy = height / 2`, and `fov_x = 2 atan(tan(fov_y / 2) · width / height)`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Intrinsics {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Vertical field of view, degrees.
    pub fov_y_deg: f64,
    /// Horizontal field of view, degrees.
    pub fov_x_deg: f64,
    /// Focal length in pixels, horizontally.
    pub fx: f64,
    /// Focal length in pixels, vertically (= `fx`).
    pub fy: f64,
    /// Principal point, pixels from the left edge.
    pub cx: f64,
    /// Principal point, pixels from the top edge.
    pub cy: f64,
}

impl Intrinsics {
    /// The pinhole of a `width × height` image with vertical field of view `fov_y` (radians).
    pub fn new(fov_y: f64, width: u32, height: u32) -> Intrinsics {
        let (w, h) = (f64::from(width), f64::from(height));
        let half_h = (0.5 * fov_y).tan();
        let f = 0.5 * h / half_h;
        Intrinsics {
            width,
            height,
            fov_y_deg: fov_y.to_degrees(),
            fov_x_deg: (2.0 * (half_h * w / h).atan()).to_degrees(),
            fx: f,
            fy: f,
            cx: 0.5 * w,
            cy: 0.5 * h,
        }
    }
}

/// A pinhole camera for a `width × height` image with vertical field of view
/// `fov_y`. Pixel `(x, y)` covers `[x, x+1) × [y, y+1)` with `y` downwards.
#[derive(Clone, Copy, Debug)]
pub struct PinholeCamera {
    /// The eye (the pinhole) in world coordinates.
    pub origin: Vec3A,
    right: Vec3A,
    up: Vec3A,
    forward: Vec3A,
    /// Half-extents of the image plane at distance 1.
    half_w: f32,
    half_h: f32,
    width: f32,
    height: f32,
    pose: CameraPose,
}

impl PinholeCamera {
    /// The camera at `pose` for a `width × height` image, vertical field of view `fov_y` (radians).
    pub fn new(pose: CameraPose, fov_y: f64, width: u32, height: u32) -> Self {
        let half_h = (0.5 * fov_y).tan();
        let half_w = half_h * f64::from(width) / f64::from(height);
        PinholeCamera {
            origin: pose.position.as_vec3a(),
            right: pose.right().as_vec3a(),
            up: pose.up().as_vec3a(),
            forward: pose.forward().as_vec3a(),
            half_w: half_w as f32,
            half_h: half_h as f32,
            width: width as f32,
            height: height as f32,
            pose,
        }
    }

    /// The unit direction through the image point `(px, py)` in pixels.
    #[inline(always)]
    pub fn direction(&self, px: f32, py: f32) -> Vec3A {
        let sx = (2.0 * px / self.width - 1.0) * self.half_w;
        let sy = (1.0 - 2.0 * py / self.height) * self.half_h;
        (self.forward + self.right * sx + self.up * sy).normalize()
    }

    /// [`direction`](Self::direction) for [`LANES`] image points at once:
    /// the same operations in the same order (so the same bits), in
    /// lane-parallel loops that vectorise.
    #[inline(always)]
    pub fn directions(&self, px: &[f32; LANES], py: &[f32; LANES]) -> [Vec3A; LANES] {
        let mut d = [[0f32; LANES]; 3];
        for k in 0..LANES {
            let sx = (2.0 * px[k] / self.width - 1.0) * self.half_w;
            let sy = (1.0 - 2.0 * py[k] / self.height) * self.half_h;
            for (a, da) in d.iter_mut().enumerate() {
                da[k] = self.forward[a] + self.right[a] * sx + self.up[a] * sy;
            }
        }
        // glam's `normalize`: each component over √((x² + y²) + z²).
        let mut len = [0f32; LANES];
        for k in 0..LANES {
            len[k] = (d[0][k] * d[0][k] + d[1][k] * d[1][k] + d[2][k] * d[2][k]).sqrt();
        }
        for da in &mut d {
            for k in 0..LANES {
                da[k] /= len[k];
            }
        }
        let mut out = [Vec3A::ZERO; LANES];
        for (k, o) in out.iter_mut().enumerate() {
            *o = Vec3A::new(d[0][k], d[1][k], d[2][k]);
        }
        out
    }

    /// Image size in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width as u32, self.height as u32)
    }

    /// Eye, image right, image up and view axis (unit), as rays use them.
    pub fn axes(&self) -> (Vec3A, Vec3A, Vec3A, Vec3A) {
        (self.origin, self.right, self.up, self.forward)
    }

    /// Half-extents of the image plane at distance 1.
    pub fn half_extents(&self) -> (f32, f32) {
        (self.half_w, self.half_h)
    }

    /// Whether every camera ray of pixel `(x, y)` climbs (direction `y >
    /// 0`), wherever in the pixel's reach (`SAMPLE_REACH`) its sample
    /// falls. A direction's unnormalised `y` is affine in the image point,
    /// so its least value over the reach is at a corner; it is computed in
    /// f64 and must clear `RISE_MARGIN`, far above the f32 rounding of the
    /// rays' own directions.
    pub fn pixel_rays_rise(&self, x: u32, y: u32) -> bool {
        let (f, r, u) = (f64::from(self.forward.y), f64::from(self.right.y), f64::from(self.up.y));
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        let reach = f64::from(SAMPLE_REACH);
        let corners_x = [f64::from(x) - reach, f64::from(x) + 1.0 + reach];
        let corners_y = [f64::from(y) - reach, f64::from(y) + 1.0 + reach];
        corners_x.iter().all(|&px| {
            corners_y.iter().all(|&py| {
                let sx = (2.0 * px / w - 1.0) * f64::from(self.half_w);
                let sy = (1.0 - 2.0 * py / h) * f64::from(self.half_h);
                f + r * sx + u * sy > RISE_MARGIN
            })
        })
    }

    /// The view axis.
    pub fn forward(&self) -> Vec3A {
        self.forward
    }

    /// The image point (pixels) of a world point in front of the camera, in
    /// f64: the camera model's projection, for tests and overlays.
    pub fn project(&self, world: DVec3) -> Option<(f64, f64)> {
        let d = world - self.pose.position;
        let z = d.dot(self.pose.forward());
        if z <= 0.0 {
            return None;
        }
        let sx = d.dot(self.pose.right()) / z / f64::from(self.half_w);
        let sy = d.dot(self.pose.up()) / z / f64::from(self.half_h);
        Some((
            (sx + 1.0) * 0.5 * f64::from(self.width),
            (1.0 - sy) * 0.5 * f64::from(self.height),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::level_frame;
    use glam::DQuat;

    #[test]
    fn lane_directions_are_the_single_ones_bit_for_bit() {
        let position = DVec3::new(0.7, -0.3, 2.0);
        let frame = level_frame(position.normalize()).unwrap();
        let pose = CameraPose::from_frame_rotation(position, DQuat::from_mat3(&frame.to_mat3()));
        let cam = PinholeCamera::new(pose, 40f64.to_radians(), 1280, 720);
        let px: [f32; LANES] = std::array::from_fn(|k| k as f32 * 83.37 - 0.49);
        let py: [f32; LANES] = std::array::from_fn(|k| 719.9 - k as f32 * 47.11);
        for (k, d) in cam.directions(&px, &py).iter().enumerate() {
            let one = cam.direction(px[k], py[k]);
            assert_eq!(
                d.to_array().map(f32::to_bits),
                one.to_array().map(f32::to_bits),
                "lane {k}"
            );
        }
    }

    #[test]
    fn rising_pixels_have_only_rising_rays() {
        // Looking down at the origin from above: the horizon crosses the frame.
        let position = DVec3::new(0.0, 0.3, 2.0);
        let frame = level_frame(position.normalize()).unwrap();
        let pose = CameraPose::from_frame_rotation(position, DQuat::from_mat3(&frame.to_mat3()));
        let cam = PinholeCamera::new(pose, 60f64.to_radians(), 64, 48);
        let mut rising = 0;
        for y in 0..48 {
            for x in 0..64 {
                let rises = cam.pixel_rays_rise(x, y);
                rising += usize::from(rises);
                // The extreme sample positions and a grid between them.
                let lowest = (0..=8)
                    .flat_map(|i| (0..=8).map(move |j| (i as f32 / 8.0, j as f32 / 8.0)))
                    .map(|(i, j)| {
                        let (px, py) = (x as f32 - SAMPLE_REACH + 2.0 * i, y as f32 - SAMPLE_REACH + 2.0 * j);
                        cam.direction(px, py).y
                    })
                    .fold(f32::INFINITY, f32::min);
                if rises {
                    assert!(lowest > 0.0, "pixel ({x}, {y})");
                }
                // Only pixels within a sample's reach of the horizon are in doubt.
                if lowest > 0.01 {
                    assert!(rises, "pixel ({x}, {y})");
                }
            }
        }
        assert!(rising > 200 && rising < 64 * 48 - 200, "{rising}");
    }

    /// A tilted camera off the origin, 640×360 with a 40° field of view.
    fn tilted_camera() -> (CameraPose, Intrinsics, PinholeCamera) {
        let pose = CameraPose {
            position: DVec3::new(0.3, 0.2, 4.0),
            orientation: DQuat::from_rotation_y(0.2) * DQuat::from_rotation_x(-0.1),
        };
        let fov = 40f64.to_radians();
        (
            pose,
            Intrinsics::new(fov, 640, 360),
            PinholeCamera::new(pose, fov, 640, 360),
        )
    }

    /// The intrinsics say where the camera model puts a point: `u = fx·x/z +
    /// cx`, `v = cy − fy·y/z` in camera coordinates (`z` the depth).
    #[test]
    fn intrinsics_agree_with_the_projection() {
        let (pose, k, cam) = tilted_camera();
        assert_eq!(k.fx, k.fy);
        assert!((k.fov_x_deg - 65.810435017).abs() < 1e-8, "{}", k.fov_x_deg);
        for world in [DVec3::ZERO, DVec3::new(0.5, -0.4, 0.2), DVec3::new(-0.7, 0.3, -0.5)] {
            let c = pose.orientation.inverse() * (world - pose.position);
            let (x, y, z) = (c.x, c.y, -c.z);
            let (u, v) = cam.project(world).unwrap();
            // The camera keeps its half-extents in f32 (6e-8 relative).
            let pixel_tolerance = 1e-4;
            assert!((u - (k.fx * x / z + k.cx)).abs() < pixel_tolerance, "{u}");
            assert!((v - (k.cy - k.fy * y / z)).abs() < pixel_tolerance, "{v}");
        }
    }
}
