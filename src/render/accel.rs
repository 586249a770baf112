//! The acceleration structure: an obvhs BVH2 over the mesh's triangles, built
//! once per run. This is the only file that uses obvhs.
//!
//! Triangles are stored in BVH order as `RtTriangle`s so the hot loop needs
//! no indirection; hits report the original triangle index.

use glam::{Vec2, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::builder::build_bvh2_from_tris;
use obvhs::ray::{Ray, RayHit};
use obvhs::rt_triangle::RtTriangle;
use obvhs::triangle::Triangle;
use std::time::{Duration, Instant};

pub struct Accel {
    bvh: Bvh2,
    tris: Vec<RtTriangle>,
}

/// A ray's nearest hit.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub t: f32,
    /// Index of the triangle in the mesh.
    pub triangle: u32,
    /// Barycentrics: the point is `(1−u−v)·v0 + u·v1 + v·v2`.
    pub uv: Vec2,
}

impl Accel {
    /// Build the BVH (obvhs' medium preset: PLOC with reinsertion; the best
    /// traversal speed per build second measured for this use).
    pub fn build(triangles: &[[Vec3A; 3]]) -> (Accel, Duration) {
        let start = Instant::now();
        let tris: Vec<Triangle> = triangles
            .iter()
            .map(|&[v0, v1, v2]| Triangle { v0, v1, v2 })
            .collect();
        let bvh = build_bvh2_from_tris(
            &tris,
            BvhBuildParams::medium_build(),
            &mut Duration::default(),
        );
        let ordered = bvh
            .primitive_indices
            .iter()
            .map(|&i| RtTriangle::from(&tris[i as usize]))
            .collect();
        (Accel { bvh, tris: ordered }, start.elapsed())
    }

    /// The nearest hit along `origin + t·dir` for `t ∈ (tmin, tmax)`; `dir`
    /// must be unit length.
    pub fn closest(&self, origin: Vec3A, dir: Vec3A, tmin: f32, tmax: f32) -> Option<Hit> {
        let ray = Ray::new(origin, dir, tmin, tmax);
        let mut hit = RayHit::none();
        if !self
            .bvh
            .ray_traverse(ray, &mut hit, |r, id| self.tris[id].intersect(r))
        {
            return None;
        }
        let local = hit.primitive_id as usize;
        Some(Hit {
            t: hit.t,
            triangle: self.bvh.primitive_indices[local],
            uv: self.tris[local].compute_barycentric(&ray),
        })
    }

    /// Whether anything lies along `origin + t·dir` for `t ∈ (tmin, tmax)`.
    pub fn occluded(&self, origin: Vec3A, dir: Vec3A, tmin: f32, tmax: f32) -> bool {
        let ray = Ray::new(origin, dir, tmin, tmax);
        // obvhs returns true on a miss.
        !self
            .bvh
            .ray_traverse_miss(ray, |r, id| self.tris[id].intersect(r))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hits_a_triangle_with_the_right_barycentrics() {
        let tri = [
            Vec3A::new(-1.0, -1.0, 0.0),
            Vec3A::new(1.0, -1.0, 0.0),
            Vec3A::new(-1.0, 1.0, 0.0),
        ];
        let (accel, _) = Accel::build(&[tri]);
        let o = Vec3A::new(-0.5, 0.0, 2.0);
        let hit = accel.closest(o, Vec3A::NEG_Z, 0.0, f32::INFINITY).unwrap();
        assert!((hit.t - 2.0).abs() < 1e-6);
        let p = tri[0] * (1.0 - hit.uv.x - hit.uv.y) + tri[1] * hit.uv.x + tri[2] * hit.uv.y;
        assert!((p - Vec3A::new(-0.5, 0.0, 0.0)).length() < 1e-6);
        assert!(accel.occluded(o, Vec3A::NEG_Z, 0.0, 3.0));
        assert!(!accel.occluded(o, Vec3A::NEG_Z, 0.0, 1.5));
        assert!(accel.closest(o, Vec3A::Z, 0.0, f32::INFINITY).is_none());
    }
}
