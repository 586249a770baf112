//! Packet traversal of the BVH2: depth first, the nearer child (for the
//! packet as a whole) first, with a fixed stack; one instantiation per box
//! test and leaf kind, each compiled for SSE2 and for AVX2.

use super::Accel;
use super::boxes::{BoxTest, Interval, LaneTest};
use super::leaf::{AnyLeaf, Leaf, NearestLeaf};
use super::packet::{LANES, PacketHits, RayPacket};
use glam::Vec2;

impl Accel {
    avx2_dispatch! {
        /// Nearest hits of every lane of `packet` (ordered depth-first traversal,
        /// nearer child first for the packet as a whole).
        pub fn closest_packet / closest_packet_avx2 => closest_packet_any(&self, packet: &RayPacket) -> PacketHits
    }

    avx2_dispatch! {
        /// Per lane, whether anything lies along its ray (bit k set: occluded).
        pub fn occluded_packet / occluded_packet_avx2 => occluded_packet_any(&self, packet: &RayPacket) -> u32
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
            // SAFETY: `current` is an inner node's `first_index`, and
            // `Accel::check_layout` checked at build time that its two
            // children, `first_index` and `first_index + 1`, lie within `nodes`.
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
