//! Which curve parameter `t` each frame shows.
//!
//! Frame `i` of `N` sits at `u = i/(N−1)` (so the last frame is the end
//! keyframe), `u` is eased, and then mapped to `t` either directly
//! ([`Spacing::Uniform`]) or through the inverse arc length
//! ([`Spacing::ConstantSpeed`]): `L(t) = u·L(1)`.

use crate::math::newton_bisection;
use std::f64::consts::PI;

/// How frames are spread along the path.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Spacing {
    /// Equal steps in the curve parameter `t` (not equal steps in distance).
    Uniform,
    /// Equal steps in arc length: constant camera speed.
    #[default]
    ConstantSpeed,
}

/// Easing of the frames' progress `u ∈ [0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Ease {
    /// Progress as it comes: `u`.
    #[default]
    None,
    /// Start at rest: `1 − cos(πu/2)`.
    In,
    /// End at rest: `sin(πu/2)`.
    Out,
    /// Start and end at rest: `(1 − cos πu)/2`.
    InOut,
}

impl Ease {
    /// The eased progress of `u ∈ [0, 1]`.
    pub fn apply(self, u: f64) -> f64 {
        match self {
            Ease::None => u,
            Ease::In => 1.0 - (0.5 * PI * u).cos(),
            Ease::Out => (0.5 * PI * u).sin(),
            Ease::InOut => 0.5 * (1.0 - (PI * u).cos()),
        }
    }
}

/// Arc length of a curve on `[0, 1]` from its speed, with its inverse.
///
/// `L` is tabulated on 64 (`PANELS`) equal panels by double-exponential
/// quadrature; a value between panel ends is one more quadrature, and the
/// inverse is Newton's method safeguarded by bisection.
pub struct ArcLength<F: Fn(f64) -> f64> {
    speed: F,
    cumulative: Vec<f64>,
    tol: f64,
}

const PANELS: usize = 64;
/// Quadrature error target relative to the total length: far below the
/// 1e-9 the timing promises, so that inversion errors dominate.
const REL_QUADRATURE_TOL: f64 = 1e-13;
/// Newton stops when `|L(t) − s|` is below this fraction of the length.
const REL_INVERSE_TOL: f64 = 1e-12;
/// It converges in a few steps; this bounds a pathological speed.
const MAX_INVERSE_STEPS: usize = 100;

impl<F: Fn(f64) -> f64> ArcLength<F> {
    /// Tabulate the arc length of the curve whose speed at `t` is `speed(t)`.
    pub fn new(speed: F) -> Self {
        let rough: f64 = (0..PANELS)
            .map(|i| speed((i as f64 + 0.5) / PANELS as f64))
            .sum::<f64>()
            / PANELS as f64;
        let tol = (rough * REL_QUADRATURE_TOL / PANELS as f64).max(f64::MIN_POSITIVE);
        let mut cumulative = vec![0.0];
        for i in 0..PANELS {
            let (a, b) = (i as f64 / PANELS as f64, (i + 1) as f64 / PANELS as f64);
            let piece = quadrature::double_exponential::integrate(&speed, a, b, tol).integral;
            cumulative.push(cumulative[i] + piece);
        }
        ArcLength { speed, cumulative, tol }
    }

    /// `L(1)`.
    pub fn total(&self) -> f64 {
        self.cumulative[PANELS]
    }

    /// `L(t)` for `t ∈ [0, 1]`.
    pub fn at(&self, t: f64) -> f64 {
        let t = t.clamp(0.0, 1.0);
        let i = ((t * PANELS as f64) as usize).min(PANELS - 1);
        let a = i as f64 / PANELS as f64;
        self.cumulative[i] + quadrature::double_exponential::integrate(&self.speed, a, t, self.tol).integral
    }

    /// The `t` with `L(t) = s`, for `s ∈ [0, L(1)]`.
    pub fn inverse(&self, s: f64) -> f64 {
        let total = self.total();
        if s <= 0.0 {
            return 0.0;
        }
        if s >= total {
            return 1.0;
        }
        // Bracket in the panel table, then Newton within it.
        let i = self.cumulative.partition_point(|&c| c <= s).clamp(1, PANELS) - 1;
        let (lo, hi) = (i as f64 / PANELS as f64, (i + 1) as f64 / PANELS as f64);
        let start = lo + (hi - lo) * (s - self.cumulative[i]) / (self.cumulative[i + 1] - self.cumulative[i]);
        newton_bisection(
            |t| self.at(t) - s,
            Some(&self.speed),
            (lo, self.cumulative[i] - s),
            hi,
            start,
            Some(REL_INVERSE_TOL * total),
            MAX_INVERSE_STEPS,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_length_of_a_known_curve() {
        // Speed 1 + t: L(t) = t + t²/2, L(1) = 1.5.
        let l = ArcLength::new(|t| 1.0 + t);
        assert!((l.total() - 1.5).abs() < 1e-12, "{}", l.total() - 1.5);
        assert!((l.at(0.3) - 0.345).abs() < 1e-12);
        let t = l.inverse(1.0);
        assert!((t + 0.5 * t * t - 1.0).abs() < 1e-12);
    }

    #[test]
    fn eases_fix_the_ends() {
        for e in [Ease::None, Ease::In, Ease::Out, Ease::InOut] {
            assert!(e.apply(0.0).abs() < 1e-15);
            assert!((e.apply(1.0) - 1.0).abs() < 1e-15);
        }
        // At rest where eased: the slope at the eased end vanishes.
        let h = 1e-6;
        assert!(Ease::In.apply(h) / h < 1e-5);
        assert!((1.0 - Ease::Out.apply(1.0 - h)) / h < 1e-5);
    }
}
