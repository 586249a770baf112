//! Reading camera pose files, flyby's own and other tools'.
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

use crate::poses::column;
use crate::roll::PoseSample;
use glam::{DMat3, DQuat, DVec3};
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

/// Why a pose file cannot be read.
#[derive(Debug, Error)]
#[error("{}{}: {message}", file.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct PoseFileError {
    pub file: PathBuf,
    pub line: Option<u64>,
    pub message: String,
}

/// A rotation matrix may be off orthonormal by this much (Frobenius norm of
/// `RᵀR − I`): 6–7 significant digits per entry.
const ORTHONORMAL_TOL: f64 = 1e-5;

/// A quaternion this close to unit length is used as it is.
const UNIT_TOL: f64 = 1e-14;

/// Read a pose file (`.csv` or `.json`).
pub fn read(file: &Path, convention: Convention) -> Result<Vec<PoseSample>, PoseFileError> {
    let fail = |line: Option<u64>, message: String| PoseFileError {
        file: file.to_path_buf(),
        line,
        message,
    };
    let text = std::fs::read_to_string(file).map_err(|e| fail(None, format!("cannot read the pose file: {e}")))?;
    parse(file, &text, convention)
}

/// Parse pose-file text; `file` names it in errors, and its extension
/// (`.csv` or `.json`) says which layout the text is.
pub fn parse(file: &Path, text: &str, convention: Convention) -> Result<Vec<PoseSample>, PoseFileError> {
    let fail = |line: Option<u64>, message: String| PoseFileError {
        file: file.to_path_buf(),
        line,
        message,
    };
    let ext = file.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let poses = match ext.as_deref() {
        Some("csv") => read_csv(text).map_err(|(l, m)| fail(l, m))?,
        Some("json") => read_json(text).map_err(|(l, m)| fail(l, m))?,
        _ => return Err(fail(None, "a pose file is .csv or .json".into())),
    };
    if poses.is_empty() {
        return Err(fail(None, "no poses in the file".into()));
    }
    let flip = DQuat::from_rotation_x(std::f64::consts::PI);
    Ok(poses
        .into_iter()
        .map(|p| match convention {
            Convention::Gl => p,
            Convention::Cv => PoseSample {
                orientation: p.orientation * flip,
                ..p
            },
        })
        .collect())
}

type Failure = (Option<u64>, String);

fn read_csv(text: &str) -> Result<Vec<PoseSample>, Failure> {
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers: Vec<String> = reader
        .headers()
        .map_err(|e| (e.position().map(|p| p.line()), e.to_string()))?
        .iter()
        .map(str::to_ascii_lowercase)
        .collect();
    let find = |name: &str| headers.iter().position(|h| h == name);
    let required = |names: &[&str]| names.iter().map(|n| find(n)).collect::<Option<Vec<usize>>>();
    let position = required(&column::POSITION).ok_or((
        Some(1),
        "the header has no columns x, y, z (the camera position)".to_string(),
    ))?;
    let quaternion = required(&column::QUATERNION);
    let matrix = required(&column::MATRIX);
    if quaternion.is_none() && matrix.is_none() {
        return Err((
            Some(1),
            "the header has neither qw, qx, qy, qz nor r00 … r22 (the world-from-camera rotation)".into(),
        ));
    }
    let (frame, omega1) = (find(column::FRAME), find(column::OMEGA1));
    let mut poses = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|e| (e.position().map(|p| p.line()), e.to_string()))?;
        let line = record.position().map(|p| p.line());
        let number = |c: usize| -> Result<f64, Failure> {
            let cell = record.get(c).unwrap_or("");
            cell.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or((line, format!("column {}: {cell:?} is not a finite number", headers[c])))
        };
        let values = |cols: &[usize]| cols.iter().map(|&c| number(c)).collect::<Result<Vec<f64>, _>>();
        let p = values(&position)?;
        let orientation = match (&quaternion, &matrix) {
            (Some(q), _) => unit_quaternion(&values(q)?).map_err(|m| (line, m))?,
            (None, Some(m)) => rotation_matrix(&values(m)?).map_err(|m| (line, m))?,
            (None, None) => unreachable!("checked above"),
        };
        let frame_number = match frame {
            Some(c) => {
                let x = number(c)?;
                if x < 0.0 || x.fract() != 0.0 {
                    return Err((line, format!("column frame: {x} is not a frame number")));
                }
                x as usize
            }
            None => i,
        };
        poses.push(PoseSample {
            frame: frame_number,
            position: DVec3::new(p[0], p[1], p[2]),
            orientation,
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
    let doc: serde_json::Value = serde_json::from_str(text).map_err(|e| (Some(e.line() as u64), e.to_string()))?;
    let items = match &doc {
        serde_json::Value::Array(items) => items,
        serde_json::Value::Object(o) => match o.get("poses") {
            Some(serde_json::Value::Array(items)) => items,
            _ => {
                return Err((
                    None,
                    "a JSON pose file is an array of poses or an object with a \"poses\" array".into(),
                ));
            }
        },
        _ => {
            return Err((
                None,
                "a JSON pose file is an array of poses or an object with a \"poses\" array".into(),
            ));
        }
    };
    let poses = items
        .iter()
        .enumerate()
        .map(|(i, item)| serde_json::from_value::<JsonPose>(item.clone()).map_err(|e| (None, format!("pose {i}: {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    poses
        .into_iter()
        .enumerate()
        .map(|(i, p)| {
            let at = |m: String| (None, format!("pose {i}: {m}"));
            if p.position.iter().any(|x| !x.is_finite()) {
                return Err(at("position is not finite".into()));
            }
            let orientation = match (p.orientation, p.world_from_camera) {
                (Some(q), _) => unit_quaternion(&q).map_err(at)?,
                (None, Some(m)) => rotation_matrix(&m.concat()).map_err(at)?,
                (None, None) => return Err(at("has neither orientation nor world_from_camera".into())),
            };
            Ok(PoseSample {
                frame: p.frame.unwrap_or(i),
                position: DVec3::from_array(p.position),
                orientation,
                omega1: p.omega1,
            })
        })
        .collect()
}

fn unit_quaternion(q: &[f64]) -> Result<DQuat, String> {
    let v = DQuat::from_xyzw(q[1], q[2], q[3], q[0]);
    let n = v.length();
    if !(n.is_finite() && n > 0.0) {
        return Err(format!(
            "orientation quaternion {q:?} has no direction (zero or not finite)"
        ));
    }
    // Unit quaternions as written (flyby's own) stay bit for bit.
    Ok(if (n - 1.0).abs() <= UNIT_TOL { v } else { v / n })
}

fn rotation_matrix(r: &[f64]) -> Result<DQuat, String> {
    if r.iter().any(|x| !x.is_finite()) {
        return Err("rotation matrix is not finite".into());
    }
    let m = DMat3::from_cols_array(&[r[0], r[3], r[6], r[1], r[4], r[7], r[2], r[5], r[8]]);
    let err = m.transpose() * m - DMat3::IDENTITY;
    let off = err.to_cols_array().iter().map(|x| x * x).sum::<f64>().sqrt();
    if off > ORTHONORMAL_TOL || m.determinant() < 0.0 {
        return Err(format!(
            "rotation matrix is not a rotation (|RᵀR − I| = {off:.2e}, det = {:.6})",
            m.determinant()
        ));
    }
    Ok(DQuat::from_mat3(&m).normalize())
}
