//! The acceleration structure: an obvhs BVH2 over the mesh's triangles, built
//! once per run, and its traversal. This module is the only home of obvhs.
//!
//! Triangles are stored in BVH order as `RtTriangle`s so the hot loop needs
//! no indirection; hits report the original triangle index.
//!
//! - this file: the build and single rays (obvhs' own traversal);
//! - `collapse`: the build's leaf collapse and node layout;
//! - `packet`: rays traced together, lane by lane;
//! - `boxes`: a packet's box tests (per lane, or as one interval);
//! - `leaf`: a packet's triangle test and what a leaf keeps;
//! - `traverse`: the packet traversal with its stack;
//! - `bins`: the counting sort that fills the grids' and bins' cells;
//! - `screen_bins`: a frame's camera rays answered by the triangles
//!   binned on its screen;
//! - `light_grid`: shadow rays towards a light without extent answered
//!   by the triangles binned across the light.

mod bins;
mod boxes;
mod collapse;
mod leaf;
pub(crate) mod light_grid;
pub(crate) mod packet;
pub(crate) mod screen_bins;
mod traverse;
pub(crate) mod wide;

pub(crate) use leaf::keep_nearest;
pub use obvhs::rt_triangle::RtTriangle;
pub use packet::{LANES, PacketHits, RayPacket};

use glam::{Vec2, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::ploc::PlocBuilder;
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// The BVH of a mesh's triangles and the triangles in its leaf order: answers single rays and packets.
pub struct Accel {
    bvh: Bvh2,
    tris: Vec<RtTriangle>,
}

/// A ray's nearest hit.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    /// Distance along the ray (in units of its direction's length).
    pub t: f32,
    /// Index of the triangle in the mesh.
    pub triangle: u32,
    /// Barycentrics: the point is `(1−u−v)·v0 + u·v1 + v·v2`.
    pub uv: Vec2,
}

impl Accel {
    /// Build the BVH with obvhs' very fast preset (PLOC at its smallest
    /// search distance, light reinsertion, leaves of up to 8 triangles).
    /// Camera rays and the shadow rays of lights without extent rarely
    /// reach the BVH (screen bins and light grids answer them), so a
    /// slower, better tree would pay only on soft shadows and sky rays.
    /// obvhs' PLOC and reinsertion build the tree; `collapse` does the
    /// preset's leaf collapse (the preset has no second reinsertion).
    /// The triangles come as an iterator, so that no copy of them but the
    /// builder's own is made (42 MB on the 871k dragon, at the peak).
    pub fn build(triangles: impl IntoIterator<Item = [Vec3A; 3]>) -> (Accel, Duration) {
        let start = Instant::now();
        let tris: Vec<Triangle> = triangles
            .into_iter()
            .map(|[v0, v1, v2]| Triangle { v0, v1, v2 })
            .collect();
        let preset = BvhBuildParams::very_fast_build();
        let mut bvh = PlocBuilder::with_capacity(tris.len()).build(
            preset.ploc_search_distance,
            &tris,
            (0..tris.len() as u32).collect(),
            preset.sort_precision,
            preset.search_depth_threshold,
        );
        ReinsertionOptimizer::default().run(&mut bvh, preset.reinsertion_batch_ratio, None);
        let bvh = collapse::collapse(bvh, preset.max_prims_per_leaf, preset.collapse_traversal_cost);
        let ordered = bvh
            .primitive_indices
            .par_iter()
            .map(|&i| RtTriangle::from(&tris[i as usize]))
            .collect();
        let accel = Accel { bvh, tris: ordered };
        accel.check_layout();
        (accel, start.elapsed())
    }

    /// The packet traversal reads an inner node's children unchecked, at
    /// `first_index` and `first_index + 1`: this checks, once per build,
    /// that every node's children and primitives lie within their arrays,
    /// so that the unchecked reads rest on this check and not on obvhs'
    /// internals.
    fn check_layout(&self) {
        let nodes = &self.bvh.nodes;
        for (i, node) in nodes.iter().enumerate() {
            let first = node.first_index as usize;
            let within = if node.prim_count == 0 {
                first + 2 <= nodes.len()
            } else {
                first + node.prim_count as usize <= self.tris.len()
            };
            assert!(
                within,
                "obvhs BVH layout changed: node {i} of {} points outside",
                nodes.len()
            );
        }
    }

