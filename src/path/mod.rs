//! Camera paths: P-curve segments through the keyframes with their RMDF, the
//! distance profile, the orientation mode and the frame timing, evaluated to
//! exact per-frame poses.

mod chain;
mod error;
mod excursion;
mod interpolate;
mod orbit;
pub mod plan;
mod pose;
mod segment;
mod spec;
mod timing;

pub use chain::{KINK_WEIGHT, Keyframe, Motion, kink};
pub use error::{PathError, Quantity};
pub use excursion::{Excursion, polyline_length};
pub use interpolate::{Branch, KeyframePair, Orientation, Solution, interpolate, level_frame, level_roll};
pub use orbit::{Orbit, OrbitDeviation};
pub use pose::CameraPose;
pub use segment::{Segment, SegmentError};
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
    /// Solve the path in [`OrientationMode::Rmdf`].
    pub fn new(spec: &PathSpec, distance: Distance) -> Result<CameraPath, PathError> {
        CameraPath::with_mode(spec, distance, OrientationMode::Rmdf)
    }

    /// Solve the path with the given orientation mode: a keyframe path is
    /// planned ([`plan`]) and its orientations met by a roll spread over
    /// the legs, except in [`OrientationMode::ZeroSpin`], where the segments'
    /// angles are solved to meet them with no spin at all.
    pub fn with_mode(spec: &PathSpec, distance: Distance, mode: OrientationMode) -> Result<CameraPath, PathError> {
        let keys: Vec<Keyframe> = match spec {
            PathSpec::Raw(r) => vec![
                Keyframe {
                    position: r.start,
                    orientation: Orientation::Free,
                },
                Keyframe {
                    position: r.end,
                    orientation: Orientation::Free,
                },
            ],
            PathSpec::Keyframes(k) => vec![
                Keyframe {
                    position: k.start,
                    orientation: k.start_orientation,
                },
                Keyframe {
                    position: k.end,
                    orientation: k.end_orientation,
                },
            ],
            PathSpec::Chain(keys) => keys.clone(),
        };
        for (k, key) in keys.iter().enumerate() {
            if !key.position.is_finite() {
                return Err(PathError::NonFinite {
                    quantity: Quantity::Position(k),
                });
            }
        }
        check_rolls(&keys.iter().map(|k| k.orientation).collect::<Vec<_>>())?;
        let radii: Vec<f64> = keys.iter().map(|k| k.position.length()).collect();
        for (k, w) in keys.windows(2).enumerate() {
            if (w[0].position - w[1].position).length() <= SAME_POSITION_REL_TOL * radii[k] {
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
        if let Some(k) = radii.iter().position(|&r| r == 0.0) {
            return Err(PathError::AtObject { keyframe: k });
        }
        let closed = (keys[keys.len() - 1].position - keys[0].position).length() <= SAME_POSITION_REL_TOL * radii[0];
        let motion = match distance {
            Distance::Curve => Motion::Velocity,
            _ => Motion::Tangential,
        };
        let planned = mode != OrientationMode::ZeroSpin && !matches!(spec, PathSpec::Raw(_));
        let (segments, keyframe_t, branches) = if planned {
            let (segments, t) = solve_planned(&keys, &radii, distance, motion, closed)?;
            (segments, t, 0)
        } else {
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
                PathSpec::Chain(keys) => (chain::solve_chain(keys, motion, &radii, closed)?, 0),
            };
            let n = segments.len() as f64;
            for (k, seg) in segments.iter().enumerate() {
                check_clearance(seg, k, &radii).map_err(|e| e.at_path_parameter(k, n))?;
            }
            let t = (0..=segments.len()).map(|k| k as f64 / n).collect();
            (segments, t, branches)
        };
        let arc = arc_table(&segments, &keyframe_t, &radii, planned);
        let keyframe_s: Vec<f64> = keyframe_t
            .iter()
            .map(|&t| {
                let j = (t * segments.len() as f64).round() as usize;
                if j < arc.len() { arc[j][0] } else { arc[j - 1][1] }
            })
            .collect();
        let fit = if closed { Pchip::closed } else { Pchip::new };
        let smooth = fit(keyframe_s.clone(), radii.iter().map(|r| r.ln()).collect());
        let mut path = CameraPath {
            segments,
            distance,
            mode,
            branches,
            keyframe_t,
            radii,
            smooth,
            arc,
            keyframe_s,
            roll: Pchip::new(vec![0.0], vec![0.0]),
            no_roll: true,
            orientations: keys.iter().map(|k| k.orientation).collect(),
        };
        match mode {
            OrientationMode::ZeroSpin => {}
            OrientationMode::Rmdf | OrientationMode::RmdfClosed => {
                if mode == OrientationMode::RmdfClosed {
                    let gap = (path.position(1.0) - path.position(0.0)).length();
                    if gap > SAME_POSITION_REL_TOL * path.radii[0] {
                        return Err(PathError::NotClosed { gap });
                    }
                }
                path.spread_roll(&keys)?;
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

    /// The roll that meets every prescribed keyframe orientation (and, for
    /// `rmdf-closed`, closes the loop), through them as a monotone cubic in
    /// `t`, each the smallest turn from the one before.
    fn spread_roll(&mut self, keys: &[Keyframe]) -> Result<(), PathError> {
        let mut knots: Vec<(f64, f64)> = Vec::new();
        for (k, key) in keys.iter().enumerate() {
            let Orientation::Roll(r) = key.orientation else {
                continue;
            };
            let t = self.keyframe_t[k];
            let rmdf = self.rmdf_frame(t);
            let target = level_frame(rmdf.e1)
                .ok_or(PathError::LevelUndefined { keyframe: k })?
                .rolled(r);
            let previous = knots.last().map_or(0.0, |k| k.1);
            knots.push((t, previous + wrap(rmdf.roll_to(&target) - previous)));
        }
        if self.mode == OrientationMode::RmdfClosed {
            // The start as it is, when no keyframe prescribes it.
            if knots.is_empty() {
                knots.push((0.0, 0.0));
            }
            let first = knots.first().map_or(0.0, |k| k.1);
            let start = self.rmdf_frame(0.0).rolled(first);
            let raw = self.rmdf_frame(1.0).roll_to(&start);
            let previous = knots.last().map_or(0.0, |k| k.1);
            let closing = previous + wrap(raw - previous);
            match knots.last_mut() {
                Some(last) if last.0 == 1.0 => last.1 = closing,
                _ => knots.push((1.0, closing)),
            }
        }
        if knots.is_empty() {
            return Ok(());
        }
        self.no_roll = knots.iter().all(|k| k.1 == 0.0);
        // A loop that ends as it starts spins the same at both ends.
        let loops = knots.len() >= 3 && knots[0].0 == 0.0 && knots[knots.len() - 1].0 == 1.0 && self.is_closed();
        let fit = if loops { Pchip::closed } else { Pchip::new };
        self.roll = fit(knots.iter().map(|k| k.0).collect(), knots.iter().map(|k| k.1).collect());
        Ok(())
    }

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

fn arc_table(segments: &[Segment], keyframe_t: &[f64], radii: &[f64], planned: bool) -> ArcTable {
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
fn arc_position(a: &[f64; 4], tau: f64) -> (f64, f64) {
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
