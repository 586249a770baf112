//! The CPU ray tracer: a static mesh in an obvhs BVH built once per run,
//! rendered frame by frame with rayon over tiles.

pub mod accel;
pub mod camera;
pub mod light_grid;
pub mod memory;
pub mod mesh;
pub mod sampler;
pub mod screen_bins;
pub mod settings;
pub mod shade;
pub mod warp;

use crate::path::CameraPose;
use accel::LANES;
use camera::PinholeCamera;
use glam::Vec3A;
use mesh::Mesh;
use rayon::prelude::*;
use screen_bins::ScreenBins;
pub use settings::{Background, Light, MAX_IMAGE_SIDE, RenderSettings};
use shade::PacketDims;
pub use shade::{RayCounts, SampleFacts, ShadingBatch, World};
use std::time::Duration;

/// Whether the AVX2 builds of the hot loops run: when the CPU has AVX2 and
/// the environment variable `FLYBY_SIMD` is not `sse2` (which forces the
/// baseline code, to check that both give the same bits).
#[cfg(target_arch = "x86_64")]
pub(crate) fn use_avx2() -> bool {
    static USE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *USE.get_or_init(|| {
        std::is_x86_feature_detected!("avx2") && std::env::var_os("FLYBY_SIMD").is_none_or(|v| v != "sse2")
    })
}

/// The sizes, in scene units, that f32 ray tracing handles: the object's
/// bounding radius and the camera's coordinates lie within this range. The
/// intersection tests multiply up to three lengths, and 1e9³ = 1e27 stays
/// far below f32's largest value (3.4e38), 1e-9³ far above its smallest
/// normal one (1.2e-38). The tracer's tolerances are relative, so within the
/// range the scale itself changes nothing.
pub const SIZE_LIMITS: (f64, f64) = (1e-9, 1e9);

/// Tile side in pixels: small enough to balance two cores on small frames,
/// large enough that scheduling costs nothing.
pub const TILE: u32 = 16;

/// What a frame's camera rays need: the camera, and the frame's screen
/// bins when the frame has them (else the BVH answers).
#[derive(Clone, Copy)]
pub struct FrameView<'a> {
    /// The frame's camera.
    pub cam: &'a PinholeCamera,
    /// The frame's screen bins, when it has them.
    pub bins: Option<&'a ScreenBins>,
}

/// A rendered pixel: premultiplied RGBA, depth, and (when the renderer
/// keeps them) its passes.
type Pixel = ([f32; 4], f32, PassPixel);

/// A rendered tile: its pixels, row-major within the tile, and its rays.
type Tile = (Vec<Pixel>, RayCounts);

/// A rendered frame in linear light. Each of a pixel's camera samples sees
/// the mesh (coverage 1), the ground (coverage: its fade) or nothing
/// (coverage 0); the pixel's values are over its samples:
/// - `rgba`: RGB premultiplied by alpha (no background), alpha the mean
///   coverage;
/// - `depth`: the view-axis distance, coverage-weighted mean over the
///   samples that see a surface (∞ where none does); a mean, so that it
///   converges as samples grow, where the nearest sample's would creep
///   towards the camera;
/// - `passes`, when asked for: see [`PassPixel`].
#[derive(Clone, Debug, PartialEq)]
pub struct FrameImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Row-major, top row first: `[r, g, b, a]`.
    pub rgba: Vec<[f32; 4]>,
    /// Per pixel as `rgba`: the view-axis depth (see above).
    pub depth: Vec<f32>,
    /// Per pixel as `rgba`, or empty when the renderer keeps no passes.
    pub passes: Vec<PassPixel>,
}

/// A pixel's compositing passes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassPixel {
    /// The mesh alone: RGB premultiplied by its coverage, and that coverage
    /// (the fraction of samples that hit the mesh).
    pub object: [f32; 4],
    /// What the ground's shadows leave of a background behind the
    /// object: the mean, over the samples that miss the mesh, of
    /// `1 − fade · (1 − lit fraction)` (1 off the ground). Composite the
    /// object over anything as `object + (1 − object alpha) · shadow · background`.
    pub shadow: [f32; 3],
    /// World-space shading normal (facing the viewer) and albedo,
    /// coverage-weighted means over the samples that see a surface, like
    /// `depth` (0 where none does); the normal is not renormalised.
    pub normal: [f32; 3],
    /// See `normal`.
    pub albedo: [f32; 3],
    /// 1 + the index among the mesh file's triangles of the triangle that
    /// most of the pixel's samples hit (the lowest such index on a tie); 0
    /// where none hits the mesh.
    pub triangle: u32,
}

