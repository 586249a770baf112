//! The mesh flyby renders: triangles with per-vertex unit normals and a
//! colour palette indexed per triangle, read from OBJ/MTL (`obj`), checked
//! ([`MeshError`]) and placed at the origin (`placement`). Everything
//! downstream (the renderer, the scene, the exports) takes a [`Mesh`].

mod error;
mod obj;
mod placement;

pub use error::MeshError;
pub use placement::{Placement, UpAxis};

use glam::{DVec3, Vec3A};

/// The sizes, in scene units, that f32 ray tracing handles: the object's
/// bounding radius and the camera's coordinates lie within this range. The
/// intersection tests multiply up to three lengths, and 1e9³ = 1e27 stays
/// far below f32's largest value (3.4e38), 1e-9³ far above its smallest
/// normal one (1.2e-38). The tracer's tolerances are relative, so within the
/// range the scale itself changes nothing.
pub const SIZE_LIMITS: (f64, f64) = (1e-9, 1e9);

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

/// Albedo of faces without a material (a light neutral grey).
pub const DEFAULT_ALBEDO: [f32; 3] = [0.8, 0.8, 0.8];

impl Mesh {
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

/// The bundled Stanford bunny (`scenes/meshes/bunny.obj`), for unit tests.
#[cfg(test)]
pub(crate) fn bundled_bunny() -> Mesh {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/meshes/bunny.obj")).unwrap();
    let (mesh, _) = Mesh::from_obj_text(std::path::Path::new("bunny.obj"), &text, |_| {
        Err(std::io::ErrorKind::NotFound.into())
    })
    .unwrap();
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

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
}
