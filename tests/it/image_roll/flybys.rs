//! Moving cameras: the spins the images give against the poses'.

use super::check_roll_frames;
use crate::common;
use common::{flyby, repo, stderr};
use std::path::Path;
/// Renders of one orbit in `rmdf` and in `level` mode differ only in how
/// the camera turns about its view axis. Rendered as EXR (with depth) the
/// images tell them apart as the poses do: each spin within 0.06° of the
/// poses' and all but one within its 95 % interval (16 samples, 256×256),
/// the tilt from the ground within 0.01°; so a level check passes the level
/// orbit and fails the other, naming the tilt. As PNG with the dataset passes' depth PNGs the
/// spins come from the depth too.
#[test]
fn rendered_rmdf_and_level_frames_read_as_their_poses() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = repo().join("scenes/meshes/bunny.obj");
    let mut runs = Vec::new();
    // Spins outside their 95 % interval, of the 6 measured.
    let mut outside = 0;
    for (mode, format) in [("rmdf", "exr"), ("level", "exr"), ("level", "png")] {
        let scene = dir.path().join(format!("{mode}-{format}.toml"));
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
width = 256
height = 256
samples = 16
estimator = "brute-force"
[output]
directory = "{mode}-{format}"
format = "{format}"
dataset_passes = {}
"#,
                mesh.display(),
                format == "png"
            ),
        )
        .unwrap();
        let out = flyby(&["render", scene.to_str().unwrap(), "-q", "--frames", "0..3"]);
        assert!(out.status.success(), "{}", stderr(&out));
        let frames = dir.path().join(format!("{mode}-{format}"));
        let (images, poses) = (check_roll_frames(&frames), check_roll_frames(&scene));
        for i in 0..3 {
            let (im, po) = (&images[i], &poses[i]);
            let (tilt_i, tilt_p) = (im["tilt_deg"].as_f64().unwrap(), po["tilt_deg"].as_f64().unwrap());
            assert!(
                (tilt_i - tilt_p).abs() < 0.01,
                "{mode} {format} frame {i}: tilt {tilt_i}°, poses {tilt_p}°"
            );
            if i == 0 {
                continue;
            }
            let (s_i, s_p, u) = (
                im["spin_deg"].as_f64().unwrap(),
                po["spin_deg"].as_f64().unwrap(),
                im["spin_uncertainty_deg"].as_f64().unwrap(),
            );
            eprintln!(
                "{mode} {format} frame {i}: images {s_i:.4}° ± {u:.4}°, poses {s_p:.4}°, tilt {tilt_i:.4}° / {tilt_p:.4}°"
            );
            assert_eq!(im["spin_method"], "depth", "{mode} {format} frame {i}");
            assert!(
                (s_i - s_p).abs() < 0.06,
                "{mode} {format} frame {i}: {s_i}° ± {u}°, poses {s_p}°"
            );
            outside += usize::from((s_i - s_p).abs() > u);
        }
        runs.push((mode, format, frames, poses));
    }
    assert!(outside <= 1, "{outside} of 6 spins outside their interval");
    // At the default thresholds the rmdf render's frames are judged by the
    // scene's promise, as its poses are: the spin beyond what the path
    // means to turn, which is the poses' intended spin.
    let o = flyby(&["check-roll", runs[0].2.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stdout));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    judged_as(&report, "least-spin");
    for (im, po) in report["frames"]
        .as_array()
        .unwrap()
        .iter()
        .zip(runs[0].3.as_array().unwrap())
    {
        let (a, b) = (
            im["intended_spin_deg"].as_f64().unwrap(),
            po["intended_spin_deg"].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-9, "intended {a}° against the poses' {b}°");
    }
    // A field of view that contradicts the render's record is used, with a word.
    let o = flyby(&["check-roll", runs[0].2.to_str().unwrap(), "--json", "--fov-y-deg", "40"]);
    assert!(
        stderr(&o).contains("warning: --fov-y-deg 40 (a vertical field of view of 40°) overrides the 30° that"),
        "{}",
        stderr(&o)
    );
    // Level spins by Δλ·sin 30° = 1.5° a frame here, the RMDF not at all,
    // while its horizon tilts by as much.
    assert!(
        runs[1].3[1]["spin_deg"].as_f64().unwrap() > 1.0 && runs[0].3[1]["spin_deg"].as_f64().unwrap().abs() < 1e-3
    );
    // A level check of the images: the level orbit passes, the other fails on its tilt.
    let level_check = |frames: &Path| {
        flyby(&[
            "check-roll",
            frames.to_str().unwrap(),
            "--max-spin-deg",
            "90",
            "--max-tilt-deg",
            "0.1",
        ])
    };
    // Without its depth a level render's horizon cannot be read: its
    // frames are held to the turn the poses make, not to none.
    let bare = dir.path().join("level-png-bare");
    std::fs::create_dir(&bare).unwrap();
    for entry in std::fs::read_dir(&runs[2].2).unwrap() {
        let path = entry.unwrap().path();
        if path.is_file() {
            std::fs::copy(&path, bare.join(path.file_name().unwrap())).unwrap();
        }
    }
    let o = flyby(&["check-roll", bare.to_str().unwrap(), "--json"]);
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    judged_as(&report, "path-spin");
    for (im, po) in report["frames"]
        .as_array()
        .unwrap()
        .iter()
        .zip(runs[2].3.as_array().unwrap())
        .skip(1)
    {
        let (intended, spin) = (
            im["intended_spin_deg"].as_f64().unwrap(),
            po["spin_deg"].as_f64().unwrap(),
        );
        assert!(
            (intended - spin).abs() < 1e-9,
            "intended {intended}° against the poses' {spin}°"
        );
    }
    // Passed or inconclusive (exit 3, a straddling interval): not failed.
    assert!(
        matches!(o.status.code(), Some(0 | 3)),
        "{:?}: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout)
    );
    let pass = level_check(&runs[1].2);
    assert_eq!(pass.status.code(), Some(0), "{}", String::from_utf8_lossy(&pass.stdout));
    let fail = level_check(&runs[0].2);
    assert_eq!(fail.status.code(), Some(1));
    let text = String::from_utf8_lossy(&fail.stdout);
    assert!(
        text.contains("FAIL: tilt") && text.contains("exceeds 0.100000°"),
        "{text}"
    );
}

