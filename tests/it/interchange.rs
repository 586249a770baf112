//! `flyby export`: the glTF and USD files are read back and every frame's
//! camera compared with `flyby path`'s poses; the Khronos validator and
//! Pixar's USD library check them where they are installed.

use crate::common;

use common::{bunny, f64s, files, flyby, poses_json, repo, skipped, stderr, tiny_scene, write};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// glTF stores f32: a pose's numbers (of size ≤ 4 here) keep about 1e-7.
const GLTF_TOLERANCE: f64 = 1e-6;

const FRAMES: usize = 12;

/// A scene with two lights, 12 frames at 30 fps, and its poses.json.
fn scene_and_poses(dir: &Path) -> (PathBuf, Value) {
    let text = tiny_scene(&bunny(), FRAMES, "", "").replace(
        "[render]",
        "[render]\nlight = [{ direction = [0.5, 1.0, 0.7], intensity = 3.0 }, \
         { direction = [-1.0, 0.2, 0.0], color = [1.0, 0.5, 0.25], intensity = 0.5, angle_deg = 2 }]",
    );
    let text = text.replace("frames = 12", "frames = 12\nfps = 30");
    let scene = write(dir, "s.toml", &text);
    let poses = poses_json(&scene, &dir.join("poses.json"));
    (scene, poses)
}

fn export(scene: &Path, flag: &str, file: &Path) {
    let o = flyby(&["export", scene.to_str().unwrap(), flag, file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o), format!("wrote {}\n", file.display()));
}

fn close(a: &[f64], b: &[f64], tolerance: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tolerance)
}

/// The `[x, y, z, w]` rotation equals flyby's `[w, x, y, z]` up to sign.
fn same_rotation(xyzw: &[f64], wxyz: &[f64]) -> bool {
    let q = [xyzw[3], xyzw[0], xyzw[1], xyzw[2]];
    close(&q, wxyz, GLTF_TOLERANCE) || close(&q.map(|x| -x), wxyz, GLTF_TOLERANCE)
}

/// The first vertex of the first face in the bunny's OBJ text: the export
/// numbers vertices in order of first use, so it is vertex 0.
fn first_used_vertex() -> [f64; 3] {
    let text = std::fs::read_to_string(bunny()).unwrap();
    let vertices: Vec<&str> = text.lines().filter(|l| l.starts_with("v ")).collect();
    let face = text.lines().find(|l| l.starts_with("f ")).unwrap();
    let first: usize = face.split_whitespace().nth(1).unwrap().parse().unwrap();
    let xyz: Vec<f64> = vertices[first - 1]
        .split_whitespace()
        .skip(1)
        .map(|x| x.parse().unwrap())
        .collect();
    [xyz[0], xyz[1], xyz[2]]
}

