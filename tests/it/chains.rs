//! Keyframe chains, orbits and orientation modes (issue: chains, orbits,
//! orientation modes and the roll check).

use flyby::path::{CameraPath, Distance, Ease, Keyframe, Orbit, Orientation, OrientationMode, PathSpec, Spacing, kink};
use flyby::roll::{twist, wrap};
use glam::{DQuat, DVec3};
use std::f64::consts::TAU;

/// Junctions meet to this (positions relative to their distance, frames
/// absolutely): a few hundred ulps.
const JUNCTION_TOL: f64 = 1e-12;
/// The RMDF's spin inside a segment, relative to the view's turn rate.
const RMDF_SPIN_REL_TOL: f64 = 1e-10;

fn key(x: f64, y: f64, z: f64, orientation: Orientation) -> Keyframe {
    Keyframe {
        position: DVec3::new(x, y, z),
        orientation,
    }
}

/// A five-keyframe fly-by with a banked keyframe in the middle.
fn flyby_chain() -> Vec<Keyframe> {
    vec![
        key(-4.0, 1.0, 2.0, Orientation::LEVEL),
        key(-1.0, 1.5, 4.0, Orientation::Free),
        key(2.0, 0.5, 4.5, Orientation::Roll(12f64.to_radians())),
        key(4.5, 2.0, 1.0, Orientation::Free),
        key(3.0, 3.0, -3.0, Orientation::LEVEL),
    ]
}

fn orbit(elevation_deg: f64, keyframes: usize) -> Orbit {
    Orbit {
        radius: 4.0,
        start_elevation: elevation_deg.to_radians(),
        end_elevation: elevation_deg.to_radians(),
        start_azimuth: 0.3,
        sweep: TAU,
        keyframes,
    }
}

fn solve(keys: Vec<Keyframe>, distance: Distance, mode: OrientationMode) -> CameraPath {
    CameraPath::with_mode(&PathSpec::Chain(keys), distance, mode).unwrap()
}

#[test]
fn junctions_are_continuous_in_position_and_orientation() {
    for distance in [Distance::Curve, Distance::Linear] {
        let path = solve(flyby_chain(), distance, OrientationMode::ZeroSpin);
        assert_eq!(path.segments.len(), 4);
        for k in 1..4 {
            let (a, b) = (&path.segments[k - 1], &path.segments[k]);
            let p = a.position(1.0);
            assert!(
                (p - b.position(0.0)).length() <= JUNCTION_TOL * p.length(),
                "position at {k}"
            );
            let (fa, fb) = (a.rmdf(1.0), b.rmdf(0.0));
            for (u, v) in [(fa.e1, fb.e1), (fa.e2, fb.e2), (fa.e3, fb.e3)] {
                assert!((u - v).length() < JUNCTION_TOL, "frame at {k}: {u} vs {v}");
            }
        }
        // Through the path's own pose, just before and at each junction.
        for k in 1..4 {
            let t = k as f64 / 4.0;
            let (before, at) = (path.pose(t - 1e-15).orientation, path.pose(t).orientation);
            // Quaternions q and −q are the same rotation.
            let gap = (before - at).length().min((before + at).length());
            assert!(gap < JUNCTION_TOL, "pose jumps at {t}: {gap}");
        }
    }
}

#[test]
fn segments_are_rotation_minimizing_and_meet_their_keyframes() {
    let keys = flyby_chain();
    let path = solve(keys.clone(), Distance::Curve, OrientationMode::ZeroSpin);
    for (k, seg) in path.segments.iter().enumerate() {
        assert!((seg.position(0.0) - keys[k].position).length() < 1e-12);
        assert!((seg.position(1.0) - keys[k + 1].position).length() < 1e-12);
        for i in 0..=50 {
            let tau = i as f64 / 50.0;
            let spin = seg.rmdf_spin(tau).abs();
            assert!(
                spin <= RMDF_SPIN_REL_TOL * seg.view_turn_rate(tau),
                "segment {k} at {tau}: {spin}"
            );
        }
    }
    // The banked keyframe is met: its roll from level is 12°.
    let at = path.pose(0.5);
    let tilt = flyby::roll::tilt(at.orientation).to_degrees();
    assert!((tilt - 12.0).abs() < 1e-9, "{tilt}");
}

