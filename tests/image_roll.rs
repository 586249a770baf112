//! The image-based turn estimate against turns planted in flyby's own
//! renders, at every frame size check-roll accepts; its refusals; EXR input.
//!
//! `cargo test --test image_roll -- --nocapture` prints the table of the
//! default sizes; `cargo test --release --test image_roll -- --ignored
//! --nocapture` the longer one over every scene and size.

mod common;

use common::{files, flyby, repo, stderr, write};
use flyby::image_roll::{GrayFrame, MIN_SIDE, Prepared};
use image::{Rgb, RgbImage};
use std::path::Path;

/// The turns planted between two frames, degrees.
const TURNS: [f64; 8] = [0.05, 0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0];

/// How far the estimate may be from the planted turn, by the frame's
/// shorter side (the goals of the roll-check issue).
fn tolerance_deg(shorter_side: u32) -> f64 {
    match shorter_side {
        360.. => 0.01,
        256.. => 0.03,
        _ => 0.1,
    }
}

/// Render frame `frame` of a bundled scene at `width × height` with
/// `samples` per pixel, through the binary as a user would.
fn render(scene: &str, width: u32, height: u32, samples: u32, frame: usize) -> RgbImage {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo().join("scenes").join(scene)).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let key = line.split('=').next().unwrap_or("").trim();
        let line = match key {
            "path" => format!(
                "path = \"{}\"",
                repo().join("scenes").join(line.split('"').nth(1).unwrap()).display()
            ),
            "width" => format!("width = {width}"),
            "height" => format!("height = {height}"),
            "samples" => format!("samples = {samples}"),
            "directory" => "directory = \"frames\"".into(),
            "pattern" => "pattern = \"f_####\"".into(),
            // The frames these tolerances were measured on: the bundled
            // scene's view as the zero-spin solver makes it.
            _ if line.trim() == "[camera]" => "[camera]\norientation = \"zero-spin\"".into(),
            _ => line.to_string(),
        };
        out.push_str(&line);
        out.push('\n');
    }
    let file = write(dir.path(), "scene.toml", &out);
    let range = format!("{frame}..={frame}");
    let o = flyby(&["render", file.to_str().unwrap(), "-q", "--frames", &range]);
    assert!(o.status.success(), "{}", stderr(&o));
    image::open(dir.path().join(format!("frames/f_{frame:04}.png")))
        .unwrap()
        .to_rgb8()
}

/// Catmull–Rom interpolation (PIL's bicubic) of channel `c` at (x, y), or
/// `None` outside the image.
fn bicubic(img: &RgbImage, x: f64, y: f64, c: usize) -> Option<f64> {
    let (w, h) = (img.width() as i64, img.height() as i64);
    if !(x >= 0.0 && y >= 0.0 && x <= (w - 1) as f64 && y <= (h - 1) as f64) {
        return None;
    }
    let weights = |t: f64| {
        let (t2, t3) = (t * t, t * t * t);
        [
            0.5 * (-t3 + 2.0 * t2 - t),
            0.5 * (3.0 * t3 - 5.0 * t2 + 2.0),
            0.5 * (-3.0 * t3 + 4.0 * t2 + t),
            0.5 * (t3 - t2),
        ]
    };
    let (x0, y0) = (x.floor(), y.floor());
    let (wx, wy) = (weights(x - x0), weights(y - y0));
    let mut v = 0.0;
    for (j, wy) in wy.iter().enumerate() {
        for (i, wx) in wx.iter().enumerate() {
            let px = (x0 as i64 + i as i64 - 1).clamp(0, w - 1) as u32;
            let py = (y0 as i64 + j as i64 - 1).clamp(0, h - 1) as u32;
            v += wx * wy * img.get_pixel(px, py)[c] as f64;
        }
    }
    Some(v)
}

/// `img` turned clockwise on screen by `angle` degrees about its centre,
/// then shifted by `shift` pixels and brightened by `gain`, the corners
/// filled with the background colour (the top-left pixel), 8-bit as a PNG.
fn plant(img: &RgbImage, angle: f64, shift: [f64; 2], gain: f64) -> RgbImage {
    let background = *img.get_pixel(0, 0);
    let (s, c) = angle.to_radians().sin_cos();
    let (cx, cy) = ((img.width() as f64 - 1.0) / 2.0, (img.height() as f64 - 1.0) / 2.0);
    RgbImage::from_fn(img.width(), img.height(), |px, py| {
        let (dx, dy) = (px as f64 - shift[0] - cx, py as f64 - shift[1] - cy);
        // The point of the original that lands here: R(−θ)(p − c) + c.
        let (x, y) = (c * dx + s * dy + cx, -s * dx + c * dy + cy);
        let colour = |ch: usize| {
            let v = bicubic(img, x, y, ch).unwrap_or(background[ch] as f64);
            (v * gain).round().clamp(0.0, 255.0) as u8
        };
        Rgb([colour(0), colour(1), colour(2)])
    })
}

