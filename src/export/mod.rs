//! Camera interchange: a scene's camera path, mesh and lights as glTF 2.0
//! ([`gltf`]) and OpenUSD ([`usd`]) files, for Blender, Houdini, USD tools,
//! three.js and compositors; and datasets with exact poses for NeRF and
//! Gaussian-splatting work: Nerfstudio's `transforms.json` ([`transforms`])
//! and a COLMAP text model ([`colmap`]) with points on the mesh and their
//! tracks ([`tracks`]).
//!
//! Both formats share flyby's axes (right-handed, `+Y` up; a camera looks
//! along its local `−Z` with `+Y` image up), so a frame's world-from-camera
//! pose goes in unchanged: glTF as a translation and a rotation key per frame
//! at `time = frame / fps` (`LINEAR`, so the frames land on the keys), USD as
//! a time-sampled matrix per frame at `timeCode = frame`. The mesh is written
//! as flyby renders it: placed, with its triangles, normals and albedos.
//!
//! A light's node turns local `−Z`, the direction its light travels, onto
//! `−direction` (flyby's `direction` points towards the light).

pub mod colmap;
pub mod gltf;
pub mod tracks;
pub mod transforms;
pub mod usd;

use crate::mesh::Mesh;
use crate::poses::FramePose;
use crate::render::Light;
use crate::render::camera::Intrinsics;
use glam::{DQuat, DVec3};

/// Near and far clipping planes keep this share of slack around the
/// object's bounding sphere, so that no frame clips it by rounding.
const CLIP_MARGIN: f64 = 0.01;

/// The near plane is never closer than this fraction of the far one: a
/// 24-bit depth buffer keeps about 1e-4 of its range resolved.
const NEAR_FAR_RATIO: f64 = 1e-4;

/// What an export holds: the camera of every frame, its lens, the timing,
/// the placed mesh and the lights.
pub struct Shot<'a> {
    /// A name for the mesh node and the file's documentation.
    pub name: &'a str,
    /// The camera of every frame.
    pub poses: &'a [FramePose],
    /// The pinhole.
    pub intrinsics: Intrinsics,
    /// Frames per second.
    pub fps: f64,
    /// The scene's lights.
    pub lights: &'a [Light],
    /// The mesh in the form both formats store, made once for both.
    mesh: CompactMesh,
}

impl<'a> Shot<'a> {
    /// The shot of `poses` (and the mesh and lights) under the name `name`.
    pub fn new(
        name: &'a str,
        poses: &'a [FramePose],
        intrinsics: Intrinsics,
        fps: f64,
        mesh: &Mesh,
        lights: &'a [Light],
    ) -> Shot<'a> {
        Shot {
            name,
            poses,
            intrinsics,
            fps,
            lights,
            mesh: CompactMesh::new(mesh),
        }
    }

    /// Near and far clipping distances that hold the whole object in every
    /// frame: from the closest approach of the camera to the bounding sphere
    /// to its far side from the farthest camera.
    pub fn clip_range(&self) -> (f64, f64) {
        let radius = f64::from(self.mesh.bounding_radius());
        let (near, far) = self.poses.iter().fold((f64::INFINITY, 0f64), |(n, f), p| {
            (n.min(p.distance), f.max(p.distance))
        });
        let far = (far + radius) * (1.0 + CLIP_MARGIN);
        let near = ((near - radius) * (1.0 - CLIP_MARGIN)).max(far * NEAR_FAR_RATIO);
        (near, far)
    }
}

/// The rotation of a light's node: local `+Z` onto `towards_light`, so that
/// local `−Z` is the direction the light travels.
pub fn light_rotation(towards_light: [f32; 3]) -> DQuat {
    let d = DVec3::from(towards_light.map(f64::from)).normalize();
    DQuat::from_rotation_arc(DVec3::Z, d)
}

/// An irradiance as an intensity (its largest channel) and a colour of
/// channels at most 1, as light formats hold them.
pub fn split_irradiance(irradiance: [f32; 3]) -> (f32, [f32; 3]) {
    let peak = irradiance.iter().copied().fold(0.0, f32::max);
    let color = if peak > 0.0 {
        irradiance.map(|c| c / peak)
    } else {
        [1.0; 3]
    };
    (peak, color)
}

/// The mesh's used vertices, renumbered in order of first use, and its
/// triangles grouped by material: what both formats store.
pub(crate) struct CompactMesh {
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals, or none when some vertex has no normal (flyby
    /// then shades flat, as glTF viewers do without normals).
    pub normals: Option<Vec<[f32; 3]>>,
    /// Per palette entry in use: its albedo and its triangles.
    pub groups: Vec<([f32; 3], Vec<[u32; 3]>)>,
}

/// How far a unit normal's length may stray from 1 in f32 (the glTF
/// validator allows 5e-4).
const UNIT_TOLERANCE: f32 = 1e-5;

impl CompactMesh {
    pub fn new(mesh: &Mesh) -> CompactMesh {
        let mut new_index = vec![u32::MAX; mesh.positions.len()];
        let mut order = Vec::new();
        let mut by_material: Vec<Vec<[u32; 3]>> = vec![Vec::new(); mesh.palette.len()];
        for (tri, &m) in mesh.indices.iter().zip(&mesh.material) {
            let t = tri.map(|i| {
                let slot = &mut new_index[i as usize];
                if *slot == u32::MAX {
                    *slot = order.len() as u32;
                    order.push(i as usize);
                }
                *slot
            });
            by_material[m as usize].push(t);
        }
        let normals: Vec<[f32; 3]> = order.iter().map(|&i| mesh.normals[i].to_array()).collect();
        let unit = normals
            .iter()
            .all(|n| (glam::Vec3::from(*n).length() - 1.0).abs() <= UNIT_TOLERANCE);
        CompactMesh {
            positions: order.iter().map(|&i| mesh.positions[i].to_array()).collect(),
            normals: unit.then_some(normals),
            groups: mesh
                .palette
                .iter()
                .zip(by_material)
                .filter(|(_, tris)| !tris.is_empty())
                .map(|(&albedo, tris)| (albedo, tris))
                .collect(),
        }
    }

    /// The largest distance of a vertex from the origin.
    pub fn bounding_radius(&self) -> f32 {
        self.positions
            .iter()
            .map(|p| glam::Vec3::from(*p).length())
            .fold(0.0, f32::max)
    }

    /// Axis-aligned bounds of the positions.
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        self.positions
            .iter()
            .fold(([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]), |(lo, hi), p| {
                ([0, 1, 2].map(|k| lo[k].min(p[k])), [0, 1, 2].map(|k| hi[k].max(p[k])))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_light_node_sends_its_light_away_from_the_light() {
        for d in [[0.5, 1.0, 0.7], [0.0, 0.0, -1.0], [0.0, 0.0, 1.0], [-1.0, 0.2, 0.0]] {
            let q = light_rotation(d);
            let travel = q * DVec3::NEG_Z;
            let want = -DVec3::from(d.map(f64::from)).normalize();
            assert!((travel - want).length() < 1e-12, "{d:?}: {travel}");
        }
    }
}
