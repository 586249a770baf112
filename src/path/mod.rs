//! Camera paths: P-curve segments through the keyframes with their RMDF, the
//! distance profile, the orientation mode and the frame timing, evaluated to
//! exact per-frame poses.

mod chain;
mod error;
mod interpolate;
mod orbit;
mod pose;
mod segment;
mod spec;
mod timing;

pub use chain::{KINK_WEIGHT, Keyframe, Motion, kink};
pub use error::{PathError, Quantity};
pub use interpolate::{Branch, KeyframePair, Orientation, Solution, interpolate, level_frame, level_roll};
pub use orbit::{Orbit, OrbitDeviation};
pub use pose::CameraPose;
pub use segment::{Segment, SegmentError};
pub use spec::{Distance, OrientationMode, PathSpec, RawPair, SAME_DISTANCE_REL_TOL, SAME_POSITION_REL_TOL};
pub use timing::{ArcLength, Ease, Spacing};

use crate::math::{Domain, Frame, scan_golden_min};
use glam::DVec3;

/// The path may not come closer to the object than this fraction of the
/// nearer keyframe's distance. Nearer than that the view direction swings
/// through most of a half turn within a few percent of the path (a whip pan),
/// and at zero the frame is undefined; a fly-by never wants it.
pub const MIN_CLEARANCE_FRACTION: f64 = 0.05;

/// A junction of two segments: where keyframe `keyframe` joins them.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Junction {
    /// The keyframe.
    pub keyframe: usize,
    /// The path parameter of the junction.
    pub t: f64,
    /// The angle between the directions of motion arriving and leaving, degrees.
    pub kink_deg: f64,
}

/// A camera path: where the camera is at each `t ∈ [0, 1]` and how it is
/// turned. Segment `k` of `n` covers `t ∈ [k/n, (k+1)/n]`; within each the
/// orientation is exact (the rational RMDF, then the mode's correction).
#[derive(Clone, Debug)]
pub struct CameraPath {
    /// One segment per pair of consecutive keyframes.
    pub segments: Vec<Segment>,
    /// The distance profile.
    pub distance: Distance,
    /// How the camera is turned about the view axis.
    pub mode: OrientationMode,
    /// The number of branches that met both end orientations of a
    /// two-keyframe path (0 when not solved for orientations).
    pub branches: usize,
    /// The keyframes' distances to the object.
    radii: Vec<f64>,
    /// `rmdf-closed`: the roll about the view axis added per unit `t`.
    closing_spin: f64,
}

impl CameraPath {
    /// Solve the path in [`OrientationMode::Rmdf`] and check its clearance
    /// ([`MIN_CLEARANCE_FRACTION`]).
    pub fn new(spec: &PathSpec, distance: Distance) -> Result<CameraPath, PathError> {
        CameraPath::with_mode(spec, distance, OrientationMode::Rmdf)
    }

    /// Solve the path with the given orientation mode.
    pub fn with_mode(spec: &PathSpec, distance: Distance, mode: OrientationMode) -> Result<CameraPath, PathError> {
        let positions: Vec<DVec3> = match spec {
            PathSpec::Raw(r) => vec![r.start, r.end],
            PathSpec::Keyframes(k) => vec![k.start, k.end],
            PathSpec::Chain(keys) => keys.iter().map(|k| k.position).collect(),
        };
        for (k, p) in positions.iter().enumerate() {
            if !p.is_finite() {
                return Err(PathError::NonFinite {
                    quantity: Quantity::Position(k),
                });
            }
        }
        let radii: Vec<f64> = positions.iter().map(|p| p.length()).collect();
        for (k, w) in positions.windows(2).enumerate() {
            if (w[0] - w[1]).length() <= SAME_POSITION_REL_TOL * w[0].length() {
                return Err(PathError::Repeated { keyframe: k });
            }
            if distance == Distance::Constant
                && (radii[k] - radii[k + 1]).abs() > SAME_DISTANCE_REL_TOL * radii[k].max(radii[k + 1])
            {
                return Err(PathError::DistanceMismatch {
                    keyframe: k,
                    r0: radii[k],
                    r1: radii[k + 1],
                });
            }
        }
        let motion = match distance {
            Distance::Curve => Motion::Velocity,
            _ => Motion::Tangential,
        };
        let (segments, branches) = match spec {
            PathSpec::Raw(r) => {
                if let Some(i) = r.phi.iter().position(|x| !x.is_finite()) {
                    return Err(PathError::NonFinite {
                        quantity: Quantity::Phi(i),
                    });
                }
                let seg = Segment::new(r.start, r.end, r.phi).map_err(|e| match e {
                    SegmentError::BadEnd(k) => PathError::AtObject { keyframe: k },
                    SegmentError::BadAngle => unreachable!("angles were checked above"),
                })?;
                (vec![seg], 0)
            }
            PathSpec::Keyframes(k) => {
                check_rolls(&[k.start_orientation, k.end_orientation])?;
                if let Some(s) = k.shape
                    && !s.is_finite()
                {
                    return Err(PathError::NonFinite {
                        quantity: Quantity::Shape,
                    });
                }
                let sol = interpolate(k, 0)?;
                (vec![sol.segment], sol.branches)
            }
            PathSpec::Chain(keys) => (chain::solve_chain(keys, motion, &radii)?, 0),
        };
        let n = segments.len() as f64;
        for (k, seg) in segments.iter().enumerate() {
            check_clearance(seg, k, &radii).map_err(|e| e.at_path_parameter(k, n))?;
        }
        let mut path = CameraPath {
            segments,
            distance,
            mode,
            branches,
            radii,
            closing_spin: 0.0,
        };
        match mode {
            OrientationMode::Rmdf => {}
            OrientationMode::RmdfClosed => {
                let gap = (path.position(1.0) - path.position(0.0)).length();
                if gap > SAME_POSITION_REL_TOL * path.radii[0] {
                    return Err(PathError::NotClosed { gap });
                }
                path.closing_spin = path.rmdf_frame(1.0).roll_to(&path.rmdf_frame(0.0));
            }
            OrientationMode::Level => {
                // |e₁ × Y| is smooth; its minimum on the path must stay clear of 0.
                for k in 0..path.segments.len() {
                    let n = path.segments.len() as f64;
                    let (tau, s) = scan_golden_min(
                        |tau| path.segments[k].position(tau).normalize().cross(DVec3::Y).length(),
                        0.0,
                        1.0,
                        segment::SEGMENT_SCAN_SAMPLES,
                        segment::SEGMENT_PARAMETER_TOL,
                        Domain::Interval,
                    );
                    if s < LEVEL_POLE_MARGIN_SIN {
                        return Err(PathError::LevelPole {
                            t: (k as f64 + tau) / n,
                        });
                    }
                }
            }
        }
        Ok(path)
    }

