//! Turntables as a user writes them: three lines, `mesh.up`, `flyby new`,
//! and what `check-roll` says of them.

use super::common::*;
use std::path::Path;

/// The poses' (world-from-camera) rotation matrices and positions.
fn poses(scene: &Path) -> Vec<([f64; 3], [[f64; 3]; 3])> {
    let o = flyby(&["path", scene.to_str().unwrap(), "--json", "-"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    doc["poses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let v = |x: &serde_json::Value| x.as_f64().unwrap();
            let pos = p["position"].as_array().unwrap();
            let m = p["world_from_camera"].as_array().unwrap();
            (
                [v(&pos[0]), v(&pos[1]), v(&pos[2])],
                [0, 1, 2].map(|r| [0, 1, 2].map(|c| v(&m[r][c]))),
            )
        })
        .collect()
}

#[test]
fn a_three_line_turntable_is_level_closed_fitted_and_in_frame() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!("[mesh]\npath = \"{}\"\n[camera.orbit]\n", bunny().display());
    let scene = write(dir.path(), "tt.toml", &text);
    let p = poses(&scene);
    assert_eq!(p.len(), 120, "120 frames by default");
    // Level: image right (column 0) horizontal in every frame.
    for (i, (_, m)) in p.iter().enumerate() {
        let tilt = m[1][0].atan2(m[1][1]).to_degrees();
        assert!(tilt.abs() <= 0.01, "frame {i}: tilt {tilt}°");
    }
    // Closed: frame 120 would be frame 0; the last is one step before it,
    // at 20° elevation all the way.
    let d = |x: [f64; 3]| (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
    for (pos, _) in &p {
        let e = (pos[1] / d(*pos)).asin().to_degrees();
        assert!((e - 20.0).abs() < 1e-4, "elevation {e}");
    }
    // Fitted: the bounding sphere fills 80% of the frame's height (the
    // bundled bunny's bounding radius about its bounding-box centre).
    let o = flyby(&[
        "render",
        scene.to_str().unwrap(),
        "--frames",
        "0..120:40",
        "--width",
        "96",
        "--height",
        "54",
        "--samples",
        "1",
        "--set",
        "render.ground=false",
        "--set",
        "render.background=\"transparent\"",
        "--output",
        dir.path().join("out").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("triangles") && err.contains("bounding radius") && err.contains("from the object"),
        "{err}"
    );
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("out/manifest.json")).unwrap()).unwrap();
    let radius = manifest["mesh"]["bounding_radius"].as_f64().unwrap();
    let share = (radius / d(p[0].0)).asin().tan() / 20f64.to_radians().tan();
    assert!(
        (share - 0.8).abs() < 1e-6,
        "the bounding sphere fills {share} of the height"
    );
    // In frame: no object pixel on the border, and the object is there.
    for f in ["frame_0000.png", "frame_0040.png", "frame_0080.png"] {
        let img = image::open(dir.path().join("out").join(f)).unwrap().to_rgba8();
        let (w, h) = img.dimensions();
        let border = img
            .enumerate_pixels()
            .filter(|(x, y, _)| *x == 0 || *y == 0 || *x == w - 1 || *y == h - 1)
            .any(|(_, _, p)| p[3] > 0);
        assert!(!border, "{f}: the object touches the frame's edge");
        let covered = img.pixels().filter(|p| p[3] > 0).count() as f64 / f64::from(w * h);
        // The bunny fills about a tenth of a 16:9 frame when its bounding
        // sphere fills 80% of the height.
        assert!(covered > 0.05, "{f}: only {covered} of the frame shows the object");
    }
    // Its own check passes: the promise of a level horizon.
    let o = flyby(&["check-roll", scene.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(
        out.contains("promise of orientation = \"level\": a level horizon in every frame"),
        "{out}"
    );
    assert!(out.ends_with("ok: the camera keeps its promise\n"), "{out}");
}

#[test]
fn mesh_up_stands_a_z_up_mesh_upright() {
    let dir = tempfile::tempdir().unwrap();
    // The bundled bunny as a Z-up tool writes it: (x, y, z) → (x, −z, y).
    let obj = std::fs::read_to_string(bunny()).unwrap();
    let z_up: String = obj
        .lines()
        .map(|l| match l.strip_prefix("v ") {
            Some(rest) => {
                let c: Vec<f64> = rest.split_whitespace().map(|x| x.parse().unwrap()).collect();
                format!("v {} {} {}\n", c[0], -c[2], c[1])
            }
            None if l.starts_with("vn ") => String::new(),
            None => format!("{l}\n"),
        })
        .collect();
    let zfile = write(dir.path(), "bunny_z.obj", &z_up);
    let scene = |mesh: &Path, up: &str| {
        format!(
            "[mesh]\npath = \"{}\"\n{up}\n[camera.orbit]\n[render]\nwidth = 64\nheight = 36\nsamples = 1\n",
            mesh.display()
        )
    };
    let plain = write(dir.path(), "plain.toml", &scene(&bunny(), ""));
    let upright = write(dir.path(), "up.toml", &scene(&zfile, "up = \"z\""));
    let lying = write(dir.path(), "lying.toml", &scene(&zfile, ""));
    let frame = |s: &Path, name: &str| {
        let out = dir.path().join(name);
        render_ok(s, &out, &["--frames", "0"]);
        image::open(out.join("frame_0000.png")).unwrap().to_rgb8()
    };
    let (a, b, c) = (frame(&plain, "a"), frame(&upright, "b"), frame(&lying, "c"));
    let diff = |x: &image::RgbImage, y: &image::RgbImage| {
        x.pixels()
            .zip(y.pixels())
            .map(|(p, q)| (0..3).map(|k| (i32::from(p[k]) - i32::from(q[k])).abs()).max().unwrap())
            .max()
            .unwrap()
    };
    // Stood up, it is the Y-up bunny (up to the last bit of its normals).
    assert!(diff(&a, &b) <= 2, "upright differs by {}", diff(&a, &b));
    assert!(diff(&a, &c) > 50, "lying on its back looks different");
}

#[test]
fn flyby_new_writes_scenes_that_render_and_keep_what_exists() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("m.obj");
    std::fs::copy(bunny(), &mesh).unwrap();
    let tt = dir.path().join("tt.toml");
    let o = flyby(&["new", tt.to_str().unwrap(), "--mesh", mesh.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&tt).unwrap();
    assert!(
        text.contains("path = \"m.obj\"") && text.contains("[camera.orbit]"),
        "{text}"
    );
    // A second time it keeps the file and says how to replace it.
    std::fs::write(&tt, "mine").unwrap();
    let o = flyby(&["new", tt.to_str().unwrap(), "--mesh", mesh.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        format!(
            "error: {} exists; choose another name, or pass --force to replace it\n",
            tt.display()
        )
    );
    assert_eq!(std::fs::read_to_string(&tt).unwrap(), "mine");
    // Run in the user's folder with the scene in a subfolder: the frames
    // go to out/NAME there, written relative to the scene.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_flyby"))
        .args(["new", "scenes/fb.toml", "--mesh", "m.obj", "--flyby"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let fb = dir.path().join("scenes/fb.toml");
    let text = std::fs::read_to_string(&fb).unwrap();
    assert!(
        text.contains("path = \"../m.obj\"") && text.contains("directory = \"../out/fb\""),
        "{text}"
    );
    let o = flyby(&["check-roll", fb.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(
        out.contains("no more spin than the keyframes' orientations need"),
        "{out}"
    );
    let o = flyby(&[
        "render",
        fb.to_str().unwrap(),
        "--frames",
        "0,95",
        "--width",
        "32",
        "--height",
        "18",
        "--samples",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    assert!(dir.path().join("out/fb/frame_0095.png").exists());
}

#[test]
fn check_roll_judges_each_scene_by_its_promise() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["bunny.toml", "dragon.toml", "bunny_orbit.toml"] {
        let o = flyby(&["check-roll", repo().join("scenes").join(name).to_str().unwrap()]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(0), "{name}: {out}");
        assert!(out.ends_with("ok: the camera keeps its promise\n"), "{name}: {out}");
    }
    // An rmdf orbit keeps no seam promise: 360°·sin 20° at the seam.
    let rmdf = write(
        dir.path(),
        "rmdf.toml",
        &format!(
            "[mesh]\npath = \"{}\"\n[camera]\norientation = \"rmdf\"\nframes = 48\n[camera.orbit]\n",
            bunny().display()
        ),
    );
    let o = flyby(&["check-roll", rmdf.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(out.contains("FAIL: net roll 123."), "{out}");
    // A deliberately tilted level path, as a pose file: the level question
    // (--max-tilt-deg) fails it, naming the worst frame.
    let level = write(
        dir.path(),
        "level.toml",
        &format!(
            "[mesh]\npath = \"{}\"\n[camera]\nframes = 24\n[camera.orbit]\n",
            bunny().display()
        ),
    );
    let csv = dir.path().join("poses.csv");
    let o = flyby(&["path", level.to_str().unwrap(), "--csv", csv.to_str().unwrap()]);
    assert!(o.status.success());
    let ok = flyby(&[
        "check-roll",
        csv.to_str().unwrap(),
        "--max-tilt-deg",
        "0.01",
        "--max-spin-deg",
        "10",
    ]);
    assert_eq!(ok.status.code(), Some(0), "{}", String::from_utf8_lossy(&ok.stdout));
    // Roll frame 12's camera by 0.5° about its view axis.
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut f: Vec<f64> = lines[13].split(',').map(|x| x.parse().unwrap()).collect();
    let (s, c) = 0.5f64.to_radians().sin_cos();
    // Columns qw..qz (6..=9) and r00..r22 (10..=18, world_from_camera by
    // rows): R·Rz(0.5°) turns image right towards image up.
    for r in 0..3 {
        let (x, y) = (f[10 + 3 * r], f[11 + 3 * r]);
        f[10 + 3 * r] = c * x + s * y;
        f[11 + 3 * r] = -s * x + c * y;
    }
    let (hs, hc) = 0.25f64.to_radians().sin_cos();
    let q = [f[6], f[7], f[8], f[9]];
    // q ⊗ (cos 0.25°, 0, 0, sin 0.25°): the same turn.
    f[6] = q[0] * hc - q[3] * hs;
    f[7] = q[1] * hc + q[2] * hs;
    f[8] = q[2] * hc - q[1] * hs;
    f[9] = q[0] * hs + q[3] * hc;
    lines[13] = f.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",");
    let tilted = write(dir.path(), "tilted.csv", &(lines.join("\n") + "\n"));
    let o = flyby(&[
        "check-roll",
        tilted.to_str().unwrap(),
        "--max-tilt-deg",
        "0.01",
        "--max-spin-deg",
        "10",
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{out}{}", stderr(&o));
    assert!(
        out.contains("FAIL: tilt 0.5") && out.contains("(worst at frame 12)"),
        "{out}"
    );
}
