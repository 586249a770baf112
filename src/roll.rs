//! Roll stability of a camera sequence: per frame, the spin about the view
//! axis, the horizon tilt and the aim error, with a summary and thresholds.
//! `flyby check-roll` prints it; the poses come from a scene, from a pose
//! file ([`crate::poses::file`]) or, estimated, from the images
//! ([`crate::image_roll`]).
//!
//! Definitions (camera axes: +X right, +Y up, looking along −Z):
//! - **spin** of frame `i`: the twist about the view axis of the rotation
//!   from frame `i − 1` to frame `i` (swing–twist decomposition about the
//!   camera's Z), positive when the camera turns right-handed about +Z, i.e.
//!   the image content turns clockwise;
//! - **tilt**: the camera's roll from a level horizon, `atan2(right·Y, up·Y)`;
//! - **aim error**: the angle between the view direction and the direction
//!   to the object at the origin;
//! - **net roll** (closed paths, where the last frame is at the first one's
//!   position): the twist from the first frame to the last;
//! - **extra spin** of frame `i` (a scene's own path only): the spin beyond
//!   what the path means to turn between frames `i − 1` and `i`, the
//!   [`Promise`] of its orientation mode.
//!
//! Which figure answers which question: "does my horizon stay level?" is
//! the tilt; "does my camera twist about its view axis?" is the spin (and,
//! for a scene, the extra spin over the least its keyframes need); "does my
//! loop close without a jump?" is the net roll.

use crate::path::CameraPose;
use glam::{DQuat, DVec3};
use serde::Serialize;

/// One camera of a sequence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseSample {
    /// The frame number.
    pub frame: usize,
    /// The camera.
    pub pose: CameraPose,
    /// The analytic spin `ω₁` (radians per unit t), where known.
    pub omega1: Option<f64>,
}

/// The roll measures of one frame (degrees).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FrameRoll {
    /// The frame number.
    pub frame: usize,
    /// Twist from the previous frame (0 for the first).
    pub spin_deg: f64,
    /// Half the width of the spin's 95 % interval, where the spin is an
    /// estimate (from images).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spin_uncertainty_deg: Option<f64>,
    /// How an estimated spin was measured ("depth": a rigid camera motion
    /// aligned through the frames' depth; "camera": the geometry of point
    /// tracks, adjusted over the frames beside the pair; "picture": the whole frames'
    /// alignment, where depth or tracks showed no parallax;
    /// "picture-unchecked": the same where parallax could not be ruled out).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spin_method: Option<&'static str>,
    /// Whether the spin may include parallax: such a frame never fails a
    /// threshold, and is inconclusive where its interval reaches past it.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub spin_may_include_parallax: bool,
    /// The analytic `ω₁` where the source has it, radians per unit t.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub omega1: Option<f64>,
    /// Horizon tilt: image right's angle to the horizontal plane (poses, and
    /// frames whose depth shows the ground).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tilt_deg: Option<f64>,
    /// Angle between the view direction and the direction to the object (poses only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aim_error_deg: Option<f64>,
    /// The spin the path means between the previous frame and this one
    /// (a scene's own path only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub intended_spin_deg: Option<f64>,
}

/// What a scene's camera path promises about its turning, by orientation
/// mode; `check-roll` of a scene judges the promise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Promise {
    /// A level horizon in every frame: the tilt is judged, the spin (which
    /// a level camera needs away from the horizon) only reported.
    Level,
    /// No more spin than the keyframes' orientations need, and those met:
    /// the extra spin and the misses at the keyframes are judged.
    LeastSpin,
    /// A level path's frames where their horizon cannot be seen: no more
    /// spin than the path's own poses make, the extra spin judged.
    PathSpin,
}

impl Promise {
    /// How the promise reads in a report.
    pub fn describe(self) -> &'static str {
        match self {
            Promise::Level => "a level horizon in every frame",
            Promise::LeastSpin => "no more spin than the keyframes' orientations need, each met",
            Promise::PathSpin => {
                "no more spin than the path's level poses make (a level horizon is read only from depth)"
            }
        }
    }
}

