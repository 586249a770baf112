//! The fine stage: direct alignment of two grey frames by Gauss–Newton
//! (Lucas & Kanade 1981, in the forward-additive form of Baker & Matthews
//! 2004, "Lucas–Kanade 20 Years On", §2).
//!
//! Over `p = (θ, tₓ, t_y, a, b)` it minimises
//!
//! ```text
//! E(p) = Σₓ ( J(W(x; p)) − a·I(x) − b )²,    W(x; p) = c + R(θ)(x − c) + t
//! ```
//!
//! where `I` is the earlier frame and `J` the later one, both slightly
//! blurred; `x` runs over `I`'s pixel centres, `c` is the image centre and
//! `R(θ) = [[cos θ, −sin θ], [sin θ, cos θ]]` in pixel coordinates. Rows grow
//! downwards, so `θ > 0` turns the content clockwise on screen. `J` is
//! evaluated between pixels by Catmull–Rom interpolation, whose derivative
//! gives `∇J`. Each step solves the 5×5 normal equations of the linearised
//! residual `r`, with
//!
//! ```text
//! ∂r/∂θ = g·R′(θ)(x − c),   ∂r/∂t = g,   ∂r/∂a = −I(x),   ∂r/∂b = −1,   g = ½ (∇J(W) + a R(θ) ∇I(x))
//! ```
//!
//! `g` the mean of both frames' gradients (Benhimane & Malis 2004, ESM):
//! `∇J` alone correlates with `J`'s noise in `r` wherever the noise changes
//! from place to place, which biases the turn. The sums run over the
//! pixels whose `W(x)` lies inside `J`. The shift and the
//! brightness gain and offset are fitted with the turn, so a fly-by's
//! moving content and changing shading do not pull the turn. It runs coarse
//! to fine over a pyramid of halved frames, so shifts of many pixels are
//! found too.

use super::GrayFrame;
use rayon::prelude::*;

/// Frames are aligned at their own resolution up to this longer side;
/// larger ones are first box-filtered down by a whole factor (more pixels
/// add time, not accuracy, at this size).
const MAX_SIDE: usize = 1024;
/// Standard deviation of the Gaussian blur of every level, in its pixels:
/// it makes the frames smooth enough for interpolation between pixels to be
/// accurate; being round, it does not change under a turn.
const BLUR_SIGMA: f64 = 1.0;
/// Pixels this close to a level's border are not used: the blur there
/// repeats the border instead of seeing the true neighbours, which would
/// differ between a frame and its turned copy.
pub(super) const MARGIN: usize = (3.0 * BLUR_SIGMA) as usize + 1;
/// The pyramid stops before a level's shorter side falls below this.
const COARSEST_SIDE: usize = 20;
/// Most Gauss–Newton steps per level.
const MAX_STEPS: usize = 30;
/// A level is done when a step moves no pixel by more than this (pixels).
const STEP_TOL: f64 = 1e-5;
/// Rows per block of the sum: fixed, so that the sum is taken in the same
/// order whatever the thread count (bit-identical results). Each block is
/// also a row of the covariance's tiles ([`SCORE_TILE`]).
const ROWS_PER_BLOCK: usize = SCORE_TILE;
/// Side of the square tiles over which the fit's scores are summed before
/// their spread is taken (the sandwich's `M` in [`covariance`]), pixels:
/// wider than the reach over which neighbouring pixels share their noise
/// (the blur's 3σ, a renderer's own pixel filter) or a misfit.
pub(super) const SCORE_TILE: usize = 16;

/// One pyramid level: blurred grey levels.
struct Level {
    width: usize,
    height: usize,
    pixels: Vec<f32>,
}

/// A frame's alignment pyramid, finest level first.
pub struct Pyramid {
    levels: Vec<Level>,
}

/// The motion from one frame to the next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// The turn about the image centre, radians, positive clockwise on screen.
    pub turn: f64,
    /// The shift in pixels of the finest level, `+x` right and `+y` down.
    pub shift: [f64; 2],
    /// Brightness gain and offset: `J ≈ gain·I + offset`.
    pub gain: f64,
    /// See `gain`.
    pub offset: f64,
    /// The standard deviation of `turn` from the fit (radians), by
    /// [`covariance`].
    pub turn_sigma: f64,
}

