//! [`RayPacket`], up to [`LANES`] rays traced together, and
//! [`PacketHits`], their nearest hits.

use glam::{Vec2, Vec3A};

/// Rays traced together: the camera samples of one pixel, or their shadow
/// rays. Stored lane by lane (structure of arrays) so that each box and
/// triangle test runs over all lanes in vectorised loops; a node is fetched
/// once for the whole packet. Unused and finished lanes have `tmax = −∞`,
/// which no test passes.
#[derive(Clone, Copy)]
pub struct RayPacket {
    pub(super) o: [[f32; LANES]; 3],
    pub(super) d: [[f32; LANES]; 3],
    pub(super) inv: [[f32; LANES]; 3],
    pub(super) tmin: [f32; LANES],
    pub(super) tmax: [f32; LANES],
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
    pub(super) fn invert(&mut self) {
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
}

/// `min` and `max` without NaN handling: single vector instructions.
#[inline(always)]
pub(super) fn min_f(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}
#[inline(always)]
pub(super) fn max_f(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// The nearest hits of a packet: per lane, `t = ∞` where nothing was hit.
#[derive(Clone, Copy)]
pub struct PacketHits {
    /// Distance along each lane's ray.
    pub t: [f32; LANES],
    /// The triangle hit (its index in the mesh).
    pub triangle: [u32; LANES],
    /// Barycentric coordinates of the hit in its triangle.
    pub uv: [Vec2; LANES],
}
