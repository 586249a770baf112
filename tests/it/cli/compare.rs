//! `flyby compare`: figures of known differences, renders against renders,
//! thresholds and missing frames as a CI job would use them.

use crate::common::*;
use image::{Rgb, RgbImage};

/// A 10×10 grey frame with `changes` (pixel index, channel, new value).
fn frame(changes: &[(usize, usize, u8)]) -> RgbImage {
    let mut img = RgbImage::from_pixel(10, 10, Rgb([100, 100, 100]));
    for &(i, c, v) in changes {
        img.get_pixel_mut((i % 10) as u32, (i / 10) as u32)[c] = v;
    }
    img
}

fn json(o: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stdout)))
}

#[test]
fn known_differences_give_their_figures_and_thresholds_fail_them() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("ref"), dir.path().join("new"));
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    frame(&[]).save(a.join("f_0.png")).unwrap();
    // 300 channel values: two 1 level off, one 30 levels off.
    frame(&[(0, 0, 101), (5, 1, 99), (42, 2, 130)])
        .save(b.join("f_0.png"))
        .unwrap();
    let (a_s, b_s) = (a.to_str().unwrap(), b.to_str().unwrap());
    let o = flyby(&["compare", a_s, b_s, "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let f = &json(&o)["frames"][0];
    assert_eq!(f["file"], "f_0.png");
    assert_eq!(f["max"], 30.0);
    assert_eq!(f["p99"], 0.0); // 297 of the 300 values, 99 %, are exact
    assert!((f["mean_abs"].as_f64().unwrap() - 32.0 / 300.0).abs() < 1e-12, "{f}");
    assert!(
        (f["rmse"].as_f64().unwrap() - (902.0f64 / 300.0).sqrt()).abs() < 1e-12,
        "{f}"
    );
    assert!((f["over_share"].as_f64().unwrap() - 1.0 / 300.0).abs() < 1e-12, "{f}");
    // Over a threshold: exit 1 and a line naming the frame, the figure and the flag.
    let o = flyby(&["compare", a_s, b_s, "--max-rmse", "1", "--max-p99", "1"]);
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("FAIL: f_0.png: rmse 1.734 > --max-rmse 1\n"), "{out}");
    assert!(!out.contains("> --max-p99"), "p99 1 is within --max-p99 1: {out}");
    // Without a threshold nothing is judged, and the line says so; a
    // frame that only the judged folder has is named, not compared.
    frame(&[]).save(b.join("f_9.png")).unwrap();
    let o = flyby(&["compare", a_s, b_s]);
    assert_eq!(o.status.code(), Some(0));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.ends_with(&format!(
            "note: {b_s} has 1 frame that the reference has not (f_9.png); not compared\n\
             ok: every reference frame is there (no --max-p99, --max-rmse, --max-mean, --max-over-percent or --max-flip to judge the figures by)\n"
        )),
        "{out}"
    );
    let v = json(&flyby(&["compare", a_s, b_s, "--json"]));
    assert_eq!(v["not_compared"], serde_json::json!(["f_9.png"]));
    assert_eq!(v["judged"], false);
    std::fs::remove_file(b.join("f_9.png")).unwrap();
    // A frame the judged folder lacks fails too.
    frame(&[]).save(a.join("f_1.png")).unwrap();
    let o = flyby(&["compare", a_s, b_s]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains(&format!("FAIL: f_1.png: missing in {b_s}\n")),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    // Two files compare with each other.
    let o = flyby(&[
        "compare",
        a.join("f_0.png").to_str().unwrap(),
        b.join("f_0.png").to_str().unwrap(),
        "--max-p99",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stdout));
}

