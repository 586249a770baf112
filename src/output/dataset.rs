//! Dataset passes: each frame's depth and object mask as 16-bit grey PNGs,
//! the form NeRF and Gaussian-splatting loaders read (Nerfstudio's
//! `depth_file_path` and `mask_path`), in the folders [`DEPTH_DIR`] and
//! [`MASK_DIR`] beside the colour frames, under the colour frame's stem.
//!
//! - Depth: the view-axis distance `z` (scene units) as the integer
//!   `round(z / scale)`, `scale` from [`depth_scale`]; 0 where the pixel
//!   sees no surface or its depth does not fit in 16 bits. At the
//!   object's silhouette over the ground the value is the coverage-weighted
//!   mean of the two depths, as [`FrameImage::depth`] is.
//! - Mask: the mesh's coverage of the pixel (the fraction of its samples
//!   that hit the mesh, not the ground), `round(coverage · 65535)`; 0 is
//!   background, as Nerfstudio reads a mask.

use super::{FINGERPRINT_KEY, WriteError, write_bytes_atomically};
use crate::render::FrameImage;
use std::path::Path;

/// The folder of the depth PNGs, beside the colour frames.
pub const DEPTH_DIR: &str = "depth";
/// The folder of the mask PNGs, beside the colour frames.
pub const MASK_DIR: &str = "masks";
/// The PNG `tEXt` keyword under which a depth PNG states its scale
/// (scene units per level), so that the file explains itself.
pub const DEPTH_SCALE_KEY: &str = "flyby-depth-scale";

/// Scene units per depth level when everything fits: Nerfstudio's default
/// `depth_unit_scale_factor` (millimetres of a scene in metres), so that
/// its loader needs no flag for ordinary scenes.
const FINEST_DEPTH_SCALE: f64 = 1e-3;

/// A depth PNG larger than this when decoded is not read: the `image`
/// crate's default memory limit, which the colour frames are read within.
const MAX_DEPTH_BYTES: usize = 512 << 20;

/// The largest depth level; 0 means "no depth".
const MAX_LEVEL: f64 = 65535.0;

/// The depth scale of a sequence whose surfaces lie at most `far` scene
/// units from the camera: [`FINEST_DEPTH_SCALE`] times the smallest power
/// of ten with which `far` fits in 16 bits. A decimal scale keeps the
/// levels readable (millimetres, centimetres, …).
pub fn depth_scale(far: f64) -> f64 {
    let mut scale = FINEST_DEPTH_SCALE;
    // A non-finite or absurd far would loop for ever; 30 decades is any scene.
    for _ in 0..30 {
        if far / scale <= MAX_LEVEL {
            break;
        }
        scale *= 10.0;
    }
    scale
}

/// The 16-bit depth level of a depth `z` at `scale` (0: none, or too far).
pub fn depth_level(z: f32, scale: f64) -> u16 {
    let level = (f64::from(z) / scale).round();
    if z.is_finite() && z > 0.0 && level <= MAX_LEVEL {
        level as u16
    } else {
        0
    }
}

/// The 16-bit mask level of a coverage.
pub fn mask_level(coverage: f32) -> u16 {
    let c = if coverage.is_nan() {
        0.0
    } else {
        coverage.clamp(0.0, 1.0)
    };
    (c * 65535.0 + 0.5) as u16
}

/// The depth PNG of `image` at `scale`, carrying `fingerprint`.
pub fn depth_png(image: &FrameImage, scale: f64, fingerprint: &str) -> Result<Vec<u8>, png::EncodingError> {
    let levels: Vec<u16> = image.depth.iter().map(|&z| depth_level(z, scale)).collect();
    grey16(image, &levels, fingerprint, Some(scale))
}

/// The mask PNG of `image` (which must keep its passes), carrying `fingerprint`.
pub fn mask_png(image: &FrameImage, fingerprint: &str) -> Result<Vec<u8>, png::EncodingError> {
    assert_eq!(image.passes.len(), image.depth.len(), "a mask needs the frame's passes");
    let levels: Vec<u16> = image.passes.iter().map(|p| mask_level(p.object[3])).collect();
    grey16(image, &levels, fingerprint, None)
}