fn prepared(img: &RgbImage) -> Prepared {
    Prepared::new(&GrayFrame::from_image(&image::DynamicImage::ImageRgb8(img.clone()))).unwrap()
}

/// The kinds of change planted with the turn: none, a sub-pixel shift, a
/// darkening, and a brightening that clips the background to white (a
/// change of tone the fit's gain and offset cannot follow exactly).
const CHANGES: [(&str, [f64; 2], f64); 4] = [
    ("turn", [0.0, 0.0], 1.0),
    ("+shift", [0.37, -0.61], 1.0),
    ("×0.94", [0.0, 0.0], 0.94),
    ("×1.06", [0.0, 0.0], 1.06),
];

/// Measure every planted turn and change on `frame`; print a table row per
/// change and return the worst error.
fn table(name: &str, frame: &RgbImage) -> f64 {
    let reference = prepared(frame);
    let mut worst: f64 = 0.0;
    for (change, shift, gain) in CHANGES {
        let mut row = format!("{name:>22} {:>4}×{:<4} {change:>8}", frame.width(), frame.height());
        for angle in TURNS {
            let turned = plant(frame, angle, shift, gain);
            let measured = reference.rotation_to(&prepared(&turned)).expect("a measurable turn");
            row += &format!(" {:+.4}", measured - angle);
            worst = worst.max((measured - angle).abs());
        }
        eprintln!("{row}");
    }
    worst
}

fn header() {
    eprintln!(
        "error of the measured turn (°) against the planted one:\n{:>22} {:>9} {:>8} {}",
        "frame",
        "size",
        "change",
        TURNS.map(|t| format!("{t:>7}°")).join("")
    );
}

/// The sizes of the issue, each within its tolerance, on the bunny scene
/// (sky, soft shadow, ground) and with shifts and brightness changes planted
/// with the turn.
#[test]
fn planted_turns_in_renders_are_measured_within_tolerance_at_every_size() {
    header();
    for (w, h) in [(640, 360), (455, 256), (320, 180), (128, 128)] {
        let frame = render("bunny.toml", w, h, 4, 30);
        let worst = table("bunny.toml frame 30", &frame);
        let tol = tolerance_deg(w.min(h));
        assert!(worst <= tol, "{w}×{h}: worst error {worst}° > {tol}°");
    }
}

/// Every scene at its own size and at the smaller sizes, 16 samples.
#[test]
#[ignore = "long: run with --release --ignored"]
fn planted_turns_full_table() {
    header();
    for (scene, frame_index, sizes) in [
        (
            "bunny.toml",
            30,
            &[(640, 360), (455, 256), (320, 180), (128, 128), (114, 64)][..],
        ),
        ("dragon.toml", 36, &[(960, 540), (455, 256), (128, 128)][..]),
        ("bunny_orbit.toml", 20, &[(640, 360), (455, 256), (128, 128)][..]),
    ] {
        for &(w, h) in sizes {
            let frame = render(scene, w, h, 16, frame_index);
            let worst = table(&format!("{scene} frame {frame_index}"), &frame);
            let tol = tolerance_deg(w.min(h));
            assert!(worst <= tol, "{scene} {w}×{h}: worst error {worst}° > {tol}°");
        }
    }
}

