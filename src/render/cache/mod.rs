//! The shading cache: in a fly-by only the camera moves, and the shading is
//! two-sided Lambert, so the radiance per unit albedo leaving a surface
//! point, `L(x)/ρ = Σ_i E_i ⟨cos θ_i V_i⟩/π + ⟨L_sky V⟩` (see `shade`), is
//! the same in every frame. It is computed once per point of a lattice on
//! the surfaces, with `POINT_SAMPLES` rays per term: object-space baking,
//! as lightmaps and V-Ray's fly-through light cache do, without the noise
//! of one shading ray per camera sample and without flicker.
//!
//! What the lattice holds is the point's *shadowing*, `S(x) = O(x) − L(x)/ρ`,
//! where `O(x) = Σ_i E_i max(0, n·l_i)/π + L_sky` is its radiance were
//! nothing in the way (the lights' centres, the open sky). A camera sample
//! at `y` gets `O(y) − S̃(y)`, `S̃` interpolated linearly: the cosine terms
//! are exact at the sample's own shading normal, and only the shadowing,
//! smooth and mostly zero, is interpolated. (Interpolating `L` itself
//! darkens curved surfaces: the cosine of a normalized interpolated normal
//! exceeds the interpolated cosines, by 0.2 levels on the dragon.)
//! The shadowing is kept in two shares, the lights' and the sky's, and
//! each share of a sample's radiance is at least zero on its own, so that
//! a light term interpolated past the sample's own cosine cannot take the
//! sky's light with it.
//!
//! The lattice follows the largest size at which any of the sequence's
//! cameras sees a patch: points `TEXEL_PX` pixels apart there.
//!
//! - A triangle that small gets its corners' values: each mesh vertex has
//!   one per side (its normal's and the other), shared by its triangles.
//! - A larger triangle of resolution `r` gets the points at barycentric
//!   `(i/r, j/r)`, `i + j ≤ r` (its corners the vertices' values), and a
//!   sample at `(u, v)` interpolates within the lattice cell it falls in.
//! - The ground under the mesh is cut into `GROUND_TILES²` square tiles,
//!   each with a square lattice of its own resolution, interpolated bilinearly.
//!
//! Each lattice is baked the first time a camera sample needs it (or when
//! [`ShadingCache::bake`] is asked), and each point's rays are seeded by
//! the point alone, so the values do not depend on which frame, thread or
//! shard asks first: frames stay bit-identical however they are rendered.

mod file;
mod plan;

pub use file::{CacheFileError, CacheFingerprint, check_cache_file, is_cache_file};

use super::FrameView;
use super::accel::LANES;
use super::accel::wide::WideAccel;
use super::camera::PinholeCamera;
use super::sampler::{self, Cmj};
use super::shade::{Parts, RayCounts, Shading};
use super::world::{Surface, World};
use glam::Vec3A;
use rayon::prelude::*;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

