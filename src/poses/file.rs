//! Camera pose files: flyby's own, written by `flyby path`, and other
//! tools', read for `flyby check-roll`.
//!
//! Accepted layouts (one camera per frame, in frame order):
//!
//! - **CSV** with a header row. Columns are found by name (case-insensitive,
//!   any order, others ignored): the position `x, y, z`, and the
//!   world-from-camera rotation as a quaternion `qw, qx, qy, qz` or as a
//!   row-major matrix `r00 … r22`; optional `frame` and `omega1`. Lines
//!   starting with `#` are comments. `flyby path --csv` writes this.
//! - **JSON**: flyby's pose document (`flyby path --json`, an object with a
//!   `poses` array) or a bare array. Each pose is an object with `position:
//!   [x, y, z]` and `orientation: [w, x, y, z]` or `world_from_camera` (3×3,
//!   rows); optional `frame` and `omega1`.
//!
//! Camera axes follow [`Convention`]: flyby's (and glTF's, OpenGL's,
//! Blender's) by default; OpenCV/COLMAP files are converted.

use super::{Conventions, FramePose, PathSummary};
use crate::mesh::Placement;
use crate::path::CameraPose;
use crate::render::camera::Intrinsics;
use crate::roll::PoseSample;
use glam::{DMat3, DQuat, DVec3};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// How a pose file's camera axes are laid out.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum Convention {
    /// +X right, +Y up, looking along −Z (flyby, glTF, OpenGL, Blender).
    #[default]
    Gl,
    /// +X right, +Y down, looking along +Z (OpenCV, COLMAP).
    Cv,
}

/// Why a pose file cannot be read: where, and the cause.
#[derive(Debug, Error)]
#[error(
    "{}{}: {}{cause}",
    file.display(),
    line.map(|l| format!(":{l}")).unwrap_or_default(),
    pose.map(|i| format!("pose {i}: ")).unwrap_or_default()
)]
pub struct PoseFileError {
    /// The file.
    pub file: PathBuf,
    /// The line, where the cause is on one.
    pub line: Option<u64>,
    /// The pose (counted from 0) of a JSON file, where the cause is in one.
    pub pose: Option<usize>,
    /// What is wrong.
    pub cause: PoseFileCause,
}

/// What is wrong with a pose file.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PoseFileCause {
    /// It cannot be read.
    #[error("cannot read the pose file: {0}")]
    Unreadable(std::io::Error),
    /// Neither `.csv` nor `.json`.
    #[error("a pose file is .csv or .json")]
    Extension,
    /// It holds no poses.
    #[error("no poses in the file")]
    Empty,
    /// Not valid CSV.
    #[error("{0}")]
    Csv(String),
    /// Not valid JSON, or a pose object of the wrong shape.
    #[error("{0}")]
    Json(String),
    /// JSON, but neither an array of poses nor a pose document.
    #[error("a JSON pose file is an array of poses or an object with a \"poses\" array")]
    NotPoses,
    /// The CSV header lacks the position.
    #[error("the header has no columns x, y, z (the camera position)")]
    NoPosition,
    /// The CSV header lacks the rotation.
    #[error("the header has neither qw, qx, qy, qz nor r00 … r22 (the world-from-camera rotation)")]
    NoRotation,
    /// A CSV cell that must be a finite number.
    #[error("column {column}: {cell:?} is not a finite number")]
    NotANumber {
        /// The column's name.
        column: String,
        /// The cell as written.
        cell: String,
    },
    /// A frame number that is negative or fractional.
    #[error("column frame: {0} is not a frame number")]
    NotAFrame(f64),
    /// A JSON position with a component that is not finite.
    #[error("position is not finite")]
    PositionNotFinite,
    /// A JSON pose without a rotation.
    #[error("has neither orientation nor world_from_camera")]
    NoOrientation,
    /// A quaternion of length zero or not finite.
    #[error("orientation quaternion {0:?} has no direction (zero or not finite)")]
    ZeroQuaternion([f64; 4]),
    /// A rotation matrix with an entry that is not finite.
    #[error("rotation matrix is not finite")]
    MatrixNotFinite,
    /// A matrix that is not a rotation.
    #[error("rotation matrix is not a rotation (|RᵀR − I| = {off:.2e}, det = {det:.6})")]
    NotARotation {
        /// `|RᵀR − I|` (Frobenius).
        off: f64,
        /// The determinant.
        det: f64,
    },
}

