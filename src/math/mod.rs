//! Quaternion algebra for P-curves and their frames, in f64, and the small
//! numerical tools the path solver needs.
//!
//! Formulas follow `MATH.md` (the corrected form of Farouki, Giannelli and
//! Sestini 2013 and of the seminar thesis it is drawn from).

mod angle;
mod bernstein;
mod frame;
mod optimize;
mod quat;
mod solve;

pub use angle::wrap;
pub use bernstein::{Bernstein, Coeff, binomial};
pub use frame::{Frame, erf_spin, erf_spin_rational, norm_sq_poly, pcurve};
pub use optimize::golden_section_min;
pub use quat::Quat;
pub use solve::solve_a_i_abar;
