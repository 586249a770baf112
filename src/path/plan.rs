//! Where the camera should look between keyframes: the intended curve of
//! view directions, and the points on it that the P-curve chain runs through.
//!
//! A person who places keyframes around an object means the camera to move
//! from one to the next the way the keyframes go: at their elevations, over
//! the azimuths between them, the short way round. So the intended curve
//! interpolates azimuth λ (unwrapped the short way round from one keyframe
//! to the next) and elevation e over the keyframe index with monotone cubics
//! ([`Pchip`]): C¹ through the keyframes, and within each leg never beyond
//! the leg's two values, so that the curve cannot dip, climb or swing past
//! where the keyframes are. A leg whose azimuth-elevation line is much
//! longer than the great circle between its keyframes passes near the
//! vertical axis (a fly-over), where azimuth says little; such a leg follows
//! the great circle instead.
//!
//! Each leg is then split so that no P-curve segment turns the view by more
//! than [`MAX_SEGMENT_TURN`]: a quartic P-curve follows a short arc closely
//! (an orbit's deviation falls with the fourth power of the segment count),
//! and the chain's free angles then only have to join the pieces smoothly.

use crate::math::{Pchip, wrap};
use glam::DVec3;

/// The most a segment of the chain turns the view direction: 30° keeps a
/// segment within about 0.05° of a circle of latitude at 20° elevation
/// (45° segments, as an 8-keyframe orbit has, stray 0.3°).
pub const MAX_SEGMENT_TURN: f64 = std::f64::consts::PI / 6.0;
/// The most a segment sweeps in azimuth: near the poles a circle of latitude
/// curves more tightly than its length says.
const MAX_SEGMENT_SWEEP: f64 = std::f64::consts::PI / 4.0;
/// The most the direction of motion turns within a segment: where the
/// keyframes zigzag, the intended curve turns sharply at a keyframe, and one
/// quartic per leg would overshoot it.
const MAX_SEGMENT_BEND: f64 = std::f64::consts::PI / 12.0;
/// Every leg that turns the view is split at least this often: the pieces'
/// ends on the intended curve hold the chain to it where the keyframes turn
/// sharply, which a leg's bend alone does not see.
const MIN_PIECES: usize = 2;
/// A leg whose azimuth-elevation line is this much longer than the great
/// circle passes near the vertical axis and follows the great circle.
const POLAR_LENGTH_RATIO: f64 = 1.1;
/// ... and whose great circle climbs above this elevation (or sinks below
/// its negative): lower down, azimuth and elevation describe a leg well
/// even where the line is long.
const POLAR_ELEVATION: f64 = 60.0 * std::f64::consts::PI / 180.0;
/// The share of a polar leg at each end over which the azimuth-elevation
/// curve hands over to the great circle.
const POLAR_BLEND: f64 = 0.15;
/// Directions closer than this (radians) are one direction: the leg is a
/// push-in or pull-back along the view axis.
pub const SAME_DIRECTION_TOL: f64 = 1e-9;
/// Below this horizontal length a direction is on the vertical axis and its
/// azimuth is taken from its neighbour.
const VERTICAL_TOL: f64 = 1e-9;
/// Samples per leg when measuring the azimuth-elevation line's length.
const LENGTH_SAMPLES: usize = 64;

/// The chain's points: the keyframes' directions and the ones between them.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Unit view-axis directions (from the object to the camera), the
    /// keyframes' among them.
    pub directions: Vec<DVec3>,
    /// The index in `directions` of each keyframe.
    pub keyframe_index: Vec<usize>,
    /// At each point, the intended curve's direction of motion leaving it
    /// (unit, tangent to the sphere; zero where the curve stands still).
    pub leave: Vec<DVec3>,
    /// At each point, the direction of motion arriving at it.
    pub arrive: Vec<DVec3>,
}

/// Azimuth about +Y from +Z towards +X, and elevation, of a unit vector.
pub fn azimuth_elevation(d: DVec3) -> (f64, f64) {
    (d.x.atan2(d.z), d.y.clamp(-1.0, 1.0).asin())
}

fn direction(azimuth: f64, elevation: f64) -> DVec3 {
    let c = elevation.cos();
    DVec3::new(c * azimuth.sin(), elevation.sin(), c * azimuth.cos())
}

