//! Per-frame camera poses: what `flyby path` exports and the render manifest
//! records.

use crate::mesh::Placement;
use crate::path::{CameraPath, CameraPose, Junction, OrbitDeviation, OrientationMode};
use crate::roll::PoseSample;
use crate::scene::Scene;
use serde::Serialize;

pub mod file;
pub use file::{CSV_HEADER, Convention, PoseDocument, PoseFileCause, PoseFileError, column, write_csv};

/// One frame's camera. Camera axes: `+X` image right, `+Y` image up, looking
/// along `−Z`; `world_from_camera` is row-major with those axes as columns.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct FramePose {
    /// The frame number.
    pub frame: usize,
    /// Curve parameter in [0, 1].
    pub t: f64,
    /// Seconds from the first frame: `frame / fps`.
    pub time_s: f64,
    /// Camera centre in world coordinates.
    pub position: [f64; 3],
    /// World-from-camera rotation as a unit quaternion `[w, x, y, z]`.
    pub orientation: [f64; 4],
    /// Row-major 3×3 world-from-camera rotation.
    pub world_from_camera: [[f64; 3]; 3],
    /// Distance from the camera to the object (the origin).
    pub distance: f64,
    /// Analytic spin `ω₁` of the camera's frame about the view axis,
    /// radians per unit t: zero up to rounding for the RMDF (see
    /// [`CameraPath::spin`] for the other modes).
    pub omega1: f64,
    /// The same for the Euler–Rodrigues frame, for comparison.
    pub omega1_erf: f64,
}

/// Facts about the whole path.
#[derive(Clone, Debug, Serialize)]
pub struct PathSummary {
    /// How the camera is turned about the view axis.
    pub orientation: OrientationMode,
    /// One entry per segment (keyframe `k` to `k + 1`).
    pub segments: Vec<SegmentSummary>,
    /// The kink of the direction of motion where segments meet.
    pub junctions: Vec<Junction>,
    /// Paths that met both end orientations of a two-keyframe path (0 when
    /// not solved for them).
    pub branches: usize,
    /// Closest approach of the camera to the object.
    pub closest_approach: Approach,
    /// Length of the camera's path.
    pub length: f64,
    /// Whether the path ends where it starts.
    pub closed: bool,
    /// For a closed path: the roll of the last frame against the first,
    /// degrees (for `rmdf`, the solid angle the view direction encloses).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub net_roll_deg: Option<f64>,
    /// For an orbit: how far the path strays from the intended one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub orbit_deviation: Option<OrbitDeviation>,
}

/// A segment of the path, as the solver chose it.
#[derive(Clone, Debug, Serialize)]
pub struct SegmentSummary {
    /// The free angles `[φ₀, φ₁, φ₂]` in degrees.
    pub phi_deg: [f64; 3],
    /// The shape angle `φ₁ − φ₀` in degrees (the scene's `camera.shape_deg`).
    pub shape_deg: f64,
}

/// Where the path comes nearest the object.
#[derive(Clone, Debug, Serialize)]
pub struct Approach {
    /// The curve parameter there.
    pub t: f64,
    /// The distance there.
    pub distance: f64,
}

/// The poses of every frame of the scene.
pub fn frame_poses(scene: &Scene, path: &CameraPath) -> Vec<FramePose> {
    frame_poses_of(scene, path, 0..scene.camera.frames)
}

/// The poses of the frames in `range`, at a cost that follows the range.
pub fn frame_poses_of(scene: &Scene, path: &CameraPath, range: std::ops::Range<usize>) -> Vec<FramePose> {
    let fps = scene.camera.fps;
    frame_samples_of(scene, path, range)
        .iter()
        .map(|s| FramePose::new(s, fps))
        .collect()
}

/// A frame's camera as the program uses it; [`FramePose`] is its exported
/// form.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameSample {
    /// The frame number.
    pub frame: usize,
    /// Curve parameter in [0, 1].
    pub t: f64,
    /// The camera.
    pub pose: CameraPose,
    /// The camera frame's analytic spin about the view axis, radians per unit t.
    pub omega1: f64,
    /// The same for the Euler–Rodrigues frame.
    pub omega1_erf: f64,
}

/// The cameras of the frames in `range`, at a cost that follows the range.
pub fn frame_samples_of(scene: &Scene, path: &CameraPath, range: std::ops::Range<usize>) -> Vec<FrameSample> {
    let cam = &scene.camera;
    let ts = path.frame_params_of(cam.frames, range.clone(), cam.spacing, cam.ease);
    range
        .zip(ts)
        .map(|(frame, t)| FrameSample {
            frame,
            t,
            pose: path.pose(t),
            omega1: path.spin(t),
            omega1_erf: path.erf_spin(t),
        })
        .collect()
}

/// The poses of at most `n` frames spread evenly over the whole sequence
/// (first and last included; every frame when there are no more): what
/// per-sequence work plans from, the same whichever frames a run renders.
pub fn spread_poses(scene: &Scene, path: &CameraPath, n: usize) -> Vec<CameraPose> {
    let cam = &scene.camera;
    let ts = path.frame_params_of(cam.frames, 0..cam.frames, cam.spacing, cam.ease);
    let last = cam.frames.saturating_sub(1);
    let k = n.max(2);
    let picks: Vec<usize> = if cam.frames <= k {
        (0..cam.frames).collect()
    } else {
        (0..k).map(|i| i * last / (k - 1)).collect()
    };
    picks.into_iter().map(|f| path.pose(ts[f])).collect()
}

