//! The image-based turn estimate against turns planted in flyby's own
//! renders, at every frame size check-roll accepts; its refusals; EXR input.
//!
//! `cargo test image_roll -- --nocapture` prints the table of the default
//! sizes; `cargo test --release image_roll -- --ignored --nocapture` the
//! longer one over every scene and size.
//!
//! - `planted`: turns planted by resampling or by the camera's roll;
//! - `flybys`: moving cameras, whose spins the images must read as the poses'.

mod flybys;
mod planted;

use planted::{KERNELS, plant};

use crate::common;

use common::{files, flyby, repo, stderr, write};
use flyby::image_roll::MIN_SIDE;
use image::{Rgb, RgbImage};
use std::path::Path;

/// Render frame `frame` of a bundled scene at `width × height` with
/// `samples` per pixel and the overrides `sets`, through the binary as a
/// user would. Frames are kept for the test run: several tests start from
/// the same one.
pub(super) fn render(scene: &str, width: u32, height: u32, samples: u32, frame: usize, sets: &[String]) -> RgbImage {
    type Key = (String, u32, u32, u32, usize, Vec<String>);
    static DONE: std::sync::Mutex<Vec<(Key, RgbImage)>> = std::sync::Mutex::new(Vec::new());
    let key: Key = (scene.to_string(), width, height, samples, frame, sets.to_vec());
    if let Some((_, img)) = DONE.lock().unwrap().iter().find(|(k, _)| *k == key) {
        return img.clone();
    }
    let img = render_once(scene, width, height, samples, frame, sets);
    DONE.lock().unwrap().push((key, img.clone()));
    img
}

fn render_once(scene: &str, width: u32, height: u32, samples: u32, frame: usize, sets: &[String]) -> RgbImage {
    let (_dir, file) = render_file(scene, width, height, samples, frame, sets);
    image::open(file).unwrap().to_rgb8()
}

/// Render frame `frame` as [`render`] does, into a folder that lives as
/// long as the returned guard; the frame's path (PNG, or EXR with
/// `output.format="exr"` among `sets`).
pub(super) fn render_file(
    scene: &str,
    width: u32,
    height: u32,
    samples: u32,
    frame: usize,
    sets: &[String],
) -> (tempfile::TempDir, std::path::PathBuf) {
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
            // Brute force: frames with noise of their own, as other
            // renderers' are (the cache's frames share one pattern).
            "samples" => format!("samples = {samples}\nestimator = \"brute-force\""),
            "directory" => "directory = \"frames\"".into(),
            "pattern" => "pattern = \"f_####\"".into(),
            _ => line.to_string(),
        };
        out.push_str(&line);
        out.push('\n');
    }
    let file = write(dir.path(), "scene.toml", &out);
    let range = format!("{frame}..={frame}");
    let mut args = vec!["render", file.to_str().unwrap(), "-q", "--frames", &range];
    for s in sets {
        args.extend(["--set", s]);
    }
    let o = flyby(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let ext = if sets.iter().any(|s| s.contains("exr")) {
        "exr"
    } else {
        "png"
    };
    let file = dir.path().join(format!("frames/f_{frame:04}.{ext}"));
    (dir, file)
}