/// The reported kinks are the angles between the one-sided directions of
/// motion, measured here from positions alone.
#[test]
fn reported_kinks_match_the_path_geometry() {
    let path = solve(flyby_chain(), Distance::Eased, OrientationMode::Rmdf);
    let junctions = path.junctions();
    let at_keyframes: Vec<usize> = junctions.iter().filter_map(|j| j.keyframe).collect();
    assert_eq!(at_keyframes, [1, 2, 3]);
    let h = 1e-6;
    for j in &junctions {
        let (before, after) = (
            path.position(j.t) - path.position(j.t - h),
            path.position(j.t + h) - path.position(j.t),
        );
        let measured = kink(before, after).to_degrees();
        assert!(
            (measured - j.kink_deg).abs() < 1e-3,
            "keyframe {:?}: {} vs {measured}",
            j.keyframe,
            j.kink_deg
        );
    }
    // With an eased distance the junctions move purely across the view, and
    // the directions there nearly agree.
    assert!(junctions.iter().all(|j| j.kink_deg < 1.0), "{junctions:?}");
    // On the P-curve's own distance, one segment a leg cannot: |p| must
    // stop growing at a segment's start and stop shrinking at its end
    // (d|p|/dt = 4(⟨A₀, A₁⟩ − |A₀|²) ≤ 0 at t = 0 for keyframes at one
    // distance), so the zero-spin chain kinks.
    let curve = solve(flyby_chain(), Distance::Curve, OrientationMode::ZeroSpin);
    assert!(
        curve.junctions().iter().any(|j| j.kink_deg > 10.0),
        "{:?}",
        curve.junctions()
    );
}

#[test]
fn an_orbit_keeps_its_radius_and_closes() {
    let o = orbit(25.0, 6);
    let path = solve(o.keyframes(), Distance::Constant, OrientationMode::Rmdf);
    assert!(path.is_closed());
    for t in path.frame_params(97, Spacing::ConstantSpeed, Ease::None) {
        let r = path.position(t).length();
        assert!((r - o.radius).abs() <= 1e-12 * o.radius, "t = {t}: {r}");
    }
    // The closing junction is reported and smooth too.
    let closing = path.junctions().last().copied().unwrap();
    assert_eq!((closing.keyframe, closing.t), (Some(6), 1.0));
    assert!(closing.kink_deg < 0.01, "{closing:?}");
}

#[test]
fn rmdf_closed_loops_end_with_their_first_frame_and_spin_evenly() {
    let path = solve(
        orbit(35.0, 6).keyframes(),
        Distance::Constant,
        OrientationMode::RmdfClosed,
    );
    let (first, last) = (path.pose(0.0), path.pose(1.0));
    assert!((first.position - last.position).length() < 1e-12 * 4.0);
    assert!(first.orientation.angle_between(last.orientation) < 1e-12, "seam");
    // The correction is the smallest constant spin: |total| ≤ 180°.
    let spin = path.spin(0.3);
    assert!(spin.abs() <= std::f64::consts::PI + 1e-12);
    for t in [0.0, 0.21, 0.5, 0.77, 1.0] {
        assert!((path.spin(t) - spin).abs() < 1e-9, "spin at {t}");
    }
    // The discrete twists add up to it (to second order in the step).
    let n = 2000;
    let total: f64 = (1..=n)
        .map(|i| {
            twist(
                path.pose((i - 1) as f64 / n as f64).orientation,
                path.pose(i as f64 / n as f64).orientation,
            )
        })
        .sum();
    assert!((total - spin).abs() < 1e-5, "{total} vs {spin}");
}