/// The whole sequence (degrees).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RollSummary {
    /// How many frames.
    pub frames: usize,
    /// The largest spin between consecutive frames.
    pub max_abs_spin_deg: f64,
    /// The mean spin between consecutive frames.
    pub mean_abs_spin_deg: f64,
    /// The sum of the spins: the image's total turn.
    pub total_spin_deg: f64,
    /// Half the width of the total's 95 % interval, where the spins are
    /// estimates (their errors taken as independent).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub total_spin_uncertainty_deg: Option<f64>,
    /// The largest horizon tilt.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_abs_tilt_deg: Option<f64>,
    /// The mean horizon tilt.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_abs_tilt_deg: Option<f64>,
    /// The largest aim error.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_aim_error_deg: Option<f64>,
    /// Whether the last frame's camera is at the first one's position.
    pub closed: bool,
    /// A closed loop's roll from the last frame to the first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub net_roll_deg: Option<f64>,
}

/// Limits a sequence must stay within (degrees); `None` is not checked.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Thresholds {
    /// The most spin between consecutive frames allowed.
    pub max_spin_deg: Option<f64>,
    /// The most spin beyond the path's intended spin allowed per frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_extra_spin_deg: Option<f64>,
    /// The most horizon tilt allowed.
    pub max_tilt_deg: Option<f64>,
    /// The most aim error allowed.
    pub max_aim_deg: Option<f64>,
    /// The most net roll of a closed loop allowed.
    pub max_net_roll_deg: Option<f64>,
}

/// A threshold a sequence exceeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Violation {
    /// Which measure.
    pub measure: &'static str,
    /// Its value.
    pub value_deg: f64,
    /// The limit it broke.
    pub limit_deg: f64,
    /// The frame where it is worst (for per-frame measures).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frame: Option<usize>,
}

/// A frame whose estimate's interval straddles a threshold: neither within
/// it nor beyond it for certain.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Inconclusive {
    /// Which measure.
    pub measure: &'static str,
    /// The frame.
    pub frame: usize,
    /// Its estimate.
    pub value_deg: f64,
    /// Half the width of the estimate's 95 % interval.
    pub uncertainty_deg: f64,
    /// The limit the interval straddles.
    pub limit_deg: f64,
}

/// Positions this close (relative to their distance from the object) make
/// a sequence closed: pose files written with 6–7 significant digits agree
/// to this.
pub const CLOSED_REL_TOL: f64 = 1e-6;

/// The twist about the camera's view axis (its Z) of the rotation from
/// camera `a` to camera `b`, radians in `(−π, π]`.
pub fn twist(a: DQuat, b: DQuat) -> f64 {
    let rel = a.inverse() * b;
    let angle = 2.0 * rel.z.atan2(rel.w);
    wrap(angle)
}

/// The camera's roll from a level horizon, radians: `atan2(right·Y, up·Y)`.
pub fn tilt(orientation: DQuat) -> f64 {
    let (right, up) = (orientation * DVec3::X, orientation * DVec3::Y);
    right.y.atan2(up.y)
}

/// The angle between the camera's view direction and the direction to the
/// origin, radians.
pub fn aim_error(position: DVec3, orientation: DQuat) -> f64 {
    let forward = orientation * DVec3::NEG_Z;
    let to_object = -position;
    forward.cross(to_object).length().atan2(forward.dot(to_object))
}

pub use crate::math::wrap;

/// Per-frame measures from poses.
pub fn from_poses(poses: &[PoseSample]) -> Vec<FrameRoll> {
    poses
        .iter()
        .enumerate()
        .map(|(i, p)| FrameRoll {
            frame: p.frame,
            spin_deg: if i == 0 {
                0.0
            } else {
                twist(poses[i - 1].pose.orientation, p.pose.orientation).to_degrees()
            },
            spin_uncertainty_deg: None,
            spin_method: None,
            spin_may_include_parallax: false,
            omega1: p.omega1,
            tilt_deg: Some(tilt(p.pose.orientation).to_degrees()),
            aim_error_deg: Some(aim_error(p.pose.position, p.pose.orientation).to_degrees()),
            intended_spin_deg: None,
        })
        .collect()
}

