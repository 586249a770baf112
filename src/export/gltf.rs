//! glTF 2.0 export (`.glb` or `.gltf`), built with the `gltf-json` types.
//!
//! One buffer holds the mesh (positions, normals, a `u32` index list per
//! material), the key times `frame / fps` and the camera's translation
//! (`VEC3`) and rotation (`VEC4`, `[x, y, z, w]`) per frame, all `f32`.
//! The camera node is animated by two `LINEAR` channels; glTF interpolates
//! rotations by slerp, so the frames land exactly on the keys. Consecutive
//! quaternions keep a positive dot product, so that slerp between keys takes
//! the short way. Materials are diffuse (`metallicFactor` 0, `roughness` 1,
//! double-sided) with flyby's albedo as `baseColorFactor`. Lights are
//! `KHR_lights_punctual` directional lights, their intensity in lux at
//! [`LUX_PER_IRRADIANCE`] per unit of flyby's irradiance.

use super::{Shot, light_rotation, split_irradiance};
use ::gltf::json;
use base64::Engine;
use json::validation::{Checked::Valid, USize64};
use std::collections::BTreeMap;

#[cfg(target_endian = "big")]
compile_error!("glTF buffers are little-endian; the export writes memory as it lies");

/// glTF states a directional light's intensity in lux. flyby's irradiance is
/// radiometric (a unit gives a white Lambertian surface radiance `1/π`), so
/// it is written at the photometric efficacy of 683 lm/W; Blender's importer
/// divides by the same 683 and gets a sun of flyby's strength in W/m².
pub const LUX_PER_IRRADIANCE: f32 = 683.0;

