//! The film: what a frame's pixels hold. A pixel is the mean over its
//! camera samples (a box over the samples, whose positions the sampler's
//! tent already spreads): premultiplied RGBA and depth for the beauty, and
//! the compositing passes ([`PassPixel`]) summed sample by sample in
//! [`PassSums`].

use super::shade::{Sample, SampleFacts};
use crate::mesh::Mesh;
use glam::Vec3A;

/// A rendered pixel: premultiplied RGBA, depth, and (when the renderer
/// keeps them) its passes.
pub(super) type Pixel = ([f32; 4], f32, PassPixel);

/// A rendered frame in linear light. Each of a pixel's camera samples sees
/// the mesh (coverage 1), the ground (coverage: its fade) or nothing
/// (coverage 0); the pixel's values are over its samples:
/// - `rgba`: RGB premultiplied by alpha (no background), alpha the mean
///   coverage;
/// - `depth`: the view-axis distance, coverage-weighted mean over the
///   samples that see a surface (∞ where none does); a mean, so that it
///   converges as samples grow, where the nearest sample's would creep
///   towards the camera;
/// - `passes`, when asked for: see [`PassPixel`].
#[derive(Clone, Debug, PartialEq)]
pub struct FrameImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Row-major, top row first: `[r, g, b, a]`.
    pub rgba: Vec<[f32; 4]>,
    /// Per pixel as `rgba`: the view-axis depth (see above).
    pub depth: Vec<f32>,
    /// Per pixel as `rgba`, or empty when the renderer keeps no passes.
    pub passes: Vec<PassPixel>,
}

/// A pixel's compositing passes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassPixel {
    /// The mesh alone: RGB premultiplied by its coverage, and that coverage
    /// (the fraction of samples that hit the mesh).
    pub object: [f32; 4],
    /// What the ground's shadows leave of a background behind the
    /// object: the mean, over the samples that miss the mesh, of
    /// `1 − fade · (1 − lit fraction)` (1 off the ground). Composite the
    /// object over anything as `object + (1 − object alpha) · shadow · background`.
    pub shadow: [f32; 3],
    /// World-space shading normal (facing the viewer) and albedo,
    /// coverage-weighted means over the samples that see a surface, like
    /// `depth` (0 where none does); the normal is not renormalised.
    pub normal: [f32; 3],
    /// See `normal`.
    pub albedo: [f32; 3],
    /// 1 + the index among the mesh file's triangles of the triangle that
    /// most of the pixel's samples hit (the lowest such index on a tie); 0
    /// where none hits the mesh.
    pub triangle: u32,
}

impl Default for PassPixel {
    fn default() -> PassPixel {
        PassPixel {
            object: [0.0; 4],
            shadow: [1.0; 3],
            normal: [0.0; 3],
            albedo: [0.0; 3],
            triangle: 0,
        }
    }
}

impl FrameImage {
    /// A frame of `width` × `height` pixels that see nothing, with room
    /// for the passes when `passes`.
    pub(super) fn empty(width: u32, height: u32, passes: bool) -> FrameImage {
        let n = (width * height) as usize;
        FrameImage {
            width,
            height,
            rgba: vec![[0.0; 4]; n],
            depth: vec![f32::INFINITY; n],
            passes: if passes {
                vec![PassPixel::default(); n]
            } else {
                Vec::new()
            },
        }
    }

    /// RGB composited over `background` (all linear).
    pub fn over(&self, background: [f32; 3]) -> impl Iterator<Item = [f32; 3]> + '_ {
        self.rgba
            .iter()
            .map(move |p| [0, 1, 2].map(|c| p[c] + (1.0 - p[3]) * background[c]))
    }
}

/// A pixel's samples summed for its passes (see [`PassPixel`]); the
/// triangle list is kept from pixel to pixel.
#[derive(Default)]
pub(super) struct PassSums {
    object: Vec3A,
    object_hits: u32,
    shadow: Vec3A,
    misses: u32,
    normal: Vec3A,
    albedo: Vec3A,
    coverage: f32,
    triangles: Vec<u32>,
}

impl PassSums {
    /// Empty the sums for the next pixel, keeping the list's buffer.
    pub(super) fn clear(&mut self) {
        let mut triangles = std::mem::take(&mut self.triangles);
        triangles.clear();
        *self = PassSums {
            triangles,
            ..PassSums::default()
        };
    }

    /// Add a sample and what the passes need of its surface (`None`: it sees nothing).
    #[inline(always)]
    pub(super) fn add(&mut self, sample: &Sample, facts: Option<SampleFacts>) {
        let Some(facts) = facts else {
            self.shadow += Vec3A::ONE;
            self.misses += 1;
            return;
        };
        self.normal += facts.normal * sample.alpha;
        self.albedo += facts.albedo * sample.alpha;
        self.coverage += sample.alpha;
        match facts.triangle {
            Some(t) => {
                self.object += sample.color;
                self.object_hits += 1;
                self.triangles.push(t);
            }
            None => {
                self.shadow += Vec3A::ONE - (Vec3A::ONE - facts.lit_fraction) * sample.alpha;
                self.misses += 1;
            }
        }
    }

    /// The pixel's passes from its `n` samples; triangle ids are `mesh`'s file indices.
    pub(super) fn finish(&mut self, n: usize, mesh: &Mesh) -> PassPixel {
        let shadow = if self.misses > 0 {
            self.shadow / self.misses as f32
        } else {
            Vec3A::ONE
        };
        let (normal, albedo) = if self.coverage > 0.0 {
            (self.normal / self.coverage, self.albedo / self.coverage)
        } else {
            (Vec3A::ZERO, Vec3A::ZERO)
        };
        // As the beauty's mean: times 1/n, so that a pixel the mesh covers
        // has the beauty's very values.
        let inv = 1.0 / n as f32;
        let object = self.object * inv;
        PassPixel {
            object: [object.x, object.y, object.z, self.object_hits as f32 * inv],
            shadow: shadow.to_array(),
            normal: normal.to_array(),
            albedo: albedo.to_array(),
            triangle: most_hit(&mut self.triangles).map_or(0, |t| mesh.source_index(t as usize) + 1),
        }
    }
}

/// The value that occurs most often in `values` (the lowest on a tie);
/// sorts them.
fn most_hit(values: &mut [u32]) -> Option<u32> {
    values.sort_unstable();
    let mut best: Option<(u32, usize)> = None;
    for run in values.chunk_by(|a, b| a == b) {
        if best.is_none_or(|(_, count)| run.len() > count) {
            best = Some((run[0], run.len()));
        }
    }
    best.map(|(value, _)| value)
}

#[cfg(test)]
mod tests {
    use super::most_hit;

    #[test]
    fn most_hit_takes_the_commonest_and_the_lowest_on_a_tie() {
        assert_eq!(most_hit(&mut []), None);
        assert_eq!(most_hit(&mut [7]), Some(7));
        assert_eq!(most_hit(&mut [9, 3, 9, 3, 5, 9]), Some(9));
        assert_eq!(most_hit(&mut [9, 3, 5, 3, 9]), Some(3));
    }
}
