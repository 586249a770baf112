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
    /// The triangles come as an iterator, so that no copy of them but the
    /// builder's own is made (42 MB on the 871k dragon, at the peak).
    pub fn build(triangles: impl IntoIterator<Item = [Vec3A; 3]>) -> (Accel, Duration) {
        let start = Instant::now();
        let tris: Vec<Triangle> = triangles
            .into_iter()
            .map(|[v0, v1, v2]| Triangle { v0, v1, v2 })
            .collect();
        let bvh = build_bvh2_from_tris(&tris, BvhBuildParams::medium_build(), &mut Duration::default());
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

/// Rays traced together: the camera samples of one pixel, or their shadow
/// rays. Stored lane by lane (structure of arrays) so that each box and
/// triangle test runs over all lanes in vectorised loops; a node is fetched
/// once for the whole packet. Unused and finished lanes have `tmax = −∞`,
/// which no test passes.
#[derive(Clone, Copy)]
pub struct RayPacket {
    o: [[f32; LANES]; 3],
    d: [[f32; LANES]; 3],
    inv: [[f32; LANES]; 3],
    tmin: [f32; LANES],
    tmax: [f32; LANES],
}

/// Rays per packet: the samples of a pixel are traced 16 at a time.
pub const LANES: usize = 16;

impl Default for RayPacket {
    fn default() -> Self {
        RayPacket {
            o: [[0.0; LANES]; 3],
            d: [[0.0; LANES]; 3],
            inv: [[0.0; LANES]; 3],
            tmin: [0.0; LANES],
            tmax: [f32::NEG_INFINITY; LANES],
        }
    }
}

impl RayPacket {
    /// Put the ray `origin + t·dir`, `t ∈ [tmin, tmax]`, in `lane`; `dir` unit length.
    pub fn set(&mut self, lane: usize, origin: Vec3A, dir: Vec3A, tmin: f32, tmax: f32) {
        for a in 0..3 {
            self.o[a][lane] = origin[a];
            self.d[a][lane] = dir[a];
        }
        self.tmin[lane] = tmin;
        self.tmax[lane] = tmax;
    }

    /// Fill in the inverse directions, all lanes at once (in the traversal's
    /// vector code), as obvhs' `Ray::new` computes them: components within
    /// `f32::EPSILON` of zero invert to `±1/EPSILON`, never to infinity.
    #[inline(always)]
    fn invert(&mut self) {
        for a in 0..3 {
            for k in 0..LANES {
                let x = self.d[a][k];
                self.inv[a][k] = if x.abs() <= f32::EPSILON {
                    x.signum() / f32::EPSILON
                } else {
                    1.0 / x
                };
            }
        }
    }

    /// Lane `k`'s origin, direction and `[tmin, tmax]` (`tmax = −∞`: unused).
    #[inline(always)]
    pub(crate) fn lane(&self, k: usize) -> (Vec3A, Vec3A, f32, f32) {
        (
            Vec3A::new(self.o[0][k], self.o[1][k], self.o[2][k]),
            Vec3A::new(self.d[0][k], self.d[1][k], self.d[2][k]),
            self.tmin[k],
            self.tmax[k],
        )
    }

    /// The point at distance `t` along lane `lane`'s ray.
    pub fn point(&self, lane: usize, t: f32) -> Vec3A {
        let at = |a: usize| self.o[a][lane] + self.d[a][lane] * t;
        Vec3A::new(at(0), at(1), at(2))
    }

    /// The lanes whose rays enter the box, and the nearest entry among them.
    /// Written lane-innermost so that it compiles to vector code.
    #[inline(always)]
    fn enter(&self, min: Vec3A, max: Vec3A) -> (u32, f32) {
        let mut near = self.tmin;
        let mut far = self.tmax;
        for a in 0..3 {
            let (lo, hi) = (min[a], max[a]);
            for k in 0..LANES {
                let t0 = (lo - self.o[a][k]) * self.inv[a][k];
                let t1 = (hi - self.o[a][k]) * self.inv[a][k];
                near[k] = max_f(near[k], min_f(t0, t1));
                far[k] = min_f(far[k], max_f(t0, t1));
            }
        }
        let mut mask = 0;
        let mut nearest = f32::INFINITY;
        for k in 0..LANES {
            let ok = near[k] <= far[k];
            mask |= u32::from(ok) << k;
            nearest = min_f(nearest, if ok { near[k] } else { f32::INFINITY });
        }
        (mask, nearest)
    }

    /// Möller–Trumbore against one triangle for every lane, in obvhs'
    /// `RtTriangle` layout (`e1 = v0 − v1`, `e2 = v2 − v0`, `ng = e1 × e2`):
    /// `(t, u, v)` per lane, `t = ∞` where the lane misses.
    #[inline(always)]
    pub(crate) fn intersect(&self, tri: &RtTriangle, t: &mut [f32; LANES], u: &mut [f32; LANES], v: &mut [f32; LANES]) {
        let [o, d] = [&self.o, &self.d];
        for k in 0..LANES {
            let c = [tri.v0.x - o[0][k], tri.v0.y - o[1][k], tri.v0.z - o[2][k]];
            let r = [
                d[1][k] * c[2] - d[2][k] * c[1],
                d[2][k] * c[0] - d[0][k] * c[2],
                d[0][k] * c[1] - d[1][k] * c[0],
            ];
            let det = tri.ng.x * d[0][k] + tri.ng.y * d[1][k] + tri.ng.z * d[2][k];
            let inv_det = 1.0 / det;
            let uu = (r[0] * tri.e2.x + r[1] * tri.e2.y + r[2] * tri.e2.z) * inv_det;
            let vv = (r[0] * tri.e1.x + r[1] * tri.e1.y + r[2] * tri.e1.z) * inv_det;
            let ww = 1.0 - uu - vv;
            let tt = (tri.ng.x * c[0] + tri.ng.y * c[1] + tri.ng.z * c[2]) * inv_det;
            // det = 0 gives inv_det = ±∞ and u, v, t infinite or NaN, which
            // fail these comparisons.
            let hit = (uu >= 0.0) & (vv >= 0.0) & (ww >= 0.0) & (tt >= self.tmin[k]) & (tt <= self.tmax[k]);
            t[k] = if hit { tt } else { f32::INFINITY };
            u[k] = uu;
            v[k] = vv;
        }
    }
}

/// `min` and `max` without NaN handling: single vector instructions.
#[inline(always)]
fn min_f(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}
#[inline(always)]
fn max_f(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// The nearest hits of a packet: per lane, `t = ∞` where nothing was hit.
#[derive(Clone, Copy)]
pub struct PacketHits {
    pub t: [f32; LANES],
    pub triangle: [u32; LANES],
    pub uv: [Vec2; LANES],
}

impl Accel {
    /// Nearest hits of every lane of `packet` (ordered depth-first traversal,
    /// nearer child first for the packet as a whole).
    pub fn closest_packet(&self, packet: &RayPacket) -> PacketHits {
        #[cfg(target_arch = "x86_64")]
        if crate::render::use_avx2() {
            // SAFETY: use_avx2() checked that the CPU has AVX2.
            return unsafe { self.closest_packet_avx2(packet) };
        }
        self.closest_packet_any(packet)
    }

    /// Per lane, whether anything lies along its ray (bit k set: occluded).
    pub fn occluded_packet(&self, packet: &RayPacket) -> u32 {
        #[cfg(target_arch = "x86_64")]
        if crate::render::use_avx2() {
            // SAFETY: use_avx2() checked that the CPU has AVX2.
            return unsafe { self.occluded_packet_avx2(packet) };
        }
        self.occluded_packet_any(packet)
    }

    // The same code compiled for AVX2 (8 lanes per instruction instead of
    // SSE2's 4). Results are bit-identical: only additions, multiplications,
    // divisions and comparisons, each exactly rounded, and no fused
    // multiply-add (which `avx2` does not enable).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn closest_packet_avx2(&self, packet: &RayPacket) -> PacketHits {
        self.closest_packet_any(packet)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn occluded_packet_avx2(&self, packet: &RayPacket) -> u32 {
        self.occluded_packet_any(packet)
    }

    #[inline(always)]
    fn closest_packet_any(&self, packet: &RayPacket) -> PacketHits {
        let mut p = *packet;
        p.invert();
        let mut leaf = NearestLeaf {
            tris: &self.tris,
            hits: PacketHits {
                t: [f32::INFINITY; LANES],
                triangle: [u32::MAX; LANES],
                uv: [Vec2::ZERO; LANES],
            },
        };
        self.traverse(&mut p, &mut leaf);
        let mut hits = leaf.hits;
        for k in 0..LANES {
            if hits.t[k].is_finite() {
                hits.triangle[k] = self.bvh.primitive_indices[hits.triangle[k] as usize];
            }
        }
        hits
    }

    #[inline(always)]
    fn occluded_packet_any(&self, packet: &RayPacket) -> u32 {
        let mut p = *packet;
        p.invert();
        let mut leaf = AnyLeaf {
            tris: &self.tris,
            occluded: 0,
        };
        self.traverse(&mut p, &mut leaf);
        leaf.occluded
    }

    /// Depth-first traversal of the packet; `leaf` gets each reached leaf's
    /// primitive range and the live packet (whose `tmax` it may shorten) and
    /// returns whether to go on. Coherent packets (every ray's direction has
    /// the same signs) test boxes once for the whole packet with interval
    /// arithmetic; others test every lane.
    #[inline(always)]
    fn traverse(&self, p: &mut RayPacket, leaf: &mut impl Leaf) {
        match Interval::of(p) {
            Some(iv) => self.traverse_with(p, iv, leaf),
            None => self.traverse_with(p, LaneTest, leaf),
        }
    }

    #[inline(always)]
    fn traverse_with<T: BoxTest>(&self, p: &mut RayPacket, mut test: T, leaf: &mut impl Leaf) {
        let nodes = &self.bvh.nodes;
        let Some(root) = nodes.first() else { return };
        if !test.enter(p, root.aabb.min, root.aabb.max).0 {
            return;
        }
        if root.prim_count > 0 {
            leaf.visit(
                root.first_index as usize..(root.first_index + root.prim_count) as usize,
                p,
            );
            return;
        }
        let mut stack = Stack::default();
        let mut current = root.first_index;
        loop {
            debug_assert!((current as usize) + 1 < nodes.len());
            // SAFETY: obvhs keeps an inner node's two children at
            // `first_index` and `first_index + 1`, both within `nodes`.
            let (a, b) = unsafe {
                (
                    nodes.get_unchecked(current as usize),
                    nodes.get_unchecked(current as usize + 1),
                )
            };
            let (hit_a, near_a) = test.enter(p, a.aabb.min, a.aabb.max);
            let (hit_b, near_b) = test.enter(p, b.aabb.min, b.aabb.max);
            let mut next = [(hit_a, a), (hit_b, b)];
            if near_b < near_a {
                next.swap(0, 1);
            }
            let mut descend = None;
            for (hit, node) in next {
                if !hit {
                    continue;
                }
                if node.prim_count > 0 {
                    // Leaves are small: an exact test of every lane culls
                    // most of those the packet's bound lets through.
                    if T::CONSERVATIVE && p.enter(node.aabb.min, node.aabb.max).0 == 0 {
                        continue;
                    }
                    let first = node.first_index as usize;
                    if !leaf.visit(first..first + node.prim_count as usize, p) {
                        return;
                    }
                    test.refresh(p);
                } else if descend.is_none() {
                    descend = Some(node.first_index);
                } else {
                    stack.push(node.first_index);
                }
            }
            // A popped pair is tested again on its own, with the packet's
            // `tmax` as shortened since it was pushed.
            current = match descend.or_else(|| stack.pop()) {
                Some(c) => c,
                None => return,
            };
        }
    }
}

/// The traversal stack: a fixed array (no allocation per packet), spilling
/// into a `Vec` for the rare BVH deeper than it.
struct Stack {
    fixed: [u32; 64],
    len: usize,
    spill: Vec<u32>,
}

impl Default for Stack {
    fn default() -> Self {
        Stack {
            fixed: [0; 64],
            len: 0,
            spill: Vec::new(),
        }
    }
}

impl Stack {
    #[inline(always)]
    fn push(&mut self, x: u32) {
        if self.len < self.fixed.len() {
            self.fixed[self.len] = x;
            self.len += 1;
        } else {
            self.spill.push(x);
        }
    }

    #[inline(always)]
    fn pop(&mut self) -> Option<u32> {
        if let Some(x) = self.spill.pop() {
            return Some(x);
        }
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        Some(self.fixed[self.len])
    }
}

/// What a traversal does at a leaf. A trait with inlined methods rather than
/// a closure: closures do not inherit `#[target_feature]`, so a closure's
/// triangle tests would run with SSE2 inside the AVX2 traversal.
trait Leaf {
    /// Test the primitives `range` against the live packet (shortening its
    /// `tmax` or retiring lanes); whether to go on traversing.
    fn visit(&mut self, range: std::ops::Range<usize>, live: &mut RayPacket) -> bool;
}

/// Keeps each lane's nearest hit.
struct NearestLeaf<'a> {
    tris: &'a [RtTriangle],
    hits: PacketHits,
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
struct AnyLeaf<'a> {
    tris: &'a [RtTriangle],
    occluded: u32,
}

impl Leaf for AnyLeaf<'_> {
    #[inline(always)]
    fn visit(&mut self, range: std::ops::Range<usize>, live: &mut RayPacket) -> bool {
        let (mut t, mut u, mut v) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
        for tri in &self.tris[range] {
            live.intersect(tri, &mut t, &mut u, &mut v);
            for (k, (&hit_t, tmax)) in t.iter().zip(live.tmax.iter_mut()).enumerate() {
                if hit_t < f32::INFINITY {
                    self.occluded |= 1 << k;
                    *tmax = f32::NEG_INFINITY; // done
                }
            }
        }
        live.tmax.iter().any(|&x| x > f32::NEG_INFINITY)
    }
}

