//! Triangle meshes from OBJ files (plain or gzip), placed at the origin.

use super::SIZE_LIMITS;
use glam::{DVec3, Vec3A};
use std::cell::RefCell;
use std::io::{BufReader, Cursor, Read};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A triangle mesh ready to render: per-vertex unit normals and a colour
/// palette indexed per triangle.
#[derive(Clone, Debug)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3A>,
    /// Vertex normals, one per position.
    pub normals: Vec<Vec3A>,
    /// Triangles as indices into `positions`.
    pub indices: Vec<[u32; 3]>,
    /// Linear RGB albedos.
    pub palette: Vec<[f32; 3]>,
    /// Per triangle, an index into `palette`.
    pub material: Vec<u32>,
    /// Whether the normals came from the file (else computed, area-weighted).
    pub file_normals: bool,
    /// Per triangle, its index among the file's triangles (faces in file
    /// order, polygons fanned into triangles) where loading dropped some;
    /// empty when it kept them all (then the two indices agree).
    pub source_triangle: Vec<u32>,
}

/// Which of the OBJ file's axes points up: the file is turned so that it
/// becomes world +Y (flyby's up). Blender and most CAD programs write Z up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum UpAxis {
    /// +X up.
    #[serde(rename = "x")]
    X,
    /// −X up.
    #[serde(rename = "-x")]
    NegX,
    /// +Y up: the file's coordinates as they are.
    #[default]
    #[serde(rename = "y")]
    Y,
    /// −Y up.
    #[serde(rename = "-y")]
    NegY,
    /// +Z up (Blender, CAD), its −Y forward becoming +Z.
    #[serde(rename = "z")]
    Z,
    /// −Z up.
    #[serde(rename = "-z")]
    NegZ,
}

impl UpAxis {
    /// The rotation taking the file's up axis to +Y, as a signed axis
    /// permutation (exact in any precision): `z` gives `(x, y, z) → (x, z, −y)`,
    /// Blender's own conversion to glTF's Y up.
    pub fn stand_up(self, p: DVec3) -> DVec3 {
        match self {
            UpAxis::Y => p,
            UpAxis::NegY => DVec3::new(p.x, -p.y, -p.z),
            UpAxis::Z => DVec3::new(p.x, p.z, -p.y),
            UpAxis::NegZ => DVec3::new(p.x, -p.z, p.y),
            UpAxis::X => DVec3::new(-p.y, p.x, p.z),
            UpAxis::NegX => DVec3::new(p.y, -p.x, p.z),
        }
    }

    /// Whether the file is left as it is (Y up).
    pub fn is_y(&self) -> bool {
        *self == UpAxis::Y
    }
}

/// How [`Mesh::place`] moved the OBJ file's coordinates into flyby's world:
/// `world = (up(obj) − centre) · scale`, computed in f64, where `up` turns
/// the file's up axis to +Y ([`UpAxis::stand_up`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Placement {
    /// The OBJ point that lands on the origin (the bounding-box centre of
    /// the used vertices, or zero without recentring).
    pub centre: [f64; 3],
    /// The factor from OBJ units to scene units.
    pub scale: f64,
    /// The file's up axis (omitted when it is Y).
    #[serde(skip_serializing_if = "UpAxis::is_y")]
    pub up: UpAxis,
}

impl Placement {
    /// The placement that leaves the file's coordinates as they are.
    pub const IDENTITY: Placement = Placement {
        centre: [0.0; 3],
        scale: 1.0,
        up: UpAxis::Y,
    };
}

