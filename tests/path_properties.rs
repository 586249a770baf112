//! Invariants of the camera path over random keyframes and angles.

use flyby::math::Frame;
use flyby::path::*;
use glam::DVec3;
use proptest::prelude::*;

/// f64 round-off after a few dozen operations on unit-sized numbers.
const FRAME_TOL: f64 = 1e-12;
/// RMDF spin relative to the view direction's angular speed: zero up to
/// rounding (MATH §5 reports ~1e-14).
const REL_SPIN_TOL: f64 = 1e-10;

fn position() -> impl Strategy<Value = DVec3> {
    (-10.0..10.0f64, -10.0..10.0f64, -10.0..10.0f64)
        .prop_map(|(x, y, z)| DVec3::new(x, y, z))
        .prop_filter("away from the object and the vertical", |p| {
            p.length() > 0.5 && p.normalize().y.abs() < 0.99
        })
}

fn orientation() -> impl Strategy<Value = Orientation> {
    prop_oneof![
        Just(Orientation::LEVEL),
        Just(Orientation::Free),
        (-3.1..3.1f64).prop_map(Orientation::Roll),
    ]
}

fn pair() -> impl Strategy<Value = KeyframePair> {
    (
        position(),
        position(),
        orientation(),
        orientation(),
        prop::option::of(0.0..std::f64::consts::TAU),
    )
        .prop_map(|(start, end, start_orientation, end_orientation, shape)| KeyframePair {
            start,
            end,
            start_orientation,
            end_orientation,
            shape,
            branch: Branch::Preferred,
        })
}

fn check_frame(f: &Frame, p: DVec3) -> Result<(), TestCaseError> {
    for (a, b, dot) in [
        (f.e1, f.e1, 1.0),
        (f.e2, f.e2, 1.0),
        (f.e3, f.e3, 1.0),
        (f.e1, f.e2, 0.0),
        (f.e1, f.e3, 0.0),
        (f.e2, f.e3, 0.0),
    ] {
        prop_assert!((a.dot(b) - dot).abs() < FRAME_TOL);
    }
    prop_assert!((f.e2.cross(f.e3) - f.e1).length() < FRAME_TOL, "right-handed");
    prop_assert!((f.e1 - p.normalize()).length() < FRAME_TOL, "e1 = p/|p|");
    Ok(())
}

/// The expected frame of an end: level rolled by `r`, or anything for free.
fn check_end(o: Orientation, f: &Frame) -> Result<(), TestCaseError> {
    if let Orientation::Roll(r) = o {
        let level = level_frame(f.e1).unwrap();
        let got = level.roll_to(f);
        let err = (got - r + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        prop_assert!(err.abs() < FRAME_TOL, "end roll {got}, wanted {r}");
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn solved_paths_meet_their_keyframes(k in pair()) {
        let path = match zero_spin(&PathSpec::Keyframes(k), Distance::Curve) {
            Ok(p) => p,
            Err(PathError::TooClose { .. }) => return Err(TestCaseError::reject("too close")),
            Err(e) => return Err(TestCaseError::fail(e.to_string())),
        };
        let s = &path.segments[0];
        prop_assert!((s.position(0.0) - k.start).length() < FRAME_TOL * k.start.length());
        prop_assert!((s.position(1.0) - k.end).length() < FRAME_TOL * k.end.length());
        check_end(k.start_orientation, &s.rmdf(0.0))?;
        check_end(k.end_orientation, &s.rmdf(1.0))?;
        if let Some(shape) = k.shape {
            prop_assert!((s.phi[1] - s.phi[0] - shape).abs() < 1e-12);
        }
    }

    #[test]
    fn frames_are_directed_orthonormal_and_rotation_minimizing(
        p0 in position(), p1 in position(), phi in prop::array::uniform3(-3.2..3.2f64)
    ) {
        let s = Segment::new(p0, p1, phi).unwrap();
        prop_assume!(s.closest_approach().1 > 1e-3 * p0.length().min(p1.length()));
        let a0 = s.a.coeffs()[0].norm_sq();
        let turn = (0..=64).map(|i| s.view_turn_rate(i as f64 / 64.0)).fold(0.0, f64::max);
        for i in 0..=32 {
            let t = i as f64 / 32.0;
            check_frame(&s.rmdf(t), s.position(t))?;
            check_frame(&s.erf(t), s.position(t))?;
            prop_assert!(s.rmdf_spin(t).abs() <= REL_SPIN_TOL * turn, "spin {} vs turn {turn}", s.rmdf_spin(t));
            // |Q|² = |A₀|²|A|²
            let (q, a) = (s.q.eval(t).norm_sq(), s.a.eval(t).norm_sq());
            prop_assert!((q - a0 * a).abs() <= 1e-12 * (a0 * a));
        }
    }

    #[test]
    fn every_distance_profile_gives_the_same_orientation(k in pair()) {
        let make = |d| zero_spin(&PathSpec::Keyframes(k), d);
        let Ok(curve) = make(Distance::Curve) else { return Err(TestCaseError::reject("too close")) };
        for d in [Distance::Linear, Distance::Eased] {
            let other = make(d).unwrap();
            for i in 0..=16 {
                let t = i as f64 / 16.0;
                let (a, b) = (curve.pose(t), other.pose(t));
                prop_assert!(a.orientation.dot(b.orientation).abs() > 1.0 - 1e-15);
                prop_assert!((a.position.normalize() - b.position.normalize()).length() < FRAME_TOL);
            }
            prop_assert!((other.position(0.0) - k.start).length() < FRAME_TOL * k.start.length());
            prop_assert!((other.position(1.0) - k.end).length() < FRAME_TOL * k.end.length());
        }
    }
}

/// The ERF spins by an amount of order one on the same paths where the RMDF
/// does not spin at all: the test above would be vacuous otherwise.
#[test]
fn erf_spin_is_of_order_one_where_rmdf_spin_vanishes() {
    let mut ratios = Vec::new();
    let mut seed = 12345u64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    while ratios.len() < 100 {
        let p0 = DVec3::new(next(), next(), next()) * 10.0;
        let p1 = DVec3::new(next(), next(), next()) * 10.0;
        let phi = [next() * 3.0, next() * 3.0, next() * 3.0];
        let s = Segment::new(p0, p1, phi).unwrap();
        if s.closest_approach().1 < 0.1 * p0.length().min(p1.length()) {
            continue;
        }
        let ts = (0..=64).map(|i| i as f64 / 64.0);
        let turn = ts.clone().map(|t| s.view_turn_rate(t)).fold(0.0, f64::max);
        let erf = ts.clone().map(|t| s.erf_spin(t).abs()).fold(0.0, f64::max);
        let rmdf = ts.map(|t| s.rmdf_spin(t).abs()).fold(0.0, f64::max);
        assert!(rmdf < REL_SPIN_TOL * turn);
        ratios.push(erf / turn);
    }
    ratios.sort_by(f64::total_cmp);
    assert!(ratios[50] > 0.1, "median ERF spin / turn rate {}", ratios[50]);
}

/// The thesis' two-keyframe solver: zero spin, both orientations met by the
/// segment's angles.
fn zero_spin(spec: &PathSpec, d: Distance) -> Result<CameraPath, flyby::path::PathError> {
    CameraPath::with_mode(spec, d, flyby::path::OrientationMode::ZeroSpin)
}
