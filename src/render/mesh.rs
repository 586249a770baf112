//! Triangle meshes from OBJ files (plain or gzip), placed at the origin.

use glam::Vec3A;
use std::io::{BufReader, Cursor, Read};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A triangle mesh ready to render: per-vertex unit normals and a colour
/// palette indexed per triangle.
#[derive(Clone, Debug)]
pub struct Mesh {
    pub positions: Vec<Vec3A>,
    pub normals: Vec<Vec3A>,
    pub indices: Vec<[u32; 3]>,
    /// Linear RGB albedos.
    pub palette: Vec<[f32; 3]>,
    /// Per triangle, an index into `palette`.
    pub material: Vec<u32>,
    /// Whether the normals came from the file (else computed, area-weighted).
    pub file_normals: bool,
}

/// Albedo of faces without a material (a light neutral grey).
pub const DEFAULT_ALBEDO: [f32; 3] = [0.8, 0.8, 0.8];

#[derive(Debug, Error)]
#[non_exhaustive]
pub enum MeshError {
    // The io errors are part of the message, not a `source`, so that a
    // printed error chain does not repeat them.
    #[error("cannot read mesh {}: {cause}", path.display())]
    Io { path: PathBuf, cause: std::io::Error },
    #[error("mesh {}: not a valid gzip file: {cause}", path.display())]
    Gzip { path: PathBuf, cause: std::io::Error },
    #[error("mesh {}: not valid UTF-8 text, so not an OBJ file", path.display())]
    NotText { path: PathBuf },
    #[error("mesh {}: not a valid OBJ file: {what}{}", path.display(), at.as_ref().map(|(n, l)| format!(" (line {n}: `{l}`)")).unwrap_or_default())]
    Parse {
        path: PathBuf,
        what: String,
        at: Option<(usize, String)>,
    },
    #[error("mesh {}: it has no triangles", path.display())]
    Empty { path: PathBuf },
    #[error("mesh {}: a vertex has a coordinate that is not a finite number{}", path.display(), at.as_ref().map(|(n, l)| format!(" (line {n}: `{l}`)")).unwrap_or_default())]
    NonFinite { path: PathBuf, at: Option<(usize, String)> },
    #[error("mesh {}: all vertices are at one point, so the mesh has no size", path.display())]
    NoExtent { path: PathBuf },
}

impl Mesh {
    /// Load an OBJ file (`.gz` is decompressed) with its MTL diffuse colours.
    /// Returns the mesh and warnings (such as a missing MTL file).
    pub fn load(path: &Path) -> Result<(Mesh, Vec<String>), MeshError> {
        let bytes = std::fs::read(path).map_err(|cause| MeshError::Io {
            path: path.into(),
            cause,
        })?;
        let bytes = if path.extension().is_some_and(|e| e == "gz") {
            let mut out = Vec::new();
            flate2::read::GzDecoder::new(&bytes[..])
                .read_to_end(&mut out)
                .map_err(|cause| MeshError::Gzip {
                    path: path.into(),
                    cause,
                })?;
            out
        } else {
            bytes
        };
        let text = String::from_utf8(bytes).map_err(|_| MeshError::NotText { path: path.into() })?;
        let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        Mesh::from_obj_text(path, &text, |mtl| tobj::load_mtl(base.join(mtl)))
    }

