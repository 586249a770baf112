//! The cached estimator (the default) against the brute-force one it
//! replaces: close to a converged brute-force frame on the bundled meshes,
//! closer than brute force at the same camera samples, the same pixels
//! for a pose whatever its frame number, and its bake reported.

use crate::common::*;
use flyby::compare::difference;
use flyby::mesh::Mesh;
use flyby::path::{CameraPose, level_frame};
use flyby::render::{Estimator, FrameImage, Light, RenderSettings, Renderer};
use glam::{DQuat, DVec3};

/// Samples of the brute-force reference: its own noise then stays near a
/// level at the 99th percentile, and a debug build renders it in seconds.
const REFERENCE_SAMPLES: &str = "512";
/// The share of channel values the cached frame may have more than 2
/// levels off the reference (the issue's goal is 1 % against a converged
/// one; the reference's own noise takes some of it).
const OVER_TWO_SHARE: f64 = 0.015;
/// The mean absolute difference allowed, levels (the goal: 0.5).
const MEAN_ABS: f64 = 0.5;

/// A scene of `mesh` lit as the bundled scenes are (sky, a key light with
/// a 5° disc, the ground), `width × 54` pixels.
fn lit_scene(mesh: &std::path::Path, width: u32) -> String {
    format!(
        r#"
[mesh]
path = "{}"
radius = 1.0
color = [0.55, 0.62, 0.52]

[camera]
fov_y_deg = 36
frames = 3

[[camera.keyframe]]
position = [-2.2, 0.7, 2.75]

[[camera.keyframe]]
position = [3.0, 1.2, 1.9]

[render]
width = {width}
height = 54
samples = 16
background = [0.9, 0.91, 0.93]
sky = [0.3, 0.32, 0.36]

[[render.light]]
direction = [-0.4, 1.0, 0.7]
intensity = 2.3
angle_deg = 5

[output]
directory = "out"
pattern = "f_#"
"#,
        mesh.display().to_string().replace('\\', "/")
    )
}

