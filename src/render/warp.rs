//! Warps: directions from uniform samples in [0, 1)², as pbrt-v4 keeps
//! them (`util/sampling.h`) apart from the integrator; the random numbers
//! themselves come from [`super::sampler`].
//!
//! - [`basis`]: an orthonormal basis about a unit vector (Duff et al. 2017);
//! - [`sample_cone`]: uniform in solid angle within a cone, `cos θ = 1 − u₀(1 − cos θ_max)`,
//!   `φ = 2π u₁` (a light's disc);
//! - [`cosine_hemisphere`]: density `cos θ / π` by Malley's method, a
//!   uniform disc point `(√u₀, 2π u₁)` lifted to the hemisphere (sky rays).

use glam::Vec3A;
use std::f32::consts::TAU;

/// An orthonormal basis `(t, b)` with `n` (Duff et al. 2017, branchless).
#[inline(always)]
pub fn basis(n: Vec3A) -> (Vec3A, Vec3A) {
    let sign = 1f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3A::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3A::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// A direction within `radius` of the unit `axis`, uniform in solid angle.
#[inline(always)]
pub fn sample_cone(axis: Vec3A, radius: f32, u: [f32; 2]) -> Vec3A {
    if radius == 0.0 {
        return axis;
    }
    let cos = 1.0 - u[0] * (1.0 - radius.cos());
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let (t, b) = basis(axis);
    let phi = TAU * u[1];
    (t * (sin * phi.cos()) + b * (sin * phi.sin()) + axis * cos).normalize()
}

/// A direction about the unit `n` with density `cos θ / π`.
#[inline(always)]
pub fn cosine_hemisphere(n: Vec3A, u: [f32; 2]) -> Vec3A {
    let r = u[0].sqrt();
    let phi = TAU * u[1];
    let (t, b) = basis(n);
    (t * (r * phi.cos()) + b * (r * phi.sin()) + n * (1.0 - u[0]).max(0.0).sqrt()).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_is_orthonormal() {
        for n in [Vec3A::X, Vec3A::NEG_Z, Vec3A::new(0.3, -0.4, 0.5).normalize()] {
            let (t, b) = basis(n);
            assert!(t.dot(b).abs() < 1e-6 && t.dot(n).abs() < 1e-6 && b.dot(n).abs() < 1e-6);
            assert!((t.length() - 1.0).abs() < 1e-6 && (b.length() - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn cosine_hemisphere_has_mean_cosine_two_thirds() {
        let n = Vec3A::new(0.2, 0.9, -0.1).normalize();
        let k = 200;
        let mean: f32 = (0..k * k)
            .map(|i| {
                cosine_hemisphere(
                    n,
                    [((i / k) as f32 + 0.5) / k as f32, ((i % k) as f32 + 0.5) / k as f32],
                )
                .dot(n)
            })
            .sum::<f32>()
            / (k * k) as f32;
        assert!((mean - 2.0 / 3.0).abs() < 1e-3, "{mean}");
    }

    #[test]
    fn cone_samples_stay_within_the_radius() {
        let axis = Vec3A::new(-0.5, 1.0, 0.6).normalize();
        for i in 0..100 {
            let d = sample_cone(axis, 0.05, [(i as f32 + 0.5) / 100.0, (i * 37 % 100) as f32 / 100.0]);
            assert!(d.dot(axis) >= 0.05f32.cos() - 1e-6);
        }
    }
}
