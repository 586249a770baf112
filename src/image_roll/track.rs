//! Point correspondences between two frames: corners of the first frame
//! (Shi & Tomasi 1994, "Good features to track": the smaller eigenvalue of
//! the structure tensor) followed into the second by pyramidal Lucas–Kanade
//! (Bouguet 2000), both from `kornia-imgproc`.
//!
//! Corners are spread over the frame, at most one per cell of
//! `CELL` pixels, so that no textured patch outweighs the rest, and kept
//! off an empty background's outline. The second frame is first brought
//! back onto the first by the whole-frame motion of [`super::align`], so
//! turns of several degrees and shifts of many pixels are followed as
//! easily as small ones; a track is kept only when tracking it back lands
//! within `ROUND_TRIP_TOL_PX` of where it started (Kalal et al. 2010,
//! forward–backward error).

use super::align::Motion;
use kornia_image::{Image, ImageSize};
use kornia_imgproc::features::gftt_response;
use kornia_imgproc::optical_flow_pyr_lk::{
    BorderMode, PyrLKParams, TermCriteria, build_lk_precomputed, calc_optical_flow_pyr_lk_with_precomputed,
};

/// Side of the cells that hold at most one corner each, pixels: about 900
/// corners at 640×360, 400 at 455×256.
const CELL: usize = 5;
/// A corner must have at least this share of the strongest corner's
/// response (OpenCV's `qualityLevel`), so that flat or noisy areas give none.
const QUALITY: f32 = 0.0001;
/// Corners this close to the border are not used: the tracker's window
/// (21 px) must fit inside the frame.
const BORDER: usize = 12;
/// Pyramid levels above the frame's own for the tracker (each halves it).
const LEVELS: usize = 3;
/// A track is kept when following it back lands this close to its start, pixels.
pub const ROUND_TRIP_TOL_PX: f64 = 0.5;

/// Half the tracker's window (21 px), pixels.
const HALF_WINDOW: usize = 10;
/// A pixel is flat when it differs from its four neighbours by less than
/// this: a render's empty background is one colour exactly, the object's
/// surface carries its shading and its sampling noise.
const FLAT_TOL: f32 = 1e-5;
/// Corners whose window holds more than this share of flat pixels are on
/// the outline against an empty background. The outline is where the
/// surface turns away from the view, a different place on the object in
/// every frame, so its tracks are not of fixed points.
const MAX_FLAT_SHARE: f64 = 0.05;

/// A frame as the tracker reads it.
pub struct TrackImage {
    image: Image<f32, 1>,
    /// Each pixel's high-pass energy ([`super::direct::noise_variance`]),
    /// made when a precision is first asked for.
    variance: std::sync::OnceLock<Vec<f32>>,
    /// Shi–Tomasi's corner response at each pixel (empty where it could
    /// not be computed), made when corners are first asked for: the pair's
    /// tracks and the adjustment pick from it with different bars.
    response: std::sync::OnceLock<Vec<f32>>,
    /// Counts of flat pixels above and left of each position (a summed-area
    /// table, `(width + 1) × (height + 1)`).
    flat: Vec<u32>,
}

impl TrackImage {
    /// `pixels`: `width × height` grey values, row-major.
    pub fn new(width: usize, height: usize, pixels: Vec<f32>) -> Option<TrackImage> {
        let at = |x: usize, y: usize| pixels[y * width + x];
        let mut flat = vec![0u32; (width + 1) * (height + 1)];
        for y in 0..height {
            for x in 0..width {
                let v = at(x, y);
                let near = [
                    (x > 0).then(|| at(x - 1, y)),
                    (x + 1 < width).then(|| at(x + 1, y)),
                    (y > 0).then(|| at(x, y - 1)),
                    (y + 1 < height).then(|| at(x, y + 1)),
                ];
                let is_flat = near.iter().flatten().all(|n| (n - v).abs() < FLAT_TOL);
                flat[(y + 1) * (width + 1) + x + 1] =
                    u32::from(is_flat) + flat[y * (width + 1) + x + 1] + flat[(y + 1) * (width + 1) + x]
                        - flat[y * (width + 1) + x];
            }
        }
        Image::new(ImageSize { width, height }, pixels)
            .ok()
            .map(|image| TrackImage {
                image,
                flat,
                variance: std::sync::OnceLock::new(),
                response: std::sync::OnceLock::new(),
            })
    }

