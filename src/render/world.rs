//! The world's geometry: the mesh in its BVH, the ground plane under it,
//! and which engine answers a ray (the frame's screen bins for camera rays,
//! a light's grid for its shadow rays, else the BVH). Shading lives in
//! `shade`; this module only says what a ray sees.
//!
//! The ground is the plane `y = lowest point − GROUND_GAP_REL·r` (r the
//! bounding radius), seen with coverage `exp(−(x² + z²) / (GROUND_FADE_RADII·r)²)`.

use super::FrameView;
use super::accel::light_grid::LightGrid;
use super::accel::{Accel, LANES, PacketHits, RayPacket};
use super::settings::RenderSettings;
use crate::mesh::Mesh;
use glam::Vec3A;

/// Offset of secondary rays from a surface, relative to the mesh's bounding
/// radius: well above f32 round-off (1e-7 relative) at the hit point, well
/// below any feature of a scanned mesh.
pub(super) const RAY_OFFSET_REL: f32 = 1e-4;
/// How far short of a point, relative to its distance, the first hit may
/// lie and still count as that point ([`World::sees`]): f32 ray–triangle
/// distances are good to about 1e-6 relative, and no real occluder lies
/// this close in front of a surface.
pub(super) const SEEN_REL: f32 = 1e-4;
/// The ground fades into the background with a Gaussian of this many
/// bounding radii around the object.
const GROUND_FADE_RADII: f32 = 3.0;
/// Where the ground's fade falls below this it counts as not there (no
/// coverage, no depth): under half an 8-bit step.
const GROUND_FADE_CUTOFF: f32 = 1.0 / 512.0;
/// The ground sits this far (relative to the bounding radius) below the
/// mesh's lowest point so that the bottom faces never coincide with it.
const GROUND_GAP_REL: f32 = 1e-3;

/// How far from the origin a surface the camera sees may lie: the mesh's
/// bounding radius, or with the ground the farthest point of it that is
/// still seen (where its fade reaches [`GROUND_FADE_CUTOFF`]).
pub fn surface_reach(mesh: &Mesh, settings: &RenderSettings) -> f32 {
    let radius = mesh.bounding_radius();
    if !settings.ground {
        return radius;
    }
    radius.max(ground_reach(radius).hypot(ground_height(mesh, radius)))
}

/// The ground's height under a mesh of bounding radius `radius`.
fn ground_height(mesh: &Mesh, radius: f32) -> f32 {
    mesh.bounds().0.y - GROUND_GAP_REL * radius
}

/// The radius about the vertical axis beyond which the ground of a mesh of
/// bounding radius `radius` is not seen.
fn ground_reach(radius: f32) -> f32 {
    GROUND_FADE_RADII * radius * (1.0 / GROUND_FADE_CUTOFF).ln().sqrt()
}

/// The mesh, its BVH, the ground and the lights' grids.
pub struct World {
    /// The mesh.
    pub mesh: Mesh,
    /// Its BVH.
    pub accel: Accel,
    radius: f32,
    ground_y: Option<f32>,
    ground_color: Vec3A,
    /// Per light, the grid that answers its shadow rays when they all share
    /// one direction (a light without extent); else the BVH does.
    light_grids: Vec<Option<LightGrid>>,
}

/// A camera sample's visible surface point.
#[derive(Clone, Copy)]
pub(super) struct Surface {
    pub(super) p: Vec3A,
    /// Geometric and shading normals, both facing the viewer.
    pub(super) ng: Vec3A,
    pub(super) ns: Vec3A,
    pub(super) albedo: Vec3A,
    /// Coverage: 1 on the mesh, the fade on the ground.
    pub(super) weight: f32,
    pub(super) depth: f32,
    /// The triangle seen, or `u32::MAX` for the ground.
    pub(super) triangle: u32,
    /// Barycentric coordinates of `p` in the triangle (weights of its
    /// second and third corners); zero on the ground.
    pub(super) uv: [f32; 2],
    /// Whether the viewer sees the triangle's back (against its winding).
    pub(super) back: bool,
}

impl World {
    /// The world of `mesh` (with its BVH `accel`), with the ground and the
    /// lights `settings` give.
    pub fn new(mesh: Mesh, accel: Accel, settings: &RenderSettings) -> World {
        let radius = mesh.bounding_radius();
        let ground_y = settings.ground.then(|| ground_height(&mesh, radius));
        let light_grids = settings
            .lights
            .iter()
            .map(|l| (l.angular_radius == 0.0).then(|| LightGrid::build(&accel, Vec3A::from(l.direction))))
            .collect();
        World {
            light_grids,
            mesh,
            accel,
            radius,
            ground_y,
            ground_color: Vec3A::from(settings.ground_color),
        }
    }

    /// See [`super::Renderer::sees`].
    pub fn sees(&self, eye: Vec3A, p: Vec3A, triangle: u32) -> bool {
        let to = p - eye;
        let dist = to.length();
        if dist <= 0.0 || !dist.is_finite() {
            return false;
        }
        if let Some(y) = self.ground_y {
            // The mesh lies above the ground, so an eye below it looks through it.
            if eye.y <= y {
                return false;
            }
        }
        let dir = to / dist;
        match self.accel.closest(eye, dir, 0.0, dist * (1.0 + SEEN_REL)) {
            Some(hit) => hit.triangle == triangle || hit.t >= dist * (1.0 - SEEN_REL),
            // The point's own triangle missed by rounding at an edge: nothing is in front.
            None => true,
        }
    }

