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
use super::plan::SAME_DIRECTION_TOL;
use super::{
    Branch, Distance, KeyframePair, MIN_CLEARANCE_FRACTION, Orientation, PathError, Segment, check_clearance,
    check_rolls, interpolate, level_frame, level_roll,
};
use crate::math::{Frame, Pchip, Quat, nelder_mead, solve_a_i_abar};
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

/// The segment from `from` to `to` that starts with the arrival's frame:
/// [`continue_chain`], or where both look along one axis (a push-in or
/// pull-back) the radial segment, whose view direction and frame stay put.
fn next_segment(
    arrival: Arrival,
    from: &Keyframe,
    to: &Keyframe,
    k: usize,
    motion: Motion,
) -> Result<Segment, PathError> {
    if from.position.angle_between(to.position) < SAME_DIRECTION_TOL {
        return radial(from, to, arrival.frame, k);
    }
    continue_chain(arrival, from, to, k, motion)
}

/// The radial segment from `from` to `to` (one view direction, `P₁ = cP₀`)
/// starting with `frame`: with equal angles `solve(P₁) = √c·solve(P₀)` and
/// `b = √c·P₀`, so `A₁ = c^¼ A₀` and `A(t) = A₀((1−t) + c^¼ t)²`: the view
/// direction and the frame stay put and the distance
/// `|P₀|((1−t) + c^¼ t)⁴` runs monotonically from one end to the other.
fn radial(from: &Keyframe, to: &Keyframe, frame: Frame, k: usize) -> Result<Segment, PathError> {
    shaped(from.position, to.position, frame, (0.0, 0.0), k)
}

/// The segment from `p0` to `p1` (keyframes `k`, `k + 1` in errors) of
/// shape `(δ, σ)` that starts with `frame` (which sets `φ₀`, [§6](crate::math)).
fn shaped(p0: DVec3, p1: DVec3, frame: Frame, (delta, sigma): (f64, f64), k: usize) -> Result<Segment, PathError> {
    let s0 = solve_a_i_abar(p0).ok_or(PathError::AtObject { keyframe: k })?;
    let s1 = solve_a_i_abar(p1).ok_or(PathError::AtObject { keyframe: k + 1 })?;
    let phi0 = Frame::euler_rodrigues(s0).roll_to(&frame) / 2.0;
    Ok(Segment::from_solutions(s0, s1, [phi0, phi0 + sigma, phi0 + delta]))
}

/// Solve a chain of keyframes (see [`chain`](self)); `closed` when the last
/// keyframe repeats the first.
pub(super) fn solve_chain(
    keys: &[Keyframe],
    motion: Motion,
    radii: &[f64],
    closed: bool,
) -> Result<Vec<Segment>, PathError> {
    check_rolls(&keys.iter().map(|k| k.orientation).collect::<Vec<_>>())?;
    let n = (keys.len() - 1) as f64;
    let first = if keys[0].position.angle_between(keys[1].position) < SAME_DIRECTION_TOL {
        radial(&keys[0], &keys[1], start_frame(&keys[0])?, 0)?
    } else {
        let first = KeyframePair {
            start: keys[0].position,
            end: keys[1].position,
            start_orientation: keys[0].orientation,
            end_orientation: keys[1].orientation,
            shape: None,
            branch: Branch::Preferred,
        };
        interpolate(&first, 0)?.segment
    };
    check_clearance(&first, 0, radii).map_err(|e| e.at_path_parameter(0, n))?;
    let rest = |first: Segment| -> Result<Vec<Segment>, PathError> {
        let mut segments = vec![first];
        for k in 1..keys.len() - 1 {
            let next = next_segment(Arrival::after(&segments[k - 1]), &keys[k], &keys[k + 1], k, motion)
                .map_err(|e| e.at_path_parameter(k, n))?;
            segments.push(next);
        }
        Ok(segments)
    };
    let mut segments = rest(first)?;
    if closed {
        for _ in 0..CLOSING_PASSES {
            let arrival = Arrival {
                // The first frame stays as the first keyframe asks.
                frame: segments[0].rmdf(0.0),
                velocity: segments.last().expect("a chain has segments").velocity(1.0),
            };
            let first = next_segment(arrival, &keys[0], &keys[1], 0, motion).map_err(|e| e.at_path_parameter(0, n))?;
            segments = rest(first)?;
        }
    }
    Ok(segments)
}