    /// The share of flat pixels in the tracker's window about (x, y).
    fn flat_share(&self, x: usize, y: usize) -> f64 {
        let stride = self.width() + 1;
        let (x0, y0) = (x.saturating_sub(HALF_WINDOW), y.saturating_sub(HALF_WINDOW));
        let (x1, y1) = (
            (x + HALF_WINDOW + 1).min(self.width()),
            (y + HALF_WINDOW + 1).min(self.height()),
        );
        let f = &self.flat;
        let count = f[y1 * stride + x1] + f[y0 * stride + x0] - f[y0 * stride + x1] - f[y1 * stride + x0];
        f64::from(count) / ((x1 - x0) * (y1 - y0)) as f64
    }

    /// How well the tracker places the corner at `p`, as a weight matrix
    /// `[a, b, c]` = `[[a, b], [b, c]]`: Lucas & Kanade's inverse position
    /// covariance `G / σ²`, `G` the structure tensor over the tracker's
    /// window and `σ²` the window's mean high-pass energy
    /// ([`super::direct::noise_variance`]). That energy holds the render's
    /// noise and also fine detail, so the weight hardly changes with
    /// contrast and drops where the window is noisy or busy. On the
    /// dragon's PNG fly-by (spin error, rms a frame) equal weights gave
    /// 0.044°, `G` alone 0.032°, these 0.029°.
    pub fn precision(&self, p: [f32; 2]) -> [f64; 3] {
        let (w, h) = (self.width(), self.height());
        let px = self.image.as_slice();
        let (x, y) = (p[0].round() as usize, p[1].round() as usize);
        let (x0, y0) = (
            x.saturating_sub(HALF_WINDOW).max(1),
            y.saturating_sub(HALF_WINDOW).max(1),
        );
        let (x1, y1) = ((x + HALF_WINDOW + 1).min(w - 1), (y + HALF_WINDOW + 1).min(h - 1));
        let variance = self.variance.get_or_init(|| super::direct::noise_variance(px, w, h));
        let (mut g, mut var, mut n) = ([0.0f64; 3], 0.0f64, 0.0f64);
        for yy in y0..y1 {
            for xx in x0..x1 {
                let gx = 0.5 * f64::from(px[yy * w + xx + 1] - px[yy * w + xx - 1]);
                let gy = 0.5 * f64::from(px[(yy + 1) * w + xx] - px[(yy - 1) * w + xx]);
                g[0] += gx * gx;
                g[1] += gx * gy;
                g[2] += gy * gy;
                var += f64::from(variance[yy * w + xx]);
                n += 1.0;
            }
        }
        let var = (var / n.max(1.0)).max(f64::MIN_POSITIVE);
        g.map(|v| v / var)
    }

    fn width(&self) -> usize {
        self.image.width()
    }

    fn height(&self) -> usize {
        self.image.height()
    }

    /// The frame's corners, strongest per cell, in pixel coordinates
    /// (`x` right, `y` down, the first pixel's centre at (0, 0)).
    pub fn corners(&self) -> Vec<[f32; 2]> {
        self.corners_above(QUALITY)
    }