/// The keyframes' azimuths, each the short way round from the one before
/// (a keyframe on the vertical axis takes its neighbour's).
pub fn unwrapped_azimuths(directions: &[DVec3]) -> Vec<f64> {
    let vertical = |d: &DVec3| d.x.hypot(d.z) < VERTICAL_TOL;
    let mut raw: Vec<Option<f64>> = directions
        .iter()
        .map(|d| (!vertical(d)).then(|| azimuth_elevation(*d).0))
        .collect();
    // Fill the vertical ones from the nearest defined neighbour.
    let first = raw.iter().flatten().next().copied().unwrap_or(0.0);
    let mut last = first;
    for a in raw.iter_mut() {
        match a {
            Some(v) => last = *v,
            None => *a = Some(last),
        }
    }
    let mut out = Vec::with_capacity(raw.len());
    for a in raw.into_iter().flatten() {
        match out.last() {
            None => out.push(a),
            Some(&prev) => out.push(prev + wrap(a - prev)),
        }
    }
    out
}

/// The plan through keyframes with these (unit) directions.
pub fn plan(keys: &[DVec3]) -> Plan {
    let n = keys.len();
    let azimuth = unwrapped_azimuths(keys);
    let elevation: Vec<f64> = keys.iter().map(|d| azimuth_elevation(*d).1).collect();
    let u: Vec<f64> = (0..n).map(|k| k as f64).collect();
    let lam = Pchip::new(u.clone(), azimuth.clone());
    let el = Pchip::new(u, elevation);
    let lat_long = |u: f64| direction(lam.eval(u), el.eval(u));

    let mut directions = vec![keys[0]];
    let mut keyframe_index = vec![0];
    let mut leave = Vec::new();
    let mut arrive = vec![DVec3::ZERO];
    for k in 0..n - 1 {
        let (a, b) = (keys[k], keys[k + 1]);
        let great = a.angle_between(b);
        let near_pole = (0..=LENGTH_SAMPLES)
            .map(|i| elevation_of(slerp(a, b, i as f64 / LENGTH_SAMPLES as f64)).abs())
            .fold(0.0, f64::max)
            > POLAR_ELEVATION;
        let polar =
            near_pole && measure(|f| lat_long(k as f64 + f)).line > POLAR_LENGTH_RATIO * great + SAME_DIRECTION_TOL;
        let (lo, hi) = (
            elevation_of(a).min(elevation_of(b)),
            elevation_of(a).max(elevation_of(b)),
        );
        let curve = |f: f64| {
            if polar {
                // The great circle, blended in from the azimuth-elevation
                // curve over the first and last POLAR_BLEND of the leg (a
                // smoothstep, so that the directions of motion at the
                // keyframes are the neighbouring legs'),
                // and kept within the leg's elevations: it would otherwise
                // climb past the higher keyframe.
                let u = (f.min(1.0 - f) / POLAR_BLEND).min(1.0);
                let w = u * u * (3.0 - 2.0 * u);
                let blend = (lat_long(k as f64 + f) * (1.0 - w) + slerp(a, b, f) * w).normalize();
                let (az, e) = azimuth_elevation(blend);
                direction(az, e.clamp(lo, hi))
            } else {
                lat_long(k as f64 + f)
            }
        };
        let m = measure(curve);
        let total = *m.effort.last().expect("samples");
        let pieces = if great < SAME_DIRECTION_TOL {
            1
        } else {
            (total.ceil() as usize).max(MIN_PIECES)
        };
        for j in 0..pieces {
            let f = m.at_effort(total * j as f64 / pieces as f64);
            if j > 0 {
                directions.push(curve(f));
                arrive.push(heading(&curve, f, -1.0));
            }
            leave.push(heading(&curve, f, 1.0));
        }
        directions.push(b);
        arrive.push(heading(&curve, 1.0, -1.0));
        keyframe_index.push(directions.len() - 1);
    }
    leave.push(DVec3::ZERO);
    // A closed loop's seam: one direction of motion for both sides.
    let last = directions.len() - 1;
    if last > 0 && directions[last].angle_between(directions[0]) < SAME_DIRECTION_TOL {
        let both = (leave[0] + arrive[last]).normalize_or_zero();
        leave[0] = both;
        arrive[last] = both;
    }
    Plan {
        directions,
        keyframe_index,
        leave,
        arrive,
    }
}

/// The curve's unit direction of motion at `f`, one-sided: `side` = 1 looks
/// forward, −1 back (then still pointing the way the curve goes). Zero where
/// the curve stands still.
fn heading(curve: &impl Fn(f64) -> DVec3, f: f64, side: f64) -> DVec3 {
    const STEP: f64 = 1e-6;
    let (p, q) = (curve(f), curve(f + side * STEP));
    ((q - p) * side).reject_from_normalized(p).normalize_or_zero()
}

fn elevation_of(d: DVec3) -> f64 {
    azimuth_elevation(d).1
}

