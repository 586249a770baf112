//! Camera rays answered by binning the triangles on the image instead of
//! walking the BVH.
//!
//! Every camera ray of a pinhole starts at the eye, so the points it can
//! hit all project to the one image point its direction was made from. A
//! triangle wholly in front of the eye projects to the triangle of its
//! vertices' projections, so only rays whose image point lies in that
//! triangle's bounding box can hit it. Each frame, every triangle's
//! projected box, widened by `MARGIN_PX` for rounding and by the reach of
//! a pixel's samples (the tent filter spreads them over `[x − ½, x + 1½)`),
//! is binned to the pixels it touches; a pixel's rays test only its bin,
//! with the BVH's own triangle test and the BVH's rule for ties (the
//! smaller triangle index wins), so they find the BVH's nearest hit.
//! Triangles that reach behind the eye are tested by every pixel. Bins are
//! sorted near to far by the triangles' nearest depth, so a packet stops
//! once every ray has a hit nearer than the next triangle can be.

use super::bins::{fill_bins, prefix_sums, split_bins};
use super::{Accel, LANES, PacketHits, RayPacket, keep_nearest};
use crate::render::camera::PinholeCamera;
use crate::render::sampler::SAMPLE_REACH;
use glam::{Vec2, Vec3A};
use rayon::prelude::*;

/// How far (pixels) each projected box is widened: far above the rounding
/// of the f32 projection (about 1e-4 px at 4k), far below a pixel.
const MARGIN_PX: f32 = 0.01;
/// Depths are compared with this relative slack (f32 rounding of `t·(d·f)`
/// and of the vertices' depths is about 1e-7 relative).
const DEPTH_SLACK: f32 = 1e-5;
/// Triangles reaching within this depth of the eye (relative to the
/// mesh's extent) are tested by every pixel rather than projected.
const NEAR_REL: f32 = 1e-4;
/// Beyond this many bin entries per pixel (8 bytes each: at most 192 bytes
/// a pixel, beside the frame's own 20; the 871k dragon at 1280×720 needs
/// 10), or this many triangles tested everywhere, binning would cost more
/// than it saves: the BVH traces the frame instead.
const MAX_ENTRIES_PER_PIXEL: usize = 24;
const MAX_EVERYWHERE: usize = 64;
/// Rows per band of the parallel count and fill: a band's bins (under 1 MB
/// on the 871k dragon at 1280×720) stay in cache while it is filled, and
/// there are enough bands to share among the threads.
const BAND_ROWS: u32 = 8;

/// One frame's bins.
pub struct ScreenBins {
    width: u32,
    forward: Vec3A,
    /// Pixel `p` holds `entries[start[p]..start[p + 1]]`.
    start: Vec<u32>,
    /// BVH-order triangle index and nearest depth (minus slack).
    entries: Vec<(u32, f32)>,
    /// Triangles every pixel tests (they reach behind the eye).
    everywhere: Vec<u32>,
    /// Scratch, kept for the buffers: every binned triangle's place this
    /// frame, and per band of rows the places of the triangles that touch it, band
    /// `b` at `band_items[band_start[b]..band_start[b + 1]]`.
    placed: Vec<Placed>,
    band_start: Vec<u32>,
    band_items: Vec<Placed>,
}

/// One triangle's place on the image: its pixel range `[x0, x1] × [y0, y1]`
/// and nearest depth (minus slack); `x0 =` [`EVERYWHERE`] marks one that
/// reaches behind the eye and is tested everywhere. Pixel coordinates are
/// `u16` (16 bytes a place, not 24: the places are read several times a
/// frame, so their size is memory traffic and peak memory).
#[derive(Clone, Copy)]
struct Placed {
    z: f32,
    triangle: u32,
    pixels: [u16; 4],
}

impl Placed {
    /// `[x0, x1, y0, y1]`.
    #[inline(always)]
    fn range(&self) -> [u32; 4] {
        self.pixels.map(u32::from)
    }
}

const EVERYWHERE: u16 = u16::MAX;

