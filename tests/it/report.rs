//! `flyby report` as a user meets it: the page of a render folder and of a
//! scene, opened in headless Chromium from `file://` where Chromium and
//! playwright-core are installed (the test says it skips otherwise).

use crate::common::*;
use std::path::Path;
use std::process::Command;

/// The share of the silhouettes' union where the browser's view through
/// the camera and flyby's frame disagree may be at most this: both are the
/// same pinhole, so only the outline's pixels (antialiasing against
/// rasterisation, and flyby's tent filter) differ.
const MIN_SILHOUETTE_IOU: f64 = 0.98;

/// A bunny fly-by with no ground over a transparent background, so that a
/// PNG frame's alpha is the object's coverage.
fn transparent_scene(dir: &Path, frames: usize) -> std::path::PathBuf {
    let text = tiny_scene(
        &bunny(),
        frames,
        "ground = false\nbackground = \"transparent\"",
        "directory = \"out\"",
    )
    .replace("width = 64", "width = 320")
    .replace("height = 36", "height = 180");
    write(dir, "s.toml", &text)
}

#[test]
fn a_render_folder_gets_its_page_and_a_scene_one_without_frames() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = transparent_scene(d, 8);
    let s = scene.to_str().unwrap();
    // The scene's page, before any render: into its output directory.
    let o = flyby(&["report", s]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o), format!("wrote {}\n", d.join("out/report.html").display()));
    let page = std::fs::read_to_string(d.join("out/report.html")).unwrap();
    assert!(page.contains("\"frame_files\":null"), "no frames yet");
    render_ok(&scene, &d.join("out"), &[]);
    // The scene's page once it is rendered there is the render's, not a
    // frameless page over it.
    let o = flyby(&["report", s, "--no-image-check"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).starts_with(&format!("note: {} holds a render of {s}", d.join("out").display())),
        "{}",
        stderr(&o)
    );
    let page = std::fs::read_to_string(d.join("out/report.html")).unwrap();
    assert!(page.contains("\"file\":\"frame_0003.png\""));
    let o = flyby(&["report", d.join("out").to_str().unwrap(), "--no-image-check"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let page = std::fs::read_to_string(d.join("out/report.html")).unwrap();
    // Frames by relative path, not copied; three.js and its licence inline.
    assert!(
        page.contains("\"file\":\"frame_0003.png\""),
        "frames referenced beside the page"
    );
    assert!(
        page.contains("Copyright © 2010-2026 three.js authors"),
        "the licence travels with three.js"
    );
    // Nothing from the network: no external script, style or image.
    for external in ["src=\"http", "href=\"http", "<link", "import("] {
        assert!(!page.contains(external), "{external}");
    }
    assert_eq!(files(&d.join("out")).iter().filter(|f| f.ends_with(".html")).count(), 1);

    // A page in another folder names the frames relative to itself.
    let o = flyby(&[
        "report",
        d.join("out").to_str().unwrap(),
        "--no-image-check",
        "-o",
        d.join("pages/r.html").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let page = std::fs::read_to_string(d.join("pages/r.html")).unwrap();
    assert!(page.contains("\"file\":\"../out/frame_0003.png\""));
}

#[test]
fn the_page_in_chromium_plays_the_frames_and_looks_through_the_exact_camera() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = transparent_scene(d, 8);
    render_ok(&scene, &d.join("out"), &[]);
    // A missing frame is a gap, not an error.
    std::fs::remove_file(d.join("out/frame_0006.png")).unwrap();
    let o = flyby(&["report", d.join("out").to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));

    let chromium = std::env::var("FLYBY_CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    let has_playwright = Command::new("node")
        .args(["-e", "require.resolve('playwright-core')"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !Path::new(&chromium).exists() || !has_playwright {
        skipped(
            "report::the_page_in_chromium_plays_the_frames_and_looks_through_the_exact_camera",
            &format!(
                "the browser check: needs {chromium} (Debian's chromium, or set FLYBY_CHROMIUM) and node with playwright-core (npm install playwright-core, or set NODE_PATH)"
            ),
        );
        return;
    }
    let shots = d.join("shots");
    std::fs::create_dir_all(&shots).unwrap();
    let k = 3;
    let o = Command::new("node")
        .arg(repo().join("tests/report/check_report.mjs"))
        .arg(d.join("out/report.html"))
        .arg(k.to_string())
        .arg(&shots)
        .env("FLYBY_CHROMIUM", &chromium)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_str(out.trim()).unwrap_or_else(|e| panic!("{e}: {out}"));
    assert_eq!(r["console"], serde_json::json!([]), "no console errors or warnings");
    assert_eq!(r["frames"], "8");
    assert_eq!(r["fps"], "24");
    let verdicts: Vec<&str> = r["verdicts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    // The page's verdict on the poses is the command's.
    let cli = flyby(&["check-roll", scene.to_str().unwrap()]);
    let want = match cli.status.code() {
        Some(0) => "PASS",
        Some(1) => "FAIL",
        other => panic!("check-roll exit {other:?}"),
    };
    // A failing verdict goes on to name its first reason.
    assert!(
        verdicts[0].starts_with(&format!("check-roll on the poses: {want}")),
        "{}",
        verdicts[0]
    );
    // With a frame missing the images' check would measure across the gap.
    assert_eq!(
        verdicts[1],
        "check-roll on the images: not run: some frames are missing or stale"
    );
    // The scrub bar (a click three quarters along) and the arrow key move the frame shown.
    assert_eq!(r["before"]["img"], "0");
    assert_eq!(r["after_click"]["label"], "5");
    assert_eq!(r["after_click"]["src"], "frame_0005.png");
    // Frame 6 is missing: the player shows a gap, no image, and no error.
    assert_eq!(r["after_arrow"]["label"], "6");
    assert_eq!(r["after_arrow"]["src"], serde_json::Value::Null);
    assert_eq!(r["phone_overflow"], false, "nothing wider than a phone");
    assert_eq!(r["look_frame"], k.to_string());

    // The view through the camera has the frame's silhouette.
    let look = image::open(shots.join(format!("look_{k}.png"))).unwrap().to_luma8();
    let frame = image::open(d.join(format!("out/frame_{k:04}.png"))).unwrap().to_rgba8();
    assert_eq!(look.dimensions(), frame.dimensions());
    let (mut both, mut either) = (0u64, 0u64);
    for (l, f) in look.pixels().zip(frame.pixels()) {
        let (a, b) = (l[0] > 127, f[3] > 127);
        both += u64::from(a && b);
        either += u64::from(a || b);
    }
    let iou = both as f64 / either as f64;
    assert!(either > 2000, "the bunny fills {either} pixels");
    assert!(iou >= MIN_SILHOUETTE_IOU, "silhouette IoU {iou}");
}
