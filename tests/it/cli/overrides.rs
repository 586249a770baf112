//! Scene keys set on the command line (`--set`, `--width`, `--height`,
//! `--samples`), frame lists and steps, and `RAYON_NUM_THREADS`, used as a
//! user would: through the binary.

use super::common::{bunny, files, flyby, render_ok, stderr, tiny_scene, write};
use std::process::Command;

/// The manifest of a render folder.
fn manifest(dir: &std::path::Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap()
}

/// A failed command's exit code 2, first error line, and no output folder.
fn refused(args: &[&str], message: &str, out: &std::path::Path) {
    let o = flyby(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().next(), Some(format!("error: {message}").as_str()), "{err}");
    assert!(!out.exists(), "wrote {:?}", files(out));
}

#[test]
fn overrides_change_the_frames_the_manifest_and_the_fingerprint() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(d, "s.toml", &tiny_scene(&bunny(), 3, "", "pattern = \"f_##\""));
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let s = scene.to_str().unwrap();
    let set = [
        "--set",
        "render.width=40",
        "--height",
        "30",
        "--samples=2",
        "--set",
        "render.background=[1, 0, 0]",
    ];
    render_ok(&scene, &out, &set);
    assert_eq!(
        files(&out),
        [
            ".flyby-journal.jsonl",
            "f_00.png",
            "f_01.png",
            "f_02.png",
            "manifest.json"
        ]
    );
    let frame = image::open(out.join("f_01.png")).unwrap().to_rgb8();
    assert_eq!(frame.dimensions(), (40, 30));
    assert_eq!(frame.get_pixel(0, 0).0, [255, 0, 0], "the overridden background");

    let m = manifest(&out);
    assert_eq!(
        m["overrides"],
        serde_json::json!([
            "render.width=40",
            "render.background=[1, 0, 0]",
            "render.height=30",
            "render.samples=2"
        ])
    );
    let text = m["scene_text"].as_str().unwrap();
    assert!(
        text.contains("width = 40\n") && text.contains("samples = 2\n"),
        "{text}"
    );

    // verify applies the overrides the manifest records.
    let v = flyby(&["verify", o]);
    assert!(v.status.success(), "{}", stderr(&v));
    // The same overrides: nothing to redo. Other overrides make the
    // frames stale, for verify as for --resume.
    let again = flyby(&[&["render", s, "-o", o, "--resume"][..], &set].concat());
    assert!(
        stderr(&again).contains("nothing to render: 3 frames up to date"),
        "{}",
        stderr(&again)
    );
    let plain = flyby(&["verify", o, "--scene", s, "--json", "--width", "40"]);
    assert_eq!(plain.status.code(), Some(1), "{}", stderr(&plain));
    let r: serde_json::Value = serde_json::from_slice(&plain.stdout).unwrap();
    assert_eq!(r["stale"], serde_json::json!([0, 1, 2]), "{r}");
}

#[test]
fn bad_overrides_are_refused_like_bad_files_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(d, "s.toml", &tiny_scene(&bunny(), 3, "", ""));
    let s = scene.to_str().unwrap();
    let out = d.join("out");
    let o = out.to_str().unwrap();
    for (flags, message) in [
        (
            &["--set", "render.samples=abc"][..],
            "--set render.samples=abc: render.samples = \"abc\": must be a whole number",
        ),
        (
            &["--samples", "0"],
            "--samples 0: render.samples = 0: must be from 1 to 65536",
        ),
        (
            &["--width", "-5"],
            "--width -5: render.width = -5: must be from 1 to 32768",
        ),
        (
            &["--set", "render.sampels=4"],
            "--set render.sampels=4: unknown field `sampels`, expected one of `width`, `height`, `samples`, `seed`, `estimator`, `background`, `sky`, `ambient_occlusion`, `ground`, `ground_color`, `light`",
        ),
        (
            &["--set", "render.samples"],
            "--set render.samples: expected KEY=VALUE, like render.samples=64",
        ),
        (
            &["--set", "render.samples.x=1"],
            "--set render.samples.x=1: render.samples is a value, not a table: it has no key x",
        ),
        (
            &["--set", "camera.keyframe.5.roll_deg=3"],
            "--set camera.keyframe.5.roll_deg=3: camera.keyframe has 2 tables, numbered 0 to 1; there is no camera.keyframe.5",
        ),
        (
            &["--set", "output.format=tiff"],
            "--set output.format=tiff: unknown variant `tiff`, expected `png` or `exr`",
        ),
    ] {
        refused(&[&["render", s, "-o", o][..], flags].concat(), message, &out);
    }
    refused(
        &["check-roll", d.to_str().unwrap(), "--samples", "4"],
        &format!(
            "--samples 4: overrides a scene key, but {} is not a scene (.toml)",
            d.display()
        ),
        &out,
    );
}