/// Write `image`'s depth PNG (at `scale`) as `depth` and its mask PNG as
/// `mask`, each atomically and carrying `fingerprint`.
pub fn write_passes(
    image: &FrameImage,
    scale: f64,
    fingerprint: &str,
    [depth, mask]: [&Path; 2],
) -> Result<(), WriteError> {
    let encoded = |r: Result<Vec<u8>, png::EncodingError>, path: &Path| {
        r.map_err(|e| WriteError {
            path: path.to_path_buf(),
            cause: e.into(),
        })
    };
    write_bytes_atomically(depth, &encoded(depth_png(image, scale, fingerprint), depth)?)?;
    write_bytes_atomically(mask, &encoded(mask_png(image, fingerprint), mask)?)
}

/// A 16-bit grey PNG of `levels` (linear data, so no colour chunks).
fn grey16(
    image: &FrameImage,
    levels: &[u16],
    fingerprint: &str,
    scale: Option<f64>,
) -> Result<Vec<u8>, png::EncodingError> {
    let bytes: Vec<u8> = levels.iter().flat_map(|l| l.to_be_bytes()).collect();
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, image.width, image.height);
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(png::BitDepth::Sixteen);
    encoder.add_text_chunk(FINGERPRINT_KEY.into(), fingerprint.into())?;
    if let Some(s) = scale {
        encoder.add_text_chunk(DEPTH_SCALE_KEY.into(), s.to_string())?;
    }
    let mut writer = encoder.write_header()?;
    writer.write_image_data(&bytes)?;
    writer.finish()?;
    Ok(out)
}

/// A depth PNG's depths (scene units, row-major; infinite where it has
/// none) and its size, at the scale its [`DEPTH_SCALE_KEY`] chunk states.
/// `None` where it is not a 16-bit grey PNG with that chunk.
pub fn read_depth_png(input: impl std::io::BufRead + std::io::Seek) -> Option<(usize, usize, Vec<f32>)> {
    let mut reader = png::Decoder::new(input).read_info().ok()?;
    let (w, h) = (reader.info().width as usize, reader.info().height as usize);
    if reader.info().color_type != png::ColorType::Grayscale
        || reader.info().bit_depth != png::BitDepth::Sixteen
        || w.checked_mul(h)?.checked_mul(2)? > MAX_DEPTH_BYTES
    {
        return None;
    }
    let mut bytes = vec![0u8; reader.output_buffer_size()?];
    reader.next_frame(&mut bytes).ok()?;
    let scale: f64 = reader
        .info()
        .uncompressed_latin1_text
        .iter()
        .find(|t| t.keyword == DEPTH_SCALE_KEY)?
        .text
        .parse()
        .ok()
        .filter(|s: &f64| s.is_finite() && *s > 0.0)?;
    let depth = bytes
        .chunks_exact(2)
        .take(w * h)
        .map(|b| match u16::from_be_bytes([b[0], b[1]]) {
            0 => f32::INFINITY,
            l => (f64::from(l) * scale) as f32,
        })
        .collect();
    Some((w, h, depth))
}

/// The file name of a pass of the colour frame named `frame_file`: its
/// stem, as PNG.
pub fn pass_file_name(frame_file: &str) -> String {
    let stem = frame_file.rsplit_once('.').map_or(frame_file, |(s, _)| s);
    format!("{stem}.png")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_is_millimetres_until_the_far_side_does_not_fit() {
        assert_eq!(depth_scale(10.0), 1e-3);
        assert_eq!(depth_scale(65.535), 1e-3);
        assert!((depth_scale(65.6) - 1e-2).abs() < 1e-15);
        assert!((depth_scale(7000.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn levels_round_and_refuse_what_does_not_fit() {
        assert_eq!(depth_level(1.2344, 1e-3), 1234);
        assert_eq!(depth_level(1.2346, 1e-3), 1235);
        assert_eq!(depth_level(f32::INFINITY, 1e-3), 0);
        assert_eq!(depth_level(70.0, 1e-3), 0);
        assert_eq!(depth_level(0.0, 1e-3), 0);
        assert_eq!(mask_level(1.0), 65535);
        assert_eq!(mask_level(0.5), 32768);
        assert_eq!(mask_level(f32::NAN), 0);
    }

    #[test]
    fn a_pass_takes_the_frame_stem() {
        assert_eq!(pass_file_name("frame_0007.exr"), "frame_0007.png");
        assert_eq!(pass_file_name("frame_0007.png"), "frame_0007.png");
    }
}