/// What a leg's curve does over `f ∈ [0, 1]`.
struct LegMeasure {
    /// Its length on the unit sphere (radians).
    line: f64,
    /// At `f = i / LENGTH_SAMPLES`, the pieces' worth of curve up to there:
    /// its length over [`MAX_SEGMENT_TURN`], the azimuth it sweeps over
    /// [`MAX_SEGMENT_SWEEP`] and the turn of its direction of motion over
    /// [`MAX_SEGMENT_BEND`], summed.
    effort: Vec<f64>,
}

impl LegMeasure {
    /// The `f` at which the effort reaches `e` (linear between samples).
    fn at_effort(&self, e: f64) -> f64 {
        let i = self.effort.partition_point(|&x| x < e).clamp(1, LENGTH_SAMPLES);
        let (a, b) = (self.effort[i - 1], self.effort[i]);
        let within = if b > a {
            ((e - a) / (b - a)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (i as f64 - 1.0 + within) / LENGTH_SAMPLES as f64
    }
}

fn measure(curve: impl Fn(f64) -> DVec3) -> LegMeasure {
    let mut m = LegMeasure {
        line: 0.0,
        effort: vec![0.0],
    };
    let mut prev = curve(0.0);
    let mut heading: Option<DVec3> = None;
    for i in 1..=LENGTH_SAMPLES {
        let p = curve(i as f64 / LENGTH_SAMPLES as f64);
        let step = prev.angle_between(p);
        m.line += step;
        let mut effort = step / MAX_SEGMENT_TURN;
        if p.x.hypot(p.z) > VERTICAL_TOL && prev.x.hypot(prev.z) > VERTICAL_TOL {
            effort += wrap(azimuth_elevation(p).0 - azimuth_elevation(prev).0).abs() / MAX_SEGMENT_SWEEP;
        }
        let h = (p - prev).reject_from_normalized(p);
        if h.length() > 0.0 {
            if let Some(g) = heading {
                effort += g.angle_between(h) / MAX_SEGMENT_BEND;
            }
            heading = Some(h);
        }
        m.effort.push(m.effort[i - 1] + effort);
        prev = p;
    }
    m
}

/// The great-circle point a fraction `f` of the way from `a` to `b`.
fn slerp(a: DVec3, b: DVec3, f: f64) -> DVec3 {
    let theta = a.angle_between(b);
    if theta < SAME_DIRECTION_TOL {
        return a;
    }
    let axis = a.cross(b);
    if axis.length() < SAME_DIRECTION_TOL {
        // Opposite directions: over the top, through +Y (or +X if vertical).
        let side = if a.cross(DVec3::Y).length() > 1e-6 {
            DVec3::Y
        } else {
            DVec3::X
        };
        let up = side.reject_from_normalized(a).normalize();
        return a * (theta * f).cos() + up * (theta * f).sin();
    }
    glam::DQuat::from_axis_angle(axis.normalize(), theta * f) * a
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(az_deg: f64, el_deg: f64) -> DVec3 {
        direction(az_deg.to_radians(), el_deg.to_radians())
    }

    #[test]
    fn a_level_arc_is_split_along_its_latitude() {
        let p = plan(&[at(-50.0, 21.0), at(50.0, 21.0)]);
        assert_eq!(p.keyframe_index, vec![0, p.directions.len() - 1]);
        assert!(p.directions.len() >= 4, "100° in pieces of at most 30°");
        for d in &p.directions {
            let (_, e) = azimuth_elevation(*d);
            assert!((e.to_degrees() - 21.0).abs() < 1e-9);
        }
    }

    #[test]
    fn azimuths_go_the_short_way_round() {
        let a = unwrapped_azimuths(&[at(170.0, 0.0), at(-170.0, 0.0), at(-100.0, 0.0)]);
        assert!((a[1].to_degrees() - 190.0).abs() < 1e-9);
        assert!((a[2].to_degrees() - 260.0).abs() < 1e-9);
    }

    #[test]
    fn a_fly_over_follows_the_great_circle() {
        let p = plan(&[at(0.0, 10.0), at(0.0, 89.0), at(180.0, 10.0)]);
        // Over the top along the great circle; near the keyframes the
        // neighbouring legs' directions blend in (within POLAR_BLEND).
        for d in &p.directions {
            let e = elevation_of(*d).to_degrees();
            if e > 25.0 && e < 75.0 {
                assert!(d.x.abs() < 1e-9, "stays in the plane x = 0: {d}");
            }
        }
    }

    #[test]
    fn a_push_in_is_one_piece() {
        let d = at(20.0, 10.0);
        let p = plan(&[d, d]);
        assert_eq!(p.directions, vec![d, d]);
    }
}