/// A rotation matrix may be off orthonormal by this much (Frobenius norm of
/// `RᵀR − I`): 6–7 significant digits per entry.
const ORTHONORMAL_TOL: f64 = 1e-5;

/// A quaternion this close to unit length is used as it is.
const UNIT_TOL: f64 = 1e-14;

/// Read a pose file (`.csv` or `.json`).
pub fn read(file: &Path, convention: Convention) -> Result<Vec<PoseSample>, PoseFileError> {
    let text = std::fs::read_to_string(file).map_err(|e| Failure::whole(PoseFileCause::Unreadable(e)).of(file))?;
    parse(file, &text, convention)
}

/// Parse pose-file text; `file` names it in errors, and its extension
/// (`.csv` or `.json`) says which layout the text is.
pub fn parse(file: &Path, text: &str, convention: Convention) -> Result<Vec<PoseSample>, PoseFileError> {
    let ext = file.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let poses = match ext.as_deref() {
        Some("csv") => read_csv(text),
        Some("json") => read_json(text),
        _ => Err(Failure::whole(PoseFileCause::Extension)),
    }
    .map_err(|f| f.of(file))?;
    if poses.is_empty() {
        return Err(Failure::whole(PoseFileCause::Empty).of(file));
    }
    let flip = DQuat::from_rotation_x(std::f64::consts::PI);
    Ok(poses
        .into_iter()
        .map(|p| match convention {
            Convention::Gl => p,
            Convention::Cv => PoseSample {
                pose: CameraPose {
                    orientation: p.pose.orientation * flip,
                    ..p.pose
                },
                ..p
            },
        })
        .collect())
}

/// A cause and where it is, before the file is named.
struct Failure {
    line: Option<u64>,
    pose: Option<usize>,
    cause: PoseFileCause,
}

impl Failure {
    fn whole(cause: PoseFileCause) -> Failure {
        Failure {
            line: None,
            pose: None,
            cause,
        }
    }

    fn at_line(line: Option<u64>, cause: PoseFileCause) -> Failure {
        Failure {
            line,
            pose: None,
            cause,
        }
    }

    fn in_pose(i: usize, cause: PoseFileCause) -> Failure {
        Failure {
            line: None,
            pose: Some(i),
            cause,
        }
    }

    fn of(self, file: &Path) -> PoseFileError {
        PoseFileError {
            file: file.to_path_buf(),
            line: self.line,
            pose: self.pose,
            cause: self.cause,
        }
    }
}

fn csv_failure(e: csv::Error) -> Failure {
    Failure::at_line(e.position().map(|p| p.line()), PoseFileCause::Csv(e.to_string()))
}

