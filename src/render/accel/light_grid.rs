//! Shadow rays towards a directional light without extent, answered by a
//! grid on the plane perpendicular to the light instead of the BVH.
//!
//! All such rays share the direction `L`, so the points `o + tL` of a ray
//! from `o` all project along `L` to one point `(o·a, o·b)` of the plane
//! spanned by `a, b ⟂ L`. A triangle can block the ray only if its own
//! projection contains that point. The grid bins each triangle's projected
//! bounding box (widened by `MARGIN_REL` for rounding) once per run; a ray
//! tests only the triangles of its cell, with the BVH's own triangle test,
//! so it gets the BVH's answer: every triangle it can hit is in its cell,
//! and a hit is the same computation either way. Within a cell, triangles
//! are sorted by how far they reach towards the light (`v·L`), so a ray
//! stops at the first one that lies wholly behind its origin.

use super::RtTriangle;
use super::bins::{fill_bins, split_bins};
use super::{Accel, LANES, RayPacket};
use crate::render::warp::basis;
use glam::Vec3A;
use rayon::prelude::*;

/// How much each projected box and height is widened, relative to the
/// mesh's extent: far above f32 rounding of the projections (1e-7
/// relative), far below a triangle's size.
const MARGIN_REL: f32 = 1e-4;
/// Cells per triangle. Few and large, so that the shadow rays of a pixel
/// mostly share one cell and are tested together; a wide range of values
/// renders alike.
const CELLS_PER_TRIANGLE: f32 = 0.3;
/// The most cells along one side of the grid.
const MAX_SIDE: usize = 4096;

/// The triangles binned on the plane across one light direction, so that shadow rays towards it test only the triangles of their cell.
pub struct LightGrid {
    dir: Vec3A,
    a: Vec3A,
    b: Vec3A,
    /// Lower corner of the grid on the plane, and cells per unit length.
    lo: [f32; 2],
    inv_cell: f32,
    nx: usize,
    ny: usize,
    margin: f32,
    /// Cell `c` holds `entries[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    /// Triangle indices (BVH order) and how far each reaches towards the light.
    entries: Vec<(u32, f32)>,
}

impl LightGrid {
    /// Bin the triangles of `accel` for rays along the unit `dir`.
    pub fn build(accel: &Accel, dir: Vec3A) -> LightGrid {
        let tris = accel.triangles();
        let (a, b) = basis(dir);
        // RtTriangle keeps v0, e1 = v0 − v1 and e2 = v2 − v0.
        let corners = |t: &RtTriangle| [t.v0, t.v0 - t.e1, t.v0 + t.e2];
        let boxes: Vec<([f32; 4], f32)> = tris
            .par_iter()
            .map(|t| {
                let mut bx = [f32::INFINITY, f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY];
                let mut top = f32::NEG_INFINITY;
                for v in corners(t) {
                    let (x, y) = (v.dot(a), v.dot(b));
                    bx = [bx[0].min(x), bx[1].min(y), bx[2].max(x), bx[3].max(y)];
                    top = top.max(v.dot(dir));
                }
                (bx, top)
            })
            .collect();
        let mut lo = [f32::INFINITY; 2];
        let mut hi = [f32::NEG_INFINITY; 2];
        for (bx, _) in &boxes {
            lo = [lo[0].min(bx[0]), lo[1].min(bx[1])];
            hi = [hi[0].max(bx[2]), hi[1].max(bx[3])];
        }
        let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(f32::MIN_POSITIVE);
        let margin = MARGIN_REL * extent;
        let lo = [lo[0] - margin, lo[1] - margin];
        let (w, h) = (hi[0] - lo[0] + margin, hi[1] - lo[1] + margin);
        let cells = (tris.len() as f32 * CELLS_PER_TRIANGLE).max(1.0);
        let inv_cell = (cells / (w * h).max(f32::MIN_POSITIVE)).sqrt();
        let inv_cell = inv_cell.min(MAX_SIDE as f32 / w).min(MAX_SIDE as f32 / h);
        let nx = ((w * inv_cell).ceil() as usize).clamp(1, MAX_SIDE);
        let ny = ((h * inv_cell).ceil() as usize).clamp(1, MAX_SIDE);
        let span = |bx: &[f32; 4]| {
            let cell = |v: f32, o: f32, n: usize| (((v - o) * inv_cell).floor().max(0.0) as usize).min(n - 1);
            (
                cell(bx[0] - margin, lo[0], nx),
                cell(bx[2] + margin, lo[0], nx),
                cell(bx[1] - margin, lo[1], ny),
                cell(bx[3] + margin, lo[1], ny),
            )
        };
        let (mut start, mut entries) = (Vec::new(), Vec::new());
        fill_bins(nx * ny, &mut start, &mut entries, (0u32, 0f32), |sink| {
            for (i, (bx, top)) in boxes.iter().enumerate() {
                let (x0, x1, y0, y1) = span(bx);
                for y in y0..=y1 {
                    for x in x0..=x1 {
                        sink.put(y * nx + x, (i as u32, *top + margin));
                    }
                }
            }
        });
        // Sort each cell by reach towards the light, farthest first.
        let mut cells = split_bins(&mut entries, &start);
        cells
            .par_iter_mut()
            .for_each(|cell| cell.sort_unstable_by(|p, q| q.1.total_cmp(&p.1).then(p.0.cmp(&q.0))));
        LightGrid {
            dir,
            a,
            b,
            lo,
            inv_cell,
            nx,
            ny,
            margin,
            start,
            entries,
        }
    }

