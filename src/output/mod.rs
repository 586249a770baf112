//! Frame files: PNG (sRGB, 8 or 16 bits, over the background or with alpha) and EXR (linear f32
//! RGBA, premultiplied, coverage alpha, plus depth `Z`). Every file is
//! written to a temporary name in the same folder and renamed, so a reader
//! never sees a truncated frame under the final name.
//!
//! A temporary name says who writes it: `.NAME.PID@HOST.partial`. Several
//! renders (shards on a farm) may share a folder, so a run removes only
//! leftovers that no live process will finish: those of a process of this
//! host that has ended, and any older than [`STALE_TEMPORARY_AGE`].

use crate::render::FrameImage;
use crate::scene::{Background, ImageFormat, MAX_IMAGE_SIDE};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A temporary file this old is a leftover whoever wrote it: writing one
/// frame (or manifest) takes seconds, even on a slow network file system.
pub const STALE_TEMPORARY_AGE: std::time::Duration = std::time::Duration::from_secs(3600);

/// This host's name as it goes into temporary names: characters other than
/// ASCII letters, digits, `-` and `_` become `_`.
fn host() -> &'static str {
    static HOST: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    HOST.get_or_init(|| {
        gethostname::gethostname()
            .to_string_lossy()
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' })
            .collect()
    })
}

/// The temporary name a file is written under before its rename.
pub fn temporary_name(path: &Path) -> PathBuf {
    temporary_name_of(path, std::process::id())
}

/// The temporary name process `pid` of this host writes `path` under.
pub fn temporary_name_of(path: &Path, pid: u32) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{pid}@{}.partial", host()))
}

/// Whether process `pid` of this host may still run: false only where
/// `/proc` shows that it does not.
fn may_run(pid: u32) -> bool {
    !Path::new("/proc/self").exists() || Path::new(&format!("/proc/{pid}")).exists()
}

/// The temporary files in `dir` that no live process will finish: written
/// by a process of this host that has ended, or older than
/// [`STALE_TEMPORARY_AGE`] (whoever wrote them, including those of older
/// flyby versions, named `.NAME.partial`).
pub fn stale_temporary_files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .filter_map(|e| e.ok())
        .filter(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let Some(stem) = name.strip_prefix('.').and_then(|n| n.strip_suffix(".partial")) else {
                return false;
            };
            let owner = stem
                .rsplit_once('.')
                .and_then(|(_, tag)| tag.split_once('@'))
                .and_then(|(pid, h)| Some((pid.parse::<u32>().ok()?, h)));
            if let Some((pid, h)) = owner
                && h == host()
                && !may_run(pid)
            {
                return true;
            }
            e.metadata()
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.elapsed().ok())
                .is_some_and(|age| age > STALE_TEMPORARY_AGE)
        })
        .map(|e| e.path())
        .collect()
}

/// Where writing `path` lands: the file a symbolic link points to (so that
/// the link stays a link), else `path`.
fn landing(path: &Path) -> PathBuf {
    let mut p = path.to_path_buf();
    // A bounded walk: a loop of links ends at its 40th step, as the kernel's does.
    for _ in 0..40 {
        match std::fs::read_link(&p) {
            Ok(to) => p = p.parent().map_or(to.clone(), |dir| dir.join(&to)),
            Err(_) => break,
        }
    }
    p
}

/// Write `path` atomically: `write` fills a temporary file in the same
/// folder, which is synced and renamed over `path`, so that a reader sees
/// the old file or the whole new one. On failure the temporary file is
/// removed and `path` is untouched. A symbolic link is followed and its
/// target replaced. Anything that is not a regular file (a device such as
/// `/dev/null`, a FIFO) is written directly, never replaced.
pub fn write_atomically(path: &Path, write: impl FnOnce(&Path) -> anyhow::Result<()>) -> anyhow::Result<()> {
    use anyhow::Context;
    let target = landing(path);
    let result = match std::fs::metadata(&target) {
        Ok(m) if m.is_dir() => Err(anyhow::anyhow!("it is a directory")),
        Ok(m) if !m.is_file() => write(&target),
        _ => {
            let tmp = temporary_name(&target);
            let result = write(&tmp).and_then(|()| {
                std::fs::File::open(&tmp)?.sync_all()?;
                std::fs::rename(&tmp, &target)?;
                Ok(())
            });
            if result.is_err() {
                let _ = std::fs::remove_file(&tmp);
            }
            result
        }
    };
    result.with_context(|| format!("writing {}", path.display()))
}