/// The glTF document of a shot and its binary buffer (the buffer's `uri`
/// unset, as in a `.glb`).
fn document(shot: &Shot) -> (json::Root, Vec<u8>) {
    let mut root = json::Root {
        asset: json::Asset {
            generator: Some(format!("flyby {}", env!("CARGO_PKG_VERSION"))),
            version: "2.0".into(),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut bytes = Vec::new();
    let mesh = &shot.mesh;

    let (lo, hi) = mesh.bounds();
    let positions = vertex_accessor(&mut root, &mut bytes, &mesh.positions, Some((lo, hi)));
    let mut attributes = BTreeMap::from([(Valid(json::mesh::Semantic::Positions), positions)]);
    if let Some(normals) = &mesh.normals {
        let n = vertex_accessor(&mut root, &mut bytes, normals, None);
        attributes.insert(Valid(json::mesh::Semantic::Normals), n);
    }
    let primitives = mesh
        .groups
        .iter()
        .enumerate()
        .map(|(k, (albedo, triangles))| {
            let flat: Vec<u32> = triangles.iter().flatten().copied().collect();
            let view = push_view(
                &mut root,
                &mut bytes,
                &flat,
                Some(json::buffer::Target::ElementArrayBuffer),
            );
            let indices = root.push(accessor(
                view,
                flat.len(),
                json::accessor::ComponentType::U32,
                json::accessor::Type::Scalar,
            ));
            let material = root.push(json::Material {
                name: Some(format!("albedo {k}")),
                double_sided: true,
                pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                    base_color_factor: json::material::PbrBaseColorFactor([albedo[0], albedo[1], albedo[2], 1.0]),
                    metallic_factor: json::material::StrengthFactor(0.0),
                    roughness_factor: json::material::StrengthFactor(1.0),
                    ..Default::default()
                },
                ..Default::default()
            });
            json::mesh::Primitive {
                attributes: attributes.clone(),
                extensions: None,
                extras: Default::default(),
                indices: Some(indices),
                material: Some(material),
                mode: Valid(json::mesh::Mode::Triangles),
                targets: None,
            }
        })
        .collect();
    let gltf_mesh = root.push(json::Mesh {
        extensions: None,
        extras: Default::default(),
        name: Some(shot.name.to_string()),
        primitives,
        weights: None,
    });
    let mesh_node = root.push(json::Node {
        mesh: Some(gltf_mesh),
        name: Some(shot.name.to_string()),
        ..Default::default()
    });

    let (znear, zfar) = shot.clip_range();
    let k = &shot.intrinsics;
    let camera = root.push(json::Camera {
        name: Some("flyby camera".into()),
        orthographic: None,
        perspective: Some(json::camera::Perspective {
            aspect_ratio: Some((f64::from(k.width) / f64::from(k.height)) as f32),
            yfov: k.fov_y_deg.to_radians() as f32,
            zfar: Some(zfar as f32),
            znear: znear as f32,
            extensions: None,
            extras: Default::default(),
        }),
        type_: Valid(json::camera::Type::Perspective),
        extensions: None,
        extras: Default::default(),
    });
    let (translations, rotations) = keys(shot);
    let camera_node = root.push(json::Node {
        camera: Some(camera),
        name: Some("flyby camera".into()),
        translation: translations.first().copied(),
        rotation: rotations.first().map(|&q| json::scene::UnitQuaternion(q)),
        ..Default::default()
    });

    let times: Vec<f32> = shot.poses.iter().map(|p| p.time_s as f32).collect();
    let (first, last) = (times.first().copied(), times.last().copied());
    let mut time_accessor = f32_accessor(&mut root, &mut bytes, &times, json::accessor::Type::Scalar, None);
    time_accessor.min = Some(json::Value::from(vec![first.unwrap_or(0.0)]));
    time_accessor.max = Some(json::Value::from(vec![last.unwrap_or(0.0)]));
    let input = root.push(time_accessor);
    let t_out = f32_accessor(&mut root, &mut bytes, &translations, json::accessor::Type::Vec3, None);
    let t_out = root.push(t_out);
    let r_out = f32_accessor(&mut root, &mut bytes, &rotations, json::accessor::Type::Vec4, None);
    let r_out = root.push(r_out);
    let sampler = |output| json::animation::Sampler {
        extensions: None,
        extras: Default::default(),
        input,
        interpolation: Valid(json::animation::Interpolation::Linear),
        output,
    };
    let channel = |k: u32, path| json::animation::Channel {
        sampler: json::Index::new(k),
        target: json::animation::Target {
            extensions: None,
            extras: Default::default(),
            node: camera_node,
            path: Valid(path),
        },
        extensions: None,
        extras: Default::default(),
    };
    root.push(json::Animation {
        extensions: None,
        extras: Default::default(),
        channels: vec![
            channel(0, json::animation::Property::Translation),
            channel(1, json::animation::Property::Rotation),
        ],
        name: Some("flyby camera path".into()),
        samplers: vec![sampler(t_out), sampler(r_out)],
    });

    let mut nodes = vec![mesh_node, camera_node];
    nodes.extend(add_lights(&mut root, shot));
    let scene = root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: Some(shot.name.to_string()),
        nodes,
    });
    root.scene = Some(scene);
    root.push(json::Buffer {
        byte_length: USize64::from(bytes.len()),
        name: None,
        uri: None,
        extensions: None,
        extras: Default::default(),
    });
    (root, bytes)
}

/// The camera's keys: translations and `[x, y, z, w]` rotations, each
/// rotation renormalised in f32 and on the same side as the one before.
fn keys(shot: &Shot) -> (Vec<[f32; 3]>, Vec<[f32; 4]>) {
    let translations = shot.poses.iter().map(|p| p.position.map(|x| x as f32)).collect();
    let mut rotations: Vec<[f32; 4]> = Vec::with_capacity(shot.poses.len());
    for p in shot.poses {
        let [w, x, y, z] = p.orientation;
        let mut q = glam::Vec4::new(x as f32, y as f32, z as f32, w as f32).normalize();
        if rotations
            .last()
            .is_some_and(|&prev| glam::Vec4::from(prev).dot(q) < 0.0)
        {
            q = -q;
        }
        rotations.push(q.to_array());
    }
    (translations, rotations)
}