/// How a traversal decides that a packet may enter a box.
trait BoxTest {
    /// Whether `enter` may pass boxes that no lane enters.
    const CONSERVATIVE: bool;
    /// Whether some ray of the packet may enter the box, and from how near.
    fn enter(&self, p: &RayPacket, min: Vec3A, max: Vec3A) -> (bool, f32);
    /// Take note of rays shortened by a leaf.
    fn refresh(&mut self, p: &RayPacket);
}

/// Every lane tested exactly.
struct LaneTest;

impl BoxTest for LaneTest {
    const CONSERVATIVE: bool = false;
    #[inline(always)]
    fn enter(&self, p: &RayPacket, min: Vec3A, max: Vec3A) -> (bool, f32) {
        let (mask, near) = p.enter(min, max);
        (mask != 0, near)
    }

    fn refresh(&mut self, _: &RayPacket) {}
}

/// The packet as one "ray" with interval origin and inverse direction
/// (Boulos et al. 2006, interval arithmetic culling). Conservative: every
/// box some lane enters passes, because each bound is the same rounded
/// subtraction and multiplication as a lane's own test, at the interval's
/// ends, and rounding is monotone. Leaves then test each lane exactly.
#[derive(Clone, Copy)]
struct Interval {
    o_lo: [f32; 3],
    o_hi: [f32; 3],
    inv_lo: [f32; 3],
    inv_hi: [f32; 3],
    negative: [bool; 3],
    tmin: f32,
    tmax: f32,
}

