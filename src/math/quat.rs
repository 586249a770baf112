//! Quaternions `A = a + a₁i + a₂j + a₃k` in f64, not necessarily of unit length.
//!
//! glam's `DQuat` is a rotation type (it assumes unit length in several
//! methods), while the P-curve construction multiplies and adds quaternions of
//! any length, so this small algebraic type keeps the two ideas apart.
//! A pure quaternion (scalar part 0) is a vector of R³ with `i, j, k` = world
//! `x, y, z`.

use glam::{DQuat, DVec3};
use std::ops::{Add, Mul, Neg, Sub};

/// A quaternion `w + v·(i, j, k)`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Quat {
    /// Scalar part.
    pub w: f64,
    /// Vector part (`i`, `j`, `k` components).
    pub v: DVec3,
}

impl Quat {
    /// The zero quaternion.
    pub const ZERO: Quat = Quat::new(0.0, 0.0, 0.0, 0.0);
    /// The real unit 1.
    pub const ONE: Quat = Quat::new(1.0, 0.0, 0.0, 0.0);
    /// The unit `i` (world x).
    pub const I: Quat = Quat::new(0.0, 1.0, 0.0, 0.0);
    /// The unit `j` (world y).
    pub const J: Quat = Quat::new(0.0, 0.0, 1.0, 0.0);
    /// The unit `k` (world z).
    pub const K: Quat = Quat::new(0.0, 0.0, 0.0, 1.0);

    /// `w + x i + y j + z k`.
    pub const fn new(w: f64, x: f64, y: f64, z: f64) -> Quat {
        Quat {
            w,
            v: DVec3::new(x, y, z),
        }
    }

    /// The pure quaternion of a vector.
    pub const fn pure(v: DVec3) -> Quat {
        Quat { w: 0.0, v }
    }

    /// `U(φ) = cos φ + i sin φ`: as a rotation, a turn by `2φ` about `i` (x).
    pub fn u(phi: f64) -> Quat {
        let (s, c) = phi.sin_cos();
        Quat::new(c, s, 0.0, 0.0)
    }

    /// `Ā = (w, −v)`.
    pub fn conj(self) -> Quat {
        Quat { w: self.w, v: -self.v }
    }

    /// `|A|² = AĀ`.
    pub fn norm_sq(self) -> f64 {
        self.w * self.w + self.v.length_squared()
    }

    /// `|q|`.
    pub fn norm(self) -> f64 {
        self.norm_sq().sqrt()
    }

    /// `scal(A)`.
    pub fn scal(self) -> f64 {
        self.w
    }

    /// `vect(A)`.
    pub fn vect(self) -> DVec3 {
        self.v
    }

    /// `A u Ā` for a vector `u`: rotation of `u` by `A/|A|`, scaled by `|A|²`.
    pub fn sandwich(self, u: DVec3) -> DVec3 {
        (self * Quat::pure(u) * self.conj()).v
    }

    /// `A i Ā`: the P-curve map ([§2](crate::math)).
    pub fn sandwich_i(self) -> DVec3 {
        self.sandwich(DVec3::X)
    }

    /// Four-dimensional dot product `⟨A, B⟩ = scal(A B̄)`.
    pub fn dot(self, o: Quat) -> f64 {
        self.w * o.w + self.v.dot(o.v)
    }

    /// Whether every component is finite.
    pub fn is_finite(self) -> bool {
        self.w.is_finite() && self.v.is_finite()
    }

    /// The rotation `A/|A|` as glam's unit quaternion. `A` must be non-zero.
    pub fn to_rotation(self) -> DQuat {
        let n = self.norm();
        DQuat::from_xyzw(self.v.x / n, self.v.y / n, self.v.z / n, self.w / n)
    }
}

impl Add for Quat {
    type Output = Quat;
    fn add(self, o: Quat) -> Quat {
        Quat {
            w: self.w + o.w,
            v: self.v + o.v,
        }
    }
}

impl Sub for Quat {
    type Output = Quat;
    fn sub(self, o: Quat) -> Quat {
        Quat {
            w: self.w - o.w,
            v: self.v - o.v,
        }
    }
}

impl Neg for Quat {
    type Output = Quat;
    fn neg(self) -> Quat {
        Quat { w: -self.w, v: -self.v }
    }
}

/// Hamilton product `(a,𝐚)(b,𝐛) = (ab − 𝐚·𝐛, a𝐛 + b𝐚 + 𝐚×𝐛)` ([§1](crate::math)).
impl Mul for Quat {
    type Output = Quat;
    fn mul(self, o: Quat) -> Quat {
        Quat {
            w: self.w * o.w - self.v.dot(o.v),
            v: self.w * o.v + o.w * self.v + self.v.cross(o.v),
        }
    }
}

impl Mul<f64> for Quat {
    type Output = Quat;
    fn mul(self, s: f64) -> Quat {
        Quat {
            w: self.w * s,
            v: self.v * s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hamilton_units() {
        assert_eq!(Quat::I * Quat::J, Quat::K);
        assert_eq!(Quat::J * Quat::K, Quat::I);
        assert_eq!(Quat::K * Quat::I, Quat::J);
        assert_eq!(Quat::I * Quat::I, -Quat::ONE);
        assert_eq!(Quat::J * Quat::I, -Quat::K);
    }

    #[test]
    fn sandwich_matches_glam_rotation() {
        let a = Quat::new(0.3, -1.2, 0.7, 2.0);
        let u = DVec3::new(0.2, -0.5, 1.5);
        let expected = a.to_rotation() * u * a.norm_sq();
        assert!((a.sandwich(u) - expected).length() < 1e-12);
    }

    #[test]
    fn u_rolls_by_twice_the_angle() {
        let r = Quat::u(0.25).to_rotation();
        let (axis, angle) = r.to_axis_angle();
        assert!((angle - 0.5).abs() < 1e-15);
        assert!((axis - DVec3::X).length() < 1e-15);
    }
}