impl ScreenBins {
    /// Bin the triangles of `accel` for `cam`; `None` when the BVH is the
    /// better engine for this frame (see `MAX_ENTRIES_PER_PIXEL`).
    /// `recycled` (the previous frame's bins) lends its buffers, so that a
    /// sequence does not allocate and fault in fresh memory every frame.
    pub fn build(accel: &Accel, cam: &PinholeCamera, extent: f32, recycled: Option<ScreenBins>) -> Option<ScreenBins> {
        let tris = accel.triangles();
        let (w, h) = cam.size();
        // Pixel coordinates must fit `Placed`'s u16 beside the marker.
        if w.max(h) >= u32::from(EVERYWHERE) {
            return None;
        }
        let (origin, right, up, forward) = cam.axes();
        let (half_w, half_h) = cam.half_extents();
        let (sx, sy) = (w as f32 / (2.0 * half_w), h as f32 / (2.0 * half_h));
        let near = NEAR_REL * extent;
        let mut bins = recycled.unwrap_or(ScreenBins {
            width: w,
            forward,
            start: Vec::new(),
            entries: Vec::new(),
            everywhere: Vec::new(),
            placed: Vec::new(),
            band_start: Vec::new(),
            band_items: Vec::new(),
        });
        bins.width = w;
        bins.forward = forward;
        let place = |(i, t): (usize, &super::RtTriangle)| -> Option<Placed> {
            let vs = [t.v0, t.v0 - t.e1, t.v0 + t.e2];
            let mut z_min = f32::INFINITY;
            let mut z_max = f32::NEG_INFINITY;
            let mut b = [f32::INFINITY, f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY];
            for v in vs {
                let d = v - origin;
                let z = d.dot(forward);
                z_min = z_min.min(z);
                z_max = z_max.max(z);
                let px = (d.dot(right) / z + half_w) * sx;
                let py = (half_h - d.dot(up) / z) * sy;
                b = [b[0].min(px), b[1].min(py), b[2].max(px), b[3].max(py)];
            }
            // Wholly behind the eye (NaN counts as off too).
            if z_max.partial_cmp(&-near).is_none_or(|o| o.is_le()) {
                return None;
            }
            if z_min.partial_cmp(&near).is_none_or(|o| o.is_le()) || !b.iter().all(|v| v.is_finite()) {
                return Some(Placed {
                    z: f32::NEG_INFINITY,
                    triangle: i as u32,
                    pixels: [EVERYWHERE; 4],
                });
            }
            // Pixels x whose samples [x − ½, x + 1½) meet [b0, b2].
            let lo_x = (b[0] - MARGIN_PX - 1.0 - SAMPLE_REACH).ceil();
            let hi_x = (b[2] + MARGIN_PX + SAMPLE_REACH).floor();
            let lo_y = (b[1] - MARGIN_PX - 1.0 - SAMPLE_REACH).ceil();
            let hi_y = (b[3] + MARGIN_PX + SAMPLE_REACH).floor();
            if hi_x < 0.0 || hi_y < 0.0 || lo_x > (w - 1) as f32 || lo_y > (h - 1) as f32 {
                return None;
            }
            let clamp = |v: f32, n: u32| v.clamp(0.0, (n - 1) as f32) as u16;
            Some(Placed {
                z: z_min * (1.0 - DEPTH_SLACK),
                triangle: i as u32,
                pixels: [clamp(lo_x, w), clamp(hi_x, w), clamp(lo_y, h), clamp(hi_y, h)],
            })
        };
        bins.placed.clear();
        bins.placed.par_extend(tris.par_iter().enumerate().filter_map(place));
        // In triangle order (as placed); the rest are binned.
        bins.everywhere.clear();
        bins.everywhere.extend(
            bins.placed
                .iter()
                .filter(|p| p.pixels[0] == EVERYWHERE)
                .map(|p| p.triangle),
        );
        if bins.everywhere.len() > MAX_EVERYWHERE {
            return None;
        }
        bins.placed.retain(|p| p.pixels[0] != EVERYWHERE);
        let pixels = (w * h) as usize;
        let total: usize = bins
            .placed
            .iter()
            .map(|p| {
                let [x0, x1, y0, y1] = p.range();
                ((x1 - x0 + 1) * (y1 - y0 + 1)) as usize
            })
            .sum();
        if total > MAX_ENTRIES_PER_PIXEL * pixels {
            return None;
        }
        // Bins are counted and filled band by band of rows, in parallel: each
        // band gets a copy of the places of the triangles that touch its rows
        // (copies, so that a band reads them in order from one block), sorts
        // them near to far, and writes only its own bins.
        let bands = h.div_ceil(BAND_ROWS) as usize;
        let band_of = |y: u32| (y / BAND_ROWS) as usize;
        let unused = Placed {
            z: 0.0,
            triangle: 0,
            pixels: [0; 4],
        };
        let placed = std::mem::take(&mut bins.placed);
        fill_bins(bands, &mut bins.band_start, &mut bins.band_items, unused, |sink| {
            for p in &placed {
                let [_, _, y0, y1] = p.range();
                for b in band_of(y0)..=band_of(y1) {
                    sink.put(b, *p);
                }
            }
        });
        bins.placed = placed;
        let mut band_lists = split_bins(&mut bins.band_items, &bins.band_start);
        // A triangle's rows clipped to band `b`, relative to its first row.
        let rows = |b: usize, p: &Placed| {
            let (row0, row1) = (b as u32 * BAND_ROWS, ((b as u32 + 1) * BAND_ROWS).min(h) - 1);
            let [_, _, y0, y1] = p.range();
            (y0.max(row0) - row0)..=(y1.min(row1) - row0)
        };
        let band_px = (BAND_ROWS * w) as usize;
        bins.start.clear();
        bins.start.resize(pixels + 1, 0);
        bins.start[1..]
            .par_chunks_mut(band_px)
            .zip(band_lists.par_iter_mut())
            .enumerate()
            .for_each(|(b, (counts, list))| {
                // Near to far, so that each bin is filled in depth order.
                // Depths are positive, so their bits sort as they do; ties
                // go to the smaller triangle index.
                list.sort_unstable_by_key(|p| u64::from(p.z.to_bits()) << 32 | u64::from(p.triangle));
                for p in list.iter() {
                    let [x0, x1, _, _] = p.range().map(|v| v as usize);
                    for y in rows(b, p) {
                        let row = (y * w) as usize;
                        for c in &mut counts[row + x0..=row + x1] {
                            *c += 1;
                        }
                    }
                }
            });
        prefix_sums(&mut bins.start);
        // Each bin is filled from its start; `start[p]` walks forward and
        // ends at the next bin's start, so shifting it back restores it.
        bins.entries.resize(total, (0, 0.0));
        let mut outs = Vec::with_capacity(bands);
        let mut rest = bins.entries.as_mut_slice();
        for b in 0..bands {
            let (lo, hi) = (b * band_px, ((b + 1) * band_px).min(pixels));
            let (out, tail) = rest.split_at_mut((bins.start[hi] - bins.start[lo]) as usize);
            outs.push(out);
            rest = tail;
        }
        bins.start[..pixels]
            .par_chunks_mut(band_px)
            .zip(outs)
            .zip(band_lists)
            .enumerate()
            .for_each(|(b, ((at, out), list))| {
                let base = at[0];
                for p in list.iter() {
                    let [x0, x1, _, _] = p.range().map(|v| v as usize);
                    for y in rows(b, p) {
                        let row = (y * w) as usize;
                        for a in &mut at[row + x0..=row + x1] {
                            out[(*a - base) as usize] = (p.triangle, p.z);
                            *a += 1;
                        }
                    }
                }
            });
        bins.start.copy_within(0..pixels, 1);
        bins.start[0] = 0;
        Some(bins)
    }