impl Interval {
    /// The interval of the live lanes, if their inverse directions agree in
    /// sign on every axis.
    #[inline(always)]
    fn of(p: &RayPacket) -> Option<Interval> {
        let live = |k: usize| p.tmax[k] >= p.tmin[k];
        let first = (0..LANES).find(|&k| live(k))?;
        let mut iv = Interval {
            o_lo: [f32::INFINITY; 3],
            o_hi: [f32::NEG_INFINITY; 3],
            inv_lo: [f32::INFINITY; 3],
            inv_hi: [f32::NEG_INFINITY; 3],
            negative: [0, 1, 2].map(|a| p.inv[a][first] < 0.0),
            tmin: f32::INFINITY,
            tmax: f32::NEG_INFINITY,
        };
        for k in (0..LANES).filter(|&k| live(k)) {
            for a in 0..3 {
                if (p.inv[a][k] < 0.0) != iv.negative[a] {
                    return None;
                }
                iv.o_lo[a] = min_f(iv.o_lo[a], p.o[a][k]);
                iv.o_hi[a] = max_f(iv.o_hi[a], p.o[a][k]);
                iv.inv_lo[a] = min_f(iv.inv_lo[a], p.inv[a][k]);
                iv.inv_hi[a] = max_f(iv.inv_hi[a], p.inv[a][k]);
            }
            iv.tmin = min_f(iv.tmin, p.tmin[k]);
            iv.tmax = max_f(iv.tmax, p.tmax[k]);
        }
        Some(iv)
    }
}

