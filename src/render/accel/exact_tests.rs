//! The engines that answer coherent rays without the BVH (screen bins for
//! camera rays, the light grid for shadow rays towards a light without
//! extent) against the BVH itself, ray by ray: the same nearest triangle,
//! the same `t` and barycentrics to the bit, the same occlusion.
//!
//! The bundled meshes run in `cargo test`; `FLYBY_BIG_MESH=PATH cargo test
//! --release --lib exact -- --ignored` runs the same on another mesh (the
//! 871k-triangle dragon of the benchmark).

use super::light_grid::{CellGroups, LightGrid};
use super::screen_bins::ScreenBins;
use super::{Accel, LANES, RayPacket};
use crate::mesh::Mesh;
use crate::path::{CameraPose, level_frame};
use crate::render::camera::PinholeCamera;
use glam::{DQuat, DVec3, Vec3A};
use std::path::Path;

/// The repository's root.
fn repo() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A deterministic stream of numbers in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

fn load(path: &Path) -> (Mesh, Accel) {
    let (mut mesh, _) = Mesh::load(path).unwrap();
    mesh.place(path, crate::mesh::UpAxis::Y, true, Some(1.0)).unwrap();
    let (accel, _) = Accel::build(mesh.triangles());
    (mesh, accel)
}

fn camera(position: DVec3, width: u32, height: u32) -> PinholeCamera {
    let frame = level_frame(position.normalize()).unwrap();
    let pose = CameraPose::from_frame_rotation(position, DQuat::from_mat3(&frame.to_mat3()));
    PinholeCamera::new(pose, 40f64.to_radians(), width, height)
}

/// Camera rays: every `step`-th pixel, 16 samples spread over the reach of
/// the tent filter, bins against the BVH; where the bins say a pixel sees
/// nothing (the renderer then skips it), every BVH ray misses. Returns the
/// hits compared and the pixels that see nothing.
fn check_camera_rays(accel: &Accel, cam: &PinholeCamera, step: u32, rng: &mut Rng) -> (usize, usize) {
    let bins = ScreenBins::build(accel, cam, 1.0, None).expect("the frame is binned");
    let (w, h) = cam.size();
    let (mut hits, mut empty) = (0, 0);
    for y in (0..h).step_by(step as usize) {
        for x in (0..w).step_by(step as usize) {
            let mut p = RayPacket::default();
            for k in 0..LANES {
                let (px, py) = (x as f32 - 0.5 + 2.0 * rng.next(), y as f32 - 0.5 + 2.0 * rng.next());
                p.set(k, cam.origin, cam.direction(px, py), 0.0, f32::INFINITY);
            }
            let (a, b) = (
                accel.closest_packet(&p),
                bins.closest_packet(accel, x, y, &mut p.clone()),
            );
            if bins.sees_nothing(x, y) {
                assert!(
                    a.t.iter().all(|t| t.is_infinite()),
                    "pixel ({x}, {y}) sees nothing, yet the BVH hits"
                );
                empty += 1;
            }
            for k in 0..LANES {
                assert_eq!(a.t[k].to_bits(), b.t[k].to_bits(), "pixel ({x}, {y}) lane {k}");
                if a.t[k].is_finite() {
                    assert_eq!(a.triangle[k], b.triangle[k], "pixel ({x}, {y}) lane {k}");
                    assert_eq!(a.uv[k], b.uv[k], "pixel ({x}, {y}) lane {k}");
                    hits += 1;
                }
            }
        }
    }
    (hits, empty)
}

