//! Render settings: what the renderer needs to know of a scene, validated by
//! [`crate::scene`].

use crate::render::camera::Intrinsics;
use serde::Serialize;

/// The largest image side accepted; beyond it a typo is more likely than intent.
pub const MAX_IMAGE_SIDE: i64 = 32768;
/// A directional light with a disc of some angular size.
#[derive(Clone, Debug, Serialize)]
pub struct Light {
    /// Unit vector from the scene towards the light.
    pub direction: [f32; 3],
    /// Linear RGB irradiance (colour × intensity).
    pub irradiance: [f32; 3],
    /// Angular radius of the light's disc in radians (0: hard shadows).
    #[serde(skip)]
    pub angular_radius: f32,
}

/// How a camera sample's shading is estimated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Estimator {
    /// From a cache of the view-independent shading, computed once per
    /// sequence with many rays per point and interpolated (`render::cache`).
    #[default]
    Cached,
    /// One ray per light and one sky ray per camera sample: unbiased, noisy
    /// at few samples, and the reference the cache is measured against.
    BruteForce,
}

/// How frames are rendered: the pinhole's image (size and field of view),
/// the samples, and the world around the mesh.
#[derive(Clone, Debug, Serialize)]
pub struct RenderSettings {
    /// Frame width in pixels.
    pub width: u32,
    /// Frame height in pixels.
    pub height: u32,
    /// Vertical field of view of the pinhole camera in radians. Records write
    /// it in degrees with the camera's settings, where files keep it.
    #[serde(skip)]
    pub fov_y: f64,
    /// Camera samples per pixel.
    pub samples: u32,
    /// Mixed into the sample patterns with the frame number: renders with
    /// different seeds have independent noise (0, the default, is left out
    /// of records so that they read as before seeds existed).
    #[serde(skip_serializing_if = "is_zero")]
    pub seed: u32,
    /// Linear RGB radiance of the uniform sky.
    pub sky: [f32; 3],
    /// Whether sky light is occluded (one sky ray per sample).
    pub ambient_occlusion: bool,
    /// Whether a ground plane under the mesh catches shadows.
    pub ground: bool,
    /// The ground's linear RGB albedo.
    pub ground_color: [f32; 3],
    /// Directional lights.
    pub lights: Vec<Light>,
    /// How the shading of camera samples is estimated.
    pub estimator: Estimator,
}

fn is_zero(v: &u32) -> bool {
    *v == 0
}

impl RenderSettings {
    /// The pinhole of these frames: the field of view at the frame size.
    pub fn intrinsics(&self) -> Intrinsics {
        Intrinsics::new(self.fov_y, self.width, self.height)
    }
}
