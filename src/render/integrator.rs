//! The integrator: the frame's pixel loop and how many samples a pixel
//! gets. A frame is cut into bands of `TILE` rows and each band into tiles,
//! rendered in parallel; a tile traces its pixels' samples up to their
//! shadow rays pixel by pixel, then those rays together (`Shading::finish`),
//! then sums each pixel (`film`). A pixel's value is the mean of its `n`
//! samples: `(1/n) Σ L(x_j)`, positions from the sampler's pattern.
//!
//! What a tile keeps from pixel to pixel lives in [`TileState`], which every
//! tile of a thread gets in turn: the place for anything shared across
//! tiles without a lock.

use super::accel::LANES;
use super::camera::PinholeCamera;
use super::film::{FrameImage, PassPixel, PassSums, Pixel};
use super::sampler;
use super::shade::{PacketDims, RayCounts, SampleRange, Shading, ShadingBatch};
use super::world::{Surface, World};
use super::{FrameView, RenderSettings};
use glam::Vec3A;
use rayon::prelude::*;

/// Tile side in pixels: small enough to balance two cores on small frames,
/// large enough that scheduling costs nothing.
pub const TILE: u32 = 16;

/// With cached shading, the camera samples of a pixel whose first samples
/// spread (an edge's pixel), by the edge's contrast: a stratified pattern's
/// error on an edge's coverage falls as `n^(-3/4)` and grows with the
/// contrast, so each count is kept for the contrasts (in display levels,
/// `FINE_CONTRAST`) below which it leaves about a level of error.
const FINE_SAMPLES: [u32; 4] = [32, 64, 128, 256];
/// The display contrasts (8-bit levels) up to which `FINE_SAMPLES[i]`
/// serves: doubling the samples allows `2^(3/4)` times the contrast, about
/// twice.
const FINE_CONTRAST: [f32; 3] = [24.0, 48.0, 96.0];
/// The fine pattern of a pixel without spread that borders a coverage
/// change (a sliver, a gap): the contrast its samples did not see is unknown.
const SLIVER_PATTERN: u8 = 2;
/// The display encoding that `FINE_CONTRAST` is measured in: a plain gamma,
/// whatever the output's view transform, since it is an error estimate.
const DISPLAY_GAMMA: f32 = 2.2;
/// Linear radiance (any channel) or coverage by which a pixel's first
/// samples may spread before it counts as an edge's: about ten 8-bit levels
/// at mid-grey. Lower thresholds also catch the cache's smooth gradients
/// and the dragon's fine relief, which cost time and gain little (on frame
/// 30 of scenes/dragon.toml, 0.01 and 256 samples leave 0.44 % of values
/// over 2 levels at 2.4× the frame time, this 0.48 %, none 0.81 %).
const EDGE_SPREAD: f32 = 0.05;
/// The sample dimension that seeds the fine pattern's positions.
const FINE_DIMENSION: u64 = 15;
/// With cached shading, the samples that first probe a pixel in which
/// only the ground can be seen (its screen bin is empty): a 2×2-stratified
/// pattern.
const GROUND_PROBE_SAMPLES: u32 = 4;
/// The spread (linear radiance in any channel, or coverage) within which a
/// ground probe's samples stand for the pixel, off the ground's tiles that
/// hold an edge: there its shading is smooth across the pixel. On frame 30
/// of scenes/dragon.toml this changes 0.9 % of the pixels, each by 1 level,
/// none to more than 2 off the reference; frames 20–39 take 0.79 of the
/// time. Without the tiles' exclusion it changed three pixels by 3–6
/// levels at the contact shadow. (At 0.002, without it, frames 20–39 took
/// 0.94 of the time against 0.84 at 0.006.)
const GROUND_PROBE_SPREAD: f32 = 0.006;
/// The sample dimension that seeds the ground probe's positions.
const GROUND_PROBE_DIMENSION: u64 = 16;

/// A rendered tile: its pixels, row-major within the tile, and its rays.
type Tile = (Vec<Pixel>, RayCounts);