fn read_csv(text: &str) -> Result<Vec<PoseSample>, Failure> {
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers: Vec<String> = reader
        .headers()
        .map_err(csv_failure)?
        .iter()
        .map(str::to_ascii_lowercase)
        .collect();
    let find = |name: &str| headers.iter().position(|h| h == name);
    let required = |names: &[&str]| names.iter().map(|n| find(n)).collect::<Option<Vec<usize>>>();
    let position = required(&column::POSITION).ok_or(Failure::at_line(Some(1), PoseFileCause::NoPosition))?;
    let quaternion = required(&column::QUATERNION);
    let matrix = required(&column::MATRIX);
    if quaternion.is_none() && matrix.is_none() {
        return Err(Failure::at_line(Some(1), PoseFileCause::NoRotation));
    }
    let (frame, omega1) = (find(column::FRAME), find(column::OMEGA1));
    let mut poses = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(csv_failure)?;
        let line = record.position().map(|p| p.line());
        let number = |c: usize| -> Result<f64, Failure> {
            let cell = record.get(c).unwrap_or("");
            cell.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| {
                Failure::at_line(
                    line,
                    PoseFileCause::NotANumber {
                        column: headers[c].clone(),
                        cell: cell.to_string(),
                    },
                )
            })
        };
        let values = |cols: &[usize]| cols.iter().map(|&c| number(c)).collect::<Result<Vec<f64>, _>>();
        let p = values(&position)?;
        let orientation = match (&quaternion, &matrix) {
            (Some(q), _) => unit_quaternion(&values(q)?),
            (None, Some(m)) => rotation_matrix(&values(m)?),
            (None, None) => unreachable!("checked above"),
        }
        .map_err(|cause| Failure::at_line(line, cause))?;
        let frame_number = match frame {
            Some(c) => {
                let x = number(c)?;
                if x < 0.0 || x.fract() != 0.0 {
                    return Err(Failure::at_line(line, PoseFileCause::NotAFrame(x)));
                }
                x as usize
            }
            None => i,
        };
        poses.push(PoseSample {
            frame: frame_number,
            pose: CameraPose {
                position: DVec3::new(p[0], p[1], p[2]),
                orientation,
            },
            omega1: omega1.map(number).transpose()?,
        });
    }
    Ok(poses)
}

#[derive(serde::Deserialize)]
struct JsonPose {
    frame: Option<usize>,
    position: [f64; 3],
    orientation: Option<[f64; 4]>,
    world_from_camera: Option<[[f64; 3]; 3]>,
    omega1: Option<f64>,
}

fn read_json(text: &str) -> Result<Vec<PoseSample>, Failure> {
    let doc: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| Failure::at_line(Some(e.line() as u64), PoseFileCause::Json(e.to_string())))?;
    let items = match &doc {
        serde_json::Value::Array(items) => items,
        serde_json::Value::Object(o) => match o.get("poses") {
            Some(serde_json::Value::Array(items)) => items,
            _ => return Err(Failure::whole(PoseFileCause::NotPoses)),
        },
        _ => return Err(Failure::whole(PoseFileCause::NotPoses)),
    };
    let poses = items
        .iter()
        .enumerate()
        .map(|(i, item)| {
            serde_json::from_value::<JsonPose>(item.clone())
                .map_err(|e| Failure::in_pose(i, PoseFileCause::Json(e.to_string())))
        })
        .collect::<Result<Vec<_>, _>>()?;
    poses
        .into_iter()
        .enumerate()
        .map(|(i, p)| {
            if p.position.iter().any(|x| !x.is_finite()) {
                return Err(Failure::in_pose(i, PoseFileCause::PositionNotFinite));
            }
            let orientation = match (p.orientation, p.world_from_camera) {
                (Some(q), _) => unit_quaternion(&q),
                (None, Some(m)) => rotation_matrix(&m.concat()),
                (None, None) => Err(PoseFileCause::NoOrientation),
            }
            .map_err(|cause| Failure::in_pose(i, cause))?;
            Ok(PoseSample {
                frame: p.frame.unwrap_or(i),
                pose: CameraPose {
                    position: DVec3::from_array(p.position),
                    orientation,
                },
                omega1: p.omega1,
            })
        })
        .collect()
}

fn unit_quaternion(q: &[f64]) -> Result<DQuat, PoseFileCause> {
    let v = DQuat::from_xyzw(q[1], q[2], q[3], q[0]);
    let n = v.length();
    if !(n.is_finite() && n > 0.0) {
        return Err(PoseFileCause::ZeroQuaternion([q[0], q[1], q[2], q[3]]));
    }
    // Unit quaternions as written (flyby's own) stay bit for bit.
    Ok(if (n - 1.0).abs() <= UNIT_TOL { v } else { v / n })
}