/// Albedo of faces without a material (a light neutral grey).
pub const DEFAULT_ALBEDO: [f32; 3] = [0.8, 0.8, 0.8];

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
        Mesh::from_obj_text(path, &text, |mtl| std::fs::read(base.join(mtl)))
    }

    /// Parse OBJ text; `path` names it in errors, `read_mtl` reads the
    /// `mtllib` files it names. A material library that cannot be read is a
    /// warning (the faces get [`DEFAULT_ALBEDO`]); one that is not valid MTL
    /// is an error naming its line.
    pub fn from_obj_text(
        path: &Path,
        text: &str,
        read_mtl: impl Fn(&Path) -> std::io::Result<Vec<u8>>,
    ) -> Result<(Mesh, Vec<String>), MeshError> {
        let warnings = RefCell::new(Vec::new());
        let mtl_error = RefCell::new(None);
        let base = path.parent().unwrap_or(Path::new("."));
        let load_mtl = |name: &Path| {
            let file = base.join(name);
            let bytes = read_mtl(name).map_err(|e| {
                warnings.borrow_mut().push(format!(
                    "mesh {}: material library {} not read ({e}); using the default colour",
                    path.display(),
                    file.display()
                ));
                tobj::LoadError::OpenFileFailed
            })?;
            let checked = String::from_utf8(bytes)
                .map_err(|_| (1, "not valid UTF-8 text, so not an MTL file".to_string()))
                .and_then(|t| check_mtl(&t).map(|()| t));
            match checked {
                Ok(t) => tobj::load_mtl_buf(&mut BufReader::new(Cursor::new(t))),
                Err((line, what)) => {
                    *mtl_error.borrow_mut() = Some(MeshError::Material {
                        path: path.into(),
                        library: file,
                        line,
                        what,
                    });
                    Err(tobj::LoadError::MaterialParseError)
                }
            }
        };
        if let Some((line, what)) = unresolved_reference(text) {
            return Err(MeshError::Parse {
                path: path.into(),
                what,
                at: Some(line),
            });
        }
        let (models, materials) = tobj::load_obj_buf(
            &mut BufReader::new(Cursor::new(text)),
            &tobj::GPU_LOAD_OPTIONS,
            load_mtl,
        )
        .map_err(|e| MeshError::Parse {
            path: path.into(),
            what: e.to_string(),
            at: first_bad_line(text),
        })?;
        if let Some(e) = mtl_error.into_inner() {
            return Err(e);
        }
        let mut warnings = warnings.into_inner();
        let materials = materials.unwrap_or_default();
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
            source_triangle: Vec::new(),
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
        let triangles = mesh.indices.len();
        let (degenerate, duplicate) = mesh.drop_invisible_triangles();
        if degenerate == triangles {
            return Err(MeshError::NoArea {
                path: path.into(),
                triangles,
            });
        }
        if degenerate + duplicate > 0 {
            warnings.push(format!(
                "mesh {}: dropped the triangles that add nothing to an image: {degenerate} of zero area, {duplicate} repeating another",
                path.display()
            ));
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

    /// Drop the triangles that add nothing to an image: those of zero area
    /// (collinear corners; no ray hits them) and repeats of a triangle with
    /// the same three corners, of which the first is kept. Both would
    /// otherwise make the BVH build quadratic: its agglomerative clustering
    /// merges one pair of equal boxes per pass. Returns the two counts.
    fn drop_invisible_triangles(&mut self) -> (usize, usize) {
        let mut seen = std::collections::HashSet::with_capacity(self.indices.len());
        let (mut degenerate, mut duplicate) = (0, 0);
        let positions = &self.positions;
        let mut keep = self.indices.iter().map(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize].as_dvec3());
            if (b - a).cross(c - a) == DVec3::ZERO {
                degenerate += 1;
                return false;
            }
            let mut corners = t.map(|i| positions[i as usize].to_array().map(f32::to_bits));
            corners.sort_unstable();
            let fresh = seen.insert(corners);
            duplicate += usize::from(!fresh);
            fresh
        });
        let keep: Vec<bool> = keep.by_ref().collect();
        if degenerate + duplicate > 0 {
            let mut k = keep.iter();
            self.indices.retain(|_| *k.next().expect("one flag per triangle"));
            let mut k = keep.iter();
            self.material.retain(|_| *k.next().expect("one flag per triangle"));
            self.source_triangle = (0..keep.len() as u32).filter(|&i| keep[i as usize]).collect();
        }
        (degenerate, duplicate)
    }

    /// The index among the file's triangles of triangle `t` (see
    /// [`Mesh::source_triangle`]).
    pub fn source_index(&self, t: usize) -> u32 {
        self.source_triangle.get(t).copied().unwrap_or(t as u32)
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

    /// Turn the file's `up` axis to +Y, move the bounding-box centre to the
    /// origin (if `recenter`) and scale
    /// the bounding radius to `radius` (if given), and say how.
    /// Computed in f64, so that coordinates near f32's limit neither
    /// overflow nor lose the mesh; the placed bounding radius must lie within
    /// [`SIZE_LIMITS`].
    pub fn place(
        &mut self,
        path: &Path,
        up: UpAxis,
        recenter: bool,
        radius: Option<f64>,
    ) -> Result<Placement, MeshError> {
        if !up.is_y() {
            for p in self.positions.iter_mut().chain(self.normals.iter_mut()) {
                *p = up.stand_up(p.as_dvec3()).as_vec3a();
            }
        }
        let used = || {
            self.indices
                .iter()
                .flatten()
                .map(|&i| self.positions[i as usize].as_dvec3())
        };
        let centre = if recenter {
            let (lo, hi) = used().fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p), hi.max(p))
            });
            0.5 * lo + 0.5 * hi
        } else {
            DVec3::ZERO
        };
        let r = used().map(|p| (p - centre).length()).fold(0.0, f64::max);
        if r == 0.0 {
            return Err(MeshError::NoExtent { path: path.into() });
        }
        let scale = radius.map_or(1.0, |target| target / r);
        let placed = r * scale;
        if !(SIZE_LIMITS.0..=SIZE_LIMITS.1).contains(&placed) {
            return Err(MeshError::OutOfScale {
                path: path.into(),
                radius: placed,
            });
        }
        for p in &mut self.positions {
            *p = ((p.as_dvec3() - centre) * scale).as_vec3a();
        }
        Ok(Placement {
            centre: centre.to_array(),
            scale,
            up,
        })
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

    /// Each triangle's corners, in the mesh's order.
    pub fn triangles(&self) -> impl ExactSizeIterator<Item = [Vec3A; 3]> + '_ {
        self.indices.iter().map(|t| t.map(|i| self.positions[i as usize]))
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
                            Ok(k) => k == 0 || k.unsigned_abs() > vertices.unsigned_abs(),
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
        (f.next() == Some("v") && f.any(|x| x.parse::<f32>().is_ok_and(|v| !v.is_finite())))
            .then(|| (i + 1, line.trim().to_string()))
    })
}

