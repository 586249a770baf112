//! Scene files: TOML in, validated settings and a solved camera path out.
//!
//! Paths inside a scene file are relative to the scene file. Every table
//! rejects unknown keys, and every error names the file, line and column.

mod camera;
mod error;
mod fields;
mod file;
mod output;
mod overrides;
mod render;

pub use camera::{DEFAULT_FIT, DEFAULT_ORBIT_ELEVATION_DEG, MAX_FIT};
pub use error::{Place, SceneError};
pub use fields::lexically_clean;
pub use overrides::Override;

use crate::mesh::{Mesh, UpAxis};
use crate::output::OutputSettings;
use crate::path::{CameraPath, Distance, Ease, Orbit, OrientationMode, PathSpec, Spacing};
use crate::render::RenderSettings;
use crate::render::camera::Intrinsics;
use fields::Ctx;
use file::SceneFile;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// A validated scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The scene file.
    pub file: PathBuf,
    /// Its text, as read (for the manifest and fingerprints).
    pub text: String,
    /// The `[mesh]` table.
    pub mesh: MeshSettings,
    /// The `[camera]` table.
    pub camera: CameraSettings,
    /// The `[render]` table.
    pub render: RenderSettings,
    /// The `[output]` table.
    pub output: OutputSettings,
}

/// The mesh and how it is placed.
#[derive(Clone, Debug, Serialize)]
pub struct MeshSettings {
    /// The OBJ file, resolved against the scene file's folder.
    pub path: PathBuf,
    /// The file's up axis, turned to world +Y.
    pub up: UpAxis,
    /// Move the bounding-box centre to the origin.
    pub recenter: bool,
    /// Scale so that the largest distance of a vertex from the origin is this.
    pub radius: Option<f64>,
    /// Linear RGB albedo for every face, overriding MTL colours.
    pub color: Option<[f32; 3]>,
}

/// The camera path and its timing.
#[derive(Clone, Debug, Serialize)]
pub struct CameraSettings {
    /// The keyframes (or the orbit's).
    #[serde(skip)]
    pub spec: PathSpec,
    /// The distance profile.
    pub distance: Distance,
    /// How the camera is turned about the view axis.
    pub orientation: OrientationMode,
    /// The orbit preset the keyframes came from, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub orbit: Option<Orbit>,
    /// How frames are spaced along the path.
    pub spacing: Spacing,
    /// How the frames' progress is eased.
    pub ease: Ease,
    /// How many frames.
    pub frames: usize,
    /// Frames per second.
    pub fps: f64,
}

/// The camera as records write it (`poses.json`, the manifest): its
/// settings and its field of view in degrees, which the scene keeps in
/// [`RenderSettings::fov_y`] for the renderer.
#[derive(Serialize)]
pub struct CameraRecord<'a> {
    /// The camera settings.
    #[serde(flatten)]
    pub settings: &'a CameraSettings,
    /// Vertical field of view, degrees.
    pub fov_y_deg: f64,
}

/// The distance at which a sphere of `radius` centred in the view fills
/// `fit` of the frame's shorter side: its silhouette's half-width is
/// `f·tan α` with `sin α = radius/d`, the frame's `f·tan(fov/2)`, so
/// `d = radius / sin(atan(fit·tan(fov_short/2)))`; `fov_y` is the vertical
/// field of view and `aspect` width over height.
pub fn fitted_distance(radius: f64, fov_y: f64, aspect: f64, fit: f64) -> f64 {
    let half_short = (fov_y / 2.0).tan() * aspect.min(1.0);
    radius / (fit * half_short).atan().sin()
}

/// The bounding radius of the scene's mesh as placed (read from the file).
fn mesh_radius(mesh: &MeshSettings) -> Result<f64, crate::mesh::MeshError> {
    let (mut m, _) = Mesh::load(&mesh.path)?;
    m.place(&mesh.path, mesh.up, mesh.recenter, None)?;
    Ok(f64::from(m.bounding_radius()))
}

/// The most samples per pixel accepted.
pub const MAX_SAMPLES: i64 = 65536;
/// The most frames accepted in one scene.
pub const MAX_FRAMES: i64 = 1_000_000;

impl Scene {
    /// The pinhole of the scene's frames: the camera's field of view at the
    /// render's size.
    pub fn intrinsics(&self) -> Intrinsics {
        self.render.intrinsics()
    }