    /// The segment and its own parameter at path parameter `t`.
    pub fn locate(&self, t: f64) -> (usize, f64) {
        let n = self.segments.len();
        let x = t.clamp(0.0, 1.0) * n as f64;
        let k = (x.floor() as usize).min(n - 1);
        (k, x - k as f64)
    }

    /// The camera's distance to the object within segment `k` at `tau`,
    /// and its derivative by `tau`.
    fn radius(&self, k: usize, tau: f64) -> (f64, f64) {
        let (r0, r1) = (self.radii[k], self.radii[k + 1]);
        let dr = r1 - r0;
        let seg = &self.segments[k];
        match self.distance {
            Distance::Curve => {
                let (p, v) = (seg.position(tau), seg.velocity(tau));
                let r = p.length();
                (r, p.dot(v) / r)
            }
            Distance::Constant | Distance::Linear => (r0 + dr * tau, dr),
            Distance::Eased => (r0 + dr * tau * tau * (3.0 - 2.0 * tau), dr * 6.0 * tau * (1.0 - tau)),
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

    /// The camera's frame at `t` in the path's orientation mode.
    pub fn frame(&self, t: f64) -> Frame {
        let rmdf = self.rmdf_frame(t);
        match self.mode {
            OrientationMode::Rmdf => rmdf,
            OrientationMode::RmdfClosed => rmdf.rolled(self.closing_spin * t),
            OrientationMode::Level => level_frame(rmdf.e1).expect("checked clear of the poles"),
        }
    }

    /// The camera pose at `t`.
    pub fn pose(&self, t: f64) -> CameraPose {
        let rotation = match self.mode {
            // Exact and rational: straight from B(t).
            OrientationMode::Rmdf => {
                let (k, tau) = self.locate(t);
                self.segments[k].b.eval(tau).to_rotation()
            }
            _ => glam::DQuat::from_mat3(&self.frame(t).to_mat3()),
        };
        CameraPose::from_frame_rotation(self.position(t), rotation)
    }

    /// The analytic spin `ω₁` of the camera's frame about the view axis,
    /// radians per unit `t`: zero up to rounding for the RMDF, the constant
    /// closing spin for `rmdf-closed`, and `λ′ sin(elevation)` for `level`
    /// (λ the azimuth about +Y).
    pub fn spin(&self, t: f64) -> f64 {
        let (k, tau) = self.locate(t);
        let n = self.segments.len() as f64;
        let rmdf = self.segments[k].rmdf_spin(tau) * n;
        match self.mode {
            OrientationMode::Rmdf => rmdf,
            OrientationMode::RmdfClosed => rmdf + self.closing_spin,
            OrientationMode::Level => {
                let (p, v) = (self.segments[k].position(tau), self.segments[k].velocity(tau) * n);
                let horizontal = p.x * p.x + p.z * p.z;
                // λ = atan2(x, z): right-handed about +Y.
                let azimuth_rate = (v.x * p.z - v.z * p.x) / horizontal;
                azimuth_rate * p.y / p.length()
            }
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
                    _ if self.radii[k] <= self.radii[k + 1] => (0.0, self.radii[k]),
                    _ => (1.0, self.radii[k + 1]),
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
                Junction {
                    keyframe: k,
                    t: k as f64 / n as f64,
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

/// A `level` path is refused when its view axis comes within this `sin` of
/// world Y (0.2 millidegrees): there the level frame, though still defined
/// (down to [`interpolate::LEVEL_UNDEFINED_SIN`]), turns about the view axis
/// at a rate of order 1/sin, so the image would spin by huge angles.
const LEVEL_POLE_MARGIN_SIN: f64 = 1e-6;

pub(super) fn check_rolls(orientations: &[Orientation]) -> Result<(), PathError> {
    for (i, o) in orientations.iter().enumerate() {
        if let Orientation::Roll(r) = o
            && !r.is_finite()
        {
            return Err(PathError::NonFinite {
                quantity: Quantity::Roll(i),
            });
        }
    }
    Ok(())
}

pub(super) fn check_clearance(seg: &Segment, k: usize, radii: &[f64]) -> Result<(), PathError> {
    let (t, d) = seg.closest_approach();
    let reference = radii[k].min(radii[k + 1]);
    if d < MIN_CLEARANCE_FRACTION * reference {
        return Err(PathError::TooClose {
            keyframe: k,
            t,
            distance: d,
            reference,
        });
    }
    Ok(())
}
