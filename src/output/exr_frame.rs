//! EXR frames: one part of linear f32 passes, named as OpenEXR's
//! conventions have them (the beauty in `R G B A`, other layers as
//! `layer.channel`, the form Nuke's layers take), which Blender's reader
//! (tested: 5.0.1) maps to passes of one render layer and Mitsuba 3's
//! `Bitmap.split()` (tested: 3.9.1) to separate bitmaps, the beauty an
//! RGBA one:
//!
//! | channels | pass ([`crate::render::FrameImage`], [`crate::render::PassPixel`]) |
//! |---|---|
//! | `R G B A` | beauty: premultiplied RGB, coverage by the mesh and the faded ground |
//! | `depth.Z` | view-axis depth, coverage-weighted mean (∞ where nothing is) |
//! | `object.R G B`, `object.alpha` | the mesh alone, premultiplied, and its coverage |
//! | `shadow.R G B` | what the ground's shadows leave of a background |
//! | `N.X Y Z` | world-space shading normal |
//! | `albedo.R G B` | albedo |
//! | `id.V` (u32) | 1 + the file's index of the triangle most samples hit; 0 for none |
//!
//! Depth is `depth.Z` rather than a bare `Z`, and the object's coverage
//! `object.alpha` rather than `object.A`, because Mitsuba 3 (3.9) reads a
//! bare `Z` into the beauty (five channels, no longer RGBA) and refuses a
//! layer alpha named `A`; Blender reads both names as these do (`alpha` is
//! its A, as in Nuke's own layer names).
//!
//! The header carries OpenEXR's standard attributes `worldToCamera`,
//! `worldToNDC` ([`world_to_ndc`]),
//! `framesPerSecond`, `imageCounter` (the frame number) and
//! `chromaticities` (Rec.709, D65), the field of view
//! (`fieldOfViewHorizontal`, `fieldOfViewVertical`, in degrees), and the
//! frame's fingerprint.

use super::{FINGERPRINT_KEY, ReadError};
use crate::path::CameraPose;
use crate::render::FrameImage;
use crate::render::MAX_IMAGE_SIDE;
use exr::prelude::*;
use std::path::Path;

/// The lossless compressions every OpenEXR reader knows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExrCompression {
    /// Uncompressed.
    None,
    /// Run-length encoding: fast, for flat images.
    Rle,
    /// zlib, one scan line per block.
    Zips,
    /// zlib, 16 scan lines per block: small files, the usual choice.
    #[default]
    Zip,
    /// Wavelet and Huffman: best on noisy images.
    Piz,
}

impl ExrCompression {
    fn exr(self) -> Compression {
        match self {
            ExrCompression::None => Compression::Uncompressed,
            ExrCompression::Rle => Compression::RLE,
            ExrCompression::Zips => Compression::ZIP1,
            ExrCompression::Zip => Compression::ZIP16,
            ExrCompression::Piz => Compression::PIZ,
        }
    }
}

/// What an EXR frame's header records of how it was made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameFacts {
    /// The frame number (`imageCounter`).
    pub frame: usize,
    /// The sequence's frames per second (`framesPerSecond`).
    pub fps: f64,
    /// Row-major, for row vectors (see [`world_to_camera`]).
    pub world_to_camera: [f64; 16],
    /// Row-major, for row vectors (see [`world_to_ndc`]).
    pub world_to_ndc: [f64; 16],
    /// Horizontal and vertical field of view, degrees.
    pub fov_deg: [f64; 2],
}

/// The largest block of pixels (a scan-line group or a tile, all channels)
/// an EXR may need before it is decoded: a 32768-pixel-wide group of 16
/// lines of 32 f32 channels. The decoders allocate a block's claimed size
/// up front, so a corrupt header could otherwise ask for any amount.
pub const MAX_BLOCK_BYTES: usize = 32768 * 16 * 32 * 4;

/// Refuse an EXR whose header claims more than a frame can be: a side
/// beyond [`MAX_IMAGE_SIDE`] or a block beyond [`MAX_BLOCK_BYTES`]. Reads
/// the header only (the stream is left after it).
pub fn check_header(input: impl std::io::Read + std::io::Seek) -> std::result::Result<exr::meta::MetaData, ReadError> {
    let meta = exr::meta::MetaData::read_from_buffered(input, false)?;
    let side = MAX_IMAGE_SIDE as usize;
    for header in &meta.headers {
        let (w, h) = (header.layer_size.x(), header.layer_size.y());
        if w > side || h > side {
            return Err(ReadError::TooLarge {
                width: w,
                height: h,
                side,
            });
        }
        let block = header.max_block_byte_size();
        if block > MAX_BLOCK_BYTES {
            return Err(ReadError::BlockTooLarge {
                block,
                max: MAX_BLOCK_BYTES,
            });
        }
    }
    Ok(meta)
}

