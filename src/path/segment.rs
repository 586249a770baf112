//! One quartic P-curve segment between two camera positions with its rational
//! rotation-minimizing directed frame ([§5](crate::math)).
//!
//! Given `P₀, P₁` and the angles `φ₀, φ₁, φ₂`:
//!
//! ```text
//! A₀ = solve(P₀)·U(φ₀),  A₂ = solve(P₁)·U(φ₂),  b = vect(A₀ i Ā₂),
//! A₁ = solve(b)·U(φ₁)  (A₁ = 0 when b = 0),
//! A(t) = A₀(1−t)² + A₁·2t(1−t) + A₂t²,   p(t) = A(t) i Ā(t),
//! Q(t) = q₀(t) − i q₁(t),  q₀: [|A₀|², scal(Ā₀A₁), |A₁|²],  q₁: [0, ⟨Ā₀A₁,i⟩, ⟨Ā₀A₂,i⟩],
//! B(t) = A(t) Q(t).
//! ```
//!
//! The RMDF is the ERF of `B`, and `B/|B| = AQ/(|A₀| |A|²)` is a rational unit
//! quaternion, so the orientation is exact at every `t`.

use crate::math::{Bernstein, Domain, Frame, Quat, erf_spin, norm_sq_poly, pcurve, scan_golden_min, solve_a_i_abar};
use glam::DVec3;

/// `|b|` relative to `|A₀||A₂|` below which `b` is rounding noise of zero:
/// a few hundred ulps of the product that forms it.
const RADIAL_B_TOL: f64 = 1e-14;

/// A quartic P-curve segment and its RMDF.
#[derive(Clone, Debug)]
pub struct Segment {
    /// The free angles `[φ₀, φ₁, φ₂]` in radians.
    pub phi: [f64; 3],
    /// The quadratic `A(t)`.
    pub a: Bernstein<Quat>,
    /// The quadratic `Q(t) = q₀(t) − i q₁(t)`.
    pub q: Bernstein<Quat>,
    /// The quartic `B(t) = A(t)Q(t)` whose ERF is the RMDF.
    pub b: Bernstein<Quat>,
    /// The quartic P-curve `p(t) = A i Ā`.
    pub p: Bernstein<DVec3>,
    /// Its derivative.
    dp: Bernstein<DVec3>,
    /// `|A(t)|² = |p(t)|` as a quartic.
    dist: Bernstein<f64>,
}

/// Why a segment cannot be built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SegmentError {
    /// An end position is zero or not finite (0 = start, 1 = end).
    BadEnd(usize),
    /// An angle is not finite.
    BadAngle,
}

impl Segment {
    /// The segment from `P₀` to `P₁` with free angles `[φ₀, φ₁, φ₂]` ([§5](crate::math)).
    pub fn new(p0: DVec3, p1: DVec3, phi: [f64; 3]) -> Result<Segment, SegmentError> {
        if !phi.iter().all(|x| x.is_finite()) {
            return Err(SegmentError::BadAngle);
        }
        let s0 = solve_a_i_abar(p0).ok_or(SegmentError::BadEnd(0))?;
        let s1 = solve_a_i_abar(p1).ok_or(SegmentError::BadEnd(1))?;
        Ok(Segment::from_solutions(s0, s1, phi))
    }

    /// As [`Segment::new`], with `solve(P₀)` and `solve(P₁)` already known.
    pub(crate) fn from_solutions(s0: Quat, s1: Quat, phi: [f64; 3]) -> Segment {
        let a0 = s0 * Quat::u(phi[0]);
        let a2 = s1 * Quat::u(phi[2]);
        let a1 = Segment::middle_coefficient(a0, a2, phi[1]);
        let a = Bernstein::new(vec![a0, a1, a2]);

        let a0c_a1 = a0.conj() * a1;
        let a0c_a2 = a0.conj() * a2;
        let q0 = [a0.norm_sq(), a0c_a1.scal(), a1.norm_sq()];
        let q1 = [0.0, a0c_a1.v.x, a0c_a2.v.x];
        let q = Bernstein::new((0..3).map(|k| Quat::new(q0[k], -q1[k], 0.0, 0.0)).collect());
        let bq = a.product(&q, |x, y| x * y);

        let p = pcurve(&a);
        Segment {
            phi,
            dp: p.deriv(),
            dist: norm_sq_poly(&a),
            p,
            b: bq,
            q,
            a,
        }
    }