    /// The cell of a point's projection, if it is on the grid.
    #[inline(always)]
    fn cell(&self, o: Vec3A) -> Option<usize> {
        let x = (o.dot(self.a) - self.lo[0]) * self.inv_cell;
        let y = (o.dot(self.b) - self.lo[1]) * self.inv_cell;
        // NaN fails too.
        if x >= 0.0 && y >= 0.0 && x < self.nx as f32 && y < self.ny as f32 {
            Some((y as usize).min(self.ny - 1) * self.nx + (x as usize).min(self.nx - 1))
        } else {
            None
        }
    }

    /// Where a ray from `o`, starting at `tmin`, begins along the light,
    /// less the margin: triangles reaching no higher lie wholly behind it.
    #[inline(always)]
    fn height(&self, o: Vec3A, tmin: f32) -> f32 {
        o.dot(self.dir) + tmin - self.margin
    }

    /// Which lanes of `group`, all of whose origins lie in cell `c` and
    /// start no lower than `lowest`, are blocked.
    #[inline(always)]
    fn occluded_in_cell(&self, tris: &[RtTriangle], packet: &RayPacket, c: usize, mut group: u32, lowest: f32) -> u32 {
        let mut occluded = 0u32;
        for &(tri, top) in &self.entries[self.start[c] as usize..self.start[c + 1] as usize] {
            // This and every later triangle lies wholly behind every origin.
            if top < lowest {
                break;
            }
            let hit = packet.hit_mask(&tris[tri as usize]);
            occluded |= hit & group;
            group &= !hit;
            if group == 0 {
                break;
            }
        }
        occluded
    }

    avx2_dispatch! {
        /// For each of `origins`, whether its ray `o + t·dir`, `t ∈ [0, ∞)`,
        /// is blocked: the same answers as [`Accel::occluded_packet`].
        /// The rays are grouped by cell so that a packet's lanes share one cell
        /// and its triangles are tested once for all of them (a pixel's own
        /// shadow rays fill about 5 of the 16 lanes of a cell on the 871k
        /// dragon; a 16×16-pixel tile's, 12). `groups` is scratch, kept by the
        /// caller for its buffers.
        pub fn occluded_many / occluded_many_avx2 => occluded_many_any(
            &self, accel: &Accel, origins: &[Vec3A], groups: &mut CellGroups, occluded: &mut [bool]
        ) -> ()
    }

