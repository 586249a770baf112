use flyby::path::*;
use glam::DVec3;
fn main() {
    let at = |a: f64, el: f64| {
        DVec3::new(
            a.to_radians().sin() * el.to_radians().cos(),
            el.to_radians().sin(),
            a.to_radians().cos() * el.to_radians().cos(),
        ) * 4.0
    };
    for (a0, e0, a1, e1, r0, r1) in [
        (-50.0, 8.0, 50.0, 8.0, 0.0, 0.0),
        (-50.0, 15.0, 50.0, 15.0, 0.0, 0.0),
        (-50.0, 15.0, 50.0, 15.0, -10.0, 10.0),
        (-50.0, 15.0, 50.0, 15.0, 10.0, -10.0),
        (-50.0, 15.0, 50.0, 15.0, 0.0, -15.0),
        (-50.0, 15.0, 50.0, 15.0, 0.0, 15.0),
    ] {
        let base = KeyframePair {
            start: at(a0, e0),
            end: at(a1, e1),
            start_orientation: Orientation::Roll(f64::to_radians(r0)),
            end_orientation: Orientation::Roll(f64::to_radians(r1)),
            shape: None,
            branch: Branch::Preferred,
        };
        let Ok(path) = CameraPath::new(&PathSpec::Keyframes(base), Distance::Constant) else {
            println!("err");
            continue;
        };
        let s = &path.segment;
        let n = 200;
        let mut miny = 9.0f64;
        let mut maxy = -9.0f64;
        let mut tilt = 0.0f64;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let o = s.position(t).normalize();
            miny = miny.min(o.y);
            maxy = maxy.max(o.y);
            let f = s.rmdf(t);
            let l = level_frame(f.e1).unwrap();
            tilt = tilt.max(l.roll_to(&f).abs());
        }
        println!(
            "{a0},{e0} -> {a1},{e1} roll {r0} {r1}: elev {:.1}..{:.1}, max tilt {:.2}°",
            miny.asin().to_degrees(),
            maxy.asin().to_degrees(),
            tilt.to_degrees()
        );
    }
}
