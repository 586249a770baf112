//! The image-based turn estimate against turns planted in flyby's own
//! renders, at every frame size check-roll accepts; its refusals; EXR input.
//!
//! `cargo test --test image_roll -- --nocapture` prints the table of the
//! default sizes; `cargo test --release --test image_roll -- --ignored
//! --nocapture` the longer one over every scene and size.

use crate::common;

use common::{files, flyby, repo, stderr, write};
use flyby::image_roll::{GrayFrame, MIN_SIDE, Prepared, SpinMethod};
use image::{Rgb, RgbImage};
use std::path::Path;

/// The turns planted between two frames, degrees.
const TURNS: [f64; 7] = [0.05, 0.1, 0.25, 0.5, 1.0, 2.0, 3.0];
/// The bundled scenes' field of view, degrees.
const FOV_Y_DEG: f64 = 36.0;

/// Render frame `frame` of a bundled scene at `width × height` with
/// `samples` per pixel and the overrides `sets`, through the binary as a
/// user would.
fn render(scene: &str, width: u32, height: u32, samples: u32, frame: usize, sets: &[String]) -> RgbImage {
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
    image::open(dir.path().join(format!("frames/f_{frame:04}.png")))
        .unwrap()
        .to_rgb8()
}

/// Resampling kernels: (name, support radius, weight).
type Kernel = (&'static str, i64, fn(f64) -> f64);
const KERNELS: [Kernel; 3] = [
    ("bilinear", 1, |x| (1.0 - x.abs()).max(0.0)),
    ("bicubic", 2, |x| {
        // Catmull–Rom (PIL's and GIMP's bicubic).
        let x = x.abs();
        if x < 1.0 {
            1.5 * x * x * x - 2.5 * x * x + 1.0
        } else if x < 2.0 {
            -0.5 * x * x * x + 2.5 * x * x - 4.0 * x + 2.0
        } else {
            0.0
        }
    }),
    ("lanczos3", 3, |x| {
        let sinc = |v: f64| {
            if v.abs() < 1e-12 {
                1.0
            } else {
                (std::f64::consts::PI * v).sin() / (std::f64::consts::PI * v)
            }
        };
        if x.abs() < 3.0 { sinc(x) * sinc(x / 3.0) } else { 0.0 }
    }),
];

/// Channel `c` of `img` at (x, y) through `kernel`, or `None` outside the image.
fn sample(img: &RgbImage, kernel: &Kernel, x: f64, y: f64, c: usize) -> Option<f64> {
    let (w, h) = (img.width() as i64, img.height() as i64);
    if !(x >= 0.0 && y >= 0.0 && x <= (w - 1) as f64 && y <= (h - 1) as f64) {
        return None;
    }
    let (x0, y0) = (x.floor() as i64, y.floor() as i64);
    let (mut v, mut total) = (0.0, 0.0);
    for j in y0 - kernel.1 + 1..=y0 + kernel.1 {
        let wy = (kernel.2)(y - j as f64);
        for i in x0 - kernel.1 + 1..=x0 + kernel.1 {
            let wt = wy * (kernel.2)(x - i as f64);
            v += wt * img.get_pixel(i.clamp(0, w - 1) as u32, j.clamp(0, h - 1) as u32)[c] as f64;
            total += wt;
        }
    }
    Some(v / total)
}

/// `img` turned clockwise on screen by `angle` degrees about its centre
/// through `kernel`, then shifted by `shift` pixels and brightened by
/// `gain`, the corners filled with the background colour (the top-left
/// pixel), 8-bit.
fn plant(img: &RgbImage, kernel: &Kernel, angle: f64, shift: [f64; 2], gain: f64) -> RgbImage {
    let background = *img.get_pixel(0, 0);
    let (s, c) = angle.to_radians().sin_cos();
    let (cx, cy) = ((img.width() as f64 - 1.0) / 2.0, (img.height() as f64 - 1.0) / 2.0);
    RgbImage::from_fn(img.width(), img.height(), |px, py| {
        let (dx, dy) = (px as f64 - shift[0] - cx, py as f64 - shift[1] - cy);
        // The point of the original that lands here: R(−θ)(p − c) + c.
        let (x, y) = (c * dx + s * dy + cx, -s * dx + c * dy + cy);
        let colour = |ch: usize| {
            let v = sample(img, kernel, x, y, ch).unwrap_or(background[ch] as f64);
            (v * gain).round().clamp(0.0, 255.0) as u8
        };
        Rgb([colour(0), colour(1), colour(2)])
    })
}

/// `img` through a JPEG encoder at quality 90 and back.
fn jpeg(img: &RgbImage) -> RgbImage {
    let mut bytes = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, 90)
        .encode_image(img)
        .unwrap();
    image::load_from_memory(&bytes).unwrap().to_rgb8()
}