#[test]
fn gltf_export_holds_flyby_camera_mesh_and_lights() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, doc) = scene_and_poses(dir.path());
    let glb = dir.path().join("s.glb");
    export(&scene, "--gltf", &glb);
    let bytes = std::fs::read(&glb).unwrap();
    let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
    let blob = gltf.blob.as_deref().unwrap();
    let poses = doc["poses"].as_array().unwrap();
    assert_eq!(poses.len(), FRAMES);

    // The camera: lens and clipping.
    let cam_node = gltf.nodes().find(|n| n.camera().is_some()).unwrap();
    let camera = cam_node.camera().unwrap();
    let gltf::camera::Projection::Perspective(p) = camera.projection() else {
        panic!("a perspective camera")
    };
    assert_eq!(p.yfov(), 40f32.to_radians());
    assert_eq!(p.aspect_ratio(), Some(64.0 / 36.0));
    let (znear, zfar) = (f64::from(p.znear()), f64::from(p.zfar().unwrap()));
    for pose in poses {
        let d = pose["distance"].as_f64().unwrap();
        assert!(znear < d - 1.0 && d + 1.0 < zfar, "clip {znear}..{zfar}, distance {d}");
    }

    // Its animation: one LINEAR key per frame at frame / fps, on flyby's poses.
    let anim = gltf.animations().next().unwrap();
    let mut channels = 0;
    for ch in anim.channels() {
        assert_eq!(ch.target().node().index(), cam_node.index());
        assert_eq!(ch.sampler().interpolation(), gltf::animation::Interpolation::Linear);
        let reader = ch.reader(|_| Some(blob));
        let times: Vec<f32> = reader.read_inputs().unwrap().collect();
        let want: Vec<f32> = (0..FRAMES).map(|f| (f as f64 / 30.0) as f32).collect();
        assert_eq!(times, want);
        match reader.read_outputs().unwrap() {
            gltf::animation::util::ReadOutputs::Translations(t) => {
                for (got, pose) in t.zip(poses) {
                    let got = got.map(f64::from);
                    assert!(close(&got, &f64s(&pose["position"]), GLTF_TOLERANCE), "{got:?}");
                }
                channels += 1;
            }
            gltf::animation::util::ReadOutputs::Rotations(r) => {
                let mut previous: Option<[f32; 4]> = None;
                for (got, pose) in r.into_f32().zip(poses) {
                    let q = got.map(f64::from);
                    assert!(same_rotation(&q, &f64s(&pose["orientation"])), "{q:?}");
                    // Consecutive keys on one side, so slerp goes the short way.
                    if let Some(prev) = previous {
                        assert!(prev.iter().zip(&got).map(|(a, b)| a * b).sum::<f32>() > 0.0);
                    }
                    previous = Some(got);
                }
                channels += 1;
            }
            _ => panic!("only translation and rotation"),
        }
    }
    assert_eq!(channels, 2);
    let (t, r, _) = cam_node.transform().decomposed();
    assert!(close(&t.map(f64::from), &f64s(&poses[0]["position"]), GLTF_TOLERANCE));
    assert!(same_rotation(&r.map(f64::from), &f64s(&poses[0]["orientation"])));

    // The mesh as flyby places it: the placement in poses.json maps the
    // OBJ's vertex onto the glTF's.
    let mesh = gltf.meshes().next().unwrap();
    let prim = mesh.primitives().next().unwrap();
    let reader = prim.reader(|_| Some(blob));
    let positions: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
    assert_eq!(positions.len(), 1839);
    assert_eq!(reader.read_indices().unwrap().into_u32().count(), 3 * 3674);
    let placement = &doc["placement"];
    let (centre, scale) = (f64s(&placement["centre"]), placement["scale"].as_f64().unwrap());
    let obj = first_used_vertex();
    let world: Vec<f64> = (0..3).map(|k| (obj[k] - centre[k]) * scale).collect();
    assert!(
        close(&world, &positions[0].map(f64::from), 1e-6),
        "{world:?} vs {:?}",
        positions[0]
    );
    let radius = positions
        .iter()
        .map(|p| glam::Vec3::from(*p).length())
        .fold(0.0, f32::max);
    assert!((radius - 1.0).abs() < 1e-6, "{radius}");
    let normals: Vec<[f32; 3]> = reader.read_normals().unwrap().collect();
    assert!(
        normals
            .iter()
            .all(|n| (glam::Vec3::from(*n).length() - 1.0).abs() < 1e-5)
    );
    let pbr = prim.material().pbr_metallic_roughness();
    assert_eq!(pbr.base_color_factor(), [0.8, 0.8, 0.8, 1.0]);
    assert_eq!((pbr.metallic_factor(), pbr.roughness_factor()), (0.0, 1.0));

    // The lights: directional, pointing away from where the scene says the
    // light is, with flyby's irradiance at 683 lx per unit.
    let lights: Vec<_> = gltf.nodes().filter_map(|n| n.light().map(|l| (n.clone(), l))).collect();
    assert_eq!(lights.len(), 2);
    for ((node, light), (towards, irradiance, color)) in lights.iter().zip([
        ([0.5, 1.0, 0.7], 3.0, [1.0, 1.0, 1.0]),
        ([-1.0, 0.2, 0.0], 0.5, [1.0, 0.5, 0.25]),
    ]) {
        assert!(matches!(light.kind(), gltf::khr_lights_punctual::Kind::Directional));
        assert_eq!(light.intensity(), irradiance * 683.0);
        assert_eq!(light.color(), color);
        let q = glam::Quat::from_array(node.transform().decomposed().1);
        let travel = q * glam::Vec3::NEG_Z;
        assert!(
            (travel + glam::Vec3::from(towards).normalize()).length() < 1e-6,
            "{travel}"
        );
    }

    // The .gltf holds the same document, with the buffer inline.
    let json_file = dir.path().join("s.gltf");
    export(&scene, "--gltf", &json_file);
    let text: Value = serde_json::from_slice(&std::fs::read(&json_file).unwrap()).unwrap();
    let uri = text["buffers"][0]["uri"].as_str().unwrap();
    let inline = uri.strip_prefix("data:application/octet-stream;base64,").unwrap();
    use base64::Engine;
    let decoded = base64::engine::general_purpose::STANDARD.decode(inline).unwrap();
    assert_eq!(&decoded[..], &blob[..decoded.len()]);
    let mut glb_json: Value = serde_json::from_slice(&gltf::binary::Glb::from_slice(&bytes).unwrap().json).unwrap();
    glb_json["buffers"][0]["uri"] = uri.into();
    assert_eq!(glb_json, text);
}

