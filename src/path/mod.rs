//! Camera paths: a P-curve segment with its RMDF, the distance profile and
//! the frame timing, evaluated to exact per-frame poses.

mod interpolate;
mod pose;
mod segment;
mod timing;

pub use interpolate::{Branch, KeyframePair, Orientation, Solution, interpolate, level_frame, level_roll};
pub use pose::CameraPose;
pub use segment::{Segment, SegmentError};
pub use timing::{ArcLength, Ease, Spacing};

use glam::DVec3;
use thiserror::Error;

/// The path may not come closer to the object than this fraction of the
/// nearer keyframe's distance. Nearer than that the view direction swings
/// through most of a half turn within a few percent of the path (a whip pan),
/// and at zero the frame is undefined; a fly-by never wants it.
pub const MIN_CLEARANCE_FRACTION: f64 = 0.05;

/// Two keyframes of a single segment given as the thesis does (MATH §5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawPair {
    pub start: DVec3,
    pub end: DVec3,
    /// `[φ₀, φ₁, φ₂]` in radians.
    pub phi: [f64; 3],
}

/// How a path is specified.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PathSpec {
    Raw(RawPair),
    Keyframes(KeyframePair),
}

/// How the camera's distance to the object varies along the path. Every
/// profile keeps the direction `o(t) = p(t)/|p(t)|` and hence the same RMDF
/// (MATH §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Distance {
    /// `|p(t)|`: the P-curve itself.
    #[default]
    Curve,
    /// The keyframes' common distance (they must agree to
    /// [`SAME_DISTANCE_REL_TOL`]; what difference there is, is spread
    /// linearly so that both keyframes are met exactly).
    Constant,
    /// Linear in `t` from `|P₀|` to `|P₁|`.
    Linear,
    /// Smoothstep `3t² − 2t³` in `t` from `|P₀|` to `|P₁|`.
    Eased,
}

/// Relative tolerance for "the keyframes are at the same distance" with
/// [`Distance::Constant`]: coordinates typed with six or seven significant
/// digits agree to this.
pub const SAME_DISTANCE_REL_TOL: f64 = 1e-6;

/// Why a path cannot be made. Messages name the scene field.
#[derive(Clone, Debug, PartialEq, Error)]
#[non_exhaustive]
pub enum PathError {
    #[error("camera.keyframe[{keyframe}].position is at the object (the origin): a camera there has no view direction")]
    AtObject { keyframe: usize },
    #[error(
        "camera.keyframe[{keyframe}] is straight above or below the object, where a level horizon is undefined: \
         set orientation = \"free\" for it, or move it off the vertical axis"
    )]
    LevelUndefined { keyframe: usize },
    #[error(
        "camera.branch = \"{}\": {found} path(s) meet the orientations of camera.keyframe[{keyframe}] and \
         camera.keyframe[{}]{}",
        branch_name(*.branch),
        keyframe + 1,
        if *.found == 0 { " (an end is free, so there is no alternate branch)" } else { "" }
    )]
    NoBranch {
        keyframe: usize,
        branch: Branch,
        found: usize,
    },
    #[error(
        "the camera path passes {distance:.6} from the object at t = {t:.6} (between camera.keyframe[{keyframe}] \
         and camera.keyframe[{}]), closer than {:.0}% of the nearer keyframe's distance {reference:.6}; \
         change camera.shape_deg, camera.branch or the keyframes",
        keyframe + 1,
        MIN_CLEARANCE_FRACTION * 100.0
    )]
    TooClose {
        keyframe: usize,
        t: f64,
        distance: f64,
        reference: f64,
    },
    #[error(
        "camera.distance = \"constant\" needs the keyframes at one distance from the object, \
         but camera.keyframe[0] is at {r0} and camera.keyframe[1] at {r1}"
    )]
    DistanceMismatch { r0: f64, r1: f64 },
    #[error("{field} is not a finite number")]
    NonFinite { field: String },
}

fn branch_name(b: Branch) -> &'static str {
    match b {
        Branch::Preferred => "preferred",
        Branch::Alternate => "alternate",
    }
}

/// A camera path: where the camera is at each `t ∈ [0, 1]` and how it is
/// turned. The orientation is the RMDF of the segment, exact and rational.
#[derive(Clone, Debug)]
pub struct CameraPath {
    pub segment: Segment,
    pub distance: Distance,
    /// The number of branches that met both end orientations (0 when not
    /// solved for orientations).
    pub branches: usize,
    r0: f64,
    r1: f64,
}

