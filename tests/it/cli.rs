//! The binary as a user runs it: renders, pose export, and bad input (clear
//! message, exit code 2, nothing written).

use crate::common;
// Parts of this test binary kept in their own files (one binary links
// faster than three).
#[path = "cli/commands.rs"]
mod commands;
#[path = "cli/compare.rs"]
mod compare;
#[path = "cli/exr_output.rs"]
mod exr_output;
#[path = "cli/overrides.rs"]
mod overrides;
#[path = "cli/plots.rs"]
mod plots;
#[path = "cli/png_output.rs"]
mod png_output;
#[path = "cli/turntable.rs"]
mod turntable;

use common::*;
use std::path::Path;
use std::process::Command;

#[test]
fn render_writes_every_frame_atomically_with_a_manifest() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(
        dir.path(),
        "s.toml",
        &tiny_scene(&bunny(), 3, "", "directory = \"frames\"\npattern = \"shot_###\""),
    );
    let out = flyby(&["render", scene.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let frames = dir.path().join("frames");
    assert_eq!(
        files(&frames),
        [
            ".flyby-journal.jsonl",
            "manifest.json",
            "shot_000.png",
            "shot_001.png",
            "shot_002.png"
        ]
    );
    let img = image::open(frames.join("shot_001.png")).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (64, 36));
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(frames.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["frames"].as_array().unwrap().len(), 3);
    assert_eq!(manifest["frames"][2]["file"], "shot_002.png");
    assert_eq!(manifest["mesh"]["triangles"], 3674);
    let err = stderr(&out);
    assert!(err.contains("rendered 3 frames (64×36, 4 samples/pixel"), "{err}");
}

#[test]
fn threads_and_frame_ranges_give_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.toml", &tiny_scene(&bunny(), 4, "", ""));
    let run = |name: &str, extra: &[&str]| {
        let out_dir = dir.path().join(name);
        let mut args = vec![
            "render",
            scene.to_str().unwrap(),
            "-q",
            "--output",
            out_dir.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = flyby(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(stderr(&o), "", "quiet prints nothing");
        out_dir
    };
    let one = run("one", &["--threads", "1"]);
    let two = run("two", &["--threads", "2"]);
    let part = run("part", &["--frames", "2..=3", "--threads", "2"]);
    for f in ["frame_0002.png", "frame_0003.png"] {
        let a = std::fs::read(one.join(f)).unwrap();
        assert_eq!(a, std::fs::read(two.join(f)).unwrap(), "{f}: 1 vs 2 threads");
        assert_eq!(a, std::fs::read(part.join(f)).unwrap(), "{f}: full run vs range");
    }
    assert_eq!(
        files(&part),
        [
            ".flyby-journal.jsonl",
            "frame_0002.png",
            "frame_0003.png",
            "manifest.json"
        ]
    );
}

/// The AVX2 and the baseline (SSE2) builds of the hot loops give the same
/// bits, so frames do not depend on the machine's vector width.
#[test]
fn vector_width_does_not_change_the_frames() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.toml", &tiny_scene(&bunny(), 2, "", ""));
    let render = |name: &str, simd: &str| {
        let out = dir.path().join(name);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_flyby"))
            .args([
                "render",
                scene.to_str().unwrap(),
                "-q",
                "--output",
                out.to_str().unwrap(),
            ])
            .env("FLYBY_SIMD", simd)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read(out.join("frame_0001.png")).unwrap()
    };
    assert_eq!(render("sse2", "sse2"), render("best", "best"));
}

