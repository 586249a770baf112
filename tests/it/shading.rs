//! The shading against its closed form. A convex sphere under a uniform sky
//! and a hard sun, with no ground, occludes none of its own sky or sun
//! rays, so the radiance a camera ray sees at the sphere's point `p`
//! (normal `n = p`) is Lambert's `L = a · (S + E · max(0, n·l) / π)`: no
//! noise at all, only the pixel footprint's spread. Each interior pixel of
//! the render must lie within its footprint's range of that formula, and
//! the frame's mean error must vanish.

use crate::camera_projection::icosphere;
use flyby::mesh::Mesh;
use flyby::path::{CameraPose, level_frame};
use flyby::render::{Estimator, Light, RenderSettings, Renderer};
use glam::{DQuat, DVec3};
use std::f64::consts::PI;
use std::path::Path;

const ALBEDO: f64 = 0.8;
const SKY: f64 = 0.5;
const SUN: f64 = 3.0;
/// The interpolated normal of a level-5 icosphere (edges of about 1.2°)
/// strays from the sphere's by O(edge²), about 1e-4 rad; the flat facets
/// sit within 6e-5 radii of the sphere. Both move L by under 1e-4 of its
/// scale, f32 rounding by 1e-6.
const TESSELLATION_TOL: f64 = 2e-4;
/// The frame's mean error allowed. What remains (−6e-5 here) is sky rays
/// that leave about the interpolated normal and graze a neighbouring facet;
/// a 1 % error in the sun's term moves the mean by 4e-3.
const MEAN_TOL: f64 = 1e-4;

/// A level-5 icosphere of radius 1 at the origin, with its exact normals.
pub(crate) fn sphere() -> Mesh {
    let mut obj = String::new();
    let mut n = 0;
    for line in icosphere(DVec3::ZERO, 1.0, 5).lines() {
        if let Some(v) = line.strip_prefix("v ") {
            obj += &format!("{line}\nvn {v}\n");
            n += 1;
        } else if let Some(f) = line.strip_prefix("f ") {
            let corners: Vec<String> = f.split(' ').map(|i| format!("{i}//{i}")).collect();
            obj += &format!("f {}\n", corners.join(" "));
        }
    }
    assert!(n > 10_000);
    Mesh::from_obj_text(Path::new("sphere.obj"), &obj, |_| {
        Err(std::io::ErrorKind::NotFound.into())
    })
    .unwrap()
    .0
}

/// The closed-form radiance along the ray from `o` in direction `d` (unit), if it meets the unit sphere.
fn radiance(o: DVec3, d: DVec3, sun: DVec3) -> Option<f64> {
    let b = o.dot(d);
    let disc = b * b - (o.length_squared() - 1.0);
    (disc >= 0.0).then(|| {
        let n = o + d * (-b - disc.sqrt());
        ALBEDO * (SKY + SUN * n.dot(sun).max(0.0) / PI)
    })
}

#[test]
fn a_sphere_under_sky_and_sun_has_its_closed_form_radiance() {
    closed_form_check(Estimator::BruteForce, TESSELLATION_TOL, MEAN_TOL);
}

/// The cache interpolates linearly between points up to `TEXEL_PX` (3)
/// pixels apart: on the sphere's curvature (a pixel spans 0.6° of it here)
/// that moves L by up to a few 1e-3 of its scale, under a level in 8 bits.
const INTERPOLATION_TOL: f64 = 4e-3;
/// The cached frame's mean error allowed: interpolation of a concave
/// profile errs to one side.
const CACHED_MEAN_TOL: f64 = 1e-3;

#[test]
fn the_cached_sphere_has_its_closed_form_radiance_within_interpolation() {
    closed_form_check(Estimator::Cached, INTERPOLATION_TOL, CACHED_MEAN_TOL);
}

/// Render the sphere with `estimator` and check every interior pixel against
/// its footprint's range of the closed form (± `tol`) and the frame's mean
/// error (± `mean_tol`).
fn closed_form_check(estimator: Estimator, tol: f64, mean_tol: f64) {
    let sun = DVec3::new(0.5, 1.0, 0.7).normalize();
    let (w, h) = (96u32, 96u32);
    let settings = RenderSettings {
        width: w,
        height: h,
        fov_y: 32f64.to_radians(),
        samples: 16,
        seed: 0,
        sky: [SKY as f32; 3],
        ambient_occlusion: true,
        ground: false,
        ground_color: [0.0; 3],
        lights: vec![Light {
            direction: sun.as_vec3().to_array(),
            irradiance: [SUN as f32; 3],
            angular_radius: 0.0,
        }],
        estimator,
    };
    let mut mesh = sphere();
    mesh.set_color([ALBEDO as f32; 3]);
    let renderer = Renderer::new(mesh, settings);
    let position = DVec3::new(0.3, 0.8, 3.8);
    let frame = level_frame(position.normalize()).unwrap();
    let pose = CameraPose::from_frame_rotation(position, DQuat::from_mat3(&frame.to_mat3()));
    let cam = renderer.camera(pose);
    let (image, rays) = renderer.render(0, pose);
    let rays = renderer.cache_stats().map_or(rays, |(cache, _)| cache);
    assert!(rays.sky > 0 && rays.shadow > 0);
    let o = position;
    let (mut checked, mut lit, mut sum_error) = (0usize, 0usize, 0.0f64);
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            // The tent filter spreads a pixel's samples over ±1 pixel.
            let footprint: Option<Vec<f64>> = [-1.0, 0.0, 1.0]
                .iter()
                .flat_map(|dy| [-1.0, 0.0, 1.0].map(|dx| (dx, *dy)))
                .map(|(dx, dy)| {
                    let d = cam
                        .direction(x as f32 + 0.5 + dx, y as f32 + 0.5 + dy)
                        .as_dvec3()
                        .normalize();
                    radiance(o, d, sun)
                })
                .collect();
            let Some(footprint) = footprint else { continue };
            let px = image.rgba[(y * w + x) as usize];
            assert_eq!(px[3], 1.0, "pixel ({x}, {y}) is inside the silhouette");
            let centre = footprint[4];
            let (lo, hi) = footprint
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
            for (c, &v) in px.iter().take(3).enumerate() {
                let v = f64::from(v);
                assert!(
                    v >= lo - tol && v <= hi + tol,
                    "pixel ({x}, {y}) channel {c}: {v}, the closed form gives {lo}..{hi} over its footprint"
                );
            }
            // The footprint's mean, to second order: per axis the weights
            // (1, 10, 1)/12 at −1, 0, +1 have the tent's variance, 1/6.
            let wt = [1.0, 10.0, 1.0].map(|v: f64| v / 12.0);
            let mean: f64 = (0..9).map(|i| wt[i / 3] * wt[i % 3] * footprint[i]).sum();
            sum_error += f64::from(px[0]) - mean;
            checked += 1;
            lit += usize::from(centre > ALBEDO * SKY + 1e-3);
        }
    }
    assert!(checked > 4000 && lit > 1000, "{checked} pixels checked, {lit} sunlit");
    let mean_error = sum_error / checked as f64;
    eprintln!("{checked} pixels, {lit} sunlit, mean error {mean_error:.2e}");
    assert!(
        mean_error.abs() < mean_tol,
        "mean error {mean_error} over {checked} pixels"
    );
}
