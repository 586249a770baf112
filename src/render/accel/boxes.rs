//! Box tests of a packet: every lane's slab test (Kay & Kajiya 1986), or one
//! conservative test of the whole packet by interval arithmetic (Boulos et
//! al. 2006) when its directions agree in sign.

use super::packet::{LANES, RayPacket, max_f, min_f};
use glam::Vec3A;

impl RayPacket {
    /// The lanes whose rays enter the box, and the nearest entry among them.
    /// Written lane-innermost so that it compiles to vector code.
    #[inline(always)]
    pub(super) fn enter(&self, min: Vec3A, max: Vec3A) -> (u32, f32) {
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
}

/// How a traversal decides that a packet may enter a box.
pub(super) trait BoxTest {
    /// Whether `enter` may pass boxes that no lane enters.
    const CONSERVATIVE: bool;
    /// Whether some ray of the packet may enter the box, and from how near.
    fn enter(&self, p: &RayPacket, min: Vec3A, max: Vec3A) -> (bool, f32);
    /// Take note of rays shortened by a leaf.
    fn refresh(&mut self, p: &RayPacket);
}

/// Every lane tested exactly.
pub(super) struct LaneTest;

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
pub(super) struct Interval {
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
    pub(super) fn of(p: &RayPacket) -> Option<Interval> {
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