/// The channels a flyby EXR frame has.
pub const CHANNELS: usize = 19;

/// `framesPerSecond` of a rate that is not a whole number: the nearest
/// multiple of 1/1001, which states the NTSC rates (30000/1001 …) exactly.
const FPS_DENOMINATOR: u32 = 1001;

/// `framesPerSecond` as OpenEXR's rational.
fn fps_rational(fps: f64) -> (i32, u32) {
    if fps.fract() == 0.0 {
        (fps as i32, 1)
    } else {
        ((fps * f64::from(FPS_DENOMINATOR)).round() as i32, FPS_DENOMINATOR)
    }
}

pub(super) fn write(
    path: &Path,
    image: &FrameImage,
    compression: ExrCompression,
    facts: &FrameFacts,
    fingerprint: &str,
) -> exr::error::UnitResult {
    let (w, h) = (image.width as usize, image.height as usize);
    let n = w * h;
    let no_passes;
    let passes = if image.passes.len() == n {
        &image.passes[..]
    } else {
        no_passes = vec![crate::render::PassPixel::default(); n];
        &no_passes[..]
    };
    let floats =
        |name: &str, f: &dyn Fn(usize) -> f32| AnyChannel::new(name, FlatSamples::F32((0..n).map(f).collect()));
    let rgba = |c: usize| move |i: usize| image.rgba[i][c];
    let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::from_vec(vec![
        floats("R", &rgba(0)),
        floats("G", &rgba(1)),
        floats("B", &rgba(2)),
        floats("A", &rgba(3)),
        floats("depth.Z", &|i| image.depth[i]),
        floats("object.R", &|i| passes[i].object[0]),
        floats("object.G", &|i| passes[i].object[1]),
        floats("object.B", &|i| passes[i].object[2]),
        floats("object.alpha", &|i| passes[i].object[3]),
        floats("shadow.R", &|i| passes[i].shadow[0]),
        floats("shadow.G", &|i| passes[i].shadow[1]),
        floats("shadow.B", &|i| passes[i].shadow[2]),
        floats("N.X", &|i| passes[i].normal[0]),
        floats("N.Y", &|i| passes[i].normal[1]),
        floats("N.Z", &|i| passes[i].normal[2]),
        floats("albedo.R", &|i| passes[i].albedo[0]),
        floats("albedo.G", &|i| passes[i].albedo[1]),
        floats("albedo.B", &|i| passes[i].albedo[2]),
        AnyChannel::new("id.V", FlatSamples::U32(passes.iter().map(|p| p.triangle).collect())),
    ]);
    debug_assert_eq!(channels.len(), CHANNELS);
    let matrix = |m: &[f64; 16]| m.map(|x| x as f32);
    let mut attributes = LayerAttributes {
        world_to_camera: Some(matrix(&facts.world_to_camera)),
        world_to_normalized_device: Some(matrix(&facts.world_to_ndc)),
        horizontal_field_of_view: Some(facts.fov_deg[0] as f32),
        vertical_field_of_view: Some(facts.fov_deg[1] as f32),
        frames_per_second: Some(fps_rational(facts.fps)),
        software_name: Some(Text::from(concat!("flyby ", env!("CARGO_PKG_VERSION")))),
        ..LayerAttributes::default()
    };
    // The exr crate keeps custom attributes in hash maps and writes each in
    // its iteration order, which changes from process to process; one in
    // the layer's map and one in the image's keeps the bytes the same
    // (the layer's come first, and a reader finds both in the one header).
    attributes.other.insert(
        Text::from(FINGERPRINT_KEY),
        AttributeValue::Text(Text::from(fingerprint)),
    );
    let encoding = Encoding {
        compression: compression.exr(),
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    };
    let layer = Layer::new((w, h), attributes, encoding, AnyChannels::sort(channels));
    let mut exr = Image::from_layer(layer);
    exr.attributes
        .other
        .insert(Text::from("imageCounter"), AttributeValue::I32(facts.frame as i32));
    exr.attributes.chromaticities = Some(exr::meta::attribute::Chromaticities {
        red: Vec2(0.64, 0.33),
        green: Vec2(0.30, 0.60),
        blue: Vec2(0.15, 0.06),
        white: Vec2(0.3127, 0.3290),
    });
    exr.write().non_parallel().to_file(path)
}

