//! How an orbit's deviation, kinks and loop roll converge as keyframes are
//! added: `cargo run --release --example orbit_convergence`.

use flyby::path::{CameraPath, Distance, Orbit, OrientationMode, PathSpec};

fn main() {
    println!("elevation keyframes  max deviation°  max kink°   net roll°  -360°·sin e  solve ms");
    for elevation in [0.0f64, 20.0, 45.0] {
        for keyframes in [3, 4, 6, 8, 12, 16, 32] {
            let orbit = Orbit {
                radius: 4.0,
                start_elevation: elevation.to_radians(),
                end_elevation: elevation.to_radians(),
                start_azimuth: 0.0,
                sweep: std::f64::consts::TAU,
                keyframes,
            };
            let start = std::time::Instant::now();
            let path = CameraPath::with_mode(
                &PathSpec::Chain(orbit.keyframes()),
                Distance::Constant,
                OrientationMode::Rmdf,
            )
            .expect("orbits solve");
            let ms = start.elapsed().as_secs_f64() * 1e3;
            let kink = path.junctions().iter().map(|j| j.kink_deg).fold(0.0, f64::max);
            let expected = flyby::roll::wrap(-std::f64::consts::TAU * elevation.to_radians().sin()).to_degrees();
            println!(
                "{elevation:>9} {keyframes:>9} {:>15.5} {kink:>10.2e} {:>11.5} {expected:>12.5} {ms:>9.0}",
                orbit.deviation(&path).max_angle_deg,
                path.net_roll().to_degrees()
            );
        }
    }
}
