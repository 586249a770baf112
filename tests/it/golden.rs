//! Golden images: small renders of the bundled bunny compared with committed
//! PNGs. `FLYBY_BLESS=1 cargo test golden` rewrites them; on a mismatch
//! the actual image is saved under target/golden-out/.

use crate::common;
use common::*;

/// Largest difference allowed on a pixel, in 8-bit levels. On x86-64, where
/// the goldens were made, none: every operation is exactly rounded (no
/// fused multiply-add, SSE2 and AVX2 alike), so any build gives the same
/// bits. Elsewhere the math library's `exp`, `sin` and `cos` may round
/// differently, which moves a pixel by a level, or flips an edge sample
/// from hit to miss: 1/samples of full scale (64 levels at 4 samples).
#[cfg(target_arch = "x86_64")]
const MAX_TOL: u8 = 0;
#[cfg(not(target_arch = "x86_64"))]
const MAX_TOL: u8 = 64;
/// Mean difference allowed, in 8-bit levels (see `MAX_TOL`).
#[cfg(target_arch = "x86_64")]
const MEAN_TOL: f64 = 0.0;
#[cfg(not(target_arch = "x86_64"))]
const MEAN_TOL: f64 = 0.5;

#[test]
fn bunny_frames_match_the_golden_images() {
    // The brute-force estimator's goldens predate the cache: they prove it unchanged.
    golden_check("estimator = \"brute-force\"", "golden");
}

#[test]
fn cached_bunny_frames_match_the_golden_images() {
    golden_check("", "golden_cached");
}

/// Render the bunny with `extra` in `[render]` and compare frames 0 and 2
/// with `tests/golden/{prefix}_{frame}.png`.
fn golden_check(extra: &str, prefix: &str) {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(
        dir.path(),
        "golden.toml",
        &tiny_scene(&bunny(), 3, extra, &format!("pattern = \"{prefix}_#\"")),
    );
    let o = flyby(&["render", scene.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let golden_dir = repo().join("tests/golden");
    let bless = std::env::var_os("FLYBY_BLESS").is_some();
    for name in [format!("{prefix}_0.png"), format!("{prefix}_2.png")] {
        let name = name.as_str();
        let actual_path = dir.path().join("out").join(name);
        let golden_path = golden_dir.join(name);
        if bless {
            std::fs::copy(&actual_path, &golden_path).unwrap();
            continue;
        }
        let actual = image::open(&actual_path).unwrap().to_rgb8();
        let golden = image::open(&golden_path)
            .unwrap_or_else(|e| panic!("{}: {e}", golden_path.display()))
            .to_rgb8();
        assert_eq!(actual.dimensions(), golden.dimensions());
        let diffs: Vec<u8> = actual
            .as_raw()
            .iter()
            .zip(golden.as_raw())
            .map(|(a, b)| a.abs_diff(*b))
            .collect();
        let mean = diffs.iter().map(|&d| f64::from(d)).sum::<f64>() / diffs.len() as f64;
        let max = *diffs.iter().max().unwrap();
        if mean > MEAN_TOL || max > MAX_TOL {
            let out = repo().join("target/golden-out");
            std::fs::create_dir_all(&out).unwrap();
            std::fs::copy(&actual_path, out.join(name)).unwrap();
            panic!(
                "{name}: mean difference {mean:.3}, max {max}; actual image saved in {}",
                out.display()
            );
        }
    }
}

/// The golden images are not blank: a broken renderer cannot match them by
/// producing a flat background.
#[test]
fn golden_images_show_a_lit_object() {
    for name in [
        "golden_0.png",
        "golden_2.png",
        "golden_cached_0.png",
        "golden_cached_2.png",
    ] {
        let img = image::open(repo().join("tests/golden").join(name)).unwrap().to_rgb8();
        let lum: Vec<f64> = img
            .pixels()
            .map(|p| f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2]))
            .collect();
        let (lo, hi) = lum.iter().fold((f64::MAX, 0.0f64), |(a, b), &l| (a.min(l), b.max(l)));
        assert!(hi - lo > 200.0, "{name}: contrast {lo}..{hi}");
    }
}