/// The weight of the distance deviation `E` against the squared tangent
/// errors (radians²) when a piece of a planned path is fitted: small, so
/// that the directions of motion are met first, yet enough to keep the
/// P-curve near the sphere (where its view direction moves evenly) and to
/// choose among shapes with equal tangents.
const PIECE_DEVIATION_WEIGHT: f64 = 1.0;

/// The angles `(δ, σ)` (relative to `φ₀`) of the segment from `from` to `to`
/// (unit directions) whose directions of motion at its ends come closest to
/// `leave` and `arrive` (zero: not prescribed), a G¹ Hermite fit on the
/// sphere; among those clear of the object ([`MIN_CLEARANCE_FRACTION`]).
/// Without one, the closest approach of the best refused (on the unit
/// sphere).
fn fit_piece(from: DVec3, to: DVec3, leave: DVec3, arrive: DVec3) -> Result<(f64, f64), f64> {
    let s0 = solve_a_i_abar(from).ok_or(0.0)?;
    let s1 = solve_a_i_abar(to).ok_or(0.0)?;
    let problem = Problem {
        s0,
        s1,
        r0: 1.0,
        r1: 1.0,
    };
    let miss = |want: DVec3, at: DVec3, v: DVec3| {
        if want == DVec3::ZERO {
            0.0
        } else {
            kink(want, v.reject_from_normalized(at)).powi(2)
        }
    };
    let objective = |delta: f64, sigma: f64| {
        let a2 = s1 * Quat::u(delta);
        let a1 = Segment::middle_coefficient(s0, a2, sigma);
        // p′(0) = 4 vect((A₁ − A₀) i Ā₀), p′(1) = 4 vect((A₂ − A₁) i Ā₂).
        let v0 = ((a1 - s0) * Quat::I * s0.conj()).vect();
        let v1 = ((a2 - a1) * Quat::I * a2.conj()).vect();
        miss(leave, from, v0) + miss(arrive, to, v1) + PIECE_DEVIATION_WEIGHT * problem.deviation([0.0, sigma, delta])
    };
    let mut best: Option<(f64, (f64, f64))> = None;
    let mut nearest: f64 = 0.0;
    for (d, s) in grid_minima(&objective) {
        let x = nelder_mead(|x| objective(x[0], x[1]), [d, s], TAU / GRID as f64, SIMPLEX_TOL);
        let seg = Segment::from_solutions(s0, s1, [0.0, x[1], x[0]]);
        let approach = seg.closest_approach().1;
        if approach < MIN_CLEARANCE_FRACTION {
            nearest = nearest.max(approach);
            continue;
        }
        let j = objective(x[0], x[1]);
        if best.is_none_or(|b| j < b.0) {
            best = Some((j, (x[0], x[1])));
        }
    }
    best.map(|b| b.1).ok_or(nearest)
}

