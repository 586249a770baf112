//! The ray rates of the renderer's two coherent-ray engines, measured
//! apart from shading (for `flyby bench`): the frame's camera rays through
//! its screen bins (their build included), then shadow rays from the hits
//! towards a light without extent through its grid. Rays are the
//! renderer's own: each pixel's samples at the integrator's positions in
//! packets of `LANES`, shadow rays sent a tile of `TILE` columns at a time.

use super::Renderer;
use super::accel::LANES;
use super::accel::light_grid::CellGroups;
use super::accel::screen_bins::ScreenBins;
use super::accel::{PacketHits, RayPacket};
use super::integrator::TILE;
use super::world::RAY_OFFSET_REL;
use crate::path::CameraPose;
use glam::Vec3A;
use rayon::prelude::*;
use std::time::Instant;

/// Rows of pixels whose camera and shadow rays are made and timed
/// together: bounds the memory of the figures (8 rows of 1280 px: 20 MB of
/// packets and hits, beside the renderer's 300 MB).
const ROWS_PER_CHUNK: u32 = 8;

/// One frame's ray rates, millions of rays per second.
#[derive(Clone, Copy, Debug)]
pub struct RayRates {
    /// Camera rays, the screen bins' build included.
    pub primary: f64,
    /// Shadow rays towards light 0.
    pub shadow: f64,
}

impl Renderer {
    /// Time the camera and shadow rays of `frames` frames from `pose`, on
    /// the current rayon pool; `None` when light 0 has an extent (no grid).
    pub fn ray_rates(&self, pose: CameraPose, frames: u32) -> Option<Vec<RayRates>> {
        let world = &self.world;
        let grid = world.light_grid(0)?;
        let light = Vec3A::from(self.settings.lights[0].direction);
        // Shadow rays start off the surface by the renderer's own offset (along
        // the light here, since the bench keeps no normals).
        let offset = RAY_OFFSET_REL * world.bounding_radius();
        let cam = self.camera(pose);
        let (w, h) = (self.settings.width, self.settings.height);
        let spp = self.integrator.samples();
        let per_pixel = spp.div_ceil(LANES as u32);
        // As the renderer does, each frame's bins reuse the last one's buffers.
        let mut recycled = None;
        let mut rates = Vec::new();
        for f in 0..frames {
            let (mut prim_s, mut shadow_s, mut shadow_rays) = (0.0, 0.0, 0usize);
            let t = Instant::now();
            let bins = ScreenBins::build(&world.accel, &cam, world.bounding_radius(), recycled.take());
            prim_s += t.elapsed().as_secs_f64();
            for row0 in (0..h).step_by(ROWS_PER_CHUNK as usize) {
                let rows = ROWS_PER_CHUNK.min(h - row0);
                let mut packets: Vec<RayPacket> = (row0 * w..(row0 + rows) * w)
                    .into_par_iter()
                    .flat_map_iter(|p| (0..per_pixel).map(move |c| (p, c)))
                    .map(|(p, c)| {
                        let xy = (p % w, p / w);
                        let first = c * LANES as u32;
                        let seed = self.integrator.position_seed(u64::from(f), xy);
                        let dirs = self.integrator.directions(&cam, xy, first, seed);
                        let mut packet = RayPacket::default();
                        for (k, d) in dirs.iter().enumerate().take((spp - first).min(LANES as u32) as usize) {
                            packet.set(k, cam.origin, *d, 0.0, f32::INFINITY);
                        }
                        packet
                    })
                    .collect();
                let t = Instant::now();
                let hits: Vec<PacketHits> = packets
                    .par_iter_mut()
                    .enumerate()
                    .map(|(i, p)| {
                        let pixel = row0 * w + i as u32 / per_pixel;
                        match &bins {
                            Some(b) => b.closest_packet(&world.accel, pixel % w, pixel / w, p),
                            None => world.accel.closest_packet(p),
                        }
                    })
                    .collect();
                prim_s += t.elapsed().as_secs_f64();
                let mut tiles: Vec<Vec<Vec3A>> = vec![Vec::new(); w.div_ceil(TILE) as usize];
                for (i, (primary, hit)) in packets.iter().zip(&hits).enumerate() {
                    let x = (i as u32 / per_pixel) % w;
                    for k in 0..LANES {
                        if hit.t[k].is_finite() {
                            tiles[(x / TILE) as usize].push(primary.point(k, hit.t[k]) + light * offset);
                            shadow_rays += 1;
                        }
                    }
                }
                let t = Instant::now();
                let n: usize = tiles
                    .par_iter()
                    .map_init(
                        || (CellGroups::default(), Vec::new()),
                        |(groups, occluded), origins| {
                            occluded.resize(origins.len(), false);
                            grid.occluded_many(&world.accel, origins, groups, occluded);
                            occluded.iter().filter(|&&b| b).count()
                        },
                    )
                    .sum();
                std::hint::black_box(n);
                shadow_s += t.elapsed().as_secs_f64();
            }
            rates.push(RayRates {
                primary: f64::from(w * h * spp) / prim_s / 1e6,
                shadow: shadow_rays as f64 / shadow_s / 1e6,
            });
            recycled = bins;
        }
        Some(rates)
    }
}
