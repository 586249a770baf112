//! A COLMAP text model (`cameras.txt`, `images.txt`, `points3D.txt`, as
//! COLMAP's `Reconstruction::ReadText` reads them) of a scene's frames:
//! one `PINHOLE` camera, one image per frame, and points on the mesh with
//! their tracks ([`super::tracks`]).
//!
//! COLMAP's image poses are world-to-camera in OpenCV camera axes (`+X`
//! right, `+Y` down, looking along `+Z`); flyby's are world-from-camera in
//! OpenGL axes (`+Y` up, looking along `−Z`). With `F = diag(1, −1, −1)`
//! (a half turn about the camera's `X`) and flyby's `R`, `p`:
//!
//! ```text
//! R_colmap = F · Rᵀ,   t = −R_colmap · p,   q_colmap = q_F ⊗ q̄ = (x, w, z, −y)
//! ```
//!
//! for flyby's unit quaternion `q = (w, x, y, z)`: exact, with no matrix to
//! quaternion round-off. A point `X` projects to `u = fx·x/z + cx`,
//! `v = fy·y/z + cy` with `(x, y, z) = R_colmap·X + t`, in COLMAP's pixel
//! convention (the centre of the first pixel at (0.5, 0.5)), which is
//! flyby's. Numbers are written in Rust's shortest round-trip form, so they
//! read back as the same f64.

use super::tracks::TrackedPoint;
use crate::poses::FramePose;
use crate::render::camera::Intrinsics;
use glam::{DMat3, DVec3};
use std::fmt::Write;

/// A frame's camera as COLMAP stores it: world-to-camera in OpenCV axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColmapPose {
    /// `[qw, qx, qy, qz]`, `qw ≥ 0`.
    pub q: [f64; 4],
    /// The translation `t`.
    pub t: [f64; 3],
    /// The rotation as a matrix, for projecting.
    pub rotation: DMat3,
}

impl ColmapPose {
    /// COLMAP's form of `pose` (see the module documentation).
    pub fn of(pose: &FramePose) -> ColmapPose {
        let [w, x, y, z] = pose.orientation;
        let q = [x, w, z, -y];
        let q = if q[0] < 0.0 { q.map(|c| -c) } else { q };
        let m = pose.world_from_camera;
        let column = |j: usize| DVec3::new(m[0][j], m[1][j], m[2][j]);
        // Rows of F·Rᵀ: the camera's +X, −Y, −Z in world coordinates.
        let rows = [column(0), -column(1), -column(2)];
        let rotation = DMat3::from_cols_array_2d(&rows.map(|r| r.to_array())).transpose();
        let p = DVec3::from(pose.position);
        let t = rows.map(|r| -r.dot(p));
        ColmapPose { q, t, rotation }
    }

    /// Where world point `x` lands in the image, and its depth along the
    /// view axis (positive in front of the camera).
    pub fn project(&self, intrinsics: &Intrinsics, x: DVec3) -> ([f64; 2], f64) {
        let c = self.rotation * x + DVec3::from(self.t);
        let i = intrinsics;
        ([i.fx * c.x / c.z + i.cx, i.fy * c.y / c.z + i.cy], c.z)
    }
}

/// The first line of every file of the model: a comment (COLMAP skips
/// it) by which a later export knows the file as its own to replace.
pub const HEADER: &str = concat!("# Written by flyby ", env!("CARGO_PKG_VERSION"), "\n");

/// Whether `bytes` are a model file that flyby wrote (any version).
pub fn written_by_flyby(bytes: &[u8]) -> bool {
    bytes.starts_with(b"# Written by flyby ")
}

/// `cameras.txt`: the one pinhole camera, id 1.
pub fn cameras_txt(i: &Intrinsics) -> String {
    format!(
        "{HEADER}# Camera list with one line of data per camera:\n\
         #   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n\
         # Number of cameras: 1\n\
         1 PINHOLE {} {} {} {} {} {}\n",
        i.width, i.height, i.fx, i.fy, i.cx, i.cy
    )
}