/// A pixel's samples in the tile's batch.
#[derive(Clone, Copy)]
struct Traced {
    /// The index of its first sample in the batch, and their count.
    first: usize,
    n: usize,
    /// With cached shading: how many of its first samples hit the mesh,
    /// and, when they spread by more than `EDGE_SPREAD`, the index of the
    /// fine pattern that their contrast asks for.
    mesh_hits: u32,
    edge: Option<u8>,
}

/// What a thread's tiles reuse from one to the next.
struct TileState {
    batch: ShadingBatch,
    passes: PassSums,
}

/// The samples of every pixel: their count and positions.
pub(super) struct Integrator {
    /// The sample pattern (correlated multi-jittered, one per pixel and dimension).
    pattern: sampler::Cmj,
    /// The patterns of pixels that straddle an edge, with cached shading
    /// (`FINE_SAMPLES`).
    fine: [sampler::Cmj; FINE_SAMPLES.len()],
    /// The ground probe's pattern (`GROUND_PROBE_SAMPLES`); `None` only in
    /// tests, which compare frames without it.
    ground_probe: Option<sampler::Cmj>,
    samples: u32,
    width: u32,
    height: u32,
    seed: u32,
}

impl Integrator {
    /// The integrator of frames with `settings`' size, samples and seed.
    pub(super) fn new(settings: &RenderSettings) -> Integrator {
        Integrator {
            pattern: sampler::Cmj::new(settings.samples),
            fine: FINE_SAMPLES.map(sampler::Cmj::new),
            ground_probe: Some(sampler::Cmj::new(GROUND_PROBE_SAMPLES)),
            samples: settings.samples,
            width: settings.width,
            height: settings.height,
            seed: settings.seed,
        }
    }

    /// Render frame number `frame` (which seeds its samples) seen by `cam`
    /// (with the frame's screen `bins`), in parallel on the current rayon pool.
    pub(super) fn render(
        &self,
        world: &World,
        shading: &Shading,
        frame: usize,
        view: FrameView,
    ) -> (FrameImage, RayCounts) {
        let (w, h) = (self.width, self.height);
        let passes = shading.passes();
        let mut image = FrameImage::empty(w, h, passes);
        // Bands of TILE rows, and the tiles of a band, in parallel: tiles
        // keep the work finely divided among the threads, and each band
        // copies its tiles straight into the frame, so that the frame's
        // pixels are not held twice.
        let band = (w * TILE) as usize;
        // Without passes, each band gets an empty slice of them.
        let pass_bands: Vec<&mut [PassPixel]> = if passes {
            image.passes.chunks_mut(band).collect()
        } else {
            (0..h.div_ceil(TILE)).map(|_| &mut [][..]).collect()
        };
        let rays = image
            .rgba
            .par_chunks_mut(band)
            .zip(image.depth.par_chunks_mut(band))
            .zip(pass_bands)
            .enumerate()
            .map(|(b, ((rgba, depth), pass))| {
                let y0 = b as u32 * TILE;
                let tiles: Vec<Tile> = (0..w.div_ceil(TILE))
                    .into_par_iter()
                    .map_init(
                        || TileState {
                            batch: ShadingBatch::new(shading.light_count()),
                            passes: PassSums::default(),
                        },
                        |state, tx| self.tile(world, shading, frame as u64, view, (tx * TILE, y0), state),
                    )
                    .collect();
                let mut rays = RayCounts::default();
                for (tx, (pixels, counts)) in tiles.into_iter().enumerate() {
                    rays += counts;
                    let x0 = tx as u32 * TILE;
                    let tw = TILE.min(w - x0);
                    for (i, (c, d, p)) in pixels.into_iter().enumerate() {
                        let k = ((i as u32 / tw) * w + x0 + i as u32 % tw) as usize;
                        rgba[k] = c;
                        depth[k] = d;
                        if let Some(slot) = pass.get_mut(k) {
                            *slot = p;
                        }
                    }
                }
                rays
            })
            .reduce(RayCounts::default, |mut a, b| {
                a += b;
                a
            });
        (image, rays)
    }

