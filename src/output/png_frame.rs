//! PNG frames: display-encoded (see [`super::view`]), 8 or 16 bits, over
//! the background or with straight alpha, tagged sRGB.

use super::FINGERPRINT_KEY;
use super::view::ViewTransform;
use crate::render::FrameImage;
use serde::Serialize;

/// How a frame becomes PNG pixels: what lies behind it, the view
/// transform, and the bits per channel (8 or 16).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PngStyle {
    /// What the frame is composited over: a colour, or nothing (RGBA).
    pub background: Background,
    /// How linear light becomes display code values.
    pub view: ViewTransform,
    /// Bits per channel: 8 or 16.
    pub bits: u8,
}

impl PngStyle {
    /// 8-bit RGB over `background`, the standard view.
    pub fn over(background: [f32; 3]) -> PngStyle {
        PngStyle {
            background: Background::Color(background),
            view: ViewTransform::Standard,
            bits: 8,
        }
    }
}

/// Encode a frame as sRGB PNG, with the `sRGB` chunk (and the `gAMA` and
/// `cHRM` values PNG 3 §11.3.2.5 gives for readers that know only those)
/// and its fingerprint in a `tEXt` chunk. Over a colour: RGB composited
/// over it, then through the view transform. Transparent: RGBA with
/// straight (unassociated) alpha, as PNG defines it: the colour is the
/// premultiplied colour divided by the coverage, then through the view
/// transform (as Blender does with a transparent film); the alpha stays linear. A straight colour
/// above 1 (a bright, partly covered edge) clips, as in any integer PNG.
pub fn png_bytes(image: &FrameImage, style: PngStyle, fingerprint: &str) -> Result<Vec<u8>, png::EncodingError> {
    let max = if style.bits == 16 { 65535.0 } else { 255.0 };
    let quantize = |x: f32| (x * max + 0.5) as u16;
    let view = style.view;
    // 8-bit codes come straight from `ViewTransform::encode8`, which gives
    // the same values as `quantize` without a `powf` per channel.
    let code = |rgb: [f32; 3]| -> [u16; 3] {
        if style.bits == 8 {
            view.encode8(rgb).map(u16::from)
        } else {
            view.encode(rgb).map(quantize)
        }
    };
    let samples: Vec<u16> = match style.background {
        Background::Color(bg) => image.over(bg).flat_map(code).collect(),
        Background::Transparent => image
            .rgba
            .iter()
            .flat_map(|p| {
                let a = if p[3].is_nan() { 0.0 } else { p[3].clamp(0.0, 1.0) };
                let [r, g, b] = if a > 0.0 {
                    code([p[0] / a, p[1] / a, p[2] / a])
                } else {
                    [0; 3]
                };
                [r, g, b, quantize(a)]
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

/// What lies behind the object and the ground in a PNG frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Background {
    /// A linear RGB colour, composited under the frame.
    Color([f32; 3]),
    /// None: the PNG keeps the coverage as its alpha channel.
    Transparent,
}

impl Serialize for Background {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Background::Color(c) => c.serialize(s),
            Background::Transparent => s.serialize_str("transparent"),
        }
    }
}
