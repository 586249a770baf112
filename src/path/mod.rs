//! Camera paths: P-curve segments through the keyframes with their RMDF, the
//! distance profile, the orientation mode and the frame timing, evaluated to
//! exact per-frame poses.

mod arc;
mod chain;
mod error;
mod excursion;
mod interpolate;
mod orbit;
pub mod plan;
mod pose;
mod segment;
mod solve;
mod spec;
mod timing;

pub use arc::ArcTable;
use arc::arc_position;
pub use chain::{KINK_WEIGHT, Keyframe, Motion, kink};
pub use error::{PathError, Quantity};
pub use excursion::{Excursion, polyline_length};
pub use interpolate::{Branch, KeyframePair, Orientation, Solution, interpolate, level_frame, level_roll};
pub use orbit::{Orbit, OrbitDeviation};
pub use pose::CameraPose;
pub use segment::{Segment, SegmentError};
use solve::{check_clearance, check_rolls};
pub use spec::{Distance, OrientationMode, PathSpec, RawPair, SAME_DISTANCE_REL_TOL, SAME_POSITION_REL_TOL};
pub use timing::{ArcLength, Ease, Spacing};

use crate::math::{Domain, Frame, Pchip, scan_golden_min, wrap};
use chain::solve_planned;
use glam::DVec3;

/// The path may not come closer to the object than this fraction of the
/// nearer keyframe's distance. Nearer than that the view direction swings
/// through most of a half turn within a few percent of the path (a whip pan),
/// and at zero the frame is undefined; a fly-by never wants it.
pub const MIN_CLEARANCE_FRACTION: f64 = 0.05;

/// A junction of two segments of the chain.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Junction {
    /// The keyframe there, or `None` where the solver split a leg.
    pub keyframe: Option<usize>,
    /// The path parameter of the junction.
    pub t: f64,
    /// The angle between the directions of motion arriving and leaving, degrees.
    pub kink_deg: f64,
}

/// A camera path: where the camera is at each `t ∈ [0, 1]` and how it is
/// turned. Segment `k` of `n` covers `t ∈ [k/n, (k+1)/n]`; within each the
/// orientation is exact (the rational RMDF, then the mode's roll).
#[derive(Clone, Debug)]
pub struct CameraPath {
    /// The chain of P-curve segments. A keyframe path's legs are split into
    /// several ([`plan`]) unless the orientation is `zero-spin`.
    pub segments: Vec<Segment>,
    /// The distance profile.
    pub distance: Distance,
    /// How the camera is turned about the view axis.
    pub mode: OrientationMode,
    /// The number of branches that met both end orientations of a
    /// two-keyframe `zero-spin` path (0 otherwise).
    pub branches: usize,
    /// Each keyframe's path parameter.
    keyframe_t: Vec<f64>,
    /// Each keyframe's distance to the object.
    radii: Vec<f64>,
    /// `ln r` through the keyframes by [`arc`](Self::arc) position, for
    /// [`Distance::Smooth`].
    smooth: Pchip,
    /// Per segment, where along the path it starts and ends and how fast
    /// the path position advances there per unit of the segment's own
    /// parameter, `[s₀, s₁, ṡ₀, ṡ₁]` (see [`ArcTable`]).
    arc: Vec<[f64; 4]>,
    /// Each keyframe's path position `s` ([`ArcTable`]).
    keyframe_s: Vec<f64>,
    /// The roll about the view axis added to the RMDF, by `t`: through the
    /// keyframes whose orientation is prescribed, so that the spin is the
    /// least that meets them ([`OrientationMode::Rmdf`]).
    roll: Pchip,
    /// Whether `roll` is zero everywhere (the frame is the exact RMDF).
    no_roll: bool,
    /// How each keyframe asked to be turned.
    orientations: Vec<Orientation>,
}

impl CameraPath {
    /// For each keyframe that prescribes its orientation (a roll from
    /// level), how far the camera's frame there is turned from it about the
    /// view axis: `(keyframe, radians)`. Every mode but `level` meets them
    /// to rounding; `level` has no prescribed keyframes.
    pub fn keyframe_misses(&self) -> Vec<(usize, f64)> {
        if self.mode == OrientationMode::Level {
            return Vec::new();
        }
        self.orientations
            .iter()
            .enumerate()
            .filter_map(|(k, o)| {
                let Orientation::Roll(r) = *o else { return None };
                let frame = self.frame(self.keyframe_t[k]);
                let target = level_frame(frame.e1)?.rolled(r);
                Some((k, frame.roll_to(&target)))
            })
            .collect()
    }

    /// The segment and its own parameter at path parameter `t`.
    pub fn locate(&self, t: f64) -> (usize, f64) {
        let n = self.segments.len();
        let x = t.clamp(0.0, 1.0) * n as f64;
        let k = (x.floor() as usize).min(n - 1);
        (k, x - k as f64)
    }