    /// Parse OBJ text; `path` names it in errors, `load_mtl` resolves `mtllib`.
    pub fn from_obj_text(
        path: &Path,
        text: &str,
        load_mtl: impl Fn(&Path) -> tobj::MTLLoadResult,
    ) -> Result<(Mesh, Vec<String>), MeshError> {
        let mut warnings = Vec::new();
        let (models, materials) =
            tobj::load_obj_buf(&mut BufReader::new(Cursor::new(text)), &tobj::GPU_LOAD_OPTIONS, |p| {
                load_mtl(p)
            })
            .map_err(|e| MeshError::Parse {
                path: path.into(),
                what: e.to_string(),
                at: first_bad_line(text),
            })?;
        let materials = materials.unwrap_or_else(|e| {
            warnings.push(format!(
                "mesh {}: materials not loaded ({e}); using the default colour",
                path.display()
            ));
            Vec::new()
        });
        let mut palette: Vec<[f32; 3]> = materials.iter().map(|m| m.diffuse.unwrap_or(DEFAULT_ALBEDO)).collect();
        let default_slot = palette.len() as u32;
        palette.push(DEFAULT_ALBEDO);

        let mut mesh = Mesh {
            positions: Vec::new(),
            normals: Vec::new(),
            indices: Vec::new(),
            palette,
            material: Vec::new(),
            file_normals: true,
        };
        for m in &models {
            let base = mesh.positions.len() as u32;
            let p = &m.mesh.positions;
            mesh.positions
                .extend(p.chunks_exact(3).map(|c| Vec3A::new(c[0], c[1], c[2])));
            let has_normals = m.mesh.normals.len() == p.len();
            mesh.file_normals &= has_normals;
            if has_normals {
                mesh.normals
                    .extend(m.mesh.normals.chunks_exact(3).map(|c| Vec3A::new(c[0], c[1], c[2])));
            } else {
                mesh.normals.resize(mesh.positions.len(), Vec3A::ZERO);
            }
            let slot = m
                .mesh
                .material_id
                .filter(|&i| i < materials.len())
                .map_or(default_slot, |i| i as u32);
            for f in m.mesh.indices.chunks_exact(3) {
                mesh.indices.push([base + f[0], base + f[1], base + f[2]]);
                mesh.material.push(slot);
            }
        }
        if mesh.indices.is_empty() {
            return Err(MeshError::Empty { path: path.into() });
        }
        if mesh.positions.iter().any(|v| !v.is_finite()) {
            return Err(MeshError::NonFinite {
                path: path.into(),
                at: first_non_finite_vertex(text),
            });
        }
        if !mesh.file_normals || mesh.normals.iter().any(|n| !n.is_finite() || n.length_squared() == 0.0) {
            mesh.compute_normals();
        } else {
            for n in &mut mesh.normals {
                *n = n.normalize();
            }
        }
        Ok((mesh, warnings))
    }

    /// Area-weighted vertex normals (a face's cross product is twice its area).
    fn compute_normals(&mut self) {
        self.file_normals = false;
        let mut acc = vec![Vec3A::ZERO; self.positions.len()];
        for t in &self.indices {
            let [a, b, c] = t.map(|i| self.positions[i as usize]);
            let n = (b - a).cross(c - a);
            for &i in t {
                acc[i as usize] += n;
            }
        }
        self.normals = acc.into_iter().map(|n| n.normalize_or_zero()).collect();
    }

    /// Move the bounding-box centre to the origin (if `recenter`) and scale
    /// the bounding radius to `radius` (if given).
    pub fn place(&mut self, path: &Path, recenter: bool, radius: Option<f64>) -> Result<(), MeshError> {
        if recenter {
            let (lo, hi) = self.bounds();
            let centre = 0.5 * (lo + hi);
            for p in &mut self.positions {
                *p -= centre;
            }
        }
        let r = self.bounding_radius();
        if r == 0.0 || !r.is_finite() {
            return Err(MeshError::NoExtent { path: path.into() });
        }
        if let Some(target) = radius {
            let s = (target / f64::from(r)) as f32;
            for p in &mut self.positions {
                *p *= s;
            }
        }
        Ok(())
    }

