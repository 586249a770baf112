//! The pinhole camera: where f64 camera math meets f32 ray tracing.

use crate::path::CameraPose;
use glam::{DVec3, Vec3A};

/// A pinhole camera for a `width × height` image with vertical field of view
/// `fov_y`. Pixel `(x, y)` covers `[x, x+1) × [y, y+1)` with `y` downwards.
#[derive(Clone, Copy, Debug)]
pub struct PinholeCamera {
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
