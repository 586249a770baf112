//! Faults during a render: SIGKILL at many points, the output folder
//! removed under a run, a full disk. Each ends with every final-named frame
//! whole and right (what `verify` checks), and `--resume` reaching the
//! frames of an uninterrupted run byte for byte.
#![cfg(unix)]

use crate::common;
use common::*;
use std::io::BufRead;
use std::path::Path;
use std::process::{Child, Command, Stdio};

const FRAMES: usize = 8;

fn scene(dir: &Path) -> std::path::PathBuf {
    let text = tiny_scene(&bunny(), FRAMES, "", "").replace(
        "width = 64\nheight = 36\nsamples = 4",
        "width = 160\nheight = 90\nsamples = 4",
    );
    write(dir, "s.toml", &text)
}

fn frame_files(dir: &Path) -> Vec<String> {
    files(dir).into_iter().filter(|f| f.ends_with(".png")).collect()
}

/// Every final-named frame in `dir` decodes and carries its fingerprint:
/// `verify` finds nothing corrupt or stale.
fn only_whole_frames(dir: &Path, scene: &Path) {
    let o = flyby(&[
        "verify",
        dir.to_str().unwrap(),
        "--scene",
        scene.to_str().unwrap(),
        "--json",
    ]);
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|_| panic!("{}", stderr(&o)));
    assert_eq!(r["corrupt"], serde_json::json!([]), "{r}");
    assert_eq!(r["stale"], serde_json::json!([]), "{r}");
}

/// `--resume` completes the run, and its frames are the clean run's.
fn resume_matches(scene: &Path, out: &Path, clean: &Path) {
    render_ok(scene, out, &["--resume"]);
    assert_eq!(frame_files(out), frame_files(clean));
    for f in frame_files(clean) {
        assert!(
            std::fs::read(out.join(&f)).unwrap() == std::fs::read(clean.join(&f)).unwrap(),
            "{f}"
        );
    }
    assert!(!files(out).iter().any(|f| f.ends_with(".partial")), "{:?}", files(out));
}

fn clean_run(dir: &Path, scene: &Path) -> std::path::PathBuf {
    let clean = dir.join("clean");
    render_ok(scene, &clean, &[]);
    clean
}

/// Read the render's JSON lines until `frames` frames are done.
fn wait_for_frames(child: &mut Child, frames: usize) {
    let lines = std::io::BufReader::new(child.stdout.as_mut().unwrap()).lines();
    let mut done = 0;
    for line in lines {
        if done >= frames {
            break;
        }
        if line.unwrap().contains("\"event\":\"frame\"") {
            done += 1;
        }
    }
}

/// SIGKILL at once and after fixed numbers of finished frames (a frame in
/// flight, a write under way); after each, the folder holds only whole
/// frames and a resume completes it to the clean run's very bytes.
#[test]
fn sigkill_at_many_points_then_resume() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene(dir.path());
    let clean = clean_run(dir.path(), &scene);
    // Points fixed by the run's own progress, not by the clock, so that
    // the test does the same on a fast machine and a slow one.
    for (k, frames) in [0, 1, 3, 6].into_iter().enumerate() {
        let out = dir.path().join(format!("killed-{k}"));
        let mut child = spawn_render(&scene, &out, &[]);
        if frames > 0 {
            wait_for_frames(&mut child, frames);
        }
        child.kill().unwrap();
        child.wait().unwrap();
        if out.exists() {
            only_whole_frames(&out, &scene);
        }
        resume_matches(&scene, &out, &clean);
    }
}

/// The output folder removed mid-run: the render stops with exit 2 and a
/// message naming the frame it could not write, and `--resume` rebuilds it.
/// The folder is first renamed away, in one step, because `remove_dir_all`
/// races the frames still being written into it (ENOTEMPTY).
#[test]
fn output_folder_removed_mid_run() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene(dir.path());
    let clean = clean_run(dir.path(), &scene);
    let out = dir.path().join("gone");
    let mut child = spawn_render(&scene, &out, &[]);
    wait_for_frames(&mut child, 2);
    let moved = dir.path().join("moved away");
    std::fs::rename(&out, &moved).unwrap();
    let o = child.wait_with_output().unwrap();
    std::fs::remove_dir_all(&moved).unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.starts_with(&format!("error: writing {}/frame_", out.display()))
            && err.trim_end().ends_with("No such file or directory (os error 2)"),
        "{err}"
    );
    resume_matches(&scene, &out, &clean);
}