/// Frames turned by known angles in a folder, through `flyby check-roll`
/// as a user runs it; the same frames as EXR give the same turns.
#[test]
fn check_roll_reads_png_and_exr_folders() {
    let dir = tempfile::tempdir().unwrap();
    let frame = render("bunny.toml", 320, 180, 4, 30, &[]);
    let png = dir.path().join("png");
    let exr = dir.path().join("exr");
    std::fs::create_dir_all(&png).unwrap();
    std::fs::create_dir_all(&exr).unwrap();
    let cumulative = [0.0, 0.5, 1.5, 4.0];
    for (i, a) in cumulative.iter().enumerate() {
        let img = plant(&frame, &KERNELS[1], *a, [0.0, 0.0], 1.0);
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
    let o = flyby(&["check-roll", png.to_str().unwrap(), "--fov-y-deg", "36"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("(worst at frame 3)"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
}

/// Per-frame spins that `flyby check-roll INPUT --json` reports (exit 0 expected).
fn spins(input: &Path) -> Vec<f64> {
    check_roll_frames(input)
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["spin_deg"].as_f64().unwrap())
        .collect()
}

/// The `frames` of `flyby check-roll INPUT --json` with no spin or seam
/// limit that matters (exit 0 expected); plain folders of frames get the
/// bundled scenes' field of view.
pub(super) fn check_roll_frames(input: &Path) -> serde_json::Value {
    let mut args = vec![
        "check-roll",
        input.to_str().unwrap(),
        "--json",
        "--max-spin-deg",
        "90",
        "--max-extra-spin-deg",
        "90",
        "--max-net-roll-deg",
        "360",
    ];
    // Plain folders of frames need the field of view; scenes have their own.
    if input.is_dir() && !input.join("manifest.json").exists() {
        args.extend(["--fov-y-deg", "36"]);
    }
    let o = flyby(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()["frames"].clone()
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
    let o = flyby(&["check-roll", dir.path().to_str().unwrap(), "--fov-y-deg", "36"]);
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
    let bunny = render("bunny.toml", 64, 36, 4, 30, &[]);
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
    let frame = render("bunny.toml", 128, 128, 4, 30, &[]);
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
        "DIR/f_1.png → DIR/f_2.png: too little detail in common to measure the camera's turn: only 0 points could be followed from one frame to the other, 12 are needed",
    );
    refused(
        &[("f_1.png", frame.clone())],
        &[("f_2.exr", b"v/1\x01")],
        "DIR: holds both PNG and EXR frames; check one format at a time (move the other to another folder)",
    );
}

#[test]
fn verdicts_respect_the_interval() {
    let dir = tempfile::tempdir().unwrap();
    let a = render("bunny.toml", 640, 360, 16, 0, &["render.seed=1".into()]);
    let b = render("bunny.toml", 640, 360, 16, 0, &["render.seed=2".into()]);
    a.save(dir.path().join("f_0.png")).unwrap();
    plant(&b, &KERNELS[1], 0.1, [0.0, 0.0], 1.0)
        .save(dir.path().join("f_1.png"))
        .unwrap();
    let run = |limit: &str, json: bool| {
        let mut args = vec!["check-roll", dir.path().to_str().unwrap(), "--fov-y-deg", "36"];
        args.extend(["--max-spin-deg", limit]);
        if json {
            args.push("--json");
        }
        flyby(&args)
    };
    let o = run("0.2", true);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let f = &v["frames"][1];
    let (spin, u) = (
        f["spin_deg"].as_f64().unwrap(),
        f["spin_uncertainty_deg"].as_f64().unwrap(),
    );
    assert!((spin - 0.1).abs() <= u && u < 0.01, "{f}");
    assert_eq!(f["spin_method"], "picture");
    assert_eq!(v["fov_y_deg"], 36.0);
    assert_eq!(v["inconclusive"], false);
    // The threshold inside the interval: inconclusive.
    let limit = format!("{}", spin - 0.5 * u);
    let o = run(&limit, false);
    assert_eq!(o.status.code(), Some(3), "{}", String::from_utf8_lossy(&o.stdout));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("INCONCLUSIVE: frame 1 spin")
            && text.contains("render more samples, larger frames or frames with depth"),
        "{text}"
    );
    assert!(!text.contains("FAIL"), "{text}");
    // The whole interval beyond it: a failure.
    let o = run(&format!("{}", spin - 2.0 * u), false);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stdout).contains("FAIL: spin"));
}

/// A folder from another renderer without a field of view is refused with
/// the flags to give it; `--fov-x-deg` gives the same as its `--fov-y-deg`.
#[test]
fn frames_without_a_field_of_view_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let a = render("bunny.toml", 320, 180, 4, 0, &[]);
    a.save(dir.path().join("f_0.png")).unwrap();
    plant(&a, &KERNELS[1], 0.5, [0.0, 0.0], 1.0)
        .save(dir.path().join("f_1.png"))
        .unwrap();
    let d = dir.path().to_str().unwrap();
    let o = flyby(&["check-roll", d]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        format!(
            "error: {d}: no manifest.json to give the camera's field of view; for frames from another renderer pass --fov-y-deg or --fov-x-deg\n"
        )
    );
    let o = flyby(&["check-roll", d, "--fov-y-deg", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        "error: --fov-y-deg 0: a field of view is a number of degrees in (0, 180)\n"
    );
    // 36° vertically at 16:9 is 60.0° horizontally.
    let fov_x = (2.0 * ((18f64).to_radians().tan() * 16.0 / 9.0).atan()).to_degrees();
    let by_x = flyby(&["check-roll", d, "--fov-x-deg", &fov_x.to_string(), "--json"]);
    let by_y = flyby(&["check-roll", d, "--fov-y-deg", "36", "--json"]);
    let spin = |o: &std::process::Output| {
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["frames"][1]["spin_deg"].as_f64().unwrap()
    };
    assert!((spin(&by_x) - spin(&by_y)).abs() < 1e-6);
    // A field of view means nothing to a scene or a pose file.
    let scene = repo().join("scenes/bunny.toml");
    let o = flyby(&["check-roll", scene.to_str().unwrap(), "--fov-y-deg", "36"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        format!(
            "error: --fov-y-deg: gives the field of view of a folder of frames, but {} is not a folder\n",
            scene.display()
        )
    );
}