impl Default for PassPixel {
    fn default() -> PassPixel {
        PassPixel {
            object: [0.0; 4],
            shadow: [1.0; 3],
            normal: [0.0; 3],
            albedo: [0.0; 3],
            triangle: 0,
        }
    }
}

impl FrameImage {
    /// RGB composited over `background` (all linear).
    pub fn over(&self, background: [f32; 3]) -> impl Iterator<Item = [f32; 3]> + '_ {
        self.rgba
            .iter()
            .map(move |p| [0, 1, 2].map(|c| p[c] + (1.0 - p[3]) * background[c]))
    }
}

/// A pixel's samples summed for its passes (see [`PassPixel`]); the
/// triangle list is kept from pixel to pixel.
#[derive(Default)]
struct PassSums {
    object: Vec3A,
    object_hits: u32,
    shadow: Vec3A,
    misses: u32,
    normal: Vec3A,
    albedo: Vec3A,
    coverage: f32,
    triangles: Vec<u32>,
}

impl PassSums {
    /// Empty the sums for the next pixel, keeping the list's buffer.
    fn clear(&mut self) {
        let mut triangles = std::mem::take(&mut self.triangles);
        triangles.clear();
        *self = PassSums {
            triangles,
            ..PassSums::default()
        };
    }

    /// Add a sample and what the passes need of its surface (`None`: it sees nothing).
    #[inline(always)]
    fn add(&mut self, sample: &shade::Sample, facts: Option<SampleFacts>) {
        let Some(facts) = facts else {
            self.shadow += Vec3A::ONE;
            self.misses += 1;
            return;
        };
        self.normal += facts.normal * sample.alpha;
        self.albedo += facts.albedo * sample.alpha;
        self.coverage += sample.alpha;
        match facts.triangle {
            Some(t) => {
                self.object += sample.color;
                self.object_hits += 1;
                self.triangles.push(t);
            }
            None => {
                self.shadow += Vec3A::ONE - (Vec3A::ONE - facts.lit_fraction) * sample.alpha;
                self.misses += 1;
            }
        }
    }

    /// The pixel's passes from its `n` samples; triangle ids are `mesh`'s file indices.
    fn finish(&mut self, n: usize, mesh: &Mesh) -> PassPixel {
        let shadow = if self.misses > 0 {
            self.shadow / self.misses as f32
        } else {
            Vec3A::ONE
        };
        let (normal, albedo) = if self.coverage > 0.0 {
            (self.normal / self.coverage, self.albedo / self.coverage)
        } else {
            (Vec3A::ZERO, Vec3A::ZERO)
        };
        // As the beauty's mean: times 1/n, so that a pixel the mesh covers
        // has the beauty's very values.
        let inv = 1.0 / n as f32;
        let object = self.object * inv;
        PassPixel {
            object: [object.x, object.y, object.z, self.object_hits as f32 * inv],
            shadow: shadow.to_array(),
            normal: normal.to_array(),
            albedo: albedo.to_array(),
            triangle: most_hit(&mut self.triangles).map_or(0, |t| mesh.source_index(t as usize) + 1),
        }
    }
}

/// The value that occurs most often in `values` (the lowest on a tie);
/// sorts them.
fn most_hit(values: &mut [u32]) -> Option<u32> {
    values.sort_unstable();
    let mut best: Option<(u32, usize)> = None;
    for run in values.chunk_by(|a, b| a == b) {
        if best.is_none_or(|(_, count)| run.len() > count) {
            best = Some((run[0], run.len()));
        }
    }
    best.map(|(value, _)| value)
}

/// Hand the memory freed so far back to the system. The OBJ text, the
/// loader's and the BVH builder's temporaries (about 125 MB on the 871k
/// dragon) lie between blocks that stay, where glibc's allocator keeps them
/// resident; `malloc_trim` releases every free page, not only the heap's
/// top. Elsewhere this does nothing.
fn release_free_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free pages; it is thread-safe.
    unsafe {
        libc::malloc_trim(0);
    }
}