/// The first face corner whose texture coordinate or normal index points at
/// nothing: 0, beyond the file's count, or counted back (negative) past the
/// ones before it. Returns its line and what is wrong. tobj ignores such a
/// reference when the file has none of that kind, and its own bounds check
/// overflows on huge ones; vertex indices are tobj's to check.
fn unresolved_reference(text: &str) -> Option<((usize, String), String)> {
    let (mut texcoords, mut normals) = (0u64, 0u64);
    for line in text.lines() {
        match line.split_whitespace().next() {
            Some("vt") => texcoords += 1,
            Some("vn") => normals += 1,
            _ => {}
        }
    }
    let totals = [("texture coordinate", "vt", texcoords), ("normal", "vn", normals)];
    let mut before = [0u64; 2];
    text.lines().enumerate().find_map(|(i, line)| {
        let mut fields = line.split_whitespace();
        match fields.next() {
            Some("vt") => before[0] += 1,
            Some("vn") => before[1] += 1,
            Some("f") => {}
            _ => return None,
        }
        let what = fields.find_map(|corner| {
            corner
                .split('/')
                .skip(1)
                .take(2)
                .zip(totals.iter().zip(before))
                .find_map(|(index, ((kind, key, total), seen))| {
                    let k: i64 = index.parse().ok()?;
                    let wrong = if *total == 0 {
                        format!("the file has no {key} lines")
                    } else if k == 0 {
                        "OBJ indices count from 1".to_string()
                    } else if k > 0 && k.unsigned_abs() > *total {
                        format!("the file has {total}")
                    } else if k < 0 && k.unsigned_abs() > seen {
                        format!("only {seen} come before it")
                    } else {
                        return None;
                    };
                    Some(format!("face corner {corner} refers to {kind} {k}, but {wrong}"))
                })
        })?;
        Some(((i + 1, line.trim().chars().take(80).collect()), what))
    })
}

