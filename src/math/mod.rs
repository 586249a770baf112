//! Quaternion algebra for P-curves and their frames, in f64, and the small
//! numerical tools the path solver needs.
//!
//! # The mathematics of the camera paths
//!
//! Sources: R. T. Farouki, C. Giannelli, A. Sestini, *An interpolation
//! scheme for designing rational rotation-minimizing camera motions*, Adv.
//! Comput. Math. 38 (2013) 63–82; R. T. Farouki, C. Giannelli, *Spatial
//! camera orientation control by rotation-minimizing directed frames*,
//! Comput. Animat. Virtual Worlds 20 (2009) 457–472; and a 2020 seminar
//! thesis that follows them. The thesis has printing errors; the forms below
//! are the corrected ones, each checked numerically by the tests. Other
//! modules cite these sections as "§n".
//!
//! **§1 Quaternions.** `A = (a, 𝐚) = a + a₁i + a₂j + a₃k`, `Ā = (a, −𝐚)`,
//! `|A|² = AĀ`; a pure quaternion (scalar 0) is a vector of R³. The Hamilton
//! product is `(a,𝐚)(b,𝐛) = (ab − 𝐚·𝐛, a𝐛 + b𝐚 + 𝐚×𝐛)`. `U(φ) = cos φ + i sin φ`.
//! The object sits at the origin, the camera at `p(t)`, `t ∈ [0, 1]`, and
//! `e₁ = p/|p|` points from the object to the camera (which looks along `−e₁`).
//!
//! **§2 P-curves.** For a quaternion polynomial `A(t)` of degree n,
//! `p = A i Ā` is a pure quaternion of degree 2n with `|p| = |A|²`: with
//! `A = u + vi + pj + qk`, `p = (u² + v² − p² − q², 2(uq + vp), 2(vq − up))`,
//! so `p/|p|` is rational. In Bernstein form, `A = Σ Aᵢ Bᵢⁿ` gives
//! `p = Σ pₖ Bₖ²ⁿ` with `pₖ = Σ_{i+j=k} C(n,i) C(n,j) / C(2n,k) · Aᵢ i Āⱼ`
//! (each symmetric pair `Aᵢ i Āⱼ + Aⱼ i Āᵢ` is pure).
//!
//! **§3 Solving `A i Ā = C`.** For a pure `C ≠ 0`, `c = C/|C|`, every
//! solution is `A(φ) = √|C| · (c + i)/|c + i| · U(φ)`. When `c₁ < 0`,
//! `c₁ + 1` is computed as `(c₂² + c₃²)/(1 − c₁)` (no cancellation); at
//! `c = −i` the formula is 0/0 and `A = √|C| · j · U(φ)` is taken (`j i j̄ = −i`).
//! `C = 0` (a camera at the object) has no frame.
//!
//! **§4 Frames and spin.** The Euler–Rodrigues frame of `A` is
//! `eₖ = A uₖ Ā / |A|²` for `uₖ = i, j, k`: orthonormal, right-handed, with
//! `e₁ = p/|p|` (a directed frame). Its angular velocity is
//! `ω = 2 vect(A′Ā)/|A|²` and its spin about the view axis
//! `ω₁ = ⟨ω, e₁⟩ = −2 scal(A′ i Ā)/|A|²`. The frame is rotation-minimizing
//! (an RMDF) when `ω₁ ≡ 0`: the image never spins about its centre.
//!
//! **§5 Two keyframes.** From positions `P₀, P₁` and angles `φ₀, φ₁, φ₂`:
//! `A₀ = solve(P₀)·U(φ₀)`, `A₂ = solve(P₁)·U(φ₂)`, `b = vect(A₀ i Ā₂)`,
//! `A₁ = solve(b)·U(φ₁)` (0 when `b = 0`), and the quadratic
//! `A = A₀(1−t)² + A₁·2t(1−t) + A₂t²`; `A₁ i Ā₁ = vect(A₀ i Ā₂)` is what
//! gives the quartic path a rational RMDF. That RMDF is the ERF of `B = AQ`,
//! `Q = q₀ − i q₁`, with the quadratics `q₀` (Bernstein coefficients
//! `|A₀|², scal(Ā₀A₁), |A₁|²`) and `q₁` (`0, ⟨Ā₀A₁, i⟩, ⟨Ā₀A₂, i⟩`, where
//! `⟨X, i⟩` is X's i component); `eₖ = B uₖ B̄/|B|²`. Since
//! `|Q|² = |A₀|²|A|²`, `B/|B| = AQ/(|A₀||A|²)` is a rational unit
//! quaternion: the orientation is an exact rational function of t and
//! `ω₁ = 0` to rounding.
//!
//! **§6 Free angles and end orientations.** Adding one ψ to all three angles
//! keeps the path and rolls the frame by `2ψ`, so the shape depends on
//! `φ₁ − φ₀` and `φ₂ − φ₀` only. At t = 0 the RMDF is the ERF of
//! `solve(P₀)` rolled by `2φ₀` about `e₁`; at t = 1 that of `solve(P₁)`
//! rolled by `2(φ₂ − θ)`, `θ = atan2(scal(A₀ i Ā₂), |b|)`; neither depends on
//! `φ₁`. Prescribing both ends sets `φ₀` from the start roll and solves
//! `2(φ₂ − θ) ≡ α₁ (mod 2π)` for `φ₂` (θ depends on `φ₂ − φ₀`), which has two roots (two paths,
//! the branches); `φ₁` stays free and shapes the path. The frame depends
//! only on the direction `p/|p|`, so scaling the position by any positive
//! function of t (a distance profile) adds no roll.
//!
//! **§7 Closed loops.** An RMDF carries image up parallel along the path of
//! `p/|p|` on the unit sphere, so after a closed loop the frame comes back
//! rolled by the solid angle the loop encloses: a circular orbit at
//! elevation `e` ends rolled by `360°·sin e` a turn, while a camera kept
//! level spins about its view axis at `ω₁ = (dλ/dt) sin e` instead.

mod angle;
mod bernstein;
mod frame;
mod optimize;
mod pchip;
mod quat;
mod solve;

pub use angle::wrap;
pub use bernstein::{Bernstein, Coeff, binomial};
pub use frame::{Frame, erf_spin, erf_spin_rational, norm_sq_poly, pcurve};
pub use optimize::{Domain, golden_section_min, nelder_mead, newton_bisection, scan_golden_min};
pub use pchip::Pchip;
pub use quat::Quat;
pub use solve::solve_a_i_abar;