    /// The keyframe that begins segment `k`'s leg.
    fn leg_of(&self, k: usize) -> usize {
        let t = (k as f64 + 0.5) / self.segments.len() as f64;
        self.keyframe_t
            .partition_point(|&x| x <= t)
            .clamp(1, self.radii.len() - 1)
            - 1
    }

    /// Each keyframe's path parameter.
    pub fn keyframe_params(&self) -> &[f64] {
        &self.keyframe_t
    }

    /// The keyframes' distances to the object.
    pub fn keyframe_distances(&self) -> &[f64] {
        &self.radii
    }

    /// The camera's distance to the object within segment `k` at `tau`,
    /// and its derivative by `tau`.
    fn radius(&self, k: usize, tau: f64) -> (f64, f64) {
        let seg = &self.segments[k];
        if self.distance == Distance::Curve {
            let (p, v) = (seg.position(tau), seg.velocity(tau));
            let r = p.length();
            return (r, p.dot(v) / r);
        }
        let (s, ds) = arc_position(&self.arc[k], tau);
        if self.distance == Distance::Smooth {
            let (l, dl) = self.smooth.eval_with_slope(s);
            let r = l.exp();
            return (r, r * dl * ds);
        }
        let leg = self
            .keyframe_s
            .partition_point(|&x| x <= s)
            .clamp(1, self.radii.len() - 1)
            - 1;
        // The segment's own leg where a radial leg makes two keyframes' s equal.
        let leg = leg.min(self.leg_of(k));
        let (s0, s1) = (self.keyframe_s[leg], self.keyframe_s[leg + 1]);
        let (r0, r1) = (self.radii[leg], self.radii[leg + 1]);
        let u = ((s - s0) / (s1 - s0)).clamp(0.0, 1.0);
        // d u / d tau.
        let du = ds / (s1 - s0);
        let dr = r1 - r0;
        match self.distance {
            Distance::Constant | Distance::Linear => (r0 + dr * u, dr * du),
            Distance::Eased => (r0 + dr * u * u * (3.0 - 2.0 * u), dr * 6.0 * u * (1.0 - u) * du),
            Distance::Curve | Distance::Smooth => unreachable!("handled above"),
        }
    }

    fn local_position(&self, k: usize, tau: f64) -> DVec3 {
        let p = self.segments[k].position(tau);
        match self.distance {
            Distance::Curve => p,
            _ => p.normalize() * self.radius(k, tau).0,
        }
    }

    /// `d position / dτ` within segment `k`.
    fn local_velocity(&self, k: usize, tau: f64) -> DVec3 {
        let seg = &self.segments[k];
        if self.distance == Distance::Curve {
            return seg.velocity(tau);
        }
        let (p, v) = (seg.position(tau), seg.velocity(tau));
        let len = p.length();
        let o = p / len;
        let o_dot = v.reject_from_normalized(o) / len;
        let (r, r_dot) = self.radius(k, tau);
        o * r_dot + o_dot * r
    }

    /// The camera position at `t`.
    pub fn position(&self, t: f64) -> DVec3 {
        let (k, tau) = self.locate(t);
        self.local_position(k, tau)
    }

    /// `d position / dt` (one-sided at a junction: the later segment's).
    pub fn velocity(&self, t: f64) -> DVec3 {
        let (k, tau) = self.locate(t);
        self.local_velocity(k, tau) * self.segments.len() as f64
    }

    /// The RMDF at `t` (before the mode's correction).
    pub fn rmdf_frame(&self, t: f64) -> Frame {
        let (k, tau) = self.locate(t);
        self.segments[k].rmdf(tau)
    }

    /// The roll about the view axis that the mode adds to the RMDF at `t`
    /// (radians; 0 for `zero-spin`, unused by `level`).
    pub fn added_roll(&self, t: f64) -> f64 {
        if self.no_roll { 0.0 } else { self.roll.eval(t) }
    }

    /// The camera's frame at `t` in the path's orientation mode.
    pub fn frame(&self, t: f64) -> Frame {
        let rmdf = self.rmdf_frame(t);
        match self.mode {
            OrientationMode::Level => level_frame(rmdf.e1).expect("checked clear of the poles"),
            _ => rmdf.rolled(self.added_roll(t)),
        }
    }

    /// The camera pose at `t`.
    pub fn pose(&self, t: f64) -> CameraPose {
        let rotation = match self.mode {
            OrientationMode::Level => glam::DQuat::from_mat3(&self.frame(t).to_mat3()),
            // Exact and rational straight from B(t), then the added roll
            // about the frame's own first axis.
            _ => {
                let (k, tau) = self.locate(t);
                let b = self.segments[k].b.eval(tau).to_rotation();
                if self.no_roll {
                    b
                } else {
                    b * glam::DQuat::from_rotation_x(self.roll.eval(t))
                }
            }
        };
        CameraPose::from_frame_rotation(self.position(t), rotation)
    }