    /// The camera's record for files that describe the scene.
    pub fn camera_record(&self) -> CameraRecord<'_> {
        CameraRecord {
            settings: &self.camera,
            fov_y_deg: self.render.fov_y.to_degrees(),
        }
    }

    /// Read and validate a scene file, solving its camera path.
    pub fn load(file: &Path) -> Result<(Scene, CameraPath), SceneError> {
        let name = file.to_string_lossy().to_ascii_lowercase();
        if [".obj", ".obj.gz", ".mtl", ".ply", ".stl", ".glb", ".gltf", ".fbx"]
            .iter()
            .any(|e| name.ends_with(e))
        {
            return Err(SceneError::whole(
                file,
                format!(
                    "is a mesh, not a scene file (TOML); make a scene that shows it with: flyby new SCENE.toml --mesh {}",
                    file.display()
                ),
            ));
        }
        let bytes =
            std::fs::read(file).map_err(|e| SceneError::whole(file, format!("cannot read the scene file: {e}")))?;
        let text = String::from_utf8(bytes).map_err(|e| {
            let at = e.utf8_error().valid_up_to();
            let lossy = String::from_utf8_lossy(e.as_bytes());
            SceneError::at(
                file,
                &lossy,
                at..at + char::REPLACEMENT_CHARACTER.len_utf8(),
                format!(
                    "not valid UTF-8 text (byte 0x{:02x}); TOML files are UTF-8",
                    e.as_bytes()[at]
                ),
            )
        })?;
        Scene::parse(file, text)
    }

    /// [`Scene::load`] with `overrides` written into the file's text first:
    /// validated as if the file said so. The scene's `text` is the edited
    /// text, so manifests and fingerprints follow the overrides.
    pub fn load_with(file: &Path, overrides: &[Override]) -> Result<(Scene, CameraPath), SceneError> {
        if overrides.is_empty() {
            return Scene::load(file);
        }
        let text = std::fs::read_to_string(file).ok();
        match text.map(|t| overrides::apply(file, &t, overrides)).transpose()? {
            Some(Some(edited)) => Scene::parse(file, edited.text.clone()).map_err(|e| edited.relocate(e, overrides)),
            // Unreadable or not TOML: the plain load says what is wrong.
            _ => Scene::load(file),
        }
    }

    /// Validate scene text; `file` names it in errors and anchors relative paths.
    pub fn parse(file: &Path, text: String) -> Result<(Scene, CameraPath), SceneError> {
        let ctx = Ctx { file, src: &text };
        let raw: SceneFile = toml::from_str(&text).map_err(|e| match e.span() {
            Some(span) => {
                let message = fields::plain_type_error(&text, span.clone(), e.message().trim_end());
                ctx.err(span, message)
            }
            None => SceneError::whole(file, e.message().trim_end().to_string()),
        })?;
        let base = file.parent().unwrap_or(Path::new("."));

        let mesh = MeshSettings {
            path: fields::lexically_clean(&base.join(raw.mesh.path.get_ref())),
            up: raw.mesh.up.as_ref().map(|u| *u.get_ref()).unwrap_or_default(),
            recenter: raw.mesh.recenter,
            radius: raw
                .mesh
                .radius
                .as_ref()
                .map(|r| ctx.size(r, "mesh.radius"))
                .transpose()?,
            color: raw
                .mesh
                .color
                .as_ref()
                .map(|c| ctx.color(c, "mesh.color"))
                .transpose()?,
        };

        let cam = &raw.camera;
        let fov = ctx.number(
            &cam.fov_y_deg,
            "camera.fov_y_deg",
            |x| x > 0.0 && x < 180.0,
            "must be between 0 and 180 degrees",
        )?;
        let frames = ctx.integer(&cam.frames, "camera.frames", 1, MAX_FRAMES)? as usize;
        let fps = ctx.number(&cam.fps, "camera.fps", |x| x > 0.0, "must be a positive number")?;
        // A turntable keeps its horizon level; a keyframe path turns as
        // little as its keyframes allow.
        let orientation = match (&cam.orientation, &cam.orbit) {
            (Some(o), _) => *o.get_ref(),
            (None, Some(_)) => OrientationMode::Level,
            (None, None) => OrientationMode::Rmdf,
        };
        // The cheap checks first: the path solve can take seconds.
        let (render, background) = render::render_settings(&ctx, &raw.render, fov.to_radians())?;
        let output = output::output_settings(&ctx, &raw.output, base, frames, background)?;
        let fitted = |fit: f64| -> Result<f64, SceneError> {
            let radius = match mesh.radius {
                Some(r) => r,
                None => mesh_radius(&mesh).map_err(|e| ctx.err(raw.mesh.path.span(), format!("mesh.path: {e}")))?,
            };
            Ok(fitted_distance(
                radius,
                fov.to_radians(),
                f64::from(render.width) / f64::from(render.height),
                fit,
            ))
        };
        let (spec, orbit) = camera::camera_spec(&ctx, cam, orientation, &fitted)?;
        let is_chain = matches!(spec, PathSpec::Chain(_));
        let camera = CameraSettings {
            spec,
            distance: match (&orbit, &cam.distance, is_chain, orientation) {
                (Some(_), _, _, _) => Distance::Constant,
                (None, Some(d), _, _) => *d.get_ref(),
                // On the P-curve's own distance a zero-spin chain kinks at
                // every keyframe (|p| cannot keep growing through one), so
                // it eases the distance between keyframes instead.
                (None, None, true, OrientationMode::ZeroSpin) => Distance::Eased,
                (None, None, false, OrientationMode::ZeroSpin) => Distance::Curve,
                (None, None, _, _) => Distance::Smooth,
            },
            orientation,
            orbit,
            spacing: cam.spacing,
            ease: cam.ease,
            frames,
            fps,
        };
        let path = CameraPath::with_mode(&camera.spec, camera.distance, camera.orientation)
            .map_err(|e| camera::path_error(&ctx, cam, e))?;
        let scene = Scene {
            file: file.to_path_buf(),
            text: text.clone(),
            mesh,
            camera,
            render,
            output,
        };
        Ok((scene, path))
    }
}