fn rotation_matrix(r: &[f64]) -> Result<DQuat, PoseFileCause> {
    if r.iter().any(|x| !x.is_finite()) {
        return Err(PoseFileCause::MatrixNotFinite);
    }
    let m = DMat3::from_cols_array(&[r[0], r[3], r[6], r[1], r[4], r[7], r[2], r[5], r[8]]);
    let err = m.transpose() * m - DMat3::IDENTITY;
    let off = err.to_cols_array().iter().map(|x| x * x).sum::<f64>().sqrt();
    if off > ORTHONORMAL_TOL || m.determinant() < 0.0 {
        return Err(PoseFileCause::NotARotation {
            off,
            det: m.determinant(),
        });
    }
    Ok(DQuat::from_mat3(&m).normalize())
}

/// The CSV header; one row per frame follows, in this column order. The
/// columns a pose file reader looks for are named in [`column`](mod@column).
pub const CSV_HEADER: &str =
    "frame,t,time_s,x,y,z,qw,qx,qy,qz,r00,r01,r02,r10,r11,r12,r20,r21,r22,distance,omega1,omega1_erf";

/// The names of the CSV columns that carry a pose, as [`CSV_HEADER`] writes
/// them and [`crate::poses::file`] reads them (in any order and case).
pub mod column {
    /// The frame number.
    pub const FRAME: &str = "frame";
    /// The camera position.
    pub const POSITION: [&str; 3] = ["x", "y", "z"];
    /// The world-from-camera rotation as a unit quaternion `w, x, y, z`.
    pub const QUATERNION: [&str; 4] = ["qw", "qx", "qy", "qz"];
    /// The same rotation as a row-major matrix.
    pub const MATRIX: [&str; 9] = ["r00", "r01", "r02", "r10", "r11", "r12", "r20", "r21", "r22"];
    /// The spin about the view axis.
    pub const OMEGA1: &str = "omega1";
}

/// Write poses as CSV (numbers in Rust's shortest round-trip form).
pub fn write_csv(out: &mut impl Write, poses: &[FramePose]) -> std::io::Result<()> {
    writeln!(out, "{CSV_HEADER}")?;
    for p in poses {
        let mut row = vec![p.frame.to_string(), p.t.to_string(), p.time_s.to_string()];
        row.extend(p.position.iter().map(f64::to_string));
        row.extend(p.orientation.iter().map(f64::to_string));
        row.extend(p.world_from_camera.iter().flatten().map(f64::to_string));
        row.extend([p.distance, p.omega1, p.omega1_erf].iter().map(f64::to_string));
        writeln!(out, "{}", row.join(","))?;
    }
    Ok(())
}

/// The JSON pose document: the poses and everything another tool needs to
/// reproduce the camera (image and lens, timing, mesh placement, axes).
#[derive(Serialize)]
pub struct PoseDocument<'a> {
    /// The flyby version that wrote it.
    pub flyby_version: &'static str,
    /// The scene file.
    pub scene: String,
    /// The conventions of its numbers.
    pub conventions: &'static Conventions,
    /// The scene's camera settings.
    pub camera: crate::scene::CameraRecord<'a>,
    /// Resolution, fields of view and pinhole intrinsics.
    pub intrinsics: Intrinsics,
    /// How the OBJ file's coordinates map to the world.
    pub placement: Placement,
    /// Facts about the whole path.
    pub path: PathSummary,
    /// The camera of every frame.
    pub poses: Vec<FramePose>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_carry_the_place_and_the_cause() {
        let csv = "x,y,z,qw,qx,qy,qz\n0,0,1,1,0,0,0\n0,0,zz,1,0,0,0\n";
        let e = parse(Path::new("p.csv"), csv, Convention::Gl).unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(matches!(&e.cause, PoseFileCause::NotANumber { column, cell } if column == "z" && cell == "zz"));
        assert_eq!(e.to_string(), "p.csv:3: column z: \"zz\" is not a finite number");
        let json = r#"[{"position": [0, 0, 1], "orientation": [1, 0, 0, 0]}, {"position": [0, 0, 1]}]"#;
        let e = parse(Path::new("p.json"), json, Convention::Gl).unwrap_err();
        assert_eq!((e.line, e.pose), (None, Some(1)));
        assert!(matches!(e.cause, PoseFileCause::NoOrientation));
        assert_eq!(
            e.to_string(),
            "p.json: pose 1: has neither orientation nor world_from_camera"
        );
    }
}
