//! `flyby compare REF DIR`: how far the frames of DIR are from those of
//! REF (a reference render), frame by frame with the same file names, in
//! 8-bit levels ([`flyby::compare`]) over R, G, B (and alpha where either
//! file has it), and in mean LDR-FLIP over R, G, B; exit 1 when a frame
//! exceeds a threshold or is missing. Two files compare as one pair. EXR
//! frames (linear light) are sRGB-encoded first, clamped to [0, 1], so
//! that their levels read as an 8-bit frame's.

use super::frame_files;
use anyhow::{Context, bail};
use flyby::compare::{Difference, difference, flip_mean};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct CompareArgs {
    /// The reference: a folder of PNG or EXR frames, or one such file.
    reference: PathBuf,
    /// The frames to judge: a folder holding the reference's file names, or one file.
    dir: PathBuf,
    /// A channel value counts as over when it differs by more than this many levels (of 255).
    #[arg(long, default_value_t = 2.0, value_parser = levels)]
    tolerance: f64,
    /// Fail a frame whose 99th-percentile difference exceeds this many levels.
    #[arg(long, value_parser = levels)]
    max_p99: Option<f64>,
    /// Fail a frame whose RMSE exceeds this many levels.
    #[arg(long, value_parser = levels)]
    max_rmse: Option<f64>,
    /// Fail a frame whose mean absolute difference exceeds this many levels.
    #[arg(long, value_parser = levels)]
    max_mean: Option<f64>,
    /// Fail a frame with more than this percentage of values over --tolerance.
    #[arg(long, value_parser = percent)]
    max_over_percent: Option<f64>,
    /// Fail a frame whose mean FLIP difference (0 to 1) exceeds this.
    #[arg(long, value_parser = unit)]
    max_flip: Option<f64>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
}

fn levels(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && (0.0..=255.0).contains(&v) => Ok(v),
        _ => Err(format!("{s} is not a number of levels from 0 to 255")),
    }
}

fn unit(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && (0.0..=1.0).contains(&v) => Ok(v),
        _ => Err(format!("{s} is not a FLIP difference from 0 to 1")),
    }
}

fn percent(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && (0.0..=100.0).contains(&v) => Ok(v),
        _ => Err(format!("{s} is not a percentage from 0 to 100")),
    }
}

/// A frame, decoded once.
fn decode(path: &Path) -> anyhow::Result<image::DynamicImage> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let reader = image::ImageReader::new(std::io::Cursor::new(&bytes))
        .with_guessed_format()
        .with_context(|| format!("cannot read {}", path.display()))?;
    if reader.format() == Some(image::ImageFormat::OpenExr) {
        // Its blocks are allocated before the decoder's limits apply.
        flyby::output::exr_frame::check_header(std::io::Cursor::new(&bytes))
            .with_context(|| format!("{}: not a decodable image", path.display()))?;
    }
    reader
        .decode()
        .with_context(|| format!("{}: not a decodable image", path.display()))
}

/// A frame's channel values in levels: RGBA when `alpha` (255 for an image
/// without it), else RGB. A float image holds linear light: its colour is
/// sRGB-encoded (clamped to [0, 1]) and its alpha kept, both times 255.
fn levels_of(img: &image::DynamicImage, alpha: bool) -> Vec<f64> {
    if matches!(
        img,
        image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
    ) {
        let channels = if alpha { 4 } else { 3 };
        return img
            .to_rgba32f()
            .pixels()
            .flat_map(|p| {
                (0..channels).map(move |c| {
                    let v = if c == 3 { p[3] } else { flyby::output::srgb_encode(p[c]) };
                    255.0 * f64::from(v.clamp(0.0, 1.0))
                })
            })
            .collect();
    }
    // Through 16 bits: an 8-bit value v becomes 257·v, so v/257 gives back
    // its level exactly.
    let values = if alpha {
        img.to_rgba16().into_raw()
    } else {
        img.to_rgb16().into_raw()
    };
    values.into_iter().map(|v| f64::from(v) / 257.0).collect()
}

/// The RGB8 image FLIP judges: the colour levels of `levels` (`channels`
/// per pixel), rounded.
fn rgb8_of(levels: &[f64], channels: usize) -> Vec<u8> {
    levels
        .chunks_exact(channels)
        .flat_map(|p| p[..3].iter().map(|&v| v.round().clamp(0.0, 255.0) as u8))
        .collect()
}

/// A frame to compare: its file name, the reference's file and the judged one.
type Pair = (String, PathBuf, PathBuf);

/// The pairs to compare, and the reference's names that the judged folder lacks.
fn pairs(reference: &Path, dir: &Path) -> anyhow::Result<(Vec<Pair>, Vec<String>)> {
    if reference.is_file() && dir.is_file() {
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        return Ok((vec![(name, reference.into(), dir.into())], Vec::new()));
    }
    for (p, what) in [(reference, "the reference"), (dir, "the frames to judge")] {
        if !p.exists() {
            bail!("{}: no such file or folder ({what})", p.display());
        }
        if !p.is_dir() {
            bail!(
                "{}: a file, but the other is a folder: give two folders of frames or two image files",
                p.display()
            );
        }
    }
    let files = frame_files::list(reference, &["png", "exr"])
        .with_context(|| format!("cannot list {}", reference.display()))?;
    if files.is_empty() {
        bail!("{}: no PNG or EXR frames in the reference", reference.display());
    }
    let (mut found, mut missing) = (Vec::new(), Vec::new());
    for f in files {
        let name = f
            .file_name()
            .expect("listed files have names")
            .to_string_lossy()
            .into_owned();
        let other = dir.join(&name);
        if other.is_file() {
            found.push((name, f, other));
        } else {
            missing.push(name);
        }
    }
    if found.is_empty() {
        bail!(
            "{}: none of the reference's {} frames ({} …) is there",
            dir.display(),
            missing.len(),
            missing[0]
        );
    }
    Ok((found, missing))
}

