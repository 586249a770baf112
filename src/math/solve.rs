//! Solving `A i Ā = C` for the quaternion `A` ([§3](crate::math)).
//!
//! For a pure, non-zero `C` with `c = C/|C|`, every solution is
//! `A(φ) = √|C| · (c + i)/|c + i| · U(φ)`; [`solve_a_i_abar`] returns the one
//! with `φ = 0`. (The unit quaternion `(c + i)/|c + i|` is pure and bisects
//! `i` and `c`, so the half turn about it carries `i` onto `c`.)

use super::Quat;
use glam::DVec3;

/// The solution of `A i Ā = c` with free angle `φ = 0`, or `None` when `c` is
/// zero or not finite (a camera at the object has no frame).
///
/// Near `c/|c| = −i` the component `c₁ + 1` is computed as
/// `(c₂² + c₃²)/(1 − c₁)`, which has no cancellation. At `c/|c| = −i`
/// exactly (`c₂ = c₃ = 0`, `c₁ < 0`) the formula is 0/0 and no continuous
/// choice exists; this returns `√|c| · j`, since `j i j̄ = −i`.
pub fn solve_a_i_abar(c: DVec3) -> Option<Quat> {
    let len = c.length();
    if !len.is_finite() || len == 0.0 {
        return None;
    }
    let u = c / len;
    if u.y == 0.0 && u.z == 0.0 && u.x < 0.0 {
        return Some(Quat::J * len.sqrt());
    }
    let u1_plus_1 = if u.x < 0.0 {
        (u.y * u.y + u.z * u.z) / (1.0 - u.x)
    } else {
        u.x + 1.0
    };
    let h = DVec3::new(u1_plus_1, u.y, u.z);
    Some(Quat::pure(h * (len.sqrt() / h.length())))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn check(c: DVec3) {
        let a = solve_a_i_abar(c).unwrap();
        let back = a.sandwich_i();
        assert!((back - c).length() <= 1e-14 * c.length().max(1.0), "{c} -> {back}");
    }

    #[test]
    fn solves_axes_and_the_antipode() {
        for c in [DVec3::X, DVec3::Y, DVec3::Z, -DVec3::Y, -DVec3::Z, -DVec3::X * 4.0] {
            check(c);
        }
        assert_eq!(solve_a_i_abar(-DVec3::X * 4.0), Some(Quat::J * 2.0));
    }

    #[test]
    fn stable_next_to_minus_i() {
        for eps in [1e-4, 1e-8, 1e-12, 1e-15] {
            check(DVec3::new(-1.0, eps, 0.0));
            check(DVec3::new(-1.0, -eps, eps));
        }
    }

    #[test]
    fn rejects_zero_and_non_finite() {
        assert_eq!(solve_a_i_abar(DVec3::ZERO), None);
        assert_eq!(solve_a_i_abar(DVec3::new(f64::NAN, 0.0, 1.0)), None);
        assert_eq!(solve_a_i_abar(DVec3::new(f64::INFINITY, 0.0, 1.0)), None);
    }

    proptest! {
        #[test]
        fn every_free_angle_solves(x in -10.0..10.0f64, y in -10.0..10.0f64, z in -10.0..10.0f64, phi in -4.0..4.0f64) {
            let c = DVec3::new(x, y, z);
            prop_assume!(c.length() > 1e-6);
            let a = solve_a_i_abar(c).unwrap() * Quat::u(phi);
            prop_assert!((a.sandwich_i() - c).length() <= 1e-13 * c.length().max(1.0));
        }
    }
}
