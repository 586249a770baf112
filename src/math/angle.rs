//! Angles as points of the circle.

use std::f64::consts::{PI, TAU};

/// `a` wrapped into `(−π, π]`: the same direction, as the smallest signed
/// turn from zero.
pub fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(TAU);
    if w > PI { w - TAU } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_the_half_open_interval() {
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), PI);
        assert!((wrap(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap(-7.0 * TAU + 0.25) - 0.25).abs() < 1e-12);
        assert_eq!(wrap(0.0), 0.0);
    }
}