impl Motion {
    /// A turn alone, of unknown precision: where the alignment found
    /// nothing better than the spectra's first estimate.
    pub fn turn_only(turn: f64) -> Motion {
        Motion {
            turn,
            shift: [0.0, 0.0],
            gain: 1.0,
            offset: 0.0,
            turn_sigma: f64::INFINITY,
        }
    }
}

/// How many pixels share one pixel's noise after the blur: the area of the
/// Gaussian, `4πσ²`.
pub(super) const BLUR_AREA: f64 = 4.0 * std::f64::consts::PI * BLUR_SIGMA * BLUR_SIGMA;

pub(super) fn blur(width: usize, height: usize, pixels: &[f32]) -> Vec<f32> {
    let radius = (3.0 * BLUR_SIGMA).ceil() as isize;
    let kernel: Vec<f32> = (-radius..=radius)
        .map(|i| (-(i * i) as f64 / (2.0 * BLUR_SIGMA * BLUR_SIGMA)).exp())
        .map(|w| w as f32)
        .collect();
    let total: f32 = kernel.iter().sum();
    let kernel: Vec<f32> = kernel.iter().map(|w| w / total).collect();
    // Edges repeat the border pixel.
    let pass = |src: &[f32], len: usize, stride: usize, lines: usize, line_stride: usize| {
        let mut dst = vec![0.0; src.len()];
        for l in 0..lines {
            for i in 0..len {
                let mut acc = 0.0;
                for (k, w) in kernel.iter().enumerate() {
                    let j = (i as isize + k as isize - radius).clamp(0, len as isize - 1) as usize;
                    acc += w * src[l * line_stride + j * stride];
                }
                dst[l * line_stride + i * stride] = acc;
            }
        }
        dst
    };
    let rows = pass(pixels, width, 1, height, width);
    pass(&rows, height, width, width, 1)
}

/// Average `factor × factor` blocks (the last partial row and column are dropped).
fn box_down(width: usize, height: usize, pixels: &[f32], factor: usize) -> (usize, usize, Vec<f32>) {
    let (w, h) = (width / factor, height / factor);
    let scale = 1.0 / (factor * factor) as f32;
    let mut out = vec![0.0; w * h];
    for y in 0..h {
        for x in 0..w {
            let mut acc = 0.0;
            for dy in 0..factor {
                for dx in 0..factor {
                    acc += pixels[(y * factor + dy) * width + x * factor + dx];
                }
            }
            out[y * w + x] = acc * scale;
        }
    }
    (w, h, out)
}

impl Pyramid {
    /// The pyramid of `frame`: blurred, and halved until the coarsest level is small.
    pub fn new(frame: &GrayFrame) -> Pyramid {
        let factor = frame.width.max(frame.height).div_ceil(MAX_SIDE).max(1);
        let (mut w, mut h, mut base) = if factor > 1 {
            box_down(frame.width, frame.height, &frame.pixels, factor)
        } else {
            (frame.width, frame.height, frame.pixels.clone())
        };
        let mut levels = Vec::new();
        loop {
            let pixels = blur(w, h, &base);
            levels.push(Level {
                width: w,
                height: h,
                pixels,
            });
            if w.min(h) / 2 < COARSEST_SIDE {
                break;
            }
            (w, h, base) = box_down(w, h, &levels.last().unwrap().pixels, 2);
        }
        Pyramid { levels }
    }

    /// The finest level's size and blurred grey values (frames larger than
    /// `MAX_SIDE` are reduced by a whole factor first).
    pub fn finest(&self) -> (usize, usize, &[f32]) {
        self.level(0)
    }

    /// Level `k`'s size and blurred grey values (0 the finest; each halves
    /// the one before, its pixel `i` covering pixels `2i` and `2i + 1`).
    pub(super) fn level(&self, k: usize) -> (usize, usize, &[f32]) {
        let l = &self.levels[k];
        (l.width, l.height, &l.pixels)
    }

    /// The number of levels.
    pub(super) fn levels(&self) -> usize {
        self.levels.len()
    }
}