/// Whether a pose sequence ends where it starts, and if so its net roll
/// (degrees).
pub fn net_roll(poses: &[PoseSample]) -> Option<f64> {
    let (first, last) = (poses.first()?, poses.last()?);
    let closed = poses.len() > 2
        && (first.pose.position - last.pose.position).length()
            <= CLOSED_REL_TOL * first.pose.position.length().max(f64::MIN_POSITIVE);
    closed.then(|| twist(first.pose.orientation, last.pose.orientation).to_degrees())
}

/// The summary of per-frame measures; `net_roll_deg` from [`net_roll`] (or
/// estimated elsewhere).
pub fn summarize(frames: &[FrameRoll], net_roll_deg: Option<f64>) -> RollSummary {
    let spins: Vec<f64> = frames.iter().skip(1).map(|f| f.spin_deg).collect();
    let tilts: Vec<f64> = frames.iter().filter_map(|f| f.tilt_deg).collect();
    let aims: Vec<f64> = frames.iter().filter_map(|f| f.aim_error_deg).collect();
    let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mean_abs = |v: &[f64]| {
        if v.is_empty() {
            0.0
        } else {
            v.iter().map(|x| x.abs()).sum::<f64>() / v.len() as f64
        }
    };
    RollSummary {
        frames: frames.len(),
        max_abs_spin_deg: max_abs(&spins),
        mean_abs_spin_deg: mean_abs(&spins),
        total_spin_deg: spins.iter().sum(),
        total_spin_uncertainty_deg: frames
            .iter()
            .skip(1)
            .map(|f| f.spin_uncertainty_deg.map(|u| u * u))
            .sum::<Option<f64>>()
            .map(f64::sqrt),
        max_abs_tilt_deg: (!tilts.is_empty()).then(|| max_abs(&tilts)),
        mean_abs_tilt_deg: (!tilts.is_empty()).then(|| mean_abs(&tilts)),
        max_aim_error_deg: (!aims.is_empty()).then(|| max_abs(&aims)),
        closed: net_roll_deg.is_some(),
        net_roll_deg,
    }
}

/// Every threshold the sequence exceeds. An estimated spin exceeds its
/// limit only when its whole 95 % interval does ([`inconclusive`] lists
/// those that straddle it).
pub fn check(frames: &[FrameRoll], summary: &RollSummary, limits: &Thresholds) -> Vec<Violation> {
    let mut out = Vec::new();
    // Each frame's value and the least it can be (its interval's near end).
    let mut per_frame =
        |measure: &'static str, limit: Option<f64>, value: &dyn Fn(&FrameRoll) -> Option<(f64, f64)>| {
            let Some(limit) = limit else { return };
            let worst = frames
                .iter()
                .filter_map(|f| value(f).map(|(v, least)| (f.frame, v.abs(), least)))
                .filter(|&(_, _, least)| least > limit)
                .fold(None, |w: Option<(usize, f64, f64)>, x| match w {
                    Some(w) if w.1 >= x.1 => Some(w),
                    _ => Some(x),
                });
            if let Some((frame, v, _)) = worst {
                out.push(Violation {
                    measure,
                    value_deg: v,
                    limit_deg: limit,
                    frame: Some(frame),
                });
            }
        };
    let exact = |v: Option<f64>| v.map(|v| (v, v.abs()));
    per_frame("spin", limits.max_spin_deg, &|f| {
        (!f.spin_may_include_parallax).then(|| (f.spin_deg, f.spin_deg.abs() - f.spin_uncertainty_deg.unwrap_or(0.0)))
    });
    per_frame("extra spin", limits.max_extra_spin_deg, &|f| {
        let extra = extra_spin_deg(f)?;
        (!f.spin_may_include_parallax).then(|| (extra, extra.abs() - f.spin_uncertainty_deg.unwrap_or(0.0)))
    });
    per_frame("tilt", limits.max_tilt_deg, &|f| exact(f.tilt_deg));
    per_frame("aim error", limits.max_aim_deg, &|f| exact(f.aim_error_deg));
    if let (Some(limit), Some(net)) = (limits.max_net_roll_deg, summary.net_roll_deg)
        && net.abs() > limit
    {
        out.push(Violation {
            measure: "net roll",
            value_deg: net.abs(),
            limit_deg: limit,
            frame: None,
        });
    }
    out
}

