//! Shading for a product-turntable look: two-sided Lambert, a key light with
//! (soft) shadows, a uniform sky with ambient occlusion, and a ground plane
//! that catches contact shadows and fades into the background.
//!
//! Radiance is linear RGB. Each camera sample traces one primary ray, one
//! shadow ray per light towards a point on the light's disc, and (with
//! ambient occlusion) one cosine-distributed sky ray.

use super::FrameView;
use super::RenderSettings;
use super::accel::{Accel, LANES, PacketHits, RayPacket};
use super::light_grid::{CellGroups, LightGrid};
use super::mesh::Mesh;
use super::warp::{cosine_hemisphere, sample_cone};
use glam::Vec3A;
use std::f32::consts::PI;

/// Offset of secondary rays from a surface, relative to the mesh's bounding
/// radius: well above f32 round-off (1e-7 relative) at the hit point, well
/// below any feature of a scanned mesh.
const RAY_OFFSET_REL: f32 = 1e-4;
/// The ground fades into the background with a Gaussian of this many
/// bounding radii around the object.
const GROUND_FADE_RADII: f32 = 3.0;
/// Where the ground's fade falls below this it counts as not there (no
/// coverage, no depth): under half an 8-bit step.
const GROUND_FADE_CUTOFF: f32 = 1.0 / 512.0;
/// The ground sits this far (relative to the bounding radius) below the
/// mesh's lowest point so that the bottom faces never coincide with it.
const GROUND_GAP_REL: f32 = 1e-3;

/// What the scene around the mesh looks like.
pub struct World {
    /// The mesh.
    pub mesh: Mesh,
    /// Its BVH.
    pub accel: Accel,
    radius: f32,
    ground_y: Option<f32>,
    settings: RenderSettings,
    /// Radiance of the ground as seen by sky rays from the mesh (lit, unshadowed).
    ground_radiance: Vec3A,
    /// Per light, the grid that answers its shadow rays when they all share
    /// one direction (a light without extent); else the BVH does.
    light_grids: Vec<Option<LightGrid>>,
    /// Whether samples keep what the compositing passes need ([`World::facts`]).
    passes: bool,
}

/// One camera sample's result.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sample {
    /// Linear RGB premultiplied by `alpha` (the background is not included).
    pub color: Vec3A,
    /// Coverage by the mesh or the (faded) ground.
    pub alpha: f32,
    /// Distance along the view axis to the nearest surface (∞ for none).
    pub depth: f32,
}

/// What the compositing passes need of a camera sample's surface.
#[derive(Clone, Copy, Debug)]
pub struct SampleFacts {
    /// The shading normal, facing the viewer (world space, unit).
    pub normal: Vec3A,
    /// Linear RGB albedo.
    pub albedo: Vec3A,
    /// The mesh triangle seen (an index into the mesh's triangles); `None`
    /// on the ground.
    pub triangle: Option<u32>,
    /// On the ground, the fraction of the light an unshadowed ground would
    /// send that arrives (per channel; 1 where the ground receives no
    /// light at all); 1 on the mesh.
    pub lit_fraction: Vec3A,
}

/// Rays traced, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayCounts {
    /// Camera rays.
    pub primary: u64,
    /// Rays towards the lights.
    pub shadow: u64,
    /// Ambient occlusion rays towards the sky.
    pub sky: u64,
}

impl std::ops::AddAssign for RayCounts {
    fn add_assign(&mut self, o: RayCounts) {
        self.primary += o.primary;
        self.shadow += o.shadow;
        self.sky += o.sky;
    }
}

/// The random numbers of a packet's samples, per lane: the sky ray's, and
/// for light `i` the point on its disc, `lights[i][lane]`.
pub struct PacketDims<'a> {
    /// Per lane, the sky ray's two numbers.
    pub sky: [[f32; 2]; LANES],
    /// Per light, per lane, the point on its disc.
    pub lights: &'a [[[f32; 2]; LANES]],
}

