//! `flyby preview DIR`: an animated GIF and a contact sheet of a rendered
//! PNG sequence.

use super::ensure_parent;
use anyhow::{Context, bail};
use flyby::output::write_named;
use image::imageops::FilterType;
use image::{Delay, Frame, RgbaImage};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct PreviewArgs {
    /// A folder of rendered PNG frames (read in natural file-name order).
    dir: PathBuf,
    /// The animated GIF (default: DIR/preview.gif; "-" for standard output).
    #[arg(long)]
    gif: Option<PathBuf>,
    /// The contact sheet (default: DIR/contact_sheet.png; "-" for standard output).
    #[arg(long)]
    sheet: Option<PathBuf>,
    /// Width of the GIF's frames in pixels (height keeps the aspect ratio).
    #[arg(long, default_value_t = 480, value_parser = clap::value_parser!(u32).range(16..=4096))]
    width: u32,
    /// Thumbnails per row of the contact sheet.
    #[arg(long, default_value_t = 6, value_parser = clap::value_parser!(u32).range(1..=64))]
    columns: u32,
    /// Frames per second of the GIF (default: the manifest's camera.fps, else 24).
    #[arg(long)]
    fps: Option<f64>,
}

/// Thumbnail width on the contact sheet.
const THUMB: u32 = 240;
/// The most thumbnails on a sheet: longer sequences show every k-th frame.
const SHEET_MAX: usize = 48;

fn frames(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let files = flyby::frame_files::list(dir, &["png"])
        .with_context(|| format!("{}: cannot list the folder", dir.display()))?;
    if files.is_empty() {
        bail!("{}: no PNG frames", dir.display());
    }
    Ok(files)
}

pub fn run(args: PreviewArgs) -> anyhow::Result<ExitCode> {
    if args.gif.as_deref() == Some(Path::new("-")) && args.sheet.as_deref() == Some(Path::new("-")) {
        bail!("--gif - and --sheet -: only one of them can go to standard output");
    }
    let files = frames(&args.dir)?;
    let fps = match args.fps {
        Some(f) if f.is_finite() && f > 0.0 => f,
        Some(f) => bail!("--fps {f}: must be a positive number"),
        None => std::fs::read(args.dir.join("manifest.json"))
            .ok()
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
            .and_then(|m| m["camera"]["fps"].as_f64())
            .unwrap_or(24.0),
    };
    let images = files
        .iter()
        .map(|f| {
            image::open(f)
                .map(|i| i.to_rgba8())
                .with_context(|| format!("{}: cannot read the frame", f.display()))
        })
        .collect::<anyhow::Result<Vec<RgbaImage>>>()?;
    let (w, h) = images[0].dimensions();
    if let Some((f, i)) = files.iter().zip(&images).find(|(_, i)| i.dimensions() != (w, h)) {
        let (fw, fh) = i.dimensions();
        bail!("{}: {fw}×{fh} differs from the first frame's {w}×{h}", f.display());
    }
    let scaled = |width: u32| (width, ((h as f64 * width as f64 / w as f64).round() as u32).max(1));

    let gif = args.gif.clone().unwrap_or_else(|| args.dir.join("preview.gif"));
    let sheet = args.sheet.clone().unwrap_or_else(|| args.dir.join("contact_sheet.png"));
    for target in [&gif, &sheet] {
        ensure_parent(target, "preview folder")?;
    }

    let (gw, gh) = scaled(args.width.min(w));
    let mut bytes = Vec::new();
    {
        let mut encoder = image::codecs::gif::GifEncoder::new_with_speed(&mut bytes, 10);
        encoder.set_repeat(image::codecs::gif::Repeat::Infinite)?;
        let delay = Delay::from_numer_denom_ms((1000.0 / fps).round().max(10.0) as u32, 1);
        for img in &images {
            let small = image::imageops::resize(img, gw, gh, FilterType::Triangle);
            encoder.encode_frame(Frame::from_parts(small, 0, 0, delay))?;
        }
    }
    write_named(&gif, &bytes)?;

    let step = images.len().div_ceil(SHEET_MAX);
    let picks: Vec<&RgbaImage> = images.iter().step_by(step).collect();
    let (tw, th) = scaled(THUMB.min(w));
    let cols = args.columns.min(picks.len() as u32);
    let rows = (picks.len() as u32).div_ceil(cols);
    let mut canvas = RgbaImage::from_pixel(cols * tw, rows * th, image::Rgba([255, 255, 255, 255]));
    for (i, img) in picks.iter().enumerate() {
        let thumb = image::imageops::resize(*img, tw, th, FilterType::Triangle);
        image::imageops::overlay(
            &mut canvas,
            &thumb,
            i64::from(i as u32 % cols * tw),
            i64::from(i as u32 / cols * th),
        );
    }
    let mut png = Vec::new();
    image::DynamicImage::ImageRgba8(canvas).write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)?;
    write_named(&sheet, &png)?;
    eprintln!(
        "wrote {} ({} frames, {gw}×{gh}, {fps} fps) and {} ({} of {} frames)",
        gif.display(),
        images.len(),
        sheet.display(),
        picks.len(),
        images.len()
    );
    Ok(ExitCode::SUCCESS)
}
