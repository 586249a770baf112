//! The rendered image agrees with the camera model: analytic spheres land
//! where the pinhole projection says, with the size it says.

use flyby::mesh::Mesh;
use flyby::path::{CameraPath, CameraPose, Distance, KeyframePair, Orientation, PathSpec, level_frame};
use flyby::render::{Light, RenderSettings, Renderer};
use glam::{DQuat, DVec3};
use std::collections::HashMap;
use std::path::Path;

/// The measured centre and radius may differ from the projection by this
/// many pixels: sub-pixel, as the issue asks "to a pixel".
const PIXEL_TOL: f64 = 0.5;

/// An icosphere OBJ (subdivided icosahedron) of `radius` around `centre`.
pub(crate) fn icosphere(centre: DVec3, radius: f64, levels: usize) -> String {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<DVec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|a| DVec3::from_array(*a).normalize())
    .collect();
    let mut f: Vec<[usize; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid = HashMap::new();
        let mut m = |a: usize, b: usize, v: &mut Vec<DVec3>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push(((v[a] + v[b]) / 2.0).normalize());
                v.len() - 1
            })
        };
        f = f
            .iter()
            .flat_map(|&[a, b, c]| {
                let (ab, bc, ca) = (m(a, b, &mut v), m(b, c, &mut v), m(c, a, &mut v));
                [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
            })
            .collect();
    }
    let mut s = String::new();
    for p in &v {
        let q = centre + *p * radius;
        s += &format!("v {} {} {}\n", q.x, q.y, q.z);
    }
    for t in &f {
        s += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}

fn settings(fov_y: f64) -> RenderSettings {
    RenderSettings {
        width: 160,
        height: 90,
        fov_y,
        samples: 16,
        seed: 0,
        sky: [0.5; 3],
        ambient_occlusion: false,
        ground: false,
        ground_color: [0.8; 3],
        lights: vec![Light {
            direction: [0.0, 1.0, 0.0],
            irradiance: [1.0; 3],
            angular_radius: 0.0,
        }],
        estimator: Default::default(),
    }
}

/// Alpha-weighted centroid and area-equivalent radius of the coverage.
fn silhouette(mesh_obj: &str, pose: CameraPose, fov: f64) -> ((f64, f64), f64, Renderer) {
    let (mesh, _) = Mesh::from_obj_text(Path::new("sphere.obj"), mesh_obj, |_| {
        Err(std::io::ErrorKind::NotFound.into())
    })
    .unwrap();
    let r = Renderer::new(mesh, settings(fov));
    let (img, _) = r.render(0, pose);
    let (mut sum, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for (i, p) in img.rgba.iter().enumerate() {
        let a = f64::from(p[3]);
        let (x, y) = ((i % 160) as f64 + 0.5, (i / 160) as f64 + 0.5);
        sum += a;
        sx += a * x;
        sy += a * y;
    }
    ((sx / sum, sy / sum), (sum / std::f64::consts::PI).sqrt(), r)
}

fn level_pose(position: DVec3) -> CameraPose {
    let f = level_frame(position.normalize()).unwrap();
    CameraPose::from_frame_rotation(position, DQuat::from_mat3(&f.to_mat3()))
}

#[test]
fn centred_sphere_has_the_projected_size() {
    let fov = 40f64.to_radians();
    for position in [DVec3::new(0.0, 0.0, 4.0), DVec3::new(2.0, 1.5, -2.5)] {
        let ((cx, cy), r, _) = silhouette(&icosphere(DVec3::ZERO, 1.0, 4), level_pose(position), fov);
        let expected = (1.0 / position.length()).asin().tan() / (fov / 2.0).tan() * 45.0;
        assert!(
            (cx - 80.0).abs() < PIXEL_TOL && (cy - 45.0).abs() < PIXEL_TOL,
            "centre ({cx}, {cy})"
        );
        assert!(
            (r - expected).abs() < PIXEL_TOL,
            "radius {r} px, projection says {expected}"
        );
    }
}

#[test]
fn off_centre_sphere_lands_where_the_solver_pose_projects_it() {
    let centre = DVec3::new(0.6, 0.25, -0.3);
    let k = KeyframePair {
        start: DVec3::new(-3.0, 0.7, 2.5),
        end: DVec3::new(3.0, 1.2, 2.5),
        start_orientation: Orientation::LEVEL,
        end_orientation: Orientation::Roll(25f64.to_radians()),
        shape: None,
        branch: Default::default(),
    };
    let path = CameraPath::new(&PathSpec::Keyframes(k), Distance::Curve).unwrap();
    for t in [0.0, 0.4, 1.0] {
        let pose = path.pose(t);
        let ((cx, cy), _, renderer) = silhouette(&icosphere(centre, 0.1, 3), pose, 40f64.to_radians());
        let (px, py) = renderer.camera(pose).project(centre).unwrap();
        assert!(
            (cx - px).abs() < PIXEL_TOL && (cy - py).abs() < PIXEL_TOL,
            "t = {t}: rendered ({cx}, {cy}), projected ({px}, {py})"
        );
    }
}

#[test]
fn positive_roll_turns_the_image_clockwise() {
    // From +Z, world up projects straight up when level; rolled by +30° it
    // leans to the right, i.e. the image content turned clockwise by 30°.
    let k = KeyframePair {
        start: DVec3::new(0.0, 0.0, 4.0),
        end: DVec3::new(4.0, 0.0, 0.0),
        start_orientation: Orientation::Roll(30f64.to_radians()),
        end_orientation: Orientation::Free,
        shape: None,
        branch: Default::default(),
    };
    let path = CameraPath::new(&PathSpec::Keyframes(k), Distance::Curve).unwrap();
    let (mesh, _) = Mesh::from_obj_text(Path::new("s.obj"), &icosphere(DVec3::ZERO, 0.1, 1), |_| {
        Err(std::io::ErrorKind::NotFound.into())
    })
    .unwrap();
    let cam = Renderer::new(mesh, settings(40f64.to_radians())).camera(path.pose(0.0));
    let (x, y) = cam.project(DVec3::new(0.0, 1.0, 0.0)).unwrap();
    let angle = (x - 80.0).atan2(45.0 - y).to_degrees();
    assert!(
        (angle - 30.0).abs() < 1e-6,
        "world up at {angle}° clockwise from image up"
    );
}
