//! The inputs that need care (keyframes nearly opposite, or on one line
//! through the object), and each path error message.

use flyby::math::{Quat, solve_a_i_abar};
use flyby::path::*;
use glam::DVec3;
use std::f64::consts::FRAC_PI_2;

fn level_pair(start: DVec3, end: DVec3) -> KeyframePair {
    KeyframePair {
        start,
        end,
        start_orientation: Orientation::LEVEL,
        end_orientation: Orientation::LEVEL,
        shape: None,
        branch: Branch::Preferred,
    }
}

fn err(spec: PathSpec, d: Distance) -> String {
    zero_spin(&spec, d).unwrap_err().to_string()
}

#[test]
fn keyframe_at_the_object_is_rejected() {
    let msg = err(
        PathSpec::Keyframes(level_pair(DVec3::new(0.0, 0.0, 3.0), DVec3::ZERO)),
        Distance::Curve,
    );
    assert_eq!(
        msg,
        "keyframe 1 is at the object (the origin): a camera there has no view direction"
    );
    let raw = RawPair {
        start: DVec3::ZERO,
        end: DVec3::X,
        phi: [0.0; 3],
    };
    assert!(err(PathSpec::Raw(raw), Distance::Curve).starts_with("keyframe 0 is at the object"));
}

#[test]
fn path_through_the_object_is_rejected_with_where_and_how_close() {
    // φ₁ − φ₀ ≈ π sends the thesis' path almost through the origin.
    let (p0, p1) = (DVec3::new(1.0, 2.0, 10.0), DVec3::new(10.0, 5.0, 0.0));
    let worst = (0..3600)
        .map(|i| i as f64 * std::f64::consts::TAU / 3600.0)
        .map(|s| (s, Segment::new(p0, p1, [0.0, s, 0.0]).unwrap().closest_approach().1))
        .fold((0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    assert!(
        (worst.0 - std::f64::consts::PI).abs() < 0.3,
        "nearest at σ = {}",
        worst.0
    );
    let raw = RawPair {
        start: p0,
        end: p1,
        phi: [0.0, worst.0, 0.0],
    };
    let e = zero_spin(&PathSpec::Raw(raw), Distance::Curve).unwrap_err();
    let PathError::TooClose {
        t, distance, reference, ..
    } = e.clone()
    else {
        panic!("{e}")
    };
    let s = Segment::new(p0, p1, raw.phi).unwrap();
    assert!((s.distance(t) - distance).abs() < 1e-12);
    assert!(distance < MIN_CLEARANCE_FRACTION * reference);
    assert_eq!(reference, p0.length());
    let msg = e.to_string();
    assert!(msg.starts_with(&format!("the path passes {distance:.6} from the object at t = {t:.6} (between keyframes 0 and 1), closer than 5% of the nearer keyframe's distance 10.246951")), "{msg}");
}

#[test]
fn antipode_of_i_has_a_defined_solution_everywhere() {
    // c = −i for P₀, for P₁, and (with P₀ = i, P₁ = i, φ₂ − φ₀ = 0 gives b = i·…) b itself.
    let minus_i = DVec3::new(-4.0, 0.0, 0.0);
    assert_eq!(solve_a_i_abar(minus_i), Some(Quat::J * 2.0));
    for (p0, p1) in [
        (minus_i, DVec3::new(0.0, 1.0, 3.0)),
        (DVec3::new(0.0, 1.0, 3.0), minus_i),
    ] {
        let path = zero_spin(&PathSpec::Keyframes(level_pair(p0, p1)), Distance::Curve).unwrap();
        assert!((path.segments[0].position(0.0) - p0).length() < 1e-12);
        assert!((path.segments[0].position(1.0) - p1).length() < 1e-12);
    }
    // b = vect(A₀ i Ā₂) = −|…|·i: P₀ = P₁ = −i direction would be radial; use
    // P₀ = j, P₁ = k with φ chosen so that A₀ i Ā₂ points along −i.
    let (s0, s1) = (solve_a_i_abar(DVec3::Y).unwrap(), solve_a_i_abar(DVec3::Z).unwrap());
    let phi2 = (0..7200)
        .map(|i| i as f64 * std::f64::consts::TAU / 7200.0)
        .min_by(|a, b| {
            let f = |x: f64| ((s0 * Quat::I * (s1 * Quat::u(x)).conj()).vect().normalize() + DVec3::X).length();
            f(*a).total_cmp(&f(*b))
        })
        .unwrap();
    let s = Segment::new(DVec3::Y, DVec3::Z, [0.0, 0.0, phi2]).unwrap();
    assert!((s.position(1.0) - DVec3::Z).length() < 1e-12);
    assert!(s.rmdf_spin(0.5).abs() < 1e-12);
}

#[test]
fn radial_path_has_a_constant_frame() {
    // b = 0: P₁ = cP₀ with c > 0 and φ₂ − φ₀ = π/2.
    let p0 = DVec3::new(1.0, 2.0, 3.0);
    let s = Segment::new(p0, 2.0 * p0, [0.3, 1.0, 0.3 + FRAC_PI_2]).unwrap();
    assert_eq!(s.a.coeffs()[1], Quat::ZERO);
    let f0 = s.rmdf(0.0);
    for i in 0..=10 {
        let t = i as f64 / 10.0;
        let f = s.rmdf(t);
        assert!(
            (f.e1 - f0.e1).length() < 1e-14 && (f.e2 - f0.e2).length() < 1e-14,
            "t = {t}"
        );
        assert!(s.position(t).normalize().dot(p0.normalize()) > 1.0 - 1e-15);
    }
}

#[test]
fn constant_speed_frames_are_equally_spaced_in_arc_length() {
    let k = level_pair(DVec3::new(1.0, 2.0, 10.0), DVec3::new(10.0, 5.0, 0.0));
    for d in [Distance::Curve, Distance::Constant, Distance::Eased] {
        let k = if d == Distance::Constant {
            KeyframePair {
                end: k.end.normalize() * k.start.length(),
                ..k
            }
        } else {
            k
        };
        let path = zero_spin(&PathSpec::Keyframes(k), d).unwrap();
        let ts = path.frame_params(25, Spacing::ConstantSpeed, Ease::None);
        // Independent measurement: composite Simpson on a fine grid per gap.
        let length = |a: f64, b: f64| {
            let n = 2000;
            let h = (b - a) / n as f64;
            let f = |t: f64| path.velocity(t).length();
            (0..n)
                .map(|i| {
                    let x = a + i as f64 * h;
                    h / 6.0 * (f(x) + 4.0 * f(x + h / 2.0) + f(x + h))
                })
                .sum::<f64>()
        };
        let gaps: Vec<f64> = ts.windows(2).map(|w| length(w[0], w[1])).collect();
        let total: f64 = gaps.iter().sum();
        for g in &gaps {
            assert!((g - total / 24.0).abs() < 1e-9 * total, "{d:?}: gap {g} of {total}");
        }
        // Uniform spacing is not: the thesis' path is far from unit speed.
        let uniform = path.frame_params(25, Spacing::Uniform, Ease::None);
        let ugaps: Vec<f64> = uniform.windows(2).map(|w| length(w[0], w[1])).collect();
        let spread = ugaps.iter().cloned().fold(0.0, f64::max) / ugaps.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(spread > 1.05, "{d:?}: uniform spread {spread}");
    }
}

#[test]
fn eased_frames_start_and_end_slowly() {
    let path = zero_spin(
        &PathSpec::Keyframes(level_pair(DVec3::new(0.0, 1.0, 3.0), DVec3::new(3.0, 1.0, 0.0))),
        Distance::Constant,
    )
    .unwrap();
    let ts = path.frame_params(41, Spacing::ConstantSpeed, Ease::InOut);
    let step = |i: usize| (path.position(ts[i + 1]) - path.position(ts[i])).length();
    assert!(step(0) < 0.05 * step(20) && step(39) < 0.05 * step(20));
}

#[test]
fn level_is_undefined_straight_above() {
    let msg = err(
        PathSpec::Keyframes(level_pair(DVec3::new(0.0, 5.0, 0.0), DVec3::new(3.0, 1.0, 0.0))),
        Distance::Curve,
    );
    assert_eq!(
        msg,
        "keyframe 0 is straight above or below the object, where a level horizon is undefined"
    );
    // Free works there.
    let k = KeyframePair {
        start_orientation: Orientation::Free,
        ..level_pair(DVec3::new(0.0, 5.0, 0.0), DVec3::new(3.0, 1.0, 0.0))
    };
    zero_spin(&PathSpec::Keyframes(k), Distance::Curve).unwrap();
}

#[test]
fn branch_errors_and_the_alternate_branch() {
    let k = level_pair(DVec3::new(0.0, 1.0, 3.0), DVec3::new(3.0, 1.0, 0.0));
    let a = zero_spin(&PathSpec::Keyframes(k), Distance::Curve).unwrap();
    let b = zero_spin(
        &PathSpec::Keyframes(KeyframePair {
            branch: Branch::Alternate,
            ..k
        }),
        Distance::Curve,
    )
    .unwrap();
    assert_eq!((a.branches, b.branches), (2, 2));
    assert!(
        (a.segments[0].phi[2] - b.segments[0].phi[2]).abs() > 1e-3,
        "two different paths"
    );
    let free_end = KeyframePair {
        end_orientation: Orientation::Free,
        branch: Branch::Alternate,
        ..k
    };
    assert_eq!(
        err(PathSpec::Keyframes(free_end), Distance::Curve),
        "the alternate branch: 0 path(s) meet the orientations of keyframes 0 and 1 (an end is free, so there is no alternate branch)"
    );
}

#[test]
fn constant_distance_needs_equal_distances_and_finite_numbers() {
    let k = level_pair(DVec3::new(0.0, 1.0, 3.0), DVec3::new(4.0, 1.0, 0.0));
    assert_eq!(
        err(PathSpec::Keyframes(k), Distance::Constant),
        "a constant distance needs the keyframes at one distance from the object, but keyframe 0 is at 3.1622776601683795 and keyframe 1 at 4.123105625617661"
    );
    let nan = KeyframePair {
        start: DVec3::new(f64::NAN, 0.0, 1.0),
        ..k
    };
    assert_eq!(
        err(PathSpec::Keyframes(nan), Distance::Curve),
        "keyframe 0's position is not a finite number"
    );
    let bad_roll = KeyframePair {
        end_orientation: Orientation::Roll(f64::INFINITY),
        ..k
    };
    assert_eq!(
        err(PathSpec::Keyframes(bad_roll), Distance::Curve),
        "keyframe 1's roll is not a finite number"
    );
    // The error is data: a scene (or any caller) names its own field from it.
    assert_eq!(
        zero_spin(&PathSpec::Keyframes(bad_roll), Distance::Curve).unwrap_err(),
        PathError::NonFinite {
            quantity: Quantity::Roll(1)
        }
    );
    let raw = RawPair {
        start: k.start,
        end: k.end,
        phi: [0.0, f64::NAN, 0.0],
    };
    assert_eq!(
        err(PathSpec::Raw(raw), Distance::Curve),
        "the angle φ1 is not a finite number"
    );
}

/// The thesis' two-keyframe solver: zero spin, both orientations met by the
/// segment's angles.
fn zero_spin(spec: &PathSpec, d: Distance) -> Result<CameraPath, flyby::path::PathError> {
    CameraPath::with_mode(spec, d, flyby::path::OrientationMode::ZeroSpin)
}