/// Check MTL text against the rules tobj parses it by (some of which it
/// enforces by panicking): colours are three numbers, `Kd` finite and ≥ 0
/// (it is the albedo), scalars are numbers, `illum` a whole number, and
/// names are not empty. Returns the first bad line's number and what is wrong.
fn check_mtl(text: &str) -> Result<(), (usize, String)> {
    for (i, line) in text.lines().enumerate() {
        let mut fields = line.split_whitespace();
        let Some(key) = fields.next() else { continue };
        let args: Vec<&str> = fields.collect();
        let wrong = match key {
            "Ka" | "Kd" | "Ks" | "Ke" => {
                let numbers: Vec<f32> = args.iter().filter_map(|a| a.parse().ok()).collect();
                if args.len() != 3 || numbers.len() != 3 {
                    Some(format!("{key} needs three numbers (r g b), found `{}`", args.join(" ")))
                } else if key == "Kd" && numbers.iter().any(|x| !x.is_finite() || *x < 0.0) {
                    Some(format!(
                        "Kd {}: a diffuse colour is three finite numbers ≥ 0 (linear RGB)",
                        args.join(" ")
                    ))
                } else {
                    None
                }
            }
            "Ns" | "Ni" | "d" if args.first().and_then(|a| a.parse::<f32>().ok()).is_none() => {
                Some(format!("{key} needs a number"))
            }
            "illum" if args.first().and_then(|a| a.parse::<u8>().ok()).is_none() => {
                Some("illum needs a whole number (an illumination model)".into())
            }
            "newmtl" | "map_Ka" | "map_Kd" | "map_Ks" | "map_Bump" | "map_bump" | "map_Ns" | "map_ns" | "map_NS"
            | "bump" | "map_d"
                if args.is_empty() =>
            {
                Some(format!("{key} needs a name"))
            }
            _ => None,
        };
        if let Some(what) = wrong {
            return Err((i + 1, what));
        }
    }
    Ok(())
}