/// The parameters' covariance from `H⁻¹` and the sums in `n`, the larger
/// (by the summed variance of the parameters `judged`) of two estimates:
///
/// - `s² H⁻¹ · BLUR_AREA`, `s²` the residuals' mean square over the
///   `free` parameters' degrees of freedom: white noise, blurred by the
///   pyramid, so that each independent residual counts `BLUR_AREA` times;
/// - the sandwich `H⁻¹ M H⁻¹`, `M` the spread of the tiles' scores
///   ([`Normal`]; White 1980, summed by tiles as cluster-robust errors are,
///   Liang & Zeger 1986). It needs no model of the noise: it counts noise
///   that neighbouring pixels share (a renderer's pixel filter) and misfit
///   that lies in patches.
///
/// On grainy frames the first is the larger, on clean ones (a cache's, an
/// image editor's turn) the second. Either alone falls short: at the depth
/// interval's factor, on flyby's EXR fly-bys at 640×360, the first covered
/// 61 % of one clean fly-by's spins, the second 66 % of one grainy one's.
pub(super) fn covariance<const N: usize>(
    n: &Normal<N>,
    h_inverse: &nalgebra::SMatrix<f64, N, N>,
    meat: &nalgebra::SMatrix<f64, N, N>,
    free: usize,
    judged: std::ops::Range<usize>,
) -> nalgebra::SMatrix<f64, N, N> {
    let white = h_inverse * (n.rss / (n.pixels as f64 - free as f64).max(1.0) * BLUR_AREA);
    let sandwich = h_inverse * meat * h_inverse;
    let size = |c: &nalgebra::SMatrix<f64, N, N>| judged.clone().map(|k| c[(k, k)]).sum::<f64>();
    if size(&sandwich) > size(&white) {
        sandwich
    } else {
        white
    }
}

/// Catmull–Rom weights of the four taps around a point `t ∈ [0, 1)` past
/// the second, and their derivatives.
pub(super) fn catmull_rom(t: f32) -> ([f32; 4], [f32; 4]) {
    let (t2, t3) = (t * t, t * t * t);
    (
        [
            0.5 * (-t3 + 2.0 * t2 - t),
            0.5 * (3.0 * t3 - 5.0 * t2 + 2.0),
            0.5 * (-3.0 * t3 + 4.0 * t2 + t),
            0.5 * (t3 - t2),
        ],
        [
            0.5 * (-3.0 * t2 + 4.0 * t - 1.0),
            0.5 * (9.0 * t2 - 10.0 * t),
            0.5 * (-9.0 * t2 + 8.0 * t + 1.0),
            0.5 * (3.0 * t2 - 2.0 * t),
        ],
    )
}

/// A blurred level's grey and its gradient at `(u, v)` (pixels) by
/// Catmull–Rom, `None` unless all four taps are inside, clear of its border.
pub(super) fn sample(pixels: &[f32], width: usize, height: usize, u: f64, v: f64) -> Option<(f64, f64, f64)> {
    let (lo, hi_u, hi_v) = (
        (MARGIN + 1) as f64,
        width.saturating_sub(MARGIN + 2) as f64,
        height.saturating_sub(MARGIN + 2) as f64,
    );
    if !(u >= lo && v >= lo && u < hi_u && v < hi_v) {
        return None;
    }
    let (u0, v0) = (u.floor(), v.floor());
    let (wx, dwx) = catmull_rom((u - u0) as f32);
    let (wy, dwy) = catmull_rom((v - v0) as f32);
    let (u0, v0) = (u0 as usize - 1, v0 as usize - 1);
    let (mut val, mut gx, mut gy) = (0.0f32, 0.0f32, 0.0f32);
    for r in 0..4 {
        let row = &pixels[(v0 + r) * width + u0..][..4];
        let (mut a, mut b) = (0.0f32, 0.0f32);
        for k in 0..4 {
            a += wx[k] * row[k];
            b += dwx[k] * row[k];
        }
        val += wy[r] * a;
        gx += wy[r] * b;
        gy += dwy[r] * a;
    }
    Some((f64::from(val), f64::from(gx), f64::from(gy)))
}