fn prepared(img: &RgbImage) -> Prepared {
    Prepared::new(&GrayFrame::from_image(&image::DynamicImage::ImageRgb8(img.clone()))).unwrap()
}

/// One planted turn, measured.
struct Case {
    source: String,
    size: (u32, u32),
    planted: f64,
    measured: f64,
    uncertainty: f64,
    method: SpinMethod,
}

fn measure(source: &str, a: &RgbImage, b: &RgbImage, planted: f64) -> Case {
    let t = prepared(a)
        .camera_turn_to(&prepared(b), FOV_Y_DEG.to_radians())
        .expect("a measurable turn");
    Case {
        source: source.to_string(),
        size: (a.width(), a.height()),
        planted,
        measured: t.spin_deg,
        uncertainty: t.uncertainty_deg,
        method: t.method,
    }
}

/// flyby's own renders with a planted roll: keyframe 0's frame rendered
/// with `roll_deg` raised by each turn, every render with its own seed
/// (independent noise), against the render without. The physically true
/// case: the camera itself turns.
fn rolled_renders(scene: &str, base_roll: f64, size: (u32, u32), samples: u32, turns: &[f64]) -> Vec<Case> {
    let reference = render(scene, size.0, size.1, samples, 0, &["render.seed=1".into()]);
    turns
        .iter()
        .enumerate()
        .map(|(k, &turn)| {
            let rolled = render(
                scene,
                size.0,
                size.1,
                samples,
                0,
                &[
                    format!("render.seed={}", k + 2),
                    format!("camera.keyframe.0.roll_deg={}", base_roll + turn),
                ],
            );
            measure(
                &format!("flyby roll_deg {scene} {samples} spp"),
                &reference,
                &rolled,
                turn,
            )
        })
        .collect()
}

/// A flyby frame turned by resampling, with each kernel and change; the
/// turned copy comes from a render with another seed (independent noise).
fn resampled(scene: &str, size: (u32, u32), samples: u32, turns: &[f64], kernels: &[Kernel]) -> Vec<Case> {
    let reference = render(scene, size.0, size.1, samples, 0, &["render.seed=1".into()]);
    let other = render(scene, size.0, size.1, samples, 0, &["render.seed=2".into()]);
    let mut cases = Vec::new();
    for kernel in kernels {
        for (change, shift, gain, compress) in [
            ("", [0.0, 0.0], 1.0, false),
            (" +shift", [0.37, -2.61], 1.0, false),
            (" ×0.94", [0.0, 0.0], 0.94, false),
            (" jpeg90", [0.0, 0.0], 1.0, true),
        ] {
            for &turn in turns {
                let mut turned = plant(&other, kernel, turn, shift, gain);
                if compress {
                    turned = jpeg(&turned);
                }
                cases.push(measure(
                    &format!("{} {scene}{change}", kernel.0),
                    &reference,
                    &turned,
                    turn,
                ));
            }
        }
    }
    cases
}

