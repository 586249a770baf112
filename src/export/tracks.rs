//! Points on the mesh and the frames that see them: the ground-truth
//! "sparse points" of a dataset (COLMAP's `points3D.txt`, a splatting
//! model's starting points).
//!
//! Points are spread over the surface by area with Roberts' R₃ sequence
//! (the generalised golden ratio: `u_k = frac(½ + k·(φ⁻¹, φ⁻², φ⁻³))`, φ the
//! real root of `x⁴ = x + 1`): its first coordinate picks the triangle
//! through the area CDF, the other two the point in it (`√`-warped
//! barycentrics, uniform over the triangle). A low-discrepancy sequence
//! covers the surface evenly at any count and needs no seed.
//!
//! A point is in the track of a frame when it projects inside the image, in
//! front of the camera, and the ray tracer finds it the first surface
//! from the eye ([`Renderer::sees`]).

use super::colmap::ColmapPose;
use crate::mesh::Mesh;
use crate::output::srgb8;
use crate::poses::FramePose;
use crate::render::Renderer;
use crate::render::camera::Intrinsics;
use glam::{DVec3, Vec3A};
use rayon::prelude::*;

/// φ of R₃, the real root of `x⁴ = x + 1`.
const PHI_3: f64 = 1.220_744_084_605_759_5;

/// A point on the mesh and where the frames see it.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackedPoint {
    /// World position (exactly the f32 point the ray tracer was asked about).
    pub position: [f64; 3],
    /// Its albedo, sRGB-encoded.
    pub color: [u8; 3],
    /// The mesh triangle it lies on.
    pub triangle: u32,
    /// `(index into the poses, image position)` of every frame that sees it.
    pub track: Vec<(usize, [f64; 2])>,
}

/// The first line after `ply` of [`points_ply`]'s files: how a later
/// export knows the file as its own to replace.
pub const PLY_MARK: &str = concat!("comment Written by flyby ", env!("CARGO_PKG_VERSION"));

/// The points as an ASCII PLY point cloud (`x y z` float, `red green blue`
/// uchar), as Nerfstudio's `ply_file_path` and splatting tools read them.
pub fn points_ply(points: &[TrackedPoint]) -> String {
    let mut out = format!(
        "ply\nformat ascii 1.0\n{PLY_MARK}\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n",
        points.len()
    );
    for p in points {
        let [x, y, z] = p.position;
        let [r, g, b] = p.color;
        out.push_str(&format!("{x} {y} {z} {r} {g} {b}\n"));
    }
    out
}

/// Whether `bytes` are a PLY file [`points_ply`] wrote (any version).
pub fn ply_written_by_flyby(bytes: &[u8]) -> bool {
    bytes.starts_with(b"ply\nformat ascii 1.0\ncomment Written by flyby ")
}

/// `n` points spread over `mesh`'s surface by area (see the module
/// documentation), with their triangles.
pub fn surface_points(mesh: &Mesh, n: usize) -> Vec<(Vec3A, u32)> {
    let corners = |t: &[u32; 3]| t.map(|i| mesh.positions[i as usize]);
    let mut cdf = Vec::with_capacity(mesh.indices.len());
    let mut total = 0.0f64;
    for t in &mesh.indices {
        let [a, b, c] = corners(t);
        total += f64::from((b - a).cross(c - a).length());
        cdf.push(total);
    }
    if total <= 0.0 {
        return Vec::new();
    }
    let alpha = [1.0 / PHI_3, 1.0 / (PHI_3 * PHI_3), 1.0 / (PHI_3 * PHI_3 * PHI_3)];
    (0..n)
        .map(|k| {
            let [u0, u1, u2] = alpha.map(|a| (0.5 + a * k as f64).fract());
            let tri = cdf.partition_point(|&c| c <= u0 * total).min(cdf.len() - 1);
            let [a, b, c] = corners(&mesh.indices[tri]);
            let s = u1.sqrt() as f32;
            let v = u2 as f32;
            (a * (1.0 - s) + b * (s * (1.0 - v)) + c * (s * v), tri as u32)
        })
        .collect()
}