/// The normal equations `H Δ = −g` of `N` parameters summed over some
/// pixels (upper triangle of H), the residuals' sum of squares, and the
/// spread of the scores of square tiles, `M = Σ_b s_b s_bᵀ` with
/// `s_b = Σ_{x∈b} w J r` (upper triangle).
#[derive(Clone, Copy)]
pub(super) struct Normal<const N: usize> {
    pub(super) h: [[f64; N]; N],
    pub(super) g: [f64; N],
    pub(super) rss: f64,
    pub(super) pixels: usize,
    pub(super) meat: [[f64; N]; N],
}

impl<const N: usize> Default for Normal<N> {
    fn default() -> Self {
        Normal {
            h: [[0.0; N]; N],
            g: [0.0; N],
            rss: 0.0,
            pixels: 0,
            meat: [[0.0; N]; N],
        }
    }
}

/// The symmetric matrix whose upper triangle is `upper`.
fn symmetric<const N: usize>(upper: &[[f64; N]; N]) -> nalgebra::SMatrix<f64, N, N> {
    nalgebra::SMatrix::from_fn(|i, j| if i <= j { upper[i][j] } else { upper[j][i] })
}

/// The scores `w J r` of one row of tiles, summed tile by tile.
pub(super) struct TileScores<const N: usize> {
    tiles: Vec<[f64; N]>,
}

impl<const N: usize> TileScores<N> {
    /// For a row of tiles across `width` pixels.
    pub(super) fn new(width: usize) -> Self {
        TileScores {
            tiles: vec![[0.0; N]; width.div_ceil(SCORE_TILE)],
        }
    }

    /// Adds pixel column `x`'s residual `r` with gradient `jac` and weight `w`.
    pub(super) fn push(&mut self, x: usize, w: f64, jac: &[f64; N], r: f64) {
        for (s, j) in self.tiles[x / SCORE_TILE].iter_mut().zip(jac) {
            *s += w * j * r;
        }
    }
}

impl<const N: usize> Normal<N> {
    /// Adds one residual `r` with gradient `jac` and weight `w`.
    pub(super) fn push(&mut self, w: f64, jac: &[f64; N], r: f64) {
        for a in 0..N {
            for b in a..N {
                self.h[a][b] += w * jac[a] * jac[b];
            }
            self.g[a] += w * jac[a] * r;
        }
        self.rss += w * r * r;
        self.pixels += 1;
    }

    pub(super) fn add(&mut self, other: &Normal<N>) {
        for i in 0..N {
            for j in i..N {
                self.h[i][j] += other.h[i][j];
                self.meat[i][j] += other.meat[i][j];
            }
            self.g[i] += other.g[i];
        }
        self.rss += other.rss;
        self.pixels += other.pixels;
    }

    /// Adds a row of tiles' scores to the spread `M`.
    pub(super) fn add_scores(&mut self, scores: &TileScores<N>) {
        for s in &scores.tiles {
            for a in 0..N {
                for b in a..N {
                    self.meat[a][b] += s[a] * s[b];
                }
            }
        }
    }

    /// The whole symmetric `H`.
    pub(super) fn matrix(&self) -> nalgebra::SMatrix<f64, N, N> {
        symmetric(&self.h)
    }

    /// The whole symmetric `M`.
    pub(super) fn meat_matrix(&self) -> nalgebra::SMatrix<f64, N, N> {
        symmetric(&self.meat)
    }
}

impl Normal<5> {
    /// The step, by Gaussian elimination with partial pivoting; `None` when
    /// the system is singular (no detail to align on).
    fn solve(&self) -> Option<[f64; 5]> {
        let mut m = [[0.0; 6]; 5];
        for (i, row) in m.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().take(5).enumerate() {
                *v = if i <= j { self.h[i][j] } else { self.h[j][i] };
            }
            row[5] = -self.g[i];
        }
        let scale = (0..5).map(|i| m[i][i].abs()).fold(0.0, f64::max);
        for col in 0..5 {
            let pivot = (col..5).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
            // Relative to the largest diagonal entry, so the test does not
            // depend on the units; NaN fails it too.
            if m[pivot][col].abs().partial_cmp(&(1e-14 * scale)) != Some(std::cmp::Ordering::Greater) {
                return None;
            }
            m.swap(col, pivot);
            let top = m[col];
            for row in m.iter_mut().skip(col + 1) {
                let f = row[col] / top[col];
                for (v, t) in row.iter_mut().zip(top).skip(col) {
                    *v -= f * t;
                }
            }
        }
        let mut x = [0.0; 5];
        for i in (0..5).rev() {
            let s: f64 = (i + 1..5).map(|k| m[i][k] * x[k]).sum();
            x[i] = (m[i][5] - s) / m[i][i];
        }
        x.iter().all(|v| v.is_finite()).then_some(x)
    }
}