    /// Whether no camera ray of pixel `(x, y)` can hit the mesh: its bin is
    /// empty and no triangle is tested everywhere.
    #[inline(always)]
    pub fn sees_nothing(&self, x: u32, y: u32) -> bool {
        let p = (y * self.width + x) as usize;
        self.everywhere.is_empty() && self.start[p] == self.start[p + 1]
    }

    avx2_dispatch! {
        /// The nearest hits of a packet of camera rays of pixel `(x, y)`: the
        /// same as [`Accel::closest_packet`]'s. The packet's rays are shortened
        /// to their hits (taking it by reference saves copying it).
        pub fn closest_packet / closest_packet_avx2 => closest_packet_any(
            &self, accel: &Accel, x: u32, y: u32, packet: &mut RayPacket
        ) -> PacketHits
    }

    #[inline(always)]
    fn closest_packet_any(&self, accel: &Accel, x: u32, y: u32, live: &mut RayPacket) -> PacketHits {
        let tris = accel.triangles();
        let mut hits = PacketHits {
            t: [f32::INFINITY; LANES],
            triangle: [u32::MAX; LANES],
            uv: [Vec2::ZERO; LANES],
        };
        // Per lane, the depth along the view axis per unit of t; unused
        // lanes count as done.
        let mut cos = [0f32; LANES];
        let mut unused = [false; LANES];
        for k in 0..LANES {
            let (_, d, tmin, tmax) = live.lane(k);
            unused[k] = tmax.partial_cmp(&tmin).is_none_or(|o| o.is_lt());
            cos[k] = d.dot(self.forward);
        }
        for &local in &self.everywhere {
            keep_nearest(live, &mut hits, local, &tris[local as usize]);
        }
        let p = (y * self.width + x) as usize;
        for &(local, z) in &self.entries[self.start[p] as usize..self.start[p + 1] as usize] {
            // Stop when every lane has a hit nearer than this triangle (and
            // every later one) reaches.
            let mut done = true;
            for k in 0..LANES {
                done &= unused[k] | (hits.t[k] * cos[k] < z);
            }
            if done {
                break;
            }
            keep_nearest(live, &mut hits, local, &tris[local as usize]);
        }
        for k in 0..LANES {
            if hits.t[k].is_finite() {
                hits.triangle[k] = accel.mesh_index(hits.triangle[k]);
            }
        }
        hits
    }
}
