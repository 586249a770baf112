//! Two-keyframe interpolation with prescribed end orientations ([§6](crate::math)).
//!
//! A segment's path depends only on `δ = φ₂ − φ₀` and the *shape angle*
//! `σ = φ₁ − φ₀`; adding ψ to all three angles rolls every frame by 2ψ and
//! keeps the path. The start frame is the ERF of `solve(P₀)` rolled by `2φ₀`,
//! so a start orientation fixes `φ₀`. The end frame does not depend on `σ`,
//! so an end orientation is an equation in `δ` alone with (in practice) two
//! roots: two *branches*, two different paths. The shape angle stays free.
//!
//! Where the user leaves a choice open, flyby takes the path whose distance to
//! the object follows the keyframes' distances most closely: it minimises
//! `E = ∫₀¹ ln²(|p(t)| / r̂(t)) dt` with `r̂(t) = |P₀|^(1−t) |P₁|^t`. That is
//! the path nearest to an orbit (or a spiral, when the distances differ), and
//! `E` grows without bound as the path nears the object, so the choice also
//! stays clear of it. Branches are ranked by the same `E`.

use super::segment::end_frame_quat;
use super::{PathError, Segment};
use crate::math::{Domain, Frame, Quat, newton_bisection, scan_golden_min, solve_a_i_abar, wrap};
use glam::DVec3;
use std::f64::consts::{PI, TAU};

/// How a keyframe's camera is turned about its view axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Orientation {
    /// Image up as close as possible to world +Y, then rolled by this many
    /// radians (right-hand rule about the axis from the object to the camera).
    Roll(f64),
    /// Whatever the path needs: the solver chooses.
    Free,
}

impl Orientation {
    /// Image up as close as possible to world +Y.
    pub const LEVEL: Orientation = Orientation::Roll(0.0);
}

/// Which of the paths that meet both end orientations to take.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Branch {
    /// The one with the smaller distance deviation `E`.
    #[default]
    Preferred,
    /// The other one.
    Alternate,
}

impl Branch {
    /// Its name, as `serde` spells it.
    pub fn name(self) -> &'static str {
        match self {
            Branch::Preferred => "preferred",
            Branch::Alternate => "alternate",
        }
    }
}

/// A two-keyframe problem in the form users give it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeyframePair {
    /// The first keyframe's position.
    pub start: DVec3,
    /// The second keyframe's position.
    pub end: DVec3,
    /// How the camera is turned at the first.
    pub start_orientation: Orientation,
    /// How the camera is turned at the second.
    pub end_orientation: Orientation,
    /// The shape angle `σ = φ₁ − φ₀` in radians; `None` lets the solver
    /// choose. Used by [`OrientationMode::ZeroSpin`](super::OrientationMode::ZeroSpin)
    /// only: other modes plan the path.
    pub shape: Option<f64>,
    /// Which branch to take where two paths meet both orientations
    /// (`zero-spin` only).
    pub branch: Branch,
}

/// A solved pair: the segment and how many branches met the end orientations
/// (0 when the end was free).
#[derive(Clone, Debug)]
pub struct Solution {
    /// The segment.
    pub segment: Segment,
    /// How many branches met both end orientations (0 with a free end).
    pub branches: usize,
}

/// How finely the free angles are scanned before refinement: 5° steps, well
/// below the width of any basin of `E` (the path changes smoothly with them).
const ANGLE_SCAN_STEPS: usize = 72;
/// How finely `δ` is scanned for roots of the end-orientation equation.
const ROOT_SCAN_STEPS: usize = 720;
/// Bisections of each root's scan step: enough to close it to adjacent floats.
const ROOT_BISECTIONS: usize = 80;
/// Below this `sin` of the angle between the view axis and world Y the
/// level frame is undefined: image up would be normalised from round-off
/// (the camera looks straight up or down, to 1e-9 rad).
pub const LEVEL_UNDEFINED_SIN: f64 = 1e-9;
/// Refinement tolerance for the free angles (radians).
const ANGLE_TOL: f64 = 1e-11;

/// The angle that rolls the ERF of `s` onto the level frame at `s i s̄`, or
/// `None` straight above or below the object.
pub fn level_roll(s: Quat) -> Option<f64> {
    let erf = Frame::euler_rodrigues(s);
    let level = level_frame(erf.e1)?;
    Some(erf.roll_to(&level))
}

/// The level frame with view axis `e1`: `e₃` (image up) is world +Y made
/// perpendicular to `e₁`, `e₂ = e₃ × e₁` (image right).
pub fn level_frame(e1: DVec3) -> Option<Frame> {
    let up = DVec3::Y.reject_from_normalized(e1);
    if up.length() < LEVEL_UNDEFINED_SIN {
        return None;
    }
    let e3 = up.normalize();
    Some(Frame {
        e1,
        e2: e3.cross(e1),
        e3,
    })
}