#[test]
fn path_command_writes_csv_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.toml", &tiny_scene(&bunny(), 5, "", ""));
    let o = flyby(&["path", scene.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(dir.path().join("out/poses.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], flyby::poses::CSV_HEADER);
    assert_eq!(lines.len(), 6);
    let row: Vec<f64> = lines[5].split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(row.len(), 22);
    for (got, want) in row[3..6].iter().zip([3.0176, 0.6946, 2.5321]) {
        assert!((got - want).abs() < 1e-12, "end position {got} vs {want}");
    }
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("out/poses.json")).unwrap()).unwrap();
    assert_eq!(json["poses"].as_array().unwrap().len(), 5);
    assert_eq!(json["camera"]["fov_y_deg"], 40.0);
    // A planned path: no branches were solved for (zero-spin solves two).
    assert_eq!(json["path"]["branches"], 0);
    // What another tool needs: the pinhole in pixels, the placement, the axes.
    let k = &json["intrinsics"];
    let f = 18.0 / 20f64.to_radians().tan();
    assert_eq!((k["width"].as_u64(), k["height"].as_u64()), (Some(64), Some(36)));
    assert!((k["fx"].as_f64().unwrap() - f).abs() < 1e-9 && k["fy"] == k["fx"]);
    assert_eq!((k["cx"].as_f64(), k["cy"].as_f64()), (Some(32.0), Some(18.0)));
    let fov_x = 2.0 * (20f64.to_radians().tan() * 64.0 / 36.0).atan();
    assert!((k["fov_x_deg"].as_f64().unwrap() - fov_x.to_degrees()).abs() < 1e-9);
    // The bunny file is centred already (to f32 rounding); radius = 1
    // scales its bounding radius of 6.639 down.
    let placement = &json["placement"];
    assert!(
        placement["centre"]
            .as_array()
            .unwrap()
            .iter()
            .all(|c| c.as_f64().unwrap().abs() < 1e-6)
    );
    assert!(
        (placement["scale"].as_f64().unwrap() - 0.150623640862773).abs() < 1e-12,
        "{placement}"
    );
    let c = &json["conventions"];
    assert_eq!(
        (c["world_up"].as_str(), c["camera_forward"].as_str()),
        (Some("+Y"), Some("-Z"))
    );
    assert_eq!(c["quaternion_order"], "[w, x, y, z]");
    // The JSON and the CSV agree on every number.
    let q = &json["poses"][4]["orientation"];
    assert_eq!(q[0].as_f64().unwrap(), row[6]);
    let o = flyby(&["path", scene.to_str().unwrap(), "--csv", "-"]);
    assert_eq!(String::from_utf8(o.stdout).unwrap(), csv);
}

/// A bad-input run: exit code 2, the message, and no output written.
fn fails(args: &[&str], message: &str, out_dir: &std::path::Path) {
    let o = flyby(args);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.starts_with(&format!("error: {message}")),
        "got: {err}\nwanted: {message}"
    );
    assert!(!err.contains("panicked"));
    assert!(files(out_dir).is_empty(), "wrote {:?}", files(out_dir));
}