/// The solid angle (on the unit sphere) enclosed by the view direction's
/// path, on the side of +Y: `∮ (1 − y) dλ` for a path winding once about
/// the Y axis, by composite Simpson quadrature on each segment.
fn enclosed_solid_angle(path: &CameraPath) -> f64 {
    let n = path.segments.len();
    let per_segment = 400;
    let mut total = 0.0;
    for k in 0..n {
        let f = |tau: f64| {
            let seg = &path.segments[k];
            let (p, v) = (seg.position(tau), seg.velocity(tau));
            let o = p.normalize();
            let azimuth_rate = (v.x * p.z - v.z * p.x) / (p.x * p.x + p.z * p.z);
            (1.0 - o.y) * azimuth_rate
        };
        let h = 1.0 / per_segment as f64;
        let mut s = f(0.0) + f(1.0);
        for i in 1..per_segment {
            s += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        total += s * h / 3.0;
    }
    total
}

#[test]
fn rmdf_loops_roll_by_the_enclosed_solid_angle() {
    let elevation: f64 = 20.0;
    let expected_limit = wrap(-TAU * elevation.to_radians().sin()).to_degrees();
    let mut errors = Vec::new();
    for keyframes in [4, 8, 16, 32] {
        let path = solve(
            orbit(elevation, keyframes).keyframes(),
            Distance::Constant,
            OrientationMode::Rmdf,
        );
        let net = path.net_roll().to_degrees();
        let omega = enclosed_solid_angle(&path).to_degrees();
        let mismatch = wrap((net - omega).to_radians()).to_degrees();
        assert!(
            mismatch.abs() < 0.01,
            "{keyframes} keyframes: net roll {net}°, solid angle {omega}°"
        );
        errors.push((net - expected_limit).abs());
    }
    // 360°·sin e ([§7](flyby::math)) with any keyframe count: the planned
    // path follows the circle of latitude between them.
    assert!(errors.iter().all(|&e| e < 0.001), "{errors:?}");
}

#[test]
fn orbits_follow_their_circle_with_any_keyframe_count() {
    let deviations: Vec<f64> = [4, 8, 16]
        .iter()
        .map(|&k| {
            let o = orbit(30.0, k);
            o.deviation(&solve(o.keyframes(), Distance::Constant, OrientationMode::Rmdf))
                .max_angle_deg
        })
        .collect();
    // The plan splits every leg into pieces of at most 30° that follow the
    // circle, whatever the keyframe count.
    assert!(deviations.iter().all(|&d| d < 1e-4), "{deviations:?}");
    // An equatorial orbit is a great circle, which the P-curves follow exactly.
    let o = orbit(0.0, 5);
    assert!(
        o.deviation(&solve(o.keyframes(), Distance::Constant, OrientationMode::Rmdf))
            .max_angle_deg
            < 1e-6
    );
}

#[test]
fn level_mode_keeps_the_horizon_and_spins_as_predicted() {
    let path = solve(orbit(30.0, 6).keyframes(), Distance::Constant, OrientationMode::Level);
    let n = 720;
    let mut total = 0.0;
    for i in 0..=n {
        let t = i as f64 / n as f64;
        let pose = path.pose(t);
        assert!(flyby::roll::tilt(pose.orientation).abs() < 1e-12, "tilt at {t}");
        assert!(
            flyby::roll::aim_error(pose.position, pose.orientation) < 1e-12,
            "aim at {t}"
        );
        // The spin per unit t jumps where segments meet (each has its own
        // parametrisation): the trapezoid compares within one segment.
        let within = |a: f64, b: f64| path.locate(a).0 == path.locate(b).0;
        if i > 0 {
            let prev = path.pose((i - 1) as f64 / n as f64).orientation;
            let dt = 1.0 / n as f64;
            let discrete = twist(prev, pose.orientation);
            let analytic = 0.5 * (path.spin(t - dt) + path.spin(t)) * dt;
            assert!(
                !within(t - dt, t) || (discrete - analytic).abs() < 1e-6,
                "spin at {t}: {discrete} vs {analytic}"
            );
            total += discrete;
        }
    }
    // Over a loop at 30°, about 360°·sin 30° = 180°.
    assert!((total.to_degrees() - 180.0).abs() < 1.0, "{}", total.to_degrees());
}

#[test]
fn every_mode_aims_at_the_object() {
    for mode in [
        OrientationMode::Rmdf,
        OrientationMode::Level,
        OrientationMode::RmdfClosed,
    ] {
        let path = solve(orbit(15.0, 5).keyframes(), Distance::Constant, mode);
        for i in 0..=100 {
            let pose = path.pose(i as f64 / 100.0);
            let aim = flyby::roll::aim_error(pose.position, pose.orientation);
            assert!(aim < 1e-12, "{mode:?} at {i}: {aim}");
            let q: DQuat = pose.orientation;
            assert!((q.length() - 1.0).abs() < 1e-12);
        }
    }
}

#[test]
fn mode_errors_name_the_problem() {
    let open = flyby_chain();
    let e = CameraPath::with_mode(&PathSpec::Chain(open), Distance::Curve, OrientationMode::RmdfClosed).unwrap_err();
    assert!(
        e.to_string().starts_with("a closed orientation needs a closed path"),
        "{e}"
    );
    let mut repeated = flyby_chain();
    repeated[2].position = repeated[1].position;
    let e = CameraPath::with_mode(&PathSpec::Chain(repeated), Distance::Curve, OrientationMode::Rmdf).unwrap_err();
    assert_eq!(
        e.to_string(),
        "keyframe 1 is at the same position as keyframe 2: a segment needs two different places"
    );
}