/// Camera samples traced up to their shadow rays towards lights with a
/// grid, which wait here to be traced together (see
/// [`LightGrid::occluded_many`]); the buffers are kept from batch to batch.
#[derive(Default)]
pub struct ShadingBatch {
    /// Per sample, in the order added, what shading needs of its surface
    /// (`None`: it sees nothing).
    samples: Vec<Option<Lit>>,
    /// Per sample and light (sample-major), the cosine at the surface of
    /// the shadow ray towards the light where that ray gets through (so
    /// far), else 0.
    cosines: Vec<f32>,
    /// Per light, the shadow rays waiting for its grid.
    deferred: Vec<Deferred>,
    groups: CellGroups,
    occluded: Vec<bool>,
    /// Per sample, when the world keeps passes, what they need beyond `samples`.
    extras: Vec<Extra>,
}

impl ShadingBatch {
    /// An empty batch for a world with `lights` lights.
    pub fn new(lights: usize) -> ShadingBatch {
        ShadingBatch {
            deferred: (0..lights).map(|_| Deferred::default()).collect(),
            ..ShadingBatch::default()
        }
    }

    /// How many samples the batch holds.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether the batch holds no samples.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Empty it, keeping the buffers.
    pub fn clear(&mut self) {
        self.samples.clear();
        self.cosines.clear();
        self.extras.clear();
    }
}

/// Shadow rays waiting for one light's grid: which sample each belongs to,
/// and where it starts.
#[derive(Default)]
struct Deferred {
    samples: Vec<u32>,
    origins: Vec<Vec3A>,
}

/// What the passes need of a sample besides [`Lit`].
#[derive(Clone, Copy, Default)]
struct Extra {
    normal: Vec3A,
    /// The triangle seen, or `u32::MAX` for the ground.
    triangle: u32,
    /// The irradiance from the lights were nothing in the way.
    open_irradiance: Vec3A,
}

/// What a sample's shading needs of its surface besides its light.
#[derive(Clone, Copy)]
struct Lit {
    albedo: Vec3A,
    sky: Vec3A,
    weight: f32,
    depth: f32,
}

/// A camera sample's visible surface point.
#[derive(Clone, Copy)]
struct Surface {
    p: Vec3A,
    /// Geometric and shading normals, both facing the viewer.
    ng: Vec3A,
    ns: Vec3A,
    albedo: Vec3A,
    /// Coverage: 1 on the mesh, the fade on the ground.
    weight: f32,
    depth: f32,
    /// The triangle seen, or `u32::MAX` for the ground.
    triangle: u32,
}

impl World {
    /// The world of `mesh` (with its BVH `accel`) lit and surrounded as `settings` say.
    pub fn new(mesh: Mesh, accel: Accel, settings: RenderSettings) -> World {
        let radius = mesh.bounding_radius();
        let ground_y = settings.ground.then(|| mesh.bounds().0.y - GROUND_GAP_REL * radius);
        let sky = Vec3A::from(settings.sky);
        let sun: Vec3A = settings
            .lights
            .iter()
            .map(|l| Vec3A::from(l.irradiance) * l.direction[1].max(0.0) / PI)
            .sum();
        let light_grids = settings
            .lights
            .iter()
            .map(|l| (l.angular_radius == 0.0).then(|| LightGrid::build(&accel, Vec3A::from(l.direction))))
            .collect();
        World {
            light_grids,
            ground_radiance: Vec3A::from(settings.ground_color) * (sky + sun),
            mesh,
            accel,
            radius,
            ground_y,
            settings,
            passes: false,
        }
    }

    /// Make samples keep (or not) what [`World::facts`] gives; off by
    /// default, since beauty alone needs none of it.
    pub fn keep_passes(&mut self, on: bool) {
        self.passes = on;
    }

    /// Whether samples keep what the passes need.
    pub fn passes(&self) -> bool {
        self.passes
    }

    /// The render settings.
    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// The mesh's bounding radius.
    pub fn bounding_radius(&self) -> f32 {
        self.radius
    }