    avx2_dispatch! {
        /// One tile's pixels, row-major within the tile.
        fn tile / tile_avx2 => tile_any(
            &self,
            world: &World,
            shading: &Shading,
            frame: u64,
            view: FrameView,
            corner: (u32, u32),
            state: &mut TileState
        ) -> Tile
    }

    #[inline(always)]
    fn tile_any(
        &self,
        world: &World,
        shading: &Shading,
        frame: u64,
        view: FrameView,
        corner: (u32, u32),
        state: &mut TileState,
    ) -> Tile {
        let ((x0, y0), (w, h)) = (corner, (self.width, self.height));
        let mut rays = RayCounts::default();
        let TileState { batch, passes: acc } = state;
        batch.clear();
        let mut traced = Vec::with_capacity((TILE * TILE) as usize);
        // Per light, the packet's points on its disc (allocated once a tile).
        let mut light_u = vec![[[0.0; 2]; LANES]; shading.light_count()];
        for y in y0..(y0 + TILE).min(h) {
            for x in x0..(x0 + TILE).min(w) {
                traced.push(self.pixel(world, shading, frame, view, (x, y), &mut light_u, &mut rays, batch));
            }
        }
        // At as many samples as the finest pattern's, no pixel gains by one.
        if view.cache.is_some() && self.fine[FINE_SAMPLES.len() - 1].len() > self.samples {
            self.refine_edges(world, shading, view, corner, &mut traced, &mut rays, batch);
        }
        shading.finish(world, batch);
        let passes = shading.passes();
        let out = traced
            .into_iter()
            .map(|traced| {
                let Some(Traced { first, n, .. }) = traced else {
                    return ([0.0; 4], f32::INFINITY, PassPixel::default());
                };
                let (mut color, mut alpha, mut weighted_depth) = (Vec3A::ZERO, 0.0, 0.0);
                acc.clear();
                for j in first..first + n {
                    let sample = shading.sample(batch, j);
                    color += sample.color;
                    alpha += sample.alpha;
                    if sample.alpha > 0.0 {
                        weighted_depth += sample.alpha * sample.depth;
                    }
                    if passes {
                        acc.add(&sample, shading.facts(batch, j));
                    }
                }
                let inv = 1.0 / n as f32;
                let c = color * inv;
                let depth = if alpha > 0.0 {
                    weighted_depth / alpha
                } else {
                    f32::INFINITY
                };
                let pass = if passes {
                    acc.finish(n, &world.mesh)
                } else {
                    PassPixel::default()
                };
                ([c.x, c.y, c.z, alpha * inv], depth, pass)
            })
            .collect();
        (out, rays)
    }

    /// The seed of pixel `(x, y)`'s sample positions in frame `frame`.
    #[inline(always)]
    pub(super) fn position_seed(&self, frame: u64, (x, y): (u32, u32)) -> u32 {
        let pixel = u64::from(y) * u64::from(self.width) + u64::from(x);
        sampler::pattern_seed(frame ^ (u64::from(self.seed) << 32), pixel, 0)
    }

    /// The unit directions of `cam`'s rays through pixel `(x, y)`'s samples
    /// `first..first + LANES` (positions seeded by `pos_seed`): the pixel
    /// centre plus the tent-filtered pattern offset.
    #[inline(always)]
    pub(super) fn directions(
        &self,
        cam: &PinholeCamera,
        (x, y): (u32, u32),
        first: u32,
        pos_seed: u32,
    ) -> [Vec3A; LANES] {
        self.directions_in(&self.pattern, cam, (x, y), first, pos_seed)
    }