impl BoxTest for Interval {
    const CONSERVATIVE: bool = true;
    /// Per axis the slab distances are the products of the interval
    /// `bound − origin` with the interval of inverse directions, whose sign
    /// is fixed. The smallest (entry) and largest (exit) product are then
    /// known without trying all four: one product and one choice each.
    /// They are the very products the four-way test would pick, since
    /// rounding is monotone.
    #[inline(always)]
    fn enter(&self, _: &RayPacket, min: Vec3A, max: Vec3A) -> (bool, f32) {
        let (mut near, mut far) = (self.tmin, self.tmax);
        for a in 0..3 {
            let (lo, hi) = if self.negative[a] {
                let x = max[a] - self.o_lo[a];
                let y = min[a] - self.o_hi[a];
                (
                    x * if x >= 0.0 { self.inv_lo[a] } else { self.inv_hi[a] },
                    y * if y >= 0.0 { self.inv_hi[a] } else { self.inv_lo[a] },
                )
            } else {
                let x = min[a] - self.o_hi[a];
                let y = max[a] - self.o_lo[a];
                (
                    x * if x >= 0.0 { self.inv_lo[a] } else { self.inv_hi[a] },
                    y * if y >= 0.0 { self.inv_hi[a] } else { self.inv_lo[a] },
                )
            };
            near = max_f(near, lo);
            far = min_f(far, hi);
        }
        (near <= far, near)
    }

    #[inline(always)]
    fn refresh(&mut self, p: &RayPacket) {
        self.tmax = p.tmax.iter().fold(f32::NEG_INFINITY, |m, &t| max_f(m, t));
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
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/meshes/bunny.obj")).unwrap();
        let (mesh, _) = crate::render::mesh::Mesh::from_obj_text(std::path::Path::new("b.obj"), &text, |_| {
            Err(std::io::ErrorKind::NotFound.into())
        })
        .unwrap();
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