/// OpenEXR's `worldToCamera` (its standard attribute): the 4×4 matrix,
/// row-major, that takes a world point as a row vector `[x y z 1]` to
/// camera space, which is RenderMan's: x right, y up, z along the view
/// axis (positive in front), so left-handed. Computed in f64 from the pose.
pub fn world_to_camera(pose: &CameraPose) -> [f64; 16] {
    let p = pose.position;
    let [r, u, f] = [pose.right(), pose.up(), pose.forward()];
    [
        r.x,
        u.x,
        f.x,
        0.0, //
        r.y,
        u.y,
        f.y,
        0.0, //
        r.z,
        u.z,
        f.z,
        0.0, //
        -r.dot(p),
        -u.dot(p),
        -f.dot(p),
        1.0,
    ]
}

/// OpenEXR's `worldToNDC` of a camera at `pose` with vertical field of
/// view `fov_y` (radians) and a `width × height` image: a world point as a row vector `[x y z 1]`
/// times this matrix, divided by the result's w, has x and y in
/// normalised device coordinates, (0, 0) at the image's top-left corner
/// and (1, 1) at its bottom-right one, so that they times the image size
/// are pixel coordinates as [`crate::render::camera::PinholeCamera`] defines them (z, always 1,
/// is discarded).
pub fn world_to_ndc(pose: &CameraPose, fov_y: f64, width: u32, height: u32) -> [f64; 16] {
    // As `PinholeCamera::new` computes them.
    let hh = (0.5 * fov_y).tan();
    let hw = hh * f64::from(width) / f64::from(height);
    // Camera space [xc yc zc 1] → [xc/(2hw) + zc/2, −yc/(2hh) + zc/2, zc, zc].
    let camera_to_ndc = [
        0.5 / hw,
        0.0,
        0.0,
        0.0, //
        0.0,
        -0.5 / hh,
        0.0,
        0.0, //
        0.5,
        0.5,
        1.0,
        1.0, //
        0.0,
        0.0,
        0.0,
        0.0,
    ];
    let a = world_to_camera(pose);
    std::array::from_fn(|k| {
        let (i, j) = (k / 4, k % 4);
        (0..4).map(|m| a[4 * i + m] * camera_to_ndc[4 * m + j]).sum()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::camera::Intrinsics;
    use glam::{DQuat, DVec3};

    /// OpenEXR's matrices put a world point where the intrinsics do: camera
    /// z is the depth along the view axis, and NDC times the image size is
    /// the pixel position.
    #[test]
    fn openexr_matrices_agree_with_the_intrinsics() {
        let pose = CameraPose {
            position: DVec3::new(0.3, 0.2, 4.0),
            orientation: DQuat::from_rotation_y(0.2) * DQuat::from_rotation_x(-0.1),
        };
        let fov = 40f64.to_radians();
        let k = Intrinsics::new(fov, 640, 360);
        let times = |p: DVec3, m: &[f64; 16]| -> [f64; 4] {
            std::array::from_fn(|j| p.x * m[j] + p.y * m[4 + j] + p.z * m[8 + j] + m[12 + j])
        };
        for world in [DVec3::ZERO, DVec3::new(0.5, -0.4, 0.2), DVec3::new(-0.7, 0.3, -0.5)] {
            let c = pose.orientation.inverse() * (world - pose.position);
            let (x, y, z) = (c.x, c.y, -c.z);
            let camera = times(world, &world_to_camera(&pose));
            for (got, want) in camera.iter().zip([x, y, z, 1.0]) {
                assert!((got - want).abs() < 1e-12, "{camera:?} vs {:?}", [x, y, z]);
            }
            let ndc = times(world, &world_to_ndc(&pose, fov, 640, 360));
            let (u, v) = (ndc[0] / ndc[3] * 640.0, ndc[1] / ndc[3] * 360.0);
            assert!((u - (k.fx * x / z + k.cx)).abs() < 1e-9, "{u}");
            assert!((v - (k.cy - k.fy * y / z)).abs() < 1e-9, "{v}");
        }
    }
}
