//! The image-based rotation estimate against known rotations.

use flyby::image_roll::{SIZE, Signature};

/// A textured test picture, turned clockwise on screen by `angle` degrees
/// about its centre: soft blobs of many sizes from a fixed seed, evaluated
/// exactly (no resampling), so that only the estimator is on trial.
fn picture(angle: f64) -> Vec<f32> {
    let mut state = 0x2545f4914f6cdd1du64;
    let mut rand = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let blobs: Vec<[f64; 4]> = (0..60)
        .map(|_| {
            [
                rand() * SIZE as f64,
                rand() * SIZE as f64,
                2.0 + 20.0 * rand(),
                rand() - 0.3,
            ]
        })
        .collect();
    let (s, c) = angle.to_radians().sin_cos();
    let mid = (SIZE as f64 - 1.0) / 2.0;
    (0..SIZE * SIZE)
        .map(|i| {
            // The point of the unturned picture that lands here.
            let (px, py) = ((i % SIZE) as f64 - mid, (i / SIZE) as f64 - mid);
            let (x, y) = (c * px + s * py + mid, -s * px + c * py + mid);
            blobs
                .iter()
                .map(|b| b[3] * (-((x - b[0]).powi(2) + (y - b[1]).powi(2)) / (2.0 * b[2] * b[2])).exp())
                .sum::<f64>() as f32
        })
        .collect()
}

/// Accuracy of the estimate on pictures turned by known angles.
#[test]
fn synthetic_rotations_are_measured_to_a_twentieth_of_a_degree() {
    let reference = Signature::new(&picture(0.0));
    let mut worst: f64 = 0.0;
    for angle in [-10.0, -3.0, -1.0, -0.4, 0.0, 0.15, 0.5, 1.0, 2.5, 7.0, 15.0] {
        let measured = reference.rotation_to(&Signature::new(&picture(angle)));
        eprintln!(
            "turned {angle:6.2}°: measured {measured:8.4}° (error {:+.4}°)",
            measured - angle
        );
        worst = worst.max((measured - angle).abs());
    }
    eprintln!("worst error {worst:.4}°");
    assert!(worst < 0.05, "worst error {worst}°");
}