/// Write bytes atomically (see [`write_atomically`]).
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    write_atomically(path, |tmp| {
        let mut f = BufWriter::new(std::fs::File::create(tmp)?);
        f.write_all(bytes)?;
        f.flush()?;
        Ok(())
    })
}

/// Write a file the user named: `-` is standard output, anything else is
/// written as [`write_bytes_atomically`] does.
pub fn write_named(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    if path.as_os_str() == "-" {
        let mut out = std::io::stdout().lock();
        out.write_all(bytes)?;
        out.flush()?;
        Ok(())
    } else {
        write_bytes_atomically(path, bytes)
    }
}

/// Linear to sRGB-encoded (IEC 61966-2-1), clamped to 0 ..= 1; NaN is 0.
pub fn srgb_encode(linear: f32) -> f32 {
    let c = if linear.is_nan() { 0.0 } else { linear.clamp(0.0, 1.0) };
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Linear to sRGB-encoded 8 bit, clamped.
pub fn srgb8(linear: f32) -> u8 {
    (srgb_encode(linear) * 255.0 + 0.5) as u8
}

/// The key under which a frame file carries its fingerprint: a PNG `tEXt`
/// chunk's keyword, an EXR header attribute's name. A frame swapped with
/// another, or replaced by any other image, is told by it.
pub const FINGERPRINT_KEY: &str = "flyby-fingerprint";

/// How a frame becomes PNG pixels: what lies behind it, and the bits per
/// channel (8 or 16).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PngStyle {
    pub background: Background,
    pub bits: u8,
}

impl PngStyle {
    /// 8-bit RGB over `background`.
    pub fn over(background: [f32; 3]) -> PngStyle {
        PngStyle {
            background: Background::Color(background),
            bits: 8,
        }
    }
}

/// Encode a frame as sRGB PNG, with the `sRGB` chunk (and the `gAMA` and
/// `cHRM` values PNG 3 §11.3.2.5 gives for readers that know only those)
/// and its fingerprint in a `tEXt` chunk. Over a colour: RGB composited
/// over it. Transparent: RGBA with straight (unassociated) alpha, as PNG
/// defines it: the colour is the premultiplied colour divided by the
/// coverage, then sRGB-encoded; the alpha stays linear. A straight colour
/// above 1 (a bright, partly covered edge) clips, as in any integer PNG.
pub fn png_bytes(image: &FrameImage, style: PngStyle, fingerprint: &str) -> anyhow::Result<Vec<u8>> {
    let max = if style.bits == 16 { 65535.0 } else { 255.0 };
    let quantize = |x: f32| (x * max + 0.5) as u16;
    let samples: Vec<u16> = match style.background {
        Background::Color(bg) => image
            .over(bg)
            .flat_map(|p| p.map(|c| quantize(srgb_encode(c))))
            .collect(),
        Background::Transparent => image
            .rgba
            .iter()
            .flat_map(|p| {
                let a = if p[3].is_nan() { 0.0 } else { p[3].clamp(0.0, 1.0) };
                let colour = |c: f32| if a > 0.0 { quantize(srgb_encode(c / a)) } else { 0 };
                [colour(p[0]), colour(p[1]), colour(p[2]), quantize(a)]
            })
            .collect(),
    };
    let bytes: Vec<u8> = if style.bits == 16 {
        samples.iter().flat_map(|s| s.to_be_bytes()).collect()
    } else {
        samples.iter().map(|&s| s as u8).collect()
    };
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, image.width, image.height);
    encoder.set_color(match style.background {
        Background::Color(_) => png::ColorType::Rgb,
        Background::Transparent => png::ColorType::Rgba,
    });
    encoder.set_depth(if style.bits == 16 {
        png::BitDepth::Sixteen
    } else {
        png::BitDepth::Eight
    });
    encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    encoder.set_source_gamma(png::ScaledFloat::from_scaled(SRGB_GAMA));
    encoder.set_source_chromaticities(srgb_chromaticities());
    encoder.add_text_chunk(FINGERPRINT_KEY.into(), fingerprint.into())?;
    let mut writer = encoder.write_header()?;
    writer.write_image_data(&bytes)?;
    writer.finish()?;
    Ok(out)
}

/// The `gAMA` value that stands for sRGB (1/2.2 × 100000, PNG 3 §11.3.2.5).
const SRGB_GAMA: u32 = 45455;