/// Frames without depth of a moving camera over a detailed surface: the
/// dragon's fly-by, where the picture turns by parallax as much as by the
/// camera (0.3° a frame more at 320×180, where too few corners are
/// followed). From point tracks adjusted over the frames beside each pair,
/// every spin is the camera's: within 0.05° of the poses' and all but one
/// within its 95 % interval, at 640×360 and 16 samples (errors of up to
/// 0.022° measured).
#[test]
fn png_frames_of_a_moving_camera_read_as_the_cameras_turn_not_the_pictures() {
    let dir = tempfile::tempdir().unwrap();
    let scene = repo().join("scenes/dragon.toml");
    let out = dir.path().join("frames");
    let first = 20;
    let o = flyby(&[
        "render",
        scene.to_str().unwrap(),
        "-q",
        "--frames",
        &format!("{first}..{}", first + 10),
        "--width",
        "640",
        "--height",
        "360",
        "--set",
        "render.estimator=\"brute-force\"",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (images, poses) = (check_roll_frames(&out), check_roll_frames(&scene));
    let images = images.as_array().unwrap();
    assert_eq!(images.len(), 10);
    let mut outside = 0;
    // The first frame has no turn to measure; the folder's k-th frame is
    // the scene's frame `first + k`.
    for (k, im) in images.iter().enumerate().skip(1) {
        let po = &poses[first + k];
        let (s_i, s_p, u) = (
            im["spin_deg"].as_f64().unwrap(),
            po["spin_deg"].as_f64().unwrap(),
            im["spin_uncertainty_deg"].as_f64().unwrap(),
        );
        eprintln!("frame {}: images {s_i:.4}° ± {u:.4}°, poses {s_p:.4}°", first + k);
        // The frames keep the numbers of their files.
        assert_eq!(im["frame"], first + k);
        assert_eq!(im["spin_method"], "camera", "frame {}", first + k);
        assert!(
            (s_i - s_p).abs() < 0.05,
            "frame {}: {s_i}° ± {u}°, poses {s_p}°",
            first + k
        );
        outside += usize::from((s_i - s_p).abs() > u);
    }
    assert!(outside <= 1, "{outside} of 9 spins outside their interval");
    // Without frame 25 the next frame's spin is the turn over the gap, and
    // the path means its poses' twist over it: both steps' intent but for
    // the third-order term by which twists of long steps do not add up.
    // Frames 24 and 26 with the render's manifest are enough (and quick).
    let gap = dir.path().join("gap");
    std::fs::create_dir(&gap).unwrap();
    for name in ["manifest.json", "dragon_0024.png", "dragon_0026.png"] {
        std::fs::copy(out.join(name), gap.join(name)).unwrap();
    }
    let o = flyby(&[
        "check-roll",
        gap.to_str().unwrap(),
        "--json",
        "--max-extra-spin-deg",
        "90",
    ]);
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let after = &report["frames"][1];
    assert_eq!(after["frame"], 26);
    let both = poses[25]["intended_spin_deg"].as_f64().unwrap() + poses[26]["intended_spin_deg"].as_f64().unwrap();
    let over_gap = pose_twist_deg(&scene, 24, 26);
    let intended = after["intended_spin_deg"].as_f64().unwrap();
    assert!(
        (intended - over_gap).abs() < 1e-6,
        "{after}: the poses twist {over_gap}°"
    );
    assert!((intended - both).abs() < 1e-3, "{after}: the steps intend {both}°");
    let o = flyby(&["check-roll", gap.to_str().unwrap(), "--max-extra-spin-deg", "90"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains(
            "note: the frame numbers skip 25 (not in the folder); the spin of the frame after a gap is the turn over it"
        ),
        "{text}"
    );
}

/// Small, grainy frames with depth where a weak parallax pulls the whole
/// picture's turn: a newcomer's own mesh (three coloured parts,
/// tests/data/parts.obj.gz) and keyframes, 320×180 at 4 samples, frames
/// 75–80 of 96. The picture read −0.42° where the camera turned −0.07°, a
/// false FAIL at the default 0.1° of extra spin; now the depth's moving
/// fit answers, nothing fails, and every spin's interval holds the pose's.
#[test]
fn a_weak_parallax_in_small_grainy_frames_with_depth_fails_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("parts.toml");
    std::fs::write(
        &scene,
        format!(
            "[mesh]\npath = \"{}\"\n[camera]\nframes = 96\nfov_y_deg = 45\n\
             [[camera.keyframe]]\nposition = [9.0, 3.0, 3.0]\n\
             [[camera.keyframe]]\nposition = [6.0, -0.6, -1.0]\n\
             [[camera.keyframe]]\nposition = [7.0, 0.2, -4.0]\nroll_deg = 8\n\
             [[camera.keyframe]]\nposition = [30.0, 10.0, -12.0]\n\
             [render]\nwidth = 320\nheight = 180\nsamples = 4\n[output]\ndataset_passes = true\n",
            repo().join("tests/data/parts.obj.gz").display()
        ),
    )
    .unwrap();
    let o = flyby(&["render", scene.to_str().unwrap(), "-q", "--frames", "75..=80"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = flyby(&["check-roll", dir.path().join("out").to_str().unwrap(), "--json"]);
    assert_ne!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stdout));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for f in report["frames"].as_array().unwrap().iter().skip(1) {
        let (spin, interval, intended) = (
            f["spin_deg"].as_f64().unwrap(),
            f["spin_uncertainty_deg"].as_f64().unwrap(),
            f["intended_spin_deg"].as_f64().unwrap(),
        );
        assert!((spin - intended).abs() <= interval, "{f}");
        assert_eq!(f["spin_method"], "depth", "{f}");
    }
}

/// A bumpy torus (not a bundled mesh): shading detail all over, as a
/// user's own mesh has.
fn bumpy_torus(dir: &Path) -> std::path::PathBuf {
    let (n, m) = (160, 64);
    let mut obj = String::new();
    for i in 0..n {
        for j in 0..m {
            let (u, v) = (
                i as f64 / n as f64 * std::f64::consts::TAU,
                j as f64 / m as f64 * std::f64::consts::TAU,
            );
            let r = 0.35 + 0.03 * (7.0 * u).sin() * (5.0 * v).cos() + 0.015 * (23.0 * u + 11.0 * v).sin();
            let (x, y, z) = (
                (1.0 + r * v.cos()) * u.cos(),
                r * v.sin(),
                (1.0 + r * v.cos()) * u.sin(),
            );
            obj.push_str(&format!("v {x} {y} {z}\n"));
        }
    }
    for i in 0..n {
        for j in 0..m {
            let k = |a: usize, b: usize| (a % n) * m + (b % m) + 1;
            obj.push_str(&format!("f {} {} {}\n", k(i, j), k(i + 1, j), k(i + 1, j + 1)));
            obj.push_str(&format!("f {} {} {}\n", k(i, j), k(i + 1, j + 1), k(i, j + 1)));
        }
    }
    let file = dir.join("torus.obj");
    std::fs::write(&file, obj).unwrap();
    file
}

/// Fly-bys of a mesh that is not bundled: a keyframe chain with a roll
/// planted on one keyframe, and orbits low and high, level and not.
fn own_flybys(dir: &Path) -> Vec<(String, std::path::PathBuf)> {
    let mesh = bumpy_torus(dir);
    let head = |frames: usize, orientation: &str| {
        format!(
            "[mesh]\npath = \"{}\"\nradius = 1.0\ncolor = [0.6, 0.55, 0.5]\n[camera]\nfov_y_deg = 36\nframes = {frames}\norientation = \"{orientation}\"\n",
            mesh.display()
        )
    };
    let tail = "[render]\nwidth = 640\nheight = 360\nsamples = 16\n[[render.light]]\ndirection = [-0.5, 1.0, 0.6]\nintensity = 2.2\nangle_deg = 5\n";
    let scenes = [
        (
            "torus chain, roll 6° at key 2",
            format!(
                "{}{}{tail}",
                head(48, "rmdf"),
                "[[camera.keyframe]]\nposition = [-3.2, 0.8, 2.0]\n[[camera.keyframe]]\nposition = [0.5, 2.2, 3.4]\n\
                 [[camera.keyframe]]\nposition = [3.4, 1.2, 0.8]\nroll_deg = 6\n[[camera.keyframe]]\nposition = [2.0, 0.6, -3.0]\n"
            ),
        ),
        (
            "torus orbit 10°, level",
            format!(
                "{}[camera.orbit]\nradius = 4.2\nelevation_deg = 10\nkeyframes = 6\n{tail}",
                head(48, "level")
            ),
        ),
        (
            "torus orbit 55°, rmdf",
            format!(
                "{}[camera.orbit]\nradius = 4.2\nelevation_deg = 55\nkeyframes = 6\n{tail}",
                head(48, "rmdf")
            ),
        ),
    ];
    scenes
        .iter()
        .enumerate()
        .map(|(k, (name, text))| {
            let file = dir.join(format!("own_{k}.toml"));
            std::fs::write(&file, text).unwrap();
            (name.to_string(), file)
        })
        .collect()
}

/// The bundled scenes and fly-bys of a mesh of our own, rendered at
/// 640×360 and 16 samples as a user renders them, as EXR (whose depth the
/// images are aligned with) and as PNG (point tracks): the spin per frame
/// and the horizon's tilt from the images against the poses'
/// (docs/roll.md's fly-by table; the calibration set of the intervals of
/// spins of a moving camera).
#[test]
#[ignore = "long: run with --release --ignored --nocapture"]
fn image_spins_against_poses_on_the_bundled_scenes() {
    eprintln!(
        "{:<30} {:>4} {:>6} {:>8} {:>8} {:>9} {:>9} {:>8} {:>8} {:>9}  methods",
        "scene", "as", "frames", "worst °", "rms °", "total °", "poses °", "mean ± °", "covered", "tilt err°"
    );
    let dir = tempfile::tempdir().unwrap();
    let mut scenes: Vec<(String, std::path::PathBuf)> = ["bunny.toml", "dragon.toml", "bunny_orbit.toml"]
        .iter()
        .map(|s| (s.to_string(), repo().join("scenes").join(s)))
        .collect();
    scenes.extend(own_flybys(dir.path()));
    let mut ratios: Vec<(String, f64)> = Vec::new();
    // FLYBY_TABLE_FORMATS=exr (or png) makes only those rows;
    // FLYBY_TABLE_ESTIMATOR=brute-force renders grainy frames, with
    // independent noise in each, instead of the default's.
    let formats = std::env::var("FLYBY_TABLE_FORMATS").unwrap_or_else(|_| "exr,png".into());
    let estimator = std::env::var("FLYBY_TABLE_ESTIMATOR").unwrap_or_else(|_| "cached".into());
    for (name, file) in &scenes {
        for format in formats.split(',') {
            let out = dir
                .path()
                .join(format!("frames-{}-{format}", name.replace([' ', '°', ',', '.'], "_")));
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
                &format!("render.estimator=\"{estimator}\""),
                "--set",
                &format!("output.format=\"{format}\""),
                "--output",
                out.to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{}", stderr(&o));
            let report = |input: &Path| {
                let o = flyby(&["check-roll", input.to_str().unwrap(), "--json", "--max-spin-deg", "90"]);
                assert!(o.status.code().is_some_and(|c| c != 2), "{}", stderr(&o));
                serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
            };
            let (images, poses) = (report(&out), report(file));
            let (fi, fp) = (
                images["frames"].as_array().unwrap(),
                poses["frames"].as_array().unwrap(),
            );
            assert_eq!(fi.len(), fp.len());
            let (mut worst, mut sq, mut covered, mut width) = (0.0f64, 0.0, 0, 0.0);
            let mut tilt_err: Option<f64> = None;
            let mut methods: Vec<(String, usize)> = Vec::new();
            for (k, (i, p)) in fi.iter().zip(fp).enumerate() {
                if let (Some(a), Some(b)) = (i["tilt_deg"].as_f64(), p["tilt_deg"].as_f64()) {
                    tilt_err = Some(tilt_err.unwrap_or(0.0).max((a - b).abs()));
                }
                if k == 0 {
                    continue;
                }
                let e = i["spin_deg"].as_f64().unwrap() - p["spin_deg"].as_f64().unwrap();
                let u = i["spin_uncertainty_deg"].as_f64().unwrap();
                worst = worst.max(e.abs());
                sq += e * e;
                width += u;
                covered += usize::from(e.abs() <= u);
                let method = i["spin_method"].as_str().unwrap().to_string();
                ratios.push((method.clone(), e.abs() / u));
                match methods.iter_mut().find(|(m, _)| *m == method) {
                    Some((_, c)) => *c += 1,
                    None => methods.push((method, 1)),
                }
            }
            let n = (fi.len() - 1) as f64;
            eprintln!(
                "{name:<30} {format:>4} {:>6} {worst:>8.4} {:>8.4} {:>9.3} {:>9.3} {:>8.4} {:>7.0}% {:>9}  {}",
                fi.len(),
                (sq / n).sqrt(),
                images["summary"]["total_spin_deg"].as_f64().unwrap(),
                poses["summary"]["total_spin_deg"].as_f64().unwrap(),
                width / n,
                100.0 * covered as f64 / n,
                tilt_err.map_or("-".to_string(), |t| format!("{t:.4}")),
                methods
                    .iter()
                    .map(|(m, c)| format!("{m} {c}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
    }
    for method in ["depth", "camera"] {
        let mut r: Vec<f64> = ratios.iter().filter(|(m, _)| m == method).map(|(_, r)| *r).collect();
        r.sort_by(f64::total_cmp);
        if !r.is_empty() {
            eprintln!(
                "{method}: {} frames; their intervals scaled by {:.3} would cover 95 %",
                r.len(),
                r[(0.95 * (r.len() - 1) as f64).round() as usize]
            );
        }
    }
}

/// The twist about the view axis from `scene`'s frame `a` to frame `b`
/// (degrees), from the poses `flyby path` writes.
fn pose_twist_deg(scene: &Path, a: usize, b: usize) -> f64 {
    let o = flyby(&["path", scene.to_str().unwrap(), "--json", "-", "--csv", "/dev/null"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let poses: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rotation = |i: usize| {
        let m = &poses["poses"][i]["world_from_camera"];
        let at = |r: usize, c: usize| m[r][c].as_f64().unwrap();
        let columns = [0, 1, 2].map(|c| glam::DVec3::new(at(0, c), at(1, c), at(2, c)));
        glam::DQuat::from_mat3(&glam::DMat3::from_cols(columns[0], columns[1], columns[2]))
    };
    let rel = rotation(a).inverse() * rotation(b);
    (2.0 * rel.z.atan2(rel.w)).to_degrees()
}

/// A smooth mesh's orbit sampled by 12 frames, as PNG: 30° of orbit a
/// step leaves too few point tracks to tell the camera's turn from
/// parallax, so the picture's turn, far from the poses', is reported as
/// unchecked: wholly past the threshold, yet inconclusive, never a failure.
#[test]
fn far_apart_frames_of_a_smooth_orbit_are_unchecked_not_failed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frames");
    let scene = repo().join("scenes/bunny_orbit.toml");
    let o = flyby(&[
        "render",
        scene.to_str().unwrap(),
        "-q",
        "--set",
        "camera.frames=12",
        "--frames",
        "0..3",
        "--width",
        "320",
        "--height",
        "180",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = flyby(&["check-roll", out.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(3), "{text}");
    assert!(text.contains("note: 2 frames are \"picture-unchecked\""), "{text}");
    // The total's interval does not hide that its spins may hold parallax.
    assert!(
        text.contains("° (parallax aside: 2 of its spins may include it); tilt"),
        "{text}"
    );
    assert!(
        text.contains("is wholly past") && text.contains("(but may include parallax)"),
        "{text}"
    );
    assert!(!text.contains("FAIL"), "{text}");
}

/// A render's frames judged by `promise` at the images' default: their
/// spin beyond the path's turn, up to 0.1° a frame, the spin itself not.
fn judged_as(report: &serde_json::Value, promise: &str) {
    assert_eq!(report["promise"], promise, "{report}");
    assert_eq!(report["thresholds"]["max_extra_spin_deg"], 0.1);
    assert!(report["thresholds"]["max_spin_deg"].is_null());
}
