//! Keyframe chains: one P-curve segment per pair of consecutive keyframes,
//! joined without a jump in position or orientation.
//!
//! Each segment after the first starts with the frame the previous one ended
//! with, which fixes its `φ₀` ([§6](crate::math): the start frame is the ERF of
//! `solve(P₀)` rolled by `2φ₀`). That leaves `δ = φ₂ − φ₀` and the shape
//! angle `σ = φ₁ − φ₀`. With a prescribed roll at the segment's end, `δ` is
//! a root of the end-orientation equation and `σ` alone is free; with a free
//! end both are. The free angles minimise `E + w·κ²`: the distance deviation
//! `E` of [`super::interpolate`] (the segment's own best shape) plus the
//! squared *kink* κ, the angle between the previous segment's final
//! direction of motion and this one's initial direction, weighted by
//! [`KINK_WEIGHT`]; no choice may come nearer the object than
//! [`super::MIN_CLEARANCE_FRACTION`] allows.

use super::interpolate::{Problem, minimize_periodic};
use super::{
    Branch, KeyframePair, MIN_CLEARANCE_FRACTION, Orientation, PathError, SAME_POSITION_REL_TOL, Segment,
    check_clearance, check_rolls, interpolate, level_roll,
};
use crate::math::{Frame, Quat, nelder_mead, solve_a_i_abar};
use glam::DVec3;
use rayon::prelude::*;
use std::f64::consts::TAU;

/// The weight of the squared kink (radians²) against the distance
/// deviation `E`. Exact continuity would make each segment inherit the last
/// one's error, so that a chain wanders off; weighing the two keeps every
/// segment near its own best shape with kinks about 1/100 of the
/// distance-only choice's, and much larger weights bring the wandering back.
pub const KINK_WEIGHT: f64 = 100.0;
/// The grid over `(δ, σ)` for a free end: 10° steps, finer than any basin
/// of the objective (it changes smoothly with the angles).
const GRID: usize = 36;
/// Local minima of the grid refined; the rest are far worse.
const MAX_CANDIDATES: usize = 8;
/// Nelder–Mead stops when the simplex is this small (radians).
const SIMPLEX_TOL: f64 = 1e-12;

/// One keyframe of a chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Keyframe {
    /// Where the camera is.
    pub position: DVec3,
    /// How it is turned there.
    pub orientation: Orientation,
}

/// The direction of motion whose continuity matters: the velocity itself
/// when the camera rides the P-curve, its part across the view axis when a
/// distance profile replaces `|p|` (the profile's own radial speed is the
/// same on both sides of a junction for constant distance, and the P-curve
/// cannot change it otherwise).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    /// The P-curve's velocity itself.
    Velocity,
    /// The velocity's part across the view axis (tangent to the sphere
    /// about the object).
    Tangential,
}

impl Motion {
    /// The direction of motion at `position` moving with `velocity`.
    pub fn direction(self, position: DVec3, velocity: DVec3) -> DVec3 {
        match self {
            Motion::Velocity => velocity,
            Motion::Tangential => velocity.reject_from(position),
        }
    }
}

