//! Frame files: PNG ([`png_frame`]: display-encoded through a view
//! transform ([`view`]), 8 or 16 bits, over the background or with alpha)
//! and EXR ([`exr_frame`]: linear f32 passes that compositors read). Every file is
//! written to a temporary name in the same folder and renamed, so a reader
//! never sees a truncated frame under the final name.
//!
//! A temporary name says who writes it: `.NAME.PID@HOST.partial`. Several
//! renders (shards on a farm) may share a folder, so a run removes only
//! leftovers that no live process will finish: those of a process of this
//! host that has ended, and any older than [`STALE_TEMPORARY_AGE`].

pub mod dataset;
mod error;
pub mod exr_frame;
pub mod png_frame;
pub mod view;

pub use error::{ReadError, WriteCause, WriteError};
pub use exr_frame::{ExrCompression, FrameFacts};
pub use png_frame::{Background, PngStyle, png_bytes};
pub use view::{ViewTransform, srgb_encode, srgb8};

use crate::render::FrameImage;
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
pub fn write_atomically<E: Into<WriteCause>>(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), WriteError> {
    let target = landing(path);
    let result = match std::fs::metadata(&target) {
        Ok(m) if m.is_dir() => Err(WriteCause::IsDirectory),
        Ok(m) if !m.is_file() => write(&target).map_err(Into::into),
        _ => {
            let tmp = temporary_name(&target);
            let result = write(&tmp).map_err(Into::into).and_then(|()| {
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
    result.map_err(|cause| WriteError {
        path: path.to_path_buf(),
        cause,
    })
}

/// Write bytes atomically (see [`write_atomically`]).
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomically(path, |tmp| -> std::io::Result<()> {
        let mut f = BufWriter::new(std::fs::File::create(tmp)?);
        f.write_all(bytes)?;
        f.flush()?;
        Ok(())
    })
}

/// The key under which a frame file carries its fingerprint: a PNG `tEXt`
/// chunk's keyword, an EXR header attribute's name. A frame swapped with
/// another, or replaced by any other image, is told by it.
pub const FINGERPRINT_KEY: &str = "flyby-fingerprint";

/// The frame file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ImageFormat {
    /// Display-encoded (a view transform), 8 or 16 bits, over the background or with alpha.
    #[default]
    Png,
    /// Linear f32 passes: beauty RGBA (premultiplied), depth, object, shadow, normal, albedo, id.
    Exr,
}

impl ImageFormat {
    /// The file name extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            ImageFormat::Png => "png",
            ImageFormat::Exr => "exr",
        }
    }

    /// Whether frames in this format carry the compositing passes, which the
    /// renderer then computes.
    pub fn carries_passes(self) -> bool {
        self == ImageFormat::Exr
    }
}

/// Where and how frames are written.
#[derive(Clone, Debug, serde::Serialize)]
pub struct OutputSettings {
    /// The folder of the frames and their manifest.
    pub directory: PathBuf,
    /// The frame file format.
    pub format: ImageFormat,
    /// Bits per PNG channel: 8 or 16.
    pub png_bits: u8,
    /// How PNG frames show linear light.
    pub view_transform: ViewTransform,
    /// How EXR frames are compressed.
    pub exr_compression: ExrCompression,
    /// File stem with one run of `#` for the zero-padded frame number.
    pub pattern: String,
    /// Whether each frame also gets its depth and object mask as 16-bit
    /// PNGs ([`dataset`]).
    pub dataset_passes: bool,
    /// What PNG frames are composited over (the scene's `render.background`).
    #[serde(skip)]
    pub background: Background,
}

impl OutputSettings {
    /// The pattern around its `#` run, and the run's width.
    fn pattern_parts(&self) -> (&str, usize, &str) {
        let start = self.pattern.find('#').expect("validated pattern has #");
        let width = self.pattern[start..].chars().take_while(|&c| c == '#').count();
        (&self.pattern[..start], width, &self.pattern[start + width..])
    }

