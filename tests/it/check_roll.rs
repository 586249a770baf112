//! `flyby check-roll` as a user runs it: scenes, pose files from flyby and
//! from other tools, planted spins, exit codes and bad input.

use crate::common;
use common::*;
use glam::{DQuat, DVec3};

/// An orbit scene around the bunny (no rendering needed for poses).
fn orbit_scene(orientation: &str, frames: usize) -> String {
    format!(
        r#"
[mesh]
path = "{mesh}"

[camera]
frames = {frames}
orientation = "{orientation}"

[camera.orbit]
radius = 4.0
elevation_deg = 30
keyframes = 6

[render]
width = 64
height = 36
samples = 4
"#,
        mesh = bunny().display()
    )
}

/// A look-at camera turning about +Y at elevation `e` (level horizon),
/// rolled by `roll(i)` degrees in frame `i`: as another tool would write it,
/// in CSV with the quaternion columns in its own order.
fn planted_csv(frames: usize, roll: impl Fn(usize) -> f64) -> String {
    let mut csv = String::from("# written by another tool\nframe,qx,qy,qz,qw,x,y,z,focal\n");
    for i in 0..frames {
        let azimuth = i as f64 * 0.05;
        let position = DQuat::from_rotation_y(azimuth) * DVec3::new(0.0, 0.0, 5.0);
        let orientation = DQuat::from_rotation_y(azimuth) * DQuat::from_rotation_z(roll(i).to_radians());
        let q = orientation;
        csv += &format!(
            "{i},{},{},{},{},{},{},{},35\n",
            q.x, q.y, q.z, q.w, position.x, position.y, position.z
        );
    }
    csv
}

fn json(out: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stdout)))
}