/// A full disk: a tmpfs of three frames' size (where one can be mounted,
/// as root; elsewhere the test says so and passes). The run stops with exit
/// 2 and a message naming the file, the final-named frames are whole, and
/// once there is room `--resume` completes the run.
#[test]
fn disk_full() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene(dir.path());
    let clean = clean_run(dir.path(), &scene);
    let frame_bytes = std::fs::metadata(clean.join("frame_0000.png")).unwrap().len();
    let small = dir.path().join("small");
    std::fs::create_dir(&small).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", &format!("size={}", 3 * frame_bytes + 8192)])
        .arg("tmpfs")
        .arg(&small)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        skipped(
            "faults::disk_full",
            "cannot mount a tmpfs here (not root?); file_size_limit covers the failing write",
        );
        return;
    }
    let out = small.join("out");
    let o = flyby(&[
        "render",
        scene.to_str().unwrap(),
        "-q",
        "--output",
        out.to_str().unwrap(),
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with(&format!("error: writing {}/", out.display()))
            && err.trim_end().ends_with("No space left on device (os error 28)"),
        "{err}"
    );
    assert!(frame_files(&out).len() < FRAMES);
    only_whole_frames(&out, &scene);
    // Room again: move the folder off the small disk and resume there.
    let moved = dir.path().join("moved");
    copy_dir(&out, &moved);
    let _ = Command::new("umount").arg(&small).status();
    resume_matches(&scene, &moved, &clean);
}

/// A file-size limit (`ulimit -f`) below one frame: the first write fails
/// as on a full disk, exit 2 with a message naming the file, nothing is
/// left under a final name, and without the limit `--resume` completes.
#[test]
fn file_size_limit() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene(dir.path());
    let clean = clean_run(dir.path(), &scene);
    let frame_bytes = std::fs::metadata(clean.join("frame_0000.png")).unwrap().len();
    let out = dir.path().join("limited");
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -f {} && exec \"$0\" \"$@\"", frame_bytes / 2 / 512))
        .arg(env!("CARGO_BIN_EXE_flyby"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "-q",
            "--output",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with(&format!("error: writing {}/frame_0000.png", out.display()))
            && err.trim_end().ends_with("File too large (os error 27)"),
        "{err}"
    );
    assert_eq!(frame_files(&out), Vec::<String>::new());
    assert!(
        !files(&out).iter().any(|f| f.ends_with(".partial")),
        "{:?}",
        files(&out)
    );
    resume_matches(&scene, &out, &clean);
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for f in files(from) {
        std::fs::copy(from.join(&f), to.join(&f)).unwrap();
    }
}

/// A frame overwritten with garbage, two frames swapped, and one replaced
/// by another valid PNG: `verify` rejects each, and `--resume` re-renders
/// exactly those.
#[test]
fn resume_rerenders_what_verify_rejects() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene(dir.path());
    let clean = clean_run(dir.path(), &scene);
    let out = dir.path().join("damaged");
    copy_dir(&clean, &out);
    let file = |i: usize| out.join(format!("frame_{i:04}.png"));
    std::fs::write(file(1), b"garbage").unwrap();
    let (a, b) = (std::fs::read(file(2)).unwrap(), std::fs::read(file(3)).unwrap());
    std::fs::write(file(2), b).unwrap();
    std::fs::write(file(3), a).unwrap();
    image::RgbImage::new(160, 90).save(file(5)).unwrap();
    let o = flyby(&["verify", out.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(1));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["corrupt"], serde_json::json!([1]));
    assert_eq!(r["stale"], serde_json::json!([2, 3, 5]));
    let o = flyby(&[
        "render",
        scene.to_str().unwrap(),
        "--resume",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(&format!("rendered 4 frames ({} up to date, kept)", FRAMES - 4)),
        "{}",
        stderr(&o)
    );
    resume_matches(&scene, &out, &clean);
}