/// The bundled Stanford bunny (`scenes/meshes/bunny.obj`), for unit tests.
#[cfg(test)]
pub(crate) fn bundled_bunny() -> Mesh {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/meshes/bunny.obj")).unwrap();
    let (mesh, _) = Mesh::from_obj_text(Path::new("bunny.obj"), &text, |_| {
        Err(std::io::ErrorKind::NotFound.into())
    })
    .unwrap();
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Mesh, MeshError> {
        Mesh::from_obj_text(Path::new("t.obj"), text, |_| Err(std::io::ErrorKind::NotFound.into())).map(|m| m.0)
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
            "mesh t.obj: a vertex has a coordinate that is not a finite number within f32's range (±3.4e38) (line 2: `v 1 nan 0`)"
        );
        assert_eq!(
            parse("# nothing\nv 0 0 0\n").unwrap_err().to_string(),
            "mesh t.obj: it has no triangles"
        );
    }

    #[test]
    fn zero_area_and_repeated_triangles_are_dropped_and_counted() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 2 3 1\nf 3 2 1\nf 1 2 4\nf 1 2 3\n";
        let (m, warnings) =
            Mesh::from_obj_text(Path::new("t.obj"), text, |_| Err(std::io::ErrorKind::NotFound.into())).unwrap();
        // Corners in any order are the same triangle; the first is kept.
        assert_eq!(m.indices.len(), 1);
        assert_eq!(
            warnings,
            ["mesh t.obj: dropped the triangles that add nothing to an image: 1 of zero area, 3 repeating another"]
        );
    }

    #[test]
    fn texture_and_normal_references_must_resolve() {
        let base = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n";
        for (face, what) in [
            (
                "f 1/1/1 2/2/1 3/1/1",
                "face corner 2/2/1 refers to texture coordinate 2, but the file has 1",
            ),
            (
                "f 1//1 2//-2 3//1",
                "face corner 2//-2 refers to normal -2, but only 1 come before it",
            ),
            (
                "f 1/0 2/1 3/1",
                "face corner 1/0 refers to texture coordinate 0, but OBJ indices count from 1",
            ),
            (
                "f 1//7000000000000000000 2//1 3//1",
                "face corner 1//7000000000000000000 refers to normal 7000000000000000000, but the file has 1",
            ),
        ] {
            assert_eq!(
                parse(&format!("{base}{face}\n")).unwrap_err().to_string(),
                format!("mesh t.obj: not a valid OBJ file: {what} (line 6: `{face}`)")
            );
        }
        assert!(parse(&format!("{base}f 1/-1/-1 2/1/1 3/1/1\n")).is_ok());
    }

    #[test]
    fn materials_are_checked_line_by_line() {
        let obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n";
        let load = |mtl: &'static str| {
            Mesh::from_obj_text(Path::new("t.obj"), obj, move |_| Ok(mtl.as_bytes().to_vec())).map(|m| m.0)
        };
        assert_eq!(load("newmtl a\nKd 0.25 0.5 1\n").unwrap().palette[0], [0.25, 0.5, 1.0]);
        for (mtl, message) in [
            (
                "newmtl a\nKd 0.5 0.5\n",
                "line 2: Kd needs three numbers (r g b), found `0.5 0.5`",
            ),
            (
                "newmtl a\nKs 1 1 1 1\n",
                "line 2: Ks needs three numbers (r g b), found `1 1 1 1`",
            ),
            ("newmtl a\nNs x\n", "line 2: Ns needs a number"),
            (
                "newmtl a\nillum 2.5\n",
                "line 2: illum needs a whole number (an illumination model)",
            ),
            ("\n\nmap_Kd\n", "line 3: map_Kd needs a name"),
        ] {
            assert_eq!(
                load(mtl).unwrap_err().to_string(),
                format!("mesh t.obj: material library m.mtl, {message}")
            );
        }
    }

    #[test]
    fn placement_works_in_f64_and_keeps_to_the_size_limits() {
        let mut m = parse("v -1e20 0 0\nv 1e20 0 0\nv 0 1e20 0\nf 1 2 3\n").unwrap();
        let e = m.clone().place(Path::new("t.obj"), UpAxis::Y, true, None).unwrap_err();
        assert_eq!(
            e.to_string(),
            "mesh t.obj: its bounding radius is 1.118e20, outside the 1e-9 to 1e9 that f32 ray tracing handles"
        );
        m.place(Path::new("t.obj"), UpAxis::Y, true, Some(2.0)).unwrap();
        assert!((m.bounding_radius() - 2.0).abs() < 1e-6);
    }

    #[test]
    fn placement_recentres_and_scales() {
        let mut m = parse("v 2 2 2\nv 4 2 2\nv 2 4 2\nf 1 2 3\n").unwrap();
        let placement = m.place(Path::new("t.obj"), UpAxis::Y, true, Some(1.0)).unwrap();
        assert_eq!(placement.centre, [3.0, 3.0, 2.0]);
        assert_eq!(placement.scale, 1.0 / 2f64.sqrt());
        // The placement maps the file's points to the mesh's.
        let world = (DVec3::new(4.0, 2.0, 2.0) - DVec3::from(placement.centre)) * placement.scale;
        assert!((world.as_vec3a() - m.positions[1]).length() < 1e-7);
        let (lo, hi) = m.bounds();
        assert!((lo + hi).length() < 1e-6);
        assert!((m.bounding_radius() - 1.0).abs() < 1e-6);
    }
}
