//! Shading for a product-turntable look: two-sided Lambert, a key light with
//! (soft) shadows, a uniform sky with ambient occlusion, and a ground plane
//! that catches contact shadows and fades into the background.
//!
//! Radiance is linear RGB. Each camera sample traces one primary ray, one
//! shadow ray per light towards a point on the light's disc, and (with
//! ambient occlusion) one cosine-distributed sky ray.

use super::accel::Accel;
use super::mesh::Mesh;
use crate::scene::RenderSettings;
use glam::Vec3A;
use std::f32::consts::{PI, TAU};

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
    pub mesh: Mesh,
    pub accel: Accel,
    radius: f32,
    ground_y: Option<f32>,
    settings: RenderSettings,
    /// Radiance of the ground as seen by sky rays from the mesh (lit, unshadowed).
    ground_radiance: Vec3A,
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

/// Rays traced, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayCounts {
    pub primary: u64,
    pub shadow: u64,
    pub sky: u64,
}

impl std::ops::AddAssign for RayCounts {
    fn add_assign(&mut self, o: RayCounts) {
        self.primary += o.primary;
        self.shadow += o.shadow;
        self.sky += o.sky;
    }
}

/// The random numbers one sample uses: light `i` takes `lights[i]`.
pub struct SampleDims<'a> {
    pub sky: [f32; 2],
    pub lights: &'a [[f32; 2]],
}

impl World {
    pub fn new(mesh: Mesh, accel: Accel, settings: &RenderSettings) -> World {
        let radius = mesh.bounding_radius();
        let ground_y = settings
            .ground
            .then(|| mesh.bounds().0.y - GROUND_GAP_REL * radius);
        let sky = Vec3A::from(settings.sky);
        let sun: Vec3A = settings
            .lights
            .iter()
            .map(|l| Vec3A::from(l.irradiance) * l.direction[1].max(0.0) / PI)
            .sum();
        World {
            ground_radiance: Vec3A::from(settings.ground_color) * (sky + sun),
            mesh,
            accel,
            radius,
            ground_y,
            settings: settings.clone(),
        }
    }

    pub fn bounding_radius(&self) -> f32 {
        self.radius
    }

    /// Trace one camera sample from `origin` along the unit `dir`;
    /// `forward` is the camera's view axis (for depth).
    pub fn sample(
        &self,
        origin: Vec3A,
        dir: Vec3A,
        forward: Vec3A,
        dims: &SampleDims,
        rays: &mut RayCounts,
    ) -> Sample {
        rays.primary += 1;
        let mesh_hit = self.accel.closest(origin, dir, 0.0, f32::INFINITY);
        let ground = self
            .ground_t(origin, dir)
            .filter(|&t| mesh_hit.is_none_or(|h| t < h.t))
            .map(|t| {
                let p = origin + dir * t;
                (
                    t,
                    p,
                    (-(p.x * p.x + p.z * p.z) / (GROUND_FADE_RADII * self.radius).powi(2)).exp(),
                )
            });
        if let Some((t, p, fade)) = ground.filter(|g| g.2 >= GROUND_FADE_CUTOFF) {
            let albedo = Vec3A::from(self.settings.ground_color);
            let color = self.surface(p, Vec3A::Y, Vec3A::Y, albedo, dims, rays);
            return Sample {
                color: color * fade,
                alpha: fade,
                depth: dir.dot(forward) * t,
            };
        }
        let Some(hit) = mesh_hit.filter(|_| ground.is_none()) else {
            return Sample {
                depth: f32::INFINITY,
                ..Sample::default()
            };
        };
        let tri = self.mesh.indices[hit.triangle as usize];
        let [a, b, c] = tri.map(|i| self.mesh.positions[i as usize]);
        let mut ng = (b - a).cross(c - a).normalize_or_zero();
        // Two-sided: face the viewer.
        if ng.dot(dir) > 0.0 {
            ng = -ng;
        }
        let [na, nb, nc] = tri.map(|i| self.mesh.normals[i as usize]);
        let (u, v) = (hit.uv.x, hit.uv.y);
        let mut ns = (na * (1.0 - u - v) + nb * u + nc * v).normalize_or(ng);
        if ns.dot(ng) < 0.0 {
            ns = -ns;
        }
        let albedo =
            Vec3A::from(self.mesh.palette[self.mesh.material[hit.triangle as usize] as usize]);
        let p = origin + dir * hit.t;
        Sample {
            color: self.surface(p, ng, ns, albedo, dims, rays),
            alpha: 1.0,
            depth: dir.dot(forward) * hit.t,
        }
    }

    fn ground_t(&self, origin: Vec3A, dir: Vec3A) -> Option<f32> {
        let y = self.ground_y?;
        (dir.y < 0.0 && origin.y > y).then(|| (y - origin.y) / dir.y)
    }

