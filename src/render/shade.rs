//! Shading for a product-turntable look: two-sided Lambert, a key light with
//! (soft) shadows, a uniform sky with ambient occlusion, and the ground's
//! light as sky rays from the mesh see it.
//!
//! Radiance is linear RGB. Each camera sample's surface (found by
//! [`World`]) gets one shadow ray per light towards a point on the light's
//! disc and (with ambient occlusion) one cosine-distributed sky ray; its
//! radiance is `albedo · (Σ E_i cos θ_i V_i / π + L_sky V_sky)` (Lambert,
//! with the sky term the one-sample cosine-weighted estimate of
//! `∫ L_sky V cos/π`).

use super::accel::light_grid::CellGroups;
use super::accel::wide::WideAccel;
use super::accel::{LANES, RayPacket};
use super::sampler::Cmj;
use super::settings::{Light, RenderSettings};
use super::warp::{cosine_hemisphere, sample_cone};
use super::world::{RAY_OFFSET_REL, Surface, World};
use glam::Vec3A;
use std::f32::consts::PI;

/// Rays towards a light with an extent that [`Shading::point_radiance`]
/// traces before it decides whether a point lies in a penumbra: a pattern
/// of their own, stratified 4 × 4 over the disc, so that an occluder over a
/// sixteenth of it shows.
const PENUMBRA_PROBE: u32 = 16;
/// The first sample dimension of the probes' patterns (one per light),
/// apart from the sky's (1) and the lights' (2 on).
const PROBE_DIMENSION: u64 = 1 << 20;

/// The lights, the sky and what the samples keep for the passes.
pub struct Shading {
    lights: Vec<Light>,
    sky: Vec3A,
    ambient_occlusion: bool,
    /// Radiance of the ground as seen by sky rays from the mesh (lit, unshadowed).
    ground_radiance: Vec3A,
    /// Whether samples keep what the compositing passes need ([`Shading::facts`]).
    passes: bool,
}

/// Radiance per unit albedo by its source: the lights' share and the sky's
/// (with the ground's light that sky rays meet).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Parts {
    pub lights: Vec3A,
    pub sky: Vec3A,
}

impl std::ops::Sub for Parts {
    type Output = Parts;
    fn sub(self, o: Parts) -> Parts {
        Parts {
            lights: self.lights - o.lights,
            sky: self.sky - o.sky,
        }
    }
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

/// How far a pixel's samples spread: their premultiplied radiance's lowest
/// and highest value per channel, and their coverage's spread.
#[derive(Clone, Copy, Debug)]
pub struct SampleRange {
    pub low: Vec3A,
    pub high: Vec3A,
    pub alpha: f32,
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
    pub(super) fn new(lights: usize) -> ShadingBatch {
        ShadingBatch {
            deferred: (0..lights).map(|_| Deferred::default()).collect(),
            ..ShadingBatch::default()
        }
    }

    /// How many samples the batch holds.
    pub(super) fn len(&self) -> usize {
        self.samples.len()
    }

    /// Keep only its first `len` samples, shaded with no ray waiting
    /// ([`Shading::shade_known`]).
    pub(super) fn truncate(&mut self, len: usize) {
        self.samples.truncate(len);
        self.cosines.truncate(len * self.deferred.len());
        self.extras.truncate(len);
    }

