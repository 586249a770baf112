//! `flyby bake` and `render --cache FILE`: the file holds what a render
//! would bake, so every way of rendering with it (all frames, a shard, a
//! file baked for fewer frames, any thread count) gives the frames a
//! render without it gives; a file baked for anything else is refused
//! before anything is written.

use crate::common::*;
use sha2::{Digest, Sha256};
use std::path::Path;

/// Frames of the test scene.
const FRAMES: usize = 6;

fn scene(dir: &Path) -> std::path::PathBuf {
    write(
        dir,
        "s.toml",
        &tiny_scene(&bunny(), FRAMES, "", "directory = \"out\"\npattern = \"f_#\""),
    )
}

/// `flyby bake SCENE --output FILE EXTRA… --json`: its summary event.
fn bake(scene: &Path, file: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "bake",
        scene.to_str().unwrap(),
        "--output",
        file.to_str().unwrap(),
        "--json",
    ];
    args.extend_from_slice(extra);
    let o = flyby(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    let last = out.lines().last().expect("a summary line");
    serde_json::from_str(last).unwrap()
}

/// Every frame file of `dir` with its bytes.
fn frames(dir: &Path) -> Vec<(String, Vec<u8>)> {
    files(dir)
        .into_iter()
        .filter(|f| f.ends_with(".png"))
        .map(|f| (f.clone(), std::fs::read(dir.join(&f)).unwrap()))
        .collect()
}

#[test]
fn frames_rendered_with_a_baked_cache_are_the_frames_rendered_without() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path());
    let (one, two, part) = (
        dir.path().join("1.cache"),
        dir.path().join("2.cache"),
        dir.path().join("part.cache"),
    );
    let summary = bake(&s, &one, &["--threads", "1"]);
    assert_eq!(summary["event"], "summary");
    assert_eq!(summary["views"], FRAMES);
    let points = summary["cache_points"].as_u64().unwrap();
    let baked_mrays = summary["cache_mrays"].as_f64().unwrap();
    assert!(points > 1000, "{summary}");
    bake(&s, &two, &["--threads", "2"]);
    assert!(
        std::fs::read(&one).unwrap() == std::fs::read(&two).unwrap(),
        "one and two threads bake the same file"
    );
    bake(&s, &part, &["--frames", "0..2"]);

    let plain = dir.path().join("plain");
    render_ok(&s, &plain, &[]);
    let want = frames(&plain);
    assert_eq!(want.len(), FRAMES);
    for (name, extra) in [
        ("all", vec!["--cache", one.to_str().unwrap()]),
        ("part", vec!["--cache", part.to_str().unwrap()]),
        ("shard", vec!["--cache", one.to_str().unwrap(), "--shard", "1/2"]),
    ] {
        let out = dir.path().join(name);
        let mut args = vec!["render", s.to_str().unwrap(), "--json", "-o", out.to_str().unwrap()];
        args.extend_from_slice(&extra);
        let o = flyby(&args);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let got = frames(&out);
        let expected: Vec<_> = want
            .iter()
            .filter(|(f, _)| {
                name != "shard"
                    || f.trim_start_matches("f_")
                        .trim_end_matches(".png")
                        .parse::<usize>()
                        .unwrap()
                        % 2
                        == 1
            })
            .cloned()
            .collect();
        assert_eq!(got.len(), expected.len(), "{name}");
        for ((f, a), (_, b)) in got.iter().zip(&expected) {
            assert!(a == b, "{name}: {f} differs from the render without a cache file");
        }
        let stdout = String::from_utf8(o.stdout).unwrap();
        let summary: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap()).unwrap();
        assert_eq!(summary["cache_file"], extra[1], "{name}");
        let loaded = summary["cache_file_points"].as_u64().unwrap();
        if name == "part" {
            assert!(loaded > 0 && loaded < points, "{name}: {loaded} of {points}");
        } else {
            assert_eq!(loaded, points, "{name}");
            // The values were used, not baked again: only what jittered samples
            // reach beyond the pixel centres the bake traced is left.
            let mrays = summary["cache_mrays"].as_f64().unwrap();
            assert!(
                mrays < 0.5 * baked_mrays,
                "{name}: {mrays} Mrays against the bake's {baked_mrays}"
            );
        }
    }
}

