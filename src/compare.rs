//! How far one image is from another, as a person judging 8-bit frames
//! would count it. Differences are per channel, in levels of 255 (a
//! 16-bit PNG's values divided by 257): for `n` channel values with
//! differences `d`, RMSE `√(Σd²/n)`, mean `Σ|d|/n`, the 99th percentile and
//! the largest of `|d|`, and the share of values with `|d|` above a
//! tolerance.
//!
//! [`flip_mean`] adds NVIDIA's LDR-FLIP (Andersson et al. 2020, "FLIP: A
//! Difference Evaluator for Alternating Images"): a per-pixel perceptual
//! difference in [0, 1] from colour and edges as a viewer sees them at
//! `FLIP_PIXELS_PER_DEGREE`, averaged over the frame.

/// The differences of two images of one size.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Difference {
    /// Root-mean-square difference, levels.
    pub rmse: f64,
    /// Mean absolute difference, levels.
    pub mean_abs: f64,
    /// 99th percentile of the absolute differences, levels.
    pub p99: f64,
    /// Largest absolute difference, levels.
    pub max: f64,
    /// Share of channel values whose difference exceeds the tolerance, in [0, 1].
    pub over_share: f64,
}

/// The differences of `a` and `b`, channel values in levels (same length,
/// not empty), with `tolerance` levels for [`Difference::over_share`].
pub fn difference(a: &[f64], b: &[f64], tolerance: f64) -> Difference {
    assert!(a.len() == b.len() && !a.is_empty(), "two images of one size");
    let mut d: Vec<f64> = a.iter().zip(b).map(|(x, y)| (x - y).abs()).collect();
    let n = d.len() as f64;
    let rmse = (d.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
    let mean_abs = d.iter().sum::<f64>() / n;
    let over = d.iter().filter(|&&v| v > tolerance).count();
    d.sort_unstable_by(f64::total_cmp);
    // The smallest value that at least 99 % of the values do not exceed.
    let k = ((0.99 * n).ceil() as usize).clamp(1, d.len()) - 1;
    Difference {
        rmse,
        mean_abs,
        p99: d[k],
        max: d[d.len() - 1],
        over_share: over as f64 / n,
    }
}

/// The viewing distance FLIP assumes, as its authors' default: a 0.7 m
/// wide 4K monitor seen from 0.7 m, 67 pixels per degree of visual angle.
pub const FLIP_PIXELS_PER_DEGREE: f32 = 67.0;

/// The mean LDR-FLIP error of `test` against `reference`: two sRGB RGB8
/// images of `width × height` (row-major, 3 bytes a pixel).
pub fn flip_mean(reference: &[u8], test: &[u8], width: u32, height: u32) -> f64 {
    let n = width as usize * height as usize * 3;
    assert!(reference.len() == n && test.len() == n, "two RGB8 images of one size");
    let map = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(width, height, reference),
        nv_flip::FlipImageRgb8::with_data(width, height, test),
        FLIP_PIXELS_PER_DEGREE,
    );
    f64::from(nv_flip::FlipPool::from_image(&map).mean())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_of_a_known_difference() {
        // 200 values: 196 equal, two 1 level off, two 10 levels off.
        let a = vec![100.0; 200];
        let mut b = a.clone();
        b[0] = 101.0;
        b[1] = 99.0;
        b[2] = 110.0;
        b[3] = 90.0;
        let d = difference(&a, &b, 2.0);
        assert_eq!(d.max, 10.0);
        assert_eq!(d.p99, 1.0); // 198 of the 200 values are within 1 level
        assert!((d.mean_abs - 22.0 / 200.0).abs() < 1e-12);
        assert!((d.rmse - (202.0f64 / 200.0).sqrt()).abs() < 1e-12);
        assert_eq!(d.over_share, 0.01);
        let same = difference(&a, &a, 0.0);
        assert_eq!((same.rmse, same.p99, same.max, same.over_share), (0.0, 0.0, 0.0, 0.0));
    }

    #[test]
    fn flip_agrees_with_nvidias_own_evaluator() {
        // A 64×48 ramp; the test image has every fifth diagonal 10 levels
        // up and a 10×8 block inverted. NVIDIA's PyPI flip-evaluator 1.6
        // (`flip_evaluator.evaluate(ref, test, "LDR")`, 67 px per degree)
        // gives a mean of 0.10350025.
        let (w, h) = (64u32, 48u32);
        let mut reference = Vec::new();
        let mut test = Vec::new();
        for y in 0..h {
            for x in 0..w {
                for c in 0..3 {
                    let v = (x * 7 + y * 3 + c * 50) % 256;
                    let mut t = if (x + y) % 5 == 0 { (v + 10).min(255) } else { v };
                    if (20..28).contains(&y) && (30..40).contains(&x) {
                        t = 255 - t;
                    }
                    reference.push(v as u8);
                    test.push(t as u8);
                }
            }
        }
        let mean = flip_mean(&reference, &test, w, h);
        // The crate binds an earlier release of the same C++ header: 4e-6 apart.
        assert!((mean - 0.103_500_25).abs() < 2e-5, "{mean}");
        assert_eq!(flip_mean(&reference, &reference, w, h), 0.0);
    }
}
