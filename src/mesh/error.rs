//! Why a mesh cannot be used: one variant per fault, each naming the file
//! (and the line, where there is one).

use super::SIZE_LIMITS;
use std::path::PathBuf;
use thiserror::Error;

/// Why a mesh cannot be used.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum MeshError {
    // The io errors are part of the message, not a `source`, so that a
    // printed error chain does not repeat them.
    /// The file cannot be read.
    #[error("cannot read mesh {}: {cause}", path.display())]
    Io {
        /// The mesh file.
        path: PathBuf,
        /// Why.
        cause: std::io::Error,
    },
    /// A `.gz` file that does not inflate.
    #[error("mesh {}: not a valid gzip file: {cause}", path.display())]
    Gzip {
        /// The mesh file.
        path: PathBuf,
        /// Why.
        cause: std::io::Error,
    },
    /// Not UTF-8 text.
    #[error("mesh {}: not valid UTF-8 text, so not an OBJ file", path.display())]
    NotText {
        /// The mesh file.
        path: PathBuf,
    },
    /// Text that tobj does not read as OBJ.
    #[error("mesh {}: not a valid OBJ file: {what}{}", path.display(), at.as_ref().map(|(n, l)| format!(" (line {n}: `{l}`)")).unwrap_or_default())]
    Parse {
        /// The mesh file.
        path: PathBuf,
        /// What is wrong.
        what: String,
        /// The line number and text, where known.
        at: Option<(usize, String)>,
    },
    /// No faces.
    #[error("mesh {}: it has no triangles", path.display())]
    Empty {
        /// The mesh file.
        path: PathBuf,
    },
    /// A vertex coordinate beyond f32 or not a number.
    #[error("mesh {}: a vertex has a coordinate that is not a finite number within f32's range (±3.4e38){}", path.display(), at.as_ref().map(|(n, l)| format!(" (line {n}: `{l}`)")).unwrap_or_default())]
    NonFinite {
        /// The mesh file.
        path: PathBuf,
        /// The line number and text, where known.
        at: Option<(usize, String)>,
    },
    /// Every vertex at one point.
    #[error("mesh {}: all vertices are at one point, so the mesh has no size", path.display())]
    NoExtent {
        /// The mesh file.
        path: PathBuf,
    },
    /// A size outside [`SIZE_LIMITS`].
    #[error("mesh {}: its bounding radius is {radius:.3e}, outside the {:e} to {:e} that f32 ray tracing handles", path.display(), SIZE_LIMITS.0, SIZE_LIMITS.1)]
    OutOfScale {
        /// The mesh file.
        path: PathBuf,
        /// Its bounding radius.
        radius: f64,
    },
    /// A material library line flyby cannot use.
    #[error("mesh {}: material library {}, line {line}: {what}", path.display(), library.display())]
    Material {
        /// The mesh file.
        path: PathBuf,
        /// The `.mtl` file.
        library: PathBuf,
        /// Its line.
        line: usize,
        /// What is wrong.
        what: String,
    },
    /// Only degenerate triangles.
    #[error("mesh {}: every triangle has zero area ({triangles} of them)", path.display())]
    NoArea {
        /// The mesh file.
        path: PathBuf,
        /// How many triangles it has.
        triangles: usize,
    },
}
