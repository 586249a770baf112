//! OpenUSD export as text (`.usda`): the layer Pixar's `usd-core` opens.
//!
//! The stage states `upAxis = "Y"`, `metersPerUnit = 1` (a scene unit is
//! taken as a metre), `timeCodesPerSecond = framesPerSecond = fps` and time
//! codes `0 … frames − 1`, one per frame. Under `/World`:
//! - `Mesh` with the placed points, `vertex` normals and the albedos as
//!   `primvars:displayColor` (`constant` for one, `uniform` per face else);
//! - `Camera` with one `xformOp:transform` sample per frame: USD matrices
//!   act on row vectors, so the sample is the transpose of the
//!   world-from-camera matrix, with the position as its last row. The lens
//!   keeps USD's convention of apertures and focal length in tenths of a
//!   scene unit: `focalLength` [`FOCAL_LENGTH`] and `verticalAperture =
//!   2 · focalLength · tan(fov_y / 2)`, `horizontalAperture` by the aspect;
//! - a `DistantLight` per light (emitting along its `−Z`), `inputs:intensity`
//!   holding flyby's irradiance and `inputs:angle` the disc's diameter.
//!
//! Numbers are written in Rust's shortest round-trip form, so each f64
//! matrix entry reads back exactly.

use super::{Shot, light_rotation, split_irradiance};
use std::fmt::Write;

/// The focal length of the exported camera, in USD's tenths of a scene
/// unit: a 50 mm lens, as Blender's and USD's default cameras have.
pub const FOCAL_LENGTH: f64 = 50.0;

/// The shot as a `.usda` layer.
pub fn to_usda(shot: &Shot) -> String {
    let mut s = String::new();
    let last = shot.poses.last().map_or(0, |p| p.frame);
    let first = shot.poses.first().map_or(0, |p| p.frame);
    let _ = writeln!(s, "#usda 1.0");
    let _ = writeln!(s, "(");
    let _ = writeln!(
        s,
        "    doc = \"flyby {}: {}\"",
        env!("CARGO_PKG_VERSION"),
        escape(shot.name)
    );
    let _ = writeln!(s, "    defaultPrim = \"World\"");
    let _ = writeln!(s, "    upAxis = \"Y\"");
    let _ = writeln!(s, "    metersPerUnit = 1");
    let _ = writeln!(s, "    timeCodesPerSecond = {}", shot.fps);
    let _ = writeln!(s, "    framesPerSecond = {}", shot.fps);
    let _ = writeln!(s, "    startTimeCode = {first}");
    let _ = writeln!(s, "    endTimeCode = {last}");
    let _ = writeln!(s, ")");
    let _ = writeln!(s);
    let _ = writeln!(s, "def Xform \"World\"");
    let _ = writeln!(s, "{{");
    write_mesh(&mut s, shot);
    write_camera(&mut s, shot);
    for (k, l) in shot.lights.iter().enumerate() {
        let q = light_rotation(l.direction);
        let (peak, color) = split_irradiance(l.irradiance);
        let _ = writeln!(s);
        let _ = writeln!(s, "    def DistantLight \"light_{k}\"");
        let _ = writeln!(s, "    {{");
        let _ = writeln!(s, "        float inputs:intensity = {peak}");
        let _ = writeln!(
            s,
            "        color3f inputs:color = ({}, {}, {})",
            color[0], color[1], color[2]
        );
        let _ = writeln!(
            s,
            "        float inputs:angle = {}",
            (2.0 * l.angular_radius).to_degrees()
        );
        let _ = writeln!(s, "        quatd xformOp:orient = ({}, {}, {}, {})", q.w, q.x, q.y, q.z);
        let _ = writeln!(s, "        uniform token[] xformOpOrder = [\"xformOp:orient\"]");
        let _ = writeln!(s, "    }}");
    }
    let _ = writeln!(s, "}}");
    s
}