/// The points of [`surface_points`] with their tracks over the frames
/// `poses`, as `renderer` (built on the same mesh) sees them; points no
/// frame sees are left out.
pub fn tracked_points(
    renderer: &Renderer,
    poses: &[FramePose],
    intrinsics: &Intrinsics,
    n: usize,
) -> Vec<TrackedPoint> {
    let mesh = renderer.mesh();
    let cameras: Vec<(ColmapPose, Vec3A)> = poses
        .iter()
        .map(|p| (ColmapPose::of(p), DVec3::from(p.position).as_vec3a()))
        .collect();
    let (w, h) = (f64::from(intrinsics.width), f64::from(intrinsics.height));
    surface_points(mesh, n)
        .into_par_iter()
        .filter_map(|(p, triangle)| {
            let x = p.as_dvec3();
            let track: Vec<(usize, [f64; 2])> = cameras
                .iter()
                .enumerate()
                .filter_map(|(k, (cam, eye))| {
                    let (uv, depth) = cam.project(intrinsics, x);
                    let inside = depth > 0.0 && (0.0..w).contains(&uv[0]) && (0.0..h).contains(&uv[1]);
                    (inside && renderer.sees(*eye, p, triangle)).then_some((k, uv))
                })
                .collect();
            let albedo = mesh.palette[mesh.material[triangle as usize] as usize];
            (!track.is_empty()).then(|| TrackedPoint {
                position: x.to_array(),
                color: albedo.map(srgb8),
                triangle,
                track,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Mesh {
        let p = |x: f32, z: f32| Vec3A::new(x, 0.0, z);
        Mesh {
            positions: vec![
                p(0.0, 0.0),
                p(1.0, 0.0),
                p(1.0, 1.0),
                p(0.0, 1.0),
                p(5.0, 5.0),
                p(5.0, 5.0),
            ],
            normals: vec![Vec3A::Y; 6],
            indices: vec![[0, 1, 2], [0, 2, 3], [4, 5, 4]],
            palette: vec![[0.5; 3]],
            material: vec![0; 3],
            file_normals: true,
            source_triangle: Vec::new(),
        }
    }

    /// A renderer of two unit squares facing +Z, at z = 0 and z = 1, and a
    /// ground under them when asked.
    fn two_sheets(ground: bool) -> Renderer {
        let p = |x: f32, y: f32, z: f32| Vec3A::new(x, y, z);
        let mesh = Mesh {
            positions: vec![
                p(-0.5, -0.5, 0.0),
                p(0.5, -0.5, 0.0),
                p(0.5, 0.5, 0.0),
                p(-0.5, 0.5, 0.0),
                p(-0.5, -0.5, 1.0),
                p(0.5, -0.5, 1.0),
                p(0.5, 0.5, 1.0),
                p(-0.5, 0.5, 1.0),
            ],
            normals: vec![Vec3A::Z; 8],
            indices: vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]],
            palette: vec![[0.5; 3]],
            material: vec![0; 4],
            file_normals: true,
            source_triangle: Vec::new(),
        };
        let settings = crate::render::RenderSettings {
            width: 8,
            height: 8,
            fov_y: 0.5,
            samples: 1,
            seed: 0,
            sky: [0.3; 3],
            ambient_occlusion: false,
            ground,
            ground_color: [0.8; 3],
            lights: Vec::new(),
            estimator: crate::render::Estimator::BruteForce,
        };
        Renderer::new(mesh, settings)
    }

    #[test]
    fn a_point_is_seen_only_where_nothing_stands_before_it() {
        let r = two_sheets(false);
        let back = Vec3A::new(0.1, 0.2, 0.0);
        let front = Vec3A::new(0.1, 0.2, 1.0);
        // From +Z the front sheet hides the back one; from −Z it is the other way.
        assert!(r.sees(Vec3A::new(0.0, 0.0, 5.0), front, 2));
        assert!(!r.sees(Vec3A::new(0.0, 0.0, 5.0), back, 0));
        assert!(r.sees(Vec3A::new(0.0, 0.0, -5.0), back, 0));
        assert!(!r.sees(Vec3A::new(0.0, 0.0, -5.0), front, 2));
        // From between the sheets, both.
        let between = Vec3A::new(0.3, -0.1, 0.5);
        assert!(r.sees(between, back, 0) && r.sees(between, front, 2));
        // An eye below the ground sees nothing above it.
        let g = two_sheets(true);
        assert!(g.sees(Vec3A::new(0.0, 0.0, 5.0), front, 2));
        assert!(!g.sees(Vec3A::new(0.0, -3.0, 5.0), front, 2));
    }

    #[test]
    fn points_spread_evenly_by_area_and_skip_empty_triangles() {
        let points = surface_points(&square(), 4000);
        assert_eq!(points.len(), 4000);
        // Each quarter of the unit square holds a quarter of the points, to
        // well within the sequence's discrepancy; none on the empty triangle.
        for (qx, qz) in [(0.0, 0.0), (0.5, 0.0), (0.0, 0.5), (0.5, 0.5)] {
            let inside = points
                .iter()
                .filter(|(p, _)| (qx..qx + 0.5).contains(&p.x) && (qz..qz + 0.5).contains(&p.z))
                .count();
            assert!((inside as i64 - 1000).abs() < 20, "{inside} in ({qx}, {qz})");
        }
        assert!(points.iter().all(|&(_, t)| t < 2));
        // The same points every time: no seed.
        assert_eq!(points, surface_points(&square(), 4000));
    }
}
