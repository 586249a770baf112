//! Turns planted between two frames: resampled by an image editor's kernels
//! (with shifts, exposure and JPEG) and rolled by the camera itself.

use super::{render, render_file};
use flyby::image_roll::{Beside, GrayFrame, Prepared, SpinMethod};
use image::{Rgb, RgbImage};
/// The turns planted between two frames, degrees.
pub(super) const TURNS: [f64; 7] = [0.05, 0.1, 0.25, 0.5, 1.0, 2.0, 3.0];
/// The bundled scenes' field of view, degrees.
pub(super) const FOV_Y_DEG: f64 = 36.0;

/// Resampling kernels: (name, support radius, weight).
type Kernel = (&'static str, i64, fn(f64) -> f64);
pub(super) const KERNELS: [Kernel; 3] = [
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
pub(super) fn sample(img: &RgbImage, kernel: &Kernel, x: f64, y: f64, c: usize) -> Option<f64> {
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
pub(super) fn plant(img: &RgbImage, kernel: &Kernel, angle: f64, shift: [f64; 2], gain: f64) -> RgbImage {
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
pub(super) fn jpeg(img: &RgbImage) -> RgbImage {
    let mut bytes = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, 90)
        .encode_image(img)
        .unwrap();
    image::load_from_memory(&bytes).unwrap().to_rgb8()
}

pub(super) fn prepared(img: &RgbImage) -> Prepared {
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
        .camera_turn_to(&prepared(b), Beside::default(), FOV_Y_DEG.to_radians())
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

/// The same as EXR frames, read from their files as check-roll reads
/// them: their depth shows that the camera only turned (no parallax).
fn rolled_exr_renders(scene: &str, base_roll: f64, size: (u32, u32), samples: u32, turns: &[f64]) -> Vec<Case> {
    let exr = "output.format=\"exr\"".to_string();
    let load = |sets: &[String]| {
        let (_dir, file) = render_file(scene, size.0, size.1, samples, 0, sets);
        let frame = GrayFrame::load(&file).unwrap();
        assert!(frame.depth.is_some(), "{} has its depth", file.display());
        Prepared::new(&frame).unwrap()
    };
    let reference = load(&["render.seed=1".into(), exr.clone()]);
    turns
        .iter()
        .enumerate()
        .map(|(k, &turn)| {
            let rolled = load(&[
                format!("render.seed={}", k + 2),
                format!("camera.keyframe.0.roll_deg={}", base_roll + turn),
                exr.clone(),
            ]);
            let t = reference
                .camera_turn_to(&rolled, Beside::default(), FOV_Y_DEG.to_radians())
                .expect("a measurable turn");
            Case {
                source: format!("flyby roll_deg {scene} {samples} spp, EXR"),
                size,
                planted: turn,
                measured: t.spin_deg,
                uncertainty: t.uncertainty_deg,
                method: t.method,
            }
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
    // The factor by which the intervals would cover 95 % (the calibration).
    let mut ratios: Vec<f64> = cases
        .iter()
        .map(|c| (c.measured - c.planted).abs() / c.uncertainty)
        .collect();
    ratios.sort_by(f64::total_cmp);
    eprintln!(
        "the intervals scaled by {:.3} would cover 95 %",
        ratios[(0.95 * (ratios.len() - 1) as f64).round() as usize]
    );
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
pub(super) fn tolerance_deg(shorter_side: u32) -> f64 {
    if shorter_side >= 360 { 0.01 } else { 0.02 }
}

/// The fast subset: a few planted turns per source at two sizes, each
/// within the tolerance of its size and covered by its interval.
#[test]
fn planted_turns_are_measured_within_tolerance_and_interval() {
    let mut cases = Vec::new();
    // One turn of each source at each size; the full table is `planted_turns_full_table`.
    cases.extend(rolled_renders("bunny.toml", 0.0, (640, 360), 16, &[1.0]));
    cases.extend(resampled("bunny.toml", (640, 360), 16, &[0.25], &KERNELS[1..2]));
    cases.extend(rolled_renders("bunny.toml", 0.0, (455, 256), 16, &[0.1]));
    // With depth a pure turn shows no parallax, so the whole picture's turn is the answer.
    cases.extend(rolled_exr_renders("dragon.toml", 8.0, (455, 256), 16, &[0.5]));
    assert_eq!(cases.last().map(|c| c.method), Some(SpinMethod::Picture));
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
/// both sizes, and the interval's coverage over all of it (docs/roll.md's table).
#[test]
#[ignore = "long: run with --release --ignored --nocapture"]
fn planted_turns_full_table() {
    let mut cases = Vec::new();
    for size in [(640, 360), (455, 256)] {
        for samples in [16, 64] {
            cases.extend(rolled_renders("bunny.toml", 0.0, size, samples, &TURNS));
            cases.extend(rolled_renders("dragon.toml", 8.0, size, samples, &TURNS));
            cases.extend(rolled_exr_renders("bunny.toml", 0.0, size, samples, &TURNS));
            cases.extend(rolled_exr_renders("dragon.toml", 8.0, size, samples, &TURNS));
        }
        cases.extend(resampled("bunny.toml", size, 16, &TURNS, &KERNELS));
        cases.extend(resampled("dragon.toml", size, 16, &TURNS, &KERNELS));
    }
    let coverage = report(&cases);
    assert!((0.92..=0.98).contains(&coverage), "coverage {coverage}");
}
