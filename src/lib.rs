//! flyby renders camera fly-by frames of a 3D object.
//!
//! A scene file names an OBJ mesh placed at the origin and camera keyframes
//! (or an orbit). [`path`] turns them into quartic P-curves
//! `p(t) = A(t) i Ā(t)` with their rational rotation-minimizing directed
//! frame (RMDF), chained with a continuous frame: the camera always looks
//! exactly at the object and never spins about its view axis more than it
//! must. [`render`] ray-traces each frame (obvhs BVH, rayon), [`output`]
//! writes PNG or EXR files, [`batch`] shards, fingerprints and resumes runs,
//! and [`roll`] (with [`pose_file`] and [`image_roll`]) checks the roll
//! stability of poses and images.
//!
//! # Conventions
//!
//! - **World**: right-handed, `+Y` up, the object at the origin. Quaternion
//!   units `i, j, k` are the world axes `x, y, z`.
//! - **Path frame** `(e₁, e₂, e₃)`: `e₁ = p/|p|` points from the object to
//!   the camera; the camera looks along `−e₁`.
//! - **Camera axes** (as glTF and OpenGL): `+X` image right `= e₂`, `+Y` image
//!   up `= e₃`, `+Z = e₁` behind the camera; it looks along `−Z`.
//!   [`path::CameraPose::orientation`] is the world-from-camera rotation.
//! - **Level** orientation: image up as close as possible to world `+Y`.
//!   A **roll** of ρ turns the camera by ρ about `+Z` (right-hand rule):
//!   positive roll turns the image's content clockwise.
//! - **Angles**: degrees in files (`*_deg` keys), radians in code.
//! - **Parameters**: `t ∈ [0, 1]` is the curve parameter, not arc length.
//! - **Lengths**: scene units, the OBJ file's after [`render::mesh::Placement`];
//!   [`export`] states a unit as one metre.
//! - **Precision**: camera math in f64; ray tracing in f32, converted once
//!   per frame in [`render::camera`].
//! - **Images**: pixel (0, 0) is the top-left; PNG is sRGB (8 or 16 bits), EXR is
//!   linear.

pub mod batch;
pub mod export;
pub mod frame_files;
pub mod image_roll;
pub mod math;
pub mod output;
pub mod path;
pub mod plot;
pub mod pose_file;
pub mod poses;
pub mod render;
pub mod roll;
pub mod scene;
