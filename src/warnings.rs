//! What a person would not have meant by a path, with frame numbers and
//! figures: the camera under the ground, past its keyframes' elevations or
//! azimuths (behind the object as they place it), inside the mesh's
//! bounding sphere, or so close that the object leaves the frame.
//! `render` and `path` print these; none stops them.

use crate::path::{CameraPath, Excursion, OrientationMode};
use crate::poses::FrameSample;
use crate::render::camera::Intrinsics;
use glam::DVec3;
use rayon::prelude::*;

/// How far the path may stray from its keyframes before a warning (degrees):
/// the bound the planned paths keep, with room for the rounding of
/// keyframes typed by hand.
pub const EXCURSION_WARN_DEG: f64 = 2.0;

/// What the warnings need of the mesh, placed.
pub struct MeshFacts<'a> {
    /// The largest distance of a vertex from the origin.
    pub radius: f64,
    /// The ground plane's height, where the render has one.
    pub ground_y: Option<f64>,
    /// The vertices (the object leaves the frame when one projects outside).
    pub vertices: &'a [DVec3],
}

/// `[1,2,3,7]` as `"1..=3, 7"`.
pub fn compress_ranges(v: &[usize]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < v.len() {
        let mut j = i;
        while j + 1 < v.len() && v[j + 1] == v[j] + 1 {
            j += 1;
        }
        out.push(if j > i {
            format!("{}..={}", v[i], v[j])
        } else {
            v[i].to_string()
        });
        i = j + 1;
    }
    out.join(", ")
}

/// The frame nearest to path parameter `t`.
fn frame_at(samples: &[FrameSample], t: f64) -> usize {
    samples
        .iter()
        .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
        .map_or(0, |s| s.frame)
}

/// Every warning for `samples` (the frames to render) along `path`.
pub fn path_warnings(
    path: &CameraPath,
    samples: &[FrameSample],
    mesh: &MeshFacts,
    intrinsics: &Intrinsics,
) -> Vec<String> {
    let mut out = Vec::new();
    if samples.is_empty() {
        return out;
    }
    let x: Excursion = path.excursion();
    let hint = match path.mode {
        OrientationMode::ZeroSpin => {
            "; camera.orientation = \"rmdf\" (the default) keeps the path where the keyframes are, spreading the roll they need"
        }
        _ => "; add a keyframe there",
    };
    if x.elevation_excess_deg > EXCURSION_WARN_DEG {
        out.push(format!(
            "the path leaves the keyframes' elevations by {:.1}° (near frame {}){hint}",
            x.elevation_excess_deg,
            frame_at(samples, x.elevation_excess_t)
        ));
    }
    if x.azimuth_overshoot_deg > EXCURSION_WARN_DEG {
        out.push(format!(
            "the path swings {:.1}° past the azimuths its keyframes span, behind the object as they place it (near frame {}){hint}",
            x.azimuth_overshoot_deg,
            frame_at(samples, x.azimuth_overshoot_t)
        ));
    }
    if let Some(ground) = mesh.ground_y {
        let below: Vec<&FrameSample> = samples.iter().filter(|s| s.pose.position.y < ground).collect();
        if let Some(low) = below
            .iter()
            .min_by(|a, b| a.pose.position.y.total_cmp(&b.pose.position.y))
        {
            out.push(format!(
                "the camera is below the ground plane (y = {ground:.3}) in frames {} (lowest y = {:.3} at frame {}); \
                 raise the keyframes or set render.ground = false",
                compress_ranges(&below.iter().map(|s| s.frame).collect::<Vec<_>>()),
                low.pose.position.y,
                low.frame
            ));
        }
    }
    let inside: Vec<&FrameSample> = samples
        .iter()
        .filter(|s| s.pose.position.length() < mesh.radius)
        .collect();
    if let Some(near) = inside
        .iter()
        .min_by(|a, b| a.pose.position.length().total_cmp(&b.pose.position.length()))
    {
        out.push(format!(
            "the camera is inside the mesh's bounding sphere (radius {:.3}) in frames {} (nearest {:.3} at frame {}); parts of the mesh may be behind it or clipped",
            mesh.radius,
            compress_ranges(&inside.iter().map(|s| s.frame).collect::<Vec<_>>()),
            near.pose.position.length(),
            near.frame
        ));
    }
    let cropped: Vec<(usize, f64)> = samples
        .par_iter()
        .filter_map(|s| {
            let over = outside_angle_deg(s, mesh.vertices, intrinsics);
            (over > 0.0).then_some((s.frame, over))
        })
        .collect();
    if let Some(worst) = cropped.iter().max_by(|a, b| a.1.total_cmp(&b.1)) {
        out.push(format!(
            "the object leaves the frame in frames {} (by up to {:.1}° beyond the edge of the view, at frame {}); \
             move the keyframes out or widen camera.fov_y_deg",
            compress_ranges(&cropped.iter().map(|c| c.0).collect::<Vec<_>>()),
            worst.1,
            worst.0
        ));
    }
    out
}

