//! Datasets as a user makes them: a render with `output.dataset_passes`,
//! then `flyby export --transforms --colmap`. Every file is read back and
//! compared with `flyby path`'s poses and with the rendered masks; where
//! pycolmap is installed, COLMAP's own reader checks the model too.

use crate::common::*;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Shortest round-trip numbers read back as the same f64; what is left
/// is the rounding of the conversions themselves (a product or two).
const POSE_TOLERANCE: f64 = 1e-9;

/// A fly-by of the bunny with a ground, 6 frames at 160×90, rendered with
/// its dataset passes into `DIR/data/images`; returns the scene file.
fn rendered_dataset(dir: &Path) -> PathBuf {
    let text = tiny_scene(&bunny(), 6, "", "directory = \"data/images\"\ndataset_passes = true")
        .replace("width = 64", "width = 160")
        .replace("height = 36", "height = 90");
    let scene = write(dir, "shot.toml", &text);
    let o = flyby(&["render", scene.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    poses_json(&scene, &dir.join("poses.json"));
    scene
}

fn export(scene: &Path, args: &[&str]) -> std::process::Output {
    let mut all = vec!["export", scene.to_str().unwrap()];
    all.extend_from_slice(args);
    flyby(&all)
}

fn poses(dir: &Path) -> Vec<Value> {
    let doc: Value = serde_json::from_slice(&std::fs::read(dir.join("poses.json")).unwrap()).unwrap();
    doc["poses"].as_array().unwrap().clone()
}

/// A 16-bit grey PNG's levels, row-major.
fn grey16(path: &Path) -> (u32, Vec<u16>) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let img = img.as_luma16().expect("16-bit grey").clone();
    (img.width(), img.into_raw())
}

/// The lines of a COLMAP text file that are not comments.
fn data_lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(str::to_owned)
        .collect()
}

fn numbers(line: &str) -> Vec<f64> {
    line.split_whitespace().map(|w| w.parse().unwrap()).collect()
}

#[test]
fn transforms_json_holds_the_poses_the_files_and_the_split() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = rendered_dataset(d);
    let file = d.join("data/transforms.json");
    let o = export(&scene, &["--transforms", file.to_str().unwrap(), "--split", "3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stderr(&o),
        format!("wrote {}\n", file.display()),
        "nothing else is written"
    );
    let doc: Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
    // The pinhole, in Nerfstudio's keys: 160×90 at 40° vertical.
    let f = 45.0 / (20f64).to_radians().tan();
    assert_eq!(doc["camera_model"], "OPENCV");
    for (key, want) in [
        ("fl_x", f),
        ("fl_y", f),
        ("cx", 80.0),
        ("cy", 45.0),
        ("w", 160.0),
        ("h", 90.0),
    ] {
        assert!((doc[key].as_f64().unwrap() - want).abs() < 1e-12, "{key}: {}", doc[key]);
    }
    for key in ["k1", "k2", "p1", "p2"] {
        assert_eq!(doc[key].as_f64(), Some(0.0), "{key}");
    }
    assert!((doc["camera_angle_y"].as_f64().unwrap() - 40f64.to_radians()).abs() < 1e-12);
    // Depth in millimetres of a scene unit, as Nerfstudio assumes by default.
    assert_eq!(doc["depth_unit_scale_factor"].as_f64(), Some(0.001));
    let frames = doc["frames"].as_array().unwrap();
    let poses = poses(d);
    assert_eq!(frames.len(), poses.len());
    for (frame, pose) in frames.iter().zip(&poses) {
        // Camera-to-world, OpenGL axes: flyby's world_from_camera and position, unchanged.
        let m: Vec<Vec<f64>> = frame["transform_matrix"].as_array().unwrap().iter().map(f64s).collect();
        let r: Vec<Vec<f64>> = pose["world_from_camera"].as_array().unwrap().iter().map(f64s).collect();
        let p = f64s(&pose["position"]);
        for row in 0..3 {
            assert_eq!(m[row][..3], r[row][..], "frame {}", pose["frame"]);
            assert_eq!(m[row][3], p[row]);
        }
        assert_eq!(m[3], [0.0, 0.0, 0.0, 1.0]);
        // The files exist where the paths say, relative to the file.
        for key in ["file_path", "depth_file_path", "mask_path"] {
            let rel = frame[key].as_str().unwrap();
            assert!(d.join("data").join(rel).is_file(), "{key} {rel}");
        }
    }
    assert_eq!(frames[4]["file_path"], "images/frame_0004.png");
    assert_eq!(frames[4]["depth_file_path"], "images/depth/frame_0004.png");
    assert_eq!(frames[4]["mask_path"], "images/masks/frame_0004.png");
    let names = |key: &str| -> Vec<String> {
        doc[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap().to_owned())
            .collect()
    };
    assert_eq!(
        names("val_filenames"),
        ["images/frame_0000.png", "images/frame_0003.png"]
    );
    assert_eq!(names("test_filenames"), names("val_filenames"));
    assert_eq!(names("train_filenames").len(), 4);

    // Nerfstudio's own data parser, where it is installed (a large install).
    let Some(python) = python_with(
        "FLYBY_NERFSTUDIO_PYTHON",
        "nerfstudio",
        "dataset::transforms_json_holds_the_poses_the_files_and_the_split",
        "the check with Nerfstudio's data parser",
        "pip install nerfstudio",
    ) else {
        return;
    };
    let o = Command::new(&python)
        .arg(repo().join("tests/interchange/check_nerfstudio.py"))
        .args([&file, &d.join("poses.json")])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", stderr(&o));
    for line in [
        "ok train: 4 frames",
        "ok val: 2 frames",
        "ok train passes",
        "ok splits: 6 frames, each once",
    ] {
        assert!(out.contains(line), "{out}");
    }
}