/// Frame `number` of `scene`, rendered with `extra` arguments into `name`
/// and read back from its file `file`.
fn render_one(
    dir: &std::path::Path,
    scene: &std::path::Path,
    name: &str,
    (number, file): (&str, &str),
    extra: &[&str],
) -> image::RgbImage {
    let out = dir.join(name);
    let mut args = vec![
        "render",
        scene.to_str().unwrap(),
        "-q",
        "--frames",
        number,
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = flyby(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    image::open(out.join(file)).unwrap().to_rgb8()
}

/// Frame 1's 8-bit channel values, rendered with `extra` arguments into `name`.
fn frame(dir: &std::path::Path, scene: &std::path::Path, name: &str, extra: &[&str]) -> Vec<f64> {
    let img = render_one(dir, scene, name, ("1", "f_1.png"), extra);
    img.as_raw().iter().map(|&v| f64::from(v)).collect()
}

#[test]
fn cached_frames_match_a_converged_brute_force_frame_on_the_bundled_meshes() {
    for mesh in [bunny(), repo().join("scenes/meshes/dragon_res3.obj")] {
        let dir = tempfile::tempdir().unwrap();
        let scene = write(dir.path(), "s.toml", &lit_scene(&mesh, 96));
        let brute = ["--set", "render.estimator=\"brute-force\""];
        let reference = frame(
            dir.path(),
            &scene,
            "reference",
            &[brute[0], brute[1], "--samples", REFERENCE_SAMPLES],
        );
        let cached = frame(dir.path(), &scene, "cached", &[]);
        let noisy = frame(dir.path(), &scene, "brute", &brute);
        let c = difference(&reference, &cached, 2.0);
        let b = difference(&reference, &noisy, 2.0);
        eprintln!("{}: cached {c:?}, brute force at 16 samples {b:?}", mesh.display());
        assert!(
            c.over_share <= OVER_TWO_SHARE && c.mean_abs <= MEAN_ABS,
            "{}: {c:?}",
            mesh.display()
        );
        // The cache is what makes the difference: at the same camera
        // samples, brute force is far off.
        assert!(c.rmse < 0.5 * b.rmse, "{}: cached {c:?}, brute {b:?}", mesh.display());
    }
}

/// A small sphere over the ground under a soft key light: what the
/// library's cached renders are checked on.
fn settings(estimator: Estimator) -> RenderSettings {
    RenderSettings {
        width: 48,
        height: 32,
        fov_y: 40f64.to_radians(),
        samples: 8,
        seed: 0,
        sky: [0.4; 3],
        ambient_occlusion: true,
        ground: true,
        ground_color: [0.8; 3],
        lights: vec![Light {
            direction: DVec3::new(0.3, 1.0, 0.4).normalize().as_vec3().to_array(),
            irradiance: [2.0; 3],
            angular_radius: 3f32.to_radians(),
        }],
        estimator,
    }
}

fn pose() -> CameraPose {
    let position = DVec3::new(0.5, 1.2, 3.5);
    let frame = level_frame(position.normalize()).unwrap();
    CameraPose::from_frame_rotation(position, DQuat::from_mat3(&frame.to_mat3()))
}

fn sphere() -> Mesh {
    let mut m = crate::shading::sphere();
    m.set_color([0.7; 3]);
    m
}

#[test]
fn a_pose_gives_the_same_pixels_whatever_its_frame_number() {
    let other = {
        let position = DVec3::new(-2.0, 0.6, 2.8);
        let frame = level_frame(position.normalize()).unwrap();
        CameraPose::from_frame_rotation(position, DQuat::from_mat3(&frame.to_mat3()))
    };
    let poses = [pose(), other];
    let cached = Renderer::new(sphere(), settings(Estimator::Cached));
    cached.plan_cache(&poses);
    let (a, rays) = cached.render(0, pose());
    // A second renderer planned alike, baking in another order on another
    // number of threads, gives the same bits for another frame number.
    let again = Renderer::new(sphere(), settings(Estimator::Cached));
    again.plan_cache(&poses);
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let _ = one.install(|| again.render(3, other));
    let (b, _) = one.install(|| again.render(17, pose()));
    assert_eq!(a.rgba, b.rgba, "cached shading: frame 0 and frame 17 of one pose");
    // Cached frames trace camera rays only; the cache's rays are its own.
    assert_eq!((rays.shadow, rays.sky), (0, 0));
    let (cache_rays, points) = cached.cache_stats().expect("the cached estimator has a cache");
    assert!(cache_rays.sky > 0 && cache_rays.shadow > 0 && points > 0);
    // Brute force draws new noise per frame number: the check can fail.
    let brute = Renderer::new(sphere(), settings(Estimator::BruteForce));
    let (c, _) = brute.render(0, pose());
    let (d, _) = brute.render(17, pose());
    assert_ne!(c.rgba, d.rgba, "brute force: frame numbers seed the noise");
    assert!(brute.cache_stats().is_none());
}

#[test]
fn the_bake_is_reported_with_progress_and_in_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.toml", &tiny_scene(&bunny(), 2, "", ""));
    let o = flyby(&["render", scene.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let events: Vec<serde_json::Value> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let bakes: Vec<_> = events.iter().filter(|e| e["event"] == "bake").collect();
    assert_eq!(bakes.len(), 2, "one bake event per frame's view: {events:?}");
    assert_eq!(
        (bakes[1]["done"].as_u64(), bakes[1]["total"].as_u64()),
        (Some(2), Some(2))
    );
    let summary = events.iter().find(|e| e["event"] == "summary").unwrap();
    assert!(summary["cache_points"].as_u64().unwrap() > 0, "{summary}");
    assert!(summary["cache_mrays"].as_f64().unwrap() > 0.0, "{summary}");
    let bake = summary["bake_s"].as_f64().unwrap();
    assert!(bake > 0.0 && bake < summary["wall_s"].as_f64().unwrap(), "{summary}");
    // Brute force has no cache: the figures are null.
    let o = flyby(&[
        "render",
        scene.to_str().unwrap(),
        "--json",
        "--set",
        "render.estimator=\"brute-force\"",
        "-o",
        dir.path().join("brute").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(!text.contains("\"bake\""), "{text}");
    assert!(text.contains("\"cache_points\":null"), "{text}");
}

/// The figures of the docs' "Shading cache" table: frames 29–31 of
/// `scenes/dragon.toml` at 480×270, cached and brute force at 16 samples,
/// against brute force at 4096 samples; per frame the differences, and
/// over the three frames the temporal-derivative error
/// `mean |(I_t − I_{t−1}) − (R_t − R_{t−1})|` in levels (flicker); and the
/// bias: the mean signed difference over 16×16-pixel tiles, beside that of
/// a second, independent reference (seed 1).
/// Minutes in a release build:
/// `cargo test --release --test it estimator_figures -- --ignored --nocapture`.
#[test]
#[ignore = "long: run with --release --ignored --nocapture"]
fn estimator_figures() {
    let dir = tempfile::tempdir().unwrap();
    let scene = repo().join("scenes/dragon.toml");
    let render = |name: &str, extra: &[&str]| -> Vec<Vec<f64>> {
        let out = dir.path().join(name);
        let mut args = vec![
            "render",
            scene.to_str().unwrap(),
            "-q",
            "--frames",
            "29..=31",
            "--width",
            "480",
            "--height",
            "270",
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = flyby(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        (29..=31)
            .map(|f| {
                let img = image::open(out.join(format!("dragon_{f:04}.png"))).unwrap().to_rgb8();
                img.as_raw().iter().map(|&v| f64::from(v)).collect()
            })
            .collect()
    };
    let brute = "render.estimator=\"brute-force\"";
    let reference = render("reference", &["--set", brute, "--samples", "4096"]);
    let second = render(
        "second",
        &["--set", brute, "--samples", "4096", "--set", "render.seed=1"],
    );
    // Per 16×16 tile of frame 30, the mean signed difference (levels).
    let tiles = |a: &[f64], b: &[f64]| -> Vec<f64> {
        let (w, h) = (480usize, 270usize);
        let mut out = Vec::new();
        for ty in 0..h / 16 {
            for tx in 0..w / 16 {
                let mut sum = 0.0;
                for y in ty * 16..ty * 16 + 16 {
                    for x in tx * 16..tx * 16 + 16 {
                        for c in 0..3 {
                            let i = (y * w + x) * 3 + c;
                            sum += a[i] - b[i];
                        }
                    }
                }
                out.push(sum / (16.0 * 16.0 * 3.0));
            }
        }
        out
    };
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let largest = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let noise = tiles(&second[1], &reference[1]);
    println!(
        "two references: tile means rms {:.3}, largest {:.3} levels",
        rms(&noise),
        largest(&noise)
    );
    for (name, frames) in [
        ("cached, 16 samples", render("cached", &[])),
        ("brute force, 16 samples", render("brute", &["--set", brute])),
    ] {
        for (k, (f, r)) in frames.iter().zip(&reference).enumerate() {
            println!("{name}: frame {}: {:?}", 29 + k, difference(r, f, 2.0));
        }
        let mut sum = 0.0;
        let mut n = 0usize;
        for t in 1..frames.len() {
            for i in 0..frames[t].len() {
                let d = (frames[t][i] - frames[t - 1][i]) - (reference[t][i] - reference[t - 1][i]);
                sum += d.abs();
                n += 1;
            }
        }
        println!("{name}: temporal-derivative error {:.3} levels", sum / n as f64);
        let bias = tiles(&frames[1], &reference[1]);
        println!(
            "{name}: frame 30 tile means rms {:.3}, largest {:.3} levels",
            rms(&bias),
            largest(&bias)
        );
    }
}

/// A soft shadow's penumbra with the cache is as wide and where the
/// reference's is: the bunny's tail's shadow on the ground in frame 30 of
/// `scenes/bunny.toml` (640×360, a 6° light), its luminance across the edge
/// (columns 428–467) averaged over four bands of 4 rows (250–265), against
/// brute force at 2048 samples. docs/performance.md quotes the figures.
#[test]
#[ignore = "long: run with --release --ignored --nocapture"]
fn penumbra_profile() {
    let dir = tempfile::tempdir().unwrap();
    let scene = repo().join("scenes/bunny.toml");
    let luminance = |name: &str, extra: &[&str]| -> Vec<f64> {
        let img = render_one(dir.path(), &scene, name, ("30", "bunny_0030.png"), extra);
        assert_eq!(img.dimensions(), (640, 360));
        img.pixels()
            .map(|p| p.0.iter().map(|&v| f64::from(v)).sum::<f64>() / 3.0)
            .collect()
    };
    let reference = luminance(
        "reference",
        &["--samples", "2048", "--set", "render.estimator=\"brute-force\""],
    );
    let cached = luminance("cached", &[]);
    // The 10 % and 90 % points of a rising edge (pixels from its start).
    let edge = |p: &[f64]| -> (f64, f64) {
        let (lo, hi) = p.iter().fold((f64::MAX, f64::MIN), |(l, h), &v| (l.min(v), h.max(v)));
        let cross = |level: f64| {
            let i = p.iter().position(|&v| v > level).unwrap();
            i as f64 - 1.0 + (level - p[i - 1]) / (p[i] - p[i - 1])
        };
        (cross(lo + 0.1 * (hi - lo)), cross(lo + 0.9 * (hi - lo)))
    };
    for band in 0..4 {
        let rows = 250 + 4 * band..254 + 4 * band;
        let profile = |img: &[f64]| -> Vec<f64> {
            (428..468)
                .map(|x| rows.clone().map(|y| img[y * 640 + x]).sum::<f64>() / rows.len() as f64)
                .collect()
        };
        let (r, c) = (profile(&reference), profile(&cached));
        let ((r10, r90), (c10, c90)) = (edge(&r), edge(&c));
        let largest = r.iter().zip(&c).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        eprintln!(
            "rows {}–{}: 10–90 % width {:.2} px (reference {:.2}), 10 % point {:.2} px ({:.2}), largest difference {largest:.2} levels",
            rows.start,
            rows.end - 1,
            c90 - c10,
            r90 - r10,
            c10,
            r10
        );
        assert!(
            ((c90 - c10) / (r90 - r10) - 1.0).abs() < 0.05,
            "width {} against {}",
            c90 - c10,
            r90 - r10
        );
        assert!((c10 - r10).abs() < 0.5, "edge at {c10} against {r10}");
        assert!(largest < 2.0, "{largest} levels");
    }
}

/// The OBJ text of a grid of `CELLS × CELLS` squares (two triangles each)
/// over x in [−1, 1] and y in [`y0`, `y0` + 1.2], at z = `slope` · y, every
/// vertex with the normal `normal`: small triangles on a test's frame.
fn grid_obj(y0: f64, slope: f64, normal: &str) -> String {
    const CELLS: usize = 24;
    let mut obj = String::new();
    for j in 0..=CELLS {
        for i in 0..=CELLS {
            let (x, y) = (-1.0 + 2.0 * i as f64 / CELLS as f64, y0 + 1.2 * j as f64 / CELLS as f64);
            obj += &format!("v {x} {y} {}\nvn {normal}\n", slope * y);
        }
    }
    let at = |i: usize, j: usize| j * (CELLS + 1) + i + 1;
    for j in 0..CELLS {
        for i in 0..CELLS {
            let [a, b, c, d] = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
            obj += &format!("f {a}//{a} {b}//{b} {c}//{c}\nf {a}//{a} {c}//{c} {d}//{d}\n");
        }
    }
    obj
}

/// The mesh of `obj` without a ground under one soft light from `light`,
/// seen from (0, 0, 4) with a vertical field of view of `fov_deg`: the
/// cached frame at 8 samples and brute force's at 256.
fn cached_and_brute(obj: &str, light: DVec3, fov_deg: f64) -> (FrameImage, FrameImage) {
    let (mesh, _) = Mesh::from_obj_text(std::path::Path::new("test.obj"), obj, |_| {
        Err(std::io::ErrorKind::NotFound.into())
    })
    .unwrap();
    let scene = |estimator, samples| RenderSettings {
        ground: false,
        samples,
        fov_y: fov_deg.to_radians(),
        lights: vec![Light {
            direction: light.normalize().as_vec3().to_array(),
            irradiance: [2.0; 3],
            angular_radius: 3f32.to_radians(),
        }],
        ..settings(estimator)
    };
    let position = DVec3::new(0.0, 0.0, 4.0);
    let frame = level_frame(position.normalize()).unwrap();
    let pose = CameraPose::from_frame_rotation(position, DQuat::from_mat3(&frame.to_mat3()));
    let cached = Renderer::new(mesh.clone(), scene(Estimator::Cached, 8));
    cached.plan_cache(&[pose]);
    let (c, _) = cached.render(0, pose);
    let (b, _) = Renderer::new(mesh, scene(Estimator::BruteForce, 256)).render(0, pose);
    (c, b)
}

/// A strip of small triangles whose faces turn from the light while their
/// vertex normals turn towards it (as on the bunny's chin), under a plate
/// that keeps the light off: its radiance is the sky's alone, which the
/// cache must not lose to the light's share of its vertices' shadowing
/// (that made dark specks, here a black strip).
#[test]
fn a_shadowed_face_turned_from_the_light_keeps_its_sky() {
    // The strip's plane z = 0.4 y has the face normal (0, −0.4, 1); its
    // vertex normals (0, 0.5, 1) face the light (0, 1, 0.3); the plate at
    // y = 1 covers every light ray from the strip.
    let mut obj = grid_obj(-0.8, 0.4, "0 0.5 1");
    let plate = 25 * 25;
    for (x, z) in [(-3, -3), (3, -3), (3, 3), (-3, 3)] {
        obj += &format!("v {x} 1 {z}\nvn 0 1 0\n");
    }
    let [a, b, c, d] = [1, 2, 3, 4].map(|k| plate + k);
    obj += &format!("f {a}//{a} {c}//{c} {b}//{b}\nf {a}//{a} {d}//{d} {c}//{c}\n");
    let (c, b) = cached_and_brute(&obj, DVec3::new(0.0, 1.0, 0.3), 40.0);
    // The strip fills the rows across the frame's middle; compare its mean.
    let (w, h) = (c.width as usize, c.height as usize);
    let strip = |img: &FrameImage| {
        let rows = h / 2 - 4..h / 2 + 4;
        let values: Vec<f32> = rows
            .flat_map(|y| (4..w - 4).map(move |x| y * w + x))
            .map(|k| img.rgba[k][1])
            .collect();
        values.iter().sum::<f32>() / values.len() as f32
    };
    let (cached, brute) = (strip(&c), strip(&b));
    eprintln!("strip's mean radiance: cached {cached}, brute force {brute}");
    assert!(brute > 0.05, "the sky lights the strip: {brute}");
    assert!(
        (cached - brute).abs() < 0.02 * brute,
        "cached {cached}, brute force {brute}"
    );
}

/// A grid of small triangles with a flap a hair over its middle vertex
/// (2e-4 bounding radii, as the 48k dragon's surface folds over itself):
/// the vertex sees no sky and no light, yet the camera sees the flap and
/// the grid around it lit, as brute force shows. The cache must not paint
/// the vertex's dark around it.
#[test]
fn a_vertex_under_a_fold_does_not_darken_its_triangles() {
    let mut obj = grid_obj(-0.6, 0.0, "0 0 1");
    // The grid's bounding radius is √(1 + 0.36); the flap covers its middle
    // vertex, (0, 0, 0), to within half a degree of its horizon.
    let h = 2e-4 * (1.36f64).sqrt();
    let flap = 25 * 25;
    for (x, y) in [(-0.03, -0.02), (0.03, -0.02), (0.0, 0.035)] {
        obj += &format!("v {x} {y} {h}\nvn 0 0 1\n");
    }
    let [a, b, c] = [1, 2, 3].map(|k| flap + k);
    obj += &format!("f {a}//{a} {b}//{b} {c}//{c}\n");
    let (c, b) = cached_and_brute(&obj, DVec3::new(0.3, 0.5, 1.0), 8.0);
    // Within 4 pixels of the middle, the darkest ratio of cached to brute force.
    let (w, h) = (c.width as usize, c.height as usize);
    let darkest = (h / 2 - 4..h / 2 + 4)
        .flat_map(|y| (w / 2 - 4..w / 2 + 4).map(move |x| y * w + x))
        .map(|k| c.rgba[k][1] / b.rgba[k][1])
        .fold(f32::INFINITY, f32::min);
    eprintln!("darkest cached / brute force near the fold: {darkest}");
    assert!(darkest > 0.93, "{darkest}");
}