/// Solve a planned keyframe path ([`plan`](super::plan)): the chain through
/// the plan's points with every orientation free but the first. With a
/// distance profile the points are on the unit sphere and each piece is
/// fitted on its own to the intended curve's directions of motion at its
/// ends ([`fit_piece`]), so that no piece inherits another's error; each
/// then starts with the frame the one before ended with. For
/// [`Distance::Curve`] (the P-curve's own distance) the points lie at the
/// smooth profile's distances and the chain continues each direction of
/// motion as [`continue_chain`] does. Returns the segments and each
/// keyframe's path parameter; errors name the keyframes of the leg they
/// arise in.
pub(super) fn solve_planned(
    keys: &[Keyframe],
    radii: &[f64],
    distance: Distance,
    motion: Motion,
    closed: bool,
) -> Result<(Vec<Segment>, Vec<f64>), PathError> {
    let directions: Vec<DVec3> = keys.iter().zip(radii).map(|(k, r)| k.position / *r).collect();
    let plan = super::plan::plan(&directions);
    let n = plan.directions.len() - 1;
    let key_t: Vec<f64> = plan.keyframe_index.iter().map(|&i| i as f64 / n as f64).collect();
    let last = keys.len() - 1;
    // A chain point's leg: the keyframe it follows.
    let leg = |j: usize| (plan.keyframe_index.partition_point(|&i| i <= j).clamp(1, keys.len()) - 1).min(last - 1);
    // On the unit sphere: `near` in the leg's nearer keyframe's distances.
    let too_close = |j: usize, t: f64, near: f64| {
        let reference = radii[leg(j)].min(radii[leg(j) + 1]);
        PathError::TooClose {
            keyframe: leg(j),
            t,
            distance: near * reference,
            reference,
        }
    };
    if distance != Distance::Curve {
        let d = &plan.directions;
        // A push-in piece is radial: shape (0, 0) ([`radial`]).
        let shapes = (0..n)
            .into_par_iter()
            .map(|j| {
                if d[j].angle_between(d[j + 1]) < SAME_DIRECTION_TOL {
                    return Ok((0.0, 0.0));
                }
                fit_piece(d[j], d[j + 1], plan.leave[j], plan.arrive[j + 1])
                    .map_err(|near| too_close(j, (j as f64 + 0.5) / n as f64, near))
            })
            .collect::<Vec<_>>()
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
        let mut segments: Vec<Segment> = Vec::with_capacity(n);
        for (j, shape) in shapes.into_iter().enumerate() {
            let frame = match segments.last() {
                Some(s) => s.rmdf(1.0),
                None => start_frame(&keys[0])?,
            };
            segments.push(shaped(d[j], d[j + 1], frame, shape, leg(j))?);
        }
        return Ok((segments, key_t));
    }
    let ln_r = Pchip::new(key_t.clone(), radii.iter().map(|r| r.ln()).collect());
    let mut points: Vec<DVec3> = plan
        .directions
        .iter()
        .enumerate()
        .map(|(j, d)| *d * ln_r.eval(j as f64 / n as f64).exp())
        .collect();
    for (k, &i) in plan.keyframe_index.iter().enumerate() {
        points[i] = keys[k].position;
    }
    let chain: Vec<Keyframe> = points
        .iter()
        .enumerate()
        .map(|(j, &position)| Keyframe {
            position,
            orientation: if j == 0 { keys[0].orientation } else { Orientation::Free },
        })
        .collect();
    let chain_radii: Vec<f64> = points.iter().map(|p| p.length()).collect();
    let segments = solve_chain(&chain, motion, &chain_radii, closed).map_err(|e| match e {
        PathError::TooClose {
            keyframe,
            t,
            distance,
            reference,
        } => PathError::TooClose {
            keyframe: leg(keyframe),
            t,
            distance,
            reference,
        },
        PathError::AtObject { keyframe } => PathError::AtObject {
            keyframe: leg(keyframe),
        },
        e => e,
    })?;
    Ok((segments, key_t))
}

/// The frame a path starts with: the first keyframe's level frame rolled as
/// it asks, or with a free first keyframe the level one (the ERF straight
/// above or below the object).
fn start_frame(key: &Keyframe) -> Result<Frame, PathError> {
    let s0 = solve_a_i_abar(key.position).ok_or(PathError::AtObject { keyframe: 0 })?;
    let erf = Frame::euler_rodrigues(s0);
    let level = level_frame(erf.e1);
    Ok(match key.orientation {
        Orientation::Roll(r) => level.ok_or(PathError::LevelUndefined { keyframe: 0 })?.rolled(r),
        Orientation::Free => level.unwrap_or(erf),
    })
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