/// Lattice points lie this many pixels apart where a camera sees their
/// patch largest: smooth shading interpolates within a level at this
/// spacing, and what is not smooth (a shadow's edge, a contact) gets a
/// lattice `REFINE` times finer; the points stay fewer than the pixels.
const TEXEL_PX: f32 = 3.0;
/// The finest lattice of a triangle (points per edge − 1): a triangle seen
/// larger than this many texels is rare, and its points then lie farther apart.
const MAX_TRIANGLE_RES: u32 = 48;
/// The finest lattice of a ground tile: with `GROUND_TILES`, points about
/// 0.8 pixels apart under the dragon's feet on scenes/dragon.toml. (64
/// there, 0.6 pixels, left 0.089 % of frame 30's values over 2 levels
/// against 0.100 %, for a fifth more of the cache's rays.)
const MAX_TILE_RES: u32 = 48;
/// The finest lattice of a ground tile out of reach of the mesh's shadows
/// and contacts: there the only shading that varies is the sky the mesh
/// hides, which changes over the tile's distance to the mesh, far more
/// slowly than the lattice's points (2 a tile: 0.08 radii apart, as 4 were at 48 tiles).
const FAR_TILE_RES: u32 = 2;
/// Within this many bounding radii of the mesh's centre (horizontally) a
/// ground tile counts as near its contact.
const CONTACT_RADII: f32 = 1.25;
/// A lattice whose values spread by more than this (radiance per unit
/// albedo; the sky alone gives 0.3 on the bundled scenes) holds a shadow's
/// edge or a contact, which linear interpolation over its points would
/// blur: it is baked `REFINE` times finer.
const REFINE_SPREAD: f32 = 0.05;
/// How much finer a lattice that holds an edge is baked: on frame 30 of
/// scenes/dragon.toml at 8 samples a pixel against brute force at 4096, 4 leaves RMSE
/// 0.375 levels and 0.22 % of values over 2, 6 leaves 0.351 and 0.19 %, for
/// a quarter more bake time (2 leaves 0.41 % over 2 against a 1024-sample one).
const REFINE: u32 = 6;
/// Ground tiles per side of the square under the mesh where the ground is
/// seen: small enough that a refined tile (`MAX_TILE_RES` points a side)
/// near the mesh resolves its 1-pixel contact shadows. (At 48 its points
/// lay 1.2 pixels apart under the dragon's feet, and those shadows came
/// out up to 21 levels light; now up to 7.)
const GROUND_TILES: u32 = 96;
/// Rays per term (the sky, each light with an extent) at every lattice
/// point: a multiple of `LANES`; in a correlated multi-jittered pattern,
/// the estimate's error at a partly occluded point is well under the half
/// 8-bit step that separates neighbouring levels.
pub(super) const POINT_SAMPLES: u32 = 256;
/// Rays per term at the points of a refined lattice: a pixel there
/// averages `REFINE²` times as many points.
const FINE_POINT_SAMPLES: u32 = 64;
/// A lattice point on the mesh that no ray leaves, towards the sky, the
/// ground or a light, lies under another sheet of the surface (scanned
/// meshes fold over themselves; 2e-4 radii under it on the 48k dragon),
/// where the camera sees the sheet above it lit: it is traced again from
/// this far off the surface (relative to the bounding radius). On frame 30
/// of scenes/dragon.toml this took the pixels more than 6 levels darker
/// than the reference from 38 to 25; lifting by 1e-3 (a quarter of a
/// pixel) took them to 18 but lit 10 more that the fold should shade, and
/// lifting every point lightens the fine crevices (0.15 levels RMS over
/// 16×16 tiles).
const BURIED_LIFT_REL: f32 = 4e-4;
/// Seeds the lattice points' patterns apart from the camera samples'.
const STREAM: u64 = 0x6361_6368_6500_0000;
/// A point's key: its kind in the top bits, then (lattices) the lattice's
/// resolution, then its place. Every field has its own bits, so no two
/// points share random numbers.
const KIND_SHIFT: u32 = 62;
const RESOLUTION_SHIFT: u32 = 52;
const _: () = assert!(MAX_TRIANGLE_RES < 256 && MAX_TILE_RES < 256, "resolutions are u8");
const _: () = assert!(
    (MAX_TRIANGLE_RES + 1) * (MAX_TRIANGLE_RES + 2) / 2 <= 1 << 12,
    "a triangle's point in 12 bits"
);
const _: () = assert!(
    (MAX_TILE_RES + 1) * (MAX_TILE_RES + 1) <= 1 << 16,
    "a tile's point in 16 bits"
);

/// The key of a point of `kind` (0 vertex, 1 triangle, 2 ground) in a
/// lattice of `resolution`, at `place` (below 2⁵²).
fn point_key(kind: u64, resolution: u32, place: u64) -> u64 {
    debug_assert!(place < 1 << RESOLUTION_SHIFT);
    (kind << KIND_SHIFT) | (u64::from(resolution) << RESOLUTION_SHIFT) | place
}

/// Baked shadowing (open radiance less radiance) per unit albedo, linear
/// RGB: the lights' share, then the sky's.
type Value = [f32; 6];

/// A value's shares.
#[inline(always)]
fn parts(v: &Value) -> Parts {
    Parts {
        lights: Vec3A::new(v[0], v[1], v[2]),
        sky: Vec3A::new(v[3], v[4], v[5]),
    }
}

/// The value of shares `p`.
fn value(p: Parts) -> Value {
    let ([r, g, b], [x, y, z]) = (p.lights.to_array(), p.sky.to_array());
    [r, g, b, x, y, z]
}

