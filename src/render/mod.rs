//! The CPU ray tracer: a static mesh in an obvhs BVH built once per run,
//! rendered frame by frame with rayon over tiles. In pbrt's shape:
//!
//! - [`Renderer`] (this file): the mesh's world, built once, and the frame loop's entry;
//! - `integrator`: the pixel loop and how many samples a pixel gets;
//! - `film`: the frame image ([`FrameImage`]) and its passes ([`PassPixel`]);
//! - `world`: geometry (mesh, BVH, ground) and which engine answers a ray;
//! - `shade`: Lambert shading under the lights and the sky;
//! - [`accel`]: the BVH, ray packets, screen bins and light grids;
//! - [`camera`], `sampler`, `warp`: rays, sample patterns, and their mappings;
//! - [`settings`], [`memory`]: what a render is asked, and whether it fits;
//! - `throughput`: the ray rates `flyby bench` prints.

/// `$vis fn $name(&self, args…) -> R`, which runs the `#[inline(always)]`
/// method `$any` (same arguments) compiled for AVX2 (in `$avx2`) when
/// [`use_avx2`] says so, and as built otherwise. The hot loops are
/// lane-parallel, and both builds give the same bits: every operation is
/// exactly rounded, and `avx2` enables no fused multiply-add.
macro_rules! avx2_dispatch {
    ($(#[$meta:meta])* $vis:vis fn $name:ident / $avx2:ident => $any:ident(&$self:ident $(, $arg:ident: $ty:ty)*) -> $ret:ty) => {
        $(#[$meta])*
        $vis fn $name(&$self $(, $arg: $ty)*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            if crate::render::use_avx2() {
                // SAFETY: use_avx2() checked that the CPU has AVX2.
                return unsafe { $self.$avx2($($arg),*) };
            }
            $self.$any($($arg),*)
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        fn $avx2(&$self $(, $arg: $ty)*) -> $ret {
            $self.$any($($arg),*)
        }
    };
}

pub mod accel;
mod cache;
pub mod camera;
mod film;
mod integrator;
pub mod memory;
mod sampler;
pub mod settings;
mod shade;
mod throughput;
mod warp;
mod world;

use crate::mesh::Mesh;
use crate::path::CameraPose;
use accel::screen_bins::ScreenBins;
use cache::ShadingCache;
pub use cache::{CacheFileError, CacheFingerprint, check_cache_file, is_cache_file};
use camera::PinholeCamera;
pub use film::{FrameImage, PassPixel};
use integrator::Integrator;
pub use settings::{Estimator, Light, MAX_IMAGE_SIDE, RenderSettings};
pub use shade::RayCounts;
use shade::Shading;
use std::time::Duration;
pub use throughput::RayRates;
use world::World;
pub use world::surface_reach;

/// Set by [`use_baseline_simd`].
static BASELINE_ONLY: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Run the baseline (SSE2) builds of the hot loops even where the CPU has
/// AVX2, to check that both give the same bits. Call it before rendering.
pub fn use_baseline_simd() {
    BASELINE_ONLY.store(true, std::sync::atomic::Ordering::Relaxed);
}

/// Whether the AVX2 builds of the hot loops run: when the CPU has AVX2 and
/// [`use_baseline_simd`] was not called.
#[cfg(target_arch = "x86_64")]
pub(crate) fn use_avx2() -> bool {
    std::is_x86_feature_detected!("avx2") && !BASELINE_ONLY.load(std::sync::atomic::Ordering::Relaxed)
}

/// What a frame's camera samples need: the camera, the frame's screen
/// bins when the frame has them (else the BVH answers), and the shading
/// cache with the cached estimator.
#[derive(Clone, Copy)]
struct FrameView<'a> {
    /// The frame's camera.
    cam: &'a PinholeCamera,
    /// The frame's screen bins, when it has them.
    bins: Option<&'a ScreenBins>,
    /// The sequence's shading cache, with the cached estimator.
    cache: Option<&'a ShadingCache>,
}

/// The renderer of one mesh: its BVH, built once, and the frame settings; renders frames from camera poses.
pub struct Renderer {
    /// The mesh, its BVH and its surroundings.
    world: World,
    /// How long the BVH build took.
    pub build_time: Duration,
    shading: Shading,
    integrator: Integrator,
    settings: RenderSettings,
    /// The last frame's screen bins, whose buffers the next frame reuses.
    recycled_bins: std::sync::Mutex<Option<ScreenBins>>,
    /// With the cached estimator, the sequence's shading cache.
    cache: std::sync::OnceLock<ShadingCache>,
}

impl Renderer {
    /// Build the BVH of `mesh` (once) for rendering frames with `settings`.
    pub fn new(mesh: Mesh, settings: RenderSettings) -> Renderer {
        let (accel, build_time) = accel::Accel::build(mesh.triangles());
        let world = World::new(mesh, accel, &settings);
        Renderer {
            world,
            build_time,
            shading: Shading::new(&settings),
            integrator: Integrator::new(&settings),
            settings,
            recycled_bins: std::sync::Mutex::new(None),
            cache: std::sync::OnceLock::new(),
        }
    }

    /// Plan the shading cache (with the cached estimator) for a sequence
    /// seen from `poses`: all its frames' poses, or a sample of them along
    /// the path. Frames rendered before share one planned from their own
    /// pose; the cache's values depend on the poses it was planned with, so
    /// the same sequence's renders plan it with the same poses, before their
    /// first frame (once a cache exists, this call leaves it as it is).
    pub fn plan_cache(&self, poses: &[CameraPose]) {
        if self.settings.estimator == Estimator::Cached && !poses.is_empty() {
            let cams: Vec<PinholeCamera> = poses.iter().map(|&p| self.camera(p)).collect();
            let _ = self.cache.set(ShadingCache::plan(
                &self.world,
                &self.shading,
                &cams,
                self.settings.seed,
            ));
        }
    }

    /// Whether frames shade from a cache (the cached estimator).
    pub fn caches_shading(&self) -> bool {
        self.settings.estimator == Estimator::Cached
    }

    /// Bake the cache's points that the camera at `pose` sees through its
    /// pixel centres, in parallel on the current rayon pool, so that its
    /// frame finds them ready (what only off-centre samples see is baked
    /// when the frame needs it). Nothing to do with the brute-force estimator.
    pub fn bake(&self, pose: CameraPose) {
        if let Some(cache) = self.active_cache(Some(pose)) {
            cache.bake(&self.world, &self.shading, &self.camera(pose));
        }
    }

    /// The shading cache's values baked so far as the bytes of a cache
    /// file whose header names `source`; `None` without a cache (the
    /// brute-force estimator, or before [`Renderer::plan_cache`]).
    pub fn cache_file(&self, source: &str) -> Option<Vec<u8>> {
        let cache = self.cache.get()?;
        Some(cache.to_bytes(cache.fingerprint(&self.world, &self.shading_key()), source))
    }

    /// Fill the shading cache planned by [`Renderer::plan_cache`] with the
    /// values of a cache file; how many points it held. Frames rendered
    /// after are identical to frames rendered without it: a file baked for
    /// other geometry, shading, plan or flyby version is refused whole.
    pub fn load_cache_file(&self, bytes: &[u8]) -> Result<usize, CacheFileError> {
        let cache = self.cache.get().ok_or(CacheFileError::Unused)?;
        cache.load(bytes, &cache.fingerprint(&self.world, &self.shading_key()))
    }

    /// The settings the cache's values depend on, every float exactly
    /// (Debug prints the shortest form that reads back the same).
    fn shading_key(&self) -> String {
        let s = &self.settings;
        format!(
            "seed {:?} sky {:?} occlusion {:?} ground {:?} {:?} lights {:?}",
            s.seed, s.sky, s.ambient_occlusion, s.ground, s.ground_color, s.lights
        )
    }

    /// The rays traced for the shading cache so far, and its points.
    pub fn cache_stats(&self) -> Option<(RayCounts, usize)> {
        self.cache.get().map(|c| (c.rays(), c.baked_points()))
    }

    /// With the cached estimator, the cache (planned from `pose` if no
    /// sequence planned it).
    fn active_cache(&self, pose: Option<CameraPose>) -> Option<&ShadingCache> {
        if self.settings.estimator != Estimator::Cached {
            return None;
        }
        let pose = pose?;
        Some(
            self.cache.get_or_init(|| {
                ShadingCache::plan(&self.world, &self.shading, &[self.camera(pose)], self.settings.seed)
            }),
        )
    }

    /// Make the frames carry their compositing passes ([`FrameImage::passes`]) or not.
    pub fn keep_passes(&mut self, on: bool) {
        self.shading.keep_passes(on);
    }

    /// The settings the frames are rendered with.
    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// The mesh as this renderer holds it.
    pub fn mesh(&self) -> &Mesh {
        &self.world.mesh
    }

    /// Whether an eye at `eye` sees point `p` of mesh triangle `triangle`:
    /// the first surface along the ray towards it is that point (to 1e-4
    /// of its distance), and no ground lies between.
    pub fn sees(&self, eye: glam::Vec3A, p: glam::Vec3A, triangle: u32) -> bool {
        self.world.sees(eye, p, triangle)
    }

    /// The mesh back, for a next renderer without a copy.
    pub fn into_mesh(self) -> Mesh {
        self.world.mesh
    }

    /// The pinhole camera of `pose` for this renderer's frames.
    pub fn camera(&self, pose: CameraPose) -> PinholeCamera {
        let s = &self.settings;
        PinholeCamera::new(pose, s.fov_y, s.width, s.height)
    }

    /// Render frame number `frame` (which seeds its samples) from `pose`, in
    /// parallel on the current rayon pool.
    pub fn render(&self, frame: usize, pose: CameraPose) -> (FrameImage, RayCounts) {
        let cam = self.camera(pose);
        let recycled = self.recycled_bins.lock().ok().and_then(|mut b| b.take());
        let bins = ScreenBins::build(&self.world.accel, &cam, self.world.bounding_radius(), recycled);
        let cache = self.active_cache(Some(pose));
        let out = self.integrator.render(
            &self.world,
            &self.shading,
            frame,
            FrameView {
                cam: &cam,
                bins: bins.as_ref(),
                cache,
            },
        );
        if let Ok(mut slot) = self.recycled_bins.lock() {
            *slot = bins;
        }
        out
    }
}