    /// The file name of frame `index`: the pattern's `#` run replaced by the
    /// number, zero-padded to the run's width (which validation makes wide
    /// enough for every frame).
    pub fn file_name(&self, index: usize) -> String {
        let (before, width, after) = self.pattern_parts();
        format!("{before}{index:0width$}{after}.{}", self.format.extension())
    }

    /// The frame number of a file named by the pattern, in either format
    /// (the extension's case aside), if it is one.
    pub fn frame_index_of(&self, name: &str) -> Option<usize> {
        let (before, width, after) = self.pattern_parts();
        let (stem, ext) = name.rsplit_once('.')?;
        if !["png", "exr"].iter().any(|e| ext.eq_ignore_ascii_case(e)) {
            return None;
        }
        let digits = stem.strip_prefix(before)?.strip_suffix(after)?;
        (digits.len() >= width && digits.bytes().all(|b| b.is_ascii_digit()))
            .then(|| digits.parse().ok())
            .flatten()
    }
}

impl OutputSettings {
    /// Frame `index`'s depth and mask PNGs, as paths relative to the
    /// frames' folder, when the scene writes them.
    pub fn pass_names(&self, index: usize) -> Option<[String; 2]> {
        let name = dataset::pass_file_name(&self.file_name(index));
        self.dataset_passes
            .then(|| [dataset::DEPTH_DIR, dataset::MASK_DIR].map(|d| format!("{d}/{name}")))
    }

    /// Every file of frame `index`, relative to the frames' folder: the
    /// frame, then its passes when the scene writes them.
    pub fn files_of(&self, index: usize) -> Vec<String> {
        self.files_with_formats(index)
            .into_iter()
            .map(|(name, _)| name)
            .collect()
    }

    /// [`OutputSettings::files_of`] with each file's format: the frame's
    /// own, the passes PNG.
    pub fn files_with_formats(&self, index: usize) -> Vec<(String, ImageFormat)> {
        let mut files = vec![(self.file_name(index), self.format)];
        files.extend(
            self.pass_names(index)
                .into_iter()
                .flatten()
                .map(|p| (p, ImageFormat::Png)),
        );
        files
    }
}

/// How frames are encoded: the file format and each format's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameEncoding {
    /// The file format.
    pub format: ImageFormat,
    /// How PNG frames are made.
    pub png: PngStyle,
    /// How EXR frames are compressed.
    pub exr_compression: ExrCompression,
}

/// Write a frame file (atomically) as `encoding` says, carrying
/// `fingerprint`; an EXR's header also records `facts`.
pub fn write_frame(
    path: &Path,
    encoding: &FrameEncoding,
    image: &FrameImage,
    facts: &FrameFacts,
    fingerprint: &str,
) -> Result<(), WriteError> {
    match encoding.format {
        ImageFormat::Png => {
            let bytes = png_bytes(image, encoding.png, fingerprint).map_err(|e| WriteError {
                path: path.to_path_buf(),
                cause: e.into(),
            })?;
            write_bytes_atomically(path, &bytes)
        }
        ImageFormat::Exr => write_atomically(path, |tmp| {
            exr_frame::write(tmp, image, encoding.exr_compression, facts, fingerprint)
        }),
    }
}

/// Decode a whole frame file and return the fingerprint it carries (`None`
/// for an image without one). An error means that the file does not decode.
pub fn read_fingerprint(path: &Path, format: ImageFormat) -> Result<Option<String>, ReadError> {
    read_fingerprint_from(std::io::BufReader::new(std::fs::File::open(path)?), format)
}

/// [`read_fingerprint`] of a file's contents.
pub fn read_fingerprint_from(
    input: impl std::io::BufRead + std::io::Seek,
    format: ImageFormat,
) -> Result<Option<String>, ReadError> {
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
            let meta = exr_frame::check_header(&mut input)?;
            let [header] = meta.headers.as_slice() else {
                return Err(ReadError::Layers(meta.headers.len()));
            };
            if header.channels.list.len() > exr_frame::CHANNELS {
                return Err(ReadError::Channels(header.channels.list.len()));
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