    /// The mesh's bounding radius.
    pub fn bounding_radius(&self) -> f32 {
        self.radius
    }

    /// Whether there is a ground plane.
    pub(super) fn has_ground(&self) -> bool {
        self.ground_y.is_some()
    }

    /// The ground's height and the radius about the vertical axis beyond
    /// which it is not seen, if there is a ground.
    pub(super) fn ground_extent(&self) -> Option<(f32, f32)> {
        self.ground_y.map(|y| (y, ground_reach(self.radius)))
    }

    /// Whether `s` is a point of the ground as [`World::ground_surface`]
    /// makes it (exactly at the ground's height; a camera ray's hit may be
    /// a rounding off it). Mesh vertices' surfaces also carry no triangle,
    /// but none lies at that height, which is below the lowest vertex.
    pub(super) fn on_ground(&self, s: &Surface) -> bool {
        s.triangle == u32::MAX && self.ground_y == Some(s.p.y)
    }

    /// The surface at barycentric `uv` of mesh triangle `triangle`, on its
    /// back (against the winding) or front, as a camera ray would find it
    /// there (coverage 1, no depth).
    pub(super) fn triangle_surface(&self, triangle: usize, [u, v]: [f32; 2], back: bool) -> Surface {
        let tri = self.mesh.indices[triangle];
        let [a, b, c] = tri.map(|i| self.mesh.positions[i as usize]);
        let mut ng = (b - a).cross(c - a).normalize_or_zero();
        if back {
            ng = -ng;
        }
        let [na, nb, nc] = tri.map(|i| self.mesh.normals[i as usize]);
        let mut ns = (na * (1.0 - u - v) + nb * u + nc * v).normalize_or(ng);
        if ns.dot(ng) < 0.0 {
            ns = -ns;
        }
        Surface {
            p: a * (1.0 - u - v) + b * u + c * v,
            ng,
            ns,
            albedo: Vec3A::from(self.mesh.palette[self.mesh.material[triangle] as usize]),
            weight: 1.0,
            depth: 0.0,
            triangle: triangle as u32,
            uv: [u, v],
            back,
        }
    }

    /// The surface at mesh vertex `vertex` on the side its normal points to
    /// (or, with `back`, the other): both normals are the vertex normal.
    pub(super) fn vertex_surface(&self, vertex: usize, back: bool) -> Surface {
        // A vertex of only degenerate faces may have no normal; its value
        // then serves no visible surface, but must not be NaN.
        let n = self.mesh.normals[vertex].normalize_or(Vec3A::Y);
        let n = if back { -n } else { n };
        Surface {
            p: self.mesh.positions[vertex],
            ng: n,
            ns: n,
            albedo: Vec3A::ONE,
            weight: 1.0,
            depth: 0.0,
            triangle: u32::MAX,
            uv: [0.0; 2],
            back,
        }
    }

    /// The ground's surface at `(x, z)` (coverage 1, no depth).
    pub(super) fn ground_surface(&self, x: f32, z: f32) -> Option<Surface> {
        let y = self.ground_y?;
        Some(Surface {
            p: Vec3A::new(x, y, z),
            ng: Vec3A::Y,
            ns: Vec3A::Y,
            albedo: self.ground_color,
            weight: 1.0,
            depth: 0.0,
            triangle: u32::MAX,
            uv: [0.0; 2],
            back: false,
        })
    }

    /// The grid that answers the shadow rays towards light `light`, if it has one.
    pub fn light_grid(&self, light: usize) -> Option<&LightGrid> {
        self.light_grids[light].as_ref()
    }

    /// What the first `lanes` camera rays from `view`'s camera along the
    /// unit `dirs` see, for pixel `(x, y)`: the frame's screen bins answer
    /// them when it has them (with the BVH's very answer), else the BVH.
    #[inline(always)]
    pub(super) fn camera_surfaces(
        &self,
        view: FrameView,
        (x, y): (u32, u32),
        dirs: &[Vec3A; LANES],
        lanes: usize,
    ) -> [Option<Surface>; LANES] {
        let (origin, forward) = (view.cam.origin, view.cam.forward());
        let mut primary = RayPacket::default();
        for (k, d) in dirs.iter().enumerate().take(lanes) {
            primary.set(k, origin, *d, 0.0, f32::INFINITY);
        }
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
        surfaces
    }

    /// Per lane, whether the ray of `packet` is blocked by the mesh (the BVH answers).
    #[inline(always)]
    pub(super) fn occluded_packet(&self, packet: &RayPacket) -> u32 {
        self.accel.occluded_packet(packet)
    }

    /// Where a secondary ray from `s` starts: off the surface, on the viewer's side.
    #[inline(always)]
    pub(super) fn offset(&self, s: &Surface) -> Vec3A {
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
                albedo: self.ground_color,
                weight: fade,
                depth: dir.dot(forward) * t,
                triangle: u32::MAX,
                uv: [0.0; 2],
                back: false,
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
        let back = ng.dot(dir) > 0.0;
        if back {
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
            uv: [u, v],
            back,
        })
    }

    /// Where the ray from `origin` along `dir` meets the ground, if it does.
    #[inline(always)]
    pub(super) fn ground_t(&self, origin: Vec3A, dir: Vec3A) -> Option<f32> {
        let y = self.ground_y?;
        (dir.y < 0.0 && origin.y > y).then(|| (y - origin.y) / dir.y)
    }
}
