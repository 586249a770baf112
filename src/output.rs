//! Frame files: PNG (8-bit sRGB over the background) and EXR (linear f32
//! RGBA, premultiplied, coverage alpha, plus depth `Z`). Every file is
//! written to a temporary name in the same folder and renamed, so a reader
//! never sees a truncated frame under the final name.

use crate::render::FrameImage;
use crate::scene::ImageFormat;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The temporary name a file is written under before its rename.
pub fn temporary_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.partial"))
}

/// Write `path` atomically: `write` fills a temporary file, which is synced
/// and renamed over `path`. On failure the temporary file is removed.
pub fn write_atomically(path: &Path, write: impl FnOnce(&Path) -> anyhow::Result<()>) -> anyhow::Result<()> {
    let tmp = temporary_name(path);
    let result = write(&tmp).and_then(|()| {
        std::fs::File::open(&tmp)?.sync_all()?;
        std::fs::rename(&tmp, path)?;
        Ok(())
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Write bytes atomically.
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    write_atomically(path, |tmp| {
        let mut f = BufWriter::new(std::fs::File::create(tmp)?);
        f.write_all(bytes)?;
        f.flush()?;
        Ok(())
    })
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

/// Encode a frame as 8-bit sRGB RGB PNG composited over `background`.
pub fn png_bytes(image: &FrameImage, background: [f32; 3]) -> anyhow::Result<Vec<u8>> {
    use image::ImageEncoder;
    let rgb: Vec<u8> = image.over(background).flat_map(|p| p.map(srgb8)).collect();
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out).write_image(
        &rgb,
        image.width,
        image.height,
        image::ExtendedColorType::Rgb8,
    )?;
    Ok(out)
}

/// Write a frame file in `format`.
pub fn write_frame(path: &Path, format: ImageFormat, image: &FrameImage, background: [f32; 3]) -> anyhow::Result<()> {
    match format {
        ImageFormat::Png => write_bytes_atomically(path, &png_bytes(image, background)?),
        ImageFormat::Exr => write_atomically(path, |tmp| write_exr(tmp, image)),
    }
}

fn write_exr(path: &Path, image: &FrameImage) -> anyhow::Result<()> {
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
    Image::from_channels((w, image.height as usize), channels)
        .write()
        .non_parallel()
        .to_file(path)?;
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
