//! The camera's motion between two frames that carry depth: direct
//! photometric alignment of a rigid motion (Kerl, Sturm & Cremers 2013,
//! "Robust odometry estimation for RGB-D cameras"; Baker & Matthews 2004
//! for the Gauss–Newton form).
//!
//! Each pixel `x` of the first frame with depth `Z(x)` is the point
//! `X = Z(x) K⁻¹ (x, y, 1)ᵀ` (OpenCV axes), seen in the second frame at
//! `x′ = π(K (R X + t))`. Over the motion `(R, t)` and a brightness gain `a`
//! and offset `b` it minimises
//!
//! ```text
//! E = Σₓ ρ( (J(x′) − a·I(x) − b) / σ(x) ),    ρ Cauchy's cost at 3σ
//! ```
//!
//! where `σ(x)²` is the pixel's noise variance estimated from the frame
//! itself (a render is noiseless on open ground and noisy in shadow). The
//! steps are Gauss–Newton with `R ← exp([δω]ₓ) R`, `t ← t + δt` and
//!
//! ```text
//! ∂r/∂(δω, δt) = g · ∂π/∂X′ · [−[R X]ₓ | I],    g = ½ (∇J(x′) + a ∇I(x))
//! ```
//!
//! the mean of both frames' gradients (Benhimane & Malis 2004, ESM), which
//! unlike `∇J` alone does not correlate with the residual's noise. Depth
//! fixes every point, so parallax is motion, not turn, and every pixel
//! counts. Pixels near a depth edge (whose blurred grey mixes two
//! surfaces) and pixels the second frame sees at another depth (occluded
//! there, or by an edge) are left out. It runs coarse to fine over
//! [`super::align::Pyramid`]'s blurred levels, starting from the whole
//! picture's turn and shift taken as a turn of the camera. The same fit with
//! the translation held at zero tells whether the frames show parallax at
//! all: where the translation lowers the cost by less than `PARALLAX_CHI2`
//! (a χ² with 3 degrees of freedom) and moves the turn by less than
//! `TURN_MOVED_INTERVALS` of the moving fit's intervals, the camera only turned.
//!
//! The covariance of `δω` is [`super::align::covariance`]'s: the larger of
//! the blurred white noise's `s² H⁻¹` and the sandwich `H⁻¹ M H⁻¹`.

use super::align::{self, BLUR_AREA, MARGIN, Pyramid};
use super::motion::{Pinhole, RigidMotion};
use glam::{DMat3, DVec3};
use rayon::prelude::*;