/// The scene's lights as `KHR_lights_punctual` directional lights, and
/// their nodes.
// The `..Default::default()` fill fields that gltf-json's `extensions`
// feature adds, should another crate turn it on.
#[allow(clippy::needless_update)]
fn add_lights(root: &mut json::Root, shot: &Shot) -> Vec<json::Index<json::Node>> {
    use json::extensions::scene::khr_lights_punctual as khr;
    if shot.lights.is_empty() {
        return Vec::new();
    }
    let mut lights = Vec::new();
    let mut nodes = Vec::new();
    for (k, l) in shot.lights.iter().enumerate() {
        let (peak, color) = split_irradiance(l.irradiance);
        lights.push(khr::Light {
            color,
            extensions: None,
            extras: Default::default(),
            intensity: peak * LUX_PER_IRRADIANCE,
            name: Some(format!("light {k}")),
            range: None,
            spot: None,
            type_: Valid(khr::Type::Directional),
        });
        let q = light_rotation(l.direction);
        nodes.push(root.push(json::Node {
            name: Some(format!("light {k}")),
            rotation: Some(json::scene::UnitQuaternion(q.as_quat().normalize().to_array())),
            extensions: Some(json::extensions::scene::Node {
                khr_lights_punctual: Some(khr::KhrLightsPunctual {
                    light: json::Index::new(k as u32),
                }),
                ..Default::default()
            }),
            ..Default::default()
        }));
    }
    root.extensions = Some(json::extensions::Root {
        khr_lights_punctual: Some(json::extensions::root::KhrLightsPunctual { lights }),
        ..Default::default()
    });
    root.extensions_used.push("KHR_lights_punctual".into());
    nodes
}

/// Append `items` (4-byte components, so every view stays aligned) and
/// their buffer view. glTF is little-endian, as every target flyby builds for.
fn push_view<T: bytemuck::Pod>(
    root: &mut json::Root,
    bytes: &mut Vec<u8>,
    items: &[T],
    target: Option<json::buffer::Target>,
) -> json::Index<json::buffer::View> {
    let start = bytes.len();
    bytes.extend_from_slice(bytemuck::cast_slice(items));
    root.push(json::buffer::View {
        buffer: json::Index::new(0),
        byte_length: USize64::from(bytes.len() - start),
        byte_offset: Some(USize64::from(start)),
        byte_stride: None,
        name: None,
        target: target.map(Valid),
        extensions: None,
        extras: Default::default(),
    })
}

fn accessor(
    view: json::Index<json::buffer::View>,
    count: usize,
    component: json::accessor::ComponentType,
    type_: json::accessor::Type,
) -> json::Accessor {
    json::Accessor {
        buffer_view: Some(view),
        byte_offset: None,
        count: USize64::from(count),
        component_type: Valid(json::accessor::GenericComponentType(component)),
        extensions: None,
        extras: Default::default(),
        type_: Valid(type_),
        min: None,
        max: None,
        name: None,
        normalized: false,
        sparse: None,
    }
}

/// An f32 accessor of `items` (each `type_`'s components) in a view of
/// its own.
fn f32_accessor<T: bytemuck::Pod>(
    root: &mut json::Root,
    bytes: &mut Vec<u8>,
    items: &[T],
    type_: json::accessor::Type,
    target: Option<json::buffer::Target>,
) -> json::Accessor {
    let view = push_view(root, bytes, items, target);
    accessor(view, items.len(), json::accessor::ComponentType::F32, type_)
}

/// A `VEC3` f32 vertex attribute; positions carry their bounds (glTF
/// requires them, equal to the data's own).
fn vertex_accessor(
    root: &mut json::Root,
    bytes: &mut Vec<u8>,
    items: &[[f32; 3]],
    bounds: Option<([f32; 3], [f32; 3])>,
) -> json::Index<json::Accessor> {
    let target = Some(json::buffer::Target::ArrayBuffer);
    let mut a = f32_accessor(root, bytes, items, json::accessor::Type::Vec3, target);
    if let Some((lo, hi)) = bounds {
        a.min = Some(json::Value::from(lo.to_vec()));
        a.max = Some(json::Value::from(hi.to_vec()));
    }
    root.push(a)
}

/// The shot as a binary glTF (`.glb`).
pub fn to_glb(shot: &Shot) -> Vec<u8> {
    let (root, bytes) = document(shot);
    let json = json::serialize::to_vec(&root).expect("a glTF document serialises");
    ::gltf::binary::Glb {
        header: ::gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            // Filled in by the writer.
            length: 0,
        },
        json: json.into(),
        bin: Some(bytes.into()),
    }
    .to_vec()
    .expect("writing into memory does not fail")
}

/// The shot as a glTF JSON file (`.gltf`) with its buffer inline as a
/// base64 data URI, so that the file stands alone.
pub fn to_gltf_json(shot: &Shot) -> Vec<u8> {
    let (mut root, bytes) = document(shot);
    root.buffers[0].uri = Some(format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bytes)
    ));
    json::serialize::to_vec_pretty(&root).expect("a glTF document serialises")
}