    /// Trace the first `lanes` camera samples of pixel `(x, y)` from the
    /// camera of `view` along the unit `dirs`, and add them to `batch`; the
    /// frame's screen bins, when it has them, answer the camera rays (with
    /// the BVH's answer). Shadow rays towards lights with a grid wait in the
    /// batch for [`World::finish`]; the rest are traced now.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn sample_packet(
        &self,
        view: FrameView,
        (x, y): (u32, u32),
        dirs: &[Vec3A; LANES],
        lanes: usize,
        dims: &PacketDims,
        rays: &mut RayCounts,
        batch: &mut ShadingBatch,
    ) {
        let (origin, forward) = (view.cam.origin, view.cam.forward());
        let mut primary = RayPacket::default();
        for (k, d) in dirs.iter().enumerate().take(lanes) {
            primary.set(k, origin, *d, 0.0, f32::INFINITY);
        }
        rays.primary += lanes as u64;
        let hits = match view.bins {
            Some(bins) => bins.closest_packet(&self.accel, x, y, &mut primary),
            None => self.accel.closest_packet(&primary),
        };
        // A loop rather than `array::from_fn`: closures do not inherit the
        // caller's `#[target_feature]`, and the surface work is the heavy
        // part (cheap per-lane selections elsewhere may use closures).
        let mut surfaces: [Option<Surface>; LANES] = [None; LANES];
        for k in 0..lanes {
            surfaces[k] = self.surface_at(origin, dirs[k], forward, &hits, k);
        }

        let first = batch.samples.len();
        let n_lights = self.settings.lights.len();
        batch.cosines.resize((first + lanes) * n_lights, 0.0);
        let mut open_irradiance = [Vec3A::ZERO; LANES];
        for (i, (light, u)) in self.settings.lights.iter().zip(dims.lights).enumerate() {
            let mut shadow = RayPacket::default();
            let mut cosines = [0.0f32; LANES];
            for (k, s) in surfaces.iter().enumerate() {
                let Some(s) = s else { continue };
                let d = sample_cone(Vec3A::from(light.direction), light.angular_radius, u[k]);
                let cos = s.ns.dot(d);
                let from = self.offset(s);
                // Light from behind the geometric surface, or from under the
                // ground, never reaches it.
                if cos > 0.0 && s.ng.dot(d) > 0.0 && self.ground_t(from, d).is_none() {
                    shadow.set(k, from, d, 0.0, f32::INFINITY);
                    cosines[k] = cos;
                    rays.shadow += 1;
                }
            }
            if self.passes {
                for k in 0..lanes {
                    open_irradiance[k] += Vec3A::from(light.irradiance) * cosines[k];
                }
            }
            let occluded = if self.light_grids[i].is_some() {
                // Traced with the rest of the batch's rays towards this light.
                let deferred = &mut batch.deferred[i];
                for (k, &cos) in cosines.iter().enumerate().take(lanes) {
                    if cos > 0.0 {
                        deferred.samples.push((first + k) as u32);
                        deferred
                            .origins
                            .push(self.offset(surfaces[k].as_ref().expect("lit lanes have a surface")));
                    }
                }
                0
            } else {
                self.accel.occluded_packet(&shadow)
            };
            for (k, &cos) in cosines.iter().enumerate().take(lanes) {
                if occluded & (1 << k) == 0 {
                    batch.cosines[(first + k) * n_lights + i] = cos;
                }
            }
        }
        let sky = self.sky_radiance(&surfaces, &dims.sky, rays);
        for k in 0..lanes {
            batch.samples.push(surfaces[k].map(|s| Lit {
                albedo: s.albedo,
                sky: sky[k],
                weight: s.weight,
                depth: s.depth,
            }));
        }
        if self.passes {
            for k in 0..lanes {
                batch.extras.push(surfaces[k].map_or_else(Extra::default, |s| Extra {
                    normal: s.ns,
                    triangle: s.triangle,
                    open_irradiance: open_irradiance[k],
                }));
            }
        }
    }

    /// Trace the shadow rays that wait in `batch`; after this,
    /// [`World::sample`] gives each of its samples.
    pub fn finish(&self, batch: &mut ShadingBatch) {
        let n_lights = self.settings.lights.len();
        let ShadingBatch {
            cosines,
            deferred,
            groups,
            occluded,
            ..
        } = batch;
        for (i, (grid, rays)) in self.light_grids.iter().zip(deferred.iter_mut()).enumerate() {
            let Some(grid) = grid else { continue };
            occluded.resize(rays.origins.len(), false);
            grid.occluded_many(&self.accel, &rays.origins, groups, occluded);
            for (&sample, &blocked) in rays.samples.iter().zip(occluded.iter()) {
                if blocked {
                    cosines[sample as usize * n_lights + i] = 0.0;
                }
            }
            rays.samples.clear();
            rays.origins.clear();
        }
    }

    /// Sample `j` of a finished `batch`.
    #[inline(always)]
    pub fn sample(&self, batch: &ShadingBatch, j: usize) -> Sample {
        let Some(s) = batch.samples[j] else {
            return Sample {
                depth: f32::INFINITY,
                ..Sample::default()
            };
        };
        let n_lights = self.settings.lights.len();
        let mut irradiance = Vec3A::ZERO;
        for (light, &cos) in self
            .settings
            .lights
            .iter()
            .zip(&batch.cosines[j * n_lights..(j + 1) * n_lights])
        {
            if cos > 0.0 {
                irradiance += Vec3A::from(light.irradiance) * cos;
            }
        }
        // Lambert: radiance = albedo/π · irradiance; the sky term is the
        // cosine-weighted estimate of albedo · ∫ L_sky V cos/π.
        Sample {
            color: s.albedo * (irradiance / PI + s.sky) * s.weight,
            alpha: s.weight,
            depth: s.depth,
        }
    }

    /// What the passes need of sample `j` of a finished `batch` (`None`
    /// where it sees nothing); only for a world that keeps passes.
    pub fn facts(&self, batch: &ShadingBatch, j: usize) -> Option<SampleFacts> {
        let s = batch.samples[j]?;
        let e = batch.extras[j];
        if e.triangle != u32::MAX {
            return Some(SampleFacts {
                normal: e.normal,
                albedo: s.albedo,
                triangle: Some(e.triangle),
                lit_fraction: Vec3A::ONE,
            });
        }
        let n_lights = self.settings.lights.len();
        let irradiance: Vec3A = self
            .settings
            .lights
            .iter()
            .zip(&batch.cosines[j * n_lights..(j + 1) * n_lights])
            .map(|(light, &cos)| Vec3A::from(light.irradiance) * cos)
            .sum();
        // The ground's albedo cancels: lit / unshadowed radiance. Its
        // unoccluded sky estimate is the sky itself (cosine-weighted mean
        // of a uniform sky).
        let lit = irradiance / PI + s.sky;
        let open = e.open_irradiance / PI + Vec3A::from(self.settings.sky);
        let fraction = Vec3A::select(open.cmpgt(Vec3A::ZERO), lit / open, Vec3A::ONE);
        Some(SampleFacts {
            normal: e.normal,
            albedo: s.albedo,
            triangle: None,
            lit_fraction: fraction.min(Vec3A::ONE),
        })
    }

    /// Per lane, whether the shadow ray towards light `light` is blocked:
    /// by its grid where it has one (the same answer as the BVH's), else by
    /// the BVH.
    #[inline(always)]
    pub fn occluded_towards_light(&self, light: usize, packet: &RayPacket) -> u32 {
        match &self.light_grids[light] {
            Some(grid) => grid.occluded_packet(&self.accel, packet),
            None => self.accel.occluded_packet(packet),
        }
    }

    /// The grid that answers the shadow rays towards light `light`, if it has one.
    pub fn light_grid(&self, light: usize) -> Option<&LightGrid> {
        self.light_grids[light].as_ref()
    }

    /// Where a secondary ray from `s` starts: off the surface, on the viewer's side.
    #[inline(always)]
    fn offset(&self, s: &Surface) -> Vec3A {
        s.p + s.ng * (RAY_OFFSET_REL * self.radius)
    }

    /// The surface lane `k` sees: the mesh, or the ground in front of it.
    #[inline(always)]
    fn surface_at(&self, origin: Vec3A, dir: Vec3A, forward: Vec3A, hits: &PacketHits, k: usize) -> Option<Surface> {
        let mesh_t = hits.t[k];
        if let Some(t) = self.ground_t(origin, dir).filter(|&t| t < mesh_t) {
            let p = origin + dir * t;
            let fade = (-(p.x * p.x + p.z * p.z) / (GROUND_FADE_RADII * self.radius).powi(2)).exp();
            return (fade >= GROUND_FADE_CUTOFF).then(|| Surface {
                p,
                ng: Vec3A::Y,
                ns: Vec3A::Y,
                albedo: Vec3A::from(self.settings.ground_color),
                weight: fade,
                depth: dir.dot(forward) * t,
                triangle: u32::MAX,
            });
        }
        if !mesh_t.is_finite() {
            return None;
        }
        let triangle = hits.triangle[k] as usize;
        let tri = self.mesh.indices[triangle];
        let [a, b, c] = tri.map(|i| self.mesh.positions[i as usize]);
        let mut ng = (b - a).cross(c - a).normalize_or_zero();
        // Two-sided: face the viewer.
        if ng.dot(dir) > 0.0 {
            ng = -ng;
        }
        let [na, nb, nc] = tri.map(|i| self.mesh.normals[i as usize]);
        let (u, v) = (hits.uv[k].x, hits.uv[k].y);
        let mut ns = (na * (1.0 - u - v) + nb * u + nc * v).normalize_or(ng);
        if ns.dot(ng) < 0.0 {
            ns = -ns;
        }
        Some(Surface {
            p: origin + dir * mesh_t,
            ng,
            ns,
            albedo: Vec3A::from(self.mesh.palette[self.mesh.material[triangle] as usize]),
            weight: 1.0,
            depth: dir.dot(forward) * mesh_t,
            triangle: triangle as u32,
        })
    }

    #[inline(always)]
    fn ground_t(&self, origin: Vec3A, dir: Vec3A) -> Option<f32> {
        let y = self.ground_y?;
        (dir.y < 0.0 && origin.y > y).then(|| (y - origin.y) / dir.y)
    }

    /// Per lane, the sky radiance arriving at the surface along one
    /// cosine-distributed direction about its normal (the sky ray, traced
    /// as a packet); the unoccluded sky without ambient occlusion.
    #[inline(always)]
    fn sky_radiance(
        &self,
        surfaces: &[Option<Surface>; LANES],
        u: &[[f32; 2]; LANES],
        rays: &mut RayCounts,
    ) -> [Vec3A; LANES] {
        let sky = Vec3A::from(self.settings.sky);
        if !self.settings.ambient_occlusion {
            return [sky; LANES];
        }
        let mut packet = RayPacket::default();
        let mut to_ground = 0u32;
        for (k, s) in surfaces.iter().enumerate() {
            let Some(s) = s else { continue };
            let (from, d) = (self.offset(s), cosine_hemisphere(s.ns, u[k]));
            packet.set(k, from, d, 0.0, f32::INFINITY);
            to_ground |= u32::from(self.ground_t(from, d).is_some()) << k;
            rays.sky += 1;
        }
        let occluded = self.accel.occluded_packet(&packet);
        std::array::from_fn(|k| match (occluded >> k & 1, to_ground >> k & 1) {
            (1, _) => Vec3A::ZERO,
            (_, 1) => self.ground_radiance,
            _ => sky,
        })
    }
}