/// A depth map, view-axis depth per pixel in scene units (not finite where
/// nothing is seen), row-major like its frame.
#[derive(Clone, Debug)]
pub struct DepthMap {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width × height` depths.
    pub depth: Vec<f32>,
}

/// Neighbouring pixels whose depths differ by more than this share are on
/// two surfaces: within the blur's or the interpolation's reach of them the
/// grey mixes the two, so those pixels are left out.
const EDGE_REL: f32 = 0.015;
/// A point is seen by the second frame when the depth there is within this
/// share of the point's: otherwise something else hides it. Twice as much
/// on each coarser level, where the motion is still rough and a point can
/// land on its neighbour's depth.
const OCCLUSION_REL: f64 = 0.02;
/// Gauss–Newton steps per level.
const MAX_STEPS: usize = 30;
/// A level is done when a step moves the image's corners by less than this (pixels).
const STEP_TOL_PX: f64 = 1e-4;
/// Residuals beyond this many of their pixel's standard deviations weigh
/// less and less (Cauchy's cost at that scale; its weight is ½ there).
const OUTLIER_SIGMAS: f64 = 1.4;
/// Half the side of the window over which a pixel's noise is estimated (pixels).
const NOISE_REACH: usize = 3;
/// A pixel's noise variance (of its blurred grey, 0 ..= 1) is taken at
/// least this, about one 8-bit level squared, so that noiseless open
/// ground, whose residuals are the interpolation's and the depth's, does
/// not outweigh the object.
const MIN_VARIANCE: f64 = (1.07 / 255.0) * (1.07 / 255.0);
/// Rows per block of the sums: fixed, so that they are taken in the same
/// order whatever the thread count (bit-identical results).
const ROWS_PER_BLOCK: usize = align::SCORE_TILE;
/// A translation shows parallax when it lowers the cost by more than this
/// χ² (3 degrees of freedom). Chance alone stays below 16.3 in 99.9 % of
/// pairs, but the model's small misfits (open ground rendered without
/// noise weighs much) reach a few tens on a camera that only turns, where
/// a fitted translation then trades against the turn; a fly-by's slowest
/// steps show 50 and more, its ordinary ones thousands.
const PARALLAX_CHI2: f64 = 100.0;
/// A translation moves the turn when the fits with and without it turn
/// apart by more than this many of the moving fit's 95 % intervals: on a
/// camera that only turns, its noise trades against the turn within one
/// (at 1, a sixth of the grainy planted rolls of the dragon read by the
/// moving fit, its worst error 0.039° at 455×256 against 0.007°); a small,
/// grainy fly-by's weak parallax moves it by four and more.
const TURN_MOVED_INTERVALS: f64 = 2.0;
/// At least this many pixels must take part at a level.
pub const MIN_PIXELS: usize = 500;

/// The fitted motion.
#[derive(Clone, Copy, Debug)]
pub struct DirectFit {
    /// The motion from the first frame's axes to the second's, translation in scene units.
    pub motion: RigidMotion,
    /// The covariance of the rotation's update `δω` (radians²).
    pub rotation_cov: DMat3,
    /// The pixels that took part at the finest level.
    pub pixels: usize,
    /// Whether the frames show parallax: the translation lowered the cost
    /// by more than chance would, or moved the turn by more than
    /// `TURN_MOVED_INTERVALS` of the moving fit's 95 % intervals. Without, the motion is the best pure
    /// turn of the camera, whose turn about the view axis does not trade
    /// against a translation the data cannot fix.
    pub parallax: bool,
}

/// A frame's depth made ready for alignment: per level of its alignment
/// pyramid the depth, where it is usable, and each pixel's noise variance.
/// Built once per frame.
#[derive(Clone, Debug)]
pub struct FrameDepth {
    /// The depth map as read, at the frame's own size.
    pub map: DepthMap,
    levels: Vec<DepthLevel>,
}

#[derive(Clone, Debug)]
struct DepthLevel {
    depth: Vec<f32>,
    /// One surface within the blur's reach.
    usable: Vec<bool>,
    /// Each pixel's noise variance ([`noise_variance`]).
    variance: Vec<f32>,
}

/// One level of a frame with depth, as a fit reads it.
struct Level<'a> {
    width: usize,
    height: usize,
    grey: &'a [f32],
    depth: &'a [f32],
    usable: &'a [bool],
    variance: &'a [f32],
    camera: Pinhole,
    /// [`OCCLUSION_REL`] at this level.
    occlusion_rel: f64,
}

/// Depth reduced by a whole `factor`: the block's mean where all of it is
/// finite and of one surface, else not finite.
fn depth_down(width: usize, height: usize, depth: &[f32], factor: usize) -> (usize, usize, Vec<f32>) {
    let (w, h) = (width / factor, height / factor);
    let mut out = vec![f32::INFINITY; w * h];
    for y in 0..h {
        for x in 0..w {
            let (mut lo, mut hi, mut sum) = (f32::INFINITY, 0.0f32, 0.0f32);
            for dy in 0..factor {
                for dx in 0..factor {
                    let z = depth[(y * factor + dy) * width + x * factor + dx];
                    lo = lo.min(z);
                    hi = hi.max(z);
                    sum += z;
                }
            }
            if hi.is_finite() && lo > 0.0 && hi <= lo * (1.0 + 2.0 * EDGE_REL) {
                out[y * w + x] = sum / (factor * factor) as f32;
            }
        }
    }
    (w, h, out)
}

/// Where no depth edge is within `reach` pixels: an edge is where a
/// neighbour's depth is missing or differs by more than `EDGE_REL` (a
/// slanted surface changes its depth by far less from pixel to pixel).
fn usable(width: usize, height: usize, depth: &[f32], reach: usize) -> Vec<bool> {
    let edge: Vec<bool> = (0..width * height)
        .map(|k| {
            let (x, y) = (k % width, k / width);
            let z = depth[k];
            let differs = |n: f32| !(n.is_finite() && (n - z).abs() <= EDGE_REL * z);
            !(z.is_finite() && z > 0.0)
                || (x > 0 && differs(depth[k - 1]))
                || (x + 1 < width && differs(depth[k + 1]))
                || (y > 0 && differs(depth[k - width]))
                || (y + 1 < height && differs(depth[k + width]))
        })
        .collect();
    // Distance to the nearest edge along rows, then the square window.
    let mut near = vec![false; width * height];
    for y in 0..height {
        for x in 0..width {
            let (x0, x1) = (x.saturating_sub(reach), (x + reach).min(width - 1));
            near[y * width + x] = edge[y * width + x0..=y * width + x1].iter().any(|e| *e);
        }
    }
    let mut out = vec![false; width * height];
    for y in reach..height.saturating_sub(reach) {
        for x in reach..width.saturating_sub(reach) {
            out[y * width + x] = !(y - reach..=y + reach).any(|yy| near[yy * width + x]);
        }
    }
    out
}

impl FrameDepth {
    /// The depth `map` of the frame whose alignment pyramid is `pyramid`;
    /// `None` where their sizes do not match (the pyramid reduces large
    /// frames by a whole factor first, and the depth with it).
    ///
    /// Every level is blurred, the finest too: interpolating unblurred noise
    /// between pixels lowers its variance, which would pull the fit towards
    /// motions that put pixels between pixels.
    pub fn new(pyramid: &Pyramid, map: DepthMap) -> Option<FrameDepth> {
        let (w0, h0, _) = pyramid.level(0);
        let factor = map.width / w0.max(1);
        if factor == 0
            || map.width / factor != w0
            || map.height / factor != h0
            || map.depth.len() != map.width * map.height
        {
            return None;
        }
        let mut z = if factor > 1 {
            depth_down(map.width, map.height, &map.depth, factor).2
        } else {
            map.depth.clone()
        };
        let mut levels = Vec::new();
        let (mut pw, mut ph) = (w0, h0);
        for k in 0..pyramid.levels() {
            let (w, h, grey) = pyramid.level(k);
            if k > 0 {
                z = depth_down(pw, ph, &z, 2).2;
            }
            if z.len() != w * h {
                return None;
            }
            levels.push(DepthLevel {
                usable: usable(w, h, &z, MARGIN),
                variance: noise_variance(grey, w, h),
                depth: z.clone(),
            });
            (pw, ph) = (w, h);
        }
        Some(FrameDepth { map, levels })
    }
}

/// The levels of a frame as a fit reads them, with the camera of each: a
/// level's pixel `i` covers `2i` and `2i + 1` of the one below, so its
/// focal length halves and its centre is `(c + ½)/2 − ½`.
fn levels<'a>(pyramid: &'a Pyramid, depth: &'a FrameDepth, camera: &Pinhole) -> Vec<Level<'a>> {
    let mut cam = *camera;
    (0..pyramid.levels().min(depth.levels.len()))
        .map(|k| {
            let (width, height, grey) = pyramid.level(k);
            if k > 0 {
                cam = Pinhole {
                    focal_px: cam.focal_px / 2.0,
                    cx: (cam.cx + 0.5) / 2.0 - 0.5,
                    cy: (cam.cy + 0.5) / 2.0 - 0.5,
                };
            }
            let d = &depth.levels[k];
            Level {
                width,
                height,
                grey,
                depth: &d.depth,
                usable: &d.usable,
                variance: &d.variance,
                camera: cam,
                occlusion_rel: OCCLUSION_REL * f64::from(1u32 << k.min(16)),
            }
        })
        .collect()
}

/// Each pixel's noise variance, from the (blurred) level alone: the local
/// mean square of what a further Gaussian blur (σ = 1 px) removes, times 6.
/// Of white noise blurred by `g`, the high-pass `(g − g∗g)` keeps
/// `Σ(g − g∗g)² / Σg² = (1/24π) / (1/4π) = 1/6` of the variance. Detail
/// passes too, so detailed places count as noisier than they are; that
/// costs a little precision but, unlike residuals, does not depend on the
/// motion being fitted (a misaligned place would weigh itself out). A
/// render's noise differs from place to place (none on open ground, much
/// in shadowed crevices), so each pixel is weighed by its own.
pub(super) fn noise_variance(grey: &[f32], width: usize, height: usize) -> Vec<f32> {
    const PASSED: f64 = 1.0 / 6.0;
    let smooth = align::blur(width, height, grey);
    let stride = width + 1;
    let mut sum = vec![0.0f64; stride * (height + 1)];
    for y in 0..height {
        for x in 0..width {
            let h = f64::from(grey[y * width + x] - smooth[y * width + x]);
            let k = (y + 1) * stride + x + 1;
            sum[k] = h * h + sum[k - 1] + sum[k - stride] - sum[k - stride - 1];
        }
    }
    (0..width * height)
        .map(|k| {
            let (x, y) = (k % width, k / width);
            let (x0, y0) = (x.saturating_sub(NOISE_REACH), y.saturating_sub(NOISE_REACH));
            let (x1, y1) = ((x + NOISE_REACH + 1).min(width), (y + NOISE_REACH + 1).min(height));
            let area = ((x1 - x0) * (y1 - y0)) as f64;
            let total = sum[y1 * stride + x1] - sum[y0 * stride + x1] - sum[y1 * stride + x0] + sum[y0 * stride + x0];
            (total / area / PASSED).max(MIN_VARIANCE) as f32
        })
        .collect()
}

/// The normal equations over `(δω, δt, a, b)`.
type Normal = align::Normal<8>;

impl Normal {
    /// `H` with the parameters `free` does not move taken out (their rows
    /// and columns those of the identity).
    fn matrix_of(&self, free: Free) -> nalgebra::SMatrix<f64, 8, 8> {
        free_part(&self.h, free, 1.0)
    }

    /// The tiles' score spread `M` with the parameters `free` does not move
    /// taken out (their rows and columns zero).
    fn meat_of(&self, free: Free) -> nalgebra::SMatrix<f64, 8, 8> {
        free_part(&self.meat, free, 0.0)
    }

    /// `g` with the parameters `free` does not move at zero.
    fn g_of(&self, free: Free) -> [f64; 8] {
        std::array::from_fn(|k| {
            if free == Free::Rotation && (3..6).contains(&k) {
                0.0
            } else {
                self.g[k]
            }
        })
    }
}

/// The current estimate.
#[derive(Clone, Copy)]
struct State {
    r: DMat3,
    t: DVec3,
    gain: f64,
    offset: f64,
}

/// The residual and Jacobian at each pixel that takes part, passed to `each`.
fn for_pixels(i: &Level, j: &Level, s: &State, block: usize, mut each: impl FnMut(usize, f64, [f64; 8])) {
    let (c, cj) = (&i.camera, &j.camera);
    for y in block * ROWS_PER_BLOCK..((block + 1) * ROWS_PER_BLOCK).min(i.height) {
        for x in 0..i.width {
            let k = y * i.width + x;
            if !i.usable[k] {
                continue;
            }
            let z = f64::from(i.depth[k]);
            let p = DVec3::new(
                (x as f64 - c.cx) / c.focal_px * z,
                (y as f64 - c.cy) / c.focal_px * z,
                z,
            );
            let rp = s.r * p;
            let q = rp + s.t;
            if q.z <= 0.0 {
                continue;
            }
            let (u, v) = (cj.cx + cj.focal_px * q.x / q.z, cj.cy + cj.focal_px * q.y / q.z);
            let Some((val, gx, gy)) = align::sample(j.grey, j.width, j.height, u, v) else {
                continue;
            };
            // Seen there, not hidden behind something nearer, and clear of
            // the second frame's depth edges too.
            let near = (v.round() as usize).min(j.height - 1) * j.width + (u.round() as usize).min(j.width - 1);
            let seen = f64::from(j.depth[near]);
            if !j.usable[near] || !seen.is_finite() || (seen - q.z).abs() > i.occlusion_rel * q.z {
                continue;
            }
            let ix = f64::from(i.grey[k]);
            let r = val - s.gain * ix - s.offset;
            // The mean of both frames' gradients (Benhimane & Malis 2004):
            // J's own gradient correlates with J's noise in the residual
            // wherever the noise changes from place to place, which pulls
            // the fit; I's does the opposite, and the mean cancels.
            let gi = (
                0.5 * f64::from(i.grey[k + 1] - i.grey[k - 1]),
                0.5 * f64::from(i.grey[k + i.width] - i.grey[k - i.width]),
            );
            let (gx, gy) = (0.5 * (gx + s.gain * gi.0), 0.5 * (gy + s.gain * gi.1));
            // ∇J · ∂π/∂X′.
            let (iz, f) = (1.0 / q.z, cj.focal_px);
            let d = DVec3::new(gx * f * iz, gy * f * iz, -(gx * f * q.x + gy * f * q.y) * iz * iz);
            // ∂X′/∂δω = −[R X]ₓ, and d · (δω × R X) = δω · (R X × d).
            let dw = rp.cross(d);
            each(k, r, [dw.x, dw.y, dw.z, d.x, d.y, d.z, -ix, -1.0]);
        }
    }
}

fn normal_equations(i: &Level, j: &Level, s: &State) -> Normal {
    let blocks: Vec<Normal> = (0..i.height.div_ceil(ROWS_PER_BLOCK))
        .into_par_iter()
        .map(|block| {
            let mut n = Normal::default();
            let mut scores = align::TileScores::new(i.width);
            for_pixels(i, j, s, block, |k, r, jac| {
                // Both frames' noise, the second's taken as the first's.
                let var = 2.0 * f64::from(i.variance[k]);
                // Inverse variance, and Cauchy's weight for what the noise
                // does not explain.
                let w = 1.0 / var / (1.0 + r * r / (OUTLIER_SIGMAS * OUTLIER_SIGMAS * var));
                n.push(w, &jac, r);
                scores.push(k % i.width, w, &jac, r);
            });
            n.add_scores(&scores);
            n
        })
        .collect();
    let mut total = Normal::default();
    for b in &blocks {
        total.add(b);
    }
    total
}

/// Aligns `second` to `first`, each frame with its depth, for
/// the pinhole `camera` of the frames' own size, from `start`; `None` where
/// too few pixels take part or the fit runs away.
pub fn align(
    first: (&Pyramid, &FrameDepth),
    second: (&Pyramid, &FrameDepth),
    camera: &Pinhole,
    start: RigidMotion,
) -> Option<DirectFit> {
    let li = levels(first.0, first.1, camera);
    let lj = levels(second.0, second.1, camera);
    if li.is_empty() || li.len() != lj.len() {
        return None;
    }
    let mut s = State {
        r: start.r,
        t: start.t,
        gain: 1.0,
        offset: 0.0,
    };
    for k in (0..li.len()).rev() {
        match descend(&li[k], &lj[k], s, Free::All) {
            Descent::Done(next) => s = next,
            Descent::TooFewPixels if k > 0 => {}
            _ => return None,
        }
    }
    let (i, j) = (&li[0], &lj[0]);
    let moving = fitted(i, j, &s, Free::All)?;
    // The same with the camera only turning: where the translation does
    // not lower the cost by more than chance would, there is no parallax
    // to fit, and the turn is measured without trading against it.
    let turning = match descend(i, j, State { t: DVec3::ZERO, ..s }, Free::Rotation) {
        Descent::Done(still) => fitted(i, j, &still, Free::Rotation),
        _ => None,
    };
    // Neighbouring blurred pixels share their noise: the sums count each
    // independent residual `BLUR_AREA` times.
    // The two fits may count a few pixels differently: their costs are
    // compared per pixel, over the moving fit's count.
    let n = moving.1.pixels as f64;
    let s2 = moving.1.rss / (n - 8.0).max(1.0) * BLUR_AREA;
    // A translation too weak to lower the cost by much can still move the
    // turn (a small, noisy frame): then the turn is the moving fit's.
    let (spin_moving, sigma_moving) = super::spin_with_sigma(&moving.0.motion, &moving.0.rotation_cov);
    let same_turn = |t: &DirectFit| {
        let (spin, _) = super::spin_with_sigma(&t.motion, &t.rotation_cov);
        (spin - spin_moving).abs() <= TURN_MOVED_INTERVALS * super::DEPTH_INTERVAL_SIGMAS * sigma_moving
    };
    Some(match turning {
        Some(t) if (t.1.rss / t.1.pixels as f64 - moving.1.rss / n) * n / s2 < PARALLAX_CHI2 && same_turn(&t.0) => t.0,
        _ => moving.0,
    })
}

/// The symmetric matrix whose upper triangle is `upper`, with the rows and
/// columns of the parameters `free` does not move zero but for `held` on
/// their diagonal.
fn free_part(upper: &[[f64; 8]; 8], free: Free, held: f64) -> nalgebra::SMatrix<f64, 8, 8> {
    let is_held = |k: usize| free == Free::Rotation && (3..6).contains(&k);
    nalgebra::SMatrix::from_fn(|i, j| match (is_held(i), is_held(j)) {
        (false, false) if i <= j => upper[i][j],
        (false, false) => upper[j][i],
        _ if i == j => held,
        _ => 0.0,
    })
}

/// Which parameters a fit moves.
#[derive(Clone, Copy, PartialEq)]
enum Free {
    All,
    /// The translation held at zero.
    Rotation,
}

enum Descent {
    Done(State),
    TooFewPixels,
    Failed,
}

/// Gauss–Newton steps on one level from `s` until they move the image by
/// less than `STEP_TOL_PX`.
fn descend(i: &Level, j: &Level, mut s: State, free: Free) -> Descent {
    let reach = 0.5 * (i.width as f64).hypot(i.height as f64);
    let Some(typical_z) = median_depth(i) else {
        return Descent::Failed;
    };
    for _ in 0..MAX_STEPS {
        let n = normal_equations(i, j, &s);
        if n.pixels < MIN_PIXELS {
            return Descent::TooFewPixels;
        }
        let Some(inverse) = n.matrix_of(free).try_inverse() else {
            return Descent::Failed;
        };
        let step = -(inverse * nalgebra::SVector::<f64, 8>::from_column_slice(&n.g_of(free)));
        if !step.iter().all(|v| v.is_finite()) {
            return Descent::Failed;
        }
        let w = DVec3::new(step[0], step[1], step[2]);
        s.r = super::motion::turned(w, s.r);
        let dt = DVec3::new(step[3], step[4], step[5]);
        s.t += dt;
        s.gain += step[6];
        s.offset += step[7];
        // A turn past a few degrees between frames is a runaway.
        if angle_of(&s.r) > MAX_TURN {
            return Descent::Failed;
        }
        if w.length() * reach + dt.length() / typical_z * i.camera.focal_px < STEP_TOL_PX {
            break;
        }
    }
    Descent::Done(s)
}

/// The fit at `s` on the finest level, with the covariance of its rotation.
fn fitted(i: &Level, j: &Level, s: &State, free: Free) -> Option<(DirectFit, Normal)> {
    let n = normal_equations(i, j, s);
    if n.pixels < MIN_PIXELS {
        return None;
    }
    let dof = if free == Free::All { 8 } else { 5 };
    let cov = align::covariance(&n, &n.matrix_of(free).try_inverse()?, &n.meat_of(free), dof, 0..3);
    let fit = DirectFit {
        motion: RigidMotion { r: s.r, t: s.t },
        rotation_cov: DMat3::from_cols_array(&std::array::from_fn(|k| cov[(k % 3, k / 3)])),
        pixels: n.pixels,
        parallax: free == Free::All,
    };
    Some((fit, n))
}

/// The largest turn between two frames the alignment follows (radians).
const MAX_TURN: f64 = 0.5;

fn angle_of(r: &DMat3) -> f64 {
    ((r.x_axis.x + r.y_axis.y + r.z_axis.z - 1.0) / 2.0)
        .clamp(-1.0, 1.0)
        .acos()
}

fn median_depth(l: &Level) -> Option<f64> {
    let mut z: Vec<f32> = l.depth.iter().copied().filter(|z| z.is_finite() && *z > 0.0).collect();
    if z.is_empty() {
        return None;
    }
    let mid = z.len() / 2;
    let (_, m, _) = z.select_nth_unstable_by(mid, f32::total_cmp);
    Some(f64::from(*m))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image_roll::GrayFrame;

    /// A textured wall with a bump, 4 units ahead, seen through a pinhole
    /// from a camera moved by `m` (OpenCV axes, `X′ = R X + t`): each
    /// pixel's grey and depth by casting its ray, plus noise.
    fn view(m: &RigidMotion, camera: &Pinhole, (w, h): (usize, usize), seed: u64) -> GrayFrame {
        let mut rng = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut noise = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let (mut pixels, mut depth) = (Vec::new(), Vec::new());
        // The camera's centre and axes in the first camera's frame.
        let (rt, centre) = (m.r.transpose(), -(m.r.transpose() * m.t));
        for y in 0..h {
            for x in 0..w {
                let ray = rt
                    * DVec3::new(
                        (x as f64 - camera.cx) / camera.focal_px,
                        (y as f64 - camera.cy) / camera.focal_px,
                        1.0,
                    );
                // The wall z = 4 − bump(x, y), by a few fixed-point steps.
                let mut s = (4.0 - centre.z) / ray.z;
                for _ in 0..20 {
                    let p = centre + s * ray;
                    let bump = 0.4 * (-(p.x * p.x + p.y * p.y) / 0.5).exp();
                    s = (4.0 - bump - centre.z) / ray.z;
                }
                let p = centre + s * ray;
                let tex = 0.5 + 0.2 * (7.0 * p.x).sin() * (5.0 * p.y).cos() + 0.1 * (19.0 * p.x + 13.0 * p.y).sin();
                pixels.push((tex + 0.02 * noise()) as f32);
                // View-axis depth in the moved camera.
                depth.push((m.r * p + m.t).z as f32);
            }
        }
        GrayFrame {
            width: w,
            height: h,
            pixels,
            depth: Some(DepthMap {
                width: w,
                height: h,
                depth,
            }),
        }
    }

    /// A camera stepping sideways while it pans and rolls: the fitted
    /// motion's turn about the view axis is the true one within a few of
    /// its standard deviations, which are small, though parallax moves the
    /// bump against the wall.
    #[test]
    fn recovers_a_moving_cameras_roll_through_parallax() {
        let (w, h) = (320, 180);
        let camera = Pinhole::from_fov_y(36f64.to_radians(), w, h);
        let truth = RigidMotion {
            r: DMat3::from_rotation_z(0.3f64.to_radians()) * DMat3::from_rotation_y(-2f64.to_radians()),
            t: DVec3::new(-0.14, 0.01, 0.0),
        };
        let first = view(
            &RigidMotion {
                r: DMat3::IDENTITY,
                t: DVec3::ZERO,
            },
            &camera,
            (w, h),
            1,
        );
        let second = view(&truth, &camera, (w, h), 2);
        let (pa, pb) = (Pyramid::new(&first), Pyramid::new(&second));
        let start = RigidMotion {
            r: DMat3::IDENTITY,
            t: DVec3::ZERO,
        };
        let (da, db) = (
            FrameDepth::new(&pa, first.depth.clone().unwrap()).unwrap(),
            FrameDepth::new(&pb, second.depth.clone().unwrap()).unwrap(),
        );
        let fit = align((&pa, &da), (&pb, &db), &camera, start).expect("a fit");
        assert!(fit.parallax);
        let off = fit.motion.r * truth.r.transpose();
        let roll_error = off.y_axis.x.atan2(off.x_axis.x);
        let sigma = fit.rotation_cov.z_axis.z.sqrt();
        assert!(sigma < 5e-5, "σ {sigma}");
        assert!(
            roll_error.abs() < 4.0 * sigma,
            "roll off by {roll_error} rad, σ {sigma}"
        );
        assert!((fit.motion.t - truth.t).length() < 5e-3, "t {:?}", fit.motion.t);
    }
}