/// The judged folder's frames that the reference has no frame of the
/// same name for: they are not compared.
fn unmatched(reference: &Path, dir: &Path, rows: &[(String, Difference, f64)]) -> Vec<String> {
    if !dir.is_dir() || !reference.is_dir() {
        return Vec::new();
    }
    let compared: std::collections::HashSet<&str> = rows.iter().map(|(name, ..)| name.as_str()).collect();
    frame_files::list(dir, &["png", "exr"])
        .unwrap_or_default()
        .iter()
        .filter_map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()))
        .filter(|n| !compared.contains(n.as_str()))
        .collect()
}

pub fn run(args: CompareArgs) -> anyhow::Result<ExitCode> {
    let (pairs, missing) = pairs(&args.reference, &args.dir)?;
    let mut rows: Vec<(String, Difference, f64)> = Vec::new();
    for (name, a, b) in &pairs {
        let (ia, ib) = (decode(a)?, decode(b)?);
        let (sa, sb) = ((ia.width(), ia.height()), (ib.width(), ib.height()));
        if sa != sb {
            bail!(
                "{}: {}×{}, but the reference {} is {}×{}",
                b.display(),
                sb.0,
                sb.1,
                a.display(),
                sa.0,
                sa.1
            );
        }
        // Alpha counts when either file has it (a transparent render).
        let alpha = ia.color().has_alpha() || ib.color().has_alpha();
        let (va, vb) = (levels_of(&ia, alpha), levels_of(&ib, alpha));
        let channels = if alpha { 4 } else { 3 };
        let flip = flip_mean(&rgb8_of(&va, channels), &rgb8_of(&vb, channels), sa.0, sa.1);
        rows.push((name.clone(), difference(&va, &vb, args.tolerance), flip));
    }
    let limits = [
        ("p99", args.max_p99, "--max-p99"),
        ("rmse", args.max_rmse, "--max-rmse"),
        ("mean", args.max_mean, "--max-mean"),
        ("over", args.max_over_percent, "--max-over-percent"),
        ("flip", args.max_flip, "--max-flip"),
    ];
    let figure = |d: &Difference, flip: f64, what: &str| match what {
        "p99" => d.p99,
        "rmse" => d.rmse,
        "mean" => d.mean_abs,
        "flip" => flip,
        _ => 100.0 * d.over_share,
    };
    let mut failures = Vec::new();
    for (name, d, flip) in &rows {
        for (what, limit, flag) in limits {
            let value = figure(d, *flip, what);
            if let Some(l) = limit
                && value > l
            {
                let digits = if what == "flip" { 4 } else { 3 };
                failures.push(format!("{name}: {what} {value:.digits$} > {flag} {l}"));
            }
        }
    }
    for name in &missing {
        failures.push(format!("{name}: missing in {}", args.dir.display()));
    }
    let extra = unmatched(&args.reference, &args.dir, &rows);
    let judged = limits.iter().any(|(_, limit, _)| limit.is_some());
    if args.json {
        let frames: Vec<serde_json::Value> = rows
            .iter()
            .map(|(name, d, flip)| serde_json::json!({"file": name, "rmse": d.rmse, "mean_abs": d.mean_abs, "p99": d.p99, "max": d.max, "over_share": d.over_share, "flip_mean": flip}))
            .collect();
        println!(
            "{}",
            serde_json::json!({
                "reference": args.reference,
                "dir": args.dir,
                "units": "levels of 255, per channel",
                "tolerance": args.tolerance,
                "frames": frames,
                "missing": missing,
                "not_compared": extra,
                "judged": judged,
                "failures": failures,
                "ok": failures.is_empty(),
            })
        );
    } else {
        println!(
            "compare {} against {}: {} frame{}, levels of 255, tolerance {}",
            args.dir.display(),
            args.reference.display(),
            rows.len(),
            if rows.len() == 1 { "" } else { "s" },
            args.tolerance
        );
        println!(
            "{:<24} {:>8} {:>8} {:>8} {:>6} {:>8} {:>7}",
            "frame", "rmse", "mean", "p99", "max", "over %", "flip"
        );
        for (name, d, flip) in &rows {
            println!(
                "{name:<24} {:>8.3} {:>8.3} {:>8.3} {:>6.1} {:>8.3} {flip:>7.4}",
                d.rmse,
                d.mean_abs,
                d.p99,
                d.max,
                100.0 * d.over_share
            );
        }
        if let Some(first) = extra.first() {
            println!(
                "note: {} has {} frame{} that the reference has not ({first}{}); not compared",
                args.dir.display(),
                extra.len(),
                if extra.len() == 1 { "" } else { "s" },
                if extra.len() > 1 { " …" } else { "" }
            );
        }
        for f in &failures {
            println!("FAIL: {f}");
        }
        if failures.is_empty() && !judged {
            println!(
                "ok: every reference frame is there (no --max-p99, --max-rmse, --max-mean, --max-over-percent or --max-flip to judge the figures by)"
            );
        } else if failures.is_empty() {
            println!("ok");
        }
    }
    Ok(if failures.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