fn write_mesh(s: &mut String, shot: &Shot) {
    let mesh = &shot.mesh;
    let (lo, hi) = mesh.bounds();
    let name = prim_name(shot.name);
    let triangles: usize = mesh.groups.iter().map(|(_, t)| t.len()).sum();
    let _ = writeln!(s, "    def Mesh \"{name}\"");
    let _ = writeln!(s, "    {{");
    let _ = writeln!(s, "        uniform bool doubleSided = 1");
    let _ = writeln!(s, "        uniform token orientation = \"rightHanded\"");
    let _ = writeln!(s, "        uniform token subdivisionScheme = \"none\"");
    let _ = writeln!(s, "        float3[] extent = [{}, {}]", tuple(&lo), tuple(&hi));
    let _ = write!(s, "        int[] faceVertexCounts = [");
    list(s, (0..triangles).map(|_| "3".to_string()));
    let _ = write!(s, "        int[] faceVertexIndices = [");
    list(
        s,
        mesh.groups
            .iter()
            .flat_map(|(_, t)| t.iter().flatten())
            .map(u32::to_string),
    );
    let _ = write!(s, "        point3f[] points = [");
    list(s, mesh.positions.iter().map(tuple));
    if let Some(normals) = &mesh.normals {
        let _ = write!(s, "        normal3f[] normals = [");
        list(s, normals.iter().map(tuple));
        s.truncate(s.len() - 1);
        let _ = writeln!(s, " (\n            interpolation = \"vertex\"\n        )");
    }
    let _ = write!(s, "        color3f[] primvars:displayColor = [");
    if let [(albedo, _)] = mesh.groups.as_slice() {
        list(s, std::iter::once(tuple(albedo)));
        s.truncate(s.len() - 1);
        let _ = writeln!(s, " (\n            interpolation = \"constant\"\n        )");
    } else {
        list(
            s,
            mesh.groups
                .iter()
                .flat_map(|(albedo, t)| std::iter::repeat_n(tuple(albedo), t.len())),
        );
        s.truncate(s.len() - 1);
        let _ = writeln!(s, " (\n            interpolation = \"uniform\"\n        )");
    }
    let _ = writeln!(s, "    }}");
}

fn write_camera(s: &mut String, shot: &Shot) {
    let k = &shot.intrinsics;
    let vertical = 2.0 * FOCAL_LENGTH * (0.5 * k.fov_y_deg.to_radians()).tan();
    let horizontal = vertical * f64::from(k.width) / f64::from(k.height);
    let (near, far) = shot.clip_range();
    let _ = writeln!(s);
    let _ = writeln!(s, "    def Camera \"camera\"");
    let _ = writeln!(s, "    {{");
    let _ = writeln!(s, "        token projection = \"perspective\"");
    let _ = writeln!(s, "        float focalLength = {FOCAL_LENGTH}");
    let _ = writeln!(s, "        float verticalAperture = {}", vertical as f32);
    let _ = writeln!(s, "        float horizontalAperture = {}", horizontal as f32);
    let _ = writeln!(s, "        float2 clippingRange = ({}, {})", near as f32, far as f32);
    let _ = writeln!(s, "        matrix4d xformOp:transform.timeSamples = {{");
    for p in shot.poses {
        // USD's row r is the camera's axis r: column r of world_from_camera.
        let m = &p.world_from_camera;
        let rows = [0, 1, 2].map(|r| format!("({}, {}, {}, 0)", m[0][r], m[1][r], m[2][r]));
        let [x, y, z] = p.position;
        let _ = writeln!(
            s,
            "            {}: ({}, {}, {}, ({x}, {y}, {z}, 1)),",
            p.frame, rows[0], rows[1], rows[2]
        );
    }
    let _ = writeln!(s, "        }}");
    let _ = writeln!(s, "        uniform token[] xformOpOrder = [\"xformOp:transform\"]");
    let _ = writeln!(s, "    }}");
}

/// `(x, y, z)`.
fn tuple(v: &[f32; 3]) -> String {
    format!("({}, {}, {})", v[0], v[1], v[2])
}

/// The items, comma-separated, then `]` and a newline.
fn list(s: &mut String, items: impl Iterator<Item = String>) {
    for (i, item) in items.enumerate() {
        if i > 0 {
            s.push_str(", ");
        }
        s.push_str(&item);
    }
    s.push_str("]\n");
}

/// A valid prim name: letters, digits and `_`, not starting with a digit.
fn prim_name(name: &str) -> String {
    let mut n: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if n.is_empty() || n.starts_with(|c: char| c.is_ascii_digit()) {
        n.insert(0, '_');
    }
    n
}

/// A string safe inside USD's double quotes.
fn escape(text: &str) -> String {
    text.chars()
        .flat_map(|c| match c {
            '"' => vec!['\\', '"'],
            '\\' => vec!['\\', '\\'],
            c if c.is_control() => vec![' '],
            c => vec![c],
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prim_names_are_identifiers() {
        assert_eq!(prim_name("bunny"), "bunny");
        assert_eq!(prim_name("dragon-res3.obj"), "dragon_res3_obj");
        assert_eq!(prim_name("3d"), "_3d");
        assert_eq!(prim_name(""), "_");
        assert_eq!(escape("a \"b\"\\\n"), "a \\\"b\\\"\\\\ ");
    }
}
