//! Invariants of the camera path over random keyframes and angles.

use flyby::math::Frame;
use flyby::path::*;
use glam::DVec3;
use proptest::prelude::*;

/// f64 round-off after a few dozen operations on unit-sized numbers.
const FRAME_TOL: f64 = 1e-12;
/// RMDF spin relative to the view direction's angular speed: zero up to
/// rounding (about 1e-14 here; the bound leaves room for harder inputs).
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
    #![proptest_config(ProptestConfig::with_cases(64))]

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

/// Keyframe layouts a person would draw around a radius-1 object: arcs in
/// front, rising and falling, fly-overs, pull-backs and push-ins, 2 to 8
/// keyframes, level ends or free ones, rolls on some keyframes; from a
/// seeded generator, so that every run checks the same set.
fn drawn_layouts(count: usize, seed: u64) -> Vec<Vec<Keyframe>> {
    let mut state = seed;
    let mut next = move || {
        // xorshift64*: enough for test inputs.
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut range = move |lo: f64, hi: f64| lo + (hi - lo) * next();
    (0..count)
        .map(|_| {
            let n = 2 + (range(0.0, 7.0) as usize).min(6);
            let (mut azimuth, mut elevation, mut r) = (range(-180.0, 180.0), range(-10.0, 60.0), range(2.5, 8.0));
            let sense = if range(0.0, 1.0) < 0.5 { -1.0 } else { 1.0 };
            let push = range(0.0, 1.0) < 0.1;
            let drift = range(-3.0, 3.0);
            (0..n)
                .map(|i| {
                    let (a, e) = (azimuth.to_radians(), elevation.to_radians());
                    let position = DVec3::new(e.cos() * a.sin(), e.sin(), e.cos() * a.cos()) * r;
                    let pick = range(0.0, 1.0);
                    let end = i == 0 || i + 1 == n;
                    let orientation = if pick < 0.2 {
                        Orientation::Roll(range(-20.0, 20.0).to_radians())
                    } else if (!end && pick < 0.6) || (end && pick > 0.9) {
                        Orientation::Free
                    } else {
                        Orientation::LEVEL
                    };
                    if push {
                        // Towards the object along a line a little to one side.
                        r = (r * range(0.5, 0.8)).max(1.5);
                        azimuth += drift;
                    } else {
                        azimuth += sense * range(5.0, 90.0);
                        elevation = (elevation + range(-25.0, 25.0)).clamp(-10.0, 70.0);
                        r = (r * range(-0.4f64, 0.4).exp()).clamp(2.0, 10.0);
                    }
                    Keyframe { position, orientation }
                })
                .collect()
        })
        .collect()
}

/// The promise of issue 25, checked on the path as `flyby path` makes it:
/// the camera stays within the keyframes' elevations and azimuths (2° of
/// slack) and travels at most 1.15× the spherical polyline; the
/// prescribed orientations are met; no kink in the direction of motion.
fn assert_follows_its_keyframes(keys: &[Keyframe], distance: Distance) -> [f64; 4] {
    let spec = PathSpec::Chain(keys.to_vec());
    let path = CameraPath::with_mode(&spec, distance, flyby::path::OrientationMode::Rmdf)
        .unwrap_or_else(|e| panic!("{keys:?}: {e}"));
    let x = path.excursion();
    assert!(x.elevation_excess_deg <= 2.0, "{x:?} for {keys:?}");
    assert!(x.azimuth_overshoot_deg <= 2.0, "{x:?} for {keys:?}");
    assert!(x.length_ratio <= 1.15, "{x:?} for {keys:?}");
    for (k, miss) in path.keyframe_misses() {
        assert!(miss.abs() < 1e-9, "keyframe {k} missed by {miss} for {keys:?}");
    }
    let worst = path.junctions().iter().map(|j| j.kink_deg).fold(0.0, f64::max);
    assert!(worst < 1.0, "kink {worst}° for {keys:?}");
    [x.elevation_excess_deg, x.azimuth_overshoot_deg, x.length_ratio, worst]
}

#[test]
fn drawn_keyframe_layouts_stay_where_their_keyframes_are() {
    use rayon::prelude::*;
    drawn_layouts(32, 25).par_iter().for_each(|keys| {
        assert_follows_its_keyframes(keys, Distance::Smooth);
    });
}

/// The large set: `cargo test --release --test path_properties -- --ignored`.
#[test]
#[ignore]
fn a_thousand_drawn_layouts_stay_where_their_keyframes_are() {
    use rayon::prelude::*;
    let worst = drawn_layouts(1000, 2525)
        .par_iter()
        .map(|keys| assert_follows_its_keyframes(keys, Distance::Smooth))
        .reduce(|| [0.0; 4], |a, b| [0, 1, 2, 3].map(|i| a[i].max(b[i])));
    eprintln!(
        "1000 layouts: elevation excess {:.4}°, azimuth overshoot {:.4}°, length ratio {:.4}, kink {:.4}°",
        worst[0], worst[1], worst[2], worst[3]
    );
}

fn at(x: f64, y: f64, z: f64) -> Keyframe {
    Keyframe {
        position: DVec3::new(x, y, z),
        orientation: Orientation::LEVEL,
    }
}

fn free(mut k: Keyframe) -> Keyframe {
    k.orientation = Orientation::Free;
    k
}

/// The layouts of the issue: each left its keyframes' range before.
#[test]
fn the_reported_layouts_stay_where_their_keyframes_are() {
    let degrees = |a: f64, e: f64, r: f64| {
        let (a, e) = (a.to_radians(), e.to_radians());
        at(r * e.cos() * a.sin(), r * e.sin(), r * e.cos() * a.cos())
    };
    let mut rolled = free(at(0.0, 3.5, 8.6));
    rolled.orientation = Orientation::Roll(15f64.to_radians());
    let semicircle: Vec<Keyframe> = [-80.0, -40.0, 0.0, 40.0, 80.0]
        .iter()
        .enumerate()
        .map(|(i, &a)| {
            if i == 0 || i == 4 {
                degrees(a, 10.0, 4.0)
            } else {
                free(degrees(a, 10.0, 4.0))
            }
        })
        .collect();
    let layouts = vec![
        vec![at(-7.0, 2.0, 5.0), free(at(0.0, 2.0, 8.6)), at(7.0, 2.0, 5.0)],
        vec![at(-7.0, 2.0, 5.0), rolled, at(7.0, 2.0, 5.0)],
        vec![at(-6.0, 3.0, 5.0), at(6.0, 3.0, 5.0)],
        semicircle,
        vec![at(1.0, 1.0, 6.0), at(0.5, 0.6, 3.0)],
        vec![at(0.3, 0.5, 2.5), at(1.0, 1.5, 7.0)],
        vec![at(-4.0, 1.0, 3.0), free(at(0.0, 4.5, 0.5)), at(4.0, 1.0, -3.0)],
        vec![at(-4.0, 0.3, 3.0), free(at(0.0, 1.5, 4.5)), at(4.0, 3.0, 2.0)],
    ];
    for keys in &layouts {
        let [e, a, l, k] = assert_follows_its_keyframes(keys, Distance::Smooth);
        eprintln!("elevation excess {e:.4}°, azimuth overshoot {a:.4}°, length ratio {l:.4}, kink {k:.4}°");
    }
    // The first: level all the way (the arc is a circle of latitude, where
    // the roll the ends need is the level camera's own).
    let path = CameraPath::new(&PathSpec::Chain(layouts[0].clone()), Distance::Smooth).unwrap();
    for i in 0..=100 {
        let tilt = flyby::roll::tilt(path.pose(i as f64 / 100.0).orientation).to_degrees();
        assert!(tilt.abs() < 0.1, "tilt {tilt}° at {i}");
    }
}

#[test]
fn the_bundled_scenes_stay_where_their_keyframes_are() {
    for name in ["bunny.toml", "dragon.toml", "bunny_orbit.toml"] {
        let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(name);
        let (_, path) = flyby::scene::Scene::load(&file).unwrap_or_else(|e| panic!("{e}"));
        let x = path.excursion();
        assert!(
            x.elevation_excess_deg <= 2.0 && x.azimuth_overshoot_deg <= 2.0 && x.length_ratio <= 1.15,
            "{name}: {x:?}"
        );
    }
}

/// A loop of keyframes that ends where it starts closes without a seam: no
/// kink in the direction of motion and no roll where it closes.
#[test]
fn a_keyframe_loop_closes_smoothly() {
    let keys = vec![
        at(0.0, 1.5, 4.0),
        free(at(4.0, 2.5, 0.0)),
        free(at(0.0, 1.5, -4.0)),
        free(at(-4.0, 0.5, 0.0)),
        at(0.0, 1.5, 4.0),
    ];
    let path = CameraPath::new(&PathSpec::Chain(keys), Distance::Smooth).unwrap();
    assert!(path.is_closed());
    let seam = path.junctions().last().copied().unwrap();
    assert_eq!((seam.keyframe, seam.t), (Some(4), 1.0));
    assert!(seam.kink_deg < 0.01, "{seam:?}");
    assert!(path.net_roll().abs() < 1e-9, "{}", path.net_roll());
}

/// A push-in on the P-curve's own distance goes straight in, nearer all the
/// way; a closed loop whose first keyframe is free still closes in
/// `rmdf-closed`.
#[test]
fn push_ins_go_straight_in_and_free_loops_close() {
    let keys = vec![at(1.0, 1.0, 6.0), at(0.5, 0.5, 3.0)];
    let path = CameraPath::new(&PathSpec::Chain(keys), Distance::Curve).unwrap();
    let mut last = f64::INFINITY;
    for i in 0..=100 {
        let p = path.position(i as f64 / 100.0);
        assert!(p.length() <= last + 1e-12, "moves away at {i}");
        assert!(p.normalize().angle_between(DVec3::new(1.0, 1.0, 6.0).normalize()) < 1e-9);
        last = p.length();
    }
    let keys = vec![
        free(at(0.0, 1.5, 4.0)),
        free(at(4.0, 1.5, 0.0)),
        free(at(0.0, 1.5, -4.0)),
        free(at(-4.0, 1.5, 0.0)),
        free(at(0.0, 1.5, 4.0)),
    ];
    let path = CameraPath::with_mode(
        &PathSpec::Chain(keys),
        Distance::Smooth,
        flyby::path::OrientationMode::RmdfClosed,
    )
    .unwrap();
    assert!(path.net_roll().abs() < 1e-9, "{}", path.net_roll());
}