impl CameraPath {
    /// Solve the path and check its clearance ([`MIN_CLEARANCE_FRACTION`]).
    pub fn new(spec: &PathSpec, distance: Distance) -> Result<CameraPath, PathError> {
        let (start, end) = match spec {
            PathSpec::Raw(r) => (r.start, r.end),
            PathSpec::Keyframes(k) => (k.start, k.end),
        };
        for (k, p) in [start, end].iter().enumerate() {
            if !p.is_finite() {
                return Err(PathError::NonFinite {
                    field: format!("camera.keyframe[{k}].position"),
                });
            }
        }
        let (segment, branches) = match spec {
            PathSpec::Raw(r) => {
                if let Some(i) = r.phi.iter().position(|x| !x.is_finite()) {
                    return Err(PathError::NonFinite {
                        field: format!("camera.phi_deg[{i}]"),
                    });
                }
                let seg = Segment::new(r.start, r.end, r.phi).map_err(|e| match e {
                    SegmentError::BadEnd(k) => PathError::AtObject { keyframe: k },
                    SegmentError::BadAngle => unreachable!("angles were checked above"),
                })?;
                (seg, 0)
            }
            PathSpec::Keyframes(k) => {
                for (i, o) in [k.start_orientation, k.end_orientation].into_iter().enumerate() {
                    if let Orientation::Roll(r) = o
                        && !r.is_finite()
                    {
                        return Err(PathError::NonFinite {
                            field: format!("camera.keyframe[{i}].roll_deg"),
                        });
                    }
                }
                if let Some(s) = k.shape
                    && !s.is_finite()
                {
                    return Err(PathError::NonFinite {
                        field: "camera.shape_deg".into(),
                    });
                }
                let sol = interpolate(k, 0)?;
                (sol.segment, sol.branches)
            }
        };
        let (r0, r1) = (start.length(), end.length());
        if distance == Distance::Constant && (r0 - r1).abs() > SAME_DISTANCE_REL_TOL * r0.max(r1) {
            return Err(PathError::DistanceMismatch { r0, r1 });
        }
        let (t, d) = segment.closest_approach();
        let reference = r0.min(r1);
        if d < MIN_CLEARANCE_FRACTION * reference {
            return Err(PathError::TooClose {
                keyframe: 0,
                t,
                distance: d,
                reference,
            });
        }
        Ok(CameraPath {
            segment,
            distance,
            branches,
            r0,
            r1,
        })
    }

    /// The camera's distance to the object at `t`, and its derivative.
    fn radius(&self, t: f64) -> (f64, f64) {
        let dr = self.r1 - self.r0;
        match self.distance {
            Distance::Curve => {
                let (p, v) = (self.segment.position(t), self.segment.velocity(t));
                let r = p.length();
                (r, p.dot(v) / r)
            }
            Distance::Constant | Distance::Linear => (self.r0 + dr * t, dr),
            Distance::Eased => (self.r0 + dr * t * t * (3.0 - 2.0 * t), dr * 6.0 * t * (1.0 - t)),
        }
    }

    /// The camera position at `t`.
    pub fn position(&self, t: f64) -> DVec3 {
        match self.distance {
            Distance::Curve => self.segment.position(t),
            _ => self.segment.position(t).normalize() * self.radius(t).0,
        }
    }

    /// `d position / dt`.
    pub fn velocity(&self, t: f64) -> DVec3 {
        if self.distance == Distance::Curve {
            return self.segment.velocity(t);
        }
        let (p, v) = (self.segment.position(t), self.segment.velocity(t));
        let len = p.length();
        let o = p / len;
        let o_dot = v.reject_from_normalized(o) / len;
        let (r, r_dot) = self.radius(t);
        o * r_dot + o_dot * r
    }

    /// The camera pose at `t`: position and the RMDF orientation.
    pub fn pose(&self, t: f64) -> CameraPose {
        CameraPose::from_frame_rotation(self.position(t), self.segment.b.eval(t).to_rotation())
    }

    /// The closest approach of the camera to the object, `(t, distance)`.
    pub fn closest_approach(&self) -> (f64, f64) {
        match self.distance {
            Distance::Curve => self.segment.closest_approach(),
            // Monotone between the keyframes' distances.
            Distance::Constant | Distance::Linear | Distance::Eased => {
                if self.r0 <= self.r1 {
                    (0.0, self.r0)
                } else {
                    (1.0, self.r1)
                }
            }
        }
    }

    /// The curve parameter of each frame.
    pub fn frame_params(&self, frames: usize, spacing: Spacing, ease: Ease) -> Vec<f64> {
        let u = |i: usize| {
            if frames > 1 {
                i as f64 / (frames - 1) as f64
            } else {
                0.0
            }
        };
        match spacing {
            Spacing::Uniform => (0..frames).map(|i| ease.apply(u(i))).collect(),
            Spacing::ConstantSpeed => {
                let arc = ArcLength::new(|t| self.velocity(t).length());
                let total = arc.total();
                (0..frames)
                    .map(|i| match i {
                        0 => 0.0,
                        _ if i + 1 == frames => 1.0,
                        _ => arc.inverse(ease.apply(u(i)) * total),
                    })
                    .collect()
            }
        }
    }
}