#[test]
fn file_errors_keep_their_line_numbers_when_overrides_add_lines() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Line 25 of this scene (the [output] table's first key) is wrong.
    let text = tiny_scene(&bunny(), 3, "", "pattern = \"no_hashes\"");
    let bad_line = text.lines().position(|l| l.starts_with("pattern")).unwrap() + 1;
    let scene = write(d, "s.toml", &text);
    let out = d.join("out");
    let plain = flyby(&["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    let with = flyby(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--set",
        "mesh.color=[0.5, 0.5, 0.5]",
        "--set",
        "render.sky=[0.1, 0.1, 0.1]",
    ]);
    assert_eq!(with.status.code(), Some(2));
    let want = format!("error: {}:{bad_line}:", scene.display());
    assert!(stderr(&plain).starts_with(&want), "{}", stderr(&plain));
    assert_eq!(stderr(&with), stderr(&plain), "the same message, line and all");
    assert!(!out.exists());
}

#[test]
fn frame_lists_and_steps_render_exactly_those_frames() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(d, "s.toml", &tiny_scene(&bunny(), 12, "", "pattern = \"f_##\""));
    let out = d.join("out");
    render_ok(&scene, &out, &["--frames", "9,0..7:3", "--samples", "1"]);
    assert_eq!(
        files(&out),
        [
            ".flyby-journal.jsonl",
            "f_00.png",
            "f_03.png",
            "f_06.png",
            "f_09.png",
            "manifest.json"
        ]
    );
    let frames: Vec<u64> = manifest(&out)["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["frame"].as_u64().unwrap())
        .collect();
    assert_eq!(frames, [0, 3, 6, 9]);
    // The same frames as a whole render's, byte for byte.
    let whole = d.join("whole");
    render_ok(&scene, &whole, &["--samples", "1"]);
    for f in ["f_03.png", "f_09.png"] {
        assert_eq!(
            std::fs::read(out.join(f)).unwrap(),
            std::fs::read(whole.join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn rayon_num_threads_is_honoured_without_threads() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(d, "s.toml", &tiny_scene(&bunny(), 2, "", ""));
    let run = |env: &str, extra: &[&str]| {
        let out = d.join(format!("out{env}{}", extra.len()));
        Command::new(env!("CARGO_BIN_EXE_flyby"))
            .args(
                [
                    &["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()][..],
                    extra,
                ]
                .concat(),
            )
            .env("RAYON_NUM_THREADS", env)
            .output()
            .unwrap()
    };
    let one = run("1", &[]);
    assert!(stderr(&one).contains(", 1 threads)"), "{}", stderr(&one));
    let flag = run("1", &["--threads", "2"]);
    assert!(
        stderr(&flag).contains(", 2 threads)"),
        "--threads wins: {}",
        stderr(&flag)
    );
    let bad = run("lots", &[]);
    assert_eq!(bad.status.code(), Some(2));
    assert_eq!(
        stderr(&bad).lines().next(),
        Some("error: RAYON_NUM_THREADS=lots: expected a number of threads from 1 to 1024 (0 or empty: all cores)")
    );
    assert!(!d.join("outlots0").exists(), "nothing written");
}
