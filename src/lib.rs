//! flyby renders camera fly-by frames of a 3D object.
//!
//! A scene file names an OBJ mesh placed at the origin and camera keyframes
//! (or an orbit). [`path`] turns them into quartic P-curves
//! `p(t) = A(t) i Ā(t)` with their rational rotation-minimizing directed
//! frame (RMDF), chained with a continuous frame: the camera always looks
//! exactly at the object and never spins about its view axis more than it
//! must. [`render`] ray-traces each frame (obvhs BVH, rayon), [`output`]
//! writes PNG or EXR files, and [`roll`] (with [`poses::file`] and
//! [`image_roll`]) checks the roll stability of poses and images.
//!
//! The `flyby` program adds what belongs to runs of it rather than to the
//! library: shards, fingerprints and resumed runs, the manifest, and
//! listing a folder's frames.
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
//! - **Lengths**: scene units, the OBJ file's after [`mesh::Placement`];
//!   [`export`] states a unit as one metre.
//! - **Precision**: camera math in f64; ray tracing in f32, converted once
//!   per frame in [`render::camera`].
//! - **Images**: pixel (0, 0) is the top-left; PNG is sRGB (8 or 16 bits), EXR is
//!   linear.
//!
//! # Example
//!
//! Solve a scene's camera path and render a frame into memory:
//!
//! ```
//! use flyby::{mesh::Mesh, render::Renderer};
//! use flyby::scene::Scene;
//! use std::path::Path;
//!
//! // A regular tetrahedron about the origin, as OBJ text (no material library).
//! let obj = "v 1 1 1\nv -1 -1 1\nv -1 1 -1\nv 1 -1 -1\nf 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n";
//! let no_library = |_: &Path| Err(std::io::ErrorKind::NotFound.into());
//! let (mesh, _warnings) = Mesh::from_obj_text(Path::new("tetra.obj"), obj, no_library)?;
//!
//! let scene_text = r#"
//!     [mesh]
//!     path = "tetra.obj"
//!     [camera]
//!     frames = 12
//!     [[camera.keyframe]]
//!     position = [4, 1, 0]
//!     [[camera.keyframe]]
//!     position = [0, 1, 4]
//!     [render]
//!     width = 64
//!     height = 36
//!     samples = 4
//! "#;
//! let (scene, path) = Scene::parse(Path::new("scene.toml"), scene_text.to_string())?;
//!
//! // Halfway along the path the camera still looks exactly at the object.
//! let pose = path.pose(0.5);
//! assert!((pose.forward() + pose.position.normalize()).length() < 1e-12);
//!
//! let renderer = Renderer::new(mesh, scene.render.clone());
//! let (frame, _rays) = renderer.render(6, pose);
//! assert_eq!((frame.width, frame.height), (64, 36));
//! assert!(frame.rgba.iter().any(|p| p[3] == 1.0), "the tetrahedron covers pixels");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod compare;
pub mod export;
pub mod image_roll;
pub mod math;
pub mod mesh;
pub mod output;
pub mod path;
pub mod plot;
pub mod poses;
pub mod render;
pub mod report;
pub mod roll;
pub mod scene;
pub mod warnings;
