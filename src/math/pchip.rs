//! Monotone piecewise cubic Hermite interpolation (PCHIP).
//!
//! Through knots `(xᵢ, yᵢ)` with `x` increasing, each interval is the cubic
//! Hermite polynomial with end slopes `dᵢ`. The slopes follow Fritsch and
//! Butland (SIAM J. Sci. Stat. Comput. 5, 1984), as MATLAB's `pchip`: at an
//! interior knot, the weighted harmonic mean of the neighbouring secants
//! `Δᵢ₋₁, Δᵢ` when they have the same sign and 0 otherwise; at the ends the
//! three-point formula, clamped so that it keeps the secant's sign. The
//! result is C¹ and never leaves the range of an interval's two values: a
//! value interpolated this way does not overshoot its knots.

/// A monotone cubic through its knots.
#[derive(Clone, Debug, PartialEq)]
pub struct Pchip {
    x: Vec<f64>,
    y: Vec<f64>,
    d: Vec<f64>,
}

impl Pchip {
    /// The interpolant through `(x[i], y[i])`; `x` strictly increasing and
    /// at least one knot (one knot is a constant).
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Pchip {
        assert!(
            !x.is_empty() && x.len() == y.len(),
            "PCHIP needs matching, non-empty knots"
        );
        let n = x.len();
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let s: Vec<f64> = (0..n.saturating_sub(1)).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        let mut d = vec![0.0; n];
        match n {
            1 => {}
            2 => {
                d[0] = s[0];
                d[1] = s[0];
            }
            _ => {
                for i in 1..n - 1 {
                    if s[i - 1] * s[i] > 0.0 {
                        let (w1, w2) = (2.0 * h[i] + h[i - 1], h[i] + 2.0 * h[i - 1]);
                        d[i] = (w1 + w2) / (w1 / s[i - 1] + w2 / s[i]);
                    }
                }
                d[0] = end_slope(h[0], h[1], s[0], s[1]);
                d[n - 1] = end_slope(h[n - 2], h[n - 3], s[n - 2], s[n - 3]);
            }
        }
        Pchip { x, y, d }
    }

    /// As [`Pchip::new`] for a closed loop, which goes on from its last
    /// knot into its first (their values may differ by a constant, as a roll
    /// that closes a loop does): both end slopes are the interior rule's for
    /// the last interval followed by the first, so that the loop has no kink
    /// where it closes.
    pub fn closed(x: Vec<f64>, y: Vec<f64>) -> Pchip {
        let mut p = Pchip::new(x, y);
        let n = p.x.len();
        if n >= 3 {
            let (h0, h1) = (p.x[1] - p.x[0], p.x[n - 1] - p.x[n - 2]);
            let (s0, s1) = ((p.y[1] - p.y[0]) / h0, (p.y[n - 1] - p.y[n - 2]) / h1);
            let d = if s0 * s1 > 0.0 {
                let (w1, w2) = (2.0 * h0 + h1, h0 + 2.0 * h1);
                (w1 + w2) / (w1 / s1 + w2 / s0)
            } else {
                0.0
            };
            p.d[0] = d;
            p.d[n - 1] = d;
        }
        p
    }

    /// The value at `x` (constant beyond the end knots).
    pub fn eval(&self, x: f64) -> f64 {
        self.eval_with_slope(x).0
    }

    /// The value and the derivative at `x` (the end knots' own slopes at
    /// them, 0 beyond).
    pub fn eval_with_slope(&self, x: f64) -> (f64, f64) {
        let n = self.x.len();
        if n == 1 || x < self.x[0] {
            return (self.y[0], 0.0);
        }
        if x > self.x[n - 1] {
            return (self.y[n - 1], 0.0);
        }
        let i = self.x.partition_point(|&k| k <= x).clamp(1, n - 1) - 1;
        let h = self.x[i + 1] - self.x[i];
        let u = (x - self.x[i]) / h;
        let (y0, y1, d0, d1) = (self.y[i], self.y[i + 1], self.d[i] * h, self.d[i + 1] * h);
        let u2 = u * u;
        let u3 = u2 * u;
        let value =
            (2.0 * u3 - 3.0 * u2 + 1.0) * y0 + (u3 - 2.0 * u2 + u) * d0 + (-2.0 * u3 + 3.0 * u2) * y1 + (u3 - u2) * d1;
        let slope = ((6.0 * u2 - 6.0 * u) * y0
            + (3.0 * u2 - 4.0 * u + 1.0) * d0
            + (-6.0 * u2 + 6.0 * u) * y1
            + (3.0 * u2 - 2.0 * u) * d1)
            / h;
        (value, slope)
    }
}

/// The end slope from the first two intervals (`h0`, `s0` the end one),
/// kept to the end secant's sign and within three times it.
fn end_slope(h0: f64, h1: f64, s0: f64, s1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * s0 - h0 * s1) / (h0 + h1);
    if d * s0 <= 0.0 {
        0.0
    } else if s0 * s1 <= 0.0 && d.abs() > 3.0 * s0.abs() {
        3.0 * s0
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_through_its_knots_and_never_overshoots() {
        let x = vec![0.0, 1.0, 2.5, 3.0, 5.0];
        let y = vec![0.0, 2.0, 2.0, -1.0, 4.0];
        let p = Pchip::new(x.clone(), y.clone());
        for (a, b) in x.iter().zip(&y) {
            assert!((p.eval(*a) - b).abs() < 1e-15);
        }
        for w in 0..4 {
            let (lo, hi) = (y[w].min(y[w + 1]), y[w].max(y[w + 1]));
            for k in 0..=100 {
                let v = p.eval(x[w] + (x[w + 1] - x[w]) * k as f64 / 100.0);
                assert!(
                    v >= lo - 1e-12 && v <= hi + 1e-12,
                    "interval {w}: {v} outside [{lo}, {hi}]"
                );
            }
        }
    }

    #[test]
    fn is_continuously_differentiable_and_its_slope_is_the_derivative() {
        let p = Pchip::new(vec![0.0, 1.0, 3.0, 4.0], vec![1.0, 2.0, 5.0, 5.5]);
        for &knot in &[1.0, 3.0] {
            let (a, b) = (p.eval_with_slope(knot - 1e-9).1, p.eval_with_slope(knot + 1e-9).1);
            assert!((a - b).abs() < 1e-6, "slope jumps at {knot}: {a} vs {b}");
        }
        for &x in &[0.3, 1.7, 3.5] {
            let h = 1e-6;
            let numeric = (p.eval(x + h) - p.eval(x - h)) / (2.0 * h);
            assert!((numeric - p.eval_with_slope(x).1).abs() < 1e-6);
        }
    }

    #[test]
    fn a_closed_loop_has_one_slope_where_it_closes() {
        let p = Pchip::closed(vec![0.0, 1.0, 2.0, 3.0], vec![1.0, 2.0, 0.5, 1.0]);
        let (a, b) = (p.eval_with_slope(0.0).1, p.eval_with_slope(3.0).1);
        assert!((a - b).abs() < 1e-15, "{a} vs {b}");
    }

    #[test]
    fn two_knots_are_a_line_and_one_a_constant() {
        let p = Pchip::new(vec![0.0, 2.0], vec![1.0, 5.0]);
        assert!((p.eval(0.5) - 2.0).abs() < 1e-15);
        assert_eq!(Pchip::new(vec![1.0], vec![3.0]).eval(7.0), 3.0);
    }
}
