//! `flyby plot`: SVG charts a person can read.

use crate::common::*;
use std::process::Command;

/// The plots as a person sees them: axes labelled with their units, and,
/// rasterised with `rsvg-convert` (Debian's librsvg2-bin) where it is
/// installed, ink where the curves are.
#[test]
fn plots_are_readable_charts() {
    let dir = tempfile::tempdir().unwrap();
    let o = flyby(&[
        "plot",
        repo().join("scenes/dragon.toml").to_str().unwrap(),
        "-o",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rsvg = Command::new("rsvg-convert")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !rsvg {
        skipped(
            "cli::plots::plots_are_readable_charts",
            "the rasterised check: rsvg-convert is not installed (apt install librsvg2-bin)",
        );
    }
    for (file, labels) in [
        (
            "spin.svg",
            &[
                "dragon: spin about the view axis",
                ">frame<",
                "spin ω₁ (°/frame)",
                "Euler–Rodrigues frame",
                "camera frame",
                ">60<",
            ][..],
        ),
        ("tilt.svg", &["dragon: horizon tilt", ">frame<", "tilt (°)", ">8<"]),
        (
            "path.svg",
            &["dragon: camera path and frames", "image right", "view direction"],
        ),
    ] {
        let svg = dir.path().join(file);
        let text = std::fs::read_to_string(&svg).unwrap();
        for label in labels {
            assert!(text.contains(label), "{file} lacks {label:?}");
        }
        if !rsvg {
            continue;
        }
        let png = svg.with_extension("png");
        let r = Command::new("rsvg-convert")
            .arg(&svg)
            .arg("-o")
            .arg(&png)
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let img = image::open(&png).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (720, 380));
        let ink = img.pixels().filter(|p| p.0.iter().any(|&c| c < 200)).count();
        let share = ink as f64 / (720.0 * 380.0);
        assert!((0.005..0.2).contains(&share), "{file}: {share:.4} of the pixels inked");
    }
}