    /// The nearest hit along `origin + t·dir` for `t ∈ (tmin, tmax)`; `dir`
    /// must be unit length.
    pub fn closest(&self, origin: Vec3A, dir: Vec3A, tmin: f32, tmax: f32) -> Option<Hit> {
        let ray = Ray::new(origin, dir, tmin, tmax);
        let mut hit = RayHit::none();
        if !self.bvh.ray_traverse(ray, &mut hit, |r, id| self.tris[id].intersect(r)) {
            return None;
        }
        let local = hit.primitive_id as usize;
        Some(Hit {
            t: hit.t,
            triangle: self.bvh.primitive_indices[local],
            uv: self.tris[local].compute_barycentric(&ray),
        })
    }

    /// The triangles in BVH order, as the triangle tests read them.
    pub(crate) fn triangles(&self) -> &[RtTriangle] {
        &self.tris
    }

    /// The mesh's index of triangle `local` (BVH order).
    #[inline(always)]
    pub(crate) fn mesh_index(&self, local: u32) -> u32 {
        self.bvh.primitive_indices[local as usize]
    }

    /// Whether anything lies along `origin + t·dir` for `t ∈ (tmin, tmax)`.
    pub fn occluded(&self, origin: Vec3A, dir: Vec3A, tmin: f32, tmax: f32) -> bool {
        let ray = Ray::new(origin, dir, tmin, tmax);
        // obvhs returns true on a miss.
        !self.bvh.ray_traverse_miss(ray, |r, id| self.tris[id].intersect(r))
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
        let (accel, _) = Accel::build([tri]);
        let o = Vec3A::new(-0.5, 0.0, 2.0);
        let hit = accel.closest(o, Vec3A::NEG_Z, 0.0, f32::INFINITY).unwrap();
        assert!((hit.t - 2.0).abs() < 1e-6);
        let p = tri[0] * (1.0 - hit.uv.x - hit.uv.y) + tri[1] * hit.uv.x + tri[2] * hit.uv.y;
        assert!((p - Vec3A::new(-0.5, 0.0, 0.0)).length() < 1e-6);
        assert!(accel.occluded(o, Vec3A::NEG_Z, 0.0, 3.0));
        assert!(!accel.occluded(o, Vec3A::NEG_Z, 0.0, 1.5));
        assert!(accel.closest(o, Vec3A::Z, 0.0, f32::INFINITY).is_none());
    }

    /// Packets find exactly what single rays find.
    #[test]
    fn packets_agree_with_single_rays() {
        let mesh = crate::mesh::bundled_bunny();
        let (accel, _) = Accel::build(mesh.triangles());
        let origin = Vec3A::new(1.0, 2.0, 12.0);
        let mut hits = 0;
        for row in 0..40 {
            let mut p = RayPacket::default();
            let dirs: Vec<Vec3A> = (0..LANES - row % 3)
                .map(|k| (Vec3A::new(-5.0 + k as f32 * 0.6, -5.0 + row as f32 * 0.25, 0.0) - origin).normalize())
                .collect();
            for (k, d) in dirs.iter().enumerate() {
                p.set(k, origin, *d, 0.0, f32::INFINITY);
            }
            let packet = accel.closest_packet(&p);
            let occluded = accel.occluded_packet(&p);
            for (k, d) in dirs.iter().enumerate() {
                let single = accel.closest(origin, *d, 0.0, f32::INFINITY);
                assert_eq!(
                    single.map(|h| h.triangle),
                    packet.t[k].is_finite().then_some(packet.triangle[k]),
                    "row {row} lane {k}"
                );
                if let Some(h) = single {
                    hits += 1;
                    assert_eq!(h.t, packet.t[k]);
                    assert!((h.uv - packet.uv[k]).length() < 1e-5);
                }
                assert_eq!(single.is_some(), occluded & (1 << k) != 0);
            }
            for k in dirs.len()..LANES {
                assert!(
                    packet.t[k].is_infinite() && occluded & (1 << k) == 0,
                    "unused lanes stay empty"
                );
            }
        }
        assert!(hits > 100, "{hits}");
    }
}

#[cfg(test)]
mod exact_tests;
