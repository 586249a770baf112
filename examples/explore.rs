use flyby::path::*;
use glam::DVec3;
fn main() {
    for (p0, p1) in [
        (DVec3::new(0.0, 1.0, 3.0), DVec3::new(3.0, 1.0, 0.0)),
        (DVec3::new(0.0, 1.0, 3.0), DVec3::new(0.0, 1.0, -3.0)),
        (DVec3::new(1.0, 2.0, 10.0), DVec3::new(10.0, 5.0, 0.0)),
    ] {
        for branch in [Branch::Preferred, Branch::Alternate] {
            let spec = PathSpec::Keyframes(KeyframePair {
                start: p0,
                end: p1,
                start_orientation: Orientation::LEVEL,
                end_orientation: Orientation::LEVEL,
                shape: None,
                branch,
            });
            let t0 = std::time::Instant::now();
            match CameraPath::new(&spec, Distance::Curve) {
                Ok(path) => {
                    let s = &path.segment;
                    let lev1 = level_frame(s.rmdf(1.0).e1).unwrap();
                    let lev0 = level_frame(s.rmdf(0.0).e1).unwrap();
                    let ds: Vec<String> = (0..=8)
                        .map(|i| format!("{:.2}", s.distance(i as f64 / 8.0)))
                        .collect();
                    println!(
                        "{branch:?} branches {} phi {:?} roll0 {:.2e} roll1 {:.2e} closest {:?} dist {:?} {:?}",
                        path.branches,
                        s.phi,
                        s.rmdf(0.0).roll_to(&lev0),
                        s.rmdf(1.0).roll_to(&lev1),
                        s.closest_approach(),
                        ds,
                        t0.elapsed()
                    );
                }
                Err(e) => println!("{branch:?}: {e}"),
            }
        }
    }
}