impl FramePose {
    /// The exported form of a frame's camera, at `fps` frames per second.
    pub fn new(s: &FrameSample, fps: f64) -> FramePose {
        let m = s.pose.world_from_camera();
        let q = s.pose.orientation;
        FramePose {
            frame: s.frame,
            t: s.t,
            time_s: s.frame as f64 / fps,
            position: s.pose.position.to_array(),
            orientation: [q.w, q.x, q.y, q.z],
            world_from_camera: [0, 1, 2].map(|r| m.row(r).to_array()),
            distance: s.pose.position.length(),
            omega1: s.omega1,
            omega1_erf: s.omega1_erf,
        }
    }
}

impl From<&FrameSample> for PoseSample {
    fn from(s: &FrameSample) -> PoseSample {
        PoseSample {
            frame: s.frame,
            pose: s.pose,
            omega1: Some(s.omega1),
        }
    }
}

/// The facts of `path` as solved for `scene`.
pub fn summary(scene: &Scene, path: &CameraPath) -> PathSummary {
    let (t, distance) = path.closest_approach();
    let closed = path.is_closed();
    PathSummary {
        orientation: path.mode,
        segments: path
            .segments
            .iter()
            .map(|s| SegmentSummary {
                phi_deg: s.phi.map(f64::to_degrees),
                shape_deg: (s.phi[1] - s.phi[0]).to_degrees(),
            })
            .collect(),
        junctions: path.junctions(),
        branches: path.branches,
        closest_approach: Approach { t, distance },
        length: path.length(),
        closed,
        net_roll_deg: closed.then(|| path.net_roll().to_degrees()),
        orbit_deviation: scene.camera.orbit.map(|o| o.deviation(path)),
    }
}

/// The conventions of flyby's numbers, as data, for tools that read them.
#[derive(Debug, Serialize)]
pub struct Conventions {
    /// Coordinate system handedness of world and camera.
    pub handedness: &'static str,
    /// The world's up axis.
    pub world_up: &'static str,
    /// The camera axis that is image right.
    pub camera_right: &'static str,
    /// The camera axis that is image up.
    pub camera_up: &'static str,
    /// The camera axis it looks along.
    pub camera_forward: &'static str,
    /// The rotation that `orientation` and `world_from_camera` hold.
    pub rotation: &'static str,
    /// The order of a quaternion's components.
    pub quaternion_order: &'static str,
    /// How a matrix is laid out.
    pub matrix_layout: &'static str,
    /// Image coordinates of `intrinsics`.
    pub image_origin: &'static str,
    /// Where a pixel's centre is.
    pub pixel_centres: &'static str,
    /// `time_s` of a frame.
    pub frame_time: &'static str,
    /// `placement`: OBJ coordinates to world coordinates.
    pub placement: &'static str,
    /// The unit of angles.
    pub angles: &'static str,
    /// What `omega1` measures.
    pub omega1: &'static str,
    /// The unit of lengths.
    pub length_unit: &'static str,
}

/// flyby's conventions (see the crate documentation).
pub const CONVENTIONS: Conventions = Conventions {
    handedness: "right",
    world_up: "+Y",
    camera_right: "+X",
    camera_up: "+Y",
    camera_forward: "-Z",
    rotation: "world_from_camera",
    quaternion_order: "[w, x, y, z]",
    matrix_layout: "row-major 3x3; its columns are the camera's +X, +Y, +Z in world coordinates",
    image_origin: "top-left, x right, y down, in pixels",
    pixel_centres: "pixel (i, j) covers [i, i+1) x [j, j+1); its centre is (i + 0.5, j + 0.5)",
    frame_time: "time_s = frame / fps; frame 0 at 0 s",
    placement: "world = (up(obj) - centre) * scale, up turning placement.up (y when absent) to +Y",
    angles: "radians unless the name ends in _deg",
    omega1: "radians per unit t",
    length_unit: "scene units, as the OBJ file after placement; exports state 1 unit = 1 m",
};

impl<'a> PoseDocument<'a> {
    /// The pose document of `scene` along `path`, its mesh placed by `placement`.
    pub fn new(scene: &'a Scene, path: &CameraPath, placement: Placement) -> Self {
        PoseDocument {
            flyby_version: env!("CARGO_PKG_VERSION"),
            scene: scene.file.display().to_string(),
            conventions: &CONVENTIONS,
            camera: scene.camera_record(),
            intrinsics: scene.intrinsics(),
            placement,
            path: summary(scene, path),
            poses: frame_poses(scene, path),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_has_the_columns_readers_look_for() {
        let header: Vec<&str> = CSV_HEADER.split(',').collect();
        let at = |name: &str| {
            header
                .iter()
                .position(|&h| h == name)
                .unwrap_or_else(|| panic!("{name}"))
        };
        at(column::FRAME);
        at(column::OMEGA1);
        // Position, quaternion and matrix each in one run, in their order.
        for run in [&column::POSITION[..], &column::QUATERNION, &column::MATRIX] {
            let first = at(run[0]);
            assert_eq!(&header[first..first + run.len()], run);
        }
    }
}
