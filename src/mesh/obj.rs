//! Reading OBJ (plain or gzip) and MTL text with tobj, and the checks tobj
//! does not make: each fault is reported with its line.

use super::{DEFAULT_ALBEDO, Mesh, MeshError};
use glam::Vec3A;
use std::cell::RefCell;
use std::io::{BufReader, Cursor, Read};
use std::path::Path;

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

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Mesh, MeshError> {
        Mesh::from_obj_text(Path::new("t.obj"), text, |_| Err(std::io::ErrorKind::NotFound.into())).map(|m| m.0)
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
}
