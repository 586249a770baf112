//! Polynomials on `t ∈ [0, 1]` in Bernstein form, `P(t) = Σᵢ cᵢ Bᵢⁿ(t)` with
//! `Bᵢⁿ(t) = C(n,i) tⁱ (1−t)ⁿ⁻ⁱ`, for any coefficient type that forms a vector
//! space over f64 (`f64`, `DVec3`, [`Quat`](super::Quat)).
//!
//! Evaluation is de Casteljau's algorithm (stable, no monomial expansion); the
//! derivative is `n·(cᵢ₊₁ − cᵢ)` of degree n−1; the product of degrees m and n
//! has degree m+n with `c_k = Σ_{i+j=k} C(m,i)C(n,j)/C(m+n,k) · aᵢ bⱼ`.

use std::ops::{Add, Mul, Sub};

/// What a Bernstein coefficient must support: a vector space over f64 whose
/// `Default` is zero.
pub trait Coeff: Copy + Default + Add<Output = Self> + Sub<Output = Self> + Mul<f64, Output = Self> {}
impl<T> Coeff for T where T: Copy + Default + Add<Output = T> + Sub<Output = T> + Mul<f64, Output = T> {}

/// A polynomial of degree `coeffs.len() − 1` in Bernstein form.
#[derive(Clone, Debug, PartialEq)]
pub struct Bernstein<T> {
    coeffs: Vec<T>,
}

/// Binomial coefficient as f64 (exact for the small degrees used here).
pub fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

impl<T: Coeff> Bernstein<T> {
    /// A polynomial from its Bernstein coefficients (at least one).
    ///
    /// # Panics
    /// If `coeffs` is empty: a polynomial has at least one coefficient.
    pub fn new(coeffs: Vec<T>) -> Self {
        assert!(!coeffs.is_empty(), "a Bernstein polynomial needs a coefficient");
        Bernstein { coeffs }
    }

    /// The Bernstein coefficients, from `t = 0` to `t = 1`.
    pub fn coeffs(&self) -> &[T] {
        &self.coeffs
    }

    /// The degree: one less than the number of coefficients.
    pub fn degree(&self) -> usize {
        self.coeffs.len() - 1
    }

    /// Value at `t` by de Casteljau's algorithm.
    pub fn eval(&self, t: f64) -> T {
        // On the stack for the degrees flyby uses (up to 8): the path
        // searches evaluate millions of times, and an allocation each cost
        // a fifth of their time. The arithmetic is the same either way.
        const STACK: usize = 9;
        let n = self.coeffs.len();
        let mut stack = [T::default(); STACK];
        let mut heap = Vec::new();
        let work: &mut [T] = if n <= STACK {
            stack[..n].copy_from_slice(&self.coeffs);
            &mut stack[..n]
        } else {
            heap.extend_from_slice(&self.coeffs);
            &mut heap
        };
        let s = 1.0 - t;
        for level in (1..n).rev() {
            for i in 0..level {
                work[i] = work[i] * s + work[i + 1] * t;
            }
        }
        work[0]
    }

    /// The derivative, of degree n−1 (a constant zero for n = 0).
    pub fn deriv(&self) -> Self {
        let n = self.degree();
        if n == 0 {
            return Bernstein::new(vec![T::default()]);
        }
        let c = &self.coeffs;
        Bernstein::new((0..n).map(|i| (c[i + 1] - c[i]) * n as f64).collect())
    }

    /// The same polynomial with each coefficient mapped (for a linear `f`).
    pub fn map<U: Coeff>(&self, f: impl Fn(T) -> U) -> Bernstein<U> {
        Bernstein::new(self.coeffs.iter().map(|&c| f(c)).collect())
    }

    /// The product `mul(a(t), b(t))` for a bilinear `mul`; degrees add.
    pub fn product<U: Coeff, W: Coeff>(&self, other: &Bernstein<U>, mul: impl Fn(T, U) -> W) -> Bernstein<W> {
        let (m, n) = (self.degree(), other.degree());
        let coeffs = (0..=m + n)
            .map(|k| {
                let lo = k.saturating_sub(n);
                let hi = k.min(m);
                (lo..=hi).fold(W::default(), |acc, i| {
                    let j = k - i;
                    let w = binomial(m, i) * binomial(n, j) / binomial(m + n, k);
                    acc + mul(self.coeffs[i], other.coeffs[j]) * w
                })
            })
            .collect();
        Bernstein::new(coeffs)
    }
}

impl Bernstein<f64> {
    /// Power-basis coefficients `[a₀, a₁, …]` of `Σ aₖ tᵏ`, for reporting and
    /// comparison with printed formulas (never used for evaluation).
    pub fn to_monomial(&self) -> Vec<f64> {
        let n = self.degree();
        // aₖ = C(n,k) Σ_{i≤k} (−1)^{k−i} C(k,i) cᵢ
        (0..=n)
            .map(|k| {
                let sum: f64 = (0..=k)
                    .map(|i| {
                        let sign = if (k - i) % 2 == 0 { 1.0 } else { -1.0 };
                        sign * binomial(k, i) * self.coeffs[i]
                    })
                    .sum();
                binomial(n, k) * sum
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn cubic() -> Bernstein<f64> {
        Bernstein::new(vec![1.0, -2.0, 0.5, 3.0])
    }

    fn power_eval(a: &[f64], t: f64) -> f64 {
        a.iter().rev().fold(0.0, |acc, &c| acc * t + c)
    }

    #[test]
    fn eval_matches_bernstein_basis_sum() {
        let p = cubic();
        for &t in &[0.0f64, 0.2, 0.5, 0.9, 1.0] {
            let direct: f64 = (0..=3)
                .map(|i| p.coeffs()[i] * binomial(3, i) * t.powi(i as i32) * (1.0 - t).powi(3 - i as i32))
                .sum();
            assert!((p.eval(t) - direct).abs() < 1e-14);
        }
    }

    #[test]
    fn monomial_round_trip() {
        let p = cubic();
        let a = p.to_monomial();
        for &t in &[0.0, 0.3, 0.77, 1.0] {
            assert!((power_eval(&a, t) - p.eval(t)).abs() < 1e-13);
        }
    }

    #[test]
    fn deriv_matches_central_difference() {
        let p = cubic();
        let d = p.deriv();
        let h = 1e-6;
        for &t in &[0.1, 0.5, 0.8] {
            let fd = (p.eval(t + h) - p.eval(t - h)) / (2.0 * h);
            assert!((d.eval(t) - fd).abs() < 1e-8);
        }
    }

    #[test]
    fn product_evaluates_to_product_of_values() {
        let p = cubic();
        let q = Bernstein::new(vec![DVec3::X, DVec3::new(0.0, 2.0, -1.0), DVec3::Z]);
        let pq = p.product(&q, |a, b| b * a);
        assert_eq!(pq.degree(), 5);
        for &t in &[0.0, 0.35, 0.6, 1.0] {
            assert!((pq.eval(t) - q.eval(t) * p.eval(t)).length() < 1e-13);
        }
    }
}
