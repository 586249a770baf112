//! How far one image is from another, as a person judging 8-bit frames
//! would count it. Differences are per channel, in levels of 255 (a
//! 16-bit PNG's values divided by 257): for `n` channel values with
//! differences `d`, RMSE `√(Σd²/n)`, mean `Σ|d|/n`, the 99th percentile and
//! the largest of `|d|`, and the share of values with `|d|` above a
//! tolerance.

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
}
