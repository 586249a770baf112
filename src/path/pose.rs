//! Camera poses: where the camera is and how it is turned.

use glam::{DMat3, DQuat, DVec3};

/// The camera's pose. Camera axes follow the glTF/OpenGL convention: `+X` is
/// image right, `+Y` image up, and the camera looks along `−Z`.
/// In the frame of the path, `−Z = −e₁` (towards the object), `+X = e₂`,
/// `+Y = e₃`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraPose {
    /// Camera centre in world coordinates.
    pub position: DVec3,
    /// The world-from-camera rotation (unit quaternion).
    pub orientation: DQuat,
}

/// The rotation taking camera axes `(X, Y, Z)` to the frame's `(e₂, e₃, e₁)`
/// slots `(j, k, i)`: a third of a turn about `(1, 1, 1)`.
const CAMERA_FROM_FRAME_AXES: DQuat = DQuat::from_xyzw(0.5, 0.5, 0.5, 0.5);

impl CameraPose {
    /// The pose whose frame is the rotation `frame` applied to `(i, j, k)`:
    /// `e₁ = frame·i` points back from the object to the camera.
    pub fn from_frame_rotation(position: DVec3, frame: DQuat) -> CameraPose {
        CameraPose {
            position,
            orientation: frame * CAMERA_FROM_FRAME_AXES,
        }
    }

    /// Columns: image right, image up, back (opposite the view direction).
    pub fn world_from_camera(&self) -> DMat3 {
        DMat3::from_quat(self.orientation)
    }

    /// Image right in world coordinates.
    pub fn right(&self) -> DVec3 {
        self.orientation * DVec3::X
    }

    /// Image up in world coordinates.
    pub fn up(&self) -> DVec3 {
        self.orientation * DVec3::Y
    }

    /// The view direction in world coordinates.
    pub fn forward(&self) -> DVec3 {
        self.orientation * DVec3::NEG_Z
    }
}