/// Only rendering allocates frame buffers: `path` takes a frame size whose
/// buffers (with EXR passes, 256 B a pixel: 256 GiB at 32768²) fit in no
/// memory this runs on, and `render` refuses it before writing anything.
#[test]
fn frames_beyond_memory_are_refused_by_render_only() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.toml", &tiny_scene(&bunny(), 2, "", ""));
    let s = scene.to_str().unwrap();
    let huge = ["--width", "32768", "--height", "32768"];
    let o = flyby(&[&["path", s][..], &huge, &["--csv", "-"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.path().join("frames");
    let prefix = format!(
        "scene {s}: render.width × render.height = 32768 × 32768 needs 256.0 GiB of frame buffers, more than the "
    );
    let args = [
        &["render", s, "-q", "--format", "exr", "--output", out.to_str().unwrap()][..],
        &huge,
    ]
    .concat();
    fails(&args, &prefix, &out);
}

#[test]
fn bad_meshes_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("out");
    let cases = [
        (
            "missing.obj",
            None,
            "scene {S}: mesh.path: cannot read mesh {D}/missing.obj: No such file or directory (os error 2)",
        ),
        (
            "bad.obj",
            Some("v 0 0 0\nv 1 0 zero\nv 0 1 0\nf 1 2 3\n"),
            "scene {S}: mesh.path: mesh {D}/bad.obj: not a valid OBJ file: position parse error (line 2: `v 1 0 zero`)",
        ),
        (
            "empty.obj",
            Some("# no faces\nv 0 0 0\n"),
            "scene {S}: mesh.path: mesh {D}/empty.obj: it has no triangles",
        ),
        (
            "nan.obj",
            Some("v 0 0 0\nv 1 0 0\nv 0 NaN 0\nf 1 2 3\n"),
            "scene {S}: mesh.path: mesh {D}/nan.obj: a vertex has a coordinate that is not a finite number within f32's range (±3.4e38) (line 3: `v 0 NaN 0`)",
        ),
        (
            "point.obj",
            Some("v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n"),
            "scene {S}: mesh.path: mesh {D}/point.obj: every triangle has zero area (1 of them)",
        ),
        (
            "notgz.obj.gz",
            Some("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
            "scene {S}: mesh.path: mesh {D}/notgz.obj.gz: not a valid gzip file: invalid gzip header",
        ),
    ];
    for (name, text, message) in cases {
        if let Some(t) = text {
            write(d, name, t);
        }
        let scene = write(d, "s.toml", &tiny_scene(&d.join(name), 2, "", ""));
        let message = message
            .replace("{S}", scene.to_str().unwrap())
            .replace("{D}", d.to_str().unwrap());
        fails(&["render", scene.to_str().unwrap()], &message, &out);
    }
}

#[test]
fn bad_scenes_flags_and_paths_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("out");
    let missing = d.join("nope.toml");
    fails(
        &["render", missing.to_str().unwrap()],
        &format!(
            "{}: cannot read the scene file: No such file or directory",
            missing.display()
        ),
        &out,
    );

    let scene = write(d, "typo.toml", &tiny_scene(&bunny(), 2, "sampels = 4", ""));
    fails(
        &["render", scene.to_str().unwrap()],
        &format!("{}:21:1: unknown field `sampels`", scene.display()),
        &out,
    );

    let scene = write(d, "s.toml", &tiny_scene(&bunny(), 2, "", ""));
    fails(
        &["render", scene.to_str().unwrap(), "--frames", "1..9"],
        "--frames 1..9: the scene has 2 frames, numbered 0 to 1 (0..2 names them all)",
        &out,
    );

    // An output "directory" that is a file: nothing can be created in it.
    write(d, "blocker", "");
    let scene = write(
        d,
        "blocked.toml",
        &tiny_scene(&bunny(), 2, "", "directory = \"blocker/frames\""),
    );
    fails(
        &["render", scene.to_str().unwrap()],
        &format!(
            "output directory {}/blocker/frames: cannot create the directory",
            d.display()
        ),
        &out,
    );

    let o = flyby(&["render", scene.to_str().unwrap(), "--threads", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("invalid value '0' for '--threads <N>'"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn camera_inside_the_bounding_sphere_is_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let text = tiny_scene(&bunny(), 3, "", "").replace("radius = 1.0", "radius = 4.5");
    let scene = write(dir.path(), "s.toml", &text);
    let o = flyby(&["render", scene.to_str().unwrap(), "-q"]);
    assert!(o.status.success());
    assert_eq!(
        stderr(&o),
        "warning: the camera is inside the mesh's bounding sphere (radius 4.500) in frames 0..=2 (nearest 4.000 at frame 1); parts of the mesh may be behind it or clipped\n\
         warning: the object leaves the frame in frames 0..=2 (by up to 46.0° beyond the edge of the view, at frame 0); move the keyframes out or widen camera.fov_y_deg\n"
    );
}

/// Two scenes left to the default folder: the second is refused before it
/// writes anything, with the first's frames and manifest untouched; the
/// first, edited, renders over its own frames, and the second renders
/// where it is told to.
#[test]
fn a_folder_holding_another_scenes_render_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let text = tiny_scene(&bunny(), 2, "", "");
    let a = write(d, "a.toml", &text);
    let b = write(d, "b.toml", &text);
    assert!(flyby(&["render", a.to_str().unwrap(), "-q"]).status.success());
    let out = d.join("out");
    let before = snapshot(&out);
    let o = flyby(&["render", b.to_str().unwrap(), "-q"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        format!(
            "error: output directory {0}/out: it holds a render of {1} ({0}/out/manifest.json); \
             give {0}/b.toml a folder of its own (output.directory in the scene, or --output), or remove that render first\n",
            d.display(),
            std::fs::canonicalize(&a).unwrap().display()
        )
    );
    // Its bake's default file is that folder's too.
    let o = flyby(&["bake", b.to_str().unwrap(), "-q"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("it holds a render of"), "{}", stderr(&o));
    // So are its exports' default files and its report page.
    for args in [&["export", "--transforms"][..], &["export"], &["report"]] {
        let o = flyby(&[&args[..1], &[b.to_str().unwrap()], &args[1..]].concat());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains("it holds a render of"), "{args:?}: {}", stderr(&o));
    }
    assert_eq!(before, snapshot(&out), "{:?}", files(&out));
    std::fs::write(&a, text.replace("width = 64", "width = 48")).unwrap();
    assert!(flyby(&["render", a.to_str().unwrap(), "-q"]).status.success());
    let elsewhere = d.join("b-frames");
    let o = flyby(&["render", b.to_str().unwrap(), "-q", "-o", elsewhere.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// A file under a frame's name that flyby did not write (the user's own
/// image) in a folder that is not a render's is not replaced: the render
/// is refused and writes nothing. flyby's own frames are replaced as ever.
#[test]
fn a_file_that_flyby_did_not_write_under_a_frames_name_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(d, "s.toml", &tiny_scene(&bunny(), 2, "", ""));
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    image::RgbImage::new(8, 8).save(out.join("frame_0001.png")).unwrap();
    let before = snapshot(&out);
    let o = flyby(&["render", scene.to_str().unwrap(), "-q"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        format!(
            "error: output directory {0}/out: {0}/out/frame_0001.png is not a frame that flyby wrote \
             (it carries no flyby fingerprint), and this render would replace it; move it away, \
             or render into a folder of its own (--output DIR)\n",
            d.display()
        )
    );
    assert_eq!(before, snapshot(&out), "{:?}", files(&out));
    std::fs::remove_file(out.join("frame_0001.png")).unwrap();
    for _ in 0..2 {
        let o = flyby(&["render", scene.to_str().unwrap(), "-q"]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
}

/// A shorter sequence rendered over a longer one's frames leaves them, as
/// a render leaves frames outside its range, and says so every time: a
/// video of the folder would take them in.
#[test]
fn frames_that_are_not_the_sequences_are_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(d, "s.toml", &tiny_scene(&bunny(), 4, "", ""));
    assert!(flyby(&["render", scene.to_str().unwrap(), "-q"]).status.success());
    for _ in 0..2 {
        let o = flyby(&["render", scene.to_str().unwrap(), "-q", "--set", "camera.frames=2"]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!(
                "warning: {}/out holds 2 frame files that are not this sequence's (beyond its 2 frames, \
                 or in another format: frame_0002.png … frame_0003.png); remove them before making a video of the folder\n",
                d.display()
            )),
            "{}",
            stderr(&o)
        );
    }
    assert!(d.join("out/frame_0003.png").is_file());
}

/// A path the zero-spin solver bends under the ground and round the back
/// is warned about with its figures; the default path for the same
/// keyframes is not.
#[test]
fn surprising_paths_are_warned_about_with_frames_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let keys = "[[camera.keyframe]]\nposition = [-7, 2, 5]\n[[camera.keyframe]]\nposition = [0, 2, 8.6]\n[[camera.keyframe]]\nposition = [7, 2, 5]\n";
    let scene = |orientation: &str| {
        format!(
            "[mesh]\npath = \"{}\"\nradius = 1\n[camera]\nframes = 24\n{orientation}\n{keys}[render]\nwidth = 64\nheight = 36\n",
            bunny().display()
        )
    };
    let bent = write(dir.path(), "bent.toml", &scene("orientation = \"zero-spin\""));
    let o = flyby(&[
        "path",
        bent.to_str().unwrap(),
        "--csv",
        "/dev/null",
        "--json",
        "/dev/null",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("warning: the path leaves the keyframes' elevations by 34.2° (near frame 16); camera.orientation = \"rmdf\" (the default) keeps the path where the keyframes are"), "{err}");
    assert!(
        err.contains("warning: the camera is below the ground plane (y = -0.727) in frames 12..=19"),
        "{err}"
    );
    let planned = write(dir.path(), "planned.toml", &scene(""));
    let o = flyby(&[
        "path",
        planned.to_str().unwrap(),
        "--csv",
        "/dev/null",
        "--json",
        "/dev/null",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
}

#[test]
fn mtl_diffuse_colours_are_used_and_can_be_overridden() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(
        d,
        "two.mtl",
        "newmtl red\nKd 0.9 0.05 0.05\nnewmtl blue\nKd 0.05 0.05 0.9\n",
    );
    // Two big triangles facing +Z, left red and right blue.
    write(
        d,
        "two.obj",
        "mtllib two.mtl\nv -2 -1 0\nv 0 -1 0\nv -1 1 0\nv 0 -1 0\nv 2 -1 0\nv 1 1 0\nusemtl red\nf 1 2 3\nusemtl blue\nf 4 5 6\n",
    );
    let scene_text = |color: &str| {
        tiny_scene(&d.join("two.obj"), 1, "ground = false\nsamples = 1", "")
            .replace("[[camera.keyframe]]\nposition = [-3.0176, 0.6946, 2.5321]\n\n[[camera.keyframe]]\nposition = [3.0176, 0.6946, 2.5321]", "[[camera.keyframe]]\nposition = [0, 0, 3]\n\n[[camera.keyframe]]\nposition = [0.6, 0, 2.939388]")
            .replace("radius = 1.0", &format!("radius = 1.0\n{color}"))
            .replace("samples = 4\n", "")
    };
    let pixel = |color: &str| {
        let scene = write(d, "s.toml", &scene_text(color));
        let o = flyby(&["render", scene.to_str().unwrap(), "-q"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let img = image::open(d.join("out/frame_0000.png")).unwrap().to_rgb8();
        (*img.get_pixel(24, 22), *img.get_pixel(40, 22))
    };
    let (left, right) = pixel("");
    assert!(
        left[0] > 2 * left[2] && right[2] > 2 * right[0],
        "MTL colours: left {left:?}, right {right:?}"
    );
    let (left, right) = pixel("color = [0.1, 0.8, 0.1]");
    assert!(
        left[1] > 2 * left[0] && right[1] > 2 * right[2],
        "override: left {left:?}, right {right:?}"
    );
}

/// Outputs into what is not a regular file: a device is written, never
/// replaced; a symbolic link keeps pointing where it did, at the new
/// contents; a FIFO gets the bytes; `-` is standard output.
#[cfg(unix)]
#[test]
fn outputs_never_replace_links_devices_or_fifos() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.toml", &tiny_scene(&bunny(), 3, "", ""));
    let s = scene.to_str().unwrap();
    let o = flyby(&["path", s, "--csv", "/dev/null"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());

    let real = dir.path().join("real.csv");
    std::fs::write(&real, "old").unwrap();
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink("real.csv", &link).unwrap();
    let o = flyby(&["path", s, "--csv", link.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_link(&link).unwrap(), Path::new("real.csv"));
    assert!(std::fs::read_to_string(&real).unwrap().starts_with("frame,t,"));

    let fifo = dir.path().join("poses.fifo");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let o = flyby(&["path", s, "--csv", fifo.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(reader.join().unwrap().starts_with("frame,t,"));
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());

    let o = flyby(&["path", s, "--csv", "-"]);
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("frame,t,"));
    assert_eq!(stderr(&o), "");
}

/// Two hundred thousand copies of one triangle, and as many of zero area:
/// both used to make the BVH build quadratic (minutes); they are dropped
/// with a warning that counts them.
#[test]
fn repeated_and_zero_area_triangles_are_dropped_with_a_count() {
    let dir = tempfile::tempdir().unwrap();
    let mut obj = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 4\n");
    obj.push_str(&"f 1 2 3\n".repeat(200_000));
    obj.push_str(&"f 1 2 4\n".repeat(200_000));
    let mesh = write(dir.path(), "many.obj", &obj);
    let scene = write(dir.path(), "s.toml", &tiny_scene(&mesh, 1, "", ""));
    let o = flyby(&["render", scene.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stderr(&o),
        format!(
            "warning: mesh {}: dropped the triangles that add nothing to an image: 200001 of zero area, 199999 repeating another\n",
            mesh.display()
        )
    );
}