    /// Outgoing radiance of a Lambertian point with geometric normal `ng` and
    /// shading normal `ns`, both facing the viewer.
    fn surface(
        &self,
        p: Vec3A,
        ng: Vec3A,
        ns: Vec3A,
        albedo: Vec3A,
        dims: &SampleDims,
        rays: &mut RayCounts,
    ) -> Vec3A {
        let origin = p + ng * (RAY_OFFSET_REL * self.radius);
        let mut irradiance = Vec3A::ZERO;
        for (light, u) in self.settings.lights.iter().zip(dims.lights) {
            let d = sample_cone(Vec3A::from(light.direction), light.angular_radius, *u);
            let cos = ns.dot(d);
            // Light from behind the geometric surface never reaches it.
            if cos <= 0.0 || ng.dot(d) <= 0.0 {
                continue;
            }
            rays.shadow += 1;
            if !self.accel.occluded(origin, d, 0.0, f32::INFINITY)
                && self.ground_t(origin, d).is_none()
            {
                irradiance += Vec3A::from(light.irradiance) * cos;
            }
        }
        // Lambert: radiance = albedo/π · irradiance; the sky term is the
        // cosine-weighted estimate of albedo · ∫ L_sky V cos/π.
        albedo * (irradiance / PI + self.sky_radiance(origin, ns, dims.sky, rays))
    }

    /// Radiance arriving along one cosine-distributed direction about `n`.
    fn sky_radiance(&self, origin: Vec3A, n: Vec3A, u: [f32; 2], rays: &mut RayCounts) -> Vec3A {
        let sky = Vec3A::from(self.settings.sky);
        if !self.settings.ambient_occlusion {
            return sky;
        }
        let d = cosine_hemisphere(n, u);
        rays.sky += 1;
        if self.accel.occluded(origin, d, 0.0, f32::INFINITY) {
            return Vec3A::ZERO;
        }
        if self.ground_t(origin, d).is_some() {
            return self.ground_radiance;
        }
        sky
    }
}

/// An orthonormal basis `(t, b)` with `n` (Duff et al. 2017, branchless).
fn basis(n: Vec3A) -> (Vec3A, Vec3A) {
    let sign = 1f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3A::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3A::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// A direction within `radius` of the unit `axis`, uniform in solid angle.
fn sample_cone(axis: Vec3A, radius: f32, u: [f32; 2]) -> Vec3A {
    if radius == 0.0 {
        return axis;
    }
    let cos = 1.0 - u[0] * (1.0 - radius.cos());
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let (t, b) = basis(axis);
    let phi = TAU * u[1];
    (t * (sin * phi.cos()) + b * (sin * phi.sin()) + axis * cos).normalize()
}

/// A direction about the unit `n` with density `cos θ / π`.
fn cosine_hemisphere(n: Vec3A, u: [f32; 2]) -> Vec3A {
    let r = u[0].sqrt();
    let phi = TAU * u[1];
    let (t, b) = basis(n);
    (t * (r * phi.cos()) + b * (r * phi.sin()) + n * (1.0 - u[0]).max(0.0).sqrt()).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_is_orthonormal() {
        for n in [
            Vec3A::X,
            Vec3A::NEG_Z,
            Vec3A::new(0.3, -0.4, 0.5).normalize(),
        ] {
            let (t, b) = basis(n);
            assert!(t.dot(b).abs() < 1e-6 && t.dot(n).abs() < 1e-6 && b.dot(n).abs() < 1e-6);
            assert!((t.length() - 1.0).abs() < 1e-6 && (b.length() - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn cosine_hemisphere_has_mean_cosine_two_thirds() {
        let n = Vec3A::new(0.2, 0.9, -0.1).normalize();
        let k = 200;
        let mean: f32 = (0..k * k)
            .map(|i| {
                cosine_hemisphere(
                    n,
                    [
                        ((i / k) as f32 + 0.5) / k as f32,
                        ((i % k) as f32 + 0.5) / k as f32,
                    ],
                )
                .dot(n)
            })
            .sum::<f32>()
            / (k * k) as f32;
        assert!((mean - 2.0 / 3.0).abs() < 1e-3, "{mean}");
    }

    #[test]
    fn cone_samples_stay_within_the_radius() {
        let axis = Vec3A::new(-0.5, 1.0, 0.6).normalize();
        for i in 0..100 {
            let d = sample_cone(
                axis,
                0.05,
                [(i as f32 + 0.5) / 100.0, (i * 37 % 100) as f32 / 100.0],
            );
            assert!(d.dot(axis) >= 0.05f32.cos() - 1e-6);
        }
    }
}