#[test]
fn meshes_of_several_albedos_keep_them_apart() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "m.mtl", "newmtl red\nKd 0.8 0.1 0.1\nnewmtl blue\nKd 0.1 0.2 0.9\n");
    let obj = write(
        d,
        "m.obj",
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 5 5 5\nusemtl red\nf 1 2 3\nusemtl blue\nf 1 3 4\nf 1 4 2\n",
    );
    let scene = write(d, "s.toml", &tiny_scene(&obj, 3, "", ""));
    let glb = d.join("m.glb");
    let usda = d.join("m.usda");
    export(&scene, "--gltf", &glb);
    export(&scene, "--usd", &usda);
    let bytes = std::fs::read(&glb).unwrap();
    let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
    let prims: Vec<_> = gltf.meshes().next().unwrap().primitives().collect();
    let colours: Vec<[f32; 4]> = prims
        .iter()
        .map(|p| p.material().pbr_metallic_roughness().base_color_factor())
        .collect();
    assert_eq!(colours, [[0.8, 0.1, 0.1, 1.0], [0.1, 0.2, 0.9, 1.0]]);
    let blob = gltf.blob.as_deref().unwrap();
    let counts: Vec<usize> = prims
        .iter()
        .map(|p| p.reader(|_| Some(blob)).read_indices().unwrap().into_u32().count())
        .collect();
    assert_eq!(counts, [3, 6]);
    // The OBJ reader gives each material its own corners (3 + 4, as flyby
    // renders them); vertex 5, used by no face, is not exported: every
    // point lies within the placed bounding radius of 1.
    let positions: Vec<[f32; 3]> = prims[0].reader(|_| Some(blob)).read_positions().unwrap().collect();
    assert_eq!(positions.len(), 7);
    assert!(positions.iter().all(|p| glam::Vec3::from(*p).length() <= 1.0 + 1e-6));
    let text = std::fs::read_to_string(&usda).unwrap();
    assert!(
        text.contains(
            "color3f[] primvars:displayColor = [(0.8, 0.1, 0.1), (0.1, 0.2, 0.9), (0.1, 0.2, 0.9)] (\n            interpolation = \"uniform\""
        ),
        "{text}"
    );
}

/// The numbers of every `N: ((…), (…), (…), (…)),` time sample.
fn usd_time_samples(text: &str) -> Vec<(usize, Vec<f64>)> {
    let start = text.find("matrix4d xformOp:transform.timeSamples = {").unwrap();
    let block = &text[start..];
    let block = &block[block.find('\n').unwrap() + 1..block.find("        }").unwrap()];
    block
        .lines()
        .map(|line| {
            let (frame, matrix) = line.trim().split_once(':').unwrap();
            let numbers = matrix
                .split(|c: char| "(), ".contains(c))
                .filter(|s| !s.is_empty())
                .map(|s| s.parse().unwrap())
                .collect();
            (frame.parse().unwrap(), numbers)
        })
        .collect()
}