/// The renderer of one mesh: its BVH, built once, and the frame settings; renders frames from camera poses.
pub struct Renderer {
    /// The mesh, its BVH and its surroundings.
    pub world: World,
    /// How long the BVH build took.
    pub build_time: Duration,
    pattern: sampler::Cmj,
    /// The last frame's screen bins, whose buffers the next frame reuses.
    recycled_bins: std::sync::Mutex<Option<ScreenBins>>,
}

impl Renderer {
    /// Build the BVH of `mesh` (once) for rendering frames with `settings`.
    pub fn new(mesh: Mesh, settings: RenderSettings) -> Renderer {
        release_free_memory();
        let (accel, build_time) = accel::Accel::build(mesh.triangles());
        release_free_memory();
        let pattern = sampler::Cmj::new(settings.samples);
        let world = World::new(mesh, accel, settings);
        release_free_memory();
        Renderer {
            world,
            build_time,
            pattern,
            recycled_bins: std::sync::Mutex::new(None),
        }
    }

    /// Make the frames carry their compositing passes ([`FrameImage::passes`]) or not.
    pub fn keep_passes(&mut self, on: bool) {
        self.world.keep_passes(on);
    }

    /// The mesh back, for a next renderer without a copy.
    pub fn into_mesh(self) -> Mesh {
        self.world.mesh
    }

    /// The pinhole camera of `pose` for this renderer's frames.
    pub fn camera(&self, pose: CameraPose) -> PinholeCamera {
        let s = self.world.settings();
        PinholeCamera::new(pose, s.fov_y, s.width, s.height)
    }

    /// Render frame number `frame` (which seeds its samples) from `pose`, in
    /// parallel on the current rayon pool.
    pub fn render(&self, frame: usize, pose: CameraPose) -> (FrameImage, RayCounts) {
        let (w, h) = (self.world.settings().width, self.world.settings().height);
        let cam = self.camera(pose);
        let recycled = self.recycled_bins.lock().ok().and_then(|mut b| b.take());
        let bins = ScreenBins::build(&self.world.accel, &cam, self.world.bounding_radius(), recycled);
        let passes = self.world.passes();
        let mut image = FrameImage {
            width: w,
            height: h,
            rgba: vec![[0.0; 4]; (w * h) as usize],
            depth: vec![f32::INFINITY; (w * h) as usize],
            passes: if passes {
                vec![PassPixel::default(); (w * h) as usize]
            } else {
                Vec::new()
            },
        };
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
                let view = FrameView {
                    cam: &cam,
                    bins: bins.as_ref(),
                };
                let y0 = b as u32 * TILE;
                let lights = self.world.settings().lights.len();
                let tiles: Vec<Tile> = (0..w.div_ceil(TILE))
                    .into_par_iter()
                    .map_init(
                        || ShadingBatch::new(lights),
                        |batch, tx| self.tile(frame as u64, view, tx * TILE, y0, batch),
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
        if let Ok(mut slot) = self.recycled_bins.lock() {
            *slot = bins;
        }
        (image, rays)
    }

    /// One tile's pixels, row-major within the tile.
    fn tile(&self, frame: u64, view: FrameView, x0: u32, y0: u32, batch: &mut ShadingBatch) -> Tile {
        #[cfg(target_arch = "x86_64")]
        if crate::render::use_avx2() {
            // SAFETY: use_avx2() checked that the CPU has AVX2.
            return unsafe { self.tile_avx2(frame, view, x0, y0, batch) };
        }
        self.tile_any(frame, view, x0, y0, batch)
    }

    /// The same code compiled for AVX2: the sampling and shading loops are
    /// lane-parallel. Results are bit-identical to the SSE2 build (no fused
    /// multiply-add; every operation exactly rounded either way).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn tile_avx2(&self, frame: u64, view: FrameView, x0: u32, y0: u32, batch: &mut ShadingBatch) -> Tile {
        self.tile_any(frame, view, x0, y0, batch)
    }

