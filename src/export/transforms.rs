//! `transforms.json` in Nerfstudio's layout, which instant-ngp also reads:
//! one pinhole (`OPENCV` with zero distortion) and per frame its image and
//! `transform_matrix`, the 4×4 camera-to-world matrix in OpenGL camera
//! axes (`+X` right, `+Y` up, looking along `−Z`). Those are flyby's axes,
//! so the matrix is `[R p; 0 0 0 1]` with flyby's `world_from_camera` `R`
//! and position `p`, unchanged; the world is flyby's (`+Y` up, object at
//! the origin, scene units).
//!
//! Intrinsics are in pixels, the centre of the first pixel at (0.5, 0.5)
//! as in COLMAP (Nerfstudio casts rays through `pixel + 0.5`). Depth and
//! mask images ([`crate::output::dataset`]) are named per frame as
//! Nerfstudio (`depth_file_path`, `mask_path`) and instant-ngp
//! (`depth_path`) look for them, with the depth scale in scene units per
//! level (`depth_unit_scale_factor`, `integer_depth_scale`). A held-out
//! split uses Nerfstudio's `train_filenames` / `val_filenames` /
//! `test_filenames` (test = val).

use crate::poses::FramePose;
use crate::render::camera::Intrinsics;
use serde_json::{Value, json};

/// The files of one frame, as paths relative to the `transforms.json`.
#[derive(Clone, Debug, PartialEq)]
pub struct DatasetFrame {
    /// The colour frame.
    pub file_path: String,
    /// Its depth and mask PNGs, when the render writes them.
    pub passes: Option<(String, String)>,
}

/// What else goes into the file.
#[derive(Clone, Debug, PartialEq)]
pub struct TransformsOptions {
    /// Hold out every k-th frame (frames `0, k, 2k, …`, as Nerfstudio's
    /// `interval` evaluation mode picks them) for validation.
    pub holdout_every: Option<usize>,
    /// Scene units per depth level, when there are depth PNGs.
    pub depth_scale: Option<f64>,
    /// The radius about the origin of what the frames see (the object,
    /// and the ground where there is one), for instant-ngp's unit cube.
    pub reach: f64,
    /// The object's bounding radius.
    pub radius: f64,
    /// A point cloud on the mesh (PLY, relative to the file), for
    /// Nerfstudio's splatting to start from (`ply_file_path`).
    pub ply_file: Option<String>,
    /// Provenance: written under the key `flyby`.
    pub provenance: Value,
}

/// instant-ngp's training cube has side `aabb_scale` (a power of two up to
/// this) in units where the object's bounding sphere has diameter 1.
const MAX_AABB_SCALE: u32 = 128;

/// The `transforms.json` of the frames `poses` (named by `frames`).
pub fn to_transforms_json(
    poses: &[FramePose],
    intrinsics: &Intrinsics,
    frames: &[DatasetFrame],
    options: &TransformsOptions,
) -> Vec<u8> {
    assert_eq!(poses.len(), frames.len());
    let i = intrinsics;
    let frame_entries: Vec<Value> = poses
        .iter()
        .zip(frames)
        .map(|(pose, files)| {
            let r = pose.world_from_camera;
            let p = pose.position;
            let matrix = json!([
                [r[0][0], r[0][1], r[0][2], p[0]],
                [r[1][0], r[1][1], r[1][2], p[1]],
                [r[2][0], r[2][1], r[2][2], p[2]],
                [0.0, 0.0, 0.0, 1.0],
            ]);
            let mut entry = json!({
                "file_path": files.file_path,
                "transform_matrix": matrix,
                "flyby_frame": pose.frame,
            });
            if let Some((depth, mask)) = &files.passes {
                entry["depth_file_path"] = json!(depth);
                entry["depth_path"] = json!(depth);
                entry["mask_path"] = json!(mask);
            }
            entry
        })
        .collect();
    // The object's bounding sphere fills the unit cube's inscribed sphere;
    // the cube grows by powers of two until it holds what the frames see.
    let scale = 0.5 / options.radius;
    let needed = (options.reach / options.radius).ceil().max(1.0) as u32;
    let aabb_scale = needed.next_power_of_two().min(MAX_AABB_SCALE);
    let mut doc = json!({
        "camera_model": "OPENCV",
        "fl_x": i.fx,
        "fl_y": i.fy,
        "cx": i.cx,
        "cy": i.cy,
        "w": i.width,
        "h": i.height,
        "k1": 0.0,
        "k2": 0.0,
        "p1": 0.0,
        "p2": 0.0,
        "camera_angle_x": i.fov_x_deg.to_radians(),
        "camera_angle_y": i.fov_y_deg.to_radians(),
        "aabb_scale": aabb_scale,
        "scale": scale,
        "offset": [0.5, 0.5, 0.5],
    });
    if let Some(s) = options.depth_scale {
        doc["depth_unit_scale_factor"] = json!(s);
        doc["integer_depth_scale"] = json!(s);
        doc["enable_depth_loading"] = json!(true);
    }
    if let Some(ply) = &options.ply_file {
        doc["ply_file_path"] = json!(ply);
    }
    doc["frames"] = Value::Array(frame_entries);
    if let Some(k) = options.holdout_every {
        let (val, train): (Vec<_>, Vec<_>) = poses.iter().zip(frames).partition(|(pose, _)| pose.frame % k == 0);
        let names = |v: Vec<(&FramePose, &DatasetFrame)>| -> Vec<String> {
            v.into_iter().map(|(_, f)| f.file_path.clone()).collect()
        };
        let val = names(val);
        doc["train_filenames"] = json!(names(train));
        doc["val_filenames"] = json!(val);
        doc["test_filenames"] = json!(val);
    }
    doc["flyby"] = options.provenance.clone();
    let mut bytes = serde_json::to_vec_pretty(&doc).expect("a JSON value serialises");
    bytes.push(b'\n');
    bytes
}
