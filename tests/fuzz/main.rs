//! In-process, structure-aware fuzzing of every reader of user input: the
//! scene parser and validator (with the path solve), the OBJ/MTL loader
//! (with placement and the BVH build), the pose-file readers (CSV, JSON) and
//! the frame decoders (PNG, EXR). Inputs are mutations of valid files: byte
//! edits, and for text, edits of lines and number tokens with the values
//! that break programs (NaN, 1e300, -0, 2⁶⁴…); PNG chunks get their CRCs
//! fixed after mutation so that the decoders look further than the checksum.
//! Any panic fails the test, with the input saved to replay.
//!
//! Bounded by time: `FLYBY_FUZZ_SECONDS` per target (default 10, which CI
//! uses). A long run, as CONTRIBUTING.md gives it:
//! `FLYBY_FUZZ_SECONDS=900 cargo test --release --test fuzz -- --nocapture`.
//! `FLYBY_FUZZ_SEED` changes the inputs (default: a fixed seed per target);
//! `FLYBY_FUZZ_REPLAY=target/tmp/fuzz-failures/NAME-K.bin` replays a saved one.

#[path = "../it/common.rs"]
mod common;
mod mutate;

use mutate::{Rng, fix_png_crcs, mutate};

use flyby::image_roll::GrayFrame;
use flyby::mesh::Mesh;
use flyby::output::ImageFormat;
use flyby::output::{
    ExrCompression, FrameEncoding, FrameFacts, PngStyle, png_bytes, read_fingerprint_from, write_frame,
};
use flyby::poses::file::{self as pose_file, Convention};
use flyby::render::FrameImage;
use flyby::render::accel::Accel;
use flyby::scene::Scene;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Inputs longer than this are cut: size is not what the readers trip on.
pub(crate) const MAX_INPUT: usize = 1 << 16;

static PANIC_MESSAGE: Mutex<Option<String>> = Mutex::new(None);

/// Run `target` on mutations of `seeds` for the time budget; panics are
/// collected (and the inputs saved), then reported together.
fn fuzz(name: &str, seeds: Vec<Vec<u8>>, text: bool, target: impl Fn(&[u8])) {
    // Replaying a saved input runs it plainly, so that its panic shows whole.
    if let Ok(file) = std::env::var("FLYBY_FUZZ_REPLAY") {
        let file = Path::new(&file);
        if file
            .file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with(&format!("{name}-")))
        {
            target(&std::fs::read(file).unwrap());
        }
        return;
    }
    let seconds: f64 = std::env::var("FLYBY_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10.0);
    let seed = std::env::var("FLYBY_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x5eed)
        ^ name
            .bytes()
            .fold(0u64, |h, b| h.wrapping_mul(31).wrapping_add(u64::from(b)));
    let mut rng = Rng(seed);
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|info| {
        *PANIC_MESSAGE.lock().unwrap() = Some(info.to_string());
    }));
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-failures");
    let (start, budget) = (Instant::now(), Duration::from_secs_f64(seconds));
    let (mut runs, mut failures, mut slowest) = (0u64, Vec::new(), (Duration::ZERO, Vec::new()));
    // The seeds themselves first: they must pass too.
    let mut queue = seeds.clone();
    while start.elapsed() < budget || !queue.is_empty() {
        let mut input = queue.pop().unwrap_or_else(|| mutate(&mut rng, &seeds, text));
        if name == "png" {
            fix_png_crcs(&mut input);
        }
        let t = Instant::now();
        let result = catch_unwind(AssertUnwindSafe(|| target(&input)));
        let took = t.elapsed();
        runs += 1;
        if took > slowest.0 {
            slowest = (took, input.clone());
        }
        if result.is_err() {
            let message = PANIC_MESSAGE.lock().unwrap().take().unwrap_or_default();
            std::fs::create_dir_all(&dir).unwrap();
            let file = dir.join(format!("{name}-{}.bin", failures.len()));
            std::fs::write(&file, &input).unwrap();
            failures.push(format!("{}: {message}", file.display()));
            if failures.len() >= 10 {
                break;
            }
        }
    }
    std::panic::set_hook(hook);
    let secs = start.elapsed().as_secs_f64();
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(format!("{name}-slowest.bin")), &slowest.1).unwrap();
    println!(
        "fuzz {name}: {runs} inputs in {secs:.1} s ({:.0}/s), {} panics, slowest {:.1} ms",
        runs as f64 / secs,
        failures.len(),
        slowest.0.as_secs_f64() * 1e3
    );
    assert!(failures.is_empty(), "fuzz {name}: panics:\n{}", failures.join("\n"));
}

fn seed_scenes() -> Vec<Vec<u8>> {
    let mut seeds: Vec<Vec<u8>> = ["bunny.toml", "bunny_orbit.toml", "dragon.toml"]
        .iter()
        .map(|s| std::fs::read(common::repo().join("scenes").join(s)).unwrap())
        .collect();
    seeds.push(
        br#"[mesh]
path = "m.obj"
[camera]
frames = 5
orientation = "rmdf"
[[camera.keyframe]]
position = [3, 1, 0]
[[camera.keyframe]]
position = [0, 2, 3]
roll_deg = 30
[[camera.keyframe]]
position = [-3, 0, 0]
orientation = "free"
[[camera.keyframe]]
position = [0, -1, -3]
"#
        .to_vec(),
    );
    seeds.push(
        br#"[mesh]
path = "m.obj"
[camera]
frames = 3
phi_deg = [0, 30, 60]
[[camera.keyframe]]
position = [3, 1, 0]
[[camera.keyframe]]
position = [0, 2, 3]
[output]
pattern = "x#"
format = "exr"
"#
        .to_vec(),
    );
    seeds
}