#[test]
fn usd_export_holds_every_pose_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, doc) = scene_and_poses(dir.path());
    let usda = dir.path().join("s.usda");
    export(&scene, "--usd", &usda);
    let text = std::fs::read_to_string(&usda).unwrap();
    for line in [
        "    upAxis = \"Y\"",
        "    metersPerUnit = 1",
        "    timeCodesPerSecond = 30",
        "    framesPerSecond = 30",
        "    startTimeCode = 0",
        "    endTimeCode = 11",
        "        float focalLength = 50",
    ] {
        assert!(text.lines().any(|l| l == line), "no line {line:?}");
    }
    // USD's row-vector matrices: row r is column r of world_from_camera,
    // the last row the position; shortest round-trip numbers read back equal.
    let samples = usd_time_samples(&text);
    let poses = doc["poses"].as_array().unwrap();
    assert_eq!(samples.len(), poses.len());
    for ((frame, m), pose) in samples.iter().zip(poses) {
        assert_eq!(*frame as u64, pose["frame"].as_u64().unwrap());
        let r: Vec<Vec<f64>> = pose["world_from_camera"].as_array().unwrap().iter().map(f64s).collect();
        let p = f64s(&pose["position"]);
        let want: Vec<f64> = (0..3)
            .flat_map(|row| [r[0][row], r[1][row], r[2][row], 0.0])
            .chain([p[0], p[1], p[2], 1.0])
            .collect();
        assert_eq!(m, &want, "frame {frame}");
    }
    // The aperture gives the field of view.
    let aperture: f64 = text
        .lines()
        .find_map(|l| l.trim().strip_prefix("float verticalAperture = "))
        .unwrap()
        .parse()
        .unwrap();
    assert!((2.0 * (aperture / 100.0).atan()).to_degrees() - 40.0 < 1e-5);

    // Pixar's library, where it is installed.
    let Some(python) = common::python_with(
        "FLYBY_USD_PYTHON",
        "pxr.Usd",
        "interchange::usd_export_holds_every_pose_exactly",
        "the check with Pixar's library",
        "pip install usd-core",
    ) else {
        return;
    };
    let o = Command::new(&python)
        .arg(repo().join("tests/interchange/check_usd.py"))
        .arg(&usda)
        .arg(dir.path().join("poses.json"))
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", stderr(&o));
    // USD prints its warnings (a bad attribute, a broken op order) on stderr.
    assert_eq!(stderr(&o), "");
    assert!(out.contains("ok camera: 12 time codes"), "{out}");
}

#[test]
fn the_khronos_validator_accepts_both_gltf_forms() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, _) = scene_and_poses(dir.path());
    let files = [dir.path().join("s.glb"), dir.path().join("s.gltf")];
    for f in &files {
        export(&scene, "--gltf", f);
    }
    let found = Command::new("node")
        .args(["-e", "require.resolve('gltf-validator')"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        skipped(
            "interchange::the_khronos_validator_accepts_both_gltf_forms",
            "node cannot find gltf-validator (npm install gltf-validator, or set NODE_PATH)",
        );
        return;
    }
    let o = Command::new("node")
        .arg(repo().join("tests/interchange/validate_gltf.mjs"))
        .args(&files)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", stderr(&o));
    assert_eq!(
        out.matches(": 0 errors, 0 warnings, 0 infos, 0 hints").count(),
        2,
        "{out}"
    );
}

#[test]
fn export_names_its_files_and_refuses_formats_it_does_not_write() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = write(d, "shot.toml", &tiny_scene(&bunny(), 3, "", "directory = \"out\""));
    let s = scene.to_str().unwrap();
    let o = flyby(&["export", s]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(files(&d.join("out")), ["shot.glb", "shot.usda"]);
    for (flag, file, problem) in [
        ("--gltf", "a.obj", "name the file .glb (binary) or .gltf (JSON)"),
        ("--gltf", "a", "name the file .glb (binary) or .gltf (JSON)"),
        ("--usd", "a.usdc", "flyby writes USD as text; name the file .usda"),
        ("--usd", "a.glb", "name the file .usda"),
    ] {
        let target = d.join("new").join(file);
        // With a good second file, which is not written either.
        let (other_flag, other) = if flag == "--gltf" {
            ("--usd", "ok.usda")
        } else {
            ("--gltf", "ok.glb")
        };
        let other = d.join("new").join(other);
        let o = flyby(&[
            "export",
            s,
            other_flag,
            other.to_str().unwrap(),
            flag,
            target.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2));
        assert_eq!(stderr(&o), format!("error: {flag} {}: {problem}\n", target.display()));
        assert!(!d.join("new").exists(), "nothing written for {file}");
    }
    // "-" writes glTF JSON or USD text to standard output.
    let o = flyby(&["export", s, "--usd", "-"]);
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("#usda 1.0\n"));
    let o = flyby(&["export", s, "--gltf", "-"]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["asset"]["version"], "2.0");
}

#[test]
fn the_manifest_and_poses_json_agree_on_the_camera_model() {
    let dir = tempfile::tempdir().unwrap();
    let (scene, doc) = scene_and_poses(dir.path());
    let out = dir.path().join("frames");
    common::render_ok(&scene, &out, &["--frames", "0..1"]);
    let manifest: Value = serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["intrinsics"], doc["intrinsics"]);
    assert_eq!(manifest["mesh"]["placement"], doc["placement"]);
    assert_eq!(manifest["conventions"], doc["conventions"]);
    assert_eq!(manifest["frames"][0]["orientation"], doc["poses"][0]["orientation"]);
}