    /// The corners whose response is at least `quality` times the strongest's.
    pub fn corners_above(&self, quality: f32) -> Vec<[f32; 2]> {
        let (w, h) = (self.width(), self.height());
        let r = self.response.get_or_init(|| {
            let Ok(mut response) = Image::from_size_val(self.image.size(), 0.0f32) else {
                return Vec::new();
            };
            if gftt_response(&self.image, &mut response, 3, 5, true).is_err() {
                return Vec::new();
            }
            response.as_slice().to_vec()
        });
        if r.len() != w * h {
            return Vec::new();
        }
        let strongest = r.iter().copied().fold(0.0f32, f32::max);
        if strongest <= 0.0 || w <= 2 * BORDER || h <= 2 * BORDER {
            return Vec::new();
        }
        let floor = quality * strongest;
        let mut corners = Vec::new();
        for cy in (BORDER..h - BORDER).step_by(CELL) {
            for cx in (BORDER..w - BORDER).step_by(CELL) {
                let mut best: Option<(f32, usize, usize)> = None;
                for y in cy..(cy + CELL).min(h - BORDER) {
                    for x in cx..(cx + CELL).min(w - BORDER) {
                        let v = r[y * w + x];
                        if v >= floor && best.is_none_or(|(b, _, _)| v > b) {
                            best = Some((v, x, y));
                        }
                    }
                }
                if let Some((_, x, y)) = best
                    && self.flat_share(x, y) <= MAX_FLAT_SHARE
                {
                    corners.push([x as f32, y as f32]);
                }
            }
        }
        corners
    }
}

/// The whole picture's motion `W(x) = c + R(θ)(x − c) + t` of a point.
fn moved(m: &Motion, centre: (f64, f64), p: [f64; 2]) -> [f64; 2] {
    let (s, c) = m.turn.sin_cos();
    let (dx, dy) = (p[0] - centre.0, p[1] - centre.1);
    [
        centre.0 + c * dx - s * dy + m.shift[0],
        centre.1 + s * dx + c * dy + m.shift[1],
    ]
}

/// The second frame brought back onto the first by the whole picture's
/// motion and exposure: `J′(x) = (J(W(x)) − offset) / gain`, by Catmull–Rom
/// interpolation. What remains between `I` and `J′` is small (parallax,
/// noise), which the tracker's square window follows without bias; it
/// would not follow a turn of degrees, which deforms the window.
fn unwarped(second: &TrackImage, m: &Motion) -> Option<Image<f32, 1>> {
    let (w, h) = (second.width(), second.height());
    let centre = ((w as f64 - 1.0) / 2.0, (h as f64 - 1.0) / 2.0);
    let src = second.image.as_slice();
    let gain = if m.gain.is_finite() && m.gain > 0.0 {
        m.gain
    } else {
        1.0
    };
    let offset = if m.offset.is_finite() { m.offset } else { 0.0 };
    let mut out = vec![0.0f32; w * h];
    for (y, row) in out.chunks_mut(w).enumerate() {
        for (x, v) in row.iter_mut().enumerate() {
            let [u, q] = moved(m, centre, [x as f64, y as f64]);
            let (u0, q0) = (u.floor(), q.floor());
            let (wx, _) = super::align::catmull_rom((u - u0) as f32);
            let (wy, _) = super::align::catmull_rom((q - q0) as f32);
            let mut acc = 0.0f32;
            for (r, wr) in wy.iter().enumerate() {
                let yy = (q0 as i64 + r as i64 - 1).clamp(0, h as i64 - 1) as usize;
                for (k, wk) in wx.iter().enumerate() {
                    let xx = (u0 as i64 + k as i64 - 1).clamp(0, w as i64 - 1) as usize;
                    acc += wr * wk * src[yy * w + xx];
                }
            }
            *v = ((f64::from(acc) - offset) / gain) as f32;
        }
    }
    Image::new(second.image.size(), out).ok()
}

/// The pairs `(in the first frame, in the second)` that were followed there
/// and back, starting from the whole picture's motion `guess`.
pub fn track(first: &TrackImage, second: &TrackImage, guess: &Motion) -> Vec<([f64; 2], [f64; 2])> {
    let starts = first.corners();
    follow(first, &starts, second, guess)
        .into_iter()
        .zip(&starts)
        .filter_map(|(end, a)| {
            end.filter(|(_, round_trip)| *round_trip < ROUND_TRIP_TOL_PX)
                .map(|(b, _)| ([f64::from(a[0]), f64::from(a[1])], b))
        })
        .collect()
}

