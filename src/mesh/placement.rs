//! Placing the OBJ file's coordinates in flyby's world: `world = (up(obj) −
//! centre) · scale`, in f64, where `up` is a signed axis permutation turning
//! the file's up axis to +Y.

use super::{Mesh, MeshError, SIZE_LIMITS};
use glam::DVec3;
use std::path::Path;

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

impl Mesh {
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
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Mesh, MeshError> {
        Mesh::from_obj_text(Path::new("t.obj"), text, |_| Err(std::io::ErrorKind::NotFound.into())).map(|m| m.0)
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
