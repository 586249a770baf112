//! A compressed 8-wide BVH (obvhs' `CwBvh`, after Ylitie et al. 2017) for
//! rays one at a time that share nothing with their neighbours: the
//! shading cache's sky and light rays, each point's spread over its whole
//! hemisphere. The packet traversal of `traverse` pays for every lane at
//! every node any lane visits; on such rays a single-ray walk of a wide
//! tree visits far fewer nodes.

use glam::Vec3A;
use obvhs::BvhBuildParams;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::ray::Ray;
use obvhs::rt_triangle::RtTriangle;
use obvhs::triangle::Triangle;
use rayon::prelude::*;

/// The mesh's triangles in a wide BVH, for incoherent single rays.
pub(crate) struct WideAccel {
    bvh: CwBvh,
    /// The triangles in the BVH's primitive order.
    tris: Vec<RtTriangle>,
}

impl WideAccel {
    /// The wide BVH of `triangles`, with obvhs' fast preset (one step
    /// above the very fast one the packet BVH uses): the cache traces
    /// hundreds of rays per point, so a better tree than that pays.
    pub(crate) fn build(triangles: impl IntoIterator<Item = [Vec3A; 3]>) -> WideAccel {
        let tris: Vec<Triangle> = triangles
            .into_iter()
            .map(|[v0, v1, v2]| Triangle { v0, v1, v2 })
            .collect();
        let mut core = std::time::Duration::ZERO;
        let bvh = build_cwbvh_from_tris(&tris, BvhBuildParams::fast_build(), &mut core);
        let ordered = bvh
            .primitive_indices
            .par_iter()
            .map(|&i| RtTriangle::from(&tris[i as usize]))
            .collect();
        WideAccel { bvh, tris: ordered }
    }

    /// Whether the ray `origin + t·dir`, `t ∈ (tmin, tmax)`, meets a triangle; `dir` unit length.
    #[inline]
    pub(crate) fn occluded(&self, origin: Vec3A, dir: Vec3A, tmin: f32, tmax: f32) -> bool {
        let ray = Ray::new(origin, dir, tmin, tmax);
        // obvhs returns true on a miss.
        !self.bvh.ray_traverse_miss(ray, |r, id| self.tris[id].intersect(r))
    }
}
