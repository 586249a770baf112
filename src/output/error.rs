//! Why a frame (or any file flyby writes) cannot be written, and why a file
//! does not read back as a frame. Causes are part of the message, not a
//! `source`, so that a chain of errors does not print them twice.

use std::path::PathBuf;

/// A file that could not be written; `path` is untouched.
#[derive(Debug, thiserror::Error)]
#[error("writing {}: {cause}", path.display())]
pub struct WriteError {
    /// The file asked for.
    pub path: PathBuf,
    /// Why.
    pub cause: WriteCause,
}

/// Why a file could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteCause {
    /// The path names a folder.
    #[error("it is a folder, not a file")]
    IsDirectory,
    /// The file system refused.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The PNG encoder refused.
    #[error("{0}")]
    Png(#[from] png::EncodingError),
    /// The EXR encoder refused.
    #[error("{0}")]
    Exr(#[from] exr::error::Error),
    /// A caller's writer failed (an external encoder, say).
    #[error("{0}")]
    Writer(Box<dyn std::error::Error + Send + Sync>),
}

/// Why a file is not a frame flyby reads.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// It cannot be read.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// It is not a valid PNG.
    #[error("{0}")]
    Png(#[from] png::DecodingError),
    /// Its EXR header is not valid.
    #[error("{0}")]
    Exr(#[from] exr::error::Error),
    /// Its pixels do not decode.
    #[error("{0}")]
    Image(#[from] image::ImageError),
    /// Its header claims a larger image than flyby writes or reads.
    #[error("{width}×{height} pixels: larger than the {side}×{side} flyby reads")]
    TooLarge {
        /// The claimed width.
        width: usize,
        /// The claimed height.
        height: usize,
        /// The largest side read.
        side: usize,
    },
    /// Its header claims blocks larger than a frame's.
    #[error("blocks of {block} bytes, more than the {max} flyby reads")]
    BlockTooLarge {
        /// The claimed block size.
        block: usize,
        /// The largest read.
        max: usize,
    },
    /// An EXR with other than one layer.
    #[error("{0} layers; a flyby frame has one")]
    Layers(usize),
    /// An EXR with more channels than flyby writes.
    #[error("{0} channels: not a frame flyby writes")]
    Channels(usize),
}