/// Print the table by source and size: worst and RMS error, and how often
/// the 95 % interval covers the planted turn. Returns the coverage.
fn report(cases: &[Case]) -> f64 {
    eprintln!(
        "{:<34} {:>9} {:>5} {:>10} {:>10} {:>10} {:>9}",
        "source", "size", "turns", "worst °", "rms °", "mean ± °", "covered"
    );
    let mut groups: Vec<(&str, (u32, u32))> = cases.iter().map(|c| (c.source.as_str(), c.size)).collect();
    groups.dedup();
    for (source, size) in groups {
        let g: Vec<&Case> = cases.iter().filter(|c| c.source == source && c.size == size).collect();
        let errors: Vec<f64> = g.iter().map(|c| c.measured - c.planted).collect();
        let n = g.len() as f64;
        eprintln!(
            "{source:<34} {:>4}×{:<4} {:>5} {:>10.4} {:>10.4} {:>10.4} {:>8.0}%",
            size.0,
            size.1,
            g.len(),
            errors.iter().fold(0.0f64, |m, e| m.max(e.abs())),
            (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
            g.iter().map(|c| c.uncertainty).sum::<f64>() / n,
            100.0 * covered(&g) as f64 / n
        );
    }
    for c in cases {
        let error = c.measured - c.planted;
        if error.abs() > tolerance_deg(c.size.0.min(c.size.1)) {
            eprintln!(
                "  beyond tolerance: {} {}×{} planted {}°: {:+.4}° ± {:.4}° from the {:?}",
                c.source, c.size.0, c.size.1, c.planted, error, c.uncertainty, c.method
            );
        }
    }
    let all: Vec<&Case> = cases.iter().collect();
    let coverage = covered(&all) as f64 / cases.len() as f64;
    eprintln!(
        "all {} planted turns: the interval covers {:.1} %",
        cases.len(),
        100.0 * coverage
    );
    coverage
}

fn covered(cases: &[&Case]) -> usize {
    cases
        .iter()
        .filter(|c| (c.measured - c.planted).abs() <= c.uncertainty)
        .count()
}

/// How far a measured turn may be from the planted one, by the frame's
/// shorter side (the goals of the roll-from-images issue).
fn tolerance_deg(shorter_side: u32) -> f64 {
    if shorter_side >= 360 { 0.01 } else { 0.02 }
}

/// The fast subset: a few planted turns per source at two sizes, each
/// within the tolerance of its size and covered by its interval.
#[test]
fn planted_turns_are_measured_within_tolerance_and_interval() {
    let mut cases = Vec::new();
    for size in [(640, 360), (455, 256)] {
        cases.extend(rolled_renders("bunny.toml", 0.0, size, 16, &[0.1, 1.0]));
        cases.extend(resampled("bunny.toml", size, 16, &[0.25], &KERNELS[1..2]));
    }
    report(&cases);
    for c in &cases {
        let error = c.measured - c.planted;
        let tol = tolerance_deg(c.size.0.min(c.size.1));
        assert!(
            error.abs() <= tol && error.abs() <= c.uncertainty,
            "{} {:?} planted {}°: measured {}° ± {}°",
            c.source,
            c.size,
            c.planted,
            c.measured,
            c.uncertainty
        );
    }
}

/// The whole planted-turn set: every source, kernel, change and turn at
/// both sizes, and the interval's coverage over all of it (the README's table).
#[test]
#[ignore = "long: run with --release --ignored --nocapture"]
fn planted_turns_full_table() {
    let mut cases = Vec::new();
    for size in [(640, 360), (455, 256)] {
        for samples in [16, 64] {
            cases.extend(rolled_renders("bunny.toml", 0.0, size, samples, &TURNS));
            cases.extend(rolled_renders("dragon.toml", 8.0, size, samples, &TURNS));
        }
        cases.extend(resampled("bunny.toml", size, 16, &TURNS, &KERNELS));
        cases.extend(resampled("dragon.toml", size, 16, &TURNS, &KERNELS));
    }
    let coverage = report(&cases);
    assert!((0.92..=0.98).contains(&coverage), "coverage {coverage}");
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
    let mut args = vec![
        "check-roll",
        input.to_str().unwrap(),
        "--json",
        "--max-spin-deg",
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

/// Renders of one orbit in `rmdf` and in `level` mode differ only in how
/// the camera turns about its view axis: the images tell them apart, each
/// within 0.5° of its poses (the precision of spins of a moving camera
/// from images is far from the planted turns'; the README's fly-by table).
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
        text.contains("INCONCLUSIVE: frame 1 spin") && text.contains("render more samples or larger frames"),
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

/// The bundled scenes rendered at 640×360 and 16 samples, as a user
/// renders them: the spin per frame from the images against the poses'
/// (the README's fly-by table, and the calibration set of the interval of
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
