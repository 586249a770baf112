//! Why a path cannot be made, as data: which keyframe, which quantity, which
//! value. The messages speak of keyframes and the path; a caller that read
//! the keyframes from a file (the scene) names its own keys instead.

use super::MIN_CLEARANCE_FRACTION;
use super::interpolate::Branch;
use thiserror::Error;

/// An input of a path that must be a finite number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Keyframe `k`'s position.
    Position(usize),
    /// Keyframe `k`'s roll.
    Roll(usize),
    /// The shape angle of a two-keyframe path.
    Shape,
    /// The angle `φᵢ` of a [`RawPair`](super::RawPair).
    Phi(usize),
}

impl std::fmt::Display for Quantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Quantity::Position(k) => write!(f, "keyframe {k}'s position"),
            Quantity::Roll(k) => write!(f, "keyframe {k}'s roll"),
            Quantity::Shape => write!(f, "the shape angle"),
            Quantity::Phi(i) => write!(f, "the angle φ{i}"),
        }
    }
}

/// Why a path cannot be made. Keyframes are counted from 0; `t` is the
/// path's parameter.
#[derive(Clone, Debug, PartialEq, Error)]
#[non_exhaustive]
pub enum PathError {
    /// A keyframe at the origin, where the view direction is undefined.
    #[error("keyframe {keyframe} is at the object (the origin): a camera there has no view direction")]
    AtObject {
        /// The keyframe.
        keyframe: usize,
    },
    /// A level keyframe straight above or below the object.
    #[error("keyframe {keyframe} is straight above or below the object, where a level horizon is undefined")]
    LevelUndefined {
        /// The keyframe.
        keyframe: usize,
    },
    /// The branch asked for does not exist between two keyframes.
    #[error(
        "the {} branch: {found} path(s) meet the orientations of keyframes {keyframe} and {}{}",
        branch.name(),
        keyframe + 1,
        if *.found == 0 { " (an end is free, so there is no alternate branch)" } else { "" }
    )]
    NoBranch {
        /// The segment's first keyframe.
        keyframe: usize,
        /// The branch asked for.
        branch: Branch,
        /// How many branches there are.
        found: usize,
    },
    /// The path comes closer to the object than [`MIN_CLEARANCE_FRACTION`]
    /// of the nearer keyframe's distance.
    #[error(
        "the path passes {distance:.6} from the object at t = {t:.6} (between keyframes {keyframe} and {}), \
         closer than {:.0}% of the nearer keyframe's distance {reference:.6}",
        keyframe + 1,
        MIN_CLEARANCE_FRACTION * 100.0
    )]
    TooClose {
        /// The segment's first keyframe.
        keyframe: usize,
        /// Where, on the path.
        t: f64,
        /// How far from the object.
        distance: f64,
        /// The nearer keyframe's distance.
        reference: f64,
    },
    /// A constant distance between keyframes at different distances.
    #[error(
        "a constant distance needs the keyframes at one distance from the object, \
         but keyframe {keyframe} is at {r0} and keyframe {} at {r1}",
        keyframe + 1
    )]
    DistanceMismatch {
        /// The first of the two keyframes.
        keyframe: usize,
        /// Its distance.
        r0: f64,
        /// The next one's.
        r1: f64,
    },
    /// An input that is infinite or NaN.
    #[error("{quantity} is not a finite number")]
    NonFinite {
        /// Which input.
        quantity: Quantity,
    },
    /// Two consecutive keyframes at one position.
    #[error("keyframe {keyframe} is at the same position as keyframe {}: a segment needs two different places", keyframe + 1)]
    Repeated {
        /// The first of the two.
        keyframe: usize,
    },
    /// A level path through the vertical axis.
    #[error("a level path passes straight above or below the object at t = {t:.6}, where a level horizon is undefined")]
    LevelPole {
        /// Where, on the path.
        t: f64,
    },
    /// A closed orientation on a path that does not close.
    #[error("a closed orientation needs a closed path, but the path ends {gap:.6} away from its start")]
    NotClosed {
        /// The distance between the path's ends.
        gap: f64,
    },
}

impl PathError {
    /// A segment's error with its own parameter turned into the path's
    /// (segment `k` of `n`).
    pub(super) fn at_path_parameter(self, k: usize, n: f64) -> PathError {
        match self {
            PathError::TooClose {
                keyframe,
                t,
                distance,
                reference,
            } => PathError::TooClose {
                keyframe,
                t: (k as f64 + t) / n,
                distance,
                reference,
            },
            e => e,
        }
    }
}