    /// [`Integrator::directions`] with the positions of `pattern`.
    #[inline(always)]
    fn directions_in(
        &self,
        pattern: &sampler::Cmj,
        cam: &PinholeCamera,
        (x, y): (u32, u32),
        first: u32,
        pos_seed: u32,
    ) -> [Vec3A; LANES] {
        let offsets = pattern.samples(first, pos_seed);
        let (mut px, mut py) = ([0f32; LANES], [0f32; LANES]);
        for k in 0..LANES {
            let [ux, uy] = offsets[k];
            px[k] = x as f32 + 0.5 + sampler::tent(ux);
            py[k] = y as f32 + 0.5 + sampler::tent(uy);
        }
        cam.directions(&px, &py)
    }

    /// The samples per pixel.
    pub(super) fn samples(&self) -> u32 {
        self.samples
    }

    /// Trace pixel `(x, y)`'s samples into `batch`, or `None` when it sees
    /// nothing at all.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn pixel(
        &self,
        world: &World,
        shading: &Shading,
        frame: u64,
        view: FrameView,
        (x, y): (u32, u32),
        light_u: &mut [[[f32; 2]; LANES]],
        rays: &mut RayCounts,
        batch: &mut ShadingBatch,
    ) -> Option<Traced> {
        let n = self.samples;
        // Every sample of such a pixel misses the mesh and (when there is a
        // ground, which only falling rays reach) the ground: nothing to
        // sample or shade.
        if view.bins.is_some_and(|b| b.sees_nothing(x, y)) && (!world.has_ground() || view.cam.pixel_rays_rise(x, y)) {
            rays.primary += u64::from(n);
            return None;
        }
        let pixel = u64::from(y) * u64::from(self.width) + u64::from(x);
        // With cached shading, the positions follow the pixel alone: a pose
        // gives the same picture whatever its frame number, and a moving
        // camera's frames carry no noise of their own (no flicker).
        let frame = if view.cache.is_some() { 0 } else { frame };
        let stream = frame ^ (u64::from(self.seed) << 32);
        let seed = |dim: u64| sampler::pattern_seed(stream, pixel, dim);
        let (pos_seed, sky_seed) = (seed(0), seed(1));
        let pattern = &self.pattern;
        let first_sample = batch.len();
        if let Some(traced) = self.ground_probe(world, shading, view, (x, y), &seed, rays, batch) {
            return Some(traced);
        }
        let mut mesh_hits = 0;
        // The pixel's samples go through the BVH together, LANES at a time.
        for first in (0..n).step_by(LANES) {
            let lanes = (n - first).min(LANES as u32) as usize;
            let dirs = self.directions(view.cam, (x, y), first, pos_seed);
            if let Some(cache) = view.cache {
                rays.primary += lanes as u64;
                let surfaces = world.camera_surfaces(view, (x, y), &dirs, lanes);
                mesh_hits += count_mesh_hits(&surfaces);
                shading.shade_known(&surfaces, lanes, |s| cache.radiance(world, shading, s), batch);
                continue;
            }
            for (i, u) in light_u.iter_mut().enumerate() {
                // A point light direction needs no random numbers.
                if shading.light_is_soft(i) {
                    *u = pattern.samples(first, seed(2 + i as u64));
                }
            }
            let sky = if shading.ambient_occlusion() {
                pattern.samples(first, sky_seed)
            } else {
                [[0.0; 2]; LANES]
            };
            let dims = PacketDims { sky, lights: light_u };
            rays.primary += lanes as u64;
            let surfaces = world.camera_surfaces(view, (x, y), &dirs, lanes);
            shading.shade_packet(world, &surfaces, lanes, &dims, rays, batch);
        }
        Some(Traced {
            first: first_sample,
            n: n as usize,
            mesh_hits,
            edge: if view.cache.is_some() {
                edge_pattern(shading.sample_range(batch, first_sample))
            } else {
                None
            },
        })
    }

    /// With cached shading, a pixel in which only the ground can be seen
    /// first gets `GROUND_PROBE_SAMPLES` samples (positions seeded by
    /// `seed(GROUND_PROBE_DIMENSION)`): when they spread by at most `GROUND_PROBE_SPREAD`, they are
    /// its samples, unless one lies on a ground tile that holds an edge;
    /// else they are dropped from `batch` (`None`) and the pixel takes its
    /// whole pattern. Most of a fly-by's ground is such pixels, whose
    /// shading is smooth. (A frame traced without screen bins has no
    /// probe: which one a pose gets is fixed, so its pixels are too.)
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn ground_probe(
        &self,
        world: &World,
        shading: &Shading,
        view: FrameView,
        (x, y): (u32, u32),
        seed: &impl Fn(u64) -> u32,
        rays: &mut RayCounts,
        batch: &mut ShadingBatch,
    ) -> Option<Traced> {
        let (cache, probe) = (view.cache?, self.ground_probe.as_ref()?);
        let n = probe.len();
        if n >= self.samples || !view.bins.is_some_and(|b| b.sees_nothing(x, y)) {
            return None;
        }
        let first = batch.len();
        let dirs = self.directions_in(probe, view.cam, (x, y), 0, seed(GROUND_PROBE_DIMENSION));
        rays.primary += u64::from(n);
        let surfaces = world.camera_surfaces(view, (x, y), &dirs, n as usize);
        shading.shade_known(&surfaces, n as usize, |s| cache.radiance(world, shading, s), batch);
        let range = shading.sample_range(batch, first);
        let spread = (range.high.max(Vec3A::ZERO) - range.low.max(Vec3A::ZERO)).max_element();
        // A shadow's edge or a contact in the tile can pass between 4 samples unseen.
        let plain = || surfaces.iter().flatten().all(|s| !cache.ground_edged(s.p));
        if spread <= GROUND_PROBE_SPREAD && range.alpha <= GROUND_PROBE_SPREAD && plain() {
            return Some(Traced {
                first,
                n: n as usize,
                mesh_hits: 0,
                edge: None,
            });
        }
        batch.truncate(first);
        None
    }

    /// With cached shading, give fine samples (`FINE_SAMPLES`) to the tile's
    /// pixels that straddle an edge, where their few samples would leave its
    /// coverage off by levels: those whose first samples spread, and those whose
    /// first samples all miss (or all hit) the mesh while a neighbour's
    /// (up, down, left or right, in this tile or the next) do not: a
    /// sliver thinner than the pattern's strata, or a gap, lies between.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn refine_edges(
        &self,
        world: &World,
        shading: &Shading,
        view: FrameView,
        (x0, y0): (u32, u32),
        traced: &mut [Option<Traced>],
        rays: &mut RayCounts,
        batch: &mut ShadingBatch,
    ) {
        let (w, h) = (self.width, self.height);
        let (tw, th) = (TILE.min(w - x0), TILE.min(h - y0));
        let n = self.samples;
        // The mesh hits of the tile's pixels and of the ring round it.
        let (gw, gh) = (tw + 2, th + 2);
        let mut hits = vec![None; (gw * gh) as usize];
        for gy in 0..gh {
            for gx in 0..gw {
                let (x, y) = ((x0 + gx).wrapping_sub(1), (y0 + gy).wrapping_sub(1));
                if x >= w || y >= h {
                    continue;
                }
                let inside = (1..=tw).contains(&gx) && (1..=th).contains(&gy);
                let corner = !(1..=tw).contains(&gx) && !(1..=th).contains(&gy);
                if corner {
                    continue; // no pixel of the tile has it as a neighbour
                }
                hits[(gy * gw + gx) as usize] = Some(if inside {
                    traced[((gy - 1) * tw + gx - 1) as usize].map_or(0, |t| t.mesh_hits)
                } else {
                    self.mesh_hits(world, view, (x, y), rays)
                });
            }
        }
        for ty in 0..th {
            for tx in 0..tw {
                let Some(t) = traced[(ty * tw + tx) as usize] else {
                    continue;
                };
                let at = |dx: u32, dy: u32| hits[((ty + dy) * gw + tx + dx) as usize];
                let c = t.mesh_hits;
                let differs = [at(1, 0), at(1, 2), at(0, 1), at(2, 1)]
                    .into_iter()
                    .flatten()
                    .any(|o| (c == 0 && o > 0) || (c == n && o < n));
                let pattern = t.edge.or(differs.then_some(SLIVER_PATTERN));
                if let Some(pattern) = pattern.filter(|&p| self.fine[p as usize].len() > n) {
                    let (first, fine) =
                        self.fine_samples(world, shading, view, (x0 + tx, y0 + ty), pattern, rays, batch);
                    traced[(ty * tw + tx) as usize] = Some(Traced { first, n: fine, ..t });
                }
            }
        }
    }

    /// How many of pixel `(x, y)`'s first samples hit the mesh, as
    /// [`Integrator::pixel`] traces them with cached shading.
    #[inline(always)]
    fn mesh_hits(&self, world: &World, view: FrameView, (x, y): (u32, u32), rays: &mut RayCounts) -> u32 {
        if view.bins.is_some_and(|b| b.sees_nothing(x, y)) {
            return 0;
        }
        let pixel = u64::from(y) * u64::from(self.width) + u64::from(x);
        let pos_seed = sampler::pattern_seed(u64::from(self.seed) << 32, pixel, 0);
        let n = self.samples;
        let mut hits = 0;
        for first in (0..n).step_by(LANES) {
            let lanes = (n - first).min(LANES as u32) as usize;
            let dirs = self.directions(view.cam, (x, y), first, pos_seed);
            rays.primary += lanes as u64;
            hits += count_mesh_hits(&world.camera_surfaces(view, (x, y), &dirs, lanes));
        }
        hits
    }

    /// Trace pixel `(x, y)`'s samples of fine pattern `pattern` into
    /// `batch`: the index of the first and their count.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn fine_samples(
        &self,
        world: &World,
        shading: &Shading,
        view: FrameView,
        (x, y): (u32, u32),
        pattern: u8,
        rays: &mut RayCounts,
        batch: &mut ShadingBatch,
    ) -> (usize, usize) {
        let cache = view.cache.expect("fine samples are for cached shading");
        let pixel = u64::from(y) * u64::from(self.width) + u64::from(x);
        let fine_seed = sampler::pattern_seed(u64::from(self.seed) << 32, pixel, FINE_DIMENSION);
        let pattern = &self.fine[pattern as usize];
        let (first_sample, fine) = (batch.len(), pattern.len());
        for first in (0..fine).step_by(LANES) {
            let lanes = (fine - first).min(LANES as u32) as usize;
            let dirs = self.directions_in(pattern, view.cam, (x, y), first, fine_seed);
            rays.primary += lanes as u64;
            let surfaces = world.camera_surfaces(view, (x, y), &dirs, lanes);
            shading.shade_known(&surfaces, lanes, |s| cache.radiance(world, shading, s), batch);
        }
        (first_sample, fine as usize)
    }
}