/// A parsed `images.txt` entry.
struct ColmapImage {
    q: [f64; 4],
    t: [f64; 3],
    name: String,
    /// (x, y, point id)
    points: Vec<(f64, f64, i64)>,
}

fn colmap_images(path: &Path) -> Vec<ColmapImage> {
    let lines = data_lines(path);
    lines
        .chunks(2)
        .map(|pair| {
            let head: Vec<&str> = pair[0].split_whitespace().collect();
            let v: Vec<f64> = head[1..8].iter().map(|w| w.parse().unwrap()).collect();
            let obs = numbers(&pair[1]);
            ColmapImage {
                q: [v[0], v[1], v[2], v[3]],
                t: [v[4], v[5], v[6]],
                name: head[9].to_owned(),
                points: obs.chunks(3).map(|c| (c[0], c[1], c[2] as i64)).collect(),
            }
        })
        .collect()
}

fn rotation_of([w, x, y, z]: [f64; 4]) -> [[f64; 3]; 3] {
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

#[test]
fn the_colmap_model_holds_the_poses_and_tracks_that_land_on_the_object() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = rendered_dataset(d);
    let sparse = d.join("data/sparse/0");
    let transforms = d.join("data/transforms.json");
    let o = export(
        &scene,
        &[
            "--colmap",
            sparse.to_str().unwrap(),
            "--points",
            "3000",
            "--transforms",
            transforms.to_str().unwrap(),
            "--split",
            "3",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // The points also beside transforms.json, for Nerfstudio's splatting.
    let doc: Value = serde_json::from_slice(&std::fs::read(&transforms).unwrap()).unwrap();
    assert_eq!(doc["ply_file_path"], "sparse_pc.ply");
    let ply = std::fs::read_to_string(d.join("data/sparse_pc.ply")).unwrap();
    let vertices: usize = ply
        .lines()
        .find_map(|l| l.strip_prefix("element vertex "))
        .unwrap()
        .parse()
        .unwrap();
    let body: Vec<&str> = ply.lines().skip_while(|l| *l != "end_header").skip(1).collect();
    assert_eq!(vertices, body.len());
    assert_eq!(vertices, data_lines(&sparse.join("points3D.txt")).len());

    let camera = numbers(&data_lines(&sparse.join("cameras.txt"))[0].replace("PINHOLE", "0"));
    let f = 45.0 / (20f64).to_radians().tan();
    assert_eq!(camera[..4], [1.0, 0.0, 160.0, 90.0]);
    assert!((camera[4] - f).abs() < 1e-12 && (camera[5] - f).abs() < 1e-12);
    assert_eq!(camera[6..], [80.0, 45.0]);
    let (fx, cx, cy) = (camera[4], camera[6], camera[7]);

    let images = colmap_images(&sparse.join("images.txt"));
    let poses = poses(d);
    assert_eq!(images.len(), poses.len());
    for (k, (image, pose)) in images.iter().zip(&poses).enumerate() {
        assert_eq!(image.name, format!("frame_{k:04}.png"));
        // World-to-camera in OpenCV axes: R_colmap = diag(1, −1, −1)·Rᵀ.
        let r: Vec<Vec<f64>> = pose["world_from_camera"].as_array().unwrap().iter().map(f64s).collect();
        let rc = rotation_of(image.q);
        let unit: f64 = image.q.iter().map(|c| c * c).sum();
        assert!((unit - 1.0).abs() < POSE_TOLERANCE);
        for row in 0..3 {
            let sign = if row == 0 { 1.0 } else { -1.0 };
            for col in 0..3 {
                assert!(
                    (rc[row][col] - sign * r[col][row]).abs() < POSE_TOLERANCE,
                    "frame {k} R[{row}][{col}]"
                );
            }
        }
        // The camera centre −Rᵀt is flyby's position.
        let p = f64s(&pose["position"]);
        for axis in 0..3 {
            let centre: f64 = -(0..3).map(|row| rc[row][axis] * image.t[row]).sum::<f64>();
            assert!((centre - p[axis]).abs() < POSE_TOLERANCE, "frame {k} centre {axis}");
        }
    }

    // Every observation: the point's projection, inside the object mask,
    // at the depth the depth PNG holds.
    let points = data_lines(&sparse.join("points3D.txt"));
    assert!(points.len() > 1000, "{} of 3000 points seen", points.len());
    let mut observations = 0;
    let mut depth_errors = Vec::new();
    for line in &points {
        let v = numbers(line);
        let (id, x) = (v[0] as i64, [v[1], v[2], v[3]]);
        // The mesh's albedo (the default), sRGB-encoded.
        let grey = f64::from(flyby::output::srgb8(flyby::mesh::DEFAULT_ALBEDO[0]));
        assert_eq!(v[4..7], [grey; 3]);
        assert_eq!(v[7], 0.0, "no reprojection error");
        for pair in v[8..].chunks(2) {
            let (image_id, idx) = (pair[0] as usize, pair[1] as usize);
            let image = &images[image_id - 1];
            let (u, w, pid) = image.points[idx];
            assert_eq!(pid, id);
            let rc = rotation_of(image.q);
            let c: Vec<f64> = (0..3)
                .map(|row| (0..3).map(|col| rc[row][col] * x[col]).sum::<f64>() + image.t[row])
                .collect();
            assert!(c[2] > 0.0);
            let (pu, pv) = (fx * c[0] / c[2] + cx, fx * c[1] / c[2] + cy);
            assert!(
                (pu - u).abs() < 1e-6 && (pv - w).abs() < 1e-6,
                "point {id} in image {image_id}"
            );
            let stem = image.name.trim_end_matches(".png");
            let (width, mask) = grey16(&d.join(format!("data/images/masks/{stem}.png")));
            let pixel = w.floor() as usize * width as usize + u.floor() as usize;
            assert!(
                mask[pixel] > 0,
                "point {id} seen in {} at ({u}, {w}) off the mask",
                image.name
            );
            if mask[pixel] == u16::MAX {
                let (_, depth) = grey16(&d.join(format!("data/images/depth/{stem}.png")));
                depth_errors.push((f64::from(depth[pixel]) * 1e-3 - c[2]).abs() / c[2]);
            }
            observations += 1;
        }
    }
    assert!(observations > 3000, "{observations}");
    // A pixel's depth is the mean over its area; the point is one place in
    // it, so they differ by the surface's slope across a pixel.
    depth_errors.sort_by(f64::total_cmp);
    let median = depth_errors[depth_errors.len() / 2];
    let p95 = depth_errors[depth_errors.len() * 95 / 100];
    assert!(
        median < 0.002 && p95 < 0.01,
        "relative depth error: median {median}, p95 {p95}"
    );

    // COLMAP's own reader, where it is installed.
    let Some(python) = python_with(
        "FLYBY_COLMAP_PYTHON",
        "pycolmap, PIL, numpy",
        "dataset::the_colmap_model_holds_the_poses_and_tracks_that_land_on_the_object",
        "the check with COLMAP's library",
        "pip install pycolmap pillow numpy",
    ) else {
        return;
    };
    let o = Command::new(&python)
        .arg(repo().join("tests/interchange/check_colmap.py"))
        .args([&sparse, &d.join("data/images"), &transforms, &d.join("poses.json")])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", stderr(&o));
    for line in [
        "ok model: 6 images",
        "ok centres",
        "ok tracks",
        "ok transforms.json: 6 frames",
    ] {
        assert!(out.contains(line), "{out}");
    }
    // Nerfstudio's parser loads the points for splatfacto, where it is installed.
    let Some(python) = python_with(
        "FLYBY_NERFSTUDIO_PYTHON",
        "nerfstudio",
        "dataset::the_colmap_model_holds_the_poses_and_tracks_that_land_on_the_object",
        "the point cloud with Nerfstudio's data parser",
        "pip install nerfstudio",
    ) else {
        return;
    };
    let o = Command::new(&python)
        .arg(repo().join("tests/interchange/check_nerfstudio.py"))
        .args([&transforms, &d.join("poses.json")])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", stderr(&o));
    assert!(
        out.contains(&format!("ok train points: {vertices} from sparse_pc.ply")),
        "{out}"
    );
}

#[test]
fn a_missing_pass_is_a_missing_frame_that_resume_renders_again_bit_identically() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let text = tiny_scene(&bunny(), 3, "", "directory = \"out\"\ndataset_passes = true");
    let scene = write(d, "s.toml", &text);
    let o = flyby(&["render", scene.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = d.join("out");
    assert_eq!(
        files(&out.join("depth")),
        ["frame_0000.png", "frame_0001.png", "frame_0002.png"]
    );
    assert_eq!(files(&out.join("masks")), files(&out.join("depth")));
    let mask = out.join("masks/frame_0001.png");
    let before = std::fs::read(&mask).unwrap();
    std::fs::remove_file(&mask).unwrap();
    let o = flyby(&["verify", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("missing: 1"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let o = flyby(&["render", scene.to_str().unwrap(), "--resume", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rendered: Vec<u64> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .filter(|v| v["event"] == "frame")
        .map(|v| v["frame"].as_u64().unwrap())
        .collect();
    assert_eq!(rendered, [1]);
    assert_eq!(std::fs::read(&mask).unwrap(), before);
    let o = flyby(&["verify", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stdout));
}

#[test]
fn export_describes_the_frames_as_rendered_with_the_renders_overrides() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(d, "s.toml", &tiny_scene(&bunny(), 2, "", "directory = \"out\""));
    let s = scene.to_str().unwrap();
    let frames = d.join("data/images");
    let f = frames.to_str().unwrap();
    let o = flyby(&[
        "render",
        s,
        "-q",
        "-o",
        f,
        "--set",
        "output.dataset_passes=true",
        "--set",
        "output.pattern=\"shot_##\"",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let file = d.join("data/transforms.json");
    let o = export(&scene, &["-o", f, "--transforms", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stderr(&o),
        format!(
            "note: as rendered into {f}: --set output.dataset_passes=true --set output.pattern=\"shot_##\"\nwrote {}\n",
            file.display()
        )
    );
    let doc: Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
    let first = &doc["frames"][0];
    assert_eq!(first["file_path"], "images/shot_00.png");
    assert_eq!(first["mask_path"], "images/masks/shot_00.png");
    // The export's own overrides apply after the render's.
    let o = export(
        &scene,
        &[
            "-o",
            f,
            "--transforms",
            file.to_str().unwrap(),
            "--set",
            "output.pattern=\"take_##\"",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
    assert_eq!(doc["frames"][0]["file_path"], "images/take_00.png");
    assert_eq!(doc["frames"][0]["mask_path"], "images/masks/take_00.png");
    // The render's format too: EXR frames are named as such.
    let exr = d.join("exr");
    let e = exr.to_str().unwrap();
    let o = flyby(&["render", s, "-q", "-o", e, "--format", "exr"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = export(&scene, &["-o", e, "--transforms"]);
    assert_eq!(
        stderr(&o),
        format!(
            "note: as rendered into {e}: --format exr\nwrote {e}/transforms.json\nnote: {e}/transforms.json names no depth or mask files: set output.dataset_passes = true in the scene, and render, to have them\n"
        )
    );
    let doc: Value = serde_json::from_slice(&std::fs::read(exr.join("transforms.json")).unwrap()).unwrap();
    assert_eq!(doc["frames"][1]["file_path"], "frame_0001.exr");
}

#[test]
fn a_far_scene_gets_a_coarser_depth_scale_in_its_pngs_and_its_transforms() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // 80 units away: millimetres would not fit in 16 bits.
    let text = tiny_scene(
        &bunny(),
        2,
        "ground = false",
        "directory = \"out\"\ndataset_passes = true",
    )
    .replace("[-3.0176, 0.6946, 2.5321]", "[-60.0, 14.0, 50.0]")
    .replace("[3.0176, 0.6946, 2.5321]", "[60.0, 14.0, 50.0]")
    .replace("fov_y_deg = 40", "fov_y_deg = 3");
    let scene = write(d, "far.toml", &text);
    let o = flyby(&["render", scene.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let file = std::fs::File::open(d.join("out/depth/frame_0000.png")).unwrap();
    let png = png::Decoder::new(std::io::BufReader::new(file)).read_info().unwrap();
    let stated = png
        .info()
        .uncompressed_latin1_text
        .iter()
        .find(|t| t.keyword == "flyby-depth-scale")
        .map(|t| t.text.clone());
    assert_eq!(stated.as_deref(), Some("0.01"));
    let o = export(&scene, &["--transforms"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "note: depth levels are 0.01 scene units (the scene reaches beyond 65.5 units); pass it to Nerfstudio: nerfstudio-data --depth-unit-scale-factor 0.01\n"
        ),
        "{}",
        stderr(&o)
    );
    let doc: Value = serde_json::from_slice(&std::fs::read(d.join("out/transforms.json")).unwrap()).unwrap();
    assert_eq!(doc["depth_unit_scale_factor"].as_f64(), Some(0.01));
    // The object's depth, about 78 units, in centimetres.
    let (_, depth) = grey16(&d.join("out/depth/frame_0000.png"));
    let seen: Vec<u16> = depth.into_iter().filter(|&l| l > 0).collect();
    assert!(!seen.is_empty());
    assert!(
        seen.iter().all(|&l| (7500..8200).contains(&l)),
        "{:?}",
        &seen[..5.min(seen.len())]
    );
}