/// Where each of `starts` (pixels of the first frame) went in the second,
/// and how far from its start tracking it back lands (pixels); `None` where
/// the tracker lost it or it left the frame. The second frame is first
/// brought back onto the first by the whole picture's motion `guess`.
pub fn follow(
    first: &TrackImage,
    starts: &[[f32; 2]],
    second: &TrackImage,
    guess: &Motion,
) -> Vec<Option<([f64; 2], f64)>> {
    let lost = vec![None; starts.len()];
    if starts.is_empty() || first.image.size() != second.image.size() {
        return lost;
    }
    let Some(second_image) = unwarped(second, guess) else {
        return lost;
    };
    let params = PyrLKParams {
        max_level: LEVELS,
        max_iter: 40,
        epsilon: 1e-3,
        use_initial_flow: false,
        term_criteria: TermCriteria::Both,
        border_mode: BorderMode::Reject,
        ..PyrLKParams::default()
    };
    let (Ok(forward), Ok(backward)) = (
        build_lk_precomputed(&first.image, &second_image, LEVELS),
        build_lk_precomputed(&second_image, &first.image, LEVELS),
    ) else {
        return lost;
    };
    let Ok(there) = calc_optical_flow_pyr_lk_with_precomputed(&forward, starts, None, &params) else {
        return lost;
    };
    let Ok(back) = calc_optical_flow_pyr_lk_with_precomputed(&backward, &there.next_pts, None, &params) else {
        return lost;
    };
    let (w, h) = (first.width(), first.height());
    let centre = ((w as f64 - 1.0) / 2.0, (h as f64 - 1.0) / 2.0);
    let inside = |p: [f64; 2]| {
        (BORDER as f64..(w - BORDER) as f64).contains(&p[0]) && (BORDER as f64..(h - BORDER) as f64).contains(&p[1])
    };
    starts
        .iter()
        .zip(&there.next_pts)
        .zip(&back.next_pts)
        .enumerate()
        .map(|(k, ((a, b), r))| {
            let a = [f64::from(a[0]), f64::from(a[1])];
            let b = [f64::from(b[0]), f64::from(b[1])];
            // Where the point is in the second frame itself.
            let end = moved(guess, centre, b);
            let round_trip = (f64::from(r[0]) - a[0]).hypot(f64::from(r[1]) - a[1]);
            (there.status[k] == 1
                && back.status[k] == 1
                && inside(b)
                && inside(end)
                && end.iter().all(|v| v.is_finite())
                && round_trip.is_finite())
            .then_some((end, round_trip))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A blurred vertical edge at contrast `gain` with noise of amplitude
    /// `noise` (a fixed pattern).
    fn edge(gain: f32, noise: f32) -> TrackImage {
        let (w, h) = (64, 64);
        let pixels = (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f32, (i / w) as f32);
                let pattern = ((x * 12.9898 + y * 78.233).sin() * 43758.547).fract() - 0.5;
                0.5 + gain * 0.4 * ((x - 32.0) / 2.0).tanh() + noise * pattern
            })
            .collect();
        TrackImage::new(w, h, pixels).unwrap()
    }

    #[test]
    fn an_edge_places_across_itself_only_and_noise_lowers_its_weight() {
        let p = edge(1.0, 0.01).precision([32.0, 32.0]);
        // Across the edge (x) the position is known, along it (y) hardly.
        assert!(p[0] > 100.0 * p[2], "{p:?}");
        assert!(p[1].abs() < 0.1 * p[0], "{p:?}");
        // Contrast and noise scaled alike: the same weight.
        let q = edge(3.0, 0.03).precision([32.0, 32.0]);
        assert!((q[0] - p[0]).abs() <= 1e-3 * p[0], "{p:?} {q:?}");
        // More noise at the same contrast weighs the corner less.
        let noisy = edge(1.0, 0.04).precision([32.0, 32.0]);
        assert!(noisy[0] < 0.8 * p[0], "{p:?} {noisy:?}");
    }
}