/// `Σ w_k v_k` over a lattice cell's corners.
#[inline(always)]
fn blend<const N: usize>(terms: [(Parts, f32); N]) -> Parts {
    terms.iter().fold(Parts::default(), |sum, &(v, w)| Parts {
        lights: sum.lights + v.lights * w,
        sky: sum.sky + v.sky * w,
    })
}

/// The cache of one mesh's world for one camera path.
pub(super) struct ShadingCache {
    pattern: Cmj,
    /// The pattern of refined lattices' points, whose neighbours are near.
    fine_pattern: Cmj,
    seed: u32,
    /// Per mesh vertex `v`, at `2v` its normal's side and at `2v + 1` the other.
    vertices: Vec<OnceLock<Value>>,
    /// Per triangle, its lattice's planned and refined resolutions (1: its corners only).
    resolution: Vec<[u8; 2]>,
    /// Per triangle `t`, its lattices (front at `2t`, back at `2t + 1`):
    /// its resolution and values.
    lattices: Vec<OnceLock<Lattice>>,
    ground: Option<GroundCache>,
    /// The BVH its rays are traced in.
    wide: WideAccel,
    /// Rays traced for the cache so far.
    rays: [AtomicU64; 2],
}

/// A triangle's or a ground tile's lattice.
struct Lattice {
    resolution: u8,
    /// A triangle's at [`lattice_index`] (at resolution 1, its corners'
    /// values); a tile's row by row, `(q + 1)²`.
    values: Box<[Value]>,
}

/// The largest difference between two of `values`' whole shadowing in any channel.
fn spread<'a>(values: impl Iterator<Item = &'a Value>) -> f32 {
    let (mut low, mut high) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
    for v in values {
        let Parts { lights, sky } = parts(v);
        low = low.min(lights + sky);
        high = high.max(lights + sky);
    }
    (high - low).max_element()
}

/// The ground's tiles.
struct GroundCache {
    /// The square's half side: it spans `[−reach, reach]²` in x and z.
    reach: f32,
    /// Per tile (row-major, z then x), its lattice's planned and refined resolutions.
    resolution: Vec<[u8; 2]>,
    tiles: Vec<OnceLock<Lattice>>,
    /// Per tile, once asked: whether its lattice holds a shadow's edge or
    /// a contact (see [`ShadingCache::ground_edged`]).
    edged: Vec<OnceLock<bool>>,
}

impl GroundCache {
    /// The tiles' side, where ground point `p` lies in tile units
    /// (`[0, GROUND_TILES)` in x and z; beyond the square, its border
    /// tile), and that tile's index.
    #[inline(always)]
    fn place(&self, p: Vec3A) -> (f32, (f32, f32), usize) {
        let n = GROUND_TILES as f32;
        let side = 2.0 * self.reach / n;
        let gx = ((p.x + self.reach) / side).clamp(0.0, n - 1e-3);
        let gz = ((p.z + self.reach) / side).clamp(0.0, n - 1e-3);
        (side, (gx, gz), (gz as u32 * GROUND_TILES + gx as u32) as usize)
    }
}

/// Index of lattice point `(i, j)` (`i + j ≤ r`) of a triangle of resolution `r`.
fn lattice_index(r: u32, i: u32, j: u32) -> usize {
    (j * (r + 1) - j * j.saturating_sub(1) / 2 + i) as usize
}

impl ShadingCache {
    /// Rays traced for the cache so far (towards the lights, towards the sky).
    pub(super) fn rays(&self) -> RayCounts {
        RayCounts {
            primary: 0,
            shadow: self.rays[0].load(Ordering::Relaxed),
            sky: self.rays[1].load(Ordering::Relaxed),
        }
    }

    /// How many lattice points are baked: vertices once, a triangle's
    /// points but its corners, a tile's all (its border shared with no
    /// neighbour); a lattice replaced by a finer one counts only in the rays.
    pub(super) fn baked_points(&self) -> usize {
        let vertices = self.vertices.iter().filter(|v| v.get().is_some()).count();
        let lattices: usize = self
            .lattices
            .iter()
            .filter_map(|l| l.get())
            .map(|l| l.values.len().saturating_sub(3))
            .sum();
        let ground: usize = self
            .ground
            .iter()
            .flat_map(|g| g.tiles.iter())
            .filter_map(|t| t.get())
            .map(|t| t.values.len())
            .sum();
        vertices + lattices + ground
    }