    /// The analytic spin `ω₁` of the camera's frame about the view axis,
    /// radians per unit `t`: the added roll's rate for `rmdf` and
    /// `rmdf-closed` (the RMDF's own is zero up to rounding), and
    /// `λ′ sin(elevation)` for `level` (λ the azimuth about +Y).
    pub fn spin(&self, t: f64) -> f64 {
        let (k, tau) = self.locate(t);
        let n = self.segments.len() as f64;
        let rmdf = self.segments[k].rmdf_spin(tau) * n;
        match self.mode {
            OrientationMode::Level => {
                let (p, v) = (self.segments[k].position(tau), self.segments[k].velocity(tau) * n);
                let horizontal = p.x * p.x + p.z * p.z;
                // λ = atan2(x, z): right-handed about +Y.
                let azimuth_rate = (v.x * p.z - v.z * p.x) / horizontal;
                azimuth_rate * p.y / p.length()
            }
            _ if self.no_roll => rmdf,
            _ => rmdf + self.roll.eval_with_slope(t).1,
        }
    }

    /// The analytic spin of the Euler–Rodrigues frame, for comparison.
    pub fn erf_spin(&self, t: f64) -> f64 {
        let (k, tau) = self.locate(t);
        self.segments[k].erf_spin(tau) * self.segments.len() as f64
    }

    /// The closest approach of the camera to the object, `(t, distance)`.
    pub fn closest_approach(&self) -> (f64, f64) {
        let n = self.segments.len() as f64;
        (0..self.segments.len())
            .map(|k| {
                let (tau, d) = match self.distance {
                    Distance::Curve => self.segments[k].closest_approach(),
                    // Monotone between the keyframes' distances.
                    _ => {
                        let (a, b) = (self.radius(k, 0.0).0, self.radius(k, 1.0).0);
                        if a <= b { (0.0, a) } else { (1.0, b) }
                    }
                };
                ((k as f64 + tau) / n, d)
            })
            .fold((0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a })
    }

    /// Whether the path ends where it starts.
    pub fn is_closed(&self) -> bool {
        (self.position(1.0) - self.position(0.0)).length() <= SAME_POSITION_REL_TOL * self.radii[0]
    }

    /// The kink of the direction of motion at each junction of segments,
    /// and for a closed path where its end meets its start (reported at the
    /// last keyframe, t = 1).
    pub fn junctions(&self) -> Vec<Junction> {
        let n = self.segments.len();
        let closing = (self.is_closed() && n > 1).then_some(n);
        (1..n)
            .chain(closing)
            .map(|k| {
                let before = self.local_velocity(k - 1, 1.0);
                let after = self.local_velocity(k % n, 0.0);
                let t = k as f64 / n as f64;
                Junction {
                    keyframe: self.keyframe_t.iter().position(|&x| (x - t).abs() < 0.5 / n as f64),
                    t,
                    kink_deg: kink(before, after).to_degrees(),
                }
            })
            .collect()
    }

    /// The roll of the last frame against the first, radians in `(−π, π]`
    /// (meaningful when the path is closed: both look along the same axis).
    pub fn net_roll(&self) -> f64 {
        self.frame(0.0).roll_to(&self.frame(1.0))
    }

    /// The curve parameter of each frame.
    pub fn frame_params(&self, frames: usize, spacing: Spacing, ease: Ease) -> Vec<f64> {
        self.frame_params_of(frames, 0..frames, spacing, ease)
    }

    /// The curve parameters of the frames in `range` of a sequence of
    /// `frames`: the same values [`Self::frame_params`] gives them, at a cost
    /// that follows the range, not the sequence.
    pub fn frame_params_of(
        &self,
        frames: usize,
        range: std::ops::Range<usize>,
        spacing: Spacing,
        ease: Ease,
    ) -> Vec<f64> {
        let u = |i: usize| {
            if frames > 1 {
                i as f64 / (frames - 1) as f64
            } else {
                0.0
            }
        };
        match spacing {
            Spacing::Uniform => range.map(|i| ease.apply(u(i))).collect(),
            Spacing::ConstantSpeed => {
                // One arc-length table per segment: the speed may jump at
                // junctions, which quadrature across them would not resolve.
                let arcs: Vec<_> = (0..self.segments.len())
                    .map(|k| ArcLength::new(move |tau| self.local_velocity(k, tau).length()))
                    .collect();
                let mut ends = vec![0.0];
                for a in &arcs {
                    ends.push(ends.last().unwrap() + a.total());
                }
                let total = *ends.last().unwrap();
                let n = arcs.len() as f64;
                range
                    .map(|i| match i {
                        0 => 0.0,
                        _ if i + 1 == frames => 1.0,
                        _ => {
                            let s = ease.apply(u(i)) * total;
                            let k = ends.partition_point(|&e| e <= s).clamp(1, arcs.len()) - 1;
                            (k as f64 + arcs[k].inverse(s - ends[k])) / n
                        }
                    })
                    .collect()
            }
        }
    }

    /// The length of the camera's path.
    pub fn length(&self) -> f64 {
        (0..self.segments.len())
            .map(|k| ArcLength::new(move |tau| self.local_velocity(k, tau).length()).total())
            .sum()
    }
}
