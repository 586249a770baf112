//! Leaf tests: Möller–Trumbore (Möller & Trumbore 1997, "Fast, minimum
//! storage ray/triangle intersection") for every lane of a packet against one
//! triangle, and what a traversal keeps at a leaf: each lane's nearest hit, or
//! whether it is blocked at all.

use super::packet::{LANES, PacketHits, RayPacket};
use glam::Vec2;
use obvhs::rt_triangle::RtTriangle;

impl RayPacket {
    /// Möller–Trumbore against one triangle for lane `k`, in obvhs'
    /// `RtTriangle` layout (`e1 = v0 − v1`, `e2 = v2 − v0`, `ng = e1 × e2`):
    /// whether the lane hits it within `[tmin, tmax]`, and its `(t, u, v)`.
    /// Inlined into loops over the lanes, which the compiler vectorises.
    #[inline(always)]
    fn test_lane(&self, tri: &RtTriangle, k: usize) -> (bool, f32, f32, f32) {
        let [o, d] = [&self.o, &self.d];
        let c = [tri.v0.x - o[0][k], tri.v0.y - o[1][k], tri.v0.z - o[2][k]];
        let r = [
            d[1][k] * c[2] - d[2][k] * c[1],
            d[2][k] * c[0] - d[0][k] * c[2],
            d[0][k] * c[1] - d[1][k] * c[0],
        ];
        let det = tri.ng.x * d[0][k] + tri.ng.y * d[1][k] + tri.ng.z * d[2][k];
        let inv_det = 1.0 / det;
        let u = (r[0] * tri.e2.x + r[1] * tri.e2.y + r[2] * tri.e2.z) * inv_det;
        let v = (r[0] * tri.e1.x + r[1] * tri.e1.y + r[2] * tri.e1.z) * inv_det;
        let w = 1.0 - u - v;
        let t = (tri.ng.x * c[0] + tri.ng.y * c[1] + tri.ng.z * c[2]) * inv_det;
        // det = 0 gives inv_det = ±∞ and u, v, t infinite or NaN, which
        // fail these comparisons.
        let hit = (u >= 0.0) & (v >= 0.0) & (w >= 0.0) & (t >= self.tmin[k]) & (t <= self.tmax[k]);
        (hit, t, u, v)
    }

    /// [`test_lane`](Self::test_lane) for every lane: `(t, u, v)` per lane,
    /// `t = ∞` where the lane misses.
    #[inline(always)]
    pub(crate) fn intersect(&self, tri: &RtTriangle, t: &mut [f32; LANES], u: &mut [f32; LANES], v: &mut [f32; LANES]) {
        for k in 0..LANES {
            let (hit, tk, uk, vk) = self.test_lane(tri, k);
            t[k] = if hit { tk } else { f32::INFINITY };
            u[k] = uk;
            v[k] = vk;
        }
    }

    /// The lanes that hit `tri` at a finite `t` (bit `k` for lane `k`), for
    /// tests that need nothing else: the mask is made in registers, with no
    /// `t`, `u` or `v` stored and read back.
    #[inline(always)]
    pub(crate) fn hit_mask(&self, tri: &RtTriangle) -> u32 {
        let mut mask = 0u32;
        for k in 0..LANES {
            let (hit, t, _, _) = self.test_lane(tri, k);
            mask |= u32::from(hit & (t < f32::INFINITY)) << k;
        }
        mask
    }
}

/// What a traversal does at a leaf. A trait with inlined methods rather than
/// a closure: closures do not inherit `#[target_feature]`, so a closure's
/// triangle tests would run with SSE2 inside the AVX2 traversal.
pub(super) trait Leaf {
    /// Test the primitives `range` against the live packet (shortening its
    /// `tmax` or retiring lanes); whether to go on traversing.
    fn visit(&mut self, range: std::ops::Range<usize>, live: &mut RayPacket) -> bool;
}

/// Keeps each lane's nearest hit.
pub(super) struct NearestLeaf<'a> {
    pub(super) tris: &'a [RtTriangle],
    pub(super) hits: PacketHits,
}

impl Leaf for NearestLeaf<'_> {
    #[inline(always)]
    fn visit(&mut self, range: std::ops::Range<usize>, live: &mut RayPacket) -> bool {
        for local in range {
            keep_nearest(live, &mut self.hits, local as u32, &self.tris[local]);
        }
        true
    }
}

/// Test triangle `local` (BVH order) against every lane and keep it where
/// it is the nearest hit so far, shortening the lane's `tmax`. Of two hits
/// at the same `t` the smaller index wins, so the result does not depend on
/// the order triangles are tested in (the BVH's and the screen bins' agree).
#[inline(always)]
pub(crate) fn keep_nearest(live: &mut RayPacket, hits: &mut PacketHits, local: u32, tri: &RtTriangle) {
    let (mut t, mut u, mut v) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
    live.intersect(tri, &mut t, &mut u, &mut v);
    for k in 0..LANES {
        let tie = t[k] == live.tmax[k] && t[k] < f32::INFINITY && local < hits.triangle[k];
        if t[k] < live.tmax[k] || tie {
            live.tmax[k] = t[k];
            hits.t[k] = t[k];
            hits.triangle[k] = local;
            hits.uv[k] = Vec2::new(u[k], v[k]);
        }
    }
}

/// Retires a lane at its first hit; stops when every lane is retired.
pub(super) struct AnyLeaf<'a> {
    pub(super) tris: &'a [RtTriangle],
    pub(super) occluded: u32,
}

impl Leaf for AnyLeaf<'_> {
    #[inline(always)]
    fn visit(&mut self, range: std::ops::Range<usize>, live: &mut RayPacket) -> bool {
        for tri in &self.tris[range] {
            let hit = live.hit_mask(tri);
            self.occluded |= hit;
            for (k, tmax) in live.tmax.iter_mut().enumerate() {
                if hit >> k & 1 == 1 {
                    *tmax = f32::NEG_INFINITY; // done
                }
            }
        }
        live.tmax.iter().any(|&x| x > f32::NEG_INFINITY)
    }
}
