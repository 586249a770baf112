//! Where the shading cache puts its points: each triangle's and ground
//! tile's lattice resolution, from the nearest camera of the sequence that
//! sees it. A patch of size `s` seen from distance `d` at `α` radians per
//! pixel gets `s / (TEXEL_PX · α · d)` texels a side (at least 1), and a
//! refined resolution `REFINE` times finer for when it holds an edge.

use super::*;

impl ShadingCache {
    /// The cache of `world` for frames seen by `cams` (all the sequence's
    /// cameras, or a sample of them along the path), seeded by `seed`.
    pub(in crate::render) fn plan(world: &World, shading: &Shading, cams: &[PinholeCamera], seed: u32) -> ShadingCache {
        let cones: Vec<CameraCone> = cams
            .iter()
            .map(|c| {
                let (hw, hh) = c.half_extents();
                CameraCone {
                    origin: c.origin,
                    forward: c.forward(),
                    half_angle: (hw * hw + hh * hh).sqrt().atan(),
                }
            })
            .collect();
        // Radians per pixel at the centre of the frame (the finest anywhere).
        let pixel = cams
            .iter()
            .map(|c| 2.0 * c.half_extents().1 / c.size().1 as f32)
            .fold(f32::INFINITY, f32::min);
        let mesh = &world.mesh;
        let resolution: Vec<[u8; 2]> = mesh
            .indices
            .par_iter()
            .map(|tri| {
                let [a, b, c] = tri.map(|i| mesh.positions[i as usize]);
                let centre = (a + b + c) / 3.0;
                let radius = [a, b, c].map(|p| p.distance(centre)).into_iter().fold(0.0, f32::max);
                let size = [a.distance(b), b.distance(c), c.distance(a)]
                    .into_iter()
                    .fold(0.0, f32::max);
                lattice_resolution(
                    size,
                    nearest_view(&cones, centre, radius),
                    pixel,
                    MAX_TRIANGLE_RES,
                    MAX_TRIANGLE_RES,
                )
            })
            .collect();
        let (low, high) = mesh.bounds();
        let (centre, radius) = ((low + high) * 0.5, (high - low).length() * 0.5);
        // Whether a ground tile (centre, half-diagonal) may see the mesh's
        // shadow or its contact: within reach of the bounding sphere, or of
        // its shadow along a light (widened by the light's disc).
        let near_mesh = |tile: Vec3A, half: f32| {
            let to = centre - tile;
            if Vec3A::new(to.x, 0.0, to.z).length() < CONTACT_RADII * radius + half {
                return true;
            }
            shading.lights().iter().any(|l| {
                let d = Vec3A::from(l.direction);
                let along = to.dot(d);
                along > 0.0 && (to - d * along).length() < radius + half + along * l.angular_radius.tan()
            })
        };
        let ground = world.ground_extent().map(|(y, reach)| {
            let side = 2.0 * reach / GROUND_TILES as f32;
            let half_diagonal = side * std::f32::consts::FRAC_1_SQRT_2;
            let resolution = (0..GROUND_TILES * GROUND_TILES)
                .into_par_iter()
                .map(|t| {
                    let (tx, tz) = (t % GROUND_TILES, t / GROUND_TILES);
                    let tile = Vec3A::new(-reach + (tx as f32 + 0.5) * side, y, -reach + (tz as f32 + 0.5) * side);
                    let near = nearest_view(&cones, tile, half_diagonal);
                    let max = if near_mesh(tile, half_diagonal) {
                        MAX_TILE_RES
                    } else {
                        FAR_TILE_RES
                    };
                    lattice_resolution(side, near, pixel, max, MAX_TILE_RES)
                })
                .collect::<Vec<[u8; 2]>>();
            GroundCache {
                reach,
                tiles: resolution.iter().map(|_| OnceLock::new()).collect(),
                edged: resolution.iter().map(|_| OnceLock::new()).collect(),
                resolution,
            }
        });
        ShadingCache {
            pattern: Cmj::new(POINT_SAMPLES),
            fine_pattern: Cmj::new(FINE_POINT_SAMPLES),
            seed,
            vertices: (0..2 * mesh.positions.len()).map(|_| OnceLock::new()).collect(),
            lattices: (0..2 * resolution.len()).map(|_| OnceLock::new()).collect(),
            resolution,
            ground,
            wide: WideAccel::build(mesh.triangles()),
            rays: [AtomicU64::new(0), AtomicU64::new(0)],
        }
    }
}

/// Which cameras see a sphere, and from how near: the smallest distance
/// from a camera of `cams` whose view cone reaches it, minus its radius.
fn nearest_view(cams: &[CameraCone], centre: Vec3A, radius: f32) -> Option<f32> {
    let mut nearest = f32::INFINITY;
    for cam in cams {
        let to = centre - cam.origin;
        let d = to.length();
        if d <= radius {
            return Some(0.0);
        }
        // Inside the cone widened by the sphere's angular radius.
        let cos = cam.forward.dot(to) / d;
        let widen = (radius / d).asin();
        if cos >= (cam.half_angle + widen).min(std::f32::consts::PI).cos() {
            nearest = nearest.min(d - radius);
        }
    }
    nearest.is_finite().then_some(nearest)
}

/// A camera's eye, axis and the half-angle of the cone round its frame.
struct CameraCone {
    origin: Vec3A,
    forward: Vec3A,
    half_angle: f32,
}

/// A lattice's resolution for a patch of size `size` (its longest side)
/// seen from as near as `distance` with `pixel` radians per pixel (at most
/// `max`), and its refined resolution, `REFINE` times finer (at most
/// `fine_max`): never finer than `TEXEL_PX / REFINE` pixels, however small
/// the patch.
fn lattice_resolution(size: f32, distance: Option<f32>, pixel: f32, max: u32, fine_max: u32) -> [u8; 2] {
    let Some(d) = distance else { return [1, 1] };
    let spacing = TEXEL_PX * pixel * d;
    let texels = if spacing > 0.0 { size / spacing } else { f32::INFINITY };
    [
        texels.round().clamp(1.0, max as f32) as u8,
        (texels * REFINE as f32).round().clamp(1.0, fine_max as f32) as u8,
    ]
}