/// Solve a two-keyframe problem ([§5–6](crate::math)); keyframes are numbered
/// `first` and `first + 1` in errors.
pub fn interpolate(pair: &KeyframePair, first: usize) -> Result<Solution, PathError> {
    let s0 = solve_a_i_abar(pair.start).ok_or(PathError::AtObject { keyframe: first })?;
    let s1 = solve_a_i_abar(pair.end).ok_or(PathError::AtObject { keyframe: first + 1 })?;
    let target = |o: Orientation, s: Quat, k: usize| -> Result<Option<f64>, PathError> {
        match o {
            Orientation::Free => Ok(None),
            Orientation::Roll(r) => Ok(Some(
                level_roll(s).ok_or(PathError::LevelUndefined { keyframe: k })? + r,
            )),
        }
    };
    let start = target(pair.start_orientation, s0, first)?;
    let end = target(pair.end_orientation, s1, first + 1)?;
    let problem = Problem {
        s0,
        s1,
        r0: pair.start.length(),
        r1: pair.end.length(),
    };

    let (phi, branches) = match (start, end) {
        (Some(a0), Some(a1)) => {
            let phi0 = a0 / 2.0;
            let mut candidates: Vec<([f64; 3], f64)> = problem
                .end_roots(phi0, a1)
                .into_iter()
                .map(|delta| problem.with_shape(phi0, phi0 + delta, pair.shape))
                .collect();
            // Stable: equal deviations keep the scan's order of δ.
            candidates.sort_by(|a, b| a.1.total_cmp(&b.1));
            let n = candidates.len();
            let pick = match pair.branch {
                Branch::Preferred => 0,
                Branch::Alternate => 1,
            };
            let phi = candidates.get(pick).ok_or(PathError::NoBranch {
                keyframe: first,
                branch: pair.branch,
                found: n,
            })?;
            (phi.0, n)
        }
        (_, None) => {
            // Both ends free: the start is level (straight above or below
            // the object, the ERF of solve(P₀)), a deterministic choice.
            let phi0 = start.or_else(|| level_roll(s0)).unwrap_or(0.0) / 2.0;
            (problem.best_delta(phi0, pair.shape), 0)
        }
        (None, Some(a1)) => {
            let phi = problem.best_delta(0.0, pair.shape);
            let seg = Segment::from_solutions(s0, s1, phi);
            let psi = seg.rmdf(1.0).roll_to(&Frame::euler_rodrigues(s1).rolled(a1)) / 2.0;
            (phi.map(|x| x + psi), 0)
        }
    };
    if pair.branch == Branch::Alternate && branches == 0 {
        return Err(PathError::NoBranch {
            keyframe: first,
            branch: Branch::Alternate,
            found: 0,
        });
    }
    Ok(Solution {
        segment: Segment::from_solutions(s0, s1, phi),
        branches,
    })
}

pub(crate) struct Problem {
    pub s0: Quat,
    pub s1: Quat,
    pub r0: f64,
    pub r1: f64,
}

impl Problem {
    /// The distance deviation `E` of the segment with these angles.
    pub(crate) fn deviation(&self, phi: [f64; 3]) -> f64 {
        const SAMPLES: usize = 64;
        let dist = Segment::distance_of(self.s0, self.s1, phi);
        let (l0, l1) = (self.r0.ln(), self.r1.ln());
        let sum: f64 = (0..SAMPLES)
            .map(|i| {
                let t = (i as f64 + 0.5) / SAMPLES as f64;
                let d = dist.eval(t).ln() - ((1.0 - t) * l0 + t * l1);
                d * d
            })
            .sum();
        let e = sum / SAMPLES as f64;
        if e.is_nan() { f64::INFINITY } else { e }
    }

    /// The angles for `φ₀, φ₂` with the given shape, or the best one; and `E`.
    fn with_shape(&self, phi0: f64, phi2: f64, shape: Option<f64>) -> ([f64; 3], f64) {
        let at = |sigma: f64| [phi0, phi0 + sigma, phi2];
        let sigma = match shape {
            Some(s) => s,
            None => minimize_periodic(|sigma| self.deviation(at(sigma))).0,
        };
        (at(sigma), self.deviation(at(sigma)))
    }

    /// The angles minimising `E` over `δ` (and `σ` unless given), for a fixed `φ₀`.
    fn best_delta(&self, phi0: f64, shape: Option<f64>) -> [f64; 3] {
        let (delta, _) = minimize_periodic(|delta| self.with_shape(phi0, phi0 + delta, shape).1);
        self.with_shape(phi0, phi0 + delta, shape).0
    }

    /// The roll from the ERF of `solve(P₁)` to the RMDF at t = 1.
    fn end_roll(&self, phi0: f64, phi2: f64) -> f64 {
        let end = end_frame_quat(self.s0 * Quat::u(phi0), self.s1 * Quat::u(phi2));
        Frame::euler_rodrigues(self.s1).roll_to(&Frame::euler_rodrigues(end))
    }

    /// Every `δ ∈ [0, 2π)` for which the end frame is rolled by `target` from
    /// the ERF of `solve(P₁)`: a scan for sign changes of the wrapped residual
    /// (skipping its 2π jumps), each refined by bisection.
    pub(crate) fn end_roots(&self, phi0: f64, target: f64) -> Vec<f64> {
        let residual = |delta: f64| wrap(self.end_roll(phi0, phi0 + delta) - target);
        let step = TAU / ROOT_SCAN_STEPS as f64;
        let mut roots = Vec::new();
        let mut prev = (0.0, residual(0.0));
        for k in 1..=ROOT_SCAN_STEPS {
            let x = k as f64 * step;
            let cur = (x, residual(x));
            if prev.1 == 0.0 {
                roots.push(prev.0);
            } else if prev.1.signum() != cur.1.signum() && (prev.1 - cur.1).abs() < PI {
                let mid = 0.5 * (prev.0 + cur.0);
                roots.push(newton_bisection(
                    residual,
                    None,
                    prev,
                    cur.0,
                    mid,
                    None,
                    ROOT_BISECTIONS,
                ));
            }
            prev = cur;
        }
        roots
    }
}

/// Minimum of a 2π-periodic function of an angle: `(angle in [0, 2π), value)`.
pub(crate) fn minimize_periodic(f: impl Fn(f64) -> f64) -> (f64, f64) {
    scan_golden_min(f, 0.0, TAU, ANGLE_SCAN_STEPS, ANGLE_TOL, Domain::Periodic)
}
