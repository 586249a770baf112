//! The image-based rotation estimate against known rotations.

use flyby::image_roll::{Gray, SIZE, Signature};

/// A textured test picture, turned clockwise on screen by `angle` degrees
/// about its centre: soft blobs of many sizes from a fixed seed, evaluated
/// exactly (no resampling), so that only the estimator is on trial.
fn picture(angle: f64) -> Gray {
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
    let pixels = (0..SIZE * SIZE)
        .map(|i| {
            // The point of the unturned picture that lands here.
            let (px, py) = ((i % SIZE) as f64 - mid, (i / SIZE) as f64 - mid);
            let (x, y) = (c * px + s * py + mid, -s * px + c * py + mid);
            blobs
                .iter()
                .map(|b| b[3] * (-((x - b[0]).powi(2) + (y - b[1]).powi(2)) / (2.0 * b[2] * b[2])).exp())
                .sum::<f64>() as f32
        })
        .collect();
    Gray { side: SIZE, pixels }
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

/// Renders of one orbit in `rmdf` and in `level` mode differ only in how
/// the camera turns about its view axis; the images must show the same
/// difference as the poses.
#[test]
fn rendered_rmdf_and_level_frames_differ_by_the_pose_spin() {
    use std::process::Command;
    let dir = tempfile::tempdir().unwrap();
    let mesh = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/meshes/bunny.obj");
    let flyby = |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_flyby")).args(args).output().unwrap();
    let mut spins = Vec::new();
    for mode in ["rmdf", "level"] {
        let scene = dir.path().join(format!("{mode}.toml"));
        std::fs::write(
            &scene,
            format!(
                r#"
[mesh]
path = "{}"
radius = 1.0
[camera]
fov_y_deg = 30
frames = 120
orientation = "{mode}"
[camera.orbit]
radius = 4.0
elevation_deg = 30
keyframes = 6
[render]
width = 512
height = 512
samples = 4
ground = false
[output]
directory = "{mode}"
"#,
                mesh.display()
            ),
        )
        .unwrap();
        let out = flyby(&["render", scene.to_str().unwrap(), "-q", "--frames", "0..6"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let read = |input: &std::path::Path| {
            let out = flyby(&["check-roll", input.to_str().unwrap(), "--json", "--max-spin-deg", "90"]);
            let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            v["frames"]
                .as_array()
                .unwrap()
                .iter()
                .map(|f| f["spin_deg"].as_f64().unwrap())
                .collect::<Vec<f64>>()
        };
        spins.push((read(&dir.path().join(mode)), read(&scene)));
    }
    let ((rmdf_images, rmdf_poses), (level_images, level_poses)) = (&spins[0], &spins[1]);
    assert_eq!(rmdf_images.len(), 6);
    for i in 1..6 {
        let from_images = level_images[i] - rmdf_images[i];
        let from_poses = level_poses[i] - rmdf_poses[i];
        eprintln!("frame {i}: images {from_images:.4}°, poses {from_poses:.4}°");
        // Level spins by Δλ·sin 30° = 1.5° a frame here.
        assert!(from_poses.abs() > 1.0, "{from_poses}");
        assert!(
            (from_images - from_poses).abs() < 0.1,
            "frame {i}: images {from_images}°, poses {from_poses}°"
        );
    }
}