    /// The radiance per unit albedo that a camera sample sees at `s`: its
    /// own open radiance less the shadowing interpolated there, each share
    /// on its own at least zero. (Where the sample's light cosine is below
    /// its neighbours', as on a triangle turned from the light between
    /// vertices facing it, the lights' share would go negative and eat the
    /// sky's: dark specks in shadowed bumps.)
    #[inline(always)]
    pub(super) fn radiance(&self, world: &World, shading: &Shading, s: &Surface) -> Vec3A {
        let lit = shading.open_radiance(s) - self.shadowing(world, shading, s);
        lit.lights.max(Vec3A::ZERO) + lit.sky.max(Vec3A::ZERO)
    }

    /// The shadowing (open radiance less radiance) interpolated at `s`.
    #[inline(always)]
    fn shadowing(&self, world: &World, shading: &Shading, s: &Surface) -> Parts {
        if s.triangle == u32::MAX {
            return self.ground_shadowing(world, shading, s.p);
        }
        let t = s.triangle as usize;
        let [u, v] = s.uv;
        let lattice = self.lattice(world, shading, t, s.back);
        let r = u32::from(lattice.resolution);
        let lattice = &lattice.values;
        let rf = r as f32;
        let (x, y) = ((u * rf).max(0.0), (v * rf).max(0.0));
        let j0 = (y as u32).min(r - 1);
        let i0 = (x as u32).min(r - 1 - j0);
        let (fx, fy) = (x - i0 as f32, y - j0 as f32);
        let at = |i: u32, j: u32| parts(&lattice[lattice_index(r, i, j)]);
        if fx + fy > 1.0 && i0 + j0 + 2 <= r {
            blend([
                (at(i0 + 1, j0 + 1), fx + fy - 1.0),
                (at(i0, j0 + 1), 1.0 - fx),
                (at(i0 + 1, j0), 1.0 - fy),
            ])
        } else {
            blend([(at(i0, j0), 1.0 - fx - fy), (at(i0 + 1, j0), fx), (at(i0, j0 + 1), fy)])
        }
    }

    /// Bake every lattice a camera sample of `cam` through a pixel centre
    /// sees, in parallel.
    pub(super) fn bake(&self, world: &World, shading: &Shading, cam: &PinholeCamera) {
        let (w, h) = cam.size();
        let view = FrameView {
            cam,
            bins: None,
            cache: None,
        };
        (0..h).into_par_iter().for_each(|y| {
            for x in (0..w).step_by(LANES) {
                let mut px = [0.0f32; LANES];
                let mut py = [0.0f32; LANES];
                for l in 0..LANES {
                    px[l] = (x + l as u32).min(w - 1) as f32 + 0.5;
                    py[l] = y as f32 + 0.5;
                }
                let dirs = cam.directions(&px, &py);
                for s in world.camera_surfaces(view, (x, y), &dirs, LANES).iter().flatten() {
                    self.radiance(world, shading, s);
                }
            }
        });
    }

    /// The values at triangle `t`'s corners on the side `back` says.
    fn corners(&self, world: &World, shading: &Shading, t: usize, back: bool) -> [Value; 3] {
        let mesh = &world.mesh;
        let tri = mesh.indices[t];
        let facing = self.facing(world, t, back);
        tri.map(|v| {
            let other = mesh.normals[v as usize].dot(facing) < 0.0;
            self.vertex(world, shading, v as usize, other)
        })
    }

    /// The value at mesh vertex `v` on its normal's side or (`back`) the other.
    fn vertex(&self, world: &World, shading: &Shading, v: usize, back: bool) -> Value {
        let id = 2 * v + usize::from(back);
        *self.vertices[id].get_or_init(|| {
            let s = world.vertex_surface(v, back);
            self.point(world, shading, &s, &self.pattern, |d| {
                sampler::pattern_seed(STREAM ^ (u64::from(self.seed) << 32), point_key(0, 1, id as u64), d)
            })
        })
    }