#[test]
fn a_render_matches_itself_exactly_and_not_another_seed() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.toml", &tiny_scene(&bunny(), 3, "", ""));
    let (a, b, c) = (dir.path().join("a"), dir.path().join("b"), dir.path().join("c"));
    render_ok(&scene, &a, &[]);
    render_ok(&scene, &b, &["--threads", "1"]);
    render_ok(&scene, &c, &["--set", "render.seed=7"]);
    let o = flyby(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--max-p99",
        "0",
        "--max-rmse",
        "0",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stdout));
    let v = json(&o);
    assert_eq!(v["frames"].as_array().unwrap().len(), 3);
    assert!(v["frames"].as_array().unwrap().iter().all(|f| f["max"] == 0.0));
    let o = flyby(&[
        "compare",
        a.to_str().unwrap(),
        c.to_str().unwrap(),
        "--max-rmse",
        "0",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let v = json(&o);
    assert_eq!(v["ok"], false);
    assert!(v["frames"][0]["rmse"].as_f64().unwrap() > 0.0, "{v}");
}

#[test]
fn flip_judges_what_a_viewer_sees_and_max_flip_fails_a_frame() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("ref"), dir.path().join("new"));
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    frame(&[]).save(a.join("f_0.png")).unwrap();
    frame(&[]).save(b.join("f_0.png")).unwrap();
    frame(&[]).save(a.join("f_1.png")).unwrap();
    // One pixel turned white: plain to a viewer.
    frame(&[(55, 0, 255), (55, 1, 255), (55, 2, 255)])
        .save(b.join("f_1.png"))
        .unwrap();
    let (a_s, b_s) = (a.to_str().unwrap(), b.to_str().unwrap());
    let o = flyby(&["compare", a_s, b_s, "--json"]);
    let v = json(&o);
    assert_eq!(v["frames"][0]["flip_mean"], 0.0, "{v}");
    let flip = v["frames"][1]["flip_mean"].as_f64().unwrap();
    assert!(flip > 0.002 && flip < 0.2, "{v}");
    let o = flyby(&["compare", a_s, b_s, "--max-flip", "0.001"]);
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains(&format!("FAIL: f_1.png: flip {flip:.4} > --max-flip 0.001\n")),
        "{out}"
    );
    assert!(!out.contains("FAIL: f_0.png"), "{out}");
    assert!(
        out.lines().nth(1).unwrap().ends_with(" flip"),
        "the table has a flip column: {out}"
    );
    let o = flyby(&["compare", a_s, b_s, "--max-flip", "1.5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("1.5 is not a FLIP difference from 0 to 1"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn exr_frames_compare_in_the_levels_of_their_srgb_encoding() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("ref"), dir.path().join("new"));
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    // Linear 0.21404114 encodes to sRGB 0.5: 127.5 levels.
    let grey = image::Rgb32FImage::from_pixel(10, 10, image::Rgb([0.214_041_14f32; 3]));
    let mut changed = grey.clone();
    changed.put_pixel(3, 3, image::Rgb([1.0, 4.0, 0.0])); // 4.0 clamps to 255
    image::DynamicImage::ImageRgb32F(grey).save(a.join("f_0.exr")).unwrap();
    image::DynamicImage::ImageRgb32F(changed)
        .save(b.join("f_0.exr"))
        .unwrap();
    let o = flyby(&["compare", a.to_str().unwrap(), b.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let f = &json(&o)["frames"][0];
    assert_eq!(f["file"], "f_0.exr");
    assert!((f["max"].as_f64().unwrap() - 127.5).abs() < 1e-3, "{f}");
    let mean = 3.0 * 127.5 / 300.0;
    assert!((f["mean_abs"].as_f64().unwrap() - mean).abs() < 1e-3, "{f}");
    assert!(f["flip_mean"].as_f64().unwrap() > 0.0, "{f}");

    // flyby's own EXR frames: the same render matches itself, another seed does not.
    let scene = write(dir.path(), "s.toml", &tiny_scene(&bunny(), 2, "", "format = \"exr\""));
    let (x, y, z) = (dir.path().join("x"), dir.path().join("y"), dir.path().join("z"));
    render_ok(&scene, &x, &[]);
    render_ok(&scene, &y, &["--threads", "1"]);
    render_ok(&scene, &z, &["--set", "render.seed=7"]);
    let o = flyby(&[
        "compare",
        x.to_str().unwrap(),
        y.to_str().unwrap(),
        "--max-rmse",
        "0",
        "--max-flip",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stdout));
    let o = flyby(&["compare", x.to_str().unwrap(), z.to_str().unwrap(), "--json"]);
    let v = json(&o);
    assert_eq!(v["frames"].as_array().unwrap().len(), 2, "{v}");
    assert!(v["frames"][0]["rmse"].as_f64().unwrap() > 0.0, "{v}");
}