/// Frames turned by known angles in a folder, through `flyby check-roll`
/// as a user runs it; the same frames as EXR give the same turns.
#[test]
fn check_roll_reads_png_and_exr_folders() {
    let dir = tempfile::tempdir().unwrap();
    let frame = render("bunny.toml", 320, 180, 4, 30);
    let png = dir.path().join("png");
    let exr = dir.path().join("exr");
    std::fs::create_dir_all(&png).unwrap();
    std::fs::create_dir_all(&exr).unwrap();
    let cumulative = [0.0, 0.5, 1.5, 4.0];
    for (i, a) in cumulative.iter().enumerate() {
        let img = plant(&frame, *a, [0.0, 0.0], 1.0);
        img.save(png.join(format!("f_{i}.png"))).unwrap();
        let linear = image::Rgb32FImage::from_fn(img.width(), img.height(), |x, y| {
            Rgb(img.get_pixel(x, y).0.map(|v| {
                let s = v as f32 / 255.0;
                if s <= 0.04045 {
                    s / 12.92
                } else {
                    ((s + 0.055) / 1.055).powf(2.4)
                }
            }))
        });
        image::DynamicImage::ImageRgb32F(linear)
            .save(exr.join(format!("f_{i}.exr")))
            .unwrap();
    }
    // flyby's own contact sheet in the folder is not a frame.
    frame.save(png.join("contact_sheet.png")).unwrap();
    let (from_png, from_exr) = (spins(&png), spins(&exr));
    assert_eq!(from_png.len(), 4);
    for i in 1..4 {
        let planted = cumulative[i] - cumulative[i - 1];
        assert!(
            (from_png[i] - planted).abs() < 0.1,
            "png {i}: {} vs {planted}",
            from_png[i]
        );
        assert!(
            (from_exr[i] - from_png[i]).abs() < 0.01,
            "exr {i}: {} vs {}",
            from_exr[i],
            from_png[i]
        );
    }
    // Over the threshold: exit 1, the worst frame named.
    let o = flyby(&["check-roll", png.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("(worst at frame 3)"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
}

/// Per-frame spins that `flyby check-roll INPUT --json` reports (exit 0 expected).
fn spins(input: &Path) -> Vec<f64> {
    let o = flyby(&[
        "check-roll",
        input.to_str().unwrap(),
        "--json",
        "--max-spin-deg",
        "90",
        "--max-net-roll-deg",
        "360",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    v["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["spin_deg"].as_f64().unwrap())
        .collect()
}

/// Run check-roll on a folder of the given PNG files and expect exit 2
/// with `message`; nothing is written into the folder.
fn refused(frames: &[(&str, RgbImage)], extra: &[(&str, &[u8])], message: &str) {
    let dir = tempfile::tempdir().unwrap();
    for (name, img) in frames {
        img.save(dir.path().join(name)).unwrap();
    }
    for (name, bytes) in extra {
        std::fs::write(dir.path().join(name), bytes).unwrap();
    }
    let before = files(dir.path());
    let o = flyby(&["check-roll", dir.path().to_str().unwrap()]);
    let d = dir.path().display();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(
        stderr(&o),
        format!("error: {}\n", message.replace("DIR", &d.to_string()))
    );
    assert_eq!(files(dir.path()), before);
}

/// The frame sizes and files check-roll cannot measure: exit 2, a message
/// naming the file, never a panic (the old estimator indexed 64×36 frames
/// with a 512-wide stride and panicked).
#[test]
fn check_roll_refuses_what_it_cannot_measure() {
    let bunny = render("bunny.toml", 64, 36, 4, 30);
    refused(
        &[("a.png", bunny.clone()), ("b.png", bunny.clone())],
        &[],
        &format!("DIR/a.png: 64×36 px is too small to measure a turn: the shorter side must be at least {MIN_SIDE} px"),
    );
    let one = RgbImage::from_pixel(1, 1, Rgb([9, 9, 9]));
    refused(
        &[("a.png", one.clone()), ("b.png", one)],
        &[],
        "DIR/a.png: 1×1 px is too small to measure a turn: the shorter side must be at least 64 px",
    );
    let frame = render("bunny.toml", 128, 128, 4, 30);
    let wide = RgbImage::from_pixel(130, 128, Rgb([9, 9, 9]));
    refused(
        &[
            ("f_1.png", frame.clone()),
            ("f_2.png", frame.clone()),
            ("f_10.png", wide),
        ],
        &[],
        "DIR/f_10.png: 130×128 differs from the first frame's 128×128; all frames must have one size",
    );
    refused(
        &[("f_1.png", frame.clone())],
        &[("f_2.png", b"not a png at all")],
        "DIR/f_2.png: cannot read the image: Format error decoding Png: Invalid PNG signature.",
    );
    refused(
        &[("f_1.png", frame.clone())],
        &[],
        "DIR: needs at least two PNG or EXR frames to compare, found 1",
    );
    refused(
        &[],
        &[],
        "DIR: needs at least two PNG or EXR frames to compare, found 0",
    );
    let flat = RgbImage::from_pixel(128, 128, Rgb([200, 200, 200]));
    refused(
        &[("f_1.png", flat.clone()), ("f_2.png", flat)],
        &[],
        "DIR/f_1.png → DIR/f_2.png: too little detail in common to measure a turn",
    );
    refused(
        &[("f_1.png", frame.clone())],
        &[("f_2.exr", b"v/1\x01")],
        "DIR: holds both PNG and EXR frames; check one format at a time (move the other to another folder)",
    );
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
        pairs.push((spins(&dir.path().join(mode)), spins(&scene)));
    }
    let ((rmdf_images, rmdf_poses), (level_images, level_poses)) = (&pairs[0], &pairs[1]);
    assert_eq!(rmdf_images.len(), 6);
    for i in 1..6 {
        let from_images = level_images[i] - rmdf_images[i];
        let from_poses = level_poses[i] - rmdf_poses[i];
        eprintln!("frame {i}: images {from_images:.4}°, poses {from_poses:.4}°");
        // Level spins by Δλ·sin 30° = 1.5° a frame here.
        assert!(from_poses.abs() > 1.0, "{from_poses}");
        assert!(
            (from_images - from_poses).abs() < 0.03,
            "frame {i}: images {from_images}°, poses {from_poses}°"
        );
    }
}