    /// Triangle `t`'s lattice on the side `back` says: at its planned
    /// resolution, or `REFINE` times finer where its values spread by more
    /// than `REFINE_SPREAD` (a shadow's edge or a contact crosses it).
    fn lattice(&self, world: &World, shading: &Shading, t: usize, back: bool) -> &Lattice {
        self.lattices[2 * t + usize::from(back)].get_or_init(|| {
            let [planned, fine] = self.resolution[t].map(u32::from);
            let corners = self.corners(world, shading, t, back);
            let (coarse, shadowing) = if planned == 1 {
                // Resolution 1: the lattice is its corners, at (0, 0), (1, 0), (0, 1).
                let flat = Lattice {
                    resolution: 1,
                    values: corners.into(),
                };
                let spread = spread(flat.values.iter());
                (flat, spread)
            } else {
                self.bake_triangle(world, shading, t, back, planned, corners, &self.pattern)
            };
            if shadowing > REFINE_SPREAD && fine > planned {
                self.bake_triangle(world, shading, t, back, fine, corners, &self.fine_pattern)
                    .0
            } else {
                coarse
            }
        })
    }

    /// Triangle `t`'s winding normal, reversed on its `back`.
    fn facing(&self, world: &World, t: usize, back: bool) -> Vec3A {
        let mesh = &world.mesh;
        let [a, b, c] = mesh.indices[t].map(|i| mesh.positions[i as usize]);
        let winding = (b - a).cross(c - a);
        if back { -winding } else { winding }
    }

    /// Triangle `t`'s lattice of resolution `r` on the side `back` says,
    /// with its `corners`' values and its points' rays from `pattern`, and
    /// the spread of its inner points' shadowing (open radiance less value).
    #[allow(clippy::too_many_arguments)]
    fn bake_triangle(
        &self,
        world: &World,
        shading: &Shading,
        t: usize,
        back: bool,
        r: u32,
        corners: [Value; 3],
        pattern: &Cmj,
    ) -> (Lattice, f32) {
        let stream = STREAM ^ (u64::from(self.seed) << 32);
        let point = (2 * t + usize::from(back)) as u64;
        let mut values = vec![[0.0; 6]; ((r + 1) * (r + 2) / 2) as usize];
        let mut shadowing = Vec::with_capacity(values.len());
        for j in 0..=r {
            for i in 0..=r - j {
                let k = lattice_index(r, i, j);
                values[k] = match (i, j) {
                    (0, 0) => corners[0],
                    (i, 0) if i == r => corners[1],
                    (0, j) if j == r => corners[2],
                    _ => {
                        let s = world.triangle_surface(t, [i as f32 / r as f32, j as f32 / r as f32], back);
                        let seed = |d| sampler::pattern_seed(stream, point_key(1, r, (point << 12) | k as u64), d);
                        let value = self.point(world, shading, &s, pattern, seed);
                        shadowing.push(value);
                        value
                    }
                };
            }
        }
        let lattice = Lattice {
            resolution: r as u8,
            values: values.into_boxed_slice(),
        };
        (lattice, spread(shadowing.iter()))
    }

    /// The ground's shadowing at `p` (on the ground), bilinear within its tile.
    fn ground_shadowing(&self, world: &World, shading: &Shading, p: Vec3A) -> Parts {
        let g = self
            .ground
            .as_ref()
            .expect("a ground sample comes from a world with a ground");
        let (side, (gx, gz), tile) = g.place(p);
        let (tx, tz) = (gx as u32, gz as u32);
        let lattice = g.tiles[tile].get_or_init(|| {
            let [planned, fine] = g.resolution[tile].map(u32::from);
            let (coarse, shadowing) = self.bake_tile(world, shading, (tx, tz), side, planned, &self.pattern);
            if shadowing > REFINE_SPREAD && fine > planned {
                self.bake_tile(world, shading, (tx, tz), side, fine, &self.fine_pattern)
                    .0
            } else {
                coarse
            }
        });
        let (q, values) = (u32::from(lattice.resolution), &lattice.values);
        let (fx, fz) = ((gx - tx as f32) * q as f32, (gz - tz as f32) * q as f32);
        let (i0, j0) = ((fx as u32).min(q - 1), (fz as u32).min(q - 1));
        let (ax, az) = (fx - i0 as f32, fz - j0 as f32);
        let at = |i: u32, j: u32| parts(&values[(j * (q + 1) + i) as usize]);
        blend([
            (at(i0, j0), (1.0 - ax) * (1.0 - az)),
            (at(i0 + 1, j0), ax * (1.0 - az)),
            (at(i0, j0 + 1), (1.0 - ax) * az),
            (at(i0 + 1, j0 + 1), ax * az),
        ])
    }