#[test]
fn a_planted_spin_is_found_and_fails_the_check() {
    let dir = tempfile::tempdir().unwrap();
    // Level for 10 frames, then 0.5° more roll per frame.
    let file = write(
        dir.path(),
        "poses.csv",
        &planted_csv(20, |i| if i < 10 { 0.0 } else { 0.5 * (i - 9) as f64 }),
    );
    let out = flyby(&["check-roll", file.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let r = json(&out);
    assert_eq!(r["source"], "poses");
    assert_eq!(r["ok"], false);
    let frames = r["frames"].as_array().unwrap();
    for (i, f) in frames.iter().enumerate() {
        let expected = if i >= 10 { 0.5 } else { 0.0 };
        assert!(
            (f["spin_deg"].as_f64().unwrap() - expected).abs() < 1e-9,
            "frame {i}: {f}"
        );
        let tilt = if i < 10 { 0.0 } else { 0.5 * (i - 9) as f64 };
        assert!((f["tilt_deg"].as_f64().unwrap() - tilt).abs() < 1e-9, "frame {i}: {f}");
        assert!(f["aim_error_deg"].as_f64().unwrap() < 1e-9);
    }
    let s = &r["summary"];
    assert!((s["max_abs_spin_deg"].as_f64().unwrap() - 0.5).abs() < 1e-9);
    assert!((s["total_spin_deg"].as_f64().unwrap() - 5.0).abs() < 1e-9);
    assert!((s["mean_abs_spin_deg"].as_f64().unwrap() - 5.0 / 19.0).abs() < 1e-9);
    assert_eq!(r["violations"][0]["measure"], "spin");
    let worst = r["violations"][0]["frame"].as_u64().unwrap();
    assert!((10..20).contains(&worst), "{worst}");
    // Within a looser threshold it passes, and the table says so.
    let out = flyby(&["check-roll", file.to_str().unwrap(), "--max-spin-deg", "0.6"]);
    assert_eq!(out.status.code(), Some(0));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("ok: within the thresholds"), "{table}");
    // A tilt limit catches the accumulated roll.
    let out = flyby(&[
        "check-roll",
        file.to_str().unwrap(),
        "--max-spin-deg",
        "1",
        "--max-tilt-deg",
        "2",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        table.contains("FAIL: tilt 5.000000° exceeds 2.000000° (worst at frame 19)"),
        "{table}"
    );
}

#[test]
fn opencv_poses_are_converted() {
    let dir = tempfile::tempdir().unwrap();
    // The same level cameras in OpenCV axes (+Y down, looking along +Z).
    let flip = DQuat::from_rotation_x(std::f64::consts::PI);
    let mut csv = String::from("x,y,z,r00,r01,r02,r10,r11,r12,r20,r21,r22\n");
    for i in 0..5 {
        let azimuth = i as f64 * 0.1;
        let p = DQuat::from_rotation_y(azimuth) * DVec3::new(0.0, 1.0, 5.0);
        let gl = DQuat::from_rotation_y(azimuth) * DQuat::from_rotation_x(-(1.0f64 / 5.0).atan());
        let m = glam::DMat3::from_quat(gl * flip);
        let r: Vec<String> = (0..3)
            .flat_map(|row| (0..3).map(move |c| m.row(row)[c].to_string()))
            .collect();
        csv += &format!("{},{},{},{}\n", p.x, p.y, p.z, r.join(","));
    }
    let file = write(dir.path(), "cv.csv", &csv);
    // Level cameras above the orbit's plane spin by Δλ·sin(elevation) =
    // 0.1 rad · sin(11.3°) = 1.12° per frame, which a 2° limit allows.
    let out = flyby(&[
        "check-roll",
        file.to_str().unwrap(),
        "--convention",
        "cv",
        "--json",
        "--max-spin-deg",
        "2",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stdout));
    let r = json(&out);
    assert!(r["summary"]["max_aim_error_deg"].as_f64().unwrap() < 1e-9);
    assert!(r["summary"]["max_abs_tilt_deg"].as_f64().unwrap() < 1e-9);
    // Read as if they were GL axes, they look away from the object.
    let r = json(&out);
    let spin = r["frames"][1]["spin_deg"].as_f64().unwrap();
    // Exactly: 2·atan(tan(Δλ/2)·sin e) between two level cameras.
    let expected = 2.0 * (0.05f64.tan() / 26f64.sqrt()).atan();
    assert!((spin - expected.to_degrees()).abs() < 1e-9, "{spin}");
    let out = flyby(&["check-roll", file.to_str().unwrap(), "--json", "--max-spin-deg", "2"]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(json(&out)["violations"][0]["measure"], "aim error");
}

#[test]
fn scenes_and_their_exported_poses_agree() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "orbit.toml", &orbit_scene("rmdf", 48));
    // An rmdf loop keeps its promise (no spin) but has a seam: the scene's
    // check judges the net roll unless told otherwise.
    let seam = flyby(&["check-roll", scene.to_str().unwrap()]);
    assert_eq!(seam.status.code(), Some(1));
    let text = String::from_utf8_lossy(&seam.stdout);
    assert!(text.contains("FAIL: net roll"), "{text}");
    let from_scene = flyby(&[
        "check-roll",
        scene.to_str().unwrap(),
        "--json",
        "--max-net-roll-deg",
        "360",
    ]);
    assert_eq!(from_scene.status.code(), Some(0), "{}", stderr(&from_scene));
    let out = flyby(&[
        "path",
        scene.to_str().unwrap(),
        "--output",
        dir.path().to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let a = json(&from_scene);
    for file in ["poses.csv", "poses.json"] {
        let out = flyby(&["check-roll", dir.path().join(file).to_str().unwrap(), "--json"]);
        assert_eq!(out.status.code(), Some(0), "{file}");
        let b = json(&out);
        assert_eq!(a["summary"], b["summary"], "{file}");
        // The scene's frames also carry the spin its path means.
        let mut frames = a["frames"].clone();
        for f in frames.as_array_mut().unwrap() {
            f.as_object_mut().unwrap().remove("intended_spin_deg");
        }
        assert_eq!(frames, b["frames"], "{file}");
    }
    // The rmdf loop: no spin, rolled at the end by the enclosed solid angle;
    // rmdf-closed: no seam, the same total as an even spin.
    // The analytic spin is zero; the twist between frames 7.5° apart is
    // not quite (second order in the step: each step's rotation also swings
    // the view axis), and falls as frames are added.
    let s = &a["summary"];
    assert!(
        a["frames"]
            .as_array()
            .unwrap()
            .iter()
            .all(|f| f["omega1"].as_f64().unwrap().abs() < 1e-12)
    );
    assert!(s["max_abs_spin_deg"].as_f64().unwrap() < 0.02, "{s}");
    let finer = write(dir.path(), "finer.toml", &orbit_scene("rmdf", 192));
    let fine = json(&flyby(&["check-roll", finer.to_str().unwrap(), "--json"]));
    let ratio = s["max_abs_spin_deg"].as_f64().unwrap() / fine["summary"]["max_abs_spin_deg"].as_f64().unwrap();
    assert!(ratio > 10.0, "4× the frames: spin {ratio}× smaller");
    let net = s["net_roll_deg"].as_f64().unwrap();
    assert!((net + 180.0).abs() < 0.5 || (net - 180.0).abs() < 0.5, "{s}");
    let closed = write(dir.path(), "closed.toml", &orbit_scene("rmdf-closed", 48));
    let out = flyby(&[
        "check-roll",
        closed.to_str().unwrap(),
        "--json",
        "--max-spin-deg",
        "5",
        "--max-net-roll-deg",
        "1e-9",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stdout));
    let s = &json(&out)["summary"];
    assert!(s["net_roll_deg"].as_f64().unwrap().abs() < 1e-9, "{s}");
    // The rmdf loop fails a net-roll limit.
    let out = flyby(&["check-roll", scene.to_str().unwrap(), "--max-net-roll-deg", "1"]);
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn bad_pose_files_are_errors_with_the_place() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "a.csv",
            "x,y,z,qw,qx,qy,qz\n1,2,3,1,0,0,0\n1,2,oops,1,0,0,0\n",
            "a.csv:3: column z: \"oops\" is not a finite number",
        ),
        (
            "b.csv",
            "x,y,z,w\n1,2,3,1\n",
            "b.csv:1: the header has neither qw, qx, qy, qz nor r00 … r22 (the world-from-camera rotation)",
        ),
        (
            "c.csv",
            "px,py,pz\n",
            "c.csv:1: the header has no columns x, y, z (the camera position)",
        ),
        (
            "d.csv",
            "x,y,z,qw,qx,qy,qz\n1,2,3,0,0,0,0\n",
            "d.csv:2: orientation quaternion [0.0, 0.0, 0.0, 0.0] has no direction (zero or not finite)",
        ),
        (
            "e.json",
            "{\"poses\": [{\"position\": [1, 2]}]}",
            "e.json: pose 0: invalid length 2, expected an array of length 3",
        ),
        ("f.txt", "", "f.txt: a pose file is .csv or .json"),
        (
            "h.json",
            "{\"poses\": [\n  {\"position\": [1, 2, 3],, }\n]}",
            "h.json:2: ",
        ),
        ("g.csv", "x,y,z,qw,qx,qy,qz\n", "g.csv: no poses in the file"),
    ];
    for (name, text, message) in cases {
        let file = write(dir.path(), name, text);
        let out = flyby(&["check-roll", file.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = stderr(&out);
        assert!(
            err.starts_with(&format!("error: {}", dir.path().join(message).display())),
            "{name}: {err}"
        );
        assert!(out.stdout.is_empty(), "{name}: nothing on stdout");
    }
    let out = flyby(&[
        "check-roll",
        dir.path().join("a.csv").to_str().unwrap(),
        "--max-spin-deg=-1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        stderr(&out),
        "error: --max-spin-deg -1: a threshold is a number of degrees ≥ 0\n"
    );
}

#[test]
fn plots_are_written_as_svg() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "orbit.toml", &orbit_scene("level", 24));
    let out = flyby(&[
        "plot",
        scene.to_str().unwrap(),
        "-o",
        dir.path().join("plots").to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let read = |name: &str| std::fs::read_to_string(dir.path().join("plots").join(name)).unwrap();
    let spin = read("spin.svg");
    assert!(spin.starts_with("<svg ") && spin.trim_end().ends_with("</svg>"));
    assert!(spin.contains(">Euler–Rodrigues frame<") && spin.contains(">camera frame<"));
    let tilt = read("tilt.svg");
    assert!(tilt.contains(">orbit: horizon tilt<"));
    // Three views, each with the path and 17 frames of three axes, and the
    // three strokes of the colour key.
    let three = read("path.svg");
    assert_eq!(three.matches("<path ").count(), 3 * (1 + 17 * 3) + 3);
}

#[test]
fn orbit_tables_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "elevation_deg = 30",
            "elevation_deg = 90",
            "camera.orbit.elevation_deg = 90: must be between -90 and 90 degrees",
        ),
        (
            "keyframes = 6",
            "keyframes = 2",
            "camera.orbit.keyframes = 2: must be from 3 to 1000",
        ),
        (
            "elevation_deg = 30",
            "start_elevation_deg = 10",
            "camera.orbit: give elevation_deg, or both start_elevation_deg and end_elevation_deg",
        ),
        (
            "keyframes = 6",
            "keyframes = 6\nsweep_deg = 0",
            "camera.orbit.sweep_deg = 0: must be from -360 to 360 degrees and not 0",
        ),
        (
            "orientation = \"level\"",
            "orientation = \"level\"\ndistance = \"curve\"",
            "camera.distance: an orbit keeps the camera at camera.orbit.radius",
        ),
        ("keyframes = 6", "keyframes = 6\nradii = 3", "unknown field `radii`"),
    ];
    for (from, to, message) in cases {
        let scene = write(dir.path(), "s.toml", &orbit_scene("level", 10).replace(from, to));
        let out = flyby(&["path", scene.to_str().unwrap(), "--csv", "-"]);
        assert_eq!(out.status.code(), Some(2), "{to}");
        let err = stderr(&out);
        assert!(err.contains(message), "{to}: {err}");
        assert!(err.contains("s.toml:"), "names the file: {err}");
    }
    // A rising half orbit is fine and reports its deviation.
    let text = orbit_scene("rmdf", 30).replace(
        "elevation_deg = 30",
        "start_elevation_deg = 5\nend_elevation_deg = 40\nsweep_deg = 180",
    );
    let scene = write(dir.path(), "rise.toml", &text);
    let out = flyby(&["path", scene.to_str().unwrap(), "--json", "-"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let doc = json(&out);
    assert!(
        doc["path"]["orbit_deviation"]["max_angle_deg"].as_f64().unwrap() < 1.0,
        "{}",
        doc["path"]
    );
    assert_eq!(doc["path"]["closed"], false);
    // Six keyframes, both ends included: four junctions at keyframes (and
    // more where the plan split the legs).
    let at_keyframes = doc["path"]["junctions"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|j| !j["keyframe"].is_null())
        .count();
    assert_eq!(at_keyframes, 4);
}

/// A least-spin path sampled by few frames keeps its promise: one long
/// step's twist differs from the spin along it by a term of third order in
/// the step (0.05° a frame on the bunny's fly-by at 8 frames), which the
/// intended spin carries, so the extra spin stays at the solver's rounding.
#[test]
fn few_frames_of_a_least_spin_path_keep_its_promise() {
    let scene = repo().join("scenes/bunny.toml");
    for frames in [8, 12] {
        let set = format!("camera.frames={frames}");
        let out = flyby(&["check-roll", scene.to_str().unwrap(), "--set", &set, "--json"]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{frames} frames: {}",
            String::from_utf8_lossy(&out.stdout)
        );
        let r = json(&out);
        let mut largest_step = 0.0f64;
        for f in r["frames"].as_array().unwrap() {
            let (spin, intended) = (
                f["spin_deg"].as_f64().unwrap(),
                f["intended_spin_deg"].as_f64().unwrap(),
            );
            assert!((spin - intended).abs() < 1e-6, "{frames} frames: {f}");
            largest_step = largest_step.max(intended.abs());
        }
        // The steps' own twist is there to carry.
        assert!(largest_step > 0.01, "{frames} frames: largest intended {largest_step}°");
    }
}