/// `render SCENE --frames 0 --cache FILE EXTRA…` must fail with `message`
/// (after "error: --cache FILE: ") and write nothing.
fn refused(dir: &Path, scene: &Path, file: &Path, extra: &[&str], message: &str) {
    let out = dir.join("refused");
    let mut args = vec![
        "render",
        scene.to_str().unwrap(),
        "-q",
        "--frames",
        "0",
        "-o",
        out.to_str().unwrap(),
        "--cache",
        file.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = flyby(&args);
    assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
    assert_eq!(
        stderr(&o),
        format!("error: --cache {}: {message}\n", file.display()),
        "{extra:?}"
    );
    assert!(!out.exists(), "{extra:?}: the output folder was created");
}

#[test]
fn a_cache_file_baked_for_anything_else_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path());
    let file = dir.path().join("c.cache");
    bake(&s, &file, &[]);
    let bytes = std::fs::read(&file).unwrap();
    let again = format!("bake it again: flyby bake {} --output {}", s.display(), file.display());
    let shading = "other shading (render.sky, render.ambient_occlusion, render.ground, render.ground_color, render.seed, [[render.light]])";
    let plan = "another camera path or frame (the camera's keys, camera.fov_y_deg, render.width, render.height)";
    let from = format!("it was baked from {} for", s.display());
    refused(
        dir.path(),
        &s,
        &file,
        &["--set", "render.sky=[0.2, 0.3, 0.4]"],
        &format!("{from} {shading}; {again}"),
    );
    refused(
        dir.path(),
        &s,
        &file,
        &["--set", "render.seed=3"],
        &format!("{from} {shading}; {again}"),
    );
    refused(
        dir.path(),
        &s,
        &file,
        &["--width", "48"],
        &format!("{from} {plan}; {again}"),
    );
    refused(
        dir.path(),
        &s,
        &file,
        &["--set", "camera.fov_y_deg=30"],
        &format!("{from} {plan}; {again}"),
    );
    // Another mesh: a tetrahedron in place of the bunny.
    let tetra = write(
        dir.path(),
        "t.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    );
    let other = write(
        dir.path(),
        "t.toml",
        &tiny_scene(&tetra, FRAMES, "", "directory = \"out\"\npattern = \"f_#\""),
    );
    let o = flyby(&[
        "render",
        other.to_str().unwrap(),
        "-q",
        "--cache",
        file.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("for another mesh (mesh.path, mesh.radius, its placement); bake it again"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.path().join("out").exists());

    // Cut short, or one byte changed.
    let cut = write(dir.path(), "cut.cache", "");
    std::fs::write(&cut, &bytes[..bytes.len() - 100]).unwrap();
    let damaged = format!(
        "it is truncated or damaged (its checksum does not match); bake it again: flyby bake {} --output {}",
        s.display(),
        cut.display()
    );
    refused(dir.path(), &s, &cut, &[], &damaged);
    let mut flipped = bytes.clone();
    let middle = flipped.len() / 2;
    flipped[middle] ^= 1;
    std::fs::write(&cut, &flipped).unwrap();
    refused(dir.path(), &s, &cut, &[], &damaged);

    // Another flyby version's file, sound otherwise.
    let version = format!("\"flyby\":\"{}\"", env!("CARGO_PKG_VERSION"));
    let at = bytes
        .windows(version.len())
        .position(|w| w == version.as_bytes())
        .expect("the header names the version");
    let mut old = bytes[..bytes.len() - 32].to_vec();
    old.splice(at..at + version.len(), "\"flyby\":\"0.0.1\"".bytes());
    let length = u32::from_le_bytes(old[20..24].try_into().unwrap()) as usize;
    let shrink = version.len() - "\"flyby\":\"0.0.1\"".len();
    old[20..24].copy_from_slice(&((length - shrink) as u32).to_le_bytes());
    let digest = Sha256::digest(&old);
    old.extend_from_slice(&digest);
    std::fs::write(&cut, &old).unwrap();
    refused(
        dir.path(),
        &s,
        &cut,
        &[],
        &format!(
            "it was baked by flyby 0.0.1; this is flyby {}; bake it again: flyby bake {} --output {}",
            env!("CARGO_PKG_VERSION"),
            s.display(),
            cut.display()
        ),
    );
    // The good file still renders, and a sample count of its own is no change.
    render_ok(
        &s,
        &dir.path().join("ok"),
        &["--frames", "0", "--samples", "2", "--cache", file.to_str().unwrap()],
    );
}

#[test]
fn bake_writes_beside_the_frames_by_default_and_replaces_only_its_own_file() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene(dir.path());
    // The default place: shading.cache in the scene's output folder.
    let o = flyby(&["bake", s.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o), "");
    let file = dir.path().join("out/shading.cache");
    let first = std::fs::read(&file).unwrap();
    let o = flyby(&["bake", s.to_str().unwrap(), "-q", "--output", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::read(&file).unwrap() == first,
        "a second bake writes the same bytes"
    );
    assert_eq!(
        files(&dir.path().join("out")),
        ["shading.cache"],
        "no temporary file is left"
    );
}