/// The fine pattern (an index into `FINE_SAMPLES`) of a pixel whose first
/// samples span `range`, or `None` when they spread by at most
/// `EDGE_SPREAD`: its contrast in display levels, a coverage change
/// counting in full (the background is not known here).
fn edge_pattern(range: SampleRange) -> Option<u8> {
    let (low, high) = (range.low.max(Vec3A::ZERO), range.high.max(Vec3A::ZERO));
    if (high - low).max_element() <= EDGE_SPREAD && range.alpha <= EDGE_SPREAD {
        return None;
    }
    let display = |v: Vec3A| Vec3A::from(v.to_array().map(|c| c.min(1.0).powf(1.0 / DISPLAY_GAMMA)));
    let contrast = ((display(high) - display(low)).max_element()).max(range.alpha) * 255.0;
    Some(FINE_CONTRAST.iter().take_while(|&&c| contrast > c).count() as u8)
}

/// How many of `surfaces` lie on the mesh (not the ground, not nothing).
#[inline(always)]
fn count_mesh_hits(surfaces: &[Option<Surface>]) -> u32 {
    surfaces.iter().flatten().filter(|s| s.triangle != u32::MAX).count() as u32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::{CameraPose, level_frame};
    use crate::render::{Estimator, Light, Renderer};
    use glam::{DQuat, DVec3};

    /// The bundled bunny at the origin, its bounding radius 1, over the
    /// ground, lit as the bundled scenes are, seen from where
    /// scenes/dragon.toml's fly-by starts, at 192×108.
    fn bunny_renderer() -> (Renderer, CameraPose) {
        let mut mesh = crate::mesh::bundled_bunny();
        mesh.place(
            std::path::Path::new("bunny.obj"),
            crate::mesh::UpAxis::Y,
            true,
            Some(1.0),
        )
        .expect("the bundled bunny places");
        let settings = RenderSettings {
            width: 192,
            height: 108,
            fov_y: 36f64.to_radians(),
            samples: 16,
            seed: 0,
            sky: [0.3, 0.32, 0.36],
            ambient_occlusion: true,
            ground: true,
            ground_color: [0.8; 3],
            lights: vec![Light {
                direction: DVec3::new(-0.4, 1.0, 0.7).normalize().as_vec3().to_array(),
                irradiance: [2.3; 3],
                angular_radius: 2.5f32.to_radians(),
            }],
            estimator: Estimator::Cached,
        };
        let position = DVec3::new(-2.2, 0.7, 2.75) * 1.2;
        let frame = level_frame(position.normalize()).unwrap();
        let pose = CameraPose::from_frame_rotation(position, DQuat::from_mat3(&frame.to_mat3()));
        (Renderer::new(mesh, settings), pose)
    }

    /// The ground probe takes fewer camera samples on a fly-by's frame (a
    /// twentieth fewer at least here, where the bunny fills much of the
    /// frame: 10 % when this was written), and every pixel stays within
    /// 0.0025 (linear radiance or coverage) of what the whole pattern
    /// gives: under a level at mid-grey. Both frames use one baked cache.
    #[test]
    fn the_ground_probe_saves_samples_and_keeps_the_pixels() {
        let (mut renderer, pose) = bunny_renderer();
        let (probed, probed_rays) = renderer.render(0, pose);
        renderer.integrator.ground_probe = None;
        let (whole, whole_rays) = renderer.render(0, pose);
        assert!(
            probed_rays.primary * 20 < whole_rays.primary * 19,
            "camera rays {} with the probe against {} without",
            probed_rays.primary,
            whole_rays.primary
        );
        let largest = probed
            .rgba
            .iter()
            .zip(&whole.rgba)
            .flat_map(|(a, b)| (0..4).map(move |c| (a[c] - b[c]).abs()))
            .fold(0.0f32, f32::max);
        assert!(largest <= 0.0025, "largest difference {largest}");
        assert!(
            probed.rgba != whole.rgba,
            "the probe changed no pixel: it was not taken"
        );
    }

    fn range(low: f32, high: f32, alpha: f32) -> SampleRange {
        SampleRange {
            low: Vec3A::splat(low),
            high: Vec3A::splat(high),
            alpha,
        }
    }

    /// A pixel's fine pattern follows its contrast in display levels:
    /// 0.20 to 0.26 linear is about 15 levels (32 samples), 0.05 to 0.2
    /// about 57 (128), black to white 255 (256); a coverage change counts
    /// in full; a spread within `EDGE_SPREAD` is no edge.
    #[test]
    fn fine_samples_follow_the_contrast() {
        let samples = |r| edge_pattern(r).map(|p| FINE_SAMPLES[p as usize]);
        assert_eq!(samples(range(0.2, 0.2 + EDGE_SPREAD, 0.0)), None);
        assert_eq!(samples(range(0.2, 0.26, 0.0)), Some(32));
        assert_eq!(samples(range(0.05, 0.2, 0.0)), Some(128));
        assert_eq!(samples(range(0.0, 1.0, 0.0)), Some(256));
        assert_eq!(samples(range(0.5, 0.5, 1.0)), Some(256));
    }
}
