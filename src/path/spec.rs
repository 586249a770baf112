//! What a path is made from: the keyframes (as the thesis gives a segment,
//! as a pair, or as a chain), the distance profile and the orientation mode.

use super::{Keyframe, KeyframePair};
use glam::DVec3;

/// Two keyframes of a single segment given as the thesis does ([§5](crate::math)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawPair {
    /// The first keyframe's position.
    pub start: DVec3,
    /// The second keyframe's position.
    pub end: DVec3,
    /// `[φ₀, φ₁, φ₂]` in radians.
    pub phi: [f64; 3],
}

/// How a path is specified.
#[derive(Clone, Debug, PartialEq)]
pub enum PathSpec {
    /// One segment with the thesis' three angles.
    Raw(RawPair),
    /// Two keyframes, with the shape and branch choices of a single segment.
    Keyframes(KeyframePair),
    /// Three or more keyframes: a chain of segments (see [`path`](crate::path)).
    Chain(Vec<Keyframe>),
}

/// How the camera is turned about its view axis along the path. Every mode
/// aims exactly at the object.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum OrientationMode {
    /// The rotation-minimizing directed frame with the least spin that meets
    /// the keyframes' orientations: where no keyframe prescribes one the
    /// frame is the exact RMDF (no spin at all; the horizon may tilt by the
    /// path's geometry, [§7](crate::math)); between keyframes that do, the
    /// roll they need is spread over the legs as a monotone cubic in `t`.
    #[default]
    Rmdf,
    /// World-up look-at: the horizon stays level, and the image spins about
    /// its centre as the view direction requires (`ω₁ = λ′ sin(elevation)`).
    Level,
    /// For closed loops: [`Rmdf`](Self::Rmdf) with the last frame made equal
    /// to the first, so that a looping video has no seam.
    RmdfClosed,
    /// No spin at all, and every keyframe's orientation met exactly: the
    /// segments' angles are solved for it ([§6](crate::math)), so the path
    /// bends (and may dip below or loop round the object) to carry the
    /// frame from one prescribed orientation to the next.
    ZeroSpin,
}

impl OrientationMode {
    /// Its name, as `serde` spells it.
    pub fn name(self) -> &'static str {
        match self {
            OrientationMode::Rmdf => "rmdf",
            OrientationMode::Level => "level",
            OrientationMode::RmdfClosed => "rmdf-closed",
            OrientationMode::ZeroSpin => "zero-spin",
        }
    }
}

/// Positions this close (relative to their distance) count as the same:
/// a closed loop's last keyframe repeats its first.
pub const SAME_POSITION_REL_TOL: f64 = 1e-9;

/// How the camera's distance to the object varies along the path. Every
/// profile keeps the direction `o(t) = p(t)/|p(t)|` and hence the same RMDF
/// ([§6](crate::math)).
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
    /// Linear from one keyframe's distance to the next's: over the angle
    /// the view turns on a planned path, in `t` on a `zero-spin` one.
    Linear,
    /// Smoothstep `3u² − 2u³` from one keyframe's distance to the next's,
    /// `u` as for [`Linear`](Self::Linear).
    Eased,
    /// A monotone cubic in `ln r` through every keyframe's distance
    /// ([`Pchip`](crate::math::Pchip)): continuous radial speed through the
    /// keyframes, and never nearer or farther than the leg's two keyframes.
    Smooth,
}

/// Relative tolerance for "the keyframes are at the same distance" with
/// [`Distance::Constant`]: coordinates typed with six or seven significant
/// digits agree to this.
pub const SAME_DISTANCE_REL_TOL: f64 = 1e-6;