/// How far the mesh reaches beyond the image's edges, as the largest angle
/// (degrees, seen from the camera: horizontally or vertically in front of
/// it, from the view axis behind it) by which a vertex lies outside the
/// field of view; 0 inside. An angle stays
/// meaningful where a distance in the image plane does not: a vertex near
/// the camera's plane projects thousands of frame widths away, one behind
/// it nowhere.
fn outside_angle_deg(s: &FrameSample, vertices: &[DVec3], k: &Intrinsics) -> f64 {
    let m = s.pose.world_from_camera().transpose();
    let (w, h) = (f64::from(k.width), f64::from(k.height));
    // The edges' angles from the view axis: right, left, top, bottom.
    let (right, left) = ((w - k.cx).atan2(k.fx), -k.cx.atan2(k.fx));
    let (top, bottom) = (k.cy.atan2(k.fy), -(h - k.cy).atan2(k.fy));
    vertices.iter().fold(0.0, |worst: f64, v| {
        let c = m * (*v - s.pose.position);
        let over = if c.z < 0.0 {
            let (ax, ay) = (c.x.atan2(-c.z), c.y.atan2(-c.z));
            (ax - right).max(left - ax).max(ay - top).max(bottom - ay)
        } else {
            // Behind the camera (or in its plane): the angle from the view
            // axis past the edge that the vertex's direction crosses.
            let edge_x = if c.x >= 0.0 { right } else { -left };
            let edge_y = if c.y >= 0.0 { top } else { -bottom };
            let edge = if c.x.abs() * edge_y.tan() >= c.y.abs() * edge_x.tan() {
                edge_x
            } else {
                edge_y
            };
            c.x.hypot(c.y).atan2(-c.z) - edge
        };
        worst.max(over.to_degrees())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::CameraPose;

    /// A camera at the origin looking along −Z with a 90° × 90° view.
    fn square_view() -> (FrameSample, Intrinsics) {
        let pose = CameraPose {
            position: DVec3::ZERO,
            orientation: glam::DQuat::IDENTITY,
        };
        let s = FrameSample {
            frame: 0,
            t: 0.0,
            pose,
            omega1: 0.0,
            omega1_erf: 0.0,
        };
        (s, Intrinsics::new(90f64.to_radians(), 100, 100))
    }

    #[test]
    fn the_crop_is_an_angle_beyond_the_view_whatever_the_depth() {
        let (s, k) = square_view();
        let at = |deg: f64| DVec3::new(deg.to_radians().tan(), 0.0, -1.0);
        assert_eq!(outside_angle_deg(&s, &[at(30.0), at(-44.0)], &k), 0.0);
        let over = outside_angle_deg(&s, &[at(30.0), at(60.0)], &k);
        assert!((over - 15.0).abs() < 1e-9, "{over}");
        // Beside the camera, where its projection is 10⁶ frame widths out:
        // 45° past the view's 45° edge, not a share of millions.
        let beside = outside_angle_deg(&s, &[DVec3::new(1.0, 0.0, -1e-6)], &k);
        assert!((beside - 45.0).abs() < 1e-3, "{beside}");
        // Behind it, 135° from the view axis: 90° past the top edge; right
        // behind, 135° past every edge.
        let behind = outside_angle_deg(&s, &[DVec3::new(0.0, 1.0, 1.0)], &k);
        assert!((behind - 90.0).abs() < 1e-9, "{behind}");
        let right_behind = outside_angle_deg(&s, &[DVec3::new(0.0, 0.0, 1.0)], &k);
        assert!((right_behind - 135.0).abs() < 1e-9, "{right_behind}");
    }

    #[test]
    fn ranges_compress() {
        assert_eq!(compress_ranges(&[1, 2, 3, 7, 9, 10]), "1..=3, 7, 9..=10");
        assert_eq!(compress_ranges(&[]), "");
    }
}
