//! Solving a path from its spec: the keyframes planned into segments (or
//! the thesis' raw segment), each checked for clearance, the arc table and
//! distance profile built, and prescribed orientations met by a spread roll.

use super::arc::arc_table;
use super::*;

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