/// `images.txt` and `points3D.txt` of the frames `poses` (image `k + 1`
/// is `poses[k]`, named `names[k]`) and the tracked points (point `k + 1`
/// is `points[k]`; their tracks index `poses`).
pub fn images_and_points_txt(poses: &[FramePose], names: &[String], points: &[TrackedPoint]) -> (String, String) {
    assert_eq!(poses.len(), names.len());
    // Each image's observations in point order: (x, y, point id).
    let mut seen: Vec<Vec<([f64; 2], usize)>> = vec![Vec::new(); poses.len()];
    // Each point's track: (image id, index among that image's observations).
    let mut tracks: Vec<Vec<(usize, usize)>> = Vec::with_capacity(points.len());
    for (k, p) in points.iter().enumerate() {
        tracks.push(
            p.track
                .iter()
                .map(|&(image, xy)| {
                    seen[image].push((xy, k + 1));
                    (image + 1, seen[image].len() - 1)
                })
                .collect(),
        );
    }
    let observations: usize = seen.iter().map(Vec::len).sum();
    let mean = |n: usize, of: usize| if of == 0 { 0.0 } else { n as f64 / of as f64 };
    let mut images = format!(
        "{HEADER}# Image list with two lines of data per image:\n\
         #   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n\
         #   POINTS2D[] as (X, Y, POINT3D_ID)\n\
         # Number of images: {}, mean observations per image: {}\n",
        poses.len(),
        mean(observations, poses.len())
    );
    for (k, (pose, name)) in poses.iter().zip(names).enumerate() {
        let c = ColmapPose::of(pose);
        let [qw, qx, qy, qz] = c.q;
        let [tx, ty, tz] = c.t;
        let _ = writeln!(images, "{} {qw} {qx} {qy} {qz} {tx} {ty} {tz} 1 {name}", k + 1);
        let line: Vec<String> = seen[k].iter().map(|([x, y], id)| format!("{x} {y} {id}")).collect();
        images.push_str(&line.join(" "));
        images.push('\n');
    }
    let mut text = format!(
        "{HEADER}# 3D point list with one line of data per point:\n\
         #   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n\
         # Number of points: {}, mean track length: {}\n",
        points.len(),
        mean(observations, points.len())
    );
    for (k, (p, track)) in points.iter().zip(&tracks).enumerate() {
        let [x, y, z] = p.position;
        let [r, g, b] = p.color;
        let _ = write!(text, "{} {x} {y} {z} {r} {g} {b} 0", k + 1);
        for (image, index) in track {
            let _ = write!(text, " {image} {index}");
        }
        text.push('\n');
    }
    (images, text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DQuat;

    #[test]
    fn the_quaternion_is_the_matrix() {
        let q = DQuat::from_euler(glam::EulerRot::YXZ, 0.7, -0.3, 0.2);
        let m = glam::DMat3::from_quat(q);
        let pose = FramePose {
            frame: 0,
            t: 0.0,
            time_s: 0.0,
            position: [1.0, 2.0, 3.0],
            orientation: [q.w, q.x, q.y, q.z],
            world_from_camera: [0, 1, 2].map(|r| m.row(r).to_array()),
            distance: 14f64.sqrt(),
            omega1: 0.0,
            omega1_erf: 0.0,
        };
        let c = ColmapPose::of(&pose);
        let [w, x, y, z] = c.q;
        let from_q = DMat3::from_quat(DQuat::from_xyzw(x, y, z, w));
        assert!(from_q.abs_diff_eq(c.rotation, 1e-15), "{from_q} {}", c.rotation);
        // The camera centre projects nowhere: it is the origin of camera space.
        let centre = -(c.rotation.transpose() * DVec3::from(c.t));
        assert!((centre - DVec3::new(1.0, 2.0, 3.0)).length() < 1e-14);
        // A point ahead of the camera (its −Z) is at positive COLMAP depth, on the axis.
        let ahead = DVec3::new(1.0, 2.0, 3.0) + m * DVec3::new(0.0, 0.0, -2.0);
        let i = Intrinsics::new(0.7, 64, 36);
        let (uv, depth) = c.project(&i, ahead);
        assert!((depth - 2.0).abs() < 1e-14);
        assert!((uv[0] - 32.0).abs() < 1e-12 && (uv[1] - 18.0).abs() < 1e-12, "{uv:?}");
        // Camera +Y (image up) projects above the centre: smaller v.
        let up = ahead + m * DVec3::new(0.0, 0.1, 0.0);
        assert!(c.project(&i, up).0[1] < 18.0);
    }
}