/// Shadow rays along `dir`: from points on the mesh (as the renderer
/// starts them, just off the surface) and from random points around it,
/// grid against the BVH, `rounds` packets of them. Returns the rays found occluded.
fn check_shadow_rays(mesh: &Mesh, accel: &Accel, dir: Vec3A, rounds: usize, rng: &mut Rng) -> usize {
    let grid = LightGrid::build(accel, dir);
    let tris: Vec<_> = mesh.triangles().collect();
    let mut occluded = 0;
    // All rounds' rays at once as well, grouped by cell as a tile's are.
    let (mut origins, mut expected) = (Vec::new(), Vec::new());
    for round in 0..rounds {
        let mut p = RayPacket::default();
        for k in 0..LANES {
            let origin = if round % 2 == 0 {
                let [a, b, c] = tris[(rng.next() * tris.len() as f32) as usize % tris.len()];
                let (u, v) = (rng.next(), rng.next());
                let (u, v) = if u + v > 1.0 { (1.0 - u, 1.0 - v) } else { (u, v) };
                let n = (b - a).cross(c - a).normalize_or_zero();
                let n = if n.dot(dir) < 0.0 { -n } else { n };
                a + (b - a) * u + (c - a) * v + n * 1e-4
            } else {
                Vec3A::new(rng.next(), rng.next(), rng.next()) * 2.4 - 1.2
            };
            p.set(k, origin, dir, 0.0, f32::INFINITY);
            origins.push(origin);
        }
        let mut one = vec![false; LANES];
        grid.occluded_many(
            accel,
            &origins[origins.len() - LANES..],
            &mut CellGroups::default(),
            &mut one,
        );
        let b = one.iter().enumerate().fold(0u32, |m, (k, &o)| m | u32::from(o) << k);
        let a = accel.occluded_packet(&p);
        assert_eq!(a, b, "round {round}: BVH {a:016b}, grid {b:016b}");
        occluded += a.count_ones() as usize;
        expected.extend((0..LANES).map(|k| a >> k & 1 == 1));
    }
    let mut many = vec![false; origins.len()];
    grid.occluded_many(accel, &origins, &mut CellGroups::default(), &mut many);
    for (i, (&m, &e)) in many.iter().zip(&expected).enumerate() {
        assert_eq!(m, e, "ray {i} from {:?}: BVH {e}, grouped grid {m}", origins[i]);
    }
    occluded
}

/// Camera rays at every `step`-th pixel, and 4000/`step` packets of shadow
/// rays per light direction. `scale` multiplies the image sizes: a mesh of many triangles needs
/// large frames to be binned at all (else the BVH traces them). Each camera
/// and each light direction is checked on a thread of its own, with its own
/// stream of numbers, so that the test takes what its longest part takes.
fn check_mesh(path: &Path, step: u32, scale: u32) {
    let (mesh, accel) = load(path);
    let seed = |i: u64| Rng(0x9e3779b97f4a7c15 ^ (i + 1).wrapping_mul(0xbf58476d1ce4e5b9));
    // Far, near (the frame filled), and inside the bounding sphere, where
    // triangles reach behind the eye.
    let cameras = [
        (DVec3::new(0.0, 0.4, 2.5), 320, 180),
        (DVec3::new(-1.3, 0.2, 0.9), 200, 200),
        (DVec3::new(0.05, 0.1, 0.6), 160, 90),
    ];
    let directions = [
        Vec3A::new(0.5, 1.0, 0.7),
        Vec3A::new(-0.6, 1.0, 0.8),
        Vec3A::Y,
        Vec3A::NEG_X,
    ];
    std::thread::scope(|scope| {
        let (mesh, accel) = (&mesh, &accel);
        for (i, (position, w, h)) in cameras.into_iter().enumerate() {
            scope.spawn(move || {
                let cam = camera(position, w * scale, h * scale);
                let (hits, empty) = check_camera_rays(accel, &cam, step, &mut seed(i as u64));
                assert!(hits > 1000, "{}: {hits} hits from {position}", path.display());
                // Seen from afar, most of the frame is empty.
                if position.length() > 2.0 {
                    assert!(
                        empty * 2 > (w * h / step / step) as usize,
                        "{}: {empty} empty pixels",
                        path.display()
                    );
                }
            });
        }
        for (i, dir) in directions.into_iter().enumerate() {
            scope.spawn(move || {
                let occluded = check_shadow_rays(
                    mesh,
                    accel,
                    dir.normalize(),
                    4000 / step as usize,
                    &mut seed(10 + i as u64),
                );
                assert!(occluded > 1000, "{}: {occluded} occluded along {dir}", path.display());
            });
        }
    });
}

#[test]
fn bins_and_grid_agree_with_the_bvh_on_the_bunny() {
    check_mesh(&repo().join("scenes/meshes/bunny.obj"), 1, 1);
}

#[test]
fn bins_and_grid_agree_with_the_bvh_on_the_dragon() {
    check_mesh(&repo().join("scenes/meshes/dragon_res3.obj"), 4, 1);
}

#[test]
#[ignore = "needs FLYBY_BIG_MESH=PATH; run with --release --ignored"]
fn bins_and_grid_agree_with_the_bvh_on_a_given_mesh() {
    let path = std::env::var_os("FLYBY_BIG_MESH").expect("FLYBY_BIG_MESH names a mesh");
    check_mesh(Path::new(&path), 4, 4);
}
