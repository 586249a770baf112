//! The scene file as written: TOML, every table closed to unknown keys.
//! [`super::Scene::load`] validates it into settings.

use crate::mesh::UpAxis;
use crate::output::{ExrCompression, ImageFormat, ViewTransform};
use crate::path::{Branch, Distance, Ease, OrientationMode, Spacing};
use serde::{Deserialize, Serialize};
use toml::Spanned;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub mesh: MeshTable,
    pub camera: CameraTable,
    #[serde(default)]
    pub render: RenderTable,
    #[serde(default)]
    pub output: OutputTable,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshTable {
    pub path: Spanned<String>,
    pub up: Option<Spanned<UpAxis>>,
    #[serde(default = "yes")]
    pub recenter: bool,
    pub radius: Option<Spanned<f64>>,
    pub color: Option<Spanned<Vec<f64>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraTable {
    #[serde(default = "default_fov")]
    pub fov_y_deg: Spanned<f64>,
    #[serde(default = "default_frames")]
    pub frames: Spanned<i64>,
    #[serde(default = "default_fps")]
    pub fps: Spanned<f64>,
    #[serde(default)]
    pub spacing: Spacing,
    #[serde(default)]
    pub ease: Ease,
    pub distance: Option<Spanned<Distance>>,
    pub orientation: Option<Spanned<OrientationMode>>,
    pub shape_deg: Option<Spanned<f64>>,
    pub branch: Option<Spanned<Branch>>,
    pub phi_deg: Option<Spanned<Vec<f64>>>,
    pub keyframe: Option<Spanned<Vec<KeyframeTable>>>,
    pub orbit: Option<Spanned<OrbitTable>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrbitTable {
    /// A distance, or "auto" (fitted to the mesh's bounding sphere).
    pub radius: Option<Spanned<toml::Value>>,
    pub fit: Option<Spanned<f64>>,
    pub elevation_deg: Option<Spanned<f64>>,
    pub start_elevation_deg: Option<Spanned<f64>>,
    pub end_elevation_deg: Option<Spanned<f64>>,
    #[serde(default = "zero")]
    pub start_azimuth_deg: Spanned<f64>,
    #[serde(default = "whole_turn")]
    pub sweep_deg: Spanned<f64>,
    #[serde(default = "default_orbit_keyframes")]
    pub keyframes: Spanned<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeyframeTable {
    pub position: Spanned<Vec<f64>>,
    pub orientation: Option<Spanned<OrientationKind>>,
    pub roll_deg: Option<Spanned<f64>>,
}

/// A keyframe's `orientation` key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum OrientationKind {
    /// Image up as close as possible to world +Y.
    Level,
    /// Whatever the path's frame gives.
    Free,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderTable {
    #[serde(default = "default_width")]
    pub width: Spanned<i64>,
    #[serde(default = "default_height")]
    pub height: Spanned<i64>,
    #[serde(default = "default_samples")]
    pub samples: Spanned<i64>,
    /// Mixed into every pixel's sample pattern: another seed, another noise.
    #[serde(default)]
    pub seed: Option<Spanned<i64>>,
    /// How the shading of camera samples is estimated.
    #[serde(default)]
    pub estimator: crate::render::Estimator,
    /// A linear RGB colour, or "transparent".
    #[serde(default = "default_background")]
    pub background: Spanned<toml::Value>,
    #[serde(default = "default_sky")]
    pub sky: Spanned<Vec<f64>>,
    #[serde(default = "yes")]
    pub ambient_occlusion: bool,
    #[serde(default = "yes")]
    pub ground: bool,
    #[serde(default = "default_ground_color")]
    pub ground_color: Spanned<Vec<f64>>,
    #[serde(default = "default_lights")]
    pub light: Vec<LightTable>,
}

impl Default for RenderTable {
    fn default() -> Self {
        RenderTable {
            width: default_width(),
            height: default_height(),
            samples: default_samples(),
            seed: None,
            estimator: Default::default(),
            background: default_background(),
            sky: default_sky(),
            ambient_occlusion: true,
            ground: true,
            ground_color: default_ground_color(),
            light: default_lights(),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightTable {
    pub direction: Spanned<Vec<f64>>,
    #[serde(default = "default_intensity")]
    pub intensity: Spanned<f64>,
    #[serde(default = "white")]
    pub color: Spanned<Vec<f64>>,
    #[serde(default = "default_light_angle")]
    pub angle_deg: Spanned<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputTable {
    #[serde(default = "default_directory")]
    pub directory: Spanned<String>,
    #[serde(default)]
    pub format: ImageFormat,
    #[serde(default = "default_pattern")]
    pub pattern: Spanned<String>,
    /// Bits per PNG channel: 8 or 16.
    #[serde(default = "default_png_bits")]
    pub png_bits: Spanned<i64>,
    #[serde(default)]
    pub exr_compression: ExrCompression,
    #[serde(default)]
    pub view_transform: ViewTransform,
    /// Depth and object-mask PNGs beside each frame, for datasets.
    #[serde(default)]
    pub dataset_passes: bool,
}

impl Default for OutputTable {
    fn default() -> Self {
        OutputTable {
            directory: default_directory(),
            format: ImageFormat::default(),
            pattern: default_pattern(),
            png_bits: default_png_bits(),
            exr_compression: ExrCompression::default(),
            view_transform: ViewTransform::default(),
            dataset_passes: false,
        }
    }
}

// Arrays are read as lists of any length, so that a wrong length gets the
// same message as any other bad value (a fixed-size array would silently
// drop extra numbers).

// Defaults not spanned in the file get an empty span at 0; they are valid by
// construction, so no error ever points at them.
fn default_png_bits() -> Spanned<i64> {
    unspanned(8)
}
fn unspanned<T>(v: T) -> Spanned<T> {
    Spanned::new(0..0, v)
}
fn yes() -> bool {
    true
}
fn zero() -> Spanned<f64> {
    unspanned(0.0)
}
fn whole_turn() -> Spanned<f64> {
    unspanned(360.0)
}
fn default_orbit_keyframes() -> Spanned<i64> {
    unspanned(8)
}
fn default_fov() -> Spanned<f64> {
    unspanned(40.0)
}
fn default_fps() -> Spanned<f64> {
    unspanned(DEFAULT_FPS)
}
fn default_frames() -> Spanned<i64> {
    unspanned(DEFAULT_FRAMES)
}
/// Film's and most video's rate.
pub const DEFAULT_FPS: f64 = 24.0;
/// Five seconds at [`DEFAULT_FPS`]: a full turntable turn at a pace a
/// viewer can follow.
pub const DEFAULT_FRAMES: i64 = 120;
fn default_width() -> Spanned<i64> {
    unspanned(640)
}
fn default_height() -> Spanned<i64> {
    unspanned(360)
}
fn default_samples() -> Spanned<i64> {
    unspanned(16)
}
fn default_background() -> Spanned<toml::Value> {
    unspanned(toml::Value::Array(
        [0.85, 0.87, 0.9].map(toml::Value::Float).into_iter().collect(),
    ))
}
fn default_sky() -> Spanned<Vec<f64>> {
    unspanned(vec![0.45, 0.5, 0.55])
}
fn default_ground_color() -> Spanned<Vec<f64>> {
    unspanned(vec![0.8, 0.8, 0.8])
}
fn white() -> Spanned<Vec<f64>> {
    unspanned(vec![1.0, 1.0, 1.0])
}
fn default_intensity() -> Spanned<f64> {
    unspanned(2.5)
}
fn default_light_angle() -> Spanned<f64> {
    unspanned(4.0)
}
fn default_lights() -> Vec<LightTable> {
    vec![LightTable {
        direction: unspanned(vec![-0.5, 1.0, 0.6]),
        intensity: default_intensity(),
        color: white(),
        angle_deg: default_light_angle(),
    }]
}
fn default_directory() -> Spanned<String> {
    unspanned("out".into())
}
fn default_pattern() -> Spanned<String> {
    unspanned("frame_####".into())
}
