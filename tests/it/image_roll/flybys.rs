//! Moving cameras: the spins the images give against the poses'.

use super::spins;
use crate::common;
use common::{flyby, repo, stderr};
use std::path::Path;
/// Renders of one orbit in `rmdf` and in `level` mode differ only in how
/// the camera turns about its view axis: the images tell them apart, each
/// within 0.5° of its poses (the precision of spins of a moving camera
/// from images is far from the planted turns'; docs/roll.md's fly-by table).
#[test]
fn rendered_rmdf_and_level_frames_read_as_their_poses() {
    use std::process::Command;
    let dir = tempfile::tempdir().unwrap();
    let mesh = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/meshes/bunny.obj");
    let flyby = |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_flyby")).args(args).output().unwrap();
    let mut pairs = Vec::new();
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
width = 320
height = 320
samples = 4
ground = false
estimator = "brute-force"
[output]
directory = "{mode}"
"#,
                mesh.display()
            ),
        )
        .unwrap();
        let out = flyby(&["render", scene.to_str().unwrap(), "-q", "--frames", "0..4"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        pairs.push((spins(&dir.path().join(mode)), spins(&scene)));
    }
    let ((rmdf_images, rmdf_poses), (level_images, level_poses)) = (&pairs[0], &pairs[1]);
    assert_eq!(rmdf_images.len(), 4);
    for i in 1..4 {
        eprintln!(
            "frame {i}: rmdf images {:.4}°, poses {:.4}°; level images {:.4}°, poses {:.4}°",
            rmdf_images[i], rmdf_poses[i], level_images[i], level_poses[i]
        );
        // Level spins by Δλ·sin 30° = 1.5° a frame here, the RMDF not at all.
        assert!(level_poses[i] > 1.0 && rmdf_poses[i].abs() < 1e-3);
        // The images tell the two apart, each near its poses.
        assert!(level_images[i] - rmdf_images[i] > 1.0);
        for (images, poses) in [(rmdf_images, rmdf_poses), (level_images, level_poses)] {
            assert!(
                (images[i] - poses[i]).abs() < 0.5,
                "frame {i}: images {}°, poses {}°",
                images[i],
                poses[i]
            );
        }
    }
}

/// A verdict respects the interval: a frame fails `--max-spin-deg` only
/// when its whole interval is beyond it, a frame whose interval straddles
/// it is inconclusive (exit 3, named with a hint), and the JSON carries
/// each frame's interval and method.
/// The bundled scenes rendered at 640×360 and 16 samples, as a user
/// renders them: the spin per frame from the images against the poses'
/// (docs/roll.md's fly-by table, and the calibration set of the interval of
/// spins from point tracks).
#[test]
#[ignore = "long: run with --release --ignored --nocapture"]
fn image_spins_against_poses_on_the_bundled_scenes() {
    eprintln!(
        "{:<18} {:>6} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8} from camera / picture / unchecked",
        "scene", "frames", "worst °", "rms °", "total °", "poses °", "mean ± °", "covered"
    );
    let mut ratios = Vec::new();
    for scene in ["bunny.toml", "dragon.toml", "bunny_orbit.toml"] {
        let dir = tempfile::tempdir().unwrap();
        let file = repo().join("scenes").join(scene);
        let out = dir.path().join("frames");
        let o = flyby(&[
            "render",
            file.to_str().unwrap(),
            "-q",
            "--width",
            "640",
            "--height",
            "360",
            "--samples",
            "16",
            "--set",
            "render.estimator=\"brute-force\"",
            "--output",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let report = |input: &Path| {
            let o = flyby(&["check-roll", input.to_str().unwrap(), "--json", "--max-spin-deg", "90"]);
            assert!(o.status.code().is_some_and(|c| c != 2), "{}", stderr(&o));
            serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
        };
        let (images, poses) = (report(&out), report(&file));
        let (fi, fp) = (
            images["frames"].as_array().unwrap(),
            poses["frames"].as_array().unwrap(),
        );
        assert_eq!(fi.len(), fp.len());
        let (mut worst, mut sq, mut covered, mut camera, mut width) = (0.0f64, 0.0, 0, 0, 0.0);
        let mut unchecked = 0;
        for (i, p) in fi.iter().zip(fp).skip(1) {
            let e = i["spin_deg"].as_f64().unwrap() - p["spin_deg"].as_f64().unwrap();
            let u = i["spin_uncertainty_deg"].as_f64().unwrap();
            worst = worst.max(e.abs());
            sq += e * e;
            width += u;
            covered += usize::from(e.abs() <= u);
            unchecked += usize::from(i["spin_method"] == "picture-unchecked");
            if i["spin_method"] == "camera" {
                camera += 1;
                ratios.push(e.abs() / u);
            }
        }
        let n = (fi.len() - 1) as f64;
        eprintln!(
            "{scene:<18} {:>6} {worst:>9.4} {:>9.4} {:>9.3} {:>9.3} {:>9.4} {:>7.0}% {camera} / {} / {unchecked}",
            fi.len(),
            (sq / n).sqrt(),
            images["summary"]["total_spin_deg"].as_f64().unwrap(),
            poses["summary"]["total_spin_deg"].as_f64().unwrap(),
            width / n,
            100.0 * covered as f64 / n,
            fi.len() - 1 - camera - unchecked,
        );
    }
    ratios.sort_by(f64::total_cmp);
    if !ratios.is_empty() {
        eprintln!(
            "spins from point tracks: {} frames; their intervals scaled by {:.3} would cover 95 %",
            ratios.len(),
            ratios[(0.95 * (ratios.len() - 1) as f64).round() as usize]
        );
    }
}