/// The normal equations of `E` at `p` on one level.
fn normal_equations(i: &Level, j: &Level, p: &[f64; 5]) -> Normal<5> {
    let (w, h) = (i.width, i.height);
    let (cx, cy) = ((w as f64 - 1.0) / 2.0, (h as f64 - 1.0) / 2.0);
    let (s, c) = p[0].sin_cos();
    let blocks: Vec<Normal<5>> = (0..h.div_ceil(ROWS_PER_BLOCK))
        .into_par_iter()
        .map(|block| {
            let mut n = Normal::default();
            let mut scores = TileScores::new(w);
            for y in (block * ROWS_PER_BLOCK..((block + 1) * ROWS_PER_BLOCK).min(h))
                .filter(|y| (MARGIN..h.saturating_sub(MARGIN)).contains(y))
            {
                let dy = y as f64 - cy;
                for x in MARGIN..w.saturating_sub(MARGIN) {
                    let dx = x as f64 - cx;
                    let u = cx + c * dx - s * dy + p[1];
                    let v = cy + s * dx + c * dy + p[2];
                    let Some((val, gx, gy)) = sample(&j.pixels, j.width, j.height, u, v) else {
                        continue;
                    };
                    let ix = i.pixels[y * w + x] as f64;
                    // The mean of J's gradient and I's carried over by the
                    // warp, `J(W(x)) ≈ a·I(x) + b` giving `∇J = a R ∇I`
                    // (Benhimane & Malis 2004): J's alone correlates with
                    // J's noise in `r` where the noise changes from place
                    // to place (a render's object against its clean
                    // background), which pulls the turn.
                    let (ix_x, ix_y) = (
                        0.5 * f64::from(i.pixels[y * w + x + 1] - i.pixels[y * w + x - 1]),
                        0.5 * f64::from(i.pixels[(y + 1) * w + x] - i.pixels[(y - 1) * w + x]),
                    );
                    let gx = 0.5 * (gx + p[3] * (c * ix_x - s * ix_y));
                    let gy = 0.5 * (gy + p[3] * (s * ix_x + c * ix_y));
                    let r = val - p[3] * ix - p[4];
                    let jac = [gx * (-s * dx - c * dy) + gy * (c * dx - s * dy), gx, gy, -ix, -1.0];
                    n.push(1.0, &jac, r);
                    scores.push(x, 1.0, &jac, r);
                }
            }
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

/// Align `next` to `reference` from a first guess of the turn (radians);
/// `None` when the frames have too little detail in common.
pub fn refine(reference: &Pyramid, next: &Pyramid, turn: f64) -> Option<Motion> {
    let mut p = [turn, 0.0, 0.0, 1.0, 0.0];
    for (k, (i, j)) in reference.levels.iter().zip(&next.levels).enumerate().rev() {
        let radius = 0.5 * ((i.width * i.width + i.height * i.height) as f64).sqrt();
        for _ in 0..MAX_STEPS {
            let n = normal_equations(i, j, &p);
            // At least a quarter of the frame must overlap.
            if n.pixels < i.width.saturating_sub(2 * MARGIN) * i.height.saturating_sub(2 * MARGIN) / 4 {
                return None;
            }
            let step = n.solve()?;
            for (q, d) in p.iter_mut().zip(step) {
                *q += d;
            }
            // A turn past 90° (or NaN) is no fit but a runaway.
            if p[0].abs().partial_cmp(&std::f64::consts::FRAC_PI_2) != Some(std::cmp::Ordering::Less) {
                return None;
            }
            if (step[0] * radius).abs() < STEP_TOL && step[1].hypot(step[2]) < STEP_TOL {
                break;
            }
        }
        if k > 0 {
            // Shifts double on the next finer level.
            p[1] *= 2.0;
            p[2] *= 2.0;
        }
    }
    let n = normal_equations(&reference.levels[0], &next.levels[0], &p);
    let turn_var = covariance(&n, &n.matrix().try_inverse()?, &n.meat_matrix(), 5, 0..1)[(0, 0)];
    Some(Motion {
        turn: p[0],
        shift: [p[1], p[2]],
        gain: p[3],
        offset: p[4],
        turn_sigma: turn_var.max(0.0).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Frames too small or too plain to align give `None`, never a panic
    /// (check-roll refuses them earlier; the library must not rely on it).
    #[test]
    fn tiny_and_blank_frames_do_not_align() {
        for (w, h) in [(1, 1), (3, 2), (9, 9), (1, 5000), (64, 64)] {
            let frame = GrayFrame {
                width: w,
                height: h,
                pixels: vec![0.5; w * h],
                depth: None,
            };
            let p = Pyramid::new(&frame);
            assert_eq!(refine(&p, &p, 0.0), None, "{w}×{h}");
        }
    }

    /// A smooth pattern turned by `turn` (radians, clockwise on screen)
    /// about the centre, with noise that neighbouring pixels share: white
    /// noise of a seeded generator averaged over 7×7 pixels, as a
    /// renderer's pixel filter spreads each sample (with the blur, that
    /// quintuples the area over which pixels share their noise).
    fn turned_with_shared_noise(turn: f64, seed: u64) -> GrayFrame {
        let (w, h) = (160, 120);
        let (cx, cy) = ((w as f64 - 1.0) / 2.0, (h as f64 - 1.0) / 2.0);
        let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut white = || {
            // xorshift64*: uniform in [−0.5, 0.5).
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let noise: Vec<f64> = (0..w * h).map(|_| white()).collect();
        let (s, c) = turn.sin_cos();
        let pixels = (0..w * h)
            .map(|k| {
                let (x, y) = ((k % w) as f64, (k / w) as f64);
                // The point of the unturned pattern that lands here.
                let (dx, dy) = (x - cx, y - cy);
                let (u, v) = (c * dx + s * dy, -s * dx + c * dy);
                let pattern = 0.5 + 0.2 * (u / 7.0).sin() * (v / 9.0).cos() + 0.1 * ((u + 2.0 * v) / 5.0).sin();
                let (x0, y0) = ((k % w).clamp(3, w - 4), (k / w).clamp(3, h - 4));
                let shared: f64 = (0..49)
                    .map(|i| noise[(y0 + i / 7 - 3) * w + x0 + i % 7 - 3])
                    .sum::<f64>()
                    / 49.0;
                (pattern + 0.7 * shared) as f32
            })
            .collect();
        GrayFrame {
            width: w,
            height: h,
            pixels,
            depth: None,
        }
    }

    /// The turn's σ counts noise that neighbouring pixels share: over
    /// draws of such noise, the turns' spread about the planted turn is
    /// the σ the fits give, within the spread's own sampling error.
    #[test]
    fn the_turns_sigma_is_the_spread_of_turns_over_noise_draws() {
        let planted = 0.5f64.to_radians();
        let draws = 80;
        let (mut square, mut sigma) = (0.0, 0.0);
        for d in 0..draws {
            let a = Pyramid::new(&turned_with_shared_noise(0.0, 2 * d + 1));
            let b = Pyramid::new(&turned_with_shared_noise(planted, 2 * d + 2));
            let m = refine(&a, &b, planted).expect("the pattern aligns");
            square += (m.turn - planted).powi(2);
            sigma += m.turn_sigma;
        }
        let (spread, sigma) = ((square / draws as f64).sqrt(), sigma / draws as f64);
        // 80 draws estimate a spread to about ±8 % (1/√(2·80)); allow 3 of
        // those. (Taking the noise as white blurred, the fits would say
        // a third less.)
        assert!(
            (spread / sigma - 1.0).abs() < 0.25,
            "the turns spread by {spread:e} rad, the fits say {sigma:e}"
        );
    }
}
