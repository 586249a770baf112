//! `flyby preview DIR`: an animated GIF, a contact sheet and, when ffmpeg
//! is installed, an MP4 of a rendered PNG sequence, in frame order.

use super::ensure_parent;
use super::manifest::Manifest;
use super::write_named;
use anyhow::{Context, bail};
use flyby::output::{WriteCause, write_atomically};
use image::imageops::FilterType;
use image::{Delay, Frame, RgbaImage};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::process::{Command, Stdio};

#[derive(clap::Args)]
pub struct PreviewArgs {
    /// A folder of rendered PNG frames: the frames its manifest.json lists, in frame order (without a manifest: every PNG, in natural file-name order).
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
    /// Frames per second of the GIF (at most 50) and the MP4 (at most 240; default: the manifest's camera.fps, else 24).
    #[arg(long)]
    fps: Option<f64>,
    /// Show every N-th frame on the contact sheet (default: at most 48 thumbnails).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    sheet_step: Option<u32>,
    /// Also encode an H.264 MP4 here with ffmpeg, which must be on the PATH.
    #[arg(long, value_name = "FILE")]
    mp4: Option<PathBuf>,
}

/// Thumbnail width on the contact sheet.
const THUMB: u32 = 240;
/// The most thumbnails on a sheet: longer sequences show every k-th frame.
const SHEET_MAX: usize = 48;

/// A frame to show: its number when the manifest gives it, and its file.
struct Shown {
    frame: Option<usize>,
    file: PathBuf,
}

impl Shown {
    /// The label on the contact sheet: the frame number, else the file's stem.
    fn label(&self) -> String {
        match self.frame {
            Some(n) => n.to_string(),
            None => self
                .file
                .file_stem()
                .map_or_else(String::new, |s| s.to_string_lossy().into_owned()),
        }
    }
}

/// The frames of `dir`: those its manifest lists, by frame number, or
/// without a manifest every PNG in natural name order.
fn frames(dir: &Path, manifest: Option<&Manifest>) -> anyhow::Result<Vec<Shown>> {
    if let Some(listed) = manifest.map(|m| &m.frames) {
        let mut shown = Vec::new();
        for f in listed {
            let (frame, name) = (f.pose.frame, &f.file);
            let file = dir.join(name);
            if !file.is_file() {
                bail!(
                    "{}: frame {frame}'s file {name} is missing (flyby verify lists what is)",
                    dir.join("manifest.json").display()
                );
            }
            shown.push(Shown {
                frame: Some(frame),
                file,
            });
        }
        shown.sort_by_key(|s| s.frame);
        if shown.is_empty() {
            bail!("{}: the manifest lists no frames", dir.display());
        }
        if shown
            .iter()
            .any(|s| s.file.extension().is_none_or(|e| !e.eq_ignore_ascii_case("png")))
        {
            bail!(
                "{}: the frames are not PNG (render with --format png to preview)",
                dir.display()
            );
        }
        return Ok(shown);
    }
    let files = super::frame_files::list(dir, &["png"])
        .with_context(|| format!("{}: cannot list the folder", dir.display()))?;
    if files.is_empty() {
        bail!("{}: no PNG frames", dir.display());
    }
    Ok(files.into_iter().map(|file| Shown { frame: None, file }).collect())
}

/// The fastest a GIF plays everywhere: delays are whole hundredths of a
/// second, and browsers slow delays under 2/100 s down to 1/10 s.
const GIF_MAX_FPS: f64 = 50.0;
/// The fastest MP4 accepted: above it a typo is likelier than intent.
const MP4_MAX_FPS: f64 = 240.0;

/// GIF delays in hundredths of a second for `n` frames at `fps`: frame k
/// ends at `round((k + 1)·100/fps)`, so the delays alternate (4, 4, 5, … at
/// 24 fps) and the whole loop lasts `round(n·100/fps)`, as close to `n/fps`
/// seconds as a GIF can be.
fn gif_delays(n: usize, fps: f64) -> Vec<u16> {
    let end = |k: usize| (k as f64 * 100.0 / fps).round() as u64;
    (0..n).map(|k| (end(k + 1) - end(k)).max(2) as u16).collect()
}