#[test]
fn fuzz_scene_files() {
    fuzz("scene", seed_scenes(), true, |input| {
        let text = String::from_utf8_lossy(input).into_owned();
        if let Ok((scene, path)) = Scene::parse(Path::new("/fuzz/scene.toml"), text) {
            let last = scene.camera.frames - 1;
            let _ = scene.output.file_name(last);
            let _ = flyby::poses::frame_poses_of(&scene, &path, last..last + 1);
        }
    });
}

const OBJ: &str = "# a box's corner, with texture coordinates, normals and materials
mtllib m.mtl
o corner
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
vt 0 0
vt 1 0
vt 1 1
vn 0 0 1
vn 0 1 0
usemtl red
f 1/1/1 2/2/1 3/3/1 4/1/1
g side
usemtl blue
f -5//2 -4//2 -1//2
f 1 2 5
s off
";

const MTL: &str = "newmtl red
Ka 0 0 0
Kd 0.8 0.1 0.1
Ks 0.5 0.5 0.5
Ns 10
d 1
illum 2
newmtl blue
Kd 0.1 0.1 0.8
map_Kd blue.png
";

#[test]
fn fuzz_obj_and_mtl() {
    // One input is an OBJ and an MTL, split at the first NUL byte.
    let seeds = vec![format!("{OBJ}\0{MTL}").into_bytes()];
    fuzz("obj", seeds, true, |input| {
        let text = String::from_utf8_lossy(input);
        let (obj, mtl) = text.split_once('\0').unwrap_or((&text, ""));
        let mtl = mtl.as_bytes().to_vec();
        if let Ok((mut mesh, _)) = Mesh::from_obj_text(Path::new("/fuzz/m.obj"), obj, |_| Ok(mtl.clone()))
            && mesh
                .place(Path::new("/fuzz/m.obj"), flyby::mesh::UpAxis::Y, true, Some(1.0))
                .is_ok()
        {
            let (accel, _) = Accel::build(mesh.triangles());
            let _ = accel.closest(glam::Vec3A::new(0.1, 0.2, 3.0), glam::Vec3A::NEG_Z, 0.0, f32::INFINITY);
        }
    });
}

fn pose_seeds() -> (Vec<u8>, Vec<u8>) {
    let (scene, path) = Scene::load(&common::repo().join("scenes/bunny.toml")).unwrap();
    let poses = flyby::poses::frame_poses_of(&scene, &path, 0..4);
    let mut csv = Vec::new();
    flyby::poses::write_csv(&mut csv, &poses).unwrap();
    let json = serde_json::to_vec_pretty(&serde_json::json!({ "poses": poses })).unwrap();
    (csv, json)
}

#[test]
fn fuzz_pose_files() {
    let (csv, json) = pose_seeds();
    let matrix_csv = b"# a matrix layout\nframe,x,y,z,r00,r01,r02,r10,r11,r12,r20,r21,r22\n0,0,0,4,1,0,0,0,1,0,0,0,1\n1,0,0.1,4,1,0,0,0,1,0,0,0,1\n".to_vec();
    // The first byte picks the layout, so that each mutation is read as one.
    let seeds = vec![
        [b"c".to_vec(), csv].concat(),
        [b"j".to_vec(), json].concat(),
        [b"c".to_vec(), matrix_csv].concat(),
    ];
    fuzz("poses", seeds, true, |input| {
        let (kind, body) = input.split_first().map_or((b'c', &[][..]), |(k, b)| (*k, b));
        let file = if kind == b'j' { "/fuzz/p.json" } else { "/fuzz/p.csv" };
        let convention = if kind % 2 == 0 { Convention::Gl } else { Convention::Cv };
        let _ = pose_file::parse(Path::new(file), &String::from_utf8_lossy(body), convention);
    });
}

fn tiny_frame() -> FrameImage {
    let (width, height) = (12, 8);
    let n = (width * height) as usize;
    FrameImage {
        width,
        height,
        rgba: (0..n)
            .map(|i| [i as f32 / n as f32, 0.5, 0.25, (i % 3) as f32 / 2.0])
            .collect(),
        depth: (0..n)
            .map(|i| if i % 5 == 0 { f32::INFINITY } else { i as f32 })
            .collect(),
        passes: Vec::new(),
    }
}

#[test]
fn fuzz_png_frames() {
    let png = png_bytes(&tiny_frame(), PngStyle::over([0.1, 0.2, 0.3]), "abc123").unwrap();
    fuzz("png", vec![png], false, |input| {
        let _ = GrayFrame::decode(input, Some(image::ImageFormat::Png));
        let _ = read_fingerprint_from(std::io::Cursor::new(input), ImageFormat::Png);
    });
}

#[test]
fn fuzz_exr_frames() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("f.exr");
    let encoding = FrameEncoding {
        format: ImageFormat::Exr,
        png: PngStyle::over([0.0; 3]),
        exr_compression: ExrCompression::Zip,
    };
    let facts = FrameFacts {
        frame: 3,
        fps: 24.0,
        world_to_camera: std::array::from_fn(|k| f64::from(u8::from(k % 5 == 0))),
        world_to_ndc: std::array::from_fn(|k| f64::from(u8::from(k % 5 == 0))),
        fov_deg: [60.0, 40.0],
    };
    write_frame(&file, &encoding, &tiny_frame(), &facts, "abc123").unwrap();
    let exr = std::fs::read(&file).unwrap();
    fuzz("exr", vec![exr], false, |input| {
        let _ = GrayFrame::decode(input, Some(image::ImageFormat::OpenExr));
        let _ = read_fingerprint_from(std::io::Cursor::new(input), ImageFormat::Exr);
    });
}