    /// Whether the ground's tile at `p` holds a shadow's edge or a
    /// contact: it was baked finer than planned, or its values spread by
    /// more than `REFINE_SPREAD` where it could not be (its planned
    /// resolution already the finest); false while it is not baked. A pure
    /// function of the tile's values, so the same for a baked cache and
    /// one read from a file.
    pub(super) fn ground_edged(&self, p: Vec3A) -> bool {
        let Some(g) = self.ground.as_ref() else {
            return false;
        };
        let tile = g.place(p).2;
        let Some(lattice) = g.tiles[tile].get() else {
            return false;
        };
        *g.edged[tile]
            .get_or_init(|| lattice.resolution > g.resolution[tile][0] || spread(lattice.values.iter()) > REFINE_SPREAD)
    }

    /// Ground tile `(tx, tz)`'s lattice (tiles of side `side`) at resolution
    /// `q`, its points' rays from `pattern`, and its shadowing's spread.
    fn bake_tile(
        &self,
        world: &World,
        shading: &Shading,
        (tx, tz): (u32, u32),
        side: f32,
        q: u32,
        pattern: &Cmj,
    ) -> (Lattice, f32) {
        let g = self
            .ground
            .as_ref()
            .expect("a ground tile comes from a world with a ground");
        let tile = u64::from(tz * GROUND_TILES + tx);
        let stream = STREAM ^ (u64::from(self.seed) << 32);
        let (x0, z0) = (-g.reach + tx as f32 * side, -g.reach + tz as f32 * side);
        let step = side / q as f32;
        let mut values = Vec::with_capacity(((q + 1) * (q + 1)) as usize);
        let mut shadowing = Vec::with_capacity(values.capacity());
        for j in 0..=q {
            for i in 0..=q {
                let s = world
                    .ground_surface(x0 + i as f32 * step, z0 + j as f32 * step)
                    .expect("the world has a ground");
                let k = u64::from(j * (q + 1) + i);
                let value = self.point(world, shading, &s, pattern, |d| {
                    sampler::pattern_seed(stream, point_key(2, q, (tile << 16) | k), d)
                });
                shadowing.push(value);
                values.push(value);
            }
        }
        let lattice = Lattice {
            resolution: q as u8,
            values: values.into_boxed_slice(),
        };
        (lattice, spread(shadowing.iter()))
    }

    /// One lattice point's shadowing (its open radiance less its
    /// radiance), its rays seeded by `seed(dimension)`.
    fn point(&self, world: &World, shading: &Shading, s: &Surface, pattern: &Cmj, seed: impl Fn(u64) -> u32) -> Value {
        let mut rays = RayCounts::default();
        let mut radiance = shading.point_radiance(world, &self.wide, s, pattern, &seed, &mut rays);
        if radiance == Parts::default() && !world.on_ground(s) {
            let lifted = Surface {
                p: s.p + s.ng * (BURIED_LIFT_REL * world.bounding_radius()),
                ..*s
            };
            radiance = shading.point_radiance(world, &self.wide, &lifted, pattern, &seed, &mut rays);
        }
        self.rays[0].fetch_add(rays.shadow, Ordering::Relaxed);
        self.rays[1].fetch_add(rays.sky, Ordering::Relaxed);
        value(shading.open_radiance(s) - radiance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_indices_enumerate_the_points_once() {
        for r in 1..=MAX_TRIANGLE_RES {
            let mut seen = vec![false; ((r + 1) * (r + 2) / 2) as usize];
            for j in 0..=r {
                for i in 0..=r - j {
                    let k = lattice_index(r, i, j);
                    assert!(!seen[k], "r {r}: ({i}, {j}) repeats {k}");
                    seen[k] = true;
                }
            }
            assert!(seen.iter().all(|&s| s), "r {r}: an index is left out");
        }
    }
}