    /// Axis-aligned bounds of the vertices used by triangles.
    pub fn bounds(&self) -> (Vec3A, Vec3A) {
        self.indices.iter().flatten().fold(
            (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY)),
            |(lo, hi), &i| {
                let p = self.positions[i as usize];
                (lo.min(p), hi.max(p))
            },
        )
    }

    /// The largest distance of a used vertex from the origin.
    pub fn bounding_radius(&self) -> f32 {
        self.indices
            .iter()
            .flatten()
            .map(|&i| self.positions[i as usize].length())
            .fold(0.0, f32::max)
    }

    pub fn triangles(&self) -> Vec<[Vec3A; 3]> {
        self.indices
            .iter()
            .map(|t| t.map(|i| self.positions[i as usize]))
            .collect()
    }

    /// Shade with each face's geometric normal ("flat" normals): a zero
    /// vertex normal means "none" to the shader.
    pub fn use_flat_normals(&mut self) {
        self.normals.iter_mut().for_each(|n| *n = Vec3A::ZERO);
    }

    /// Set every triangle's albedo.
    pub fn set_color(&mut self, albedo: [f32; 3]) {
        self.palette = vec![albedo];
        self.material.iter_mut().for_each(|m| *m = 0);
    }
}

/// The first line an OBJ parser would reject, with its 1-based number: tobj's
/// errors carry no position, so this points the user at the culprit.
fn first_bad_line(text: &str) -> Option<(usize, String)> {
    let floats =
        |fields: &[&str], n: usize| fields.len() >= n && fields.iter().take(n).all(|f| f.parse::<f32>().is_ok());
    let mut vertices = 0i64;
    for (i, line) in text.lines().enumerate() {
        let fields: Vec<&str> = line.split_whitespace().collect();
        let bad = match fields.first().copied() {
            Some("v") => {
                vertices += 1;
                !floats(&fields[1..], 3)
            }
            Some("vn") => !floats(&fields[1..], 3),
            Some("vt") => !floats(&fields[1..], 1),
            Some("f") => {
                fields.len() < 4
                    || fields[1..]
                        .iter()
                        .any(|f| match f.split('/').next().unwrap_or("").parse::<i64>() {
                            Ok(k) => k == 0 || k > vertices || -k > vertices,
                            Err(_) => true,
                        })
            }
            _ => false,
        };
        if bad {
            return Some((i + 1, line.trim().chars().take(80).collect()));
        }
    }
    None
}

fn first_non_finite_vertex(text: &str) -> Option<(usize, String)> {
    text.lines().enumerate().find_map(|(i, line)| {
        let mut f = line.split_whitespace();
        (f.next() == Some("v") && f.take(3).any(|x| x.parse::<f32>().is_ok_and(|v| !v.is_finite())))
            .then(|| (i + 1, line.trim().to_string()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Mesh, MeshError> {
        Mesh::from_obj_text(Path::new("t.obj"), text, |_| Err(tobj::LoadError::OpenFileFailed)).map(|m| m.0)
    }

    #[test]
    fn quad_is_triangulated_with_computed_normals() {
        let m = parse("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
        assert_eq!(m.indices.len(), 2);
        assert!(!m.file_normals);
        assert!(m.normals.iter().all(|n| (*n - Vec3A::Z).length() < 1e-6));
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse("v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n").unwrap_err().to_string();
        assert_eq!(
            e,
            "mesh t.obj: not a valid OBJ file: position parse error (line 2: `v 1 x 0`)"
        );
        let e = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n").unwrap_err().to_string();
        assert_eq!(
            e,
            "mesh t.obj: not a valid OBJ file: face vertex index out of bounds (line 4: `f 1 2 7`)"
        );
        let e = parse("v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n").unwrap_err().to_string();
        assert_eq!(
            e,
            "mesh t.obj: a vertex has a coordinate that is not a finite number (line 2: `v 1 nan 0`)"
        );
        assert_eq!(
            parse("# nothing\nv 0 0 0\n").unwrap_err().to_string(),
            "mesh t.obj: it has no triangles"
        );
    }

    #[test]
    fn placement_recentres_and_scales() {
        let mut m = parse("v 2 2 2\nv 4 2 2\nv 2 4 2\nf 1 2 3\n").unwrap();
        m.place(Path::new("t.obj"), true, Some(1.0)).unwrap();
        let (lo, hi) = m.bounds();
        assert!((lo + hi).length() < 1e-6);
        assert!((m.bounding_radius() - 1.0).abs() < 1e-6);
    }
}