/// A frame's spin beyond what its path means to turn (degrees), where the
/// path's intent is known.
fn extra_spin_deg(f: &FrameRoll) -> Option<f64> {
    f.intended_spin_deg
        .map(|i| wrap((f.spin_deg - i).to_radians()).to_degrees())
}

/// The frames whose estimated spin's 95 % interval straddles `--max-spin`,
/// or whose spin beyond the path's intent straddles `--max-extra-spin`
/// (the estimate is within the limit but its interval reaches past it),
/// and those beyond it whose spin may include parallax.
pub fn inconclusive(frames: &[FrameRoll], limits: &Thresholds) -> Vec<Inconclusive> {
    type Value = fn(&FrameRoll) -> Option<f64>;
    let measures: [(&'static str, Option<f64>, Value); 2] = [
        ("spin", limits.max_spin_deg, |f| Some(f.spin_deg)),
        ("extra spin", limits.max_extra_spin_deg, extra_spin_deg),
    ];
    measures
        .into_iter()
        .filter_map(|(measure, limit, value)| limit.map(|limit| (measure, limit, value)))
        .flat_map(|(measure, limit, value)| {
            frames.iter().filter_map(move |f| {
                let u = f.spin_uncertainty_deg?;
                let v = value(f)?;
                let straddles = v.abs() - u <= limit || f.spin_may_include_parallax;
                (straddles && v.abs() + u > limit).then_some(Inconclusive {
                    measure,
                    frame: f.frame,
                    value_deg: v,
                    uncertainty_deg: u,
                    limit_deg: limit,
                })
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Spin beyond the path's intent is judged by its whole interval, as
    /// the spin is: beyond it only when the interval is; straddling it, an
    /// inconclusive frame; a spin that may hold parallax decides nothing.
    #[test]
    fn extra_spin_respects_the_interval_and_parallax() {
        let frame = |frame, spin_deg, u, parallax| FrameRoll {
            frame,
            spin_deg,
            spin_uncertainty_deg: Some(u),
            spin_method: Some("camera"),
            spin_may_include_parallax: parallax,
            omega1: None,
            intended_spin_deg: Some(0.4),
            tilt_deg: None,
            aim_error_deg: None,
        };
        let limits = Thresholds {
            max_spin_deg: None,
            max_extra_spin_deg: Some(0.1),
            max_tilt_deg: None,
            max_aim_deg: None,
            max_net_roll_deg: None,
        };
        let frames = [
            frame(1, 0.45, 0.02, false),
            frame(2, 0.48, 0.05, false),
            frame(3, 0.65, 0.1, false),
            frame(4, 0.9, 0.1, true),
        ];
        let summary = summarize(&frames, None);
        let v = check(&frames, &summary, &limits);
        assert_eq!(v.len(), 1, "{v:?}");
        assert_eq!((v[0].measure, v[0].frame), ("extra spin", Some(3)));
        assert!((v[0].value_deg - 0.25).abs() < 1e-12);
        let open: Vec<(usize, &str)> = inconclusive(&frames, &limits)
            .iter()
            .map(|i| (i.frame, i.measure))
            .collect();
        assert_eq!(open, [(2, "extra spin"), (4, "extra spin")]);
    }

    #[test]
    fn twist_of_a_roll_is_the_roll_and_ignores_swing() {
        let a = DQuat::from_rotation_y(0.3);
        let b = a * DQuat::from_rotation_z(0.2);
        assert!((twist(a, b) - 0.2).abs() < 1e-15);
        // A pure swing (turning the view axis) has no twist.
        let c = a * DQuat::from_rotation_x(0.1);
        assert!(twist(a, c).abs() < 1e-15);
    }

    #[test]
    fn tilt_and_aim_of_a_look_at_camera() {
        let position = DVec3::new(0.0, 0.0, 5.0);
        let level = DQuat::IDENTITY; // looks along −Z, at the origin
        assert_eq!(tilt(level), 0.0);
        assert_eq!(aim_error(position, level), 0.0);
        let rolled = DQuat::from_rotation_z(0.25);
        assert!((tilt(rolled) - 0.25).abs() < 1e-15);
        let off = DQuat::from_rotation_y(0.01);
        assert!((aim_error(position, off) - 0.01).abs() < 1e-15);
    }
}
