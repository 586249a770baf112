//! Directed frames of quaternion polynomials and their spin ([§4](crate::math)).
//!
//! The Euler–Rodrigues frame (ERF) of a non-zero quaternion `A` is
//! `eₖ = A uₖ Ā / |A|²` for `uₖ = i, j, k`: orthonormal, right-handed, and
//! `e₁ = p/|p|` for `p = A i Ā`. For a polynomial `A(t)` its spin about `e₁`
//! is `ω₁ = −2 scal(A′ i Ā) / |A|²` (radians per unit t).

use super::{Bernstein, Quat};
use glam::{DMat3, DVec3};

/// An orthonormal, right-handed frame `(e₁, e₂, e₃)`; `e₁` points from the
/// object to the camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// The first axis (for a path frame, from the object to the camera).
    pub e1: DVec3,
    /// The second axis (image right).
    pub e2: DVec3,
    /// The third axis (image up).
    pub e3: DVec3,
}

impl Frame {
    /// The Euler–Rodrigues frame of a non-zero quaternion.
    pub fn euler_rodrigues(a: Quat) -> Frame {
        let r = a.to_rotation();
        Frame {
            e1: r * DVec3::X,
            e2: r * DVec3::Y,
            e3: r * DVec3::Z,
        }
    }

    /// The angle that turns this frame's `e₂` onto `other.e₂` about `e₁`
    /// (right-hand rule), in `(−π, π]`. Both frames must share `e₁`.
    pub fn roll_to(&self, other: &Frame) -> f64 {
        other.e2.dot(self.e3).atan2(other.e2.dot(self.e2))
    }

    /// This frame turned by `angle` about `e₁` (right-hand rule: `e₂`
    /// towards `e₃`).
    pub fn rolled(&self, angle: f64) -> Frame {
        let (s, c) = angle.sin_cos();
        Frame {
            e1: self.e1,
            e2: self.e2 * c + self.e3 * s,
            e3: self.e3 * c - self.e2 * s,
        }
    }

    /// Columns `e₁, e₂, e₃`.
    pub fn to_mat3(&self) -> DMat3 {
        DMat3::from_cols(self.e1, self.e2, self.e3)
    }
}

/// The spin `ω₁(t) = −2 scal(A′ i Ā) / |A|²` of the ERF of `a` at `t`.
pub fn erf_spin(a: &Bernstein<Quat>, t: f64) -> f64 {
    let (v, d) = (a.eval(t), a.deriv().eval(t));
    -2.0 * (d * Quat::I * v.conj()).scal() / v.norm_sq()
}

/// The ERF spin of `a` as an exact rational function: (numerator
/// `−2 scal(A′ i Ā)`, denominator `|A|²`), both in Bernstein form.
pub fn erf_spin_rational(a: &Bernstein<Quat>) -> (Bernstein<f64>, Bernstein<f64>) {
    let num = a.deriv().product(a, |d, v| -2.0 * (d * Quat::I * v.conj()).scal());
    (num, norm_sq_poly(a))
}

/// `|A(t)|²` as a polynomial of twice the degree.
pub fn norm_sq_poly(a: &Bernstein<Quat>) -> Bernstein<f64> {
    a.product(a, |x, y| x.dot(y))
}

/// The P-curve `p = A i Ā` in Bernstein form ([§2](crate::math)):
/// `pₖ = Σ_{i+j=k} C(n,i)C(n,j)/C(2n,k) · Aᵢ i Āⱼ`.
pub fn pcurve(a: &Bernstein<Quat>) -> Bernstein<DVec3> {
    // Each symmetric pair AᵢiĀⱼ + AⱼiĀᵢ is pure, so the scalar parts cancel
    // in the sum and only the vector part is kept.
    a.product(a, |x, y| (x * Quat::I * y.conj()).vect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_poly() -> Bernstein<Quat> {
        Bernstein::new(vec![
            Quat::new(0.5, 1.0, -0.3, 0.2),
            Quat::new(-0.2, 0.4, 1.1, -0.7),
            Quat::new(0.9, -0.6, 0.3, 1.3),
            Quat::new(0.1, 0.2, -0.8, 0.4),
        ])
    }

    #[test]
    fn pcurve_control_points_match_direct_evaluation() {
        let a = sample_poly();
        let p = pcurve(&a);
        assert_eq!(p.degree(), 6);
        for i in 0..=20 {
            let t = i as f64 / 20.0;
            let direct = a.eval(t).sandwich_i();
            assert!((p.eval(t) - direct).length() < 1e-13, "t = {t}");
            // |p(t)| = |A(t)|²
            assert!((p.eval(t).length() - a.eval(t).norm_sq()).abs() < 1e-13);
        }
    }

    #[test]
    fn erf_is_directed_and_orthonormal() {
        let a = sample_poly();
        let f = Frame::euler_rodrigues(a.eval(0.37));
        let p = a.eval(0.37).sandwich_i();
        assert!((f.e1 - p.normalize()).length() < 1e-14);
        assert!((f.e2.cross(f.e3) - f.e1).length() < 1e-14);
        assert!((f.to_mat3().transpose() * f.to_mat3() - DMat3::IDENTITY).abs_diff_eq(DMat3::ZERO, 1e-14));
    }

    #[test]
    fn erf_spin_equals_e2_prime_dot_e3() {
        // ω₁ = ⟨e₂′, e₃⟩, here with e₂′ by central differences.
        let a = sample_poly();
        let h = 1e-6;
        for &t in &[0.1, 0.5, 0.85] {
            let de2 = (Frame::euler_rodrigues(a.eval(t + h)).e2 - Frame::euler_rodrigues(a.eval(t - h)).e2) / (2.0 * h);
            let fd = de2.dot(Frame::euler_rodrigues(a.eval(t)).e3);
            assert!((erf_spin(&a, t) - fd).abs() < 1e-7, "t = {t}");
            let (n, d) = erf_spin_rational(&a);
            assert!((n.eval(t) / d.eval(t) - erf_spin(&a, t)).abs() < 1e-13);
        }
    }
}
