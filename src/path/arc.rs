//! The path position `s` that distance profiles follow: per segment a
//! cubic Hermite `s(τ)` through the segment's ends with their rates.

use super::{ArcLength, Segment};

/// The path position `s` that the distance profiles follow, per segment:
/// for a planned path the angle the view direction has turned (its length
/// on the unit sphere), so that a profile's `dr/ds` is the same on both
/// sides of a junction and the camera's direction of motion has no kink
/// there; within a segment, the cubic Hermite through the segment's ends
/// with the exact end rates `ṡ = |o′(τ)|` (end rates beyond three times the
/// mean are clamped to it, which keeps the cubic increasing, and leaves a
/// small kink at that junction). A leg along
/// the view axis (a push-in) advances by its change of `ln r` instead, at a
/// constant rate. An unplanned path (`zero-spin`, the thesis' raw segment)
/// uses `s = k + τ`: linear in `t`, as its profiles always were.
pub type ArcTable = Vec<[f64; 4]>;

/// Turns below this (radians) make a segment radial.
const RADIAL_TURN: f64 = 1e-9;

pub(super) fn arc_table(segments: &[Segment], keyframe_t: &[f64], radii: &[f64], planned: bool) -> ArcTable {
    let n = segments.len();
    if !planned {
        return (0..n).map(|k| [k as f64, k as f64 + 1.0, 1.0, 1.0]).collect();
    }
    let mut out = Vec::with_capacity(n);
    let mut s = 0.0;
    for (j, seg) in segments.iter().enumerate() {
        let t = (j as f64 + 0.5) / n as f64;
        let leg = keyframe_t.partition_point(|&x| x <= t).clamp(1, radii.len() - 1) - 1;
        let turn = ArcLength::new(|tau| seg.view_turn_rate(tau)).total();
        let (ds, d0, d1) = if turn > RADIAL_TURN {
            let clamp = |d: f64| d.min(3.0 * turn);
            (turn, clamp(seg.view_turn_rate(0.0)), clamp(seg.view_turn_rate(1.0)))
        } else {
            let pieces = ((keyframe_t[leg + 1] - keyframe_t[leg]) * n as f64).round().max(1.0);
            let ds = ((radii[leg + 1] / radii[leg]).ln().abs() / pieces).max(RADIAL_TURN);
            (ds, ds, ds)
        };
        out.push([s, s + ds, d0, d1]);
        s += ds;
    }
    out
}

/// `(s, ds/dτ)` within a segment of an [`ArcTable`].
pub(super) fn arc_position(a: &[f64; 4], tau: f64) -> (f64, f64) {
    let [s0, s1, d0, d1] = *a;
    let (u, u2) = (tau, tau * tau);
    let u3 = u2 * u;
    let s = (2.0 * u3 - 3.0 * u2 + 1.0) * s0 + (u3 - 2.0 * u2 + u) * d0 + (-2.0 * u3 + 3.0 * u2) * s1 + (u3 - u2) * d1;
    let ds = (6.0 * u2 - 6.0 * u) * s0
        + (3.0 * u2 - 4.0 * u + 1.0) * d0
        + (-6.0 * u2 + 6.0 * u) * s1
        + (3.0 * u2 - 2.0 * u) * d1;
    (s, ds)
}