    #[inline(always)]
    fn occluded_many_any(&self, accel: &Accel, origins: &[Vec3A], groups: &mut CellGroups, occluded: &mut [bool]) {
        let tris = accel.triangles();
        assert_eq!(origins.len(), occluded.len());
        occluded.fill(false);
        // Off the grid, nothing lies above the origin.
        groups.group(origins.iter().map(|&o| self.cell(o).map(|c| c as u32)));
        for g in 0..groups.cells.len() {
            let c = groups.cells[g] as usize;
            for chunk in groups.members(g).chunks(LANES) {
                let mut packet = RayPacket::default();
                let mut lowest = f32::INFINITY;
                for (k, &i) in chunk.iter().enumerate() {
                    let o = origins[i as usize];
                    packet.set(k, o, self.dir, 0.0, f32::INFINITY);
                    lowest = lowest.min(self.height(o, 0.0));
                }
                let group = u32::MAX >> (32 - chunk.len());
                let bits = self.occluded_in_cell(tris, &packet, c, group, lowest);
                for (k, &i) in chunk.iter().enumerate() {
                    occluded[i as usize] = bits >> k & 1 == 1;
                }
            }
        }
    }
}

/// Items grouped by a key (a grid cell), groups in the order their keys
/// first appear and items in their own order within a group: a hash table
/// and a counting sort, linear in the items (a comparison sort of a tile's
/// shadow rays cost 5 % of a frame).
#[derive(Default)]
pub struct CellGroups {
    /// Each group's key, and where its items begin in `items`.
    cells: Vec<u32>,
    start: Vec<u32>,
    items: Vec<u32>,
    /// Scratch: per item its group (or none); the table of `(key, group)`;
    /// each group's next free place while items are placed.
    group_of: Vec<u32>,
    table: Vec<(u32, u32)>,
    next: Vec<u32>,
}

impl CellGroups {
    const EMPTY: u32 = u32::MAX;

    /// Group the items `0..` by their keys; items without one are left out.
    fn group(&mut self, keys: impl Iterator<Item = Option<u32>>) {
        self.cells.clear();
        self.start.clear();
        self.group_of.clear();
        self.table.clear();
        let (lower, _) = keys.size_hint();
        // At most half full, so probes stay short.
        let size = (2 * lower).next_power_of_two().max(16);
        self.table.resize(size, (Self::EMPTY, 0));
        let bits = size.trailing_zeros();
        for key in keys {
            let Some(key) = key else {
                self.group_of.push(Self::EMPTY);
                continue;
            };
            debug_assert_ne!(key, Self::EMPTY);
            // Fibonacci hashing: the high bits of key · 2³²/φ.
            let mut slot = (key.wrapping_mul(0x9e37_79b9) >> (32 - bits)) as usize;
            let group = loop {
                let (k, g) = self.table[slot];
                if k == key {
                    break g;
                }
                if k == Self::EMPTY {
                    let g = self.cells.len() as u32;
                    self.table[slot] = (key, g);
                    self.cells.push(key);
                    self.start.push(0);
                    break g;
                }
                slot = (slot + 1) & (size - 1);
            };
            self.start[group as usize] += 1;
            self.group_of.push(group);
        }
        // Counts to starts, then each item to its group's next place.
        let mut at = 0;
        for s in &mut self.start {
            let count = *s;
            *s = at;
            at += count;
        }
        self.start.push(at);
        self.items.clear();
        self.items.resize(at as usize, 0);
        self.next.clear();
        self.next.extend_from_slice(&self.start);
        for (i, &g) in self.group_of.iter().enumerate() {
            if g != Self::EMPTY {
                self.items[self.next[g as usize] as usize] = i as u32;
                self.next[g as usize] += 1;
            }
        }
    }

    /// The items of group `g`, in their order.
    fn members(&self, g: usize) -> &[u32] {
        &self.items[self.start[g] as usize..self.start[g + 1] as usize]
    }
}