pub fn run(args: PreviewArgs) -> anyhow::Result<ExitCode> {
    if args.gif.as_deref() == Some(Path::new("-")) && args.sheet.as_deref() == Some(Path::new("-")) {
        bail!("--gif - and --sheet -: only one of them can go to standard output");
    }
    // A manifest that is there must read: falling back to every PNG would
    // hide a broken render folder.
    let listed = args.dir.join("manifest.json");
    let manifest = match listed.try_exists() {
        Ok(true) => Some(Manifest::read(&listed)?),
        _ => None,
    };
    let shown = frames(&args.dir, manifest.as_ref())?;
    let files: Vec<&PathBuf> = shown.iter().map(|s| &s.file).collect();
    // The MP4 plays at the rate asked for; the GIF at most at GIF_MAX_FPS.
    let max_fps = if args.mp4.is_some() { MP4_MAX_FPS } else { GIF_MAX_FPS };
    let fps = match args.fps {
        Some(f) if f.is_finite() && f > 0.0 && f <= max_fps => f,
        Some(f) if args.mp4.is_some() => {
            bail!("--fps {f}: must be a number of frames per second above 0 and at most {MP4_MAX_FPS}")
        }
        Some(f) => {
            bail!("--fps {f}: must be a number of frames per second above 0 and at most {GIF_MAX_FPS} (a GIF's limit)")
        }
        None => manifest.as_ref().and_then(Manifest::fps).unwrap_or(24.0).min(max_fps),
    };
    let gif_fps = fps.min(GIF_MAX_FPS);
    if gif_fps < fps {
        eprintln!("warning: the GIF plays at {GIF_MAX_FPS} fps, the most a GIF can, not {fps}");
    }
    let ffmpeg = match &args.mp4 {
        Some(target) => Some((target, ffmpeg_version()?)),
        None => None,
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
    for target in [Some(&gif), Some(&sheet), args.mp4.as_ref()].into_iter().flatten() {
        ensure_parent(target, "preview folder")?;
    }

    let (gw, gh) = scaled(args.width.min(w));
    let mut bytes = Vec::new();
    {
        let mut encoder = image::codecs::gif::GifEncoder::new_with_speed(&mut bytes, 10);
        encoder.set_repeat(image::codecs::gif::Repeat::Infinite)?;
        for (img, centis) in images.iter().zip(gif_delays(images.len(), gif_fps)) {
            let small = image::imageops::resize(img, gw, gh, FilterType::Triangle);
            let delay = Delay::from_numer_denom_ms(u32::from(centis) * 10, 1);
            encoder.encode_frame(Frame::from_parts(small, 0, 0, delay))?;
        }
    }
    write_named(&gif, &bytes)?;

    let step = args.sheet_step.map_or(images.len().div_ceil(SHEET_MAX), |s| s as usize);
    let picks: Vec<(&RgbaImage, String)> = images
        .iter()
        .zip(&shown)
        .step_by(step)
        .map(|(img, s)| (img, s.label()))
        .collect();
    let (tw, th) = scaled(THUMB.min(w));
    let cols = args.columns.min(picks.len() as u32);
    let rows = (picks.len() as u32).div_ceil(cols);
    let mut canvas = RgbaImage::from_pixel(cols * tw, rows * th, image::Rgba([255, 255, 255, 255]));
    for (i, (img, label)) in picks.iter().enumerate() {
        let mut thumb = image::imageops::resize(*img, tw, th, FilterType::Triangle);
        draw_label(&mut thumb, label);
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
        "wrote {} ({} frames, {gw}×{gh}, {gif_fps} fps) and {} ({} of {} frames, every {})",
        gif.display(),
        images.len(),
        sheet.display(),
        picks.len(),
        images.len(),
        ordinal(step)
    );
    if let Some((target, version)) = ffmpeg {
        write_atomically(target, |tmp| {
            encode_mp4(tmp, &images, fps).map_err(|e| WriteCause::Writer(format!("{e:#}").into()))
        })?;
        eprintln!(
            "wrote {} ({} frames, {fps} fps, {version})",
            target.display(),
            files.len()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// "frame", "2nd frame", "3rd frame", …
fn ordinal(step: usize) -> String {
    let suffix = match (step % 10, step % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    if step == 1 {
        "frame".into()
    } else {
        format!("{step}{suffix} frame")
    }
}

/// The first line of `ffmpeg -version`, or why there is none.
fn ffmpeg_version() -> anyhow::Result<String> {
    match Command::new("ffmpeg").arg("-version").stdin(Stdio::null()).output() {
        Ok(o) if o.status.success() => {
            // "ffmpeg version 5.1.9-0+deb12u1 Copyright …": name and version.
            let text = String::from_utf8_lossy(&o.stdout);
            let version = text.split_whitespace().nth(2).unwrap_or("(unknown version)");
            Ok(format!("ffmpeg {version}"))
        }
        Ok(o) => bail!("--mp4: `ffmpeg -version` failed ({})", o.status),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            bail!("--mp4: ffmpeg is not on the PATH; install it (Debian: apt install ffmpeg) or leave out --mp4")
        }
        Err(e) => bail!("--mp4: cannot run ffmpeg: {e}"),
    }
}

/// Encode `images` (in order, of one size) into an H.264 MP4 at `tmp` with
/// ffmpeg: the decoded frames piped in as raw RGBA at `fps`, yuv420p (what
/// players expect) with the size rounded down to even numbers, as the
/// codec needs.
fn encode_mp4(tmp: &Path, images: &[RgbaImage], fps: f64) -> anyhow::Result<()> {
    let (w, h) = images[0].dimensions();
    let mut child = Command::new("ffmpeg")
        .args([
            "-hide_banner",
            "-loglevel",
            "error",
            "-y",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgba",
            "-s",
        ])
        .arg(format!("{w}x{h}"))
        .arg("-framerate")
        .arg(fps.to_string())
        .args([
            "-i",
            "-",
            "-vf",
            "scale=trunc(iw/2)*2:trunc(ih/2)*2",
            "-c:v",
            "libx264",
            "-pix_fmt",
            "yuv420p",
        ])
        .args(["-movflags", "+faststart", "-f", "mp4"])
        .arg(tmp)
        .stdin(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .context("starting ffmpeg")?;
    let mut stdin = child.stdin.take().expect("stdin is piped");
    let fed = images
        .iter()
        .try_for_each(|img| stdin.write_all(img.as_raw()).context("piping frames to ffmpeg"));
    drop(stdin);
    let out = child.wait_with_output().context("waiting for ffmpeg")?;
    if !out.status.success() {
        bail!(
            "ffmpeg failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    fed
}

/// Draw `text` into the top-left corner of `img` in white on a dark box,
/// with the 8×8 bitmap font of `font8x8` at twice its size (16 px high).
fn draw_label(img: &mut RgbaImage, text: &str) {
    const SCALE: u32 = 2;
    const PAD: u32 = 3;
    let glyph = 8 * SCALE;
    let (w, h) = img.dimensions();
    let box_w = (text.chars().count() as u32 * glyph + 2 * PAD).min(w);
    let box_h = (glyph + 2 * PAD).min(h);
    for y in 0..box_h {
        for x in 0..box_w {
            let p = img.get_pixel_mut(x, y);
            // Darken to a third: the label reads on any frame.
            for c in &mut p.0[..3] {
                *c /= 3;
            }
        }
    }
    for (i, ch) in text.chars().enumerate() {
        let rows = font8x8::legacy::BASIC_LEGACY
            .get(ch as usize)
            .copied()
            .unwrap_or([0; 8]);
        for (gy, bits) in rows.iter().enumerate() {
            for gx in 0..8 {
                if bits & (1 << gx) == 0 {
                    continue;
                }
                for dy in 0..SCALE {
                    for dx in 0..SCALE {
                        let x = PAD + i as u32 * glyph + gx * SCALE + dx;
                        let y = PAD + gy as u32 * SCALE + dy;
                        if x < w && y < h {
                            img.put_pixel(x, y, image::Rgba([255, 255, 255, 255]));
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gif_delays_average_the_frame_rate() {
        assert_eq!(gif_delays(6, 24.0), [4, 4, 5, 4, 4, 4]);
        let d = gif_delays(48, 24.0);
        assert_eq!(
            d.iter().map(|&c| u32::from(c)).sum::<u32>(),
            200,
            "48 frames at 24 fps: 2 s"
        );
        assert!(d.iter().all(|&c| c == 4 || c == 5));
        assert_eq!(gif_delays(3, 25.0), [4, 4, 4]);
        assert_eq!(gif_delays(4, 30.0), [3, 4, 3, 3]);
        assert_eq!(gif_delays(2, 50.0), [2, 2]);
    }

    #[test]
    fn ordinals() {
        let all: Vec<String> = [1, 2, 3, 4, 11, 12, 13, 21, 22, 101].map(ordinal).to_vec();
        assert_eq!(
            all,
            [
                "frame",
                "2nd frame",
                "3rd frame",
                "4th frame",
                "11th frame",
                "12th frame",
                "13th frame",
                "21st frame",
                "22nd frame",
                "101st frame"
            ]
        );
    }

    #[test]
    fn labels_are_drawn_in_white_on_a_dark_box() {
        let mut img = RgbaImage::from_pixel(40, 30, image::Rgba([150, 150, 150, 255]));
        draw_label(&mut img, "7");
        let white = img.pixels().filter(|p| p.0 == [255, 255, 255, 255]).count();
        // The 8×8 "7" has 21 set bits (font8x8), each drawn 2×2.
        let bits: u32 = font8x8::legacy::BASIC_LEGACY[b'7' as usize]
            .iter()
            .map(|r| r.count_ones())
            .sum();
        assert_eq!(white as u32, bits * 4);
        assert_eq!(img.get_pixel(1, 1).0, [50, 50, 50, 255], "the box");
        assert_eq!(img.get_pixel(30, 25).0, [150, 150, 150, 255], "outside the box");
    }
}
