//! Estimating the in-plane turn between two frames from the images alone.
//!
//! Two stages, because each is good where the other is not:
//!
//! 1. [`spectrum`]: log-polar correlation of windowed magnitude spectra
//!    (Reddy & Chatterji 1996). It ignores shifts and finds any turn in
//!    (−90°, 90°] to a few tenths of a degree, on the central square
//!    resampled to one working size.
//! 2. [`align`]: direct Gauss–Newton alignment of the whole frames at their
//!    own resolution over a turn about the image centre, a shift and a
//!    brightness gain and offset (Lucas & Kanade 1981), started from the
//!    first estimate. It measures the turn to thousandths of a degree on
//!    renders, and shifts or shading changes between frames do not bias it
//!    because they are parameters of the fit.
//!
//! What is measured is the apparent turn of the whole picture: on an orbit
//! that includes the object's own turn in view, not only the camera's roll.
//!
//! The sign follows [`crate::roll`]: positive when the image content turns
//! clockwise on screen, as it does when the camera rolls right-handed about
//! its +Z.

pub mod align;
pub mod spectrum;

use std::path::Path;

/// Frames whose shorter side is smaller than this are refused. On renders
/// turned by 0.05°–10°, with shifts and brightness changes, the worst error
/// was 0.009° at 640×360, 0.047° at 114×64, 0.059° at 85×48 and 0.16° at
/// 57×32 (tests/image_roll.rs prints the table): 64 keeps the promised 0.1°
/// with a margin.
pub const MIN_SIDE: u32 = 64;

/// Why a frame cannot be measured.
#[derive(Debug, thiserror::Error)]
pub enum ImageRollError {
    /// The decoder's message (its source chain repeats it, so only the message is kept).
    #[error("cannot read the image: {0}")]
    Unreadable(String),
    /// A frame too small to measure.
    #[error("{width}×{height} px is too small to measure a turn: the shorter side must be at least {MIN_SIDE} px")]
    TooSmall {
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
    },
}

/// A grey frame, row-major, top row first, values about 0 ..= 1 (sRGB-encoded).
#[derive(Clone, Debug)]
pub struct GrayFrame {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width × height` values.
    pub pixels: Vec<f32>,
}

impl GrayFrame {
    /// The grey levels of an image: luma of the sRGB-encoded colour. Float
    /// images (EXR) hold linear light and are encoded first, so that a frame
    /// reads the same from its PNG and from its EXR.
    pub fn from_image(img: &image::DynamicImage) -> GrayFrame {
        let linear = matches!(
            img,
            image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
        );
        let rgb = img.to_rgb32f();
        let encode = |v: f32| if linear { crate::output::srgb_encode(v) } else { v };
        GrayFrame {
            width: rgb.width() as usize,
            height: rgb.height() as usize,
            pixels: rgb
                .pixels()
                .map(|p| 0.2126 * encode(p[0]) + 0.7152 * encode(p[1]) + 0.0722 * encode(p[2]))
                .collect(),
        }
    }

    /// Read a PNG or EXR frame (any format the `image` crate decodes).
    pub fn load(file: &Path) -> Result<GrayFrame, ImageRollError> {
        let bytes = std::fs::read(file).map_err(|e| ImageRollError::Unreadable(e.to_string()))?;
        GrayFrame::decode(&bytes, image::ImageFormat::from_path(file).ok())
    }

    /// Decode a frame's bytes, in `format` (else the one its first bytes
    /// say), within the `image` crate's default memory limits, so that a
    /// header claiming a huge image is refused (an EXR's blocks too, which
    /// its decoder allocates before those limits apply).
    pub fn decode(bytes: &[u8], format: Option<image::ImageFormat>) -> Result<GrayFrame, ImageRollError> {
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes));
        match format {
            Some(f) => reader.set_format(f),
            None => {
                reader = reader
                    .with_guessed_format()
                    .map_err(|e| ImageRollError::Unreadable(e.to_string()))?
            }
        }
        if reader.format() == Some(image::ImageFormat::OpenExr) {
            crate::output::exr_frame::check_header(std::io::Cursor::new(bytes))
                .map_err(|e| ImageRollError::Unreadable(e.to_string()))?;
        }
        let img = reader.decode().map_err(|e| ImageRollError::Unreadable(e.to_string()))?;
        Ok(GrayFrame::from_image(&img))
    }
}

/// A frame made ready for comparison: its spectrum signature and its
/// alignment pyramid.
pub struct Prepared {
    /// The frame's own size (the alignment may work on a reduced copy).
    size: (usize, usize),
    coarse: spectrum::Signature,
    fine: align::Pyramid,
}

impl Prepared {
    /// Prepare a frame; refused when it is smaller than [`MIN_SIDE`].
    pub fn new(frame: &GrayFrame) -> Result<Prepared, ImageRollError> {
        if frame.width.min(frame.height) < MIN_SIDE as usize {
            return Err(ImageRollError::TooSmall {
                width: frame.width as u32,
                height: frame.height as u32,
            });
        }
        Ok(Prepared {
            size: (frame.width, frame.height),
            coarse: spectrum::Signature::new(frame),
            fine: align::Pyramid::new(frame),
        })
    }

    /// The frame's size in pixels.
    pub fn size(&self) -> (usize, usize) {
        self.size
    }

    /// The turn from this frame to `next` in degrees, in (−90, 90]; `None`
    /// when the frames have too little detail in common to measure one.
    /// Both frames must have the same size.
    pub fn rotation_to(&self, next: &Prepared) -> Option<f64> {
        let start = self.coarse.rotation_to(&next.coarse);
        align::refine(&self.fine, &next.fine, start.to_radians()).map(|m| m.turn.to_degrees())
    }
}