    /// Empty it, keeping the buffers.
    pub(super) fn clear(&mut self) {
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

impl Shading {
    /// The shading `settings` give, for the mesh and ground of `world`.
    pub fn new(settings: &RenderSettings) -> Shading {
        let sky = Vec3A::from(settings.sky);
        let sun: Vec3A = settings
            .lights
            .iter()
            .map(|l| Vec3A::from(l.irradiance) * l.direction[1].max(0.0) / PI)
            .sum();
        Shading {
            lights: settings.lights.clone(),
            sky,
            ambient_occlusion: settings.ambient_occlusion,
            ground_radiance: Vec3A::from(settings.ground_color) * (sky + sun),
            passes: false,
        }
    }

    /// Make samples keep (or not) what [`Shading::facts`] gives; off by
    /// default, since beauty alone needs none of it.
    pub fn keep_passes(&mut self, on: bool) {
        self.passes = on;
    }

    /// Whether samples keep what the passes need.
    pub fn passes(&self) -> bool {
        self.passes
    }

    /// The lights.
    pub(super) fn lights(&self) -> &[Light] {
        &self.lights
    }

    /// How many lights there are.
    pub fn light_count(&self) -> usize {
        self.lights.len()
    }

    /// Whether light `i` has an extent (so its shadow rays need random numbers).
    pub(super) fn light_is_soft(&self, i: usize) -> bool {
        self.lights[i].angular_radius > 0.0
    }

    /// Whether sky rays are traced (else the sky is unoccluded).
    pub(super) fn ambient_occlusion(&self) -> bool {
        self.ambient_occlusion
    }

    /// Shade the first `lanes` samples' `surfaces` in `world` and add them
    /// to `batch`. Shadow rays towards lights with a grid wait in the batch
    /// for [`Shading::finish`]; the rest are traced now.
    #[inline(always)]
    pub(super) fn shade_packet(
        &self,
        world: &World,
        surfaces: &[Option<Surface>; LANES],
        lanes: usize,
        dims: &PacketDims,
        rays: &mut RayCounts,
        batch: &mut ShadingBatch,
    ) {
        let first = batch.samples.len();
        let n_lights = self.lights.len();
        batch.cosines.resize((first + lanes) * n_lights, 0.0);
        let mut open_irradiance = [Vec3A::ZERO; LANES];
        for (i, (light, u)) in self.lights.iter().zip(dims.lights).enumerate() {
            let mut shadow = RayPacket::default();
            let mut cosines = [0.0f32; LANES];
            for (k, s) in surfaces.iter().enumerate() {
                let Some(s) = s else { continue };
                let d = sample_cone(Vec3A::from(light.direction), light.angular_radius, u[k]);
                let cos = s.ns.dot(d);
                let from = world.offset(s);
                // Light from behind the geometric surface, or from under the
                // ground, never reaches it.
                if cos > 0.0 && s.ng.dot(d) > 0.0 && world.ground_t(from, d).is_none() {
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
            let occluded = if world.light_grid(i).is_some() {
                // Traced with the rest of the batch's rays towards this light.
                let deferred = &mut batch.deferred[i];
                for (k, &cos) in cosines.iter().enumerate().take(lanes) {
                    if cos > 0.0 {
                        deferred.samples.push((first + k) as u32);
                        deferred
                            .origins
                            .push(world.offset(surfaces[k].as_ref().expect("lit lanes have a surface")));
                    }
                }
                0
            } else {
                world.occluded_packet(&shadow)
            };
            for (k, &cos) in cosines.iter().enumerate().take(lanes) {
                if occluded & (1 << k) == 0 {
                    batch.cosines[(first + k) * n_lights + i] = cos;
                }
            }
        }
        let sky = self.sky_radiance(world, surfaces, &dims.sky, rays);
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
    /// [`Shading::sample`] gives each of its samples.
    pub(super) fn finish(&self, world: &World, batch: &mut ShadingBatch) {
        let n_lights = self.lights.len();
        let ShadingBatch {
            cosines,
            deferred,
            groups,
            occluded,
            ..
        } = batch;
        for (i, rays) in deferred.iter_mut().enumerate() {
            let Some(grid) = world.light_grid(i) else { continue };
            occluded.resize(rays.origins.len(), false);
            grid.occluded_many(&world.accel, &rays.origins, groups, occluded);
            for (&sample, &blocked) in rays.samples.iter().zip(occluded.iter()) {
                if blocked {
                    cosines[sample as usize * n_lights + i] = 0.0;
                }
            }
            rays.samples.clear();
            rays.origins.clear();
        }
    }

    /// The irradiance from the lights at sample `j` of a finished `batch`:
    /// `Σ E_i cos θ_i` over the lights whose shadow ray got through.
    #[inline(always)]
    fn irradiance(&self, batch: &ShadingBatch, j: usize) -> Vec3A {
        let n_lights = self.lights.len();
        let mut irradiance = Vec3A::ZERO;
        for (light, &cos) in self.lights.iter().zip(&batch.cosines[j * n_lights..(j + 1) * n_lights]) {
            if cos > 0.0 {
                irradiance += Vec3A::from(light.irradiance) * cos;
            }
        }
        irradiance
    }

    /// Sample `j` of a finished `batch`.
    #[inline(always)]
    pub(super) fn sample(&self, batch: &ShadingBatch, j: usize) -> Sample {
        let Some(s) = batch.samples[j] else {
            return Sample {
                depth: f32::INFINITY,
                ..Sample::default()
            };
        };
        // Lambert: radiance = albedo/π · irradiance; the sky term is the
        // cosine-weighted estimate of albedo · ∫ L_sky V cos/π.
        Sample {
            color: s.albedo * (self.irradiance(batch, j) / PI + s.sky) * s.weight,
            alpha: s.weight,
            depth: s.depth,
        }
    }

    /// What the passes need of sample `j` of a finished `batch` (`None`
    /// where it sees nothing); only for shading that keeps passes.
    pub(super) fn facts(&self, batch: &ShadingBatch, j: usize) -> Option<SampleFacts> {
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
        // The ground's albedo cancels: lit / unshadowed radiance. Its
        // unoccluded sky estimate is the sky itself (cosine-weighted mean
        // of a uniform sky).
        let lit = self.irradiance(batch, j) / PI + s.sky;
        let open = e.open_irradiance / PI + self.sky;
        let fraction = Vec3A::select(open.cmpgt(Vec3A::ZERO), lit / open, Vec3A::ONE);
        Some(SampleFacts {
            normal: e.normal,
            albedo: s.albedo,
            triangle: None,
            lit_fraction: fraction.min(Vec3A::ONE),
        })
    }

    /// The radiance per unit albedo that leaves surface point `s`, from
    /// `pattern`'s samples (`seed(d)` seeds dimension `d`), its rays traced
    /// one by one in `wide`: the estimate of
    /// `Σ_i E_i ⟨cos θ_i V_i⟩/π + ⟨L_sky V⟩` that a camera sample makes with
    /// one ray per term, here averaged over the pattern's samples (one ray
    /// for a light without extent, whose direction is fixed; outside a
    /// penumbra, a probe of `PENUMBRA_PROBE` rays).
    pub(super) fn point_radiance(
        &self,
        world: &World,
        wide: &WideAccel,
        s: &Surface,
        pattern: &Cmj,
        seed: impl Fn(u64) -> u32,
        rays: &mut RayCounts,
    ) -> Parts {
        let n = pattern.len();
        let from = world.offset(s);
        let mut lit = Vec3A::ZERO;
        // The light's term from `count` rays of `pattern` (seeded by
        // dimension `dim`): the mean cosine over the rays that get through,
        // and how many of them do.
        let light_term = |light: &Light, pattern: &Cmj, count: u32, dim: u64, rays: &mut RayCounts| {
            let (mut sum, mut open) = (0.0f32, 0u32);
            for first in (0..count).step_by(LANES) {
                let u = pattern.samples(first, seed(dim));
                for &uk in u.iter().take(LANES.min((count - first) as usize)) {
                    let d = sample_cone(Vec3A::from(light.direction), light.angular_radius, uk);
                    let cos = s.ns.dot(d);
                    if cos > 0.0 && s.ng.dot(d) > 0.0 && world.ground_t(from, d).is_none() {
                        rays.shadow += 1;
                        if !wide.occluded(from, d, 0.0, f32::INFINITY) {
                            sum += cos;
                            open += 1;
                        }
                    }
                }
            }
            (sum / count as f32, open)
        };
        let probe = Cmj::new(PENUMBRA_PROBE);
        for (i, light) in self.lights.iter().enumerate() {
            let term = if light.angular_radius == 0.0 {
                light_term(light, pattern, 1, 2 + i as u64, rays).0
            } else {
                // A stratified probe first: when its rays all agree (all
                // blocked or all through), the point lies outside any
                // penumbra and the probe's mean stands.
                let (mean, open) = light_term(light, &probe, PENUMBRA_PROBE, PROBE_DIMENSION + i as u64, rays);
                if open == 0 || open == PENUMBRA_PROBE {
                    mean
                } else {
                    light_term(light, pattern, n, 2 + i as u64, rays).0
                }
            };
            lit += Vec3A::from(light.irradiance) * term;
        }
        let sky = if !self.ambient_occlusion {
            self.sky
        } else if let Some(sky) = self.ground_sky(world, wide, s, from, n, &seed, rays) {
            sky
        } else {
            let mut sum = Vec3A::ZERO;
            for first in (0..n).step_by(LANES) {
                let u = pattern.samples(first, seed(1));
                for &uk in u.iter().take(LANES.min((n - first) as usize)) {
                    let d = cosine_hemisphere(s.ns, uk);
                    rays.sky += 1;
                    if !wide.occluded(from, d, 0.0, f32::INFINITY) {
                        sum += if world.ground_t(from, d).is_some() {
                            self.ground_radiance
                        } else {
                            self.sky
                        };
                    }
                }
            }
            sum / n as f32
        };
        Parts { lights: lit / PI, sky }
    }

    /// The sky's term at ground point `s` (its rays leaving from `from`),
    /// whose only occluder is the mesh, from rays inside the cone of the
    /// mesh's bounding sphere (radius `r` about the origin) alone: with `α`
    /// the cone's half-angle and `w = 2(1 − cos α)` its solid angle over
    /// `π`, the share of the cosine-weighted sky that the mesh hides is
    /// `w · E[V_hidden cos θ]` over directions uniform in the cone. Its
    /// variance is at most `p(w − p)/m` for `m` rays and a hidden share
    /// `p`, against `p(1 − p)/n` for `n` cosine-distributed rays over the
    /// whole sky, so `m = n·w` rays (rounded up to whole packets) do as
    /// well. `None` where the cone is too wide to gain (`w ≥ 1`, the point
    /// within about 1.15 r of the origin) or `s` is not on the ground.
    #[allow(clippy::too_many_arguments)]
    fn ground_sky(
        &self,
        world: &World,
        wide: &WideAccel,
        s: &Surface,
        from: Vec3A,
        n: u32,
        seed: &impl Fn(u64) -> u32,
        rays: &mut RayCounts,
    ) -> Option<Vec3A> {
        if !world.on_ground(s) {
            return None;
        }
        let r = world.bounding_radius() * (1.0 + RAY_OFFSET_REL);
        let distance = from.length();
        if distance <= r {
            return None;
        }
        let sin = r / distance;
        let cos = (1.0 - sin * sin).max(0.0).sqrt();
        let w = 2.0 * (1.0 - cos);
        if w >= 1.0 {
            return None;
        }
        let (axis, half_angle) = (-from / distance, sin.asin());
        let m = ((n as f32 * w).ceil() as u32).next_multiple_of(LANES as u32).min(n);
        let pattern = Cmj::new(m);
        let mut hidden = 0.0f32;
        for first in (0..m).step_by(LANES) {
            let u = pattern.samples(first, seed(1));
            for &uk in u.iter().take(LANES.min((m - first) as usize)) {
                let d = sample_cone(axis, half_angle, uk);
                let cos_theta = s.ns.dot(d);
                if cos_theta > 0.0 {
                    rays.sky += 1;
                    if wide.occluded(from, d, 0.0, f32::INFINITY) {
                        hidden += cos_theta;
                    }
                }
            }
        }
        Some(self.sky * (1.0 - (w * hidden / m as f32).min(1.0)))
    }

    /// Add the first `lanes` samples' `surfaces` to `batch` with the
    /// radiance per unit albedo `radiance(surface)` (a cache's), tracing no
    /// ray.
    #[inline(always)]
    pub(super) fn shade_known(
        &self,
        surfaces: &[Option<Surface>; LANES],
        lanes: usize,
        radiance: impl Fn(&Surface) -> Vec3A,
        batch: &mut ShadingBatch,
    ) {
        let n_lights = self.lights.len();
        batch.cosines.resize((batch.samples.len() + lanes) * n_lights, 0.0);
        for s in surfaces.iter().take(lanes) {
            batch.samples.push(s.map(|s| Lit {
                albedo: s.albedo,
                sky: radiance(&s),
                weight: s.weight,
                depth: s.depth,
            }));
        }
        if self.passes {
            for s in surfaces.iter().take(lanes) {
                batch.extras.push(s.map_or_else(Extra::default, |s| Extra {
                    normal: s.ns,
                    triangle: s.triangle,
                    open_irradiance: self.open_irradiance(&s),
                }));
            }
        }
    }

    /// The range of the samples from `first` on of `batch`, shaded with no
    /// ray waiting ([`Shading::shade_known`]).
    pub(super) fn sample_range(&self, batch: &ShadingBatch, first: usize) -> SampleRange {
        let (mut low, mut high) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
        let (mut alpha_low, mut alpha_high) = (f32::INFINITY, f32::NEG_INFINITY);
        for j in first..batch.len() {
            let s = self.sample(batch, j);
            low = low.min(s.color);
            high = high.max(s.color);
            alpha_low = alpha_low.min(s.alpha);
            alpha_high = alpha_high.max(s.alpha);
        }
        SampleRange {
            low,
            high,
            alpha: alpha_high - alpha_low,
        }
    }

    /// The radiance per unit albedo at `s` were nothing in the way of the
    /// lights' centres and the sky.
    pub(super) fn open_radiance(&self, s: &Surface) -> Parts {
        Parts {
            lights: self.open_irradiance(s) / PI,
            sky: self.sky,
        }
    }

    /// The irradiance from the lights' centres at `s` were nothing in the way.
    fn open_irradiance(&self, s: &Surface) -> Vec3A {
        self.lights
            .iter()
            .map(|l| {
                let d = Vec3A::from(l.direction);
                let cos = s.ns.dot(d);
                if cos > 0.0 && s.ng.dot(d) > 0.0 {
                    Vec3A::from(l.irradiance) * cos
                } else {
                    Vec3A::ZERO
                }
            })
            .sum()
    }

    /// Per lane, the sky radiance arriving at the surface along one
    /// cosine-distributed direction about its normal (the sky ray, traced
    /// as a packet); the unoccluded sky without ambient occlusion.
    #[inline(always)]
    fn sky_radiance(
        &self,
        world: &World,
        surfaces: &[Option<Surface>; LANES],
        u: &[[f32; 2]; LANES],
        rays: &mut RayCounts,
    ) -> [Vec3A; LANES] {
        if !self.ambient_occlusion {
            return [self.sky; LANES];
        }
        let mut packet = RayPacket::default();
        let mut to_ground = 0u32;
        for (k, s) in surfaces.iter().enumerate() {
            let Some(s) = s else { continue };
            let (from, d) = (world.offset(s), cosine_hemisphere(s.ns, u[k]));
            packet.set(k, from, d, 0.0, f32::INFINITY);
            to_ground |= u32::from(world.ground_t(from, d).is_some()) << k;
            rays.sky += 1;
        }
        let occluded = world.occluded_packet(&packet);
        std::array::from_fn(|k| match (occluded >> k & 1, to_ground >> k & 1) {
            (1, _) => Vec3A::ZERO,
            (_, 1) => self.ground_radiance,
            _ => self.sky,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SKY: [f32; 3] = [0.2, 0.3, 0.4];

    /// A ground point's sky from rays in the cone of the mesh's bounding
    /// sphere agrees with 16384 stratified cosine rays over the whole sky,
    /// from 1.3 to 6 bounding radii off (the bunny hides 5 % to 0.1 % of
    /// it), with fewer rays the farther it lies.
    #[test]
    fn the_grounds_cone_sees_the_sky_the_whole_hemisphere_sees() {
        use crate::render::accel::Accel;
        use crate::render::sampler::pattern_seed;
        let mut settings = shading_settings();
        settings.lights.clear();
        let mesh = crate::mesh::bundled_bunny();
        let (accel, _) = Accel::build(mesh.triangles());
        let world = World::new(mesh, accel, &settings);
        let wide = WideAccel::build(world.mesh.triangles());
        let shading = Shading::new(&settings);
        let r = world.bounding_radius();
        let n = 16384;
        let side = 128;
        for (distance, azimuth) in [(1.3, 0.3f32), (2.0, 2.0), (3.0, 4.0), (6.0, 5.5)] {
            let (x, z) = (distance * r * azimuth.cos(), distance * r * azimuth.sin());
            let s = world.ground_surface(x, z).expect("a ground");
            let from = world.offset(&s);
            let mut rays = RayCounts::default();
            let seed = |d| pattern_seed(7, 11, d);
            let cone = shading
                .ground_sky(&world, &wide, &s, from, n, &seed, &mut rays)
                .expect("outside the cone's reach");
            let open = (0..side * side)
                .filter(|&k| {
                    let u = [
                        ((k % side) as f32 + 0.5) / side as f32,
                        ((k / side) as f32 + 0.5) / side as f32,
                    ];
                    !wide.occluded(from, cosine_hemisphere(s.ns, u), 0.0, f32::INFINITY)
                })
                .count();
            // The shares of the sky that the bunny hides, by each estimate:
            // within a tenth of each other, or 5e-4 where it hides almost nothing.
            let whole = 1.0 - open as f32 / (side * side) as f32;
            let hidden = 1.0 - cone.x / SKY[0];
            assert!(
                (hidden - whole).abs() < 0.1 * whole + 5e-4,
                "{distance} radii: the cone's rays hide {hidden}, the whole sky's {whole}"
            );
            assert!(whole > 5e-4, "{distance} radii: the bunny hides some sky ({whole})");
            assert!(rays.sky < n as u64 / 2, "{distance} radii: {} rays", rays.sky);
        }
    }

    /// Shading under two lights: a white one from straight above and a red
    /// one from the side.
    fn shading() -> Shading {
        let mut s = Shading::new(&shading_settings());
        s.keep_passes(true);
        s
    }

    /// The settings of [`shading`].
    fn shading_settings() -> RenderSettings {
        let light = |direction: [f32; 3], irradiance: [f32; 3]| Light {
            direction,
            irradiance,
            angular_radius: 0.0,
        };
        RenderSettings {
            width: 1,
            height: 1,
            fov_y: 1.0,
            samples: 1,
            seed: 0,
            sky: SKY,
            ambient_occlusion: true,
            ground: true,
            ground_color: [0.5; 3],
            lights: vec![
                light([0.0, 1.0, 0.0], [2.0; 3]),
                light([1.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
            ],
            estimator: Default::default(),
        }
    }

    /// A batch of one sample with `albedo`, the sky `sky` reaching it, and
    /// per light the cosine of its shadow ray (0: blocked or facing away).
    fn batch(albedo: Vec3A, sky: Vec3A, cosines: [f32; 2], extra: Extra) -> ShadingBatch {
        let mut b = ShadingBatch::new(2);
        b.samples.push(Some(Lit {
            albedo,
            sky,
            weight: 0.5,
            depth: 3.0,
        }));
        b.cosines.extend(cosines);
        b.extras.push(extra);
        b
    }

    #[test]
    fn a_sample_is_lambert_under_the_lights_that_reach_it_and_its_sky() {
        let s = shading();
        let albedo = Vec3A::new(0.5, 0.6, 0.7);
        let sky = Vec3A::from(SKY);
        let b = batch(albedo, sky, [0.5, 0.0], Extra::default());
        let got = s.sample(&b, 0);
        // Only the white light (E = 2, cos 0.5) gets through; weight 0.5 premultiplies.
        let want = albedo * (Vec3A::splat(2.0 * 0.5) / PI + sky) * 0.5;
        assert!((got.color - want).abs().max_element() < 1e-7, "{} vs {want}", got.color);
        assert_eq!((got.alpha, got.depth), (0.5, 3.0));
        // A sample that sees nothing is empty and infinitely far.
        let mut empty = ShadingBatch::new(2);
        empty.samples.push(None);
        let nothing = s.sample(&empty, 0);
        assert_eq!(
            (nothing.color, nothing.alpha, nothing.depth),
            (Vec3A::ZERO, 0.0, f32::INFINITY)
        );
    }

    #[test]
    fn the_ground_reports_the_share_of_its_light_that_arrives() {
        let s = shading();
        let ground = Vec3A::splat(0.5);
        // Both lights would reach it (open irradiance: white 2·1, red 1·0.5),
        // the white one is blocked, and its sky is unoccluded.
        let open = Vec3A::splat(2.0) + Vec3A::new(1.0, 0.0, 0.0) * 0.5;
        let extra = Extra {
            normal: Vec3A::Y,
            triangle: u32::MAX,
            open_irradiance: open,
        };
        let b = batch(ground, Vec3A::from(SKY), [0.0, 0.5], extra);
        let facts = s.facts(&b, 0).unwrap();
        assert_eq!(facts.triangle, None);
        let lit = Vec3A::new(0.5, 0.0, 0.0) / PI + Vec3A::from(SKY);
        let want = lit / (open / PI + Vec3A::from(SKY));
        assert!(
            (facts.lit_fraction - want).abs().max_element() < 1e-6,
            "{}",
            facts.lit_fraction
        );
        // On the mesh the fraction is 1 and the triangle is named.
        let mesh = Extra { triangle: 7, ..extra };
        let facts = s.facts(&batch(ground, Vec3A::ZERO, [0.0, 0.0], mesh), 0).unwrap();
        assert_eq!((facts.triangle, facts.lit_fraction), (Some(7), Vec3A::ONE));
    }

    #[test]
    fn sky_rays_that_reach_the_ground_see_it_lit_and_unshadowed() {
        // The ground's albedo times the sky and the lights' irradiance on a
        // level surface (the red light lies in the horizon: none of it).
        let want = Vec3A::splat(0.5) * (Vec3A::from(SKY) + Vec3A::splat(2.0) / PI);
        assert!((shading().ground_radiance - want).abs().max_element() < 1e-7);
    }
}