    #[inline(always)]
    fn tile_any(&self, frame: u64, view: FrameView, x0: u32, y0: u32, batch: &mut ShadingBatch) -> Tile {
        let (w, h) = (self.world.settings().width, self.world.settings().height);
        let n = self.world.settings().samples as usize;
        let mut rays = RayCounts::default();
        // The tile's samples are traced up to their shadow rays pixel by
        // pixel, then those rays together, then each pixel is summed.
        batch.clear();
        let mut traced = Vec::with_capacity((TILE * TILE) as usize);
        // Per light, the packet's points on its disc (allocated once a tile).
        let mut light_u = vec![[[0.0; 2]; LANES]; self.world.settings().lights.len()];
        for y in y0..(y0 + TILE).min(h) {
            for x in x0..(x0 + TILE).min(w) {
                traced.push(self.pixel(frame, view, x, y, &mut light_u, &mut rays, batch));
            }
        }
        self.world.finish(batch);
        let passes = self.world.passes();
        let mut acc = PassSums::default();
        let out = traced
            .into_iter()
            .map(|first| {
                let Some(first) = first else {
                    return ([0.0; 4], f32::INFINITY, PassPixel::default());
                };
                let (mut color, mut alpha, mut weighted_depth) = (Vec3A::ZERO, 0.0, 0.0);
                acc.clear();
                for j in first..first + n {
                    let sample = self.world.sample(batch, j);
                    color += sample.color;
                    alpha += sample.alpha;
                    if sample.alpha > 0.0 {
                        weighted_depth += sample.alpha * sample.depth;
                    }
                    if passes {
                        acc.add(&sample, self.world.facts(batch, j));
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
                    acc.finish(n, &self.world.mesh)
                } else {
                    PassPixel::default()
                };
                ([c.x, c.y, c.z, alpha * inv], depth, pass)
            })
            .collect();
        (out, rays)
    }

    /// Trace pixel `(x, y)`'s samples into `batch`: the index of its first
    /// sample there, or `None` when it sees nothing at all.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn pixel(
        &self,
        frame: u64,
        view: FrameView,
        x: u32,
        y: u32,
        light_u: &mut [[[f32; 2]; LANES]],
        rays: &mut RayCounts,
        batch: &mut ShadingBatch,
    ) -> Option<usize> {
        let n = self.world.settings().samples;
        // Every sample of such a pixel misses the mesh and (when there is a
        // ground, which only falling rays reach) the ground: nothing to
        // sample or shade.
        if view.bins.is_some_and(|b| b.sees_nothing(x, y))
            && (!self.world.settings().ground || view.cam.pixel_rays_rise(x, y))
        {
            rays.primary += u64::from(n);
            return None;
        }
        let pixel = u64::from(y) * u64::from(self.world.settings().width) + u64::from(x);
        let stream = frame ^ (u64::from(self.world.settings().seed) << 32);
        let seed = |dim: u64| sampler::pattern_seed(stream, pixel, dim);
        let (pos_seed, sky_seed) = (seed(0), seed(1));
        let pattern = &self.pattern;
        let first_sample = batch.len();
        // The pixel's samples go through the BVH together, LANES at a time.
        for first in (0..n).step_by(LANES) {
            let lanes = (n - first).min(LANES as u32) as usize;
            let offsets = pattern.samples(first, pos_seed);
            let (mut px, mut py) = ([0f32; LANES], [0f32; LANES]);
            for k in 0..LANES {
                let [ux, uy] = offsets[k];
                px[k] = x as f32 + 0.5 + sampler::tent(ux);
                py[k] = y as f32 + 0.5 + sampler::tent(uy);
            }
            let dirs = view.cam.directions(&px, &py);
            for (i, (u, light)) in light_u.iter_mut().zip(&self.world.settings().lights).enumerate() {
                // A point light direction needs no random numbers.
                if light.angular_radius > 0.0 {
                    *u = pattern.samples(first, seed(2 + i as u64));
                }
            }
            let sky = if self.world.settings().ambient_occlusion {
                pattern.samples(first, sky_seed)
            } else {
                [[0.0; 2]; LANES]
            };
            let dims = PacketDims { sky, lights: light_u };
            self.world.sample_packet(view, (x, y), &dirs, lanes, &dims, rays, batch);
        }
        Some(first_sample)
    }
}

#[cfg(test)]
mod tests {
    use super::most_hit;

    #[test]
    fn most_hit_takes_the_commonest_and_the_lowest_on_a_tie() {
        assert_eq!(most_hit(&mut []), None);
        assert_eq!(most_hit(&mut [7]), Some(7));
        assert_eq!(most_hit(&mut [9, 3, 9, 3, 5, 9]), Some(9));
        assert_eq!(most_hit(&mut [9, 3, 5, 3, 9]), Some(3));
    }
}