/// The angle between two directions of motion, in `[0, π]`: accurate near 0
/// (atan2 of the cross and dot products, not acos).
pub fn kink(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

/// How a segment of a chain begins: the frame it must start with and the
/// direction of motion it should continue.
#[derive(Clone, Copy, Debug)]
pub struct Arrival {
    pub frame: Frame,
    /// The velocity arriving at the keyframe.
    pub velocity: DVec3,
}

impl Arrival {
    /// How `previous` ends.
    pub fn after(previous: &Segment) -> Arrival {
        Arrival {
            frame: previous.rmdf(1.0),
            velocity: previous.velocity(1.0),
        }
    }
}

/// The segment from `from` to `to` (keyframes `k` and `k + 1`) that starts
/// with the arrival's frame and continues its direction of motion.
pub fn continue_chain(
    arrival: Arrival,
    from: &Keyframe,
    to: &Keyframe,
    k: usize,
    motion: Motion,
) -> Result<Segment, PathError> {
    let s0 = solve_a_i_abar(from.position).ok_or(PathError::AtObject { keyframe: k })?;
    let s1 = solve_a_i_abar(to.position).ok_or(PathError::AtObject { keyframe: k + 1 })?;
    let phi0 = Frame::euler_rodrigues(s0).roll_to(&arrival.frame) / 2.0;
    let incoming = motion.direction(from.position, arrival.velocity);
    let problem = Problem {
        s0,
        s1,
        r0: from.position.length(),
        r1: to.position.length(),
    };
    let a0 = s0 * Quat::u(phi0);
    // The kink of the segment with `δ, σ`, from p′(0) = 4 vect((A₁ − A₀) i Ā₀)
    // without building the segment.
    let kink_of = |delta: f64, sigma: f64| {
        let a2 = s1 * Quat::u(phi0 + delta);
        let a1 = Segment::middle_coefficient(a0, a2, phi0 + sigma);
        let v = ((a1 - a0) * Quat::I * a0.conj()).vect() * 4.0;
        kink(incoming, motion.direction(from.position, v))
    };

    // The objective: the distance deviation plus the weighted squared kink.
    let objective = |delta: f64, sigma: f64| {
        let k = kink_of(delta, sigma);
        problem.deviation([phi0, phi0 + sigma, phi0 + delta]) + KINK_WEIGHT * k * k
    };
    let pairs: Vec<(f64, f64)> = match to.orientation {
        Orientation::Roll(r) => {
            let target = level_roll(s1).ok_or(PathError::LevelUndefined { keyframe: k + 1 })? + r;
            problem
                .end_roots(phi0, target)
                .into_iter()
                .map(|delta| (delta, minimize_periodic(|sigma| objective(delta, sigma)).0))
                .collect()
        }
        Orientation::Free => grid_minima(&objective)
            .into_iter()
            .map(|(d, s)| nelder_mead(|x| objective(x[0], x[1]), [d, s], TAU / GRID as f64, SIMPLEX_TOL))
            .map(|x| (x[0], x[1]))
            .collect(),
    };

    let reference = problem.r0.min(problem.r1);
    let mut closest = None;
    let mut best: Option<(f64, Segment)> = None;
    for (delta, sigma) in pairs {
        let seg = Segment::from_solutions(s0, s1, [phi0, phi0 + sigma, phi0 + delta]);
        let (t, d) = seg.closest_approach();
        if d < MIN_CLEARANCE_FRACTION * reference {
            if closest.is_none_or(|(_, c): (f64, f64)| d > c) {
                closest = Some((t, d));
            }
            continue;
        }
        let j = objective(delta, sigma);
        if best.as_ref().is_none_or(|(b, _)| j < *b) {
            best = Some((j, seg));
        }
    }
    best.map(|b| b.1).ok_or_else(|| {
        let (t, distance) = closest.unwrap_or((0.0, 0.0));
        PathError::TooClose {
            keyframe: k,
            t,
            distance,
            reference,
        }
    })
}

/// The local minima of `f` on the periodic `GRID × GRID` grid over
/// `[0, 2π)²`, best first, at most [`MAX_CANDIDATES`].
fn grid_minima(f: &(impl Fn(f64, f64) -> f64 + Sync)) -> Vec<(f64, f64)> {
    let step = TAU / GRID as f64;
    // In parallel: each long chain solves one such grid per keyframe.
    let values: Vec<f64> = (0..GRID * GRID)
        .into_par_iter()
        .map(|i| f((i / GRID) as f64 * step, (i % GRID) as f64 * step))
        .collect();
    let at = |r: usize, c: usize| values[(r % GRID) * GRID + c % GRID];
    let mut minima: Vec<(f64, usize)> = (0..GRID * GRID)
        .filter(|&i| {
            let (r, c) = (i / GRID + GRID, i % GRID + GRID);
            let v = values[i];
            (r - 1..=r + 1).all(|rr| (c - 1..=c + 1).all(|cc| (rr, cc) == (r, c) || at(rr, cc) >= v))
        })
        .map(|i| (values[i], i))
        .collect();
    minima.sort_by(|a, b| a.0.total_cmp(&b.0));
    minima
        .into_iter()
        .take(MAX_CANDIDATES)
        .map(|(_, i)| ((i / GRID) as f64 * step, (i % GRID) as f64 * step))
        .collect()
}

/// Passes over a closed chain: each re-solves the first segment to continue
/// the direction in which the last one arrived, and the rest after it; two
/// bring the closing kink down to the open joins' size.
const CLOSING_PASSES: usize = 2;

/// Solve a chain of three or more keyframes (see [`chain`](self)).
pub(super) fn solve_chain(keys: &[Keyframe], motion: Motion, radii: &[f64]) -> Result<Vec<Segment>, PathError> {
    check_rolls(&keys.iter().map(|k| k.orientation).collect::<Vec<_>>())?;
    let n = (keys.len() - 1) as f64;
    let first = KeyframePair {
        start: keys[0].position,
        end: keys[1].position,
        start_orientation: keys[0].orientation,
        end_orientation: keys[1].orientation,
        shape: None,
        branch: Branch::Preferred,
    };
    let first = interpolate(&first, 0)?.segment;
    check_clearance(&first, 0, radii).map_err(|e| e.at_path_parameter(0, n))?;
    let rest = |first: Segment| -> Result<Vec<Segment>, PathError> {
        let mut segments = vec![first];
        for k in 1..keys.len() - 1 {
            let next = continue_chain(Arrival::after(&segments[k - 1]), &keys[k], &keys[k + 1], k, motion)
                .map_err(|e| e.at_path_parameter(k, n))?;
            segments.push(next);
        }
        Ok(segments)
    };
    let mut segments = rest(first)?;
    let last = keys[keys.len() - 1].position;
    let closed = (last - keys[0].position).length() <= SAME_POSITION_REL_TOL * radii[0];
    if closed {
        for _ in 0..CLOSING_PASSES {
            let arrival = Arrival {
                // The first frame stays as the first keyframe asks.
                frame: segments[0].rmdf(0.0),
                velocity: segments.last().expect("a chain has segments").velocity(1.0),
            };
            let first =
                continue_chain(arrival, &keys[0], &keys[1], 0, motion).map_err(|e| e.at_path_parameter(0, n))?;
            segments = rest(first)?;
        }
    }
    Ok(segments)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kink_is_accurate_near_zero() {
        let a = DVec3::new(1.0, 2.0, 3.0);
        let b = a + DVec3::new(0.0, 0.0, 1e-9).cross(a);
        let expected = (b - a).length() / a.length();
        assert!((kink(a, b) - expected).abs() < 1e-15);
        assert!((kink(a, -a) - std::f64::consts::PI).abs() < 1e-15);
    }
}