/// The `cHRM` values that stand for sRGB: the Rec. 709 primaries and D65
/// white point, × 100000 (PNG 3 §11.3.2.5).
fn srgb_chromaticities() -> png::SourceChromaticities {
    let xy = |x: u32, y: u32| (png::ScaledFloat::from_scaled(x), png::ScaledFloat::from_scaled(y));
    png::SourceChromaticities {
        white: xy(31270, 32900),
        red: xy(64000, 33000),
        green: xy(30000, 60000),
        blue: xy(15000, 6000),
    }
}

/// Write a frame file in `format` (atomically), carrying `fingerprint`.
pub fn write_frame(
    path: &Path,
    format: ImageFormat,
    image: &FrameImage,
    png: PngStyle,
    fingerprint: &str,
) -> anyhow::Result<()> {
    match format {
        ImageFormat::Png => write_bytes_atomically(path, &png_bytes(image, png, fingerprint)?),
        ImageFormat::Exr => write_atomically(path, |tmp| write_exr(tmp, image, fingerprint)),
    }
}

/// Decode a whole frame file and return the fingerprint it carries (`None`
/// for an image without one). An error means that the file does not decode.
pub fn read_fingerprint(path: &Path, format: ImageFormat) -> anyhow::Result<Option<String>> {
    read_fingerprint_from(std::io::BufReader::new(std::fs::File::open(path)?), format)
}

/// [`read_fingerprint`] of a file's contents.
pub fn read_fingerprint_from(
    input: impl std::io::BufRead + std::io::Seek,
    format: ImageFormat,
) -> anyhow::Result<Option<String>> {
    match format {
        ImageFormat::Png => {
            let mut reader = png::Decoder::new(input).read_info()?;
            // Row by row: memory follows one row, whatever size the header claims.
            while reader.next_row()?.is_some() {}
            reader.finish()?;
            Ok(reader
                .info()
                .uncompressed_latin1_text
                .iter()
                .find(|t| t.keyword == FINGERPRINT_KEY)
                .map(|t| t.text.clone()))
        }
        ImageFormat::Exr => {
            use exr::prelude::*;
            // The header first: the exr crate allocates what it claims before
            // reading a pixel, so a file flyby cannot have written is refused
            // here, and one without the fingerprint needs no pixels read.
            let mut input = input;
            let meta = exr::meta::MetaData::read_from_buffered(&mut input, false)?;
            let [header] = meta.headers.as_slice() else {
                anyhow::bail!("{} layers; a flyby frame has one", meta.headers.len());
            };
            let (w, h) = (header.layer_size.x(), header.layer_size.y());
            let side = MAX_IMAGE_SIDE as usize;
            if w > side || h > side || header.channels.list.len() > EXR_CHANNELS {
                anyhow::bail!(
                    "{w}×{h} pixels of {} channels: not a frame flyby writes",
                    header.channels.list.len()
                );
            }
            let fingerprint = match header.own_attributes.other.get(&Text::from(FINGERPRINT_KEY)) {
                Some(exr::meta::attribute::AttributeValue::Text(t)) => t.to_string(),
                _ => return Ok(None),
            };
            input.seek(std::io::SeekFrom::Start(0))?;
            // The pixels through the image crate, which reads every block
            // within its memory limits; the exr crate's own full reader has
            // debug assertions that malformed block tables trip.
            image::ImageReader::with_format(input, image::ImageFormat::OpenExr).decode()?;
            Ok(Some(fingerprint))
        }
    }
}

/// The channels of a flyby EXR frame: R, G, B, A and Z.
const EXR_CHANNELS: usize = 5;

fn write_exr(path: &Path, image: &FrameImage, fingerprint: &str) -> anyhow::Result<()> {
    use exr::prelude::*;
    let w = image.width as usize;
    let channels = SpecificChannels::build()
        .with_channel("R")
        .with_channel("G")
        .with_channel("B")
        .with_channel("A")
        .with_channel("Z")
        .with_pixel_fn(|Vec2(x, y): Vec2<usize>| {
            let p = image.rgba[y * w + x];
            (p[0], p[1], p[2], p[3], image.depth[y * w + x])
        });
    let mut exr = Image::from_channels((w, image.height as usize), channels);
    exr.layer_data.attributes.other.insert(
        Text::from(FINGERPRINT_KEY),
        exr::meta::attribute::AttributeValue::Text(Text::from(fingerprint)),
    );
    exr.write().non_parallel().to_file(path)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_endpoints_and_midpoint() {
        assert_eq!(srgb8(0.0), 0);
        assert_eq!(srgb8(1.0), 255);
        assert_eq!(srgb8(2.0), 255);
        assert_eq!(srgb8(0.214_041_14), 128); // linear 0.21404 is sRGB 0.5
    }
}