    /// The distance `|p(t)| = |A(t)|²` of the segment [`Self::from_solutions`]
    /// builds, as the same quartic, without the rest of the segment: what
    /// the angle searches evaluate thousands of times per keyframe.
    pub(crate) fn distance_of(s0: Quat, s1: Quat, phi: [f64; 3]) -> Bernstein<f64> {
        let a0 = s0 * Quat::u(phi[0]);
        let a2 = s1 * Quat::u(phi[2]);
        let a1 = Segment::middle_coefficient(a0, a2, phi[1]);
        norm_sq_poly(&Bernstein::new(vec![a0, a1, a2]))
    }

    /// `A₁ = solve(b)·U(φ₁)` with `b = vect(A₀ i Ā₂)`, or 0 when `b` is.
    pub(crate) fn middle_coefficient(a0: Quat, a2: Quat, phi1: f64) -> Quat {
        let b = (a0 * Quat::I * a2.conj()).vect();
        // b = 0 only for a radial path (P₁ = cP₀, c > 0, φ₂ − φ₀ = ±π/2);
        // there rounding leaves |b| ≈ 1e-16·|A₀||A₂|, whose square root
        // would put a spurious 1e-8 into A₁.
        let radial = b.length() <= RADIAL_B_TOL * (a0.norm() * a2.norm());
        match solve_a_i_abar(b) {
            Some(s) if !radial => s * Quat::u(phi1),
            _ => Quat::ZERO,
        }
    }

    /// Camera position `p(t)` on the P-curve.
    pub fn position(&self, t: f64) -> DVec3 {
        self.p.eval(t)
    }

    /// `p′(t)`.
    pub fn velocity(&self, t: f64) -> DVec3 {
        self.dp.eval(t)
    }

    /// `|p(t)| = |A(t)|²`, the distance to the object.
    pub fn distance(&self, t: f64) -> f64 {
        self.dist.eval(t)
    }

    /// The rotation-minimizing directed frame at `t` (the ERF of `B`).
    pub fn rmdf(&self, t: f64) -> Frame {
        Frame::euler_rodrigues(self.b.eval(t))
    }

    /// The Euler–Rodrigues frame of `A` at `t`, for comparison.
    pub fn erf(&self, t: f64) -> Frame {
        Frame::euler_rodrigues(self.a.eval(t))
    }

    /// The analytic spin `ω₁` of the RMDF (zero up to rounding).
    pub fn rmdf_spin(&self, t: f64) -> f64 {
        erf_spin(&self.b, t)
    }

    /// The analytic spin `ω₁` of the ERF.
    pub fn erf_spin(&self, t: f64) -> f64 {
        erf_spin(&self.a, t)
    }

    /// The angular speed `|o′(t)|` of the view direction `o = p/|p|`: the
    /// scale against which a spin is small or large.
    pub fn view_turn_rate(&self, t: f64) -> f64 {
        let (p, dp) = (self.position(t), self.velocity(t));
        dp.reject_from(p).length() / p.length()
    }

    /// The closest approach to the object: `(t, |p(t)|)` minimising the
    /// quartic `|A(t)|²` on `[0, 1]`.
    pub fn closest_approach(&self) -> (f64, f64) {
        scan_golden_min(
            |t| self.distance(t),
            0.0,
            1.0,
            SEGMENT_SCAN_SAMPLES,
            SEGMENT_PARAMETER_TOL,
            Domain::Interval,
        )
    }
}

/// `B(1) = A₂ Q(1) = A₂ (|A₁|² − i⟨Ā₀A₂, i⟩)` with `|A₁|² = |b|`: the end
/// frame of the segment with these end coefficients, without building it
/// (the end-orientation solver evaluates it hundreds of times).
pub(crate) fn end_frame_quat(a0: Quat, a2: Quat) -> Quat {
    let b = (a0 * Quat::I * a2.conj()).vect();
    let a1_sq = if b.length() <= RADIAL_B_TOL * (a0.norm() * a2.norm()) {
        0.0
    } else {
        b.length()
    };
    a2 * Quat::new(a1_sq, -(a0.conj() * a2).v.x, 0.0, 0.0)
}

/// Samples of [`scan_golden_min`] over a segment's `[0, 1]`: 256 resolve
/// every extremum of a quartic.
pub(crate) const SEGMENT_SCAN_SAMPLES: usize = 256;
/// The refinement's tolerance in the segment's parameter.
pub(crate) const SEGMENT_PARAMETER_TOL: f64 = 1e-13;
